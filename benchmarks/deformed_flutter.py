"""Benchmark: flutter of the deformed wing and dU_F/dα₀ over root angles, aerojax vs numpy/scipy.

The paper's wing 1 (``aerojax.paper_wing(1)``), modes (4, 2, 2), quasi-steady strip
aerodynamics, a root angle of attack α₀ (``aerojax.StaticLoads(root_angle=α₀)``; no
gravity): at each speed the wing is linearized about its static aeroelastic equilibrium
(docs/theory.md §13; the module docstrings of ``aerojax/static/equilibrium.py`` and
``aerojax/linear/deformed.py``) and the flutter speed U_F is the first speed where that
linearization has an oscillatory eigenvalue with Re λ > 0. 64 angles from 0 to 0.25°
(``--quick``: 4), where the equilibrium exists up to flutter (at 0.3° another crossing
takes over; at 2° the equilibrium is lost before flutter). Computed two ways in the same
run, each in its own fresh process (launched by this script; persistent compilation
cache off):

* ``aerojax``: ONE ``jax.jit(jax.vmap(...))`` over the angles of
  ``aerojax.flutter(wing, (4, 2, 2), loads=aerojax.StaticLoads(root_angle=α₀)).speed``
  and its exact derivative (implicit function theorem on the crossing and on the
  equilibrium, docs/theory.md §6.7, §13.3) in one call: by default forward mode
  (``jax.jvp``, one tangent per angle: the natural mode for one scalar input);
  ``--derivative grad`` uses ``jax.value_and_grad`` (the same numbers).
  The statuses come out as auxiliary outputs; every one must be ``FOUND``.
* ``scipy``: a Python loop over the angles of the plain numpy/scipy implementation below
  (no aerojax, no JAX), written from docs/theory.md: the matrices M, C(U), K(U) of
  ``benchmarks/baseline_numpy.py`` (imported, lag included), the Hodges–Dowell force of
  the same module and its closed-form Jacobian (:func:`nonlinear_jacobian`, from
  T_ikj = ∫ψ_i''φ_kψ_j''), the steady load of the root incidence (:func:`incidence_loads`:
  lift 2πρU²bα₀ and moment 2πρU²b²(a+½)α₀ per unit span on the modes),
  ``scipy.optimize.fsolve`` for the equilibrium (continued along the speed grid),
  ``scipy.linalg.eigvals`` of the full linearization, the first sign change of max Re λ
  on the same grid as aerojax's (48 speeds to 2 b ω_α √μ) and ``brentq`` (to 1e-13); the
  gradient by central finite differences (two more flutter solves per angle, step
  ``--fd-step``).

Timings: "first call" is trace + compile + run of the vmapped call; "steady" the median
of ``--repeats`` further calls in the same process; "whole process" the wall time from
launching the process to its first answer (import, wing, compile and the first call for
aerojax; import and the whole loop for scipy). The ratio is scipy / aerojax (> 1: aerojax
faster).

What to expect. U_F agrees to ~3e-13 (both searches converge to 1e-12 or better on the
same model); the gradient to the finite differences' accuracy, ~1e-7 with the default
3e-7 rad step (truncation h²U'''/6, largest at 0.25° where U_F steepens: 1.4e-4 with a
1e-5 rad step, falling as h²). U_F is even in α₀ (the lag, the only
coordinate the first-order equilibrium couples to the flap–torsion flutter mode, is
decoupled on the straight wing), so dU_F/dα₀ = 0 at α₀ = 0: the gradient difference is
measured relative to the largest |dU_F/dα₀|.

    python benchmarks/deformed_flutter.py [--quick] [--repeats 3] [--angles 64]

``--quick`` runs 4 angles with 1 repeat. The aerojax compile of the gradient through the
deformed search is long (~1–2 minutes on 2 cores). Timings on a shared machine are
inflated by whatever else runs on it; the two processes run one after another.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # 16x16 matrices: BLAS threads only spin

import numpy as np  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import fresh_process  # noqa: E402
from fresh_process import emit, ratio  # noqa: E402

MODES = (4, 2, 2)
CASE = 1
MAX_ANGLE_DEG = 0.25  #: the largest root angle [deg]
N_ANGLES, N_QUICK = 64, 4
N_GRID = 48  #: speeds of the eigenvalue grid (aerojax.flutter's default)
U_MAX_FACTOR = 2.0  #: the search's upper end, in b ω_α √μ (aerojax.flutter's default)
RTOL = 1e-12  #: relative tolerance on U_F (aerojax.flutter's default)
#: central-difference step in α₀ [rad]: truncation h²U'''/6 ≈ 1e-7 relative at 0.25°
#: (U''' ≈ 3e10 m/s/rad³ there; 1e-5 gives 1.4e-4), rounding ≈ 1e-11 m/s / h below that
FD_STEP = 3e-7
BASELINE_RTOL = 1e-13  #: brentq's tolerance on U_F in the baseline (its FD needs it)
OSCILLATORY = 1e-9  #: Im λ > this × |λ|: an oscillatory eigenvalue (as aerojax)
#: agreement asked: U_F (relative), dU_F/dα₀ (relative to the largest |dU_F/dα₀|)
SPEED_ACCURACY, GRADIENT_ACCURACY = 1e-8, 1e-5
METHODS = ("aerojax", "scipy")


def root_angles(n: int) -> np.ndarray:
    """``n`` root angles [rad] evenly from 0 to :data:`MAX_ANGLE_DEG`."""
    return np.radians(np.linspace(0.0, MAX_ANGLE_DEG, n))


# --- numpy/scipy baseline (no aerojax, no JAX) ------------------------------------------------

def _baseline():
    sys.path.insert(0, str(HERE))
    import baseline_numpy as bl

    return bl


def incidence_loads(bl, params: dict, speed: float, modes=MODES) -> np.ndarray:
    """F(U)/α₀: the generalized steady load of a unit root incidence [N/rad, N·m/rad].

    Strip theory at k = 0 (docs/theory.md §5.1, §5.5): lift 2πρU²bα₀ (up, i.e. along −w)
    and moment 2πρU²b²(a+½)α₀ (nose up) per unit span, uniform along the span, projected
    on ψ_i (flap rows: −L∫ψ_i dξ × lift) and φ_k (torsion rows); none on the lag.
    """
    nf, nt, nl = modes
    p = bl.wing_properties(params)
    x, w = np.polynomial.legendre.leggauss(bl.QUADRATURE_POINTS)
    xi, w = 0.5 * (x + 1.0), 0.5 * w
    psi_int = w @ bl.bending_modes(xi, nf)
    phi_int = w @ bl.torsion_modes(xi, nt)
    lift = 2 * math.pi * p["rho"] * speed**2 * p["b"]
    moment = lift * p["b"] * (p["a"] + 0.5)
    return p["L"] * np.concatenate([-lift * psi_int, moment * phi_int, np.zeros(nl)])


def nonlinear_jacobian(bl, params: dict, q: np.ndarray, modes=MODES) -> np.ndarray:
    """∂f_nl/∂q of :func:`baseline_numpy.nonlinear_force` (closed form, symmetric: the
    Hessian of V_nl = c Σ T_ikj W_i Θ_k V_j, c = (EI₂−EI₁)/L³, docs/theory.md §3.5)."""
    nf, nt, nl = modes
    p = bl.wing_properties(params)
    T = bl.nonlinear_tensor(modes) * (p["EI2"] - p["EI1"]) / p["L"] ** 3
    W, Th, V = q[:nf], q[nf:nf + nt], q[nf + nt:]
    wt = T @ V  # (nf, nt): ∂²V_nl/∂W_i∂Θ_k
    wv = np.einsum("ikj,k->ij", T, Th)  # ∂²/∂W_i∂V_j
    tv = np.einsum("ikj,i->kj", T, W)  # ∂²/∂Θ_k∂V_j
    return np.block([[np.zeros((nf, nf)), wt, wv],
                     [wt.T, np.zeros((nt, nt)), tv],
                     [wv.T, tv.T, np.zeros((nl, nl))]])


class Equilibria:
    """The static equilibrium K(U) q + f_nl(q) = α₀ F₁(U) (docs/theory.md §13) by
    ``scipy.optimize.fsolve`` with the analytic Jacobian; counts the failed solves."""

    def __init__(self, bl, params: dict, modes=MODES):
        self.bl, self.params, self.modes = bl, params, modes
        self.failures = 0
        self.solves = 0
        self.unit_load = incidence_loads(bl, params, 1.0, modes)  # F ∝ U² α₀

    def matrices(self, speed: float):
        return self.bl.linear_matrices(self.params, speed, self.modes, include_lag=True)

    def solve(self, speed: float, angle: float, guess=None):
        """``(q*, M, C, K)`` at ``speed``; ``guess`` (default the linear solution) starts fsolve."""
        import scipy.optimize

        M, C, K = self.matrices(speed)
        F = angle * speed**2 * self.unit_load
        x0 = np.linalg.solve(K, F) if guess is None else guess
        if not np.any(F):
            return np.zeros_like(F), M, C, K
        bl, params, modes = self.bl, self.params, self.modes
        q, info, ier, msg = scipy.optimize.fsolve(
            lambda x: K @ x + bl.nonlinear_force(params, x, modes) - F, x0,
            fprime=lambda x: K + nonlinear_jacobian(bl, params, x, modes), xtol=1e-13,
            full_output=True)
        self.solves += 1
        residual = np.linalg.norm(K @ q + bl.nonlinear_force(params, q, modes) - F)
        if ier != 1 and residual > 1e-11 * np.linalg.norm(F):
            self.failures += 1
        return q, M, C, K

    def margin(self, speed: float, angle: float, guess=None):
        """``(max Re λ over the oscillatory eigenvalues, q*)`` of the linearization at q*."""
        import scipy.linalg

        q, M, C, K = self.solve(speed, angle, guess)
        A = self.bl.state_matrix(M, C, K + nonlinear_jacobian(self.bl, self.params, q,
                                                              self.modes))
        lam = scipy.linalg.eigvals(A)
        osc = lam.imag > OSCILLATORY * np.abs(lam)
        return (float(np.max(lam.real[osc])) if osc.any() else -math.inf), q


def baseline_flutter(eq: Equilibria, angle: float, u_max: float, n_grid: int = N_GRID,
                     rtol: float = RTOL) -> float:
    """U_F [m/s] of the deformed wing at root angle ``angle`` [rad]: the equilibrium
    continued along ``n_grid`` speeds in (0, u_max], the first sign change of the margin,
    then ``brentq`` (every equilibrium inside started from the one at the bracket's lower
    end). ``nan`` if unstable at the first speed, ``inf`` if stable up to u_max."""
    import scipy.optimize

    q = None
    grid = np.linspace(u_max / n_grid, u_max, n_grid)
    prev = None
    for u in grid:
        g, q_u = eq.margin(u, angle, q)
        if g > 0:
            if prev is None:
                return math.nan
            lo, q_lo = prev
            return scipy.optimize.brentq(lambda s: eq.margin(s, angle, q_lo)[0], lo, u,
                                         xtol=rtol * u, rtol=4 * np.finfo(float).eps)
        prev, q = (u, q_u), q_u
    return math.inf


def child_scipy(angles, args) -> None:
    t0 = time.perf_counter()
    bl = _baseline()
    import scipy.linalg  # noqa: F401
    import scipy.optimize  # noqa: F401

    t_import = time.perf_counter() - t0
    params = bl.paper_case(CASE)
    u_max = U_MAX_FACTOR * params["omega_torsion"] * params["chord"] / 2 * math.sqrt(
        params["mu"])
    eq = Equilibria(bl, params)
    h = args.fd_step
    t0 = time.perf_counter()
    speed, grad = [], []
    for a in angles:
        speed.append(baseline_flutter(eq, a, u_max, rtol=BASELINE_RTOL))
        grad.append((baseline_flutter(eq, a + h, u_max, rtol=BASELINE_RTOL)
                     - baseline_flutter(eq, a - h, u_max, rtol=BASELINE_RTOL)) / (2 * h))
    loop = time.perf_counter() - t0
    emit(dict(method="scipy", import_s=t_import, first_s=loop, steady_s=[loop],
               speed=speed, gradient=grad, fsolve_calls=eq.solves,
               fsolve_failures=eq.failures))


# --- aerojax ---------------------------------------------------------------------------------

def child_aerojax(angles, args) -> None:
    t0 = time.perf_counter()
    import jax
    import jax.numpy as jnp

    import aerojax

    t_import = time.perf_counter() - t0
    wing = aerojax.paper_wing(CASE)

    def speed(a):
        res = aerojax.flutter(wing, MODES, loads=aerojax.StaticLoads(root_angle=a))
        return res.speed, (res.status, res.frequency, res.static_tip)

    if args.derivative == "grad":
        run = jax.jit(jax.vmap(jax.value_and_grad(speed, has_aux=True)))
    else:  # forward mode: one tangent per angle, the same implicit derivative
        def forward(a):
            (u, aux), (du, _) = jax.jvp(lambda x: speed(x), (a,), (jnp.ones_like(a),))
            return (u, aux), du

        run = jax.jit(jax.vmap(forward))
    angles_j = jnp.asarray(angles)
    t0 = time.perf_counter()
    out = jax.block_until_ready(run(angles_j))
    first = time.perf_counter() - t0
    emit({"answered": True})  # the parent's launch-to-answer clock stops here
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        out = jax.block_until_ready(run(angles_j))
        times.append(time.perf_counter() - t0)
    (u_f, (status, freq, tip)), grad = out
    emit(dict(method="aerojax", import_s=t_import, first_s=first, steady_s=times,
               speed=np.asarray(u_f).tolist(), gradient=np.asarray(grad).tolist(),
               status=[aerojax.Status.label_of(int(s)) for s in np.asarray(status)],
               found=(np.asarray(status) == int(aerojax.Status.FOUND)).tolist(),
               frequency_hz=(np.asarray(freq) / (2 * np.pi)).tolist(),
               static_tip=np.asarray(tip).tolist()))


# --- driver ----------------------------------------------------------------------------------

def run_child(method: str, angles, args) -> dict:
    """Run one method in a fresh process; adds ``process_s`` (launch to first answer)."""
    return fresh_process.run_child(__file__, method, [
        "--angles-json", json.dumps([float(a) for a in angles]), "--repeats",
        str(args.repeats), "--fd-step", repr(args.fd_step), "--derivative",
        args.derivative])


def compare(ax: dict, sp: dict) -> tuple[float, float]:
    """(max relative U_F difference, max |Δ dU_F/dα₀| / max |dU_F/dα₀|) where both found."""
    u_a, u_s = np.asarray(ax["speed"]), np.asarray(sp["speed"])
    g_a, g_s = np.asarray(ax["gradient"]), np.asarray(sp["gradient"])
    both = np.asarray(ax["found"], dtype=bool) & np.isfinite(u_s)
    if not both.any():
        return math.nan, math.nan
    du = float(np.max(np.abs(u_a - u_s)[both] / u_s[both]))
    dg = float(np.max(np.abs(g_a - g_s)[both]) / np.max(np.abs(g_s[both])))
    return du, dg


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"{N_QUICK} angles, 1 repeat")
    ap.add_argument("--angles", type=int, default=None,
                    help=f"number of root angles 0-{MAX_ANGLE_DEG} deg (default {N_ANGLES})")
    ap.add_argument("--repeats", type=int, default=None, help="timed repeats (median)")
    ap.add_argument("--fd-step", type=float, default=FD_STEP,
                    help="the baseline's central-difference step in the root angle [rad]")
    ap.add_argument("--derivative", choices=("jvp", "grad"), default="jvp",
                    help="aerojax's dU_F/da: forward mode (jax.jvp, default) or reverse "
                    "mode (jax.value_and_grad)")
    ap.add_argument("--child", choices=METHODS, help=argparse.SUPPRESS)
    ap.add_argument("--angles-json", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.repeats is None:
        args.repeats = 1 if args.quick else 3
    if args.child:
        {"aerojax": child_aerojax, "scipy": child_scipy}[args.child](
            json.loads(args.angles_json), args)
        return 0
    n = args.angles if args.angles is not None else (N_QUICK if args.quick else N_ANGLES)
    angles = root_angles(n)

    import jax

    print(f"jax {jax.__version__} on {jax.devices()[0].platform}; {os.cpu_count()} CPUs; "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')!r}")
    print(f"case {CASE}, modes {'-'.join(map(str, MODES))}, quasi-steady, deformed wing "
          f"(root angle, no gravity); {n} root angles 0-{MAX_ANGLE_DEG} deg; grid "
          f"{N_GRID} speeds to {U_MAX_FACTOR:g} b w_a sqrt(mu), rtol {RTOL:g}; scipy "
          f"gradient by central differences, step {args.fd_step:g} rad; aerojax "
          f"derivative by {'jax.value_and_grad' if args.derivative == 'grad' else 'jax.jvp'}")
    res = {}
    for method in METHODS:
        res[method] = r = run_child(method, angles, args)
        steady = statistics.median(r["steady_s"])
        timing = (f"loop {steady:.2f} s ({r['fsolve_calls']} fsolve calls, "
                  f"{r['fsolve_failures']} failed)" if method == "scipy" else
                  f"first call {r['first_s']:.2f} s, compile ≈ {r['first_s'] - steady:.2f} s, "
                  f"steady {steady:.3f} s (median of {len(r['steady_s'])}: "
                  + ", ".join(f"{t:.3f}" for t in r["steady_s"]) + ")")
        print(f"{method:7s}: import {r['import_s']:.2f} s; {timing}; whole process "
              f"{r['process_s']:.2f} s")
    ax, sp = res["aerojax"], res["scipy"]
    bad = [(f"{math.degrees(a):.4f} deg", s) for a, s, ok in zip(
        angles, ax["status"], ax["found"], strict=True) if not ok]
    print(f"aerojax statuses: {n - len(bad)} of {n} FOUND"
          + (f"; not FOUND: {bad}" if bad else ""))
    lost = [f"{math.degrees(a):.4f}" for a, u in zip(angles, sp["speed"], strict=True)
            if not math.isfinite(u)]
    if lost:
        print(f"scipy: no crossing found at {', '.join(lost)} deg")
    print("alpha0 [deg]  U_F aerojax [m/s]  f [Hz]  tip up [mm] twist [deg] |  rel. diff U_F  "
          "dU_F/da aerojax [m/s/rad]  scipy FD  rel. diff")
    gmax = max(np.max(np.abs(sp["gradient"])), 1e-300)
    for i, a in enumerate(angles):
        ua, us = ax["speed"][i], sp["speed"][i]
        ga, gs = ax["gradient"][i], sp["gradient"][i]
        tip = ax["static_tip"][i]
        print(f"{math.degrees(a):11.5f}  {ua:17.10f}  {ax['frequency_hz'][i]:6.3f}  "
              f"{-tip[0] * 1e3:10.5f} {math.degrees(tip[1]):10.6f} |  "
              f"{abs(ua - us) / us:12.2e}  {ga:24.6f}  {gs:.6f}  {abs(ga - gs) / gmax:.1e}")
    du, dg = compare(ax, sp)
    print(f"aerojax vs scipy: max relative U_F difference {du:.2e} "
          f"({'within' if du <= SPEED_ACCURACY else 'OUTSIDE'} {SPEED_ACCURACY:g}); "
          f"max gradient difference {dg:.2e} of max |dU_F/da| = {gmax:.2f} m/s/rad "
          f"({'within' if dg <= GRADIENT_ACCURACY else 'OUTSIDE'} {GRADIENT_ACCURACY:g}) "
          f"over {n} angles")
    a_st, s_loop = statistics.median(ax["steady_s"]), statistics.median(sp["steady_s"])
    print(f"speed-up of aerojax (U_F and dU_F/da, {n} angles, one vmapped call) over the "
          f"scipy loop ({3 * n} flutter solves): steady {ratio(s_loop, a_st)}; including "
          f"compile {ratio(s_loop, ax['first_s'])}; whole process "
          f"{ratio(sp['process_s'], ax['process_s'])}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
