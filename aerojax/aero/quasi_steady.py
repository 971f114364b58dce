"""Quasi-steady strip aerodynamics (docs/theory.md §5.1; the paper's Eqs. (7)–(9)).

Per unit span, with ``w`` (down) playing Theodorsen's ``h`` and ``θ`` his ``α``,

    L_a = πρb²(ẅ + Uθ̇ − b a_h θ̈) + 2πρUb (ẇ + Uθ + b(½−a_h)θ̇)            (lift, up)
    M_a = πρb²(b a_h ẅ − Ub(½−a_h)θ̇ − b²(⅛+a_h²)θ̈)
          + 2πρUb²(a_h+½)(ẇ + Uθ + b(½−a_h)θ̇) − (1/16)πρUc³θ̇             (nose up)

The last term is the paper's extra pitch-rate moment (``Wing.pitch_rate_moment``).
Moved to the left-hand side of the equations of motion (flap gets +L_a, torsion −M_a),
they are a section mass, damping and stiffness acting on (w, θ):
``M_a ẍ + C_a(U) ẋ + K_a(U) x`` with ``x = (w, θ)``.
"""

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from aerojax.core.dense import spd_inverse
from aerojax.model.assembly import ModalSystem, with_lag
from aerojax.model.structure import StructuralModel, as_model


class SectionAero(eqx.Module):
    """Section aerodynamic matrices on (w, θ), all 2×2: the generalized loads are
    ``−(mass ẍ + damping ẋ + stiffness x)``."""

    mass: Float[Array, "2 2"]
    damping: Float[Array, "2 2"]
    stiffness: Float[Array, "2 2"]


def _matrix(a11, a12, a21, a22):
    """2×2 matrices from broadcast entries: shape (..., 2, 2)."""
    a11, a12, a21, a22 = jnp.broadcast_arrays(a11, a12, a21, a22)
    return jnp.stack([jnp.stack([a11, a12], -1), jnp.stack([a21, a22], -1)], -2)


def quasi_steady_section(wing: StructuralModel, speed, strips=None) -> SectionAero:
    """Quasi-steady section matrices at freestream ``speed`` [m/s] (docs/theory.md §5.1):
    of the wing's reference section (2×2), or of each part of its
    :class:`~aerojax.model.structure.StripParts` (G×2×2: their semichords and elastic
    axes; air density and pitch-rate term the wing's)."""
    b, a = (wing.semichord, wing.a_h) if strips is None else (strips.semichord, strips.a_h)
    rho, u = wing.rho, speed
    q = jnp.pi * rho
    pitch = 0.5 if wing.pitch_rate_moment else 0.0
    mass = (q * b**2)[..., None, None] * _matrix(1.0, -b * a, -b * a, b**2 * (1 / 8 + a**2))
    damping = (q * b * u)[..., None, None] * _matrix(
        2.0, 2 * b * (1 - a), -2 * b * (a + 0.5), b**2 * (-2 * a * (0.5 - a) + pitch))
    stiffness = (q * b * u**2)[..., None, None] * _matrix(0.0, 2.0, 0.0, -2 * b * (a + 0.5))
    return SectionAero(mass, damping, stiffness)


def aerodynamic_system(model: StructuralModel, speed, modes, *,
                       include_lag: bool = True) -> ModalSystem:
    """Generalized quasi-steady aerodynamic mass, damping and stiffness: the section
    matrices of each strip part Galerkin-projected (docs/theory.md §3.3) on the model's
    coordinates ``modes`` (a layout) and summed, with zero rows and columns for lag (no
    lag aerodynamics)."""
    strips = model.strips(modes)
    section = quasi_steady_section(model, speed, strips)
    mats = [jnp.sum(strips.project(x), axis=0)
            for x in (section.mass, section.damping, section.stiffness)]
    if include_lag and modes.lag:
        zero_lag = jnp.zeros((modes.lag, modes.lag))
        mats = [with_lag(x, zero_lag) for x in mats]
    return ModalSystem(*mats)


class QuasiSteadySystem(eqx.Module):
    """The quasi-steady ``M, C(U), K(U)`` as polynomials in U, assembled once per (model,
    modes) for the searches that visit many speeds (docs/theory.md §5.1: the aerodynamic
    damping is ∝ U, the stiffness ∝ U²): ``M``, ``C = C_s + U C_a``,
    ``K = K_s + U² K_a``."""

    mass: Float[Array, "n n"]
    damping0: Float[Array, "n n"]
    damping1: Float[Array, "n n"]
    stiffness0: Float[Array, "n n"]
    stiffness2: Float[Array, "n n"]

    def at(self, speed) -> ModalSystem:
        """The :class:`~aerojax.model.assembly.ModalSystem` at ``speed`` [m/s]."""
        return ModalSystem(self.mass, self.damping0 + speed * self.damping1,
                           self.stiffness0 + speed**2 * self.stiffness2)


def quasi_steady_assembly(wing, modes=(4, 2, 2), *,
                          include_lag: bool = True) -> QuasiSteadySystem:
    """The :class:`QuasiSteadySystem` of any structural model (a typical section: on
    q = (h, α), ``modes`` ignored); with ``include_lag=False`` the flap–torsion block only
    (lag decouples linearly)."""
    model = as_model(wing)
    modes = model.layout(modes)
    s = model.structural_system(modes, include_lag=include_lag)
    a = aerodynamic_system(model, 1.0, modes, include_lag=include_lag)  # at U = 1
    return QuasiSteadySystem(s.mass + a.mass, s.damping, a.damping, s.stiffness, a.stiffness)


def assemble(wing, speed, modes=(4, 2, 2), *, include_lag: bool = True) -> ModalSystem:
    """Aeroelastic ``M, C(U), K(U)`` at ``speed`` [m/s], quasi-steady aerodynamics, of any
    structural model (a typical section: on q = (h, α), ``modes`` ignored).

    With ``include_lag=False`` only the flap–torsion block (lag decouples linearly). The
    aerodynamic terms are formed at the speed (not as :func:`quasi_steady_assembly`'s
    ``U·C_a``, ``U²·K_a``, which differ in the last bits): the static equilibrium of a loaded
    wing near a fold is sensitive to them, and its answers stay as they were.
    """
    model = as_model(wing)
    modes = model.layout(modes)
    s = model.structural_system(modes, include_lag=include_lag)
    a = aerodynamic_system(model, speed, modes, include_lag=include_lag)
    return ModalSystem(s.mass + a.mass, s.damping + a.damping, s.stiffness + a.stiffness)


def first_order_rhs(model: StructuralModel, speed, modes, *, nonlinear: bool = True,
                    force=None):
    """``f(t, y)`` of ``ẏ = f`` with ``y = (q, q̇)`` on all coordinates (docs/theory.md §1.3,
    §7): ``q̈ = −M⁻¹(C q̇ + K q + f_nl(q) − F)`` with the quasi-steady ``M, C(U), K(U)`` and
    a constant generalized force F (``force``, static loads §13.1; default none).
    Returns ``(rhs, N)``, N the number of coordinates."""
    modes = model.layout(modes)
    system = assemble(model, speed, modes)
    n = modes.total
    inv_mass = spd_inverse(system.mass)
    k_over_m = inv_mass @ system.stiffness
    c_over_m = inv_mass @ system.damping

    def rhs(t, y, args=None):
        q, qd = y[:n], y[n:]
        acc = -(k_over_m @ q + c_over_m @ qd)
        if nonlinear:
            acc = acc - inv_mass @ model.nonlinear_force(q, modes)
        if force is not None:
            acc = acc + inv_mass @ force
        return jnp.concatenate([qd, acc])

    return rhs, n
