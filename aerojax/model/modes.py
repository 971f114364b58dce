"""Assumed mode shapes of the clamped–free wing (docs/theory.md §3.2; the paper's Eqs.
(11)–(13) and (17)–(18)).

Bending (flap and lag) uses the clamped–free Euler–Bernoulli beam modes

    ψ_n(ξ) = sin β_nξ − sinh β_nξ + α_n (cos β_nξ − cosh β_nξ),   cos β_n cosh β_n = −1,

and torsion the clamped–free bar modes φ_n(ξ) = sin((2n−1)πξ/2), with ξ = x/L ∈ [0, 1].

Written as above, ψ_n cancels two exponentials of size e^{β_n} and loses all accuracy by
n ≈ 12 in float64. Here it is evaluated in the cancellation-free form

    ψ_n = sin β_nξ + α_n cos β_nξ − A_n e^{β_n(ξ−1)} − B_n e^{−β_nξ},
    A_n = ½(1+α_n) e^{β_n},  B_n = ½(α_n − 1),

with ``1 + α_n = (sin β_n + cos β_n + e^{−β_n}) / (sin β_n − sinh β_n)`` so that no
term exceeds O(1). aerojax scales ψ_n by σ_n = −1/α_n (the classical
``cosh − cos − σ(sinh − sin)`` normalization, ψ_n(1) = ±2), which leaves every Galerkin
result unchanged and makes the modes orthonormal on [0, 1] to ~1e-13 up to
:data:`MAX_MODES` modes. Everything here is float64 numpy, evaluated once per mode
count and cached: the results enter JAX programs as constants.
"""

from functools import cache

import numpy as np

#: Largest number of modes per field that the shapes and quadrature resolve to ~1e-12.
MAX_MODES = 20

#: Gauss–Legendre points on [0, 1]; exact well beyond the products of MAX_MODES modes.
QUADRATURE_POINTS = 160


@cache
def beam_roots(n: int) -> np.ndarray:
    """First ``n`` roots β_k of ``cos β cosh β = −1`` (1.8751, 4.6941, 7.8548, …).

    Solved by Newton's method on ``cos β + 1/cosh β = 0`` (well scaled for large β)
    to full float64 precision.
    """
    roots = []
    for k in range(1, n + 1):
        beta = (2 * k - 1) * np.pi / 2
        beta += (-1) ** (k + 1) * 2 * np.exp(-beta)  # asymptotic correction
        for _ in range(50):
            f = np.cos(beta) + 1.0 / np.cosh(beta)
            df = -np.sin(beta) - np.tanh(beta) / np.cosh(beta)
            step = f / df
            beta -= step
            if abs(step) < 1e-16 * beta:
                break
        roots.append(beta)
    return np.array(roots)


def _beam_coefficients(beta: np.ndarray):
    """α_n, A_n, B_n of the cancellation-free form (see module docstring)."""
    em = np.exp(-beta)
    # (sin β − sinh β) e^{−β}, without forming sinh β
    scaled_denominator = np.sin(beta) * em - 0.5 * (1.0 - em * em)
    one_plus_alpha_scaled = (np.sin(beta) + np.cos(beta) + em) / scaled_denominator  # (1+α)e^β
    alpha = one_plus_alpha_scaled * em - 1.0
    a_coef = 0.5 * one_plus_alpha_scaled
    b_coef = 0.5 * (alpha - 1.0)
    return alpha, a_coef, b_coef


def bending_modes(xi, n: int, derivative: int = 0, xp=np) -> np.ndarray:
    """d^k ψ_j / dξ^k at ``xi`` for j = 1..n, shape ``xi.shape + (n,)``; ``xp`` =
    numpy (constants for the JAX programs) or jax.numpy (traced ``xi``: the stations of
    concentrated masses and elements, :mod:`aerojax.model.spanwise`)."""
    if not 0 <= derivative <= 4:
        raise ValueError(f"derivative = {derivative} is not allowed: it must be 0..4")
    xi = xp.asarray(xi, dtype=np.float64)[..., None]
    beta = beam_roots(n)
    alpha, a_coef, b_coef = _beam_coefficients(beta)
    k = derivative
    phase = beta * xi + k * np.pi / 2
    value = (
        xp.sin(phase)
        + alpha * xp.cos(phase)
        - a_coef * xp.exp(beta * (xi - 1.0))
        - (-1) ** k * b_coef * xp.exp(-beta * xi)
    )
    return beta**k * (-value / alpha)  # σ_n = −1/α_n normalizes ∫ψ_n² to 1


def torsion_modes(xi, n: int, derivative: int = 0, xp=np) -> np.ndarray:
    """d^k φ_j / dξ^k at ``xi`` for j = 1..n, φ_j = sin((2j−1)πξ/2) (``xp`` as for
    :func:`bending_modes`)."""
    xi = xp.asarray(xi, dtype=np.float64)[..., None]
    gamma = (2 * np.arange(1, n + 1) - 1) * np.pi / 2
    return gamma**derivative * xp.sin(gamma * xi + derivative * np.pi / 2)


@cache
def quadrature() -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(QUADRATURE_POINTS)
    return 0.5 * (x + 1.0), 0.5 * w


class ModeIntegrals:
    """The spanwise integrals of products of mode shapes, on ξ ∈ [0, 1] (docs/theory.md §3.3).

    Attributes (numpy float64):
        psi_psi:   ∫ψ_iψ_j          (n_b × n_b)
        psi2_psi2: ∫ψ_i''ψ_j''      (n_b × n_b)
        psi_phi:   ∫ψ_iφ_k          (n_b × n_t)
        phi_phi:   ∫φ_kφ_l          (n_t × n_t)
        phi1_phi1: ∫φ_k'φ_l'        (n_t × n_t)
        psi_1, phi_1: ∫ψ_i, ∫φ_k     (n_b, n_t: the projections of a uniform load)
        nonlinear: T_ikj = ∫ψ_i''φ_kψ_j''   (n_flap × n_t × n_lag)
    """

    def __init__(self, n_flap: int, n_torsion: int, n_lag: int):
        xi, wq = quadrature()
        nb = max(n_flap, n_lag)
        psi = bending_modes(xi, nb)
        psi2 = bending_modes(xi, nb, 2)
        phi = torsion_modes(xi, n_torsion)
        phi1 = torsion_modes(xi, n_torsion, 1)

        def inner(a, b):
            return np.einsum("q,qi,qj->ij", wq, a, b)

        self.psi_psi = inner(psi, psi)
        self.psi2_psi2 = inner(psi2, psi2)
        self.psi_phi = inner(psi, phi)
        self.phi_phi = inner(phi, phi)
        self.phi1_phi1 = inner(phi1, phi1)
        self.psi_1, self.phi_1 = wq @ psi, wq @ phi
        self.nonlinear = np.einsum(
            "q,qi,qk,qj->ikj", wq, psi2[:, :n_flap], phi, psi2[:, :n_lag]
        )


@cache
def mode_integrals(n_flap: int, n_torsion: int, n_lag: int) -> ModeIntegrals:
    """Cached :class:`ModeIntegrals` for the given mode counts."""
    return ModeIntegrals(n_flap, n_torsion, n_lag)
