"""What every stability-boundary search shares (docs/theory.md §6.2, §6.5, §6.7): the
margins whose first zero is the boundary (flutter: the largest real part of an
oscillatory eigenvalue; divergence: det K(U)), the eigenvalue grid and its search, the
screening of traced inputs, and the boundary as a differentiable function of the wing
(implicit function theorem, :mod:`aerojax.core.implicit`).

The layers are kept apart so that another state matrix can be plugged in: ``state``
(wing, speed, modes → first-order matrix A), the margins built on it
(the flutter score per eigenvalue, :func:`oscillatory_real_parts`, and
:func:`divergence_margin`), and the generic searches (:func:`eigenvalue_crossing`,
:func:`grid_search`, or :mod:`aerojax.linear.routh` for quasi-steady flutter).
"""

import jax
import jax.numpy as jnp
from jaxtyping import Array, Complex, Float, Int

from aerojax.aero.quasi_steady import assemble
from aerojax.core import dense
from aerojax.core.implicit import eigenpair, implicit_root
from aerojax.core.root import chunked_first_root, first_root
from aerojax.linear.results import FlutterResult, Status
from aerojax.linear.routh import segment_speeds
from aerojax.linear.state_space import linear_state_matrix
from aerojax.model.assembly import Modes
from aerojax.model.structure import StructuralModel

#: Default search limit, in multiples of :meth:`~aerojax.Wing.reference_speed`.
DEFAULT_U_MAX_FACTOR = 2.0
#: Eigenvalues with Im λ below this fraction of |λ| count as real (non-oscillatory).
OSCILLATORY = 1e-9
#: Speeds of the eigenvalue grid that re-checks an uncertified answer.
FALLBACK_N_GRID = 400


def fallback_n_grid(aero, n_grid: int) -> int:
    """Speeds of the search that re-checks an uncertified answer: at least
    :data:`FALLBACK_N_GRID` for the eigenvalue grid (it tracks branches between speeds);
    ``n_grid`` for a frequency-domain ``aero``, whose fallback, the count of unstable roots
    (:func:`aerojax.linear.root_count.count_search`), is exact at every speed."""
    return max(n_grid, FALLBACK_N_GRID) if aero.has_state_matrix else n_grid


def critical_index(values: Complex[Array, " k"]) -> Int[Array, ""]:
    """Index of the oscillatory (Im λ > 0) eigenvalue of largest real part."""
    return jnp.argmax(oscillatory_real_parts(values))


def critical_eigenpair(wing: StructuralModel, speed, modes: Modes, *, state=linear_state_matrix):
    """The oscillatory eigenvalue of largest real part at ``speed`` and its eigenvector
    (state-space, entry of largest modulus = 1). Differentiable to any order in the wing
    and the speed (:func:`aerojax.core.implicit.eigenpair`)."""
    return eigenpair(critical_index, state(wing, speed, modes))


def divergence_margin(wing: StructuralModel, speed, modes: Modes) -> Float[Array, ""]:
    """``−det(K_s⁻¹ K(U))``: negative below the first divergence speed, 0 at it."""
    k_u = static_stiffness(wing, speed, modes)
    k_0 = static_stiffness(wing, 0.0, modes)
    return -dense.det(dense.solve_matrix(k_0, k_u))


def static_stiffness(wing, speed, modes):
    """K(U) of the flap–torsion system of a structural model: steady loads (k = 0, 𝒞 = 1),
    the same for every aerodynamic model."""
    return assemble(wing, speed, modes, include_lag=False).stiffness


def grid_speeds(wing, u_max, n_grid):
    """The eigenvalue grid: geometric from the search's lowest speed
    (:func:`aerojax.linear.routh.search_range_start`) to u_max/n_grid, then ``n_grid`` evenly
    spaced speeds to u_max."""
    return segment_speeds(wing.reference_speed(), u_max, 0, 0.0, u_max, n_grid)


def grid_search(margin, wing, modes, u_max, n_grid, rtol):
    """First sign change of ``margin(wing, U, modes)`` on :func:`grid_speeds`, refined
    by Illinois.

    Returns ``(root, status)``: ``root`` is the refined crossing (finite, the last
    iterate even when ``status != FOUND``). Not differentiable; see :func:`implicit_boundary`.
    """
    grid = grid_speeds(wing, u_max, n_grid)
    return first_root(lambda u: margin(wing, u, modes), grid, rtol=rtol)


def flutter_grid_search(state, wing, modes, u_max, n_grid, rtol):
    """The eigenvalue grid's first flutter crossing (:func:`eigenvalue_crossing` of
    :func:`oscillatory_real_parts`) → ``(root, status)``."""
    return eigenvalue_crossing(lambda u: dense.eigvals(state(wing, u, modes)),
                               oscillatory_real_parts, grid_speeds(wing, u_max, n_grid), rtol)


def oscillatory_real_parts(lam):
    """``Re λ`` of the oscillatory eigenvalues (last axis), −inf for the others: the score
    whose maximum, ``g(U) = max Re λ`` [1/s], is the flutter margin (docs/theory.md §6.2)."""
    return jnp.where(lam.imag > OSCILLATORY * jnp.abs(lam), lam.real, -jnp.inf)


def eigenvalue_crossing(eigenvalues, score, grid, rtol):
    """``(root, status)``: the first zero of the margin ``max score(λ(U))`` (``score`` −inf
    for the eigenvalues that cannot flutter) by :func:`~aerojax.core.root.chunked_first_root`:
    the grid up to its first crossing, the scores ordered by frequency at each speed (a cheap
    branch tracking) so that the speeds where a branch peaks below zero are resampled
    (:data:`GRID_HUMPS` of them), then the refinement — every eigenvalue problem at one place
    in the program. The one eigenvalue-grid kernel of the quasi-steady, Wagner and
    deformed-wing searches and of the Theodorsen search's Wagner start."""
    def sampled(speeds):
        lam = jax.vmap(eigenvalues)(speeds)
        scores = score(lam)
        order = jnp.argsort(jnp.where(jnp.isfinite(scores), lam.imag, jnp.inf), axis=1)
        return jnp.max(scores, axis=1), jnp.take_along_axis(scores, order, 1)

    return chunked_first_root(sampled, grid, rtol=rtol, humps=GRID_HUMPS)


#: Local maxima of the margin below the first grid crossing that the grid search
#: resamples (a hump crossing can hide between grid speeds; it peaks near a maximum).
GRID_HUMPS = 2


def implicit_boundary(search, condition, wing, modes, u_max, n_grid, rtol):
    """The stability boundary as a differentiable function of ``wing``.

    ``search(wing, modes, u_max, n_grid, rtol) -> (root, status, *aux)`` is never
    differentiated; ``condition(wing, U, modes, *aux)`` is the smooth equation the
    implicit function theorem differentiates. Returns ``(root, status, nan_unless_found,
    *aux)``; ``root`` carries the exact tangent where found and NaN elsewhere.
    """

    def search_params(params):  # traced values enter through params, never by closure
        return search(params[0], modes, params[1], n_grid, params[2])

    def cond(u, params, *aux):
        return condition(params[0], u, modes, *aux)

    root, status, *aux = implicit_root(search_params, cond, (wing, u_max, rtol))
    found = status == Status.FOUND
    return root, status, jnp.where(found, 0.0, jnp.nan), *aux


def default_u_max(wing, u_max):
    u_max = wing.reference_speed() * DEFAULT_U_MAX_FACTOR if u_max is None else u_max
    return jnp.asarray(u_max, dtype=jnp.float64)


def screen(wing, u_max, rtol, modes):
    """``(wing, u_max, rtol, invalid)`` with invalid traced inputs (non-finite or out of
    range: ``wing.invalid_input()``, u_max ≤ 0, rtol outside (0, 1)) replaced by allowed
    stand-ins, so that the search runs on finite numbers; the caller marks the result
    :attr:`Status.INVALID_INPUT`. The wing comes back :meth:`prepared` for ``modes``."""
    u_max = default_u_max(wing, u_max)
    rtol = jnp.asarray(rtol, dtype=jnp.float64)
    bad_wing = wing.invalid_input()
    wing = wing.neutralized(bad_wing).prepared(modes)
    bad_search = ~(jnp.isfinite(u_max) & (u_max > 0) & (rtol > 0) & (rtol < 1))
    u_max = jnp.where(bad_wing | bad_search, default_u_max(wing, None), u_max)
    rtol = jnp.where(bad_search, 1e-12, rtol)
    return wing, u_max, rtol, bad_wing | bad_search


def replace_not_converged(result, fallback):
    """``result`` with its ``NOT_CONVERGED`` members replaced by ``fallback``'s. Where every
    member is replaced, ``fallback`` itself: under ``jax.grad`` of a concrete call a
    ``where`` would mix the NaN tangents of the uncertified answer into the derivative."""
    redo = result.status == Status.NOT_CONVERGED
    if bool(jnp.all(redo)):
        return fallback
    return jax.tree_util.tree_map(lambda a, b: jnp.where(redo, b, a), result, fallback)


def mark_invalid(status, invalid):
    return jnp.where(invalid, Status.INVALID_INPUT, status).astype(jnp.int32)


def not_found_speed(status):
    """0 where found, inf where not (stable to u_max, ...), NaN for invalid input."""
    return jnp.where(status == Status.FOUND, 0.0,
                     jnp.where(status == Status.INVALID_INPUT, jnp.nan, jnp.inf))


def crossing_result(model, root, status, lam, vec, u_max, size, **extra) -> FlutterResult:
    """The :class:`FlutterResult` of a crossing at ``root`` with eigenpair ``(lam, vec)``:
    the first ``size`` entries of the eigenvector as the mode shape (largest entry 1), and
    ``x + nan`` (not ``where``) where not found, so that derivatives there are NaN, not 0
    (``extra`` fields, e.g. ``static_tip``, get the same)."""
    nan = jnp.where(status == Status.FOUND, 0.0, jnp.nan)
    shape = vec[:size]
    shape = shape / shape[jnp.argmax(jnp.abs(jax.lax.stop_gradient(shape)))]
    return FlutterResult(
        speed=root + not_found_speed(status),
        frequency=lam.imag + nan,
        reduced_frequency=lam.imag * model.semichord / root + nan,
        eigenvalue=lam + nan,
        eigenvector=shape + nan,
        status=status,
        u_max=u_max,
        **{k: v + nan for k, v in extra.items()},
    )
