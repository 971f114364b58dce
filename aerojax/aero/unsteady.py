"""Linear aeroelastic operators split into a circulatory part and the rest, for every
aerodynamic model and both structural models.

The strip loads of docs/theory.md §5.1 are ``noncirculatory + 2πρUb·C·w₃/₄·(1, b(a_h+½))``
per unit span:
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
not written twice: ``C₀ = C_qs − F D₁`` and ``K₀ = K_qs − F D₀``. A wing whose section
varies along the span (docs/theory.md §11.1) has one such circulatory term per part of
constant section, ``Σ_g F_g 𝒞(k_g)[D₁,g q̇ + D₀ q]`` with its own ``k_g = ωb_g/U``.

Every term is a polynomial in U, so the split system is assembled once per (model, modes)
(:class:`HarmonicSystem`, :func:`harmonic_assembly`) and evaluated at each speed a search
visits (docs/architecture.md, "Program size").
"""

from __future__ import annotations

from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from aerojax.aero.quasi_steady import quasi_steady_assembly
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
    """``M q̈ + C₀ q̇ + K₀ q + Σ_g F_g·𝒞_g[D₁,g q̇ + D₀ q] = 0`` on the flap–torsion
    coordinates, one term per strip part g of constant section
    (:meth:`~aerojax.model.structure.StructuralModel.strips`; one for a uniform wing).

    Attributes:
        mass, damping, stiffness: M, C₀, K₀ (structure + noncirculatory aerodynamics).
        load: F_g = 2πρUb_g·E_g·G_g, shape (G, n, n) [N·s/m or N·s per unit downwash
            coefficient].
        rate: D₁,g, shape (G, n, n) [-]; displacement: D₀ [m/s]; the downwash
            coefficients of part g are ``D₁,g q̇ + D₀ q`` [m/s].
        semichords: b_g [m], shape (G,), so that part g sees k_g = ωb_g/U.
        semichord: the model's reference semichord b [m] (reported reduced frequencies).
        speed: U [m/s].
    """

    mass: Float[Array, "n n"]
    damping: Float[Array, "n n"]
    stiffness: Float[Array, "n n"]
    load: Float[Array, "g n n"]
    rate: Float[Array, "g n n"]
    displacement: Float[Array, "n n"]
    semichords: Float[Array, " g"]
    semichord: Float[Array, ""]
    speed: Float[Array, ""]

    def reduced_frequencies(self, omega) -> Float[Array, " g"]:
        """``k_g = ω b_g / U`` of every strip part (U floored at 1e-300)."""
        return omega * self.semichords / jnp.maximum(self.speed, 1e-300)

    def with_factor(self, factor):
        """``(M, C, K)`` with the circulatory part of strip part g multiplied by the
        (complex) factor 𝒞_g (one for all, or one per part)."""
        factor = jnp.broadcast_to(factor, self.semichords.shape)
        return (self.mass,
                self.damping + jnp.einsum("g,gij->ij", factor, self.load @ self.rate),
                self.stiffness + jnp.einsum("g,gij->ij", factor,
                                            self.load @ self.displacement))


class HarmonicSystem(eqx.Module):
    """The straight wing's :class:`SplitSystem` as a polynomial in the speed U, assembled
    once per (model, modes) and handed to the frequency-domain searches, which evaluate it
    at every speed they visit (:meth:`at`) instead of assembling again: the quasi-steady
    matrices are ``M_a``, ``U C_a``, ``U² K_a`` (docs/theory.md §5.1), the circulatory
    load is ``U F₁`` and its downwash ``D₁ q̇ + U D₀₁ q``, so

        M(U) = M,  C₀(U) = C_s + U C₁,  K₀(U) = K_s + U² K₂.

    Attributes: the coefficients (``damping1 = C₁``, ``stiffness2 = K₂``, ``load1 = F₁``,
    ``displacement1 = D₀₁``), ``stiffness0`` = K_s the structural (still-air) stiffness;
    ``semichords``, ``semichord`` as in :class:`SplitSystem`.
    """

    mass: Float[Array, "n n"]
    damping0: Float[Array, "n n"]
    damping1: Float[Array, "n n"]
    stiffness0: Float[Array, "n n"]
    stiffness2: Float[Array, "n n"]
    load1: Float[Array, "g n n"]
    rate: Float[Array, "g n n"]
    displacement1: Float[Array, "n n"]
    semichords: Float[Array, " g"]
    semichord: Float[Array, ""]
    #: Oscillatory roots this close (relative) to the axis count as neutral: none here
    #: (see :class:`~aerojax.static.loaded.LoadedHarmonicSystem`).
    neutral_band: ClassVar[float] = 0.0

    @property
    def still_air_stiffness(self) -> Float[Array, "n n"]:
        """The structural stiffness K_s (a scale for determinants)."""
        return self.stiffness0

    def at(self, speed) -> SplitSystem:
        """The :class:`SplitSystem` at ``speed`` [m/s]."""
        u = jnp.asarray(speed, dtype=jnp.float64)
        return SplitSystem(
            mass=self.mass, damping=self.damping0 + u * self.damping1,
            stiffness=self.stiffness0 + u**2 * self.stiffness2, load=u * self.load1,
            rate=self.rate, displacement=u * self.displacement1,
            semichords=self.semichords, semichord=self.semichord, speed=u)


def harmonic_assembly(model: StructuralModel, modes: Modes) -> HarmonicSystem:
    """The :class:`HarmonicSystem` of a structural model (flap–torsion coordinates)."""
    modes = model.layout(modes)
    qs = quasi_steady_assembly(model, modes, include_lag=False)
    n_w, n_t = block_sizes(model, modes)
    ones_w, ones_t = jnp.ones(n_w), jnp.ones(n_t)
    strips = model.strips(modes)
    b, a = strips.semichord, strips.a_h  # (G,)
    arm = jnp.stack([jnp.ones_like(b), -b * (a + 0.5)], -1)  # flap +L, torsion −M = −b(a+½)L
    load = (2 * jnp.pi * model.rho * b)[:, None, None] * strips.project(
        arm[:, :, None] * jnp.ones(2))
    rate = jax.vmap(jnp.diag)(jnp.concatenate(
        [jnp.broadcast_to(ones_w, (b.shape[0], n_w)), (b * (0.5 - a))[:, None] * ones_t],
        axis=1))
    displacement = jnp.diag(jnp.concatenate([0.0 * ones_w, ones_t]))
    return HarmonicSystem(
        mass=qs.mass, damping0=qs.damping0,
        damping1=qs.damping1 - jnp.sum(load @ rate, axis=0), stiffness0=qs.stiffness0,
        stiffness2=qs.stiffness2 - jnp.sum(load @ displacement, axis=0),
        load1=load, rate=rate, displacement1=displacement,
        semichords=jnp.asarray(b, dtype=jnp.float64),
        semichord=jnp.asarray(model.semichord, dtype=jnp.float64))


def split_system(model: StructuralModel, speed, modes: Modes) -> SplitSystem:
    """The :class:`SplitSystem` of a structural model at ``speed`` [m/s]."""
    return harmonic_assembly(model, modes).at(speed)


def frequency_matrix(split: SplitSystem, omega, factor) -> Array:
    """``Z(iω) = −ω²M + iω C(𝒞) + K(𝒞)`` — singular at a neutrally stable motion e^{iωt}."""
    m, c, k = split.with_factor(factor)
    return -omega**2 * m + 1j * omega * c + k
