"""Flutter and divergence speeds by jit-compiled search, with exact derivatives
(docs/theory.md §6; the paper's Table 2).

Flutter: the lowest speed where an oscillatory eigenvalue's real part crosses zero,
``g(U) = max{Re λ : Im λ > 0} = 0``. Divergence: the lowest speed where a real eigenvalue
crosses zero, ``det K(U) = 0``. Both bracket the first sign change on a grid of
``n_grid`` speeds in ``(0, u_max]`` and refine it by the Illinois method to ``rtol``.
For quasi-steady aerodynamics the flutter search runs on the Routh–Hurwitz form of the
characteristic polynomial instead of eigenvalues (:mod:`aerojax.linear.routh`, ``method="routh"``,
the default there): exact in U, with detection of narrow crossings between grid speeds;
divergence is the first zero of ``det K₀⁻¹K(U)`` as a polynomial in U².
Failure to find one is a :class:`Status`, never an exception inside JAX or a silent NaN.

Derivatives (``grad``, ``jacfwd``, ``jacrev``, ``hessian``; under ``jit`` and ``vmap``)
of the speed, frequency, eigenvalue and eigenvector with respect to every field of a
:class:`Wing` or :class:`NondimensionalWing` come from the implicit function theorem on
the flutter condition ``Re λ_c(U_F, p) = 0`` (divergence: ``det K(U_D, p) = 0``), with
the eigenvalue derivative from the bordered eigen-system (:mod:`aerojax.core.implicit`) —
never from differentiating the search loop. Where ``status != FOUND`` the derivatives
are NaN (the speed is inf there and has none).
"""

from functools import partial

import jax
import jax.numpy as jnp

from aerojax.aero.models import QuasiSteady, as_aero
from aerojax.aero.quasi_steady import quasi_steady_assembly
from aerojax.aero.unsteady import block_sizes, speed_degree
from aerojax.core.compile import jit
from aerojax.core.errors import AerojaxInputError, check_scalar, is_concrete
from aerojax.core.implicit import nan_tangent_unless
from aerojax.core.precision import require_x64
from aerojax.core.root import first_root
from aerojax.linear.boundary import (
    FALLBACK_N_GRID,
    critical_eigenpair,
    crossing_result,
    divergence_margin,
    flutter_grid_search,
    implicit_boundary,
    mark_invalid,
    not_found_speed,
    replace_not_converged,
    screen,
    static_stiffness,
)
from aerojax.linear.deformed import deformed_flutter
from aerojax.linear.pk import pk_result
from aerojax.linear.results import DivergenceResult, FlutterResult, Status, status_label
from aerojax.linear.routh import (
    all_segment_speeds,
    crossing_eigenpair,
    divergence_polynomial,
    routh_search,
)
from aerojax.model.loads import StaticLoads
from aerojax.model.structure import model_and_layout
from aerojax.model.wing import AnyWing
from aerojax.static.equilibrium import check_loads

__all__ = ["DEFAULT_N_GRID", "FALLBACK_N_GRID", "METHODS", "DivergenceResult",
           "FlutterResult", "Status", "divergence", "flutter", "status_label"]

DEFAULT_N_GRID = 48
#: Search intervals sampled by the divergence search (the last ends at 2^(n+1)·U_ref).
_DIVERGENCE_SEGMENTS = 24


def _assembled_system(wing, modes):
    """``system(wing, U, modes)`` for the Routh search and its eigenpair: the quasi-steady
    system assembled once (:func:`~aerojax.aero.quasi_steady.quasi_steady_assembly`),
    evaluated at each speed."""
    qs = quasi_steady_assembly(wing, modes, include_lag=False)
    return lambda _wing, speed, _modes: qs.at(speed)


def _routh_flutter_search(wing, modes, u_max, n_grid, rtol):
    """Quasi-steady flutter by the Routh–Hurwitz search of :mod:`aerojax.linear.routh`:
    ``(root, status, ω)``."""
    return routh_search(_assembled_system(wing, modes), wing, modes, wing.reference_speed(),
                        u_max, n_grid, rtol, degree=speed_degree(wing, modes))


def _routh_eigenpair(wing, speed, modes, *shift):
    return crossing_eigenpair(_assembled_system(wing, modes), wing, speed, modes, *shift)


def _polynomial_divergence_search(wing, modes, u_max, n_grid, rtol):
    """Divergence as the first zero of the polynomial ``det(K₀⁻¹K(U))`` in U²
    (:func:`aerojax.linear.routh.divergence_polynomial`), sampled on the flutter search's
    intervals up to u_max (:func:`aerojax.linear.routh.all_segment_speeds`): the same speed
    whatever u_max above it."""
    u_ref = wing.reference_speed()
    margin = divergence_polynomial(static_stiffness, wing, modes, u_ref)
    speeds = all_segment_speeds(u_ref, u_max, n_grid, _DIVERGENCE_SEGMENTS)
    return first_root(margin, speeds, rtol=rtol)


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
def _flutter(wing, modes, u_max, n_grid, rtol, aero=QuasiSteady(), method="grid"):
    wing, u_max, rtol, invalid = screen(wing, u_max, rtol, modes)
    if method == "routh":  # pure JAX from the search to the eigenpair
        search, pair = _routh_flutter_search, _routh_eigenpair
    else:  # the state matrices from the wing assembled once (per search, per eigenpair)
        def state_of(w, m):
            at = aero.assembled_state(w, m)
            return lambda _w, u, _m: at(u)

        def search(w, m, um, n, rt):
            return flutter_grid_search(state_of(w, m), w, m, um, n, rt)

        def pair(w, u, m):
            return critical_eigenpair(w, u, m, state=state_of(w, m))
    # the Routh search knows the crossing frequency ω: the eigenpair's shift iω
    def critical(w, u, m, *omega):
        return pair(w, u, m, *(1j * jax.lax.stop_gradient(o) for o in omega))

    root, status, _, *omega = implicit_boundary(search, lambda *a: critical(*a)[0].real,
                                        wing, modes, u_max, n_grid, rtol)
    lam, vec = critical(wing, root, modes, *omega)
    if method == "routh":
        off_axis = jnp.abs(lam.real) > _ROUTH_CHECK * jnp.abs(lam)
        status = jnp.where((status == Status.FOUND) & off_axis, Status.NOT_CONVERGED,
                           status).astype(jnp.int32)
        root = nan_tangent_unless(status == Status.FOUND, root)
    status = mark_invalid(status, invalid)
    return crossing_result(wing, root, status, lam, vec, u_max, modes.linear)


@partial(jit, static_argnames=("modes", "n_grid"))
def _divergence(wing, modes, u_max, n_grid, rtol):
    wing, u_max, rtol, invalid = screen(wing, u_max, rtol, modes)
    root, status, _ = implicit_boundary(_polynomial_divergence_search, divergence_margin,
                                wing, modes, u_max, n_grid, rtol)
    status = mark_invalid(status, invalid)
    return DivergenceResult(speed=root + not_found_speed(status), status=status,
                            u_max=u_max)


def _resolve_method(method, aero, model, modes) -> str:
    """Validate a flutter search method and resolve ``"auto"``: ``"routh"`` needs the
    quasi-steady model and at most :data:`ROUTH_MAX_STATES` states (its polynomial
    degree); ``"auto"`` takes it up to :data:`ROUTH_AUTO_STATES`, else the grid."""
    if method not in METHODS:
        raise AerojaxInputError(
            f"method = {method!r} is not allowed: it must be one of {', '.join(METHODS)}")
    if method == "routh" and not aero.polynomial_in_speed:
        raise AerojaxInputError(
            f"method = 'routh' is not allowed with aero = {aero.name!r}: the Routh search needs "
            "the quasi-steady polynomial structure; use 'grid' or 'auto'")
    states = 2 * sum(block_sizes(model, modes))
    if method == "routh" and states > ROUTH_MAX_STATES:
        raise AerojaxInputError(
            f"method = 'routh' is not allowed with {states} states (modes {modes}): the "
            f"Routh search supports at most {ROUTH_MAX_STATES}; use 'grid' or 'auto'")
    if method == "auto":
        return "routh" if aero.polynomial_in_speed and states <= ROUTH_AUTO_STATES else "grid"
    return method


def check_search(u_max, n_grid, rtol):
    if u_max is not None:
        check_scalar("u_max", u_max, positive=True)
    if not isinstance(n_grid, int) or n_grid < 2:
        raise AerojaxInputError(f"n_grid = {n_grid!r} is not allowed: it must be an integer >= 2")
    check_scalar("rtol", rtol, positive=True)


def flutter(wing: AnyWing, modes=(4, 2, 2), *, u_max=None, n_grid: int = DEFAULT_N_GRID,
            rtol: float = 1e-12, aero="quasi_steady", method: str = "auto",
            loads: StaticLoads | None = None) -> FlutterResult:
    """Flutter speed and frequency of ``wing``.

    Args:
        wing: a :class:`Wing`, :class:`NondimensionalWing` or
            :class:`~aerojax.TypicalSection` (whose ``modes`` are ignored).
        modes: (flap, torsion, lag) mode counts, e.g. the paper's (4, 2, 2).
        u_max: upper end of the search [m/s]; default 2 × ``wing.reference_speed()``.
        n_grid: speeds of the bracketing grid in (0, u_max].
        rtol: relative tolerance on the flutter speed.
        aero: an aerodynamic model (:mod:`aerojax.aero.models`: ``aerojax.QuasiSteady()``,
            ``aerojax.Theodorsen()``, ``aerojax.Wagner(psi=…, eps=…)``) or its name:
            ``"quasi_steady"`` (docs/theory.md §5.1, the paper's), ``"wagner"`` (Wagner/Jones
            augmented state space, :mod:`aerojax.aero.wagner`; same eigenvalue search) or
            ``"theodorsen"`` (exact C(k), p-k search refined to the matched point,
            :mod:`aerojax.linear.pk`). Derivatives by the implicit function theorem for all three.
        method: the speed search. ``"routh"`` (quasi-steady only; the ``"auto"`` choice
            there up to 16 states): Routh–Hurwitz test of the characteristic polynomial,
            exact in U (:mod:`aerojax.linear.routh`): no eigenvalue decomposition (the eigenpair
            by inverse iteration at the crossing frequency), ``n_grid`` samples with
            cubic-Hermite detection of narrow humps between them, ~20× faster than
            ``"grid"``. ``"grid"``: ``max Re λ`` from LAPACK on ``n_grid`` speeds, first
            sign change (the ``"auto"`` choice for Wagner, and for more than 16 states).
            Theodorsen: ``"auto"`` continues the Wagner model's first crossing to
            Theodorsen's matched point (:func:`aerojax.linear.pk.homotopy_matched_point`);
            ``"grid"`` is the search driven by the count of unstable roots (argument
            principle, :mod:`aerojax.linear.root_count`) over ``n_grid`` speeds; every
            Theodorsen ``FOUND`` is certified by that count (docs/theory.md §6.9).
            A ``"routh"`` or continued answer that cannot be certified (the eigenvalue
            at the crossing off the axis, Newton not converged) is ``NOT_CONVERGED``;
            with ``"auto"`` in a concrete call (outside ``jit``/``vmap``) the eigenvalue
            grid on :data:`FALLBACK_N_GRID` speeds or the count search then answers
            instead.
        loads: :class:`~aerojax.StaticLoads` (root angle, gravity, concentrated loads):
            the flutter of the deformed wing, linearized about its static equilibrium at
            each speed (:mod:`aerojax.linear.deformed`, docs/theory.md §13.3) on all
            coordinates, lag included: the eigenvalue grid (``method`` "auto" or "grid")
            with "quasi_steady" or "wagner"; with "theodorsen" the deformed Wagner crossing
            continued to Theodorsen's matched point ("auto") or the count search ("grid"), as
            for the straight wing. ``static_tip`` of the result is the equilibrium's tip
            deflection at U_F. None (default): the straight wing.

    Returns:
        :class:`FlutterResult`; ``status`` says whether flutter was found below u_max.
    """
    require_x64()
    aero = as_aero(aero)
    model, modes = model_and_layout(wing, modes)
    check_search(u_max, n_grid, rtol)
    if loads is not None:
        return _loaded_flutter(model, modes, loads, u_max, n_grid, rtol, aero, method)
    resolved = _resolve_method(method, aero, model, modes)
    if not aero.has_state_matrix:
        return pk_result(model, modes, aero, u_max, n_grid, rtol, march=method == "grid")
    result = _flutter(model, modes, u_max, n_grid, rtol, aero, resolved)
    if method == "auto" and resolved == "routh":
        result = fall_back_to_grid(result, model, modes, u_max, n_grid, rtol)
    return result


def _loaded_flutter(model, modes, loads, u_max, n_grid, rtol, aero, method):
    """Flutter of the deformed wing (:func:`aerojax.linear.deformed.deformed_flutter`)."""
    loads = check_loads(loads)
    if method not in ("auto", "grid"):
        raise AerojaxInputError(
            f"method = {method!r} is not allowed with loads: the deformed wing is searched "
            "on the eigenvalue grid or by p-k ('auto' or 'grid')")
    return deformed_flutter(model, loads, modes, u_max, n_grid, rtol, aero, method)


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
                    QuasiSteady(), "grid")
    return replace_not_converged(result, grid)


def divergence(wing: AnyWing, modes=(4, 2, 2), *, u_max=None, n_grid: int = DEFAULT_N_GRID,
               rtol: float = 1e-12, aero="quasi_steady") -> DivergenceResult:
    """Divergence speed of ``wing``: the lowest U with det K(U) = 0 (docs/theory.md §6.2).

    Arguments as for :func:`flutter`. For strip theory it equals the closed form
    ``Wing.divergence_speed_closed_form`` whatever the mode counts. Divergence is static
    (k = 0, where C(0) = 1 and Wagner's φ(∞) = 1), so ``aero`` is checked but all three
    models give the same speed.
    """
    require_x64()
    as_aero(aero)
    model, modes = model_and_layout(wing, modes)
    check_search(u_max, n_grid, rtol)
    return _divergence(model, modes, u_max, n_grid, rtol)
