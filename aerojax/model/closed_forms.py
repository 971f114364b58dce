"""Classic frequency equations of uniform cantilevers with a tip body (docs/theory.md §11.2,
§11.4), solved with numpy (sign-change bracketing, then bisection to 1e-14): the references
of ``aerojax validate``'s tip-mass and tip-inertia rows
(:mod:`aerojax.studies.validation`).

* :func:`tip_mass_flap_betas`: a uniform beam (EI, m per length, span L) clamped at the root
  with a point mass M at the free end, ``ω = β² √(EI/(m L⁴))``;
* :func:`tip_inertia_torsion_betas`: a uniform shaft (GJ, I_α per length) clamped at the root
  with a rigid disc of polar inertia I_tip at the free end, ``ω = (β/L) √(GJ/I_α)``.
"""

from __future__ import annotations

import math

import numpy as np

from aerojax.core.errors import AerojaxInputError, real_array

#: Relative width of the final bracket of every root [-].
ROOT_RTOL = 1e-14
#: Largest tip-mass ratio M/(mL) accepted: beyond it the first root falls below the scan step.
MAX_MASS_RATIO = 1e6
_SCAN_STEP = math.pi / 400


def _number(name: str, value) -> float:
    """``value`` as a float (a real scalar), else :class:`AerojaxInputError` naming ``name``."""
    arr = real_array(name, value)
    if arr.ndim:
        raise AerojaxInputError(f"{name} = {value!r} is not allowed: it must be one number")
    return float(arr)


def _count(n) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= 100:
        raise AerojaxInputError(f"n = {n!r} is not allowed: it must be an integer in [1, 100]")
    return int(n)


def _bisect(fn, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Roots of ``fn`` (vectorized) in brackets ``[lo, hi]`` where it changes sign, to a
    relative bracket width of :data:`ROOT_RTOL`."""
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    f_lo = fn(lo)
    for _ in range(200):
        if np.all(hi - lo <= ROOT_RTOL * np.abs(hi)):
            break
        mid = 0.5 * (lo + hi)
        f_mid = fn(mid)
        left = np.sign(f_mid) == np.sign(f_lo)
        lo, f_lo = np.where(left, mid, lo), np.where(left, f_mid, f_lo)
        hi = np.where(left, hi, mid)
    return 0.5 * (lo + hi)


def tip_mass_flap_equation(beta, mass_ratio: float):
    """``1 + cos β cosh β + r β (cos β sinh β − sin β cosh β)``, divided by ``cosh β`` (the
    same roots, bounded), ``r = M/(mL)`` [-]."""
    beta = np.asarray(beta, dtype=float)
    return (1.0 / np.cosh(beta) + np.cos(beta)
            + mass_ratio * beta * (np.cos(beta) * np.tanh(beta) - np.sin(beta)))


def tip_mass_flap_betas(mass_ratio: float, n: int = 2) -> np.ndarray:
    """First ``n`` roots β [-] of the tip-mass cantilever's frequency equation

        1 + cos β cosh β + (M/mL) β (cos β sinh β − sin β cosh β) = 0

    (no rotary inertia of the mass). Consecutive roots are about π apart, so a scan with
    step π/400 brackets each; ``mass_ratio = 0`` gives the clamped–free roots 1.8751040687,
    4.6940911330, …

    Args:
        mass_ratio: M/(mL) [-], in [0, 1e6].
        n: number of roots, 1 to 100.
    """
    r = _number("mass_ratio", mass_ratio)
    if not 0.0 <= r <= MAX_MASS_RATIO:
        raise AerojaxInputError(f"mass_ratio = {mass_ratio!r} is not allowed: it must be a "
                                f"number in [0, {MAX_MASS_RATIO:g}] (M/(mL))")
    n = _count(n)
    grid = np.arange(1, round((n + 1) * math.pi / _SCAN_STEP) + 1) * _SCAN_STEP
    g = tip_mass_flap_equation(grid, r)
    idx = np.nonzero(np.sign(g[:-1]) != np.sign(g[1:]))[0][:n]
    return _bisect(lambda b: tip_mass_flap_equation(b, r), grid[idx], grid[idx + 1])


def tip_inertia_torsion_betas(inertia_ratio: float, n: int = 2) -> np.ndarray:
    """First ``n`` roots β [-] of ``β tan β = I_α L / I_tip`` (a shaft with a tip disc),
    solved as ``β sin β − q cos β = 0`` (no poles): the k-th root (k = 0, 1, …) lies in
    ``[kπ, (k + ½)π]``; ``inertia_ratio = inf`` (no disc) gives ``(k + ½)π``.

    Args:
        inertia_ratio: q = I_α L / I_tip [-], > 0.
        n: number of roots, 1 to 100.
    """
    q = _number("inertia_ratio", inertia_ratio)
    if not q > 0.0:
        raise AerojaxInputError(f"inertia_ratio = {inertia_ratio!r} is not allowed: it must "
                                "be a number > 0 (I_alpha L / I_tip)")
    k = np.arange(_count(n), dtype=float)
    if math.isinf(q):
        return (k + 0.5) * math.pi
    return _bisect(lambda b: b * np.sin(b) - q * np.cos(b), k * math.pi, (k + 0.5) * math.pi)
