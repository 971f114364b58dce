"""Benchmark: Theodorsen (p-k) and Wagner flutter of 16 wings (case 1, μ 20–60) in one
``jax.vmap`` against a loop of single aerojax calls, in the same run: batched must be no
slower per wing than the loop, and equal to it.

    python benchmarks/batched_unsteady.py [--wings 16] [--repeats 3]
"""

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np

import aerojax as aj


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wings", type=int, default=16)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    base = aj.paper_wing_parameters(1)
    mus = np.linspace(20, 60, args.wings)
    for aero in ("theodorsen", "wagner"):
        batched = jax.jit(jax.vmap(lambda m: aj.flutter(base.replace(mu=m), aero=aero).speed),
                          compiler_options=aj.compiler_options())
        t = time.perf_counter()
        values = np.asarray(batched(jnp.asarray(mus)))
        first = time.perf_counter() - t
        warm = []
        for _ in range(args.repeats):
            t = time.perf_counter()
            batched(jnp.asarray(mus)).block_until_ready()
            warm.append(time.perf_counter() - t)
        aj.flutter(base.replace(mu=float(mus[0])), aero=aero)  # compile the single call
        t = time.perf_counter()
        single = np.array([float(aj.flutter(base.replace(mu=float(m)), aero=aero).speed)
                           for m in mus])
        loop = time.perf_counter() - t
        per = min(warm) / args.wings * 1e3
        print(f"{aero:10s} vmap {per:7.2f} ms/wing (compile+first {first:.1f} s)   loop of "
              f"single calls {loop / args.wings * 1e3:7.2f} ms/wing   ratio loop/vmap "
              f"{loop / min(warm):.2f}x   max |vmap/single - 1| "
              f"{np.max(np.abs(values / single - 1)):.1e}")


if __name__ == "__main__":
    main()
