"""Flutter and divergence speeds by jit-compiled search, with exact derivatives
(MODEL.md §7; Table 2).

Flutter: the lowest speed where an oscillatory eigenvalue's real part crosses zero,
``g(U) = max{Re λ : Im λ > 0} = 0``. Divergence: the lowest speed where a real eigenvalue
crosses zero, ``det K(U) = 0``. Both bracket the first sign change on a grid of
``n_grid`` speeds in ``(0, u_max]`` and refine it by the Illinois method to ``rtol``.
For quasi-steady aerodynamics the flutter search runs on the Routh–Hurwitz form of the
characteristic polynomial instead of eigenvalues (:mod:`aerojax.routh`, ``method="routh"``,
the default there): exact in U, with detection of narrow crossings between grid speeds;
divergence is the first zero of ``det K₀⁻¹K(U)`` as a polynomial in U².
Failure to find one is a :class:`Status`, never an exception inside JAX or a silent NaN.

Derivatives (``grad``, ``jacfwd``, ``jacrev``, ``hessian``; under ``jit`` and ``vmap``)
of the speed, frequency, eigenvalue and eigenvector with respect to every field of a
:class:`Wing` or :class:`NondimensionalWing` come from the implicit function theorem on
the flutter condition ``Re λ_c(U_F, p) = 0`` (divergence: ``det K(U_D, p) = 0``), with
the eigenvalue derivative from the bordered eigen-system (:mod:`aerojax._implicit`) —
never from differentiating the search loop. Where ``status != FOUND`` the derivatives
are NaN (the speed is inf there and has none).

The three layers are kept apart so that another state matrix can be plugged in:
``state`` (wing, speed, modes → first-order matrix A), the margins built on it
(:func:`flutter_margin`, :func:`divergence_margin`), and the generic search
(:func:`_grid_search`, or :mod:`aerojax.routh` for quasi-steady flutter).
"""

import math
from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Complex, Float, Int

from . import _dense as dense
from ._compile import jit
from ._errors import check_scalar, is_concrete
from ._implicit import eigenpair, implicit_root, nan_tangent_unless
from ._precision import require_x64
from ._root import first_root, local_peaks
from ._status import StatusCode
from .assembly import Modes, assemble
from .routh import (
    all_segment_speeds,
    crossing_eigenpair,
    divergence_polynomial,
    routh_search,
    segment_speeds,
)
from .stability import linear_state_matrix, linear_system
from .unsteady import speed_degree
from .wing import AnyWing, Wing

#: Default search limit, in multiples of :meth:`Wing.reference_speed`.
DEFAULT_U_MAX_FACTOR = 2.0
DEFAULT_N_GRID = 48
#: Search intervals sampled by the divergence search (the last ends at 2^(n+1)·U_ref).
_DIVERGENCE_SEGMENTS = 24
#: Eigenvalues with Im λ below this fraction of |λ| count as real (non-oscillatory).
_OSCILLATORY = 1e-9


class Status(StatusCode):
    """Outcome of a stability search."""

    FOUND = 0  #: the boundary was found and refined to tolerance
    NOT_FOUND = 1  #: stable over the whole search range (0, u_max]
    UNSTABLE_AT_START = 2  #: already unstable at the lowest searched speed
    NOT_CONVERGED = 3  #: bracketed but not refined to rtol, or the fast search could not
    #: certify its answer (see :func:`flutter`: the public call then falls back to the grid)
    INVALID_INPUT = 4  #: a traced parameter (inside jit/vmap) is non-finite or out of range


def status_label(status) -> str:
    """Readable name of an integer status code."""
    return Status(int(status)).label


class FlutterResult(eqx.Module):
    """Flutter boundary of a wing (the paper's §3.1).

    Attributes:
        speed: flutter speed U_F [m/s]; inf unless ``status == FOUND``.
        frequency: flutter frequency ω_F = Im λ [rad/s] (nan unless found).
        reduced_frequency: k_F = ω_F b / U_F [-] (nan unless found).
        eigenvalue: the critical eigenvalue λ at U_F [1/s].
        eigenvector: its modal shape (W, Θ) normalized to unit largest entry, real there.
        status: a :class:`Status` code (int array; vmapped results carry one each).
        u_max: the upper end of the search [m/s].
    """

    speed: Float[Array, "..."]
    frequency: Float[Array, "..."]
    eigenvalue: Complex[Array, "..."]
    eigenvector: Complex[Array, "... n"]
    status: Int[Array, "..."]
    u_max: Float[Array, "..."]
    reduced_frequency: Float[Array, "..."] = math.nan

    @property
    def frequency_hz(self) -> Float[Array, "..."]:
        """Flutter frequency [Hz]."""
        return self.frequency / (2 * jnp.pi)

    @property
    def found(self) -> Array:
        return self.status == Status.FOUND


class DivergenceResult(eqx.Module):
    """Static divergence boundary: the lowest U with det K(U) = 0.

    Attributes: ``speed`` [m/s] (inf unless found), ``status`` (:class:`Status`), ``u_max``.
    """

    speed: Float[Array, "..."]
    status: Int[Array, "..."]
    u_max: Float[Array, "..."]

    @property
    def found(self) -> Array:
        return self.status == Status.FOUND


def _critical_index(values: Complex[Array, " k"]) -> Int[Array, ""]:
    """Index of the oscillatory (Im λ > 0) eigenvalue of largest real part."""
    oscillatory = values.imag > _OSCILLATORY * jnp.abs(values)
    return jnp.argmax(jnp.where(oscillatory, values.real, -jnp.inf))


def flutter_margin(wing: Wing, speed, modes: Modes, *, state=linear_state_matrix):
    """``g(U) = max Re λ`` over the oscillatory eigenvalues (Im λ > 0) [1/s]."""
    lam = dense.eigvals(state(wing, speed, modes))
    oscillatory = lam.imag > _OSCILLATORY * jnp.abs(lam)
    return jnp.max(jnp.where(oscillatory, lam.real, -jnp.inf))


def critical_eigenpair(wing: Wing, speed, modes: Modes, *, state=linear_state_matrix):
    """The oscillatory eigenvalue of largest real part at ``speed`` and its eigenvector
    (state-space, entry of largest modulus = 1). Differentiable to any order in the wing
    and the speed (:func:`aerojax._implicit.eigenpair`)."""
    return eigenpair(_critical_index, state(wing, speed, modes))


def divergence_margin(wing: Wing, speed, modes: Modes) -> Float[Array, ""]:
    """``−det(K_s⁻¹ K(U))``: negative below the first divergence speed, 0 at it."""
    k_u = _static_stiffness(wing, speed, modes)
    k_0 = _static_stiffness(wing, 0.0, modes)
    return -dense.det(dense.solve_matrix(k_0, k_u))


def _static_stiffness(wing, speed, modes):
    """K(U) of a :class:`Wing` (quasi-steady assembly) or any model of
    :mod:`aerojax.unsteady` (steady loads: the same for every aerodynamic model)."""
    if isinstance(wing, Wing):
        return assemble(wing, speed, modes, include_lag=False).stiffness
    from .unsteady import static_stiffness

    return static_stiffness(wing, speed, modes)


def grid_speeds(wing, u_max, n_grid):
    """The eigenvalue grid: geometric from the search's lowest speed
    (:func:`aerojax.routh.search_range_start`) to u_max/n_grid, then ``n_grid`` evenly
    spaced speeds to u_max."""
    return segment_speeds(wing.reference_speed(), u_max, 0, 0.0, u_max, n_grid)


def _grid_search(margin, wing, modes, u_max, n_grid, rtol):
    """First sign change of ``margin(wing, U, modes)`` on :func:`grid_speeds`, refined
    by Illinois.

    Returns ``(root, status)``: ``root`` is the refined crossing (finite, the last
    iterate even when ``status != FOUND``). Not differentiable; see :func:`_boundary`.
    """
    grid = grid_speeds(wing, u_max, n_grid)
    return first_root(lambda u: margin(wing, u, modes), grid, rtol=rtol)


def _flutter_grid_search(state, wing, modes, u_max, n_grid, rtol):
    """The eigenvalue grid's first flutter crossing (:func:`_grid_search` on
    :func:`flutter_margin`), also between grid speeds: the oscillatory eigenvalues
    ordered by frequency at each speed (a cheap branch tracking), the speeds where a
    branch's real part peaks below zero are resampled (:data:`_GRID_HUMPS` of them)."""
    grid = grid_speeds(wing, u_max, n_grid)
    lam = jax.vmap(lambda u: dense.eigvals(state(wing, u, modes)))(grid)
    oscillatory = lam.imag > _OSCILLATORY * jnp.abs(lam)
    values = jnp.max(jnp.where(oscillatory, lam.real, -jnp.inf), axis=1)
    order = jnp.argsort(jnp.where(oscillatory, lam.imag, jnp.inf), axis=1)
    branches = jnp.take_along_axis(jnp.where(oscillatory, lam.real, -jnp.inf), order, 1)
    return first_root(lambda u: flutter_margin(wing, u, modes, state=state), grid,
                      rtol=rtol, humps=_GRID_HUMPS, values=values,
                      peaks=local_peaks(branches))


#: Local maxima of the margin below the first grid crossing that the grid search
#: resamples (a hump crossing can hide between grid speeds; it peaks near a maximum).
_GRID_HUMPS = 2


def _routh_flutter_search(wing, modes, u_max, n_grid, rtol):
    """Quasi-steady flutter by the Routh–Hurwitz search of :mod:`aerojax.routh`:
    ``(root, status, ω)``."""
    return routh_search(linear_system, wing, modes, wing.reference_speed(), u_max, n_grid,
                        rtol, degree=speed_degree(wing, modes))


def _polynomial_divergence_search(wing, modes, u_max, n_grid, rtol):
    """Divergence as the first zero of the polynomial ``det(K₀⁻¹K(U))`` in U²
    (:func:`aerojax.routh.divergence_polynomial`), sampled on the flutter search's
    intervals up to u_max (:func:`aerojax.routh.all_segment_speeds`): the same speed
    whatever u_max above it."""
    u_ref = wing.reference_speed()
    margin = divergence_polynomial(_static_stiffness, wing, modes, u_ref)
    speeds = all_segment_speeds(u_ref, u_max, n_grid, _DIVERGENCE_SEGMENTS)
    return first_root(margin, speeds, rtol=rtol)


def _boundary(search, condition, wing, modes, u_max, n_grid, rtol):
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


def _u_max(wing, u_max):
    u_max = wing.reference_speed() * DEFAULT_U_MAX_FACTOR if u_max is None else u_max
    return jnp.asarray(u_max, dtype=jnp.float64)


def _screen(wing, u_max, rtol):
    """``(wing, u_max, rtol, invalid)`` with invalid traced inputs (non-finite or out of
    range: ``wing.invalid_input()``, u_max ≤ 0, rtol outside (0, 1)) replaced by allowed
    stand-ins, so that the search runs on finite numbers; the caller marks the result
    :attr:`Status.INVALID_INPUT`."""
    u_max = _u_max(wing, u_max)
    rtol = jnp.asarray(rtol, dtype=jnp.float64)
    bad_wing = wing.invalid_input()
    wing = wing.neutralized(bad_wing)
    bad_search = ~(jnp.isfinite(u_max) & (u_max > 0) & (rtol > 0) & (rtol < 1))
    u_max = jnp.where(bad_wing | bad_search, _u_max(wing, None), u_max)
    rtol = jnp.where(bad_search, 1e-12, rtol)
    return wing, u_max, rtol, bad_wing | bad_search


def _mark_invalid(status, invalid):
    return jnp.where(invalid, Status.INVALID_INPUT, status).astype(jnp.int32)


#: Flutter search methods: "routh" (quasi-steady only) and "grid" (any state matrix).
METHODS = ("auto", "routh", "grid")
#: Largest state dimension 2·(flap + torsion modes) of the Routh search (its polynomial
#: degree; beyond it the Routh table loses accuracy), and of its automatic choice.
ROUTH_MAX_STATES = 24
ROUTH_AUTO_STATES = 16
#: A Routh-found crossing must leave the critical eigenvalue (by inverse iteration) within
#: this fraction of |λ| of the imaginary axis, or the result is NOT_CONVERGED.
_ROUTH_CHECK = 1e-7


@partial(jit, static_argnames=("modes", "n_grid", "aero", "method"))
def _flutter(wing, modes, u_max, n_grid, rtol, aero="quasi_steady", method="grid"):
    wing, u_max, rtol, invalid = _screen(wing, u_max, rtol)
    state = partial(linear_state_matrix, aero=aero)
    if method == "routh":  # pure JAX from the search to the eigenpair
        search, pair = _routh_flutter_search, partial(crossing_eigenpair, linear_system)
    else:
        search = partial(_flutter_grid_search, state)
        pair = partial(critical_eigenpair, state=state)
    # the Routh search knows the crossing frequency ω: the eigenpair's shift iω
    def critical(w, u, m, *omega):
        return pair(w, u, m, *(1j * jax.lax.stop_gradient(o) for o in omega))

    root, status, nan, *omega = _boundary(search, lambda *a: critical(*a)[0].real,
                                          wing, modes, u_max, n_grid, rtol)
    lam, vec = critical(wing, root, modes, *omega)
    if method == "routh":
        off_axis = jnp.abs(lam.real) > _ROUTH_CHECK * jnp.abs(lam)
        status = jnp.where((status == Status.FOUND) & off_axis, Status.NOT_CONVERGED,
                           status).astype(jnp.int32)
        nan = jnp.where(status == Status.FOUND, 0.0, jnp.nan)
        root = nan_tangent_unless(status == Status.FOUND, root)
    status = _mark_invalid(status, invalid)
    nan = jnp.where(status == Status.FOUND, 0.0, jnp.nan)
    shape = vec[: modes.linear]
    shape = shape / shape[jnp.argmax(jnp.abs(jax.lax.stop_gradient(shape)))]
    # ``x + nan`` (not ``where``) so that derivatives where not found are NaN, not 0.
    return FlutterResult(
        speed=root + _not_found_speed(status),
        frequency=lam.imag + nan,
        reduced_frequency=lam.imag * wing.semichord / root + nan,
        eigenvalue=lam + nan,
        eigenvector=shape + nan,
        status=status,
        u_max=u_max,
    )


@partial(jit, static_argnames=("modes", "n_grid"))
def _divergence(wing, modes, u_max, n_grid, rtol):
    wing, u_max, rtol, invalid = _screen(wing, u_max, rtol)
    root, status, _ = _boundary(_polynomial_divergence_search, divergence_margin,
                                wing, modes, u_max, n_grid, rtol)
    status = _mark_invalid(status, invalid)
    return DivergenceResult(speed=root + _not_found_speed(status), status=status,
                            u_max=u_max)


def _not_found_speed(status):
    """0 where found, inf where not (stable to u_max, ...), NaN for invalid input."""
    return jnp.where(status == Status.FOUND, 0.0,
                     jnp.where(status == Status.INVALID_INPUT, jnp.nan, jnp.inf))


def _resolve_method(method, aero: str, model, modes) -> str:
    """Validate a flutter search method and resolve ``"auto"``: ``"routh"`` needs the
    quasi-steady model and at most :data:`ROUTH_MAX_STATES` states (its polynomial
    degree); ``"auto"`` takes it up to :data:`ROUTH_AUTO_STATES`, else the grid."""
    from ._errors import AerojaxInputError
    from .unsteady import block_sizes

    if method not in METHODS:
        raise AerojaxInputError(
            f"method = {method!r} is not allowed: it must be one of {', '.join(METHODS)}")
    if method == "routh" and aero != "quasi_steady":
        raise AerojaxInputError(
            f"method = 'routh' is not allowed with aero = {aero!r}: the Routh search needs "
            "the quasi-steady polynomial structure; use 'grid' or 'auto'")
    states = 2 * sum(block_sizes(model, modes))
    if method == "routh" and states > ROUTH_MAX_STATES:
        raise AerojaxInputError(
            f"method = 'routh' is not allowed with {states} states (modes {modes}): the "
            f"Routh search supports at most {ROUTH_MAX_STATES}; use 'grid' or 'auto'")
    if method == "auto":
        return "routh" if aero == "quasi_steady" and states <= ROUTH_AUTO_STATES else "grid"
    return method


def _check_search(u_max, n_grid, rtol):
    if u_max is not None:
        check_scalar("u_max", u_max, positive=True)
    if not isinstance(n_grid, int) or n_grid < 2:
        from ._errors import AerojaxInputError

        raise AerojaxInputError(f"n_grid = {n_grid!r} is not allowed: it must be an integer >= 2")
    check_scalar("rtol", rtol, positive=True)


def flutter(wing: AnyWing, modes=(4, 2, 2), *, u_max=None, n_grid: int = DEFAULT_N_GRID,
            rtol: float = 1e-12, aero: str = "quasi_steady",
            method: str = "auto") -> FlutterResult:
    """Flutter speed and frequency of ``wing``.

    Args:
        wing: a :class:`Wing`, :class:`NondimensionalWing` or
            :class:`~aerojax.TypicalSection` (whose ``modes`` are ignored).
        modes: (flap, torsion, lag) mode counts, e.g. the paper's (4, 2, 2).
        u_max: upper end of the search [m/s]; default 2 × ``wing.reference_speed()``.
        n_grid: speeds of the bracketing grid in (0, u_max].
        rtol: relative tolerance on the flutter speed.
        aero: ``"quasi_steady"`` (MODEL.md §3, the paper's), ``"wagner"`` (Wagner/Jones
            augmented state space, :mod:`aerojax.wagner`; same eigenvalue search) or
            ``"theodorsen"`` (exact C(k), p-k search refined to the matched point,
            :mod:`aerojax.pk`). Derivatives by the implicit function theorem for all three.
        method: the speed search. ``"routh"`` (quasi-steady only; the ``"auto"`` choice
            there up to 16 states): Routh–Hurwitz test of the characteristic polynomial,
            exact in U (:mod:`aerojax.routh`): no eigenvalue decomposition (the eigenpair
            by inverse iteration at the crossing frequency), ``n_grid`` samples with
            cubic-Hermite detection of narrow humps between them, ~20× faster than
            ``"grid"``. ``"grid"``: ``max Re λ`` from LAPACK on ``n_grid`` speeds, first
            sign change (the ``"auto"`` choice for Wagner, and for more than 16 states).
            Theodorsen: ``"auto"`` continues the Wagner model's first crossing to
            Theodorsen's matched point (:func:`aerojax.pk.homotopy_matched_point`);
            ``"grid"`` is the classic p-k march over ``n_grid`` speeds.
            A ``"routh"`` or continued answer that cannot be certified (the eigenvalue
            at the crossing off the axis, Newton not converged) is ``NOT_CONVERGED``;
            with ``"auto"`` in a concrete call (outside ``jit``/``vmap``) the eigenvalue
            grid or the p-k march on :data:`FALLBACK_N_GRID` speeds then answers instead.

    Returns:
        :class:`FlutterResult`; ``status`` says whether flutter was found below u_max.
    """
    require_x64()
    from .unsteady import check_aero, model_and_modes

    aero = check_aero(aero)
    model, modes = model_and_modes(wing, modes)
    _check_search(u_max, n_grid, rtol)
    resolved = _resolve_method(method, aero, model, modes)
    if aero == "theodorsen":
        from .pk import pk_result

        return pk_result(model, modes, aero, u_max, n_grid, rtol, march=method == "grid")
    result = _flutter(model, modes, u_max, n_grid, rtol, aero, resolved)
    if method == "auto" and resolved == "routh":
        result = fall_back_to_grid(result, model, modes, u_max, n_grid, rtol)
    return result


#: Speeds of the eigenvalue grid that re-checks an uncertified Routh answer.
FALLBACK_N_GRID = 400


def fall_back_to_grid(result, model, modes, u_max, n_grid, rtol):
    """Where the Routh search could not certify its answer (``NOT_CONVERGED``), the
    eigenvalue-grid search's result instead (:data:`FALLBACK_N_GRID` speeds at least).

    Only for concrete results (a call outside ``jit``/``vmap``, or the host-side loop of
    :func:`aerojax.sweep`): inside a transformation nothing can branch on the status, and
    ``NOT_CONVERGED`` tells the caller to re-run with ``method="grid"``."""
    status = result.status
    if not is_concrete(status) or not bool(jnp.any(status == Status.NOT_CONVERGED)):
        return result
    grid = _flutter(model, modes, u_max, max(n_grid, FALLBACK_N_GRID), rtol,
                    "quasi_steady", "grid")
    redo = status == Status.NOT_CONVERGED
    return jax.tree_util.tree_map(lambda a, b: jnp.where(redo, b, a), result, grid)


def divergence(wing: AnyWing, modes=(4, 2, 2), *, u_max=None, n_grid: int = DEFAULT_N_GRID,
               rtol: float = 1e-12, aero: str = "quasi_steady") -> DivergenceResult:
    """Divergence speed of ``wing``: the lowest U with det K(U) = 0 (MODEL.md §7).

    Arguments as for :func:`flutter`. For strip theory it equals the closed form
    ``Wing.divergence_speed_closed_form`` whatever the mode counts. Divergence is static
    (k = 0, where C(0) = 1 and Wagner's φ(∞) = 1), so ``aero`` is checked but all three
    models give the same speed.
    """
    require_x64()
    from .unsteady import check_aero, model_and_modes

    check_aero(aero)
    model, modes = model_and_modes(wing, modes)
    _check_search(u_max, n_grid, rtol)
    return _divergence(model, modes, u_max, n_grid, rtol)
