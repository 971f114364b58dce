"""Theodorsen's lift-deficiency function C(k), in pure JAX float64, loop-free.

For harmonic motion ``e^{iωt}`` at reduced frequency ``k = ωb/U`` the circulatory part of
the thin-airfoil loads (docs/theory.md §5.1, where C = 1) carries the factor

    C(k) = H₁⁽²⁾(k) / (H₁⁽²⁾(k) + i H₀⁽²⁾(k)),   H_ν⁽²⁾ = J_ν − i Y_ν

(Theodorsen 1935, NACA Report 496; Bisplinghoff, Ashley & Halfman §5-6). C(0) = 1 (the
quasi-steady limit), C(∞) = ½ (docs/theory.md §5.3).

:func:`theodorsen` is jit-, vmap- and grad-able and has no loop:

* ``k ≤ 25``: a piecewise Chebyshev interpolant of C in ``t = ln k`` (:data:`_PIECES`
  pieces of unit width down to k ≈ 6e-15, degree :data:`_DEGREE`; C is analytic in t
  within π/2 of the real axis, so the pieces converge geometrically), built once per
  process from the exact Bessel functions at its nodes (:func:`bessel_j0_j1_y0_y1`);
* ``k > 25``: Hankel's asymptotic expansion (A&S 9.2.5–9.2.10) with
  :data:`_ASYMPTOTIC_TERMS` terms, in which the oscillating factor cancels.

Both agree with ``scipy.special`` to ~2e-15 (``tests/test_unsteady.py``). The
interpolant replaced a 90-step backward recurrence evaluated at every use: the root count
evaluates C at hundreds of frequencies per speed (docs/theory.md §6.9), and the recurrence
was half of its run time.
"""

import functools

import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Complex, Float

#: Backward-recurrence start index (even); resolves J_n to full precision for k ≤ 25.
_MILLER_START = 90
#: Above this argument the asymptotic expansion is used.
_SWITCH = 25.0
_ASYMPTOTIC_TERMS = 26
_EULER_GAMMA = 0.57721566490153286061
#: The interpolant: unit-width pieces in t = ln k ending at ln 25, of this degree
#: (2e-15 against scipy; degree 12 gives 3e-14).
_PIECES = 36
_DEGREE = 14
_T_TOP = float(np.log(_SWITCH))
_T_BOTTOM = _T_TOP - _PIECES


def bessel_j0_j1_y0_y1(x):
    """``(J₀(x), J₁(x), Y₀(x), Y₁(x))`` for real 0 < x ≤ 25 (numpy, float64, ~1e-15):
    Miller's backward recurrence ``J_{n−1} = (2n/x) J_n − J_{n+1}`` from
    n = :data:`_MILLER_START`, normalized by ``J₀ + 2ΣJ_{2n} = 1`` and rescaled at every
    step; Y₀ and Y₁ from the Neumann series (A&S 9.1.88 and its derivative)

        Y₀ = (2/π)[(ln(x/2)+γ) J₀ − 2 Σ (−1)ⁿ J_{2n}/n]
        Y₁ = (2/π)[(ln(x/2)+γ) J₁ − J₀/x + Σ (−1)ⁿ (J_{2n−1} − J_{2n+1})/n]

    accumulated in the same sweep. What the interpolant of :func:`theodorsen` is built
    from."""
    x = np.asarray(x, dtype=np.float64)
    j_up, j_n = np.zeros_like(x), np.full_like(x, 1e-30)
    norm, s0, s1 = np.zeros_like(x), np.zeros_like(x), np.zeros_like(x)
    for n in range(_MILLER_START, 0, -1):
        j_down = 2.0 * n / x * j_n - j_up  # J_{n−1}, all scaled by a common factor
        m = n - 1
        if m > 0 and m % 2 == 0:
            norm = norm + 2.0 * j_down
            s0 = s0 + (-1.0) ** (m // 2) * j_down / (m // 2)
        elif m % 2 == 1:  # J_m enters Y₁ as (−1)^p/p for m = 2p−1, −(−1)^p/p for m = 2p+1
            p_lo, p_hi = (m + 1) // 2, (m - 1) // 2
            weight = (-1.0) ** p_lo / p_lo - ((-1.0) ** p_hi / p_hi if p_hi >= 1 else 0.0)
            s1 = s1 + weight * j_down
        scale = np.maximum(np.abs(j_down), np.abs(j_n))
        j_up, j_n, norm, s0, s1 = j_n / scale, j_down / scale, norm / scale, s0 / scale, s1 / scale
    j1, j0 = j_up, j_n
    norm = norm + j0
    j0, j1, s0, s1 = j0 / norm, j1 / norm, s0 / norm, s1 / norm
    log_term = np.log(x / 2) + _EULER_GAMMA
    y0 = 2 / np.pi * (log_term * j0 - 2.0 * s0)
    y1 = 2 / np.pi * (log_term * j1 - j0 / x + s1)
    return j0, j1, y0, y1


def _exact_small(k):
    """C(k) for 0 < k ≤ 25 from the Bessel functions (numpy)."""
    j0, j1, y0, y1 = bessel_j0_j1_y0_y1(k)
    h0, h1 = j0 - 1j * y0, j1 - 1j * y1
    return h1 / (h1 + 1j * h0)


#: Trapezoidal nodes of the integrals of :func:`_laplace_exact`, and the exponent at
#: which they are cut (e^{−40}: below rounding).
_LAPLACE_NODES = 64
_LAPLACE_CUT = 40.0


def _laplace_exact(s):
    """``K₁(s)/(K₀(s) + K₁(s))`` for s > 0 (numpy): ``e^s K_ν(s) = ∫₀^∞ e^{−s(cosh t − 1)}
    cosh νt dt`` by the trapezoidal rule on :data:`_LAPLACE_NODES` nodes up to
    ``s(cosh T − 1) = 40`` (the integrand is analytic in the strip |Im t| < π/2: the rule
    converges geometrically, ~1e-15)."""
    s = np.asarray(s, dtype=np.float64)
    top = np.arccosh(1.0 + _LAPLACE_CUT / s)
    t = top[..., None] * np.linspace(0.0, 1.0, _LAPLACE_NODES + 1)
    w = np.exp(-s[..., None] * (np.cosh(t) - 1.0))
    w[..., 0] *= 0.5
    w[..., -1] *= 0.5
    k0, k1 = np.sum(w, axis=-1), np.sum(w * np.cosh(t), axis=-1)
    return k1 / (k0 + k1)


@functools.cache
def _chebyshev_table(laplace: bool) -> np.ndarray:
    """Chebyshev coefficients of C on each piece of t = ln k (or of the continued C on
    t = ln s), ``(_PIECES, _DEGREE + 1)``: interpolation at the Chebyshev points of the
    first kind."""
    nodes = np.cos(np.pi * (np.arange(_DEGREE + 1) + 0.5) / (_DEGREE + 1))
    t = _T_BOTTOM + np.arange(_PIECES)[:, None] + (nodes + 1) / 2
    values = (_laplace_exact if laplace else _exact_small)(np.exp(t))
    vander = np.polynomial.chebyshev.chebvander(nodes, _DEGREE)
    return np.linalg.solve(vander, values.T).T


def _interpolated(x, laplace):
    """The table of :func:`_chebyshev_table` at 0 < x ≤ 25 (Clenshaw's recurrence,
    unrolled: no loop); ``laplace`` a bool, or an array that picks the table per x."""
    t = jnp.log(x)
    piece = jnp.clip(jnp.floor(t - _T_BOTTOM), 0, _PIECES - 1).astype(jnp.int32)
    u = 2.0 * (t - _T_BOTTOM - piece) - 1.0
    if isinstance(laplace, bool):
        coefficients = jnp.asarray(_chebyshev_table(laplace))[piece]  # (..., _DEGREE + 1)
    else:
        tables = jnp.stack([jnp.asarray(_chebyshev_table(False)),
                            jnp.asarray(_chebyshev_table(True)) + 0j])
        coefficients = tables[laplace.astype(jnp.int32), piece]
    b1 = b2 = jnp.zeros_like(coefficients[..., 0])
    for j in range(_DEGREE, 0, -1):
        b1, b2 = coefficients[..., j] + 2.0 * u * b1 - b2, b1
    return coefficients[..., 0] + u * b1 - b2


def _asymptotic_coefficients(nu: int) -> np.ndarray:
    """``c_m = Π_{j ≤ m} (4ν² − (2j − 1)²)/(8j)``, m < :data:`_ASYMPTOTIC_TERMS`: Hankel's
    expansions (A&S 9.2.5–9.2.10, 9.7.2) are ``H_ν⁽²⁾(x) ∝ Σ c_m (−i/x)^m`` and
    ``K_ν(s) ∝ Σ c_m s^{−m}``, with the same prefactor for ν = 0 and 1 up to a factor that
    cancels from C."""
    j = np.arange(1, _ASYMPTOTIC_TERMS)
    return np.concatenate([[1.0], np.cumprod((4.0 * nu * nu - (2 * j - 1) ** 2) / (8.0 * j))])


def _far(w):
    """C from the asymptotic series at ``w = −i/k`` (w = 1/s on the real axis):
    ``S₁(w)/(S₁(w) + S₀(w))``, ``S_ν(w) = Σ c_m w^m`` by Horner (no loop)."""
    sums = []
    for nu in (0, 1):
        total = jnp.zeros_like(w)
        for c in _asymptotic_coefficients(nu)[::-1]:
            total = total * w + c
        sums.append(total)
    return sums[1] / (sums[1] + sums[0])


#: Below this reduced frequency C(k) = 1 − (π/2 + ...)k is replaced by its limit 1.
_K_ZERO = 1e-14


def _lift_deficiency(x, laplace):
    """C at real x ≥ 0: the interpolant up to :data:`_SWITCH`, the asymptotic series at
    w = −i/x (x = k) or w = 1/x (x = s, ``laplace``) above, 1 below :data:`_K_ZERO`.
    ``laplace``: a bool, or a boolean array (one evaluation for both kinds, complex)."""
    x = jnp.asarray(x, dtype=jnp.float64)
    zero = x < _K_ZERO
    xs = jnp.where(zero, 1.0, x)
    small = xs <= _SWITCH
    near = _interpolated(jnp.where(small, xs, _SWITCH), laplace)
    large = jnp.where(small, 2 * _SWITCH, xs)
    if isinstance(laplace, bool):
        far = _far(1.0 / large).real if laplace else _far(-1j / large)
    else:  # w real on the real axis: the series is real there
        far = _far(jnp.where(laplace, 1.0, -1j) / large)
    return jnp.where(zero, 1.0, jnp.where(small, near, far))


def theodorsen(k: Float[Array, "..."]) -> Complex[Array, "..."]:
    """Theodorsen's function ``C(k) = F + iG`` for real reduced frequency k ≥ 0.

    Sign convention: motion ``e^{+iωt}``, for which G ≤ 0 (e.g. C(0.1) ≈ 0.832 − 0.172i).
    ``k = ωb/U`` with b the semi-chord. Differentiable in k.
    """
    return _lift_deficiency(k, laplace=False)


def theodorsen_laplace(s: Float[Array, "..."]) -> Float[Array, "..."]:
    """Theodorsen's function continued to a real, positive Laplace variable
    ``s = pb/U`` (p real > 0, i.e. k = −is): ``C = K₁(s)/(K₀(s) + K₁(s))``, real, 1 at
    s = 0 and ½ as s → ∞ — the factor on the positive real axis, where the divergence-type
    roots of the flutter determinant lie. Loop-free, as :func:`theodorsen`: a Chebyshev
    interpolant in ln s for s ≤ 25 (built from an integral representation), the
    asymptotic series above; ~1e-15."""
    return _lift_deficiency(s, laplace=True)


def theodorsen_either(x: Float[Array, "..."], real) -> Complex[Array, "..."]:
    """:func:`theodorsen_laplace` of x where ``real`` (a boolean array), :func:`theodorsen`
    of x elsewhere, in one evaluation (the root count samples both axes at once)."""
    return _lift_deficiency(x, jnp.asarray(real, dtype=bool))


#: R.T. Jones' coefficients (ψ₁, ψ₂) and exponents (ε₁, ε₂) of Wagner's function
#: (docs/theory.md §5.4); the Wagner state space (:mod:`aerojax.aero.wagner`) uses the same.
JONES_PSI = (0.165, 0.335)
JONES_EPS = (0.0455, 0.3)


def jones_approximation(k: Float[Array, "..."], psi=JONES_PSI,
                        eps=JONES_EPS) -> Complex[Array, "..."]:
    """C(k) of R.T. Jones' two-lag Wagner approximation, ``1 − Σ ψ_j ik/(ik + ε_j)``.

    The frequency-domain image of :mod:`aerojax.aero.wagner`'s indicial function
    ``φ(s) = 1 − ψ₁e^{−ε₁s} − ψ₂e^{−ε₂s}``.
    """
    k = jnp.asarray(k, dtype=jnp.float64)
    ik = 1j * k
    return 1.0 - sum(p * ik / (ik + e) for p, e in zip(psi, eps))
