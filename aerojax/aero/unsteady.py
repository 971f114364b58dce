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

from aerojax.aero.quasi_steady import assemble, quasi_steady_section
from aerojax.core.errors import AerojaxInputError
from aerojax.model.assembly import (
    ModalSystem,
    Modes,
    check_modes,
    nonlinear_force,
    nonlinear_potential,
    project,
    structural_system,
)
from aerojax.model.modes import mode_integrals
from aerojax.model.typical_section import TypicalSection
from aerojax.model.wing import NondimensionalWing, Wing

#: The aerodynamic models (docs/theory.md §5).
AERO_MODELS = ("quasi_steady", "theodorsen", "wagner")


def check_aero(aero) -> str:
    """Validate an aerodynamic model name."""
    if aero not in AERO_MODELS:
        raise AerojaxInputError(
            f"aero = {aero!r} is not allowed: it must be one of {', '.join(AERO_MODELS)}")
    return aero


def as_model(model):
    """A dimensional structural model: :class:`Wing` or :class:`TypicalSection`."""
    if isinstance(model, NondimensionalWing):
        return model.to_wing()
    if isinstance(model, Wing | TypicalSection):
        return model
    raise AerojaxInputError(
        f"wing = {model!r} is not allowed: it must be an aerojax.Wing, "
        "aerojax.NondimensionalWing or aerojax.TypicalSection")


#: Mode counts used for a typical section (one plunge and one pitch coordinate).
SECTION_MODES = Modes(1, 1, 1)


def model_and_modes(model, modes) -> tuple[Wing | TypicalSection, Modes]:
    """Validated ``(model, modes)``; a typical section ignores ``modes`` (it has q = (h, α))."""
    model = as_model(model)
    if isinstance(model, TypicalSection):
        return model, SECTION_MODES
    return model, check_modes(modes)


def quasi_steady_system(model, speed, modes: Modes, *, include_lag: bool = True
                        ) -> ModalSystem:
    """Quasi-steady ``M, C(U), K(U)``: :func:`aerojax.assemble` for a wing (flap, torsion
    and, with ``include_lag``, lag), the one-strip :class:`SplitSystem` with 𝒞 = 1 on
    ``q = (h, α)`` for a typical section."""
    if isinstance(model, TypicalSection):
        return ModalSystem(*split_system(model, speed, SECTION_MODES).with_factor(1.0))
    return assemble(model, speed, modes, include_lag=include_lag)


def structural_nonlinear_force(model, q, modes: Modes) -> Array:
    """``f_nl(q)``: the Hodges–Dowell terms of a wing (:func:`aerojax.nonlinear_force`) or
    the cubic pitch stiffness of a typical section
    (:meth:`TypicalSection.nonlinear_force`)."""
    if isinstance(model, TypicalSection):
        return model.nonlinear_force(q)
    return nonlinear_force(model, q, modes)


def structural_nonlinear_potential(model, q, modes: Modes) -> Array:
    """``V_nl(q)`` whose gradient is :func:`structural_nonlinear_force` [J, or J/m for a
    typical section]."""
    if isinstance(model, TypicalSection):
        return model.nonlinear_potential(q)
    return nonlinear_potential(model, q, modes)


def block_sizes(model, modes: Modes) -> tuple[int, int]:
    """(number of flap/plunge coordinates, number of torsion/pitch coordinates)."""
    if isinstance(model, TypicalSection):
        return 1, 1
    return modes.flap, modes.torsion


def speed_degree(model, modes: Modes) -> int:
    """Degree in U of the quasi-steady ``det(s²M + sC(U) + K(U))``: ``n_w + 2n_θ``.

    U multiplies the aerodynamic damping of every coordinate, but U² only the pitch angle
    (the downwash ``ẇ + Uθ + b(½−a_h)θ̇``, docs/theory.md §5.1, §6.3): each flap/plunge column of the
    matrix is linear in U, each torsion/pitch column quadratic, and the determinant's
    degree is at most the sum of its column degrees.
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


def _projector(model, modes: Modes):
    if isinstance(model, TypicalSection):
        return lambda section: section
    ints = mode_integrals(*modes)
    return lambda section: project(section, model.span, modes, ints)


def _linear_structure(model, modes: Modes):
    if isinstance(model, TypicalSection):
        return model.structural_system()
    return structural_system(model, modes, include_lag=False)


def split_system(model, speed, modes: Modes) -> SplitSystem:
    """The :class:`SplitSystem` of a :class:`Wing` or :class:`TypicalSection` at ``speed``."""
    speed = jnp.asarray(speed, dtype=jnp.float64)
    project = _projector(model, modes)
    structure = _linear_structure(model, modes)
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


def static_stiffness(model, speed, modes: Modes) -> Array:
    """Steady (k = 0, 𝒞 = 1 for every model) stiffness ``K₀ + F D₀``: divergence is
    ``det = 0`` of it, the same for all three aerodynamic models."""
    split = split_system(model, speed, modes)
    return split.stiffness + split.load @ split.displacement
