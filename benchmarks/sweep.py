"""Benchmark: the Fig. 33(a) sweep (μ ∈ [20, 60] × a_h ∈ [−0.5, 0.5], 41 × 41 = 1681
wings, case 1, 4-2-2 modes) with aerojax versus a loop over the numpy/scipy baseline
(``benchmarks/baseline_numpy.py``), in the same run.

aerojax uses its default (Routh–Hurwitz, pure-JAX) flutter search; the baseline scans
max Re λ from scipy eigenvalues on 40 speeds, then brentq. Prints JIT compile time
separately from steady-state time, and the ratios:
aerojax vs baseline loop (goal ≥ 30×), ms per wing (goal ≤ 1 ms), and value-and-gradient
of U_F w.r.t. (μ, a_h, x_α) vs value alone (goal ≤ 2×).

    /work/venv/bin/python benchmarks/sweep.py [--n 41] [--baseline-every 1]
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
from aerojax.sweep import sweep  # noqa: E402


def _timed(fn, repeats=3):
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        jax.block_until_ready(fn())
        best = min(best, time.perf_counter() - t)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=41, help="points per axis (41 = Fig. 33(a))")
    ap.add_argument("--baseline-every", type=int, default=1,
                    help="time the baseline on every k-th wing only (scaled up)")
    args = ap.parse_args()
    mus, ahs = np.linspace(20, 60, args.n), np.linspace(-0.5, 0.5, args.n)
    M, A = (x.ravel() for x in np.meshgrid(mus, ahs, indexing="ij"))
    n = M.size
    wing = aj.paper_wing_parameters(1).replace(name="bench")
    modes = (4, 2, 2)
    print(f"Fig. 33(a) grid: {args.n}×{args.n} = {n} wings, modes {modes}, "
          f"devices {jax.devices()}")

    def speed(p):
        return aj.flutter(wing.replace(mu=p[0], a_h=p[1], x_alpha=p[2]), modes).speed

    P = jnp.stack([jnp.asarray(M), jnp.asarray(A), jnp.full(n, 0.22)], -1)
    value = jax.jit(jax.vmap(speed))
    value_grad = jax.jit(jax.vmap(jax.value_and_grad(speed)))
    for name, fn in [("value", value), ("value+grad(3)", value_grad)]:
        t = time.perf_counter()
        jax.block_until_ready(fn(P))
        print(f"aerojax {name:14s} compile+first run {time.perf_counter() - t:8.3f} s")
    t_val = _timed(lambda: value(P))
    t_grad = _timed(lambda: value_grad(P))
    t = time.perf_counter()
    sweep(wing, {"mu": mus, "a_h": ahs}, modes, progress=False)
    t_sweep_first = time.perf_counter() - t
    t_sweep = _timed(lambda: sweep(wing, {"mu": mus, "a_h": ahs}, modes, progress=False).speed,
                     repeats=2)

    params = base_np.paper_case(1)
    idx = np.arange(0, n, args.baseline_every)
    t = time.perf_counter()
    ref = np.array([base_np.flutter_speed({**params, "mu": M[i], "a_h": A[i]}, modes)[0]
                    for i in idx])
    t_base = (time.perf_counter() - t) * n / len(idx)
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

    print(f"baseline numpy/scipy loop       {t_base:8.3f} s  ({t_base / n * 1e3:.3f} ms/wing"
          f"{'' if args.baseline_every == 1 else f', timed on {len(idx)} wings, scaled'})")
    print(f"aerojax flutter value (vmap)    {t_val:8.3f} s  ({t_val / n * 1e3:.3f} ms/wing)")
    print(f"aerojax value+grad(mu,a_h,x_a)  {t_grad:8.3f} s  ({t_grad / n * 1e3:.3f} ms/wing)")
    print(f"aerojax sweep() API (+diverg.)  {t_sweep:8.3f} s  ({t_sweep / n * 1e3:.3f} ms/wing;"
          f" first call incl. compile {t_sweep_first:.3f} s)")
    print(f"ratio baseline / aerojax value  {t_base / t_val:8.1f}x   (goal >= 30x)")
    print(f"ratio baseline / aerojax sweep  {t_base / t_sweep:8.1f}x")
    print(f"ratio value+grad / value        {t_grad / t_val:8.2f}x   (goal <= 2x)")
    print(f"max |U_F aerojax / U_F baseline - 1| over {ok.sum() - differ.size} wings: "
          f"{rel:.2e}")
    print(f"{differ.size} wings differ by > 1e-8: the baseline's 40-point grid stepped over a "
          f"narrow crossing; its 800-point grid agrees with aerojax to {rel_fine:.2e}")


if __name__ == "__main__":
    main()
