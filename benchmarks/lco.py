"""Benchmark: nonlinear time response / LCO amplitude sweep, aerojax vs scipy.

Case 1 wing, 4-2-2 modes, 16 speeds from 1.0 to 1.15 U_F, 2 s of simulated time each from
the default disturbance (1 mm tip flap in flap mode 1, at rest), rtol = 1e-8,
atol = 1e-12, samples every 1e-4 s. Both solve the same model (docs/theory.md §1–§5) in the
same run:

* aerojax: ONE ``jax.vmap`` of :func:`aerojax.simulate` over the 16 speeds (diffrax
  Dopri8, PI step-size controller), jit-compiled. The first call (tracing + XLA
  compilation + run) is reported separately from steady state (median of repeats).
* baseline: a Python loop of ``scipy.integrate.solve_ivp(method="DOP853")`` on
  ``benchmarks/baseline_numpy.py``'s ``nonlinear_rhs`` (numpy, written from docs/theory.md
  without aerojax), one speed at a time, with ``t_eval`` on the same sample grid.

The tip flap / twist / lag amplitudes (half peak-to-peak over the last 0.1 s, peaks
refined by parabolas: :func:`aerojax.nonlinear.lco.half_peak_to_peak`) are compared between the two.
Physical tip deflections are compared (the baseline's bending modes are not normalized).

Run: ``python benchmarks/lco.py [--repeats N] [--t-end S]``. Timings on a shared machine
are inflated by whatever else runs on it.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # 16x16 matrices: BLAS threads only spin

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
import scipy.integrate  # noqa: E402

import aerojax  # noqa: E402  (float64 before any JAX computation)
from aerojax.nonlinear.lco import half_peak_to_peak  # noqa: E402
from aerojax.nonlinear.response import simulate, tip_flap_state  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import baseline_numpy as bl  # noqa: E402

MODES = (4, 2, 2)
RTOL, ATOL, DT, WINDOW = 1e-8, 1e-12, 1e-4, 0.1


def baseline_sweep(params, speeds, t_end):
    """Loop of solve_ivp(DOP853); returns tip (flap, twist, lag) histories (s, 3, p)."""
    nf, nt, nl = MODES
    n = nf + nt + nl
    shapes = np.zeros((3, n))
    shapes[0, :nf] = bl.bending_modes(np.ones(1), nf)[0]
    shapes[1, nf:nf + nt] = bl.torsion_modes(np.ones(1), nt)[0]
    shapes[2, nf + nt:] = bl.bending_modes(np.ones(1), nl)[0]
    y0 = np.zeros(2 * n)
    y0[0] = 1e-3 / shapes[0, 0]
    t_eval = np.linspace(0.0, t_end, int(round(t_end / DT)) + 1)
    out = []
    for u in speeds:
        sol = scipy.integrate.solve_ivp(bl.nonlinear_rhs(params, float(u), MODES),
                                        (0.0, t_end), y0, method="DOP853", t_eval=t_eval,
                                        rtol=RTOL, atol=ATOL)
        out.append(shapes @ sol.y[:n])
    return np.stack(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="timed repeats (median)")
    ap.add_argument("--t-end", type=float, default=2.0, help="simulated time per speed [s]")
    args = ap.parse_args(argv)
    t_end = args.t_end
    n_save = int(round(t_end / DT)) + 1
    print(f"jax {jax.__version__} on {jax.devices()[0].platform}; {os.cpu_count()} CPUs; "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')!r}")

    wing = aerojax.paper_wing(1)
    u_f = float(aerojax.flutter(wing, MODES).speed)
    ratios = np.linspace(1.0, 1.15, 16)
    speeds = ratios * u_f
    print(f"case 1, modes 4-2-2, U_F = {u_f:.4f} m/s; 16 speeds {ratios[0]:.2f}-"
          f"{ratios[-1]:.2f} U_F; {t_end} s each; rtol {RTOL}, atol {ATOL}")

    y0 = tip_flap_state(MODES)
    run = jax.jit(jax.vmap(lambda u: simulate(wing, u, MODES, t_end=t_end, y0=y0,
                                              n_save=n_save, rtol=RTOL, atol=ATOL)))
    speeds_j = jnp.asarray(speeds)
    t0 = time.perf_counter()
    res = jax.block_until_ready(run(speeds_j))
    first = time.perf_counter() - t0
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        res = jax.block_until_ready(run(speeds_j))
        times.append(time.perf_counter() - t0)
    steady = statistics.median(times)
    print(f"aerojax: first call (compile + run) {first:.2f} s; compile ≈ {first - steady:.2f} s;"
          f" steady state {steady:.3f} s (median of {args.repeats}: "
          + ", ".join(f"{t:.3f}" for t in times) + ")")
    print(f"aerojax: steps per speed {np.asarray(res.n_steps).min()}-"
          f"{np.asarray(res.n_steps).max()}, statuses {set(np.asarray(res.status).tolist())}")

    params = bl.paper_case(1)
    t0 = time.perf_counter()
    tips_bl = baseline_sweep(params, speeds, t_end)
    base = time.perf_counter() - t0
    print(f"scipy solve_ivp(DOP853) loop: {base:.2f} s")
    print(f"speed-up (steady state): {base / steady:.1f}x; including compile: "
          f"{base / first:.1f}x")

    k = int(round(WINDOW / DT)) + 1
    amp_ax = np.asarray(half_peak_to_peak(jnp.moveaxis(res.tip[:, :, -k:], -1, 0)))  # (s, 3)
    amp_bl = np.asarray(half_peak_to_peak(jnp.moveaxis(jnp.asarray(tips_bl[:, :, -k:]), -1, 0)))
    rel = np.abs(amp_ax - amp_bl) / np.abs(amp_bl)
    print("U/U_F   tip flap [mm]  twist [deg]  lag [mm]     rel. diff (flap, twist, lag)")
    for i, r in enumerate(ratios):
        print(f"{r:.3f}  {amp_ax[i, 0] * 1e3:11.5f}  {np.degrees(amp_ax[i, 1]):10.5f}  "
              f"{amp_ax[i, 2] * 1e3:10.6f}   {rel[i, 0]:.1e} {rel[i, 1]:.1e} {rel[i, 2]:.1e}")
    print(f"max relative amplitude difference aerojax vs scipy: {rel.max():.2e} "
          f"({'within' if rel.max() <= 1e-4 else 'OUTSIDE'} 1e-4)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
