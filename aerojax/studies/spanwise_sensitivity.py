"""Spanwise sensitivities of the flutter speed (docs/theory.md §11.5): exact derivatives
of U_F with respect to every entry of a wing's station table and of its concentrated
masses — where to add stiffness or move mass.

``dU_F/dGJ_e`` is the derivative with respect to the torsional stiffness of element e; its
*density* ``(dU_F/dGJ_e)/L_e`` [m/s per N·m² per m] is the functional derivative
δU_F/δGJ(x), the change of U_F per unit of GJ added along a unit length at x, which is
what a figure along the span shows. All come from one reverse-mode pass through the
flutter search (the implicit function theorem, docs/theory.md §6.7).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float, Int

from aerojax.core.errors import AerojaxInputError
from aerojax.linear.flutter import DEFAULT_N_GRID, flutter
from aerojax.model.spanwise import ELEMENT_RULES, SpanwiseWing

#: The element columns differentiated (the damping columns do not move U_F at zero damping
#: in a useful way and are left out).
ELEMENT_FIELDS = ("gj", "ei_flap", "ei_lag", "mass", "inertia", "cg_offset")
#: The concentrated-mass columns differentiated.
MASS_FIELDS = ("mass", "chordwise", "station")


class SpanwiseSensitivity(eqx.Module):
    """dU_F with respect to a station table.

    Attributes:
        speed: flutter speed U_F [m/s] (inf where not found).
        frequency_hz: flutter frequency [Hz].
        status: the flutter search's :class:`~aerojax.Status`.
        stations: element boundaries [m], shape (N+1,).
        element: ``{field: dU_F/d(field of element e)}``, each shape (N,) [m/s per unit of
            the field], for :data:`ELEMENT_FIELDS`.
        masses: ``{field: dU_F/d(field of mass p)}``, each shape (P,), for
            :data:`MASS_FIELDS` (mass [m/s per kg], chordwise offset and station [m/s per m]).
        mass_stations: the concentrated masses' stations [m], shape (P,).
    """

    speed: Float[Array, ""]
    frequency_hz: Float[Array, ""]
    status: Int[Array, ""]
    stations: Float[Array, " n1"]
    element: dict[str, Float[Array, " n"]]
    masses: dict[str, Float[Array, " p"]]
    mass_stations: Float[Array, " p"]

    def density(self, field: str) -> Float[Array, " n"]:
        """``(dU_F/d field_e) / L_e``: the derivative per unit length along the span."""
        return self.element[field] / jnp.diff(self.stations)


def flutter_sensitivity(wing: SpanwiseWing, modes=(6, 3, 1), *, aero="quasi_steady",
                        method: str = "auto", u_max=None,
                        n_grid: int = DEFAULT_N_GRID) -> SpanwiseSensitivity:
    """U_F of ``wing`` and its exact derivatives with respect to every table entry (see
    the module docstring). Arguments as for :func:`aerojax.flutter` (the call is concrete,
    so a search that cannot certify its answer falls back as there, and the derivative is
    the fallback's)."""
    if not isinstance(wing, SpanwiseWing):
        raise AerojaxInputError(
            f"wing = {wing!r} is not allowed: spanwise sensitivities need an "
            "aerojax.SpanwiseWing (a station table; aerojax.pazy_wing, a [stations] file)")

    # one entry per element in every column, so that each gets its own derivative
    columns = list(ELEMENT_RULES)
    wing = eqx.tree_at(lambda w: [getattr(w, k) for k in columns], wing,
                       [jnp.broadcast_to(getattr(wing, k), (wing.n_elements,)) for k in columns])

    def speed(w):
        res = flutter(w, modes, aero=aero, method=method, u_max=u_max, n_grid=n_grid)
        return res.speed, res

    (value, result), grad = jax.value_and_grad(speed, has_aux=True)(wing)
    return SpanwiseSensitivity(
        speed=value, frequency_hz=result.frequency / (2 * jnp.pi), status=result.status,
        stations=wing.stations,
        element={k: getattr(grad, k) for k in ELEMENT_FIELDS},
        masses={k: getattr(grad.masses, k) for k in MASS_FIELDS},
        mass_stations=wing.masses.station,
    )
