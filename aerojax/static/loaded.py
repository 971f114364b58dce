"""The loaded wing (docs/theory.md §13.3): a structural model with its static loads, and
its harmonic system about the equilibrium — what the frequency-domain (Theodorsen p-k)
searches need to run on the deformed wing exactly as on the straight one.

The equations of motion are linear in the aerodynamic loads, so about the equilibrium q*
the deformed wing is the straight wing's :class:`~aerojax.aero.unsteady.SplitSystem` on
all coordinates (lag with its structural mass, damping and stiffness and no
aerodynamics) plus the tangent of the Hodges–Dowell force, ``K₀ + ∂f_nl/∂q(q*)``. The
circulatory parts, and so any lift-deficiency factor C(k), are unchanged.
"""

from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from aerojax.aero.unsteady import HarmonicSystem, SplitSystem, harmonic_assembly
from aerojax.model.assembly import ModalSystem, Modes, with_lag
from aerojax.model.loads import StaticLoads
from aerojax.model.structure import StructuralModel
from aerojax.static.equilibrium import solve, tangent_with

#: Oscillatory eigenvalues within this fraction of |λ| of the imaginary axis count as
#: neutral, not unstable, while bracketing a crossing of the loaded wing: an undamped
#: mode that no load couples (the lag modes at low speed, where the equilibrium is still
#: the straight wing) sits on the axis to rounding.
NEUTRAL = 1e-9


class LoadedWing(eqx.Module):
    """A structural model with its static loads: the differentiable "wing" of the
    deformed-wing searches (every field of both is a parameter)."""

    model: StructuralModel
    loads: StaticLoads

    def reference_speed(self):
        return self.model.reference_speed()

    @property
    def semichord(self):
        return self.model.semichord


def _padded(flap_torsion, lag):
    """(…, n, n) flap–torsion blocks padded to all coordinates with ``lag`` (m × m)."""
    if lag.shape[0] == 0:
        return flap_torsion
    if flap_torsion.ndim == 2:
        return with_lag(flap_torsion, lag)
    return jnp.stack([with_lag(x, lag) for x in flap_torsion])


class LoadedHarmonicSystem(eqx.Module):
    """The loaded wing's counterpart of :class:`~aerojax.aero.unsteady.HarmonicSystem`,
    assembled once per (wing, loads, modes): the straight wing's polynomial in U and its
    structure on all coordinates; :meth:`at` solves the equilibrium at the speed and
    linearizes about it (the equilibrium is not polynomial in U)."""

    loaded: LoadedWing
    straight: HarmonicSystem
    structure: ModalSystem
    modes: Modes = eqx.field(static=True)
    #: Undamped modes that no load couples sit on the axis (:data:`NEUTRAL`).
    neutral_band: ClassVar[float] = NEUTRAL

    @property
    def still_air_stiffness(self) -> Float[Array, "n n"]:
        """The structural stiffness on all coordinates (a scale for determinants)."""
        return self.structure.stiffness

    @property
    def mass(self) -> Float[Array, "n n"]:
        """The mass on all coordinates (structure and apparent mass; speed-independent)."""
        lag = slice(self.modes.linear, self.modes.total)
        return _padded(self.straight.mass, self.structure.mass[lag, lag])

    def at(self, speed) -> SplitSystem:
        """The :class:`SplitSystem` of the wing linearized about its equilibrium at
        ``speed`` [m/s], on all coordinates."""
        model, modes, structure = self.loaded.model, self.modes, self.structure
        split = self.straight.at(speed)
        lag = slice(modes.linear, modes.total)
        zero = jnp.zeros((modes.lag, modes.lag))
        q = solve(model, speed, modes, self.loaded.loads, check_stability=False)[0]
        stiffness = _padded(split.stiffness, structure.stiffness[lag, lag])
        return SplitSystem(
            mass=self.mass,
            damping=_padded(split.damping, structure.damping[lag, lag]),
            stiffness=tangent_with(model, modes, stiffness, q),
            load=_padded(split.load, zero), rate=_padded(split.rate, zero),
            displacement=_padded(split.displacement, zero),
            semichords=split.semichords, semichord=split.semichord, speed=split.speed)


def frequency_system(model, modes) -> HarmonicSystem | LoadedHarmonicSystem:
    """The system every frequency-domain search runs on, assembled once: the straight
    wing's :class:`~aerojax.aero.unsteady.HarmonicSystem` (flap–torsion) or, for a
    :class:`LoadedWing`, its :class:`LoadedHarmonicSystem` (all coordinates). Both give
    ``at(U)`` (a :class:`SplitSystem`), ``still_air_stiffness`` and ``neutral_band``."""
    if isinstance(model, LoadedWing):
        layout = model.model.layout(modes)
        return LoadedHarmonicSystem(model, harmonic_assembly(model.model, layout),
                                    model.model.structural_system(layout), layout)
    return harmonic_assembly(model, modes)
