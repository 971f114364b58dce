"""Static loads on a wing (docs/theory.md §13.1): a root angle of attack, gravity and a
concentrated force and moment, as one PyTree that the equilibrium, the flutter search
and the time integration accept, and their structural part as generalized forces.

Conventions (docs/theory.md §1): w is positive down, v aft, θ nose up. The root angle α₀
turns the whole wing nose up about its axis: the air sees the incidence α₀ + θ(x), and
gravity (down in the air's frame) has the components g cos α₀ along +w and g sin α₀ along
+v in the wing's — the Tang–Dowell tests, which turn the wing on its root from 0 to 90°,
are this with no flow. Angles are in radians here (degrees on the command line).
"""

from __future__ import annotations

from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.core.errors import FINITE, NONNEGATIVE, Bound, Validated, to_f64

Scalar = Float[Array, ""]

#: Standard gravity [m/s²], the CLI's ``--gravity`` without a value.
STANDARD_GRAVITY = 9.80665


class StaticLoads(Validated):
    """Static loads on a wing, SI units (docs/theory.md §13.1).

    Attributes:
        root_angle: α₀ [rad], the incidence of the whole wing (nose up), |α₀| ≤ π/2.
        gravity: g [m/s²] >= 0 (0: none; :data:`STANDARD_GRAVITY` is Earth's).
        tip_force: a concentrated force [N], positive up (along −w, the lift's direction).
        tip_moment: a concentrated moment [N·m], positive nose up.
        load_station: where ``tip_force`` and ``tip_moment`` act, as a fraction of the span
            in [0, 1] (1: the tip; ignored by the typical section, whose loads are per unit
            span).

    The fields are JAX arrays: every result is differentiable with respect to them, and a
    batch of loads (array fields) goes through ``jax.vmap``.
    """

    root_angle: Scalar = eqx.field(converter=to_f64, default=0.0)
    gravity: Scalar = eqx.field(converter=to_f64, default=0.0)
    tip_force: Scalar = eqx.field(converter=to_f64, default=0.0)
    tip_moment: Scalar = eqx.field(converter=to_f64, default=0.0)
    load_station: Scalar = eqx.field(converter=to_f64, default=1.0)

    RULES: ClassVar = dict(
        root_angle=Bound(-np.pi / 2 - 1e-12, np.pi / 2 + 1e-12,
                         text="an angle in [-π/2, π/2] rad (±90°)"),
        gravity=NONNEGATIVE, tip_force=FINITE, tip_moment=FINITE,
        load_station=Bound(0.0, 1.0 + 1e-15, closed=True, text="a span fraction in [0, 1]"),
    )

    @property
    def name(self) -> str:
        return "static loads"

    def scaled(self, factor) -> StaticLoads:
        """The loads times ``factor`` (a continuation parameter in [0, 1]): the root angle,
        gravity and the concentrated loads scaled, the station kept."""
        return StaticLoads(self.root_angle * factor, self.gravity * factor,
                           self.tip_force * factor, self.tip_moment * factor,
                           self.load_station)


def no_loads() -> StaticLoads:
    """Zero loads: the straight wing."""
    return StaticLoads()


def structural_loads(model, modes, loads: StaticLoads) -> Float[Array, " n"]:
    """The generalized forces of gravity and the concentrated loads on all coordinates
    (the aerodynamic part of the root angle is the aerodynamics', docs/theory.md §13.1)."""
    weight = model.weight(modes)
    gravity = loads.gravity * (jnp.cos(loads.root_angle) * weight[0]
                               + jnp.sin(loads.root_angle) * weight[1])
    rows = model.field_shapes(modes, jnp.reshape(loads.load_station, (1,)))[:, 0, :]
    return gravity - loads.tip_force * rows[0] + loads.tip_moment * rows[1]
