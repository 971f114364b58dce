"""Flutter of the deformed wing (docs/theory.md §13.3): at each speed the wing is
linearized about its static equilibrium under the loads (root angle, gravity, concentrated
loads; :mod:`aerojax.static.equilibrium`), and the flutter speed is the first speed where
that linearization has an oscillatory eigenvalue in the right half-plane.

The search is the eigenvalue grid of :mod:`aerojax.linear.boundary` with a state matrix
that solves the equilibrium first (:func:`deformed_state_matrix`); its derivatives come
from the implicit function theorem on ``Re λ_c(U_F, p) = 0``, where λ_c depends on the
equilibrium through optimistix's implicit adjoint — both implicit functions are
differentiated, never the iterations.
"""

from __future__ import annotations

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp

from aerojax.core import dense
from aerojax.core.compile import jit
from aerojax.linear.boundary import (
    critical_eigenpair,
    flutter_grid_search,
    implicit_boundary,
    mark_invalid,
    not_found_speed,
    screen,
)
from aerojax.linear.results import FlutterResult, Status
from aerojax.model.loads import StaticLoads
from aerojax.model.structure import StructuralModel
from aerojax.static.equilibrium import EquilibriumStatus, solve
from aerojax.static.linearization import linearized_state_matrix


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


def deformed_state_matrix(loaded: LoadedWing, speed, modes, aero):
    """The first-order matrix at ``speed`` linearized about the equilibrium there."""
    q = solve(loaded.model, speed, modes, loaded.loads, check_stability=False)[0]
    return linearized_state_matrix(loaded.model, speed, modes, aero, q)


def deformed_eigenvalues(model, loads, speeds, modes, aero):
    """Eigenvalues of :func:`deformed_state_matrix` at each speed (the model prepared)."""
    loaded = LoadedWing(model, loads)
    return jax.vmap(lambda u: dense.eigvals(deformed_state_matrix(loaded, u, modes, aero)))(
        speeds)


@partial(jit, static_argnames=("modes", "n_grid", "aero"))
def deformed_flutter(model, loads, modes, u_max, n_grid, rtol, aero):
    """Flutter of the wing linearized about its equilibrium at each speed: the
    :class:`FlutterResult` with ``static_tip`` the equilibrium's tip deflection at U_F;
    ``NOT_CONVERGED`` where that equilibrium is not converged or does not exist."""
    model, u_max, rtol, invalid = screen(model, u_max, rtol, modes)
    bad_loads = loads.invalid_input()
    loaded = LoadedWing(model, loads.neutralized(bad_loads))
    state = partial(deformed_state_matrix, aero=aero)
    pair = partial(critical_eigenpair, state=state)
    root, status, _ = implicit_boundary(
        partial(flutter_grid_search, state), lambda w, u, m: pair(w, u, m)[0].real,
        loaded, modes, u_max, n_grid, rtol)
    lam, vec = pair(loaded, root, modes)
    q, static_status, _, _ = solve(model, root, modes, loaded.loads)
    status = jnp.where((status == Status.FOUND) & (static_status != EquilibriumStatus.CONVERGED),
                       Status.NOT_CONVERGED, status)
    status = mark_invalid(status, invalid | bad_loads)
    nan = jnp.where(status == Status.FOUND, 0.0, jnp.nan)
    shape = vec[: modes.total]
    shape = shape / shape[jnp.argmax(jnp.abs(jax.lax.stop_gradient(shape)))]
    return FlutterResult(
        speed=root + not_found_speed(status),
        frequency=lam.imag + nan,
        reduced_frequency=lam.imag * model.semichord / root + nan,
        eigenvalue=lam + nan,
        eigenvector=shape + nan,
        status=status,
        u_max=u_max,
        static_tip=model.tip_shapes(modes) @ q + nan,
    )
