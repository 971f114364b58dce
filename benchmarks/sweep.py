"""Benchmark: the Fig. 33(a) sweep (μ ∈ [20, 60] × a_h ∈ [−0.5, 0.5], 41 × 41 = 1681
wings, case 1, 4-2-2 modes) with aerojax versus a loop over the numpy/scipy baseline
(``benchmarks/baseline_numpy.py``), in the same run.

aerojax uses its default (Routh–Hurwitz, pure-JAX) flutter search; the baseline scans
max Re λ from scipy eigenvalues on 40 speeds, then brentq. Prints JIT compile time
separately from steady-state time (the jobs interleaved over ``--repeats`` rounds; median
and best), and the ratios:
aerojax vs baseline loop (goal ≥ 30×), ms per wing (goal ≤ 1 ms), and value-and-gradient
of U_F w.r.t. (μ, a_h, x_α) vs value alone (goal ≤ 2×).

    python benchmarks/sweep.py [--n 41] [--baseline-every 1] [--repeats 5]
"""

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))

import baseline_numpy as base_np  # noqa: E402
import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

import aerojax as aj  # noqa: E402  (float64 first)
from aerojax.studies.sweep import sweep  # noqa: E402


def _seconds(fn):
    t = time.perf_counter()
    jax.block_until_ready(fn())
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=41, help="points per axis (41 = Fig. 33(a))")
    ap.add_argument("--baseline-every", type=int, default=1,
                    help="time the baseline on every k-th wing only (scaled up)")
    ap.add_argument("--repeats", type=int, default=5,
                    help="interleaved repeats of every timed job (median and best reported)")
    args = ap.parse_args()
    mus, ahs = np.linspace(20, 60, args.n), np.linspace(-0.5, 0.5, args.n)
    M, A = (x.ravel() for x in np.meshgrid(mus, ahs, indexing="ij"))
    n = M.size
    wing = aj.paper_wing_parameters(1).replace(name="bench")
    modes = (4, 2, 2)
    print(f"Fig. 33(a) grid: {args.n}×{args.n} = {n} wings, modes {modes}, "
          f"devices {jax.devices()}, compiler options {aj.compiler_options()}")

    def speed(p):
        return aj.flutter(wing.replace(mu=p[0], a_h=p[1], x_alpha=p[2]), modes).speed

    P = jnp.stack([jnp.asarray(M), jnp.asarray(A), jnp.full(n, 0.22)], -1)
    # aerojax's recommended compiler options for user-level jit (see aerojax/core/compile.py)
    options = aj.compiler_options()
    value = jax.jit(jax.vmap(speed), compiler_options=options)
    value_grad = jax.jit(jax.vmap(jax.value_and_grad(speed)), compiler_options=options)
    for name, fn in [("value", value), ("value+grad(3)", value_grad)]:
        t = time.perf_counter()
        jax.block_until_ready(fn(P))
        print(f"aerojax {name:14s} compile+first run {time.perf_counter() - t:8.3f} s")
    params = base_np.paper_case(1)
    idx = np.arange(0, n, args.baseline_every)

    def baseline():
        return np.array([base_np.flutter_speed({**params, "mu": M[i], "a_h": A[i]}, modes)[0]
                         for i in idx])

    t = time.perf_counter()
    sweep(wing, {"mu": mus, "a_h": ahs}, modes, progress=False)
    t_sweep_first = time.perf_counter() - t
    ref = baseline()  # warm-up of the baseline (and its results)
    # the machine is shared: every job runs once per round, rounds interleaved, so that a
    # slow spell affects all of them alike; median and best over the rounds
    jobs = {"value": lambda: value(P), "grad": lambda: value_grad(P),
            "sweep": lambda: sweep(wing, {"mu": mus, "a_h": ahs}, modes, progress=False).speed,
            "baseline": baseline}
    times = {k: [] for k in jobs}
    for _ in range(args.repeats):
        for k, fn in jobs.items():
            times[k].append(_seconds(fn))
    times["baseline"] = [x * n / len(idx) for x in times["baseline"]]
    med = {k: float(np.median(v)) for k, v in times.items()}
    best = {k: float(np.min(v)) for k, v in times.items()}
    ours = np.asarray(value(P))[idx]
    ok = np.isfinite(ref) & np.isfinite(ours)
    rel_all = np.abs(ours[ok] / ref[ok] - 1)
    # where they differ, re-run the baseline on a 20× finer grid: a narrow "hump" crossing
    # that its 40-point grid stepped over (aerojax's Routh search detects those)
    differ = idx[ok][rel_all > 1e-8]
    fine = np.array([base_np.flutter_speed({**params, "mu": M[i], "a_h": A[i]}, modes,
                                           n_grid=800)[0] for i in differ])
    rel_fine = (np.max(np.abs(np.asarray(value(P))[differ] / fine - 1)) if differ.size
                else 0.0)
    rel = np.max(np.delete(rel_all, np.nonzero(rel_all > 1e-8)[0]), initial=0.0)

    scaled = '' if args.baseline_every == 1 else f", timed on {len(idx)} wings, scaled"
    print(f"{args.repeats} interleaved rounds; per job: median (best) seconds for all {n} wings")

    def line(label, k, note=""):
        print(f"{label:31s} {med[k]:8.3f} s ({best[k]:.3f})  {med[k] / n * 1e3:.3f} ms/wing"
              f" ({best[k] / n * 1e3:.3f}){note}")

    line("baseline numpy/scipy loop", "baseline", scaled)
    line("aerojax flutter value (vmap)", "value")
    line("aerojax value+grad(mu,a_h,x_a)", "grad")
    line("aerojax sweep() API (+diverg.)", "sweep",
         f"; first call incl. compile {t_sweep_first:.3f} s")
    for label, num, den, goal in [("baseline / aerojax value", "baseline", "value", ">= 30x"),
                                  ("baseline / aerojax sweep", "baseline", "sweep", ""),
                                  ("value+grad / value", "grad", "value", "<= 2x")]:
        print(f"ratio {label:26s} {med[num] / med[den]:6.1f}x median, "
              f"{best[num] / best[den]:6.1f}x best" + (f"   (goal {goal})" if goal else ""))
    print(f"max |U_F aerojax / U_F baseline - 1| over {ok.sum() - differ.size} wings: "
          f"{rel:.2e}")
    print(f"{differ.size} wings differ by > 1e-8: the baseline's 40-point grid stepped over a "
          f"narrow crossing; its 800-point grid agrees with aerojax to {rel_fine:.2e}")


if __name__ == "__main__":
    main()
