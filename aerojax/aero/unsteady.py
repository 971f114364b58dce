"""Linear aeroelastic operators split into a circulatory part and the rest, for every
aerodynamic model and both structural models.

The strip loads of docs/theory.md §5.1 are ``noncirculatory + 2πρUb·C·w₃/₄·(1, b(a_h+½))``:
the circulatory lift acts through the 3/4-chord downwash

    w₃/₄ = ẇ + Uθ + b(½−a_h)θ̇

multiplied by the lift-deficiency factor C — 1 for quasi-steady aerodynamics,
Theodorsen's C(k) for harmonic motion (:mod:`aerojax.theodorsen`), or Wagner's indicial
response in the time domain (:mod:`aerojax.aero.wagner`). Galerkin-projected on the
flap/torsion modes (or, for the typical section, on a single strip whose mode integrals
are all 1), the linearized equations on ``q = (W, Θ)`` read

    M q̈ + C₀ q̇ + K₀ q + F · 𝒞[D₁ q̇ + D₀ q] = 0

where ``F = 2πρUb·E·G`` (E = diag(1…, −b(a_h+½)…), G the Gram matrix of the modes)
maps the modal downwash coefficients to generalized loads, and ``D₁ = diag(1…, b(½−a_h)…)``,
``D₀ = diag(0…, U…)`` give the downwash coefficients on the same mode basis. With
𝒞 = 1 this is exactly :func:`aerojax.assemble` (tested), so the noncirculatory part is
not written twice: ``C₀ = C_qs − F D₁`` and ``K₀ = K_qs − F D₀``.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from aerojax.aero.quasi_steady import quasi_steady_section
from aerojax.model.assembly import Modes
from aerojax.model.structure import StructuralModel


def block_sizes(model: StructuralModel, modes) -> tuple[int, int]:
    """(number of flap/plunge coordinates, number of torsion/pitch coordinates)."""
    layout = model.layout(modes)
    return layout.flap, layout.torsion


def speed_degree(model: StructuralModel, modes) -> int:
    """Degree in U of the quasi-steady ``det(s²M + sC(U) + K(U))``: ``n_w + 2n_θ``.

    U multiplies the aerodynamic damping of every coordinate, but U² only the pitch angle
    (the downwash ``ẇ + Uθ + b(½−a_h)θ̇``, docs/theory.md §5.1, §6.3): each flap/plunge
    column of the matrix is linear in U, each torsion/pitch column quadratic, and the
    determinant's degree is at most the sum of its column degrees.
    """
    n_w, n_t = block_sizes(model, modes)
    return n_w + 2 * n_t


class SplitSystem(eqx.Module):
    """``M q̈ + C₀ q̇ + K₀ q + F·𝒞[D₁ q̇ + D₀ q] = 0`` on the flap–torsion coordinates.

    Attributes:
        mass, damping, stiffness: M, C₀, K₀ (structure + noncirculatory aerodynamics).
        load: F = 2πρUb·E·G [N·s/m or N·s per unit downwash coefficient].
        rate, displacement: D₁ [-] and D₀ [m/s]; the downwash coefficients are
            ``D₁ q̇ + D₀ q`` [m/s].
        semichord, speed: b [m] and U [m/s] (so k = ωb/U).
    """

    mass: Float[Array, "n n"]
    damping: Float[Array, "n n"]
    stiffness: Float[Array, "n n"]
    load: Float[Array, "n n"]
    rate: Float[Array, "n n"]
    displacement: Float[Array, "n n"]
    semichord: Float[Array, ""]
    speed: Float[Array, ""]

    def with_factor(self, factor):
        """``(M, C, K)`` with the circulatory part multiplied by a (complex) factor 𝒞."""
        return (self.mass, self.damping + factor * self.load @ self.rate,
                self.stiffness + factor * self.load @ self.displacement)


def split_system(model: StructuralModel, speed, modes: Modes) -> SplitSystem:
    """The :class:`SplitSystem` of a structural model at ``speed`` [m/s]."""
    speed = jnp.asarray(speed, dtype=jnp.float64)
    modes = model.layout(modes)
    project = model.strip_projection(modes)
    structure = model.structural_system(modes, include_lag=False)
    qs = quasi_steady_section(model, speed)
    b, a = model.semichord, model.a_h
    n_w, n_t = block_sizes(model, modes)
    lift_arm = jnp.array([1.0, -b * (a + 0.5)])  # flap gets +L, torsion −M = −b(a+½)L
    load = 2 * jnp.pi * model.rho * speed * b * project(jnp.outer(lift_arm, jnp.ones(2)))
    ones_w, ones_t = jnp.ones(n_w), jnp.ones(n_t)
    rate = jnp.diag(jnp.concatenate([ones_w, b * (0.5 - a) * ones_t]))
    displacement = jnp.diag(jnp.concatenate([0.0 * ones_w, speed * ones_t]))
    return SplitSystem(
        mass=structure.mass + project(qs.mass),
        damping=structure.damping + project(qs.damping) - load @ rate,
        stiffness=structure.stiffness + project(qs.stiffness) - load @ displacement,
        load=load, rate=rate, displacement=displacement,
        semichord=jnp.asarray(b, dtype=jnp.float64), speed=speed,
    )


def frequency_matrix(split: SplitSystem, omega, factor) -> Array:
    """``Z(iω) = −ω²M + iω C(𝒞) + K(𝒞)`` — singular at a neutrally stable motion e^{iωt}."""
    m, c, k = split.with_factor(factor)
    return -omega**2 * m + 1j * omega * c + k
