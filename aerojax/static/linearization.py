"""The wing linearized about its static equilibrium (docs/theory.md §13.3): the
first-order matrix of any time-domain aerodynamic model on all coordinates (flap,
torsion and lag: the deformed wing couples lag), as the Jacobian of the same equations
of motion the time integration solves, taken at the equilibrium by autodiff."""

import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from aerojax.aero.models import AerodynamicModel


def linearized_state_matrix(model, speed, modes, aero: AerodynamicModel,
                            deflection) -> Float[Array, "m m"]:
    """``A = ∂f/∂y`` at ``y = (q*, 0, 0)`` of the equations of motion ``ẏ = f(y)`` of
    ``aero`` (:meth:`~aerojax.AerodynamicModel.first_order_rhs`) with q* =
    ``deflection``. The equations are linear in the velocities and the aerodynamic lag
    states and the constant loads do not enter their Jacobian, so this is the exact
    linearization about the equilibrium: the Hodges–Dowell force adds its tangent
    ∂f_nl/∂q(q*) to the stiffness (zero at q* = 0, where the matrix is the straight
    wing's, lag decoupled)."""
    rhs, _ = aero.first_order_rhs(model, speed, modes, nonlinear=True)
    size = aero.state_size(model, modes)
    y = jnp.zeros(size).at[: deflection.shape[0]].set(deflection)
    return jax.jacfwd(lambda y_: rhs(0.0, y_))(y)
