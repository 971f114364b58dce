"""Wagner's indicial lift in R.T. Jones' two-lag approximation, as augmented aerodynamic
states per Galerkin mode: a time-domain state-space model.

For a step change of 3/4-chord downwash the circulatory lift grows as Wagner's function,
approximated by R.T. Jones (NACA Report 681) as

    φ(s) = 1 − ψ₁ e^{−ε₁ s} − ψ₂ e^{−ε₂ s},   s = Ut/b,
    ψ₁ = 0.165, ψ₂ = 0.335, ε₁ = 0.0455, ε₂ = 0.3.

Duhamel's integral of φ gives the circulatory lift per unit span

    L_c = 2πρUb [ φ(0) w₃/₄ + Σ_j ψ_j ε_j (U/b) z_j ],   ż_j = w₃/₄ − ε_j (U/b) z_j,

one pair of lag states per strip. With strip theory the downwash field is a combination
of the flap and torsion modes, so each lag-state field is too: ``z_j = Σ_r z_{j,r}·mode_r``
with one augmented state per lag and per Galerkin mode (per plunge/pitch coordinate for
the typical section). On ``x = (q, q̇, z₁, z₂)`` (notation of :mod:`aerojax.unsteady`):

    M q̈ = −(C₀ + φ₀ F D₁) q̇ − (K₀ + φ₀ F D₀) q − Σ_j ψ_j ε_j (U/b) F z_j
    ż_j = D₀ q + D₁ q̇ − ε_j (U/b) z_j,            φ₀ = 1 − ψ₁ − ψ₂.

In the frequency domain this is strip theory with C(k) = 1 − Σ ψ_j ik/(ik + ε_j)
(:func:`aerojax.theodorsen.jones_approximation`), which the tests check.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from .assembly import ModalSystem

#: R.T. Jones' coefficients (ψ₁, ψ₂) and exponents (ε₁, ε₂) of Wagner's function.
JONES_PSI = (0.165, 0.335)
JONES_EPS = (0.0455, 0.3)


def lag_rates(split) -> Float[Array, " 2"]:
    """The lag-state decay rates ε_j U/b [1/s]."""
    return jnp.asarray(JONES_EPS) * split.speed / split.semichord


def wagner_state_matrix(split) -> Float[Array, "4n 4n"]:
    """First-order matrix A on ``x = (q, q̇, z₁, z₂)`` of a :class:`SplitSystem`."""
    from .stability import state_matrix  # stability imports this module lazily too

    n = split.mass.shape[0]
    phi0 = 1.0 - sum(JONES_PSI)
    structural = state_matrix(ModalSystem(
        split.mass, split.damping + phi0 * split.load @ split.rate,
        split.stiffness + phi0 * split.load @ split.displacement))
    rates = lag_rates(split)
    coupling = jnp.concatenate(
        [-jnp.linalg.solve(split.mass, psi * rate * split.load)
         for psi, rate in zip(JONES_PSI, rates)], axis=1)  # n × 2n
    top = jnp.concatenate(
        [structural, jnp.concatenate([jnp.zeros((n, 2 * n)), coupling], axis=0)], axis=1)
    drive = jnp.concatenate([split.displacement, split.rate], axis=1)  # ż ← (q, q̇)
    lag_rows = jnp.concatenate(
        [jnp.concatenate([drive, -rates[j] * _unit(n, 2, j)], axis=1) for j in range(2)],
        axis=0)
    return jnp.concatenate([top, lag_rows], axis=0)


def _unit(n: int, blocks: int, j: int) -> Array:
    """The n × (blocks·n) row of identity blocks with only block j = I."""
    return jnp.concatenate([jnp.eye(n) if i == j else jnp.zeros((n, n))
                            for i in range(blocks)], axis=1)


class AugmentedSystem(eqx.Module):
    """``ẋ = A x`` of the Wagner model; ``x = (q, q̇, z₁, z₂)``, q the flap–torsion coordinates."""

    matrix: Float[Array, "4n 4n"]
    n: int = eqx.field(static=True)
