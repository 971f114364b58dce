"""Benchmark: Theodorsen p-k flutter of the Goland wing (4-2 modes), aerojax vs numpy/scipy.

Both solve the same model (strip theory, exact Theodorsen C(k), docs/theory.md §9.6) in the same
run:

* aerojax: ``aerojax.flutter(goland, (4, 2, 1), aero="theodorsen")`` — the Wagner model's
  certified crossing continued to Theodorsen's matched point det Z(U, iω) = 0 by Newton
  (docs/theory.md §6.6), then certified by counting the unstable roots of the exact
  Theodorsen system at three speeds (argument principle, docs/theory.md §6.9; its own
  program). The first call (trace + XLA compilation + run) is timed separately; steady
  state is the median of repeated calls.
* baseline: the same p-k written here in numpy/scipy from the textbook Theodorsen loads
  (``scipy.special.hankel2``, ``scipy.linalg.eigvals``, ``scipy.optimize.brentq`` to
  1e-12), on the mode integrals of ``benchmarks/baseline_numpy.py`` (written without
  aerojax).

Run: ``python benchmarks/pk_flutter.py [--repeats N]``. Timings on a shared machine are
inflated by whatever else runs on it.
"""

from __future__ import annotations

import argparse
import math
import os
import pathlib
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # see benchmarks/flutter_speed.py

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
import scipy.optimize  # noqa: E402
import scipy.special  # noqa: E402

import aerojax  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import baseline_numpy as bl  # noqa: E402

GOLAND = dict(L=6.096, b=0.9144, a=-0.34, x=0.2, m=35.71, I=8.64, EI=9.77e6, GJ=0.987e6,
              rho=1.225)
NF, NT = 4, 2


def theodorsen_c(k: float) -> complex:
    h0, h1 = scipy.special.hankel2(0, k), scipy.special.hankel2(1, k)
    return h1 / (h1 + 1j * h0)


def matrices(U: float, C: complex):
    """(M, Cd, K) on (W, Θ) with the circulatory lift multiplied by C."""
    p = GOLAND
    ints = bl.mode_integrals(NF, NT, 1)
    L, b, a, rho = p["L"], p["b"], p["a"], p["rho"]
    q = math.pi * rho

    def galerkin(s):
        return L * np.block([[s[0, 0] * ints["ww"], s[0, 1] * ints["wt"]],
                             [s[1, 0] * ints["wt"].T, s[1, 1] * ints["tt"]]])

    # lift (up) and EA moment (nose up) per unit span; rows moved to the left-hand side
    lift = dict(acc=q * b**2 * np.array([1, -b * a]),
                vel=q * b**2 * U * np.array([0, 1])
                + 2 * q * U * b * C * np.array([1, b * (0.5 - a)]),
                dis=2 * q * U * b * C * np.array([0, U]))
    mom = dict(acc=q * b**2 * np.array([b * a, -b**2 * (1 / 8 + a**2)]),
               vel=-q * b**3 * U * (0.5 - a) * np.array([0, 1])
               + 2 * q * U * b**2 * (a + 0.5) * C * np.array([1, b * (0.5 - a)]),
               dis=2 * q * U * b**2 * (a + 0.5) * C * np.array([0, U]))
    s = p["m"] * p["x"] * b
    M = galerkin(np.array([[p["m"], s], [s, p["I"]]]) + np.array([lift["acc"], -mom["acc"]]))
    Cd = galerkin(np.array([lift["vel"], -mom["vel"]]))
    K = galerkin(np.array([lift["dis"], -mom["dis"]]))
    K[:NF, :NF] += p["EI"] / L**3 * ints["ww2"]
    K[NF:, NF:] += p["GJ"] / L * ints["tt1"]
    return M, Cd, K


def pk_roots(U: float, guess: np.ndarray, iterations: int = 40) -> np.ndarray:
    out = []
    for p in guess:
        for _ in range(iterations):
            k = abs(p.imag) * GOLAND["b"] / U
            lam = scipy.linalg.eigvals(bl.state_matrix(*matrices(U, theodorsen_c(k))))
            new = lam[np.argmin(np.abs(lam - p))]
            done = abs(abs(new.imag) - abs(p.imag)) * GOLAND["b"] / U <= 1e-9 * max(k, 1e-3)
            p = new
            if done:
                break
        out.append(p)
    return np.array(out)


def margin(p: np.ndarray) -> float:
    osc = p.imag > 1e-9 * np.abs(p)
    return float(np.max(p.real[osc]))


def baseline_flutter(u_max: float, n_grid: int = 48) -> tuple[float, float]:
    grid = np.linspace(1e-3 * u_max, u_max, n_grid)
    lam = scipy.linalg.eigvals(bl.state_matrix(*matrices(grid[0], 1.0)))
    p = lam[np.argsort(-lam.imag)[: NF + NT]]
    for u_lo, u_hi in zip(grid[:-1], grid[1:]):
        p_lo = p
        p = pk_roots(u_hi, p_lo)
        if margin(p) > 0:
            root = scipy.optimize.brentq(lambda u: margin(pk_roots(u, p_lo)), u_lo, u_hi,
                                         xtol=1e-12 * u_hi, rtol=1e-12)
            roots = pk_roots(root, p_lo)
            osc = np.where(roots.imag > 0, roots.real, -np.inf)
            return root, float(roots[np.argmax(osc)].imag)
    return math.inf, math.nan


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    wing = aerojax.goland_wing()
    u_max = 2.0 * float(wing.reference_speed())

    t0 = time.perf_counter()
    res = aerojax.flutter(wing, (NF, NT, 1), aero="theodorsen", u_max=u_max)
    res.speed.block_until_ready()
    first = time.perf_counter() - t0
    ub, wb = baseline_flutter(u_max)

    times = {"aerojax": [], "baseline": []}
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        res_j = aerojax.flutter(wing, (NF, NT, 1), aero="theodorsen", u_max=u_max)
        res_j.speed.block_until_ready()
        times["aerojax"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        baseline_flutter(u_max)
        times["baseline"].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}

    print("Goland wing, 4-2 modes, Theodorsen p-k "
          "(published strip theory: 137.2 m/s, 70.7 rad/s)")
    print(f"  aerojax  flutter {float(res.speed):.9f} m/s  {float(res.frequency):.6f} rad/s")
    print(f"  baseline flutter {ub:.9f} m/s  {wb:.6f} rad/s")
    print(f"  relative difference: speed {abs(float(res.speed) / ub - 1):.2e}, "
          f"frequency {abs(float(res.frequency) / wb - 1):.2e}")
    print(f"  aerojax first call (trace+compile+run): {first:.3f} s")
    print(f"  steady state, median of {args.repeats}: aerojax {med['aerojax']:.3f} s, "
          f"baseline {med['baseline']:.3f} s, baseline/aerojax = "
          f"{med['baseline'] / med['aerojax']:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
