"""Benchmark: large-deflection statics of the geometrically exact beam, aerojax vs numpy/scipy.

Both solve the same model in the same run: ``aerojax.hale_wing()`` (16 m, EI_flap 2e4,
EI_lag 4e6, GJ 1e4 N·m²) as a geometrically exact beam (docs/theory.md §14; 32 elements by
default; root clamped; extension and shear rigid, EA = GA = RIGID_FACTOR·max(GJ, EI)/span²)
under 16 dead tip forces P = 1 … 30 N up (force (0, 0, −P); no gravity). The discrete model
is the one of ``aerojax.model.exact_beam``: the strains of each element at its midpoint,
Γ = R_mᵀ(x_b − x_a)/ℓ − b₁ and κ = φ(R_aᵀR_b)/ℓ (R_m the rotation halfway from R_a to R_b,
φ the rotation vector), the energy Σ ½ ℓ εᵀSε; solved by Newton with the load applied in 8
equal increments, each started from the previous equilibrium.

* aerojax: ``beam_equilibrium`` (Newton with the block-tridiagonal tangent from 18
  Jacobian-vector products of the residual and a pure-JAX block solve,
  ``aerojax.core.block_tridiagonal``) under ONE ``jax.jit(jax.vmap(...))`` over a batch of
  ``BeamLoads`` whose array fields have a leading axis of 16. Besides the continuation it
  does what it does for every call: its implicit-function correction at the full load and
  its stability status (eigenvalues of the tangent). Lowering (tracing) and XLA
  compilation are timed separately from the first run; "first call" is the three together.
  It runs in its own process (``--aerojax-job``), watched, as a guard against the wedge of
  jaxlib 0.10's CPU thread pool by concurrent batched LAPACK calls (docs/guide/
  conventions.md, "Threads"; the solver holds none since the block-tridiagonal Newton): a
  process that uses (almost) no CPU for ``--stall`` seconds is killed and started again,
  at most ``--attempts`` times; the report says how many were.
* baseline: the same discrete model written here in numpy/scipy (:class:`Baseline`). The
  node rotations are rotation vectors r, R = exp(r̃), instead of aerojax's
  Wiener–Milenković parameters: another exact parameterization of the same rotations, so
  the discrete energy and its equilibria are the same. The residual is the analytic first
  variation of the energy (:meth:`Baseline.residual`); the Jacobian is central finite
  differences, with the block-tridiagonal sparsity coloured in 3 (18 perturbed
  coordinates × 2 = 36 residuals per Jacobian, evaluated in one batched numpy call), solved
  by ``scipy.linalg.solve_banded``. Same continuation (8 steps), same tolerances and the
  same (Cauchy) termination test as aerojax's Newton (relative 1e-10 on the
  scaled step, absolute: aerojax's rounding floor of the scaled residual), at most 40
  iterations per load step; a Python loop over the 16 loads, in this process, after the
  aerojax process. No derivative correction and no stability check.

Steady state is the best of ``--repeats`` calls; the ratio column is baseline / aerojax
(> 1: aerojax faster). The tip deflections must agree to 1e-6 m (the exit status is 1 if
they do not, or if a solve did not converge). Timings on a shared machine are inflated by
whatever else runs on it.

    python benchmarks/exact_beam_statics.py [--repeats 3] [--elements 32] [--json]
                                            [--attempts 5] [--stall 20]
"""

from __future__ import annotations

import argparse
import json
import os
import queue
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # see benchmarks/flutter_speed.py

import equinox as eqx  # noqa: E402
import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402

import aerojax  # noqa: E402  (float64 first)
from aerojax.model.exact_beam import RIGID_FACTOR, BeamLoads, exact_beam  # noqa: E402
from aerojax.static.exact_equilibrium import (  # noqa: E402
    DEFAULT_LOAD_STEPS,
    DEFAULT_MAX_STEPS,
    DEFAULT_RTOL,
    beam_equilibrium,
)

#: The tip forces [N] (up) and the agreement asked for [m].
FORCES = np.linspace(1.0, 30.0, 16)
TOLERANCE = 1e-6
#: The baseline's finite-difference step on the scaled coordinates (u/span, r).
FD_STEP = 1e-6
E1 = np.array([1.0, 0.0, 0.0])


# rotations (numpy, batched over leading axes) ---------------------------------------------

def skew(v):
    """ṽ, with ṽ u = v × u."""
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    o = np.zeros_like(x)
    return np.stack([np.stack([o, -z, y], -1), np.stack([z, o, -x], -1),
                     np.stack([-y, x, o], -1)], -2)


def axial(m):
    """The vector of the skew-symmetric part of m."""
    return 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                           m[..., 1, 0] - m[..., 0, 1]], -1)


def _even(t, series, exact):
    """A function of t = θ²: its Taylor series where |t| < 1e-4 (the next term is below
    1e-16), else ``exact``."""
    small = np.abs(t) < 1e-4
    safe = np.where(small, 1.0, t)
    return np.where(small, sum(c * t**k for k, c in enumerate(series)), exact(safe))


def _sinc(t):  # sin θ / θ
    return _even(t, (1, -1 / 6, 1 / 120, -1 / 5040), lambda t: np.sin(np.sqrt(t)) / np.sqrt(t))


def _versine(t):  # (1 − cos θ) / θ²
    return _even(t, (1 / 2, -1 / 24, 1 / 720, -1 / 40320),
                 lambda t: (1 - np.cos(np.sqrt(t))) / t)


def _cubic(t):  # (θ − sin θ) / θ³
    return _even(t, (1 / 6, -1 / 120, 1 / 5040, -1 / 362880),
                 lambda t: (1 - np.sin(np.sqrt(t)) / np.sqrt(t)) / t)


def _inverse(t):  # (1 − θ sin θ / (2 (1 − cos θ))) / θ²
    def exact(t):
        a = np.sqrt(t)
        return (1 - a * np.sin(a) / (2 * (1 - np.cos(a)))) / t
    return _even(t, (1 / 12, 1 / 720, 1 / 30240, 1 / 1209600), exact)


def _atan_ratio(u):  # atan(√u) / √u
    return _even(u, (1, -1 / 3, 1 / 5, -1 / 7), lambda u: np.arctan(np.sqrt(u)) / np.sqrt(u))


def _square(v):
    return np.sum(v * v, -1)[..., None, None]


def expm(v):
    """exp(ṽ) (Rodrigues)."""
    k = skew(v)
    return np.eye(3) + _sinc(_square(v)) * k + _versine(_square(v)) * (k @ k)


def logm(m):
    """The rotation vector of the rotation matrix m (angle below π/2): with a = axial(m) =
    sin θ n and cos θ = (tr m − 1)/2, φ = atan(|a|/cos θ) a/|a|."""
    a = axial(m)
    c = 0.5 * (np.trace(m, axis1=-2, axis2=-1) - 1)
    return a * (_atan_ratio(np.sum(a * a, -1) / c**2) / c)[..., None]


def right_jacobian(v):
    """T(v), with exp(ṽ)ᵀ δexp(ṽ) = (T δv)~: I − (1 − cos θ)/θ² ṽ + (θ − sin θ)/θ³ ṽ²."""
    k = skew(v)
    return np.eye(3) - _versine(_square(v)) * k + _cubic(_square(v)) * (k @ k)


def right_jacobian_inverse(v):
    """T(v)⁻¹ = I + ½ ṽ + (1 − θ sin θ/(2(1 − cos θ)))/θ² ṽ²."""
    k = skew(v)
    return np.eye(3) + 0.5 * k + _inverse(_square(v)) * (k @ k)


def _mv(m, v):
    return np.einsum("...ij,...j->...i", m, v)


def _mtv(m, v):
    return np.einsum("...ji,...j->...i", m, v)


# the baseline ----------------------------------------------------------------------------

class Baseline:
    """The exact beam of a uniform wing in numpy/scipy: nodes ``nodes`` (root first,
    clamped), diagonal sectional stiffness (EA, GA, GA, GJ, EI_flap, EI_lag) per element;
    coordinates q of shape (N, 6): per node 1 … N its displacement u and rotation vector r."""

    def __init__(self, wing, elements: int):
        span = float(wing.span)
        gj, ei_flap, ei_lag = float(wing.gj), float(wing.ei_flap), float(wing.ei_lag)
        rigid = RIGID_FACTOR * max(gj, ei_flap, ei_lag) / span**2
        self.n = elements
        self.span = span
        self.nodes = np.linspace(0.0, span, elements + 1)
        self.lengths = np.diff(self.nodes)
        self.stiffness = np.broadcast_to(np.diag([rigid, rigid, rigid, gj, ei_flap, ei_lag]),
                                         (elements, 6, 6)).copy()
        # aerojax's scaling and tolerances (aerojax/static/exact_equilibrium.py)
        bending = max(gj, ei_flap, ei_lag)
        self.coordinate_scale = np.array([span] * 3 + [1.0] * 3)
        self.residual_scale = self.coordinate_scale / (bending / span)
        floor = 64 * elements * np.finfo(float).eps * rigid * span**2 / bending
        self.rtol, self.atol = DEFAULT_RTOL, max(DEFAULT_RTOL * 1e-2, floor)
        self._colouring()

    def _colouring(self):
        """Residual rows of node m depend on nodes m − 1, m, m + 1 only: perturbing
        coordinate j of every third node (colour c) at once gives 6N/18 columns per pair of
        residuals. ``self._perturb`` (36, N, 6): +h, −h for each of the 18 (colour, j);
        ``self._rows``, ``self._cols``, ``self._from``: where each difference goes."""
        n, h = self.n, FD_STEP * self.coordinate_scale
        perturb = np.zeros((18, n, 6))
        rows, cols, source = [], [], []
        for g, (c, j) in enumerate((c, j) for c in range(3) for j in range(6)):
            perturb[g, c::3, j] = h[j]
            for m in range(n):
                for k in (m - 1, m, m + 1):
                    if 0 <= k < n and k % 3 == c:
                        for i in range(6):
                            rows.append(6 * m + i)
                            cols.append(6 * k + j)
                            source.append((g, m, i))
        self._perturb = np.concatenate([perturb, -perturb])
        self._step = np.tile(h, n)
        self._rows, self._cols = np.array(rows), np.array(cols)
        self._from = tuple(np.array(source).T)

    def residual(self, q, force):
        """∂(U − F·x_tip)/∂q for q of shape (..., N, 6) (batched over leading axes).

        Variations in the material frame, δR = R θ̃: for element (a, b), Λ = R_aᵀR_b,
        φ = log Λ, E = exp(φ/2), R_m = R_a E, Γ̂ = R_mᵀ d/ℓ (d = x_b − x_a),
        w = θ_b − Λᵀθ_a, δφ = T(φ)⁻¹ w, θ_m = Eᵀθ_a + ½ T(φ/2) δφ;
        δΓ = R_mᵀ δd/ℓ + Γ̂ × θ_m, δκ = δφ/ℓ. With f = ℓ S ε = (f_Γ, f_κ) and
        h = f_Γ × Γ̂: ∂/∂x_b = −∂/∂x_a = R_m f_Γ/ℓ; p = T(φ)⁻ᵀ(½ T(φ/2)ᵀ h + f_κ/ℓ),
        ∂/∂θ_b = p, ∂/∂θ_a = −Λ p + E h; node k: ∂/∂r_k = T(r_k)ᵀ ∂/∂θ_k."""
        lead = q.shape[:-2]
        full = np.concatenate([np.zeros(lead + (1, 6)), q], -2)  # the clamped root
        u, r = full[..., :3], full[..., 3:]
        rot = expm(r)
        ra, rb = rot[..., :-1, :, :], rot[..., 1:, :, :]
        lam = np.swapaxes(ra, -1, -2) @ rb
        phi = logm(lam)
        half = expm(0.5 * phi)
        middle = ra @ half
        ell = self.lengths[:, None]
        chord = _mtv(middle, ell * E1 + u[..., 1:, :] - u[..., :-1, :]) / ell
        strain = np.concatenate([chord - E1, phi / ell], -1)
        f = ell * np.einsum("eij,...ej->...ei", self.stiffness, strain)
        h = np.cross(f[..., :3], chord)
        p = _mtv(right_jacobian_inverse(phi),
                 0.5 * _mtv(right_jacobian(0.5 * phi), h) + f[..., 3:] / ell)
        gx_element = _mv(middle, f[..., :3]) / ell
        gx = np.zeros(lead + (self.n + 1, 3))
        gt = np.zeros_like(gx)
        gx[..., 1:, :] += gx_element
        gx[..., :-1, :] -= gx_element
        gt[..., 1:, :] += p
        gt[..., :-1, :] += -_mv(lam, p) + _mv(half, h)
        gx[..., -1, :] -= force
        gr = _mtv(right_jacobian(r[..., 1:, :]), gt[..., 1:, :])
        return np.concatenate([gx[..., 1:, :], gr], -1)

    def jacobian_banded(self, q, force):
        """∂R/∂q by coloured central differences, in ``solve_banded``'s (11, 11) layout."""
        out = self.residual(q + self._perturb, force)
        diff = (out[:18] - out[18:])[self._from] / (2 * self._step[self._cols])
        band = np.zeros((23, 6 * self.n))
        band[11 + self._rows - self._cols, self._cols] = diff
        return band

    def equilibrium(self, force, steps: int = DEFAULT_LOAD_STEPS,
                    max_steps: int = DEFAULT_MAX_STEPS):
        """(q, converged, Newton iterations) under the dead tip ``force`` (3,) [N]."""
        q = np.zeros((self.n, 6))
        iterations, converged = 0, True
        for step in range(1, steps + 1):
            load = force * step / steps
            for _ in range(max_steps):
                res = self.residual(q, load)
                dq = scipy.linalg.solve_banded((11, 11), self.jacobian_banded(q, load),
                                               res.reshape(-1)).reshape(self.n, 6)
                q = q - dq
                iterations += 1
                # optimistix's Cauchy test on the scaled coordinates and residual
                scale = self.atol + self.rtol * np.abs(q / self.coordinate_scale)
                if (np.max(np.abs(dq / self.coordinate_scale) / scale) < 1
                        and np.max(np.abs(res * self.residual_scale)) < self.atol):
                    break
            else:
                converged = False
        return q, converged, iterations

    def solve_all(self, forces):
        """Tip deflections up [m], convergence and iterations for each tip force up [N]."""
        out = [self.equilibrium(np.array([0.0, 0.0, -p])) for p in forces]
        return (np.array([-q[-1, 2] for q, _, _ in out]), [ok for _, ok, _ in out],
                [it for _, _, it in out])


# the aerojax job (run in a child process) ------------------------------------------------

def _batched_loads(forces) -> BeamLoads:
    """One ``BeamLoads`` whose every array field has a leading axis of len(forces): a tip
    force (0, 0, −P) each, the other fields at their defaults (no gravity, no moment)."""
    one = BeamLoads(force=(0.0, 0.0, -1.0))
    batch = jax.tree_util.tree_map(
        lambda x: jnp.broadcast_to(x, (len(forces),) + jnp.shape(x)), one)
    force = np.zeros((len(forces), 3))
    force[:, 2] = -np.asarray(forces)
    return eqx.tree_at(lambda loads: loads.force, batch, jnp.asarray(force))


def _solve_batch(beam, loads):
    return jax.vmap(lambda one: beam_equilibrium(beam, one))(loads)


def _timed(fn):
    t = time.perf_counter()
    value = jax.block_until_ready(fn())
    return time.perf_counter() - t, value


def aerojax_job(elements: int, repeats: int) -> None:
    """Print one JSON line after the first call (its lowering, compilation and run, the
    answers) and one per steady-state call (its seconds)."""
    beam = exact_beam(aerojax.hale_wing(), elements=elements)
    loads = _batched_loads(FORCES)
    program = jax.jit(_solve_batch, compiler_options=aerojax.compiler_options())
    lower_s, lowered = _timed(lambda: program.lower(beam, loads))
    compile_s, compiled = _timed(lowered.compile)
    run_s, sol = _timed(lambda: compiled(beam, loads))
    print(json.dumps({
        "lower_s": lower_s, "compile_s": compile_s, "first_run_s": run_s,
        "tip_deflection_m": np.asarray(jax.vmap(lambda e: e.tip_deflection)(sol)).tolist(),
        "status": np.asarray(sol.status).tolist(),
        "newton_steps": np.asarray(sol.newton_steps).tolist(),
        "residual": np.asarray(sol.residual).tolist()}), flush=True)
    for _ in range(repeats):
        print(json.dumps({"steady_s": _timed(lambda: compiled(beam, loads))[0]}), flush=True)


def _pump(stream, sink: queue.Queue) -> None:
    """Put the JSON lines of ``stream`` into ``sink``, parsed."""
    for line in stream:
        if line.startswith("{"):
            sink.put(json.loads(line))


_HZ = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100


def _cpu_ticks(pid: int):
    """The process's user + system CPU time in clock ticks (Linux), or None."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return int(fields[11]) + int(fields[12])
    except (OSError, IndexError, ValueError):
        return None


def run_aerojax(elements: int, repeats: int, attempts: int, stall: float, say):
    """Run :func:`aerojax_job` in a child process, watched: a child that uses less than 5 %
    of a core over ``stall`` seconds is wedged (every thread waiting; see the module
    docstring) and is killed and started again, at most ``attempts`` times. Returns
    (first-call dict, steady times, number of wedged attempts)."""
    wedged = 0
    for attempt in range(1, attempts + 1):
        cmd = [sys.executable, str(Path(__file__).resolve()), "--aerojax-job",
               "--elements", str(elements), "--repeats", str(repeats)]
        with tempfile.TemporaryFile(mode="w+") as err:
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err, text=True)
            lines: queue.Queue = queue.Queue()
            reader = threading.Thread(target=_pump, args=(proc.stdout, lines), daemon=True)
            reader.start()
            out, start, ticks = [], time.monotonic(), _cpu_ticks(proc.pid)
            while proc.poll() is None:
                try:
                    out.append(lines.get(timeout=1.0))
                    continue
                except queue.Empty:
                    pass
                now = time.monotonic()
                if now - start < stall:
                    continue
                used = _cpu_ticks(proc.pid)
                if None not in (used, ticks) and (used - ticks) / _HZ < 0.05 * stall:
                    proc.kill()
                    proc.wait()
                    break
                start, ticks = now, used
            if proc.returncode == 0:
                reader.join()
                while not lines.empty():
                    out.append(lines.get())
                return out[0], [x["steady_s"] for x in out[1:]], wedged
            if proc.returncode > 0:
                err.seek(0)
                raise SystemExit(f"the aerojax job failed:\n{err.read()[-3000:]}")
        wedged += 1
        say(f"  aerojax: attempt {attempt} wedged (under 5 % CPU for {stall:g} s, after "
            f"{len(out)} of {1 + repeats} calls): killed")
    raise SystemExit(f"the aerojax job wedged in all {attempts} attempts")


# the benchmark ---------------------------------------------------------------------------

def _fmt(seconds) -> str:
    return "" if seconds is None else f"{seconds:.3g} s" if seconds >= 1e-3 else f"{seconds:.2e} s"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="steady-state calls (best)")
    ap.add_argument("--elements", type=int, default=32, help="finite elements")
    ap.add_argument("--json", action="store_true", help="print one JSON object only")
    ap.add_argument("--attempts", type=int, default=5,
                    help="aerojax processes started at most (a wedged one is restarted)")
    ap.add_argument("--stall", type=float, default=20.0,
                    help="seconds with (almost) no CPU time after which the aerojax "
                         "process is taken as wedged")
    ap.add_argument("--aerojax-job", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error("--repeats must be at least 1")
    if args.elements < 3:
        ap.error("--elements must be at least 3 (the baseline's colouring)")
    if args.aerojax_job:
        aerojax_job(args.elements, args.repeats)
        return 0

    def say(*a):
        if not args.json:
            print(*a, flush=True)

    wing = aerojax.hale_wing()
    beam = exact_beam(wing, elements=args.elements)
    base = Baseline(wing, args.elements)
    # the same discretization and stiffness, or the comparison means nothing
    if not (np.allclose(np.asarray(beam.nodes), base.nodes, rtol=0, atol=1e-12 * base.span)
            and np.allclose(np.asarray(beam.stiffness), base.stiffness, rtol=1e-14, atol=0)):
        raise SystemExit("the baseline's nodes or stiffness differ from aerojax's exact beam")
    say(f"{wing.name}, exact beam, {beam.n_elements} elements, {len(FORCES)} dead tip forces "
        f"{FORCES[0]:g} … {FORCES[-1]:g} N, {DEFAULT_LOAD_STEPS} load steps: aerojax "
        f"(jit(vmap(beam_equilibrium)), own process) vs numpy/scipy; {os.cpu_count()} CPUs, "
        f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}")

    aj, steady, wedged = run_aerojax(args.elements, args.repeats, args.attempts, args.stall,
                                     say)
    first_call_s = aj["lower_s"] + aj["compile_s"] + aj["first_run_s"]
    say(f"  aerojax: lowered in {aj['lower_s']:.1f} s, compiled in {aj['compile_s']:.1f} s, "
        f"first run {aj['first_run_s']:.1f} s, {len(steady)} steady calls")
    t = time.perf_counter()
    base_tip, base_ok, base_iterations = base.solve_all(FORCES)
    base_first_s = time.perf_counter() - t
    base_steady = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        base.solve_all(FORCES)
        base_steady.append(time.perf_counter() - t)
    say(f"  baseline: first run {base_first_s:.2f} s, {len(base_steady)} steady calls")

    tip, status = np.asarray(aj["tip_deflection_m"]), aj["status"]
    difference = float(np.max(np.abs(tip - base_tip)))
    agree = difference < TOLERANCE
    converged = all(s == 0 for s in status) and all(base_ok)
    report = {
        "wing": wing.name, "elements": beam.n_elements, "forces_N": FORCES.tolist(),
        "load_steps": DEFAULT_LOAD_STEPS,
        "aerojax": {**aj, "first_call_s": first_call_s, "steady_s": steady,
                    "best_s": min(steady), "wedged_attempts": wedged},
        "baseline": {"jacobian": "central finite differences, 3-colour banded",
                     "first_call_s": base_first_s, "steady_s": base_steady,
                     "best_s": min(base_steady), "tip_deflection_m": base_tip.tolist(),
                     "converged": base_ok, "newton_steps": base_iterations},
        "max_abs_difference_m": difference, "tolerance_m": TOLERANCE, "agree": agree,
        "converged": converged,
        "ratio_steady": min(base_steady) / min(steady),
        "ratio_first_call": base_first_s / first_call_s,
    }
    if args.json:
        print(json.dumps(report))
        return 0 if agree and converged else 1

    print()
    print(f"  {'P [N]':>6s}{'aerojax [m]':>18s}{'baseline [m]':>18s}{'difference':>12s}"
          f"{'status':>8s}{'Newton aj/base':>16s}")
    for p, a, b, s, na, nb in zip(FORCES, tip, base_tip, status, aj["newton_steps"],
                                  base_iterations, strict=True):
        print(f"  {p:6.2f}{a:18.12f}{b:18.12f}{a - b:12.1e}{s:8d}{na:>10d}/{nb:<5d}")
    print(f"  max |tip deflection difference| {difference:.2e} m "
          f"({'below' if agree else 'ABOVE'} {TOLERANCE:g} m); aerojax status "
          f"{'all converged' if all(s == 0 for s in status) else status}, baseline "
          f"{'all converged' if all(base_ok) else base_ok}")
    print("  Newton: iterations over all load steps")
    if wedged:
        print(f"  aerojax: {wedged} wedged process(es) killed and restarted before this one")
    print()
    print(f"  {'':44s}{'aerojax':>12s}{'baseline':>12s}{'baseline/aerojax':>18s}")

    def row(label, a=None, b=None):
        ratio = f"{b / a:17.3g}x" if a and b else ""
        print(f"  {label:44s}{_fmt(a):>12s}{_fmt(b):>12s}{ratio:>18s}")

    row("lower (trace)", aj["lower_s"])
    row("XLA compile", aj["compile_s"])
    row("first run", aj["first_run_s"])
    row("first call (lower + compile + run)", first_call_s, base_first_s)
    row(f"steady state, best of {len(steady)}/{len(base_steady)}", min(steady),
        min(base_steady))
    row("steady state, median", statistics.median(steady), statistics.median(base_steady))
    row("steady state per load (best)", min(steady) / len(FORCES),
        min(base_steady) / len(FORCES))
    return 0 if agree and converged else 1


if __name__ == "__main__":
    raise SystemExit(main())
