"""The generalized static loads F(U) on a wing's coordinates (docs/theory.md §13.1): the
structural loads (weight, concentrated force and moment; :mod:`aerojax.model.loads`) and
the steady aerodynamic load of the root incidence α₀. The static equilibrium solves
``K(U) q + f_nl(q) = F(U)``; the time-domain equations carry F as a constant force.
"""

from jaxtyping import Array, Float

from aerojax.aero.quasi_steady import quasi_steady_section
from aerojax.model.loads import StaticLoads, structural_loads


def applied_loads(model, speed, modes, loads: StaticLoads) -> Float[Array, " n"]:
    """F(U): the structural loads and the steady aerodynamic load of the root incidence
    α₀ (each strip part's stiffness acting on θ = α₀), on all coordinates."""
    strips = model.strips(modes)
    stiffness = quasi_steady_section(model, speed, strips).stiffness  # (G, 2, 2)
    incidence = -stiffness[..., :, 1] * loads.root_angle  # moved to the right-hand side
    return structural_loads(model, modes, loads) + model.line_loads(modes)(incidence)
