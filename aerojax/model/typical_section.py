"""The 2-DOF pitch–plunge typical section (docs/theory.md §8; Hodges & Pierce Ch. 5;
Lee, Price & Wong 1999), a second structural model behind the same analyses as :class:`Wing`.

Per unit span, plunge ``h`` (positive down, like the wing's flap ``w``) and pitch ``α``
(nose up, like ``θ``), elastic axis ``a_h·b`` aft of mid-chord, centre of mass ``x_α·b``
aft of it:

    m ḧ + S α̈ + c_h ḣ + K_h h                  = −L_a
    S ḧ + I_α α̈ + c_α α̇ + K_α (α + β_α α³)     =  M_a

with ``S = m x_α b``, ``I_α = m r_α² b²``, ``K_h = m ω_h²``, ``K_α = I_α ω_α²`` and the
optional cubic pitch stiffness ``β_α`` of Lee, Price & Wong. The aerodynamic loads are
those of docs/theory.md §5 (and their unsteady forms), i.e. the wing's strip loads on a single
strip: the typical section is a one-strip "wing" whose mode integrals are all 1, which
is how :mod:`aerojax.aero.unsteady` treats it.
"""

from __future__ import annotations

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
    Coupled,
    to_flag,
    to_label,
)
from aerojax.model.assembly import ModalSystem, Modes
from aerojax.model.structure import StructuralModel
from aerojax.model.wing import Scalar, Wing, as_float64


class SectionCoordinates(Modes):
    """The typical section's coordinates ``q = (h, α)`` in the layout of :class:`Modes`:
    one "flap" coordinate (plunge h [m]), one "torsion" coordinate (pitch α [rad]) and no
    lag, so ``total = linear = 2``. Results of a section carry it as ``modes``
    (:func:`~aerojax.model.assembly.check_modes` never returns a zero lag count, so it
    names no wing). Its "fields" are h and α wherever asked, its lag zero."""

    __slots__ = ()
    spanwise = False

    def __str__(self) -> str:
        return "section (h, alpha)"

    @property
    def state_description(self) -> str:
        return "(h, α, ḣ, α̇) of the typical section"

    def field_shapes(self, xi) -> Float[Array, "3 k 2"]:
        out = np.zeros((3, int(np.prod(np.shape(xi))), 2))
        out[0, :, 0] = out[1, :, 1] = 1.0
        return jnp.asarray(out)


#: The coordinate layout of every typical section.
SECTION = SectionCoordinates(1, 1, 0)

#: Default initial pitch of a typical section [rad] (1°, as Lee, Price & Wong).
DEFAULT_SECTION_PITCH = float(np.radians(1.0))


def section_pitch_state(pitch=DEFAULT_SECTION_PITCH) -> Float[Array, " 4"]:
    """The default initial state of a typical section: at rest, pitched by ``pitch`` [rad]
    (default 1°), no plunge: ``y0 = (h, α, ḣ, α̇) = (0, pitch, 0, 0)``."""
    return jnp.zeros(4).at[1].set(jnp.asarray(pitch, dtype=jnp.float64))


class TypicalSection(StructuralModel):
    """Pitch–plunge airfoil, dimensional (SI, per unit span).

    Attributes:
        semichord: b [m].
        a_h: elastic axis aft of mid-chord [semi-chords], |a_h| < 1.
        x_alpha: centre of mass aft of the elastic axis [semi-chords].
        mass: m [kg/m].
        inertia: I_α about the elastic axis [kg·m].
        k_plunge: K_h [N/m²].   k_pitch: K_α [N·m/m/rad].
        c_plunge: c_h [N·s/m²].   c_pitch: c_α [N·s].
        cubic_pitch: β_α, pitch stiffness K_α(α + β_α α³ + β₅ α⁵) [1/rad²] (0 = linear).
        quintic_pitch: β₅ [1/rad⁴] (0 = none): a softening cubic with a hardening quintic
            gives a subcritical Hopf bifurcation whose branch folds back (docs/theory.md
            §12.5).
        rho: air density [kg/m³].
        pitch_rate_moment: the paper's extra pitch-rate moment (docs/theory.md §5.1); static,
            off by default (it is not part of the published typical-section cases).
        name: label. Static.
    """

    semichord: Scalar = eqx.field(converter=as_float64)
    a_h: Scalar = eqx.field(converter=as_float64)
    x_alpha: Scalar = eqx.field(converter=as_float64)
    mass: Scalar = eqx.field(converter=as_float64)
    inertia: Scalar = eqx.field(converter=as_float64)
    k_plunge: Scalar = eqx.field(converter=as_float64)
    k_pitch: Scalar = eqx.field(converter=as_float64)
    c_plunge: Scalar = eqx.field(converter=as_float64, default=0.0)
    c_pitch: Scalar = eqx.field(converter=as_float64, default=0.0)
    cubic_pitch: Scalar = eqx.field(converter=as_float64, default=0.0)
    quintic_pitch: Scalar = eqx.field(converter=as_float64, default=0.0)
    rho: Scalar = eqx.field(converter=as_float64, default=1.225)
    pitch_rate_moment: bool = eqx.field(static=True, default=False, converter=to_flag)
    name: str = eqx.field(static=True, default="typical section", converter=to_label)

    RULES: ClassVar = dict(
        semichord=POSITIVE, a_h=INSIDE_UNIT, x_alpha=FINITE, mass=POSITIVE,
        inertia=POSITIVE, k_plunge=POSITIVE, k_pitch=POSITIVE, c_plunge=NONNEGATIVE,
        c_pitch=NONNEGATIVE, cubic_pitch=FINITE, quintic_pitch=FINITE, rho=NONNEGATIVE,
    )
    COUPLED: ClassVar = (Coupled(
        ("inertia", "mass", "x_alpha", "semichord"),
        lambda i, m, x, b: i - m * (x * b) ** 2 > 0, "inertia",
        lambda i, m, x, b: (
            f"inertia = {i!r} is not allowed: I_α − m(x_α b)² = {i - m * (x * b) ** 2!r} "
            "must be > 0 (equivalently r_α² > x_α²)")),)

    # derived ----------------------------------------------------------------------
    @property
    def chord(self) -> Scalar:
        return 2 * self.semichord

    # The section properties shared with the wing, by the same formulas (docs/theory.md §2):
    # S = m x_α b, r_α = √(I_α/m)/b, μ = m/(πρb²).
    static_moment = Wing.static_moment
    r_alpha = Wing.r_alpha
    mu = Wing.mu

    @property
    def omega_plunge(self) -> Scalar:
        """ω_h = √(K_h/m) [rad/s]."""
        return jnp.sqrt(self.k_plunge / self.mass)

    @property
    def omega_torsion(self) -> Scalar:
        """ω_α = √(K_α/I_α) [rad/s] (named as the wing's, so speed scales agree)."""
        return jnp.sqrt(self.k_pitch / self.inertia)

    #: U_D = b ω_α √(μ r_α² / (1 + 2a_h)) [m/s] (Hodges & Pierce Ch. 5; the wing's
    #: strip-theory formula with K_α = I_α ω_α²); inf for a_h ≤ −½ or in vacuum.
    divergence_speed_closed_form = Wing.divergence_speed_closed_form
    #: b ω_α √μ [m/s], the speed scale that sizes the searches (as for the wing).
    reference_speed = Wing.reference_speed

    # The structural-model interface (aerojax.model.structure) ----------------------------
    #: Runaway threshold: |h|/b, |α| [rad]. Higher than the wing's: the section's structure
    #: is linear in h and (for β_α ≥ 0) hardening in α, so its bounded LCOs can exceed a
    #: semi-chord of plunge (Lee–Price–Wong, β_α = 3, at 1.2 U*: |h|/b ≈ 1.1); only a
    #: softening β_α < 0 or a linear model above U* runs away.
    runaway_limit: ClassVar[float] = 10.0

    def layout(self, modes=None) -> SectionCoordinates:
        """:data:`SECTION`, whatever the mode counts asked (q = (h, α))."""
        return SECTION

    @property
    def reference_length(self) -> Scalar:
        """The semi-chord b [m]."""
        return self.semichord

    def structural_system(self, modes=None, *, include_lag: bool = True) -> ModalSystem:
        """Linear structural M, C, K on q = (h, α)."""
        m, s, i = self.mass, self.static_moment, self.inertia
        zero = jnp.zeros(())
        return ModalSystem(
            jnp.array([[m, s], [s, i]]),
            jnp.array([[self.c_plunge, zero], [zero, self.c_pitch]]),
            jnp.array([[self.k_plunge, zero], [zero, self.k_pitch]]),
        )

    def strip_projection(self, modes=None):
        """The identity: the section is one strip whose mode integrals are all 1."""
        return lambda section: section

    def weight(self, modes=None) -> Float[Array, "2 2"]:
        """(m, S) per unit span along +h (down); no chordwise coordinate."""
        return jnp.stack([jnp.stack([self.mass, self.static_moment]), jnp.zeros(2)])

    def line_loads(self, modes=None):
        """The identity: the section's loads are per unit span."""
        return lambda loads: loads[0]

    def nonlinear_potential(self, q: Float[Array, " 2"], modes=None) -> Float[Array, ""]:
        """Potential of the pitch stiffness beyond the linear one:
        K_α (¼ β_α α⁴ + ⅙ β₅ α⁶) [J/m]."""
        a2 = q[1] ** 2
        return self.k_pitch * a2 * a2 * (0.25 * self.cubic_pitch
                                         + self.quintic_pitch * a2 / 6.0)

    def nonlinear_force(self, q: Float[Array, " 2"], modes=None) -> Float[Array, " 2"]:
        """Pitch restoring force beyond the linear stiffness: (0, K_α (β_α α³ + β₅ α⁵)), the
        gradient of :meth:`nonlinear_potential` (as the wing's f_nl is of its V_nl)."""
        return super().nonlinear_force(q, modes)

    def rest_state(self, modes=None) -> Float[Array, " 4"]:
        """Pitched by 1° at rest (:func:`section_pitch_state`)."""
        return section_pitch_state()


#: The allowed values of :func:`typical_section`'s nondimensional parameters.
_FACTORY_RULES = dict(
    mu=POSITIVE, r_alpha=POSITIVE, frequency_ratio=POSITIVE, semichord=POSITIVE,
    omega_pitch=POSITIVE, rho=POSITIVE, a_h=INSIDE_UNIT, x_alpha=FINITE,
    zeta_plunge=NONNEGATIVE, zeta_pitch=NONNEGATIVE, cubic_pitch=FINITE,
    quintic_pitch=FINITE,
)


def typical_section(*, mu, a_h, x_alpha, r_alpha, frequency_ratio, semichord=1.0,
                    omega_pitch=1.0, rho=1.0, zeta_plunge=0.0, zeta_pitch=0.0,
                    cubic_pitch=0.0, quintic_pitch=0.0,
                    name="typical section") -> TypicalSection:
    """A :class:`TypicalSection` from the usual nondimensional parameters.

    ``frequency_ratio`` = ω_h/ω_α (Lee–Price–Wong's ω̄, Hodges–Pierce's σ). With the
    defaults b = 1 m, ω_α = 1 rad/s, ρ = 1 kg/m³ a speed in m/s equals U* = U/(bω_α).
    Damping ratios give c_h = 2ζ_hω_h m, c_α = 2ζ_αω_α I_α. Traced parameters are
    checked only through the section's :meth:`~TypicalSection.invalid_input` (a negative
    ``frequency_ratio`` or ``omega_pitch`` is invisible there: K = mω² is positive).
    """
    args = dict(mu=mu, r_alpha=r_alpha, frequency_ratio=frequency_ratio,
                semichord=semichord, omega_pitch=omega_pitch, rho=rho, a_h=a_h,
                x_alpha=x_alpha, zeta_plunge=zeta_plunge, zeta_pitch=zeta_pitch,
                cubic_pitch=cubic_pitch, quintic_pitch=quintic_pitch)
    for name_, bound in _FACTORY_RULES.items():
        bound.check(name_, args[name_])
    mu, r_alpha, frequency_ratio, omega_pitch, rho, zeta_plunge, zeta_pitch = (
        as_float64(v) for v in (mu, r_alpha, frequency_ratio, omega_pitch, rho, zeta_plunge,
                          zeta_pitch))
    b = as_float64(semichord)
    m = mu * jnp.pi * rho * b**2
    inertia = m * r_alpha**2 * b**2
    omega_h = frequency_ratio * omega_pitch
    return TypicalSection(
        semichord=b, a_h=a_h, x_alpha=x_alpha, mass=m, inertia=inertia,
        k_plunge=m * omega_h**2, k_pitch=inertia * omega_pitch**2,
        c_plunge=2 * zeta_plunge * omega_h * m, c_pitch=2 * zeta_pitch * omega_pitch * inertia,
        cubic_pitch=cubic_pitch, quintic_pitch=quintic_pitch, rho=rho, name=name,
    )
