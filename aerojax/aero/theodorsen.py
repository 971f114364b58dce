"""Theodorsen's lift-deficiency function C(k), exactly, in pure JAX float64.

For harmonic motion ``e^{iωt}`` at reduced frequency ``k = ωb/U`` the circulatory part of
the thin-airfoil loads (docs/theory.md §5.1, where C = 1) carries the factor

    C(k) = H₁⁽²⁾(k) / (H₁⁽²⁾(k) + i H₀⁽²⁾(k)),   H_ν⁽²⁾ = J_ν − i Y_ν

(Theodorsen 1935, NACA Report 496; Bisplinghoff, Ashley & Halfman §5-6). C(0) = 1 (the
quasi-steady limit), C(∞) = ½.

The Bessel functions are evaluated without scipy, so that C(k) is jit-, vmap- and
grad-able:

* ``k ≤ 25``: Miller's backward recurrence ``J_{n−1} = (2n/k) J_n − J_{n+1}`` from
  n = :data:`_MILLER_START`, normalized by ``J₀ + 2ΣJ_{2n} = 1`` and rescaled at every
  step (no overflow for small k); Y₀ and Y₁ from the Neumann series (A&S 9.1.88 and its
  derivative)

      Y₀ = (2/π)[(ln(k/2)+γ) J₀ − 2 Σ (−1)ⁿ J_{2n}/n]
      Y₁ = (2/π)[(ln(k/2)+γ) J₁ − J₀/k + Σ (−1)ⁿ (J_{2n−1} − J_{2n+1})/n]

  accumulated in the same backward sweep;
* ``k > 25``: Hankel's asymptotic expansion (A&S 9.2.5–9.2.10) with
  :data:`_ASYMPTOTIC_TERMS` terms.

Both agree with ``scipy.special`` to ~1e-15 (``tests/test_unsteady.py``).
"""

import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Complex, Float

#: Backward-recurrence start index (even); resolves J_n to full precision for k ≤ 25.
_MILLER_START = 90
#: Above this argument the asymptotic expansion is used.
_SWITCH = 25.0
_ASYMPTOTIC_TERMS = 26
_EULER_GAMMA = 0.57721566490153286061


def _miller(x):
    """J₀, J₁, Y₀, Y₁ for 0 < x ≤ 25 by one backward sweep (see module docstring)."""
    n_start = _MILLER_START

    def body(i, carry):
        # carry: (J_{n+1}, J_n, norm, s0, s1) for the current n = n_start − i, all
        # scaled by a common unknown factor.
        j_up, j_n, norm, s0, s1 = carry
        n = n_start - i
        j_down = 2.0 * n / x * j_n - j_up  # J_{n−1}
        m = n - 1  # index of j_down
        even = (m % 2 == 0) & (m > 0)
        odd = m % 2 == 1
        half = jnp.maximum(m // 2, 1)
        sign_even = jnp.where((m // 2) % 2 == 0, 1.0, -1.0)  # (−1)^{m/2}
        norm = norm + jnp.where(even, 2.0 * j_down, 0.0)
        s0 = s0 + jnp.where(even, sign_even * j_down / half, 0.0)
        # J_m with m odd enters Y₁ as (−1)^p/p for m = 2p−1 and −(−1)^p/p for m = 2p+1.
        p_lo = (m + 1) // 2  # m = 2p − 1
        p_hi = (m - 1) // 2  # m = 2p + 1 (p ≥ 1)
        sgn_lo = jnp.where(p_lo % 2 == 0, 1.0, -1.0) / jnp.maximum(p_lo, 1)
        sgn_hi = jnp.where(p_hi >= 1, -jnp.where(p_hi % 2 == 0, 1.0, -1.0)
                           / jnp.maximum(p_hi, 1), 0.0)
        s1 = s1 + jnp.where(odd, (sgn_lo + sgn_hi) * j_down, 0.0)
        scale = jnp.maximum(jnp.abs(j_down), jnp.abs(j_n))
        return (j_n / scale, j_down / scale, norm / scale, s0 / scale, s1 / scale)

    init = (jnp.zeros_like(x), jnp.full_like(x, 1e-30), jnp.zeros_like(x),
            jnp.zeros_like(x), jnp.zeros_like(x))
    # after n_start steps the pair is (J₁, J₀)
    j1, j0, norm, s0, s1 = jax.lax.fori_loop(0, n_start, body, init)
    norm = norm + j0
    j0, j1, s0, s1 = j0 / norm, j1 / norm, s0 / norm, s1 / norm
    log_term = jnp.log(x / 2) + _EULER_GAMMA
    y0 = 2 / jnp.pi * (log_term * j0 - 2.0 * s0)
    y1 = 2 / jnp.pi * (log_term * j1 - j0 / x + s1)
    return j0, j1, y0, y1


def _hankel_pq(x, nu: int):
    """Hankel's P_ν(x), Q_ν(x) (A&S 9.2.9–9.2.10): the terms as one cumulative product
    over k (a few operations, not one per term, so every use compiles small)."""
    k = np.arange(1, _ASYMPTOTIC_TERMS)
    factors = (4.0 * nu * nu - (2 * k - 1) ** 2) / (8.0 * k) / x[..., None]
    terms = jnp.cumprod(factors, axis=-1) * (-1.0) ** (k // 2)
    p = 1.0 + jnp.sum(jnp.where(k % 2 == 0, terms, 0.0), axis=-1)
    q = jnp.sum(jnp.where(k % 2 == 1, terms, 0.0), axis=-1)
    return p, q


def _asymptotic(x):
    """J₀, J₁, Y₀, Y₁ for large x by Hankel's expansion (A&S 9.2.5–9.2.6)."""
    amp = jnp.sqrt(2 / (jnp.pi * x))
    out = []
    for nu in (0, 1):
        p, q = _hankel_pq(x, nu)
        chi = x - (nu / 2 + 0.25) * jnp.pi
        out.append((amp * (p * jnp.cos(chi) - q * jnp.sin(chi)),
                    amp * (p * jnp.sin(chi) + q * jnp.cos(chi))))
    (j0, y0), (j1, y1) = out
    return j0, j1, y0, y1


def bessel_j0_j1_y0_y1(x: Float[Array, "..."]):
    """``(J₀(x), J₁(x), Y₀(x), Y₁(x))`` for real x > 0, float64, to ~1e-15."""
    x = jnp.asarray(x, dtype=jnp.float64)
    small = x <= _SWITCH
    xm = jnp.where(small, jnp.maximum(x, 1e-300), _SWITCH)
    xa = jnp.where(small, 2 * _SWITCH, x)
    near = _miller(xm)
    far = _asymptotic(xa)
    return tuple(jnp.where(small, a, b) for a, b in zip(near, far))


#: Below this reduced frequency C(k) = 1 − (π/2 + ...)k is replaced by its limit 1.
_K_ZERO = 1e-14


def theodorsen(k: Float[Array, "..."]) -> Complex[Array, "..."]:
    """Theodorsen's function ``C(k) = F + iG`` for real reduced frequency k ≥ 0.

    Sign convention: motion ``e^{+iωt}``, for which G ≤ 0 (e.g. C(0.1) ≈ 0.832 − 0.172i).
    ``k = ωb/U`` with b the semi-chord. Differentiable in k.
    """
    k = jnp.asarray(k, dtype=jnp.float64)
    zero = k < _K_ZERO
    ks = jnp.where(zero, 1.0, k)
    small = ks <= _SWITCH
    # small k: from the Bessel functions
    j0, j1, y0, y1 = _miller(jnp.where(small, ks, _SWITCH))
    h0 = j0 - 1j * y0
    h1 = j1 - 1j * y1
    c_small = h1 / (h1 + 1j * h0)
    # large k: the oscillating factor √(2/πk)e^{−ik} cancels, leaving P and Q only
    xa = jnp.where(small, 2 * _SWITCH, ks)
    p0, q0 = _hankel_pq(xa, 0)
    p1, q1 = _hankel_pq(xa, 1)
    c_large = (p1 - 1j * q1) / ((p1 - 1j * q1) + (p0 - 1j * q0))
    return jnp.where(zero, 1.0 + 0j, jnp.where(small, c_small, c_large))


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



#: Trapezoidal nodes of the integrals of :func:`theodorsen_laplace`, and the exponent at
#: which they are cut (e^{−40}: below rounding).
_LAPLACE_NODES = 64
_LAPLACE_CUT = 40.0


def theodorsen_laplace(s: Float[Array, "..."]) -> Float[Array, "..."]:
    """Theodorsen's function continued to a real, positive Laplace variable
    ``s = pb/U`` (p real > 0, i.e. k = −is): ``C = K₁(s)/(K₀(s) + K₁(s))``, real, 1 at
    s = 0 and ½ as s → ∞ — the factor on the positive real axis, where the divergence-type
    roots of the flutter determinant lie.

    ``e^s K_ν(s) = ∫₀^∞ e^{−s(cosh t − 1)} cosh νt dt`` by the trapezoidal rule on
    :data:`_LAPLACE_NODES` nodes up to ``s(cosh T − 1) = 40`` (the integrand is analytic in
    the strip |Im t| < π/2: the rule converges geometrically, ~1e-15 here)."""
    s = jnp.asarray(s, dtype=jnp.float64)
    tiny = s < 1e-14
    x = jnp.where(tiny, 1.0, s)
    top = jnp.arccosh(1.0 + _LAPLACE_CUT / x)
    t = top[..., None] * jnp.linspace(0.0, 1.0, _LAPLACE_NODES + 1)
    w = jnp.exp(-x[..., None] * (jnp.cosh(t) - 1.0))
    w = w.at[..., 0].multiply(0.5).at[..., -1].multiply(0.5)
    k0 = jnp.sum(w, axis=-1)
    k1 = jnp.sum(w * jnp.cosh(t), axis=-1)
    return jnp.where(tiny, 1.0, k1 / (k0 + k1))
