"""The wing: a uniform cantilever's section properties (docs/theory.md §1, §2, §4; the
paper's Table 1).

Two equivalent descriptions, both PyTrees that ``jit``, ``vmap`` and ``grad`` see through:

* :class:`Wing` — dimensional SI section properties, what every solver consumes;
* :class:`NondimensionalWing` — the paper's parameters (μ, r_α, a_h, x_α, first uncoupled
  frequencies, damping ratios), converted by :meth:`NondimensionalWing.to_wing` with the
  formulas of docs/theory.md §2.2. Sweeps over μ, a_h or x_α (Fig. 33) vary these and hold the
  frequencies fixed, so stiffnesses follow the mass.

Sign conventions: flap ``w`` positive down, lag ``v`` positive aft, twist ``θ`` nose up;
elastic axis ``a_h·b`` aft of mid-chord, centre of mass ``x_α·b`` aft of the elastic axis
(the paper's Table 1 lists x_α with the opposite sign).
"""

from __future__ import annotations

import math
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.core.errors import (
    FINITE,
    INSIDE_UNIT,
    NONNEGATIVE,
    POSITIVE,
    AerojaxInputError,
    Coupled,
    is_concrete,
    to_f64,
    to_flag,
    to_label,
)
from aerojax.model import beam
from aerojax.model.assembly import ModalSystem, Modes, check_modes
from aerojax.model.modes import bending_modes
from aerojax.model.structure import ModelDescription, StructuralModel

#: First root of cos β cosh β = −1 (clamped–free beam).
BETA_1 = 1.8751040687119611


as_float64 = to_f64

#: A field: a float64 scalar, or an array of them (a batch of models, for ``vmap``).
Scalar = Float[Array, "..."]


class Wing(StructuralModel):
    """Dimensional, uniform cantilever wing (SI units).

    Attributes:
        span: L, root (clamped) to tip (free) [m].
        chord: c [m]; semi-chord b = c/2.
        a_h: elastic-axis position aft of mid-chord, in semi-chords [-], |a_h| < 1.
        x_alpha: centre of mass aft of the elastic axis, in semi-chords [-].
        mass: m, mass per unit span [kg/m].
        inertia: I_α, mass moment of inertia per unit span about the elastic axis [kg·m].
        ei_flap: EI₁, flap (out-of-plane) bending stiffness [N·m²].
        ei_lag: EI₂, lag (in-plane) bending stiffness [N·m²].
        gj: GJ, torsional stiffness [N·m²].
        c_flap: c_w, viscous flap damping per unit span [N·s/m²].
        c_lag: c_v, viscous lag damping per unit span [N·s/m²].
        c_torsion: c_θ, viscous torsion damping per unit span [N·s].
        rho: air density ρ [kg/m³] (0 = vacuum).
        pitch_rate_moment: include the paper's extra quarter-chord pitch-rate moment
            −(1/16)πρUc³θ̇ of its Eq. (8) (docs/theory.md §5.1). Static (not traced).
        name: a label for reports. Static.
    """

    span: Scalar = eqx.field(converter=as_float64)
    chord: Scalar = eqx.field(converter=as_float64)
    a_h: Scalar = eqx.field(converter=as_float64)
    x_alpha: Scalar = eqx.field(converter=as_float64)
    mass: Scalar = eqx.field(converter=as_float64)
    inertia: Scalar = eqx.field(converter=as_float64)
    ei_flap: Scalar = eqx.field(converter=as_float64)
    ei_lag: Scalar = eqx.field(converter=as_float64)
    gj: Scalar = eqx.field(converter=as_float64)
    c_flap: Scalar = eqx.field(converter=as_float64, default=0.0)
    c_lag: Scalar = eqx.field(converter=as_float64, default=0.0)
    c_torsion: Scalar = eqx.field(converter=as_float64, default=0.0)
    rho: Scalar = eqx.field(converter=as_float64, default=1.225)
    pitch_rate_moment: bool = eqx.field(static=True, default=False, converter=to_flag)
    name: str = eqx.field(static=True, default="wing", converter=to_label)

    #: The allowed values (the constructor checks them; :meth:`invalid_input` traces them).
    RULES: ClassVar = dict(
        span=POSITIVE, chord=POSITIVE, a_h=INSIDE_UNIT, x_alpha=FINITE, mass=POSITIVE,
        inertia=POSITIVE, ei_flap=POSITIVE, ei_lag=POSITIVE, gj=POSITIVE,
        c_flap=NONNEGATIVE, c_lag=NONNEGATIVE, c_torsion=NONNEGATIVE, rho=NONNEGATIVE,
    )
    COUPLED: ClassVar = (Coupled(
        ("inertia", "mass", "x_alpha", "chord"),
        lambda i, m, x, c: i - m * (x * c / 2) ** 2 > 0, "inertia",
        lambda i, m, x, c: (
            f"inertia = {i!r} is not allowed: the inertia about the centre of mass, "
            f"I_α − m(x_α b)² = {i - m * (x * c / 2) ** 2!r}, must be > 0 "
            "(equivalently r_α² > x_α²)")),)

    # Derived section properties -------------------------------------------------------
    @property
    def semichord(self) -> Scalar:
        """b = c/2 [m]."""
        return self.chord / 2

    @property
    def static_moment(self) -> Scalar:
        """S = m x_α b [kg]."""
        return self.mass * self.x_alpha * self.semichord

    @property
    def r_alpha(self) -> Scalar:
        """Radius of gyration about the elastic axis in semi-chords, r_α = √(I_α/m)/b."""
        return jnp.sqrt(self.inertia / self.mass) / self.semichord

    @property
    def mu(self) -> Scalar:
        """Mass ratio μ = m/(πρb²) (inf in vacuum)."""
        return self.mass / (jnp.pi * self.rho * self.semichord**2)

    @property
    def omega_flap(self) -> Scalar:
        """First uncoupled flap frequency ω_ζ = β₁²√(EI₁/(mL⁴)) [rad/s]."""
        return BETA_1**2 * jnp.sqrt(self.ei_flap / (self.mass * self.span**4))

    @property
    def omega_lag(self) -> Scalar:
        """First uncoupled lag frequency ω_η = β₁²√(EI₂/(mL⁴)) [rad/s]."""
        return BETA_1**2 * jnp.sqrt(self.ei_lag / (self.mass * self.span**4))

    @property
    def omega_torsion(self) -> Scalar:
        """First uncoupled torsion frequency ω_α = (π/2)√(GJ/(I_α L²)) [rad/s]."""
        return jnp.pi / 2 * jnp.sqrt(self.gj / (self.inertia * self.span**2))

    @property
    def divergence_speed_closed_form(self) -> Scalar:
        """Strip-theory torsional divergence U_D = ω_α b r_α √(μ / (2(a_h + ½))) [m/s].

        Exact for this model (docs/theory.md §6.2); inf where the elastic axis lies at or ahead
        of the quarter chord (a_h ≤ −½) or in vacuum.
        """
        e = self.a_h + 0.5
        u2 = self.inertia * self.omega_torsion**2 / (
            2 * jnp.pi * self.rho * self.semichord**2 * e
        )
        return jnp.where((e > 0) & (self.rho > 0), jnp.sqrt(jnp.abs(u2)), jnp.inf)

    def reference_speed(self) -> Scalar:
        """A speed scale ω_α √(m/(πρ)) = b ω_α √μ [m/s], used to size speed searches.

        Flutter and divergence of the paper's wings and of the benchmark wings
        (docs/theory.md §9) lie between 0.4 and 0.9 times this speed.
        """
        rho = jnp.where(self.rho > 0, self.rho, 1.0)
        return self.omega_torsion * jnp.sqrt(self.mass / (jnp.pi * rho))

    # The structural-model interface (aerojax.model.structure) ----------------------------
    #: Runaway threshold: tip |w|/L, |θ| [rad], |v|/L (far outside the second-order
    #: model's validity).
    runaway_limit: ClassVar[float] = 1.0

    def layout(self, modes) -> Modes:
        """The flap, torsion and lag mode counts, validated (:func:`check_modes`)."""
        return check_modes(modes)

    @property
    def reference_length(self) -> Scalar:
        """The span L [m]."""
        return self.span

    def structural_system(self, modes, *, include_lag: bool = True) -> ModalSystem:
        """Structural M, C, K of the beam's Galerkin projection (docs/theory.md §3.4)."""
        return beam.structural_system(self, modes, include_lag=include_lag)

    def strip_projection(self, modes):
        return beam.strip_projection(self, modes)

    def weight(self, modes) -> Float[Array, "2 n"]:
        return beam.weight(self, modes)

    def line_loads(self, modes):
        return beam.line_loads(self, modes)

    def nonlinear_potential(self, q: Float[Array, " n"], modes) -> Float[Array, ""]:
        """The Hodges–Dowell potential (docs/theory.md §3.5) [J]."""
        return beam.nonlinear_potential(self, q, modes)

    def rest_state(self, modes) -> Float[Array, " 2n"]:
        """At rest with 1 mm of tip flap in flap mode 1 (:func:`tip_flap_state`)."""
        return tip_flap_state(modes)

    def to_nondimensional(self) -> NondimensionalWing:
        """The same wing in the paper's nondimensional parameters (docs/theory.md §2)."""
        return NondimensionalWing(
            span=self.span, chord=self.chord, a_h=self.a_h, x_alpha=self.x_alpha,
            mu=self.mu, r_alpha=self.r_alpha, omega_flap=self.omega_flap,
            omega_lag=self.omega_lag, omega_torsion=self.omega_torsion,
            zeta_flap=self.c_flap / (2 * self.omega_flap * self.mass),
            zeta_lag=self.c_lag / (2 * self.omega_lag * self.mass),
            zeta_torsion=self.c_torsion / (2 * self.omega_torsion * self.inertia),
            rho=self.rho, pitch_rate_moment=self.pitch_rate_moment, name=self.name,
        )


class NondimensionalWing(ModelDescription):
    """The paper's wing parameters (docs/theory.md §2; the paper's Table 1).

    Attributes:
        span: L [m].   chord: c [m].
        a_h, x_alpha: elastic-axis and centre-of-mass positions [semi-chords]
            (x_α positive aft of the elastic axis).
        mu: mass ratio m/(πρb²) [-].
        r_alpha: radius of gyration about the elastic axis [semi-chords].
        omega_flap, omega_lag, omega_torsion: first uncoupled clamped–free frequencies
            ω_ζ, ω_η, ω_α [rad/s].
        zeta_flap, zeta_lag, zeta_torsion: damping ratios ζ_w, ζ_v, ζ_θ, applied as
            viscous damping c_w = 2ζ_wω_ζm, c_v = 2ζ_vω_ηm, c_θ = 2ζ_θω_αI_α (docs/theory.md §4).
        rho: air density [kg/m³], > 0.
        pitch_rate_moment, name: as in :class:`Wing`.
    """

    span: Scalar = eqx.field(converter=as_float64)
    chord: Scalar = eqx.field(converter=as_float64)
    a_h: Scalar = eqx.field(converter=as_float64)
    x_alpha: Scalar = eqx.field(converter=as_float64)
    mu: Scalar = eqx.field(converter=as_float64)
    r_alpha: Scalar = eqx.field(converter=as_float64)
    omega_flap: Scalar = eqx.field(converter=as_float64)
    omega_lag: Scalar = eqx.field(converter=as_float64)
    omega_torsion: Scalar = eqx.field(converter=as_float64)
    zeta_flap: Scalar = eqx.field(converter=as_float64, default=0.0)
    zeta_lag: Scalar = eqx.field(converter=as_float64, default=0.0)
    zeta_torsion: Scalar = eqx.field(converter=as_float64, default=0.0)
    rho: Scalar = eqx.field(converter=as_float64, default=1.225)
    pitch_rate_moment: bool = eqx.field(static=True, default=False, converter=to_flag)
    name: str = eqx.field(static=True, default="wing", converter=to_label)

    RULES: ClassVar = dict(
        span=POSITIVE, chord=POSITIVE, a_h=INSIDE_UNIT, x_alpha=FINITE, mu=POSITIVE,
        r_alpha=POSITIVE, omega_flap=POSITIVE, omega_lag=POSITIVE, omega_torsion=POSITIVE,
        zeta_flap=NONNEGATIVE, zeta_lag=NONNEGATIVE, zeta_torsion=NONNEGATIVE, rho=POSITIVE,
    )
    COUPLED: ClassVar = (Coupled(
        ("r_alpha", "x_alpha"), lambda r, x: r * r > x * x, "r_alpha",
        lambda r, x: (
            f"r_alpha = {r!r} is not allowed with x_alpha = {x!r}: r_α² must exceed "
            "x_α² (otherwise the inertia about the centre of mass is negative)")),)

    def to_model(self) -> Wing:
        return self.to_wing()

    def to_wing(self) -> Wing:
        """Dimensional wing by docs/theory.md §2.2 (m = μπρb², EI = mω²L⁴/β₁⁴,
        GJ = I_αω_α²L²(2/π)²).

        Traced parameters outside their ranges (inside jit/vmap, where nothing can raise)
        give a NaN mass, so that the dimensional wing is flagged by ``invalid_input()``
        too (a negative frequency would otherwise square into a valid stiffness)."""
        b = self.chord / 2
        m = self.mu * jnp.pi * self.rho * b**2
        if not all(is_concrete(getattr(self, f)) for f in self.RULES):
            m = jnp.where(self.invalid_input(), jnp.nan, m)
        inertia = m * self.r_alpha**2 * b**2
        return Wing(
            span=self.span, chord=self.chord, a_h=self.a_h, x_alpha=self.x_alpha,
            mass=m, inertia=inertia,
            ei_flap=m * self.omega_flap**2 * self.span**4 / BETA_1**4,
            ei_lag=m * self.omega_lag**2 * self.span**4 / BETA_1**4,
            gj=inertia * self.omega_torsion**2 * self.span**2 * (2 / jnp.pi) ** 2,
            c_flap=2 * self.zeta_flap * self.omega_flap * m,
            c_lag=2 * self.zeta_lag * self.omega_lag * m,
            c_torsion=2 * self.zeta_torsion * self.omega_torsion * inertia,
            rho=self.rho, pitch_rate_moment=self.pitch_rate_moment, name=self.name,
        )


AnyWing = Wing | NondimensionalWing


def tip_flap_state(modes, amplitude=1e-3) -> Float[Array, " 2n"]:
    """The default initial state of a wing: at rest, ``amplitude`` [m] of tip flap in flap
    mode 1. With aerojax's normalization ψ₁(1) = ±2 this is ``W₁ = amplitude / ψ₁(1)``.
    """
    modes = check_modes(modes)
    w1 = amplitude / float(bending_modes(np.ones(1), 1)[0, 0])
    return jnp.zeros(2 * modes.total).at[0].set(w1)


def as_wing(wing: AnyWing) -> Wing:
    """The dimensional :class:`Wing` of either description."""
    if isinstance(wing, NondimensionalWing):
        return wing.to_wing()
    if isinstance(wing, Wing):
        return wing
    raise AerojaxInputError(
        f"wing = {wing!r} is not allowed: it must be an aerojax.Wing or "
        "aerojax.NondimensionalWing (see aerojax.paper_wing, aerojax.load_wing)"
    )


_PAPER_CASES = {
    # The paper's Table 1 (docs/theory.md §9.1), x_α in aerojax's sign: aft of the axis.
    1: dict(a_h=-0.3, x_alpha=0.22, mu=48.0, omega_flap=26 * math.pi,
            omega_lag=172.6 * math.pi, omega_torsion=210 * math.pi),
    2: dict(a_h=-0.19, x_alpha=0.02, mu=36.8, omega_flap=18 * math.pi,
            omega_lag=254.6 * math.pi, omega_torsion=180 * math.pi),
}


def paper_wing_parameters(case: int) -> NondimensionalWing:
    """The paper's Table 1 wing ``case`` (1 or 2) in nondimensional form.

    Damping ratios ζ_w, ζ_v, ζ_θ = 0.02, 0.025, 0.031 read as in docs/theory.md §4, and the
    extra pitch-rate moment of the paper's Eq. (8) switched on.
    """
    if isinstance(case, bool) or not isinstance(case, int) or case not in _PAPER_CASES:
        raise AerojaxInputError(f"case = {case!r} is not allowed: it must be 1 or 2")
    return NondimensionalWing(
        span=0.6299, chord=0.1018, r_alpha=0.558, zeta_flap=0.02, zeta_lag=0.025,
        zeta_torsion=0.031, rho=1.1, pitch_rate_moment=True, name=f"case {case}",
        **_PAPER_CASES[case],
    )


def paper_wing(case: int) -> Wing:
    """The paper's Table 1 wing ``case`` (1 or 2) as a dimensional :class:`Wing`."""
    return paper_wing_parameters(case).to_wing()
