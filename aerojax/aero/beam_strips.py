"""Steady strip aerodynamics on the deformed exact beam (docs/theory.md §14.4).

Each element is a strip at its midpoint, in its deformed section frame R_m = [t₁ t₂ t₃]
(span tangent, chord aft, normal down; :meth:`ExactBeam.midpoint_frames`). The air
meets the root at α₀: in the wing frame its velocity is V = U (0, cos α₀, −sin α₀). Its
components in the section's plane, V_c = V·t₂ along the chord and V_n = V·t₃ along the
normal, give the local angle of attack and dynamic pressure

    α = atan2(−V_n, V_c),     q = ½ ρ (V_c² + V_n²)

(the spanwise component is left out: strip theory). The section carries the normal force
N = q c c_Nα α along −t₃ (up) at its quarter chord and the quarter-chord moment
q c² c_mα α about t₁, so about the reference axis the nose-up moment is
N b (½ + a_h) + q c² c_mα α. Both act per unit span; each node takes half of each
adjacent element's load (the loads are followers: they turn with the section and with the
local flow).
"""

from __future__ import annotations

import jax.numpy as jnp
from jaxtyping import Array, Float

from aerojax.model.exact_beam import ExactBeam


def strip_loads(beam: ExactBeam, speed, root_angle, q) -> tuple[Float[Array, "n 3"], ...]:
    """Per element: the aerodynamic force and moment per unit span in the wing frame
    [N/m, N·m/m] and the local angle of attack α [rad] (see the module docstring)."""
    frames = beam.midpoint_frames(q)
    t1, t2, t3 = frames[..., 0], frames[..., 1], frames[..., 2]
    air = speed * jnp.stack([jnp.zeros_like(root_angle), jnp.cos(root_angle),
                             -jnp.sin(root_angle)])
    v_c, v_n = t2 @ air, t3 @ air
    # no flow (U = 0): no load, and derivatives finite (atan2 is singular at the origin)
    still = (v_c == 0) & (v_n == 0)
    alpha = jnp.arctan2(-v_n, jnp.where(still, 1.0, v_c))
    pressure = 0.5 * beam.rho * (v_c**2 + v_n**2)
    normal = pressure * beam.chord * beam.lift_slope * alpha
    semichord = 0.5 * beam.chord
    moment = (normal * semichord * (0.5 + beam.a_h)
              + pressure * beam.chord**2 * beam.moment_slope * alpha)
    return -normal[:, None] * t3, moment[:, None] * t1, alpha


def aerodynamic_forces(beam: ExactBeam, speed, root_angle, q) -> Float[Array, "n 6"]:
    """The generalized forces of the steady strip loads on the coordinates: each
    element's force and moment times its length, half to each of its nodes."""
    force, moment, _ = strip_loads(beam, speed, root_angle, q)
    half = 0.5 * beam.lengths[:, None]
    zero = jnp.zeros((1, 3))
    at_nodes = (jnp.concatenate([half * force, zero]) + jnp.concatenate([zero, half * force]),
                jnp.concatenate([half * moment, zero])
                + jnp.concatenate([zero, half * moment]))
    return beam.nodal_forces(q, *at_nodes)
