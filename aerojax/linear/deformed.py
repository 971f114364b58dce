"""Flutter of the deformed wing (docs/theory.md §13.3): at each speed the wing is
linearized about its static equilibrium under the loads (root angle, gravity, concentrated
loads; :mod:`aerojax.static.equilibrium`), and the flutter speed is the first speed where
that linearization has an oscillatory eigenvalue in the right half-plane.

The search is the eigenvalue grid of :mod:`aerojax.linear.boundary` with a state matrix
that solves the equilibrium first (:func:`deformed_state_matrix`), on all coordinates:
undamped modes that no load couples sit on the imaginary axis, so the grid brackets the
first eigenvalue to leave a thin neutral band (:data:`NEUTRAL`) and Newton on that
eigenvalue, tracked by inverse iteration, then places the crossing at Re λ = 0 exactly.
The derivatives come from the implicit function theorem on ``Re λ_c(U_F, p) = 0``, where
λ_c depends on the equilibrium through optimistix's implicit adjoint — both implicit
functions are differentiated, never the iterations.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp

from aerojax.aero.models import Wagner
from aerojax.core import dense
from aerojax.core.compile import jit
from aerojax.core.implicit import eigenpair_near
from aerojax.linear.boundary import (
    crossing_result,
    eigenvalue_crossing,
    fallback_n_grid,
    grid_speeds,
    implicit_boundary,
    mark_invalid,
    oscillatory_real_parts,
    screen,
)
from aerojax.linear.pk import (
    matched_point_search,
    matched_result,
    pk_branches,
    with_march_fallback,
)
from aerojax.linear.results import Status
from aerojax.static.equilibrium import EquilibriumStatus, solve
from aerojax.static.linearization import linearized_state_matrix
from aerojax.static.loaded import NEUTRAL, LoadedWing


def deformed_state_matrix(loaded: LoadedWing, speed, modes, aero):
    """The first-order matrix at ``speed`` linearized about the equilibrium there."""
    q = solve(loaded.model, speed, modes, loaded.loads, check_stability=False)[0]
    return linearized_state_matrix(loaded.model, speed, modes, aero, q)


def deformed_eigenvalues(model, loads, speeds, modes, aero):
    """Eigenvalues of :func:`deformed_state_matrix` at each speed (the model prepared);
    for Theodorsen's C(k) the p-k roots of the loaded wing continued along ``speeds``
    (:func:`aerojax.linear.pk.pk_branches`, all coordinates)."""
    loaded = LoadedWing(model, loads)
    if not aero.has_state_matrix:
        return pk_branches(loaded, speeds, modes, aero)
    return jax.vmap(lambda u: dense.eigvals(deformed_state_matrix(loaded, u, modes, aero)))(
        speeds)


#: Newton steps that polish the crossing on the tracked eigenvalue.
POLISH_STEPS = 4


def neutral_scores(values):
    """``Re λ − NEUTRAL·|λ|`` of the oscillatory eigenvalues (last axis), −inf for the
    others: the margin of the loaded wing's crossing is their maximum."""
    scores = oscillatory_real_parts(values)
    return jnp.where(jnp.isneginf(scores), scores, scores - NEUTRAL * jnp.abs(values))


def crossing_search(state, loaded, modes, u_max, n_grid, rtol):
    """``(root, status, λ_c)``: the first crossing of ``max`` :func:`neutral_scores` on the
    eigenvalue grid (:func:`aerojax.linear.boundary.eigenvalue_crossing`), then Newton on
    the real part of that eigenvalue, tracked by inverse iteration, to Re λ_c = 0 exactly."""
    root, status = eigenvalue_crossing(
        lambda u: dense.eigvals(state(loaded, u, modes)), neutral_scores,
        grid_speeds(loaded, u_max, n_grid), rtol)

    def most_critical(values):
        return values[jnp.argmax(neutral_scores(values))]

    # One state matrix per step, the equilibrium solved at one place in the program: the
    # first step takes the shift from the spectrum at the root, the last only evaluates
    # the tracked eigenvalue at the polished speed.
    def polish(i, carry):
        u, shift = carry
        a, d_a = jax.jvp(lambda v: state(loaded, v, modes), (u,), (jnp.ones(()),))
        shift = jax.lax.cond(i == 0, lambda: most_critical(dense.eigvals(a)), lambda: shift)
        (lam_u, _), (d_lam, _) = jax.jvp(lambda m: eigenpair_near(m, shift), (a,), (d_a,))
        step = lam_u.real / jnp.where(d_lam.real != 0, d_lam.real, 1.0)
        u_next = jnp.where(i == POLISH_STEPS, u, jnp.clip(u - step, 0.5 * u, 1.5 * u))
        return u_next, lam_u

    polished, lam_final = jax.lax.fori_loop(0, POLISH_STEPS + 1, polish,
                                            (root, jnp.zeros((), complex)))
    found = status == Status.FOUND
    off_axis = jnp.abs(lam_final.real) > POLISH_CHECK * jnp.abs(lam_final)
    status = jnp.where(found & off_axis, Status.NOT_CONVERGED, status).astype(jnp.int32)
    return jnp.where(found, polished, root), status, lam_final


#: The polished crossing must leave Re λ_c within this fraction of |λ_c| of zero.
POLISH_CHECK = 1e-11


def _at_equilibrium(model, loads, modes, root, status, invalid):
    """``(status, static tip, q*)`` at the crossing: ``NOT_CONVERGED`` where its equilibrium
    is not converged or does not exist, ``INVALID_INPUT`` where ``invalid``."""
    q, static_status, _, _ = solve(model, root, modes, loads)
    status = jnp.where((status == Status.FOUND) & (static_status != EquilibriumStatus.CONVERGED),
                       Status.NOT_CONVERGED, status)
    return mark_invalid(status, invalid), model.tip_shapes(modes) @ q, q


def _screened(model, loads, u_max, rtol, modes):
    """:func:`aerojax.linear.boundary.screen` and the loads' own screening:
    ``(loaded wing, u_max, rtol, invalid)``."""
    model, u_max, rtol, invalid = screen(model, u_max, rtol, modes)
    bad_loads = loads.invalid_input()
    return LoadedWing(model, loads.neutralized(bad_loads)), u_max, rtol, invalid | bad_loads


@partial(jit, static_argnames=("modes", "n_grid", "aero"))
def _eigenvalue_flutter(model, loads, modes, u_max, n_grid, rtol, aero):
    """Flutter of a time-domain ``aero`` on the eigenvalue grid of the deformed wing."""
    loaded, u_max, rtol, invalid = _screened(model, loads, u_max, rtol, modes)
    state = partial(deformed_state_matrix, aero=aero)

    def pair(w, u, m, shift):
        return eigenpair_near(state(w, u, m), shift)

    root, status, _, shift = implicit_boundary(
        partial(crossing_search, state), lambda w, u, m, c: pair(w, u, m, c)[0].real,
        loaded, modes, u_max, n_grid, rtol)
    # the crossing's eigenpair about the equilibrium solved once for it and its status
    status, tip, q = _at_equilibrium(loaded.model, loaded.loads, modes, root, status, invalid)
    lam, vec = eigenpair_near(linearized_state_matrix(loaded.model, root, modes, aero, q), shift)
    return crossing_result(loaded.model, root, status, lam, vec, u_max, modes.total,
                           static_tip=tip)


_WAGNER_STATE = partial(deformed_state_matrix, aero=Wagner())


def wagner_crossing(_system, loaded, modes, u_max, n_grid, rtol):
    """``(U, status, λ)``: the deformed wing's first crossing with Wagner aerodynamics
    (:func:`crossing_search`), where the continuation to Theodorsen's matched point starts
    (the deformed state matrix solves the equilibrium itself: the frequency-domain system
    is not used)."""
    return crossing_search(_WAGNER_STATE, loaded, modes, u_max, n_grid, rtol)


@partial(jit, static_argnames=("modes", "n_grid", "aero", "march"))
def _matched_point_flutter(model, loads, modes, u_max, n_grid, rtol, aero, march=False):
    """Flutter of a frequency-domain ``aero`` (Theodorsen's C(k)) about the equilibrium:
    :func:`aerojax.linear.pk.matched_point_search` on the loaded wing."""
    loaded, u_max, rtol, invalid = _screened(model, loads, u_max, rtol, modes)
    y, status, shape = matched_point_search(loaded, modes, aero, u_max, n_grid, rtol,
                                            march=march, start=wagner_crossing)
    status, tip, _ = _at_equilibrium(loaded.model, loaded.loads, modes, y[0], status, invalid)
    return matched_result(loaded.model, y, status, shape, u_max, static_tip=tip)


def deformed_flutter(model, loads, modes, u_max, n_grid, rtol, aero, method="auto"):
    """Flutter of the wing linearized about its equilibrium at each speed: the
    :class:`FlutterResult` with ``static_tip`` the equilibrium's tip deflection at U_F;
    ``NOT_CONVERGED`` where that equilibrium is not converged or does not exist.

    A time-domain ``aero`` runs on the eigenvalue grid; Theodorsen's C(k) continues the
    Wagner crossing to its matched point (``method="auto"``; where that is not
    certified and the call is concrete, the search driven by the count of unstable roots)
    or runs that count search on ``n_grid`` speeds (``method="grid"``), as for the
    straight wing (:func:`aerojax.linear.pk.matched_point_search`)."""
    if aero.has_state_matrix:
        return _eigenvalue_flutter(model, loads, modes, u_max, n_grid, rtol, aero)
    if method == "grid":
        return _matched_point_flutter(model, loads, modes, u_max, n_grid, rtol, aero,
                                      march=True)
    result = _matched_point_flutter(model, loads, modes, u_max, n_grid, rtol, aero)
    return with_march_fallback(result, lambda: _matched_point_flutter(
        model, loads, modes, u_max, fallback_n_grid(aero, n_grid), rtol, aero, march=True))
