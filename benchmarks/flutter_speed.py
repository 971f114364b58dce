"""Benchmark: flutter speed of the paper's case-1 wing (4-2-2), aerojax vs numpy/scipy.

Both solve the same model (docs/theory.md) in the same run:

* aerojax: ``aerojax.flutter`` (jit-compiled: eigenvalues on a 48-speed grid, vmapped,
  then Illinois refinement to 1e-12 relative). The first call is timed separately (it
  includes tracing and XLA compilation); steady state is the median of repeated calls on
  an already-built :class:`aerojax.Wing`. A batch of 64 wings with perturbed mass ratio μ
  is solved by ``jax.jit(jax.vmap(...))`` and reported per wing.
* baseline: ``benchmarks/baseline_numpy.py`` (numpy assembly, ``scipy.linalg.eigvals`` on a
  40-speed grid, ``scipy.optimize.brentq`` to 1e-13 relative), one wing at a time.

Run: ``python benchmarks/flutter_speed.py [--repeats N] [--batch B]``. The four timed
jobs are interleaved in each repeat; medians and best times are printed. OpenBLAS is
limited to one thread unless OPENBLAS_NUM_THREADS is set (see below).
Timings on a shared machine are inflated by whatever else runs on it.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import sys
import time
from functools import partial

# numpy's OpenBLAS threads spin after each call and, on a machine with few cores, steal
# time from XLA's threads (and the reverse), which made the medians of this benchmark
# jump by 5x between runs. Matrices here are 12x12, so one BLAS thread loses nothing.
# Set OPENBLAS_NUM_THREADS yourself to override (OPENBLAS_CORETYPE is left as it is).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

import aerojax  # noqa: E402  (enables float64 before any JAX computation)

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import baseline_numpy as bl  # noqa: E402

MODES = (4, 2, 2)


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _blas_summary() -> str:
    try:
        cfg = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        text = f"{cfg.get('name')} {cfg.get('version')}"
        detail = cfg.get("openblas configuration")
        if detail:
            text += f" ({detail})"
    except Exception as exc:  # pragma: no cover - numpy without dict config
        text = f"unknown ({exc})"
    return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15, help="timed repeats (median, best)")
    ap.add_argument("--batch", type=int, default=64, help="wings in the vmapped batch")
    args = ap.parse_args(argv)

    print(f"numpy {np.__version__} BLAS: {_blas_summary()}")
    print(f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE')!r}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')!r}; jax {jax.__version__} "
          f"on {jax.devices()[0].platform}; {os.cpu_count()} CPUs")

    wing = aerojax.paper_wing(1)
    params = bl.paper_case(1)

    nd = aerojax.paper_wing_parameters(1)
    mus = params["mu"] * (1.0 + 0.05 * np.linspace(-1.0, 1.0, args.batch))
    mus_j = jnp.asarray(mus)

    @partial(jax.jit, compiler_options=aerojax.compiler_options())
    def batch(mu):
        # vmapped over μ (±5 %), the other nondimensional parameters fixed (docs/theory.md §2.2)
        return jax.vmap(lambda m: aerojax.flutter(nd.replace(mu=m), modes=MODES).speed)(mu)

    # First calls: trace + compile + run.
    t0 = time.perf_counter()
    res = aerojax.flutter(wing, modes=MODES)
    res.speed.block_until_ready()
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    speeds_j = batch(mus_j).block_until_ready()
    batch_first = time.perf_counter() - t0
    uj, fj = float(res.speed), float(res.frequency_hz)
    ub, fb = bl.flutter_speed(params, MODES)
    speeds_b = np.array([bl.flutter_speed({**params, "mu": m}, MODES)[0] for m in mus])
    batch_err = float(np.max(np.abs(np.asarray(speeds_j) / speeds_b - 1.0)))

    # Steady state: the four measurements interleaved, so that each repeat sees the same
    # machine load (the CPUs may be shared); median and best of the repeats.
    jobs = {
        "single_aj": lambda: aerojax.flutter(wing, modes=MODES).speed.block_until_ready(),
        "single_bl": lambda: bl.flutter_speed(params, MODES),
        "batch_aj": lambda: batch(mus_j).block_until_ready(),
        "batch_bl": lambda: [bl.flutter_speed({**params, "mu": m}, MODES) for m in mus],
    }
    times = {k: [] for k in jobs}
    for _ in range(args.repeats):
        for key, fn in jobs.items():
            t0 = time.perf_counter()
            fn()
            times[key].append(time.perf_counter() - t0)
    per_wing = {k: 1.0 if k.startswith("single") else float(args.batch) for k in jobs}
    med = {k: statistics.median(v) / per_wing[k] for k, v in times.items()}
    best = {k: min(v) / per_wing[k] for k, v in times.items()}

    print()
    print("case-1 wing, modes 4-2-2 (paper Table 2: 102.271 m/s; text: ~83.75 Hz)")
    print(f"  aerojax  flutter {uj:.9f} m/s  {fj:.6f} Hz  status {res.status}")
    print(f"  baseline flutter {ub:.9f} m/s  {fb:.6f} Hz")
    print(f"  relative difference: speed {abs(uj / ub - 1):.2e}, frequency {abs(fj / fb - 1):.2e}")
    print()
    rows = [
        ("aerojax first call (trace+compile+run)", "single_aj", first),
        ("aerojax steady state, per wing", "single_aj", None),
        ("numpy/scipy baseline, per wing", "single_bl", None),
        (f"aerojax vmap x{args.batch} first call", "batch_aj", batch_first),
        (f"aerojax vmap x{args.batch}, per wing", "batch_aj", None),
        (f"baseline loop x{args.batch}, per wing", "batch_bl", None),
    ]
    print(f"  {'timing (s)':<40}{'median':>11}{'best':>11}"
          f"{'baseline/aerojax: median':>26}{'best':>8}")
    for name, key, once in rows:
        if once is not None:
            print(f"  {name:<40}{once:>11.3e}")
            continue
        ref = key.replace("_aj", "_bl")
        ratios = f"{med[ref] / med[key]:>25.2f}x{best[ref] / best[key]:>7.2f}x"
        print(f"  {name:<40}{med[key]:>11.3e}{best[key]:>11.3e}{ratios}")
    print(f"  ({args.repeats} interleaved repeats of each steady-state job)")
    print(f"  batch: max relative difference aerojax vs baseline over {args.batch} wings "
          f"(mu {mus[0]:.1f}..{mus[-1]:.1f}): {batch_err:.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
