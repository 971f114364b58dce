"""Frequency-domain flutter: the p-k method with Theodorsen's C(k), refined to the matched
point, with derivatives by the implicit function theorem.

At speed U the loads of harmonic motion at reduced frequency ``k = ωb/U`` are those of
:mod:`aerojax.aero.unsteady` with the circulatory factor 𝒞 = C(k). The p-k method (Hassig
1971) finds, for each aeroelastic branch, the eigenvalue ``p = g + iω`` of the first-order
matrix built with C(k) evaluated at its own frequency, ``k = ω b/U``, by fixed-point
iteration; branches are continued along a grid of speeds. Flutter is the lowest U where
an oscillatory branch has ``Re p = 0``: there p-k is exact, i.e. the matched point

    det Z(U, ω) = det(−ω²M + iω C(C(k)) + K(C(k))) = 0,    k = ωb/U,

two real equations for (U_F, ω_F). The search brackets the first sign change of
``max_j Re p_j(U)`` and refines it with the Illinois method (:mod:`aerojax.core.root`).

Derivatives: the returned ``(speed, frequency)`` carry the tangent of the matched-point
equations, ``d(U_F, ω_F)/dθ = −J⁻¹ ∂F/∂θ`` with ``F = (Re, Im) det Z̃`` and J its
Jacobian in (U, ω) (see :func:`matched_point_tangent`) — never the derivative of the
iteration. The same equations with 𝒞 = 1 or R.T. Jones' C(k) are the exact flutter
conditions of the quasi-steady and Wagner state-space models, so the tangent applies to
all three aerodynamic models.
"""

from __future__ import annotations

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from aerojax.aero.models import QuasiSteady, Wagner, as_aero
from aerojax.aero.unsteady import frequency_matrix
from aerojax.core.compile import BALANCED, jit
from aerojax.core.dense import det as dense_det
from aerojax.core.dense import eigvals as dense_eigvals
from aerojax.core.dense import solve as dense_solve
from aerojax.core.errors import is_concrete
from aerojax.core.implicit import implicit_root
from aerojax.linear.boundary import (
    critical_eigenpair,
    crossing_result,
    fallback_n_grid,
    flutter_grid_search,
    grid_speeds,
    mark_invalid,
    replace_not_converged,
    screen,
)
from aerojax.linear.results import FlutterResult, Status
from aerojax.linear.root_count import count_certificate, count_search
from aerojax.model.assembly import ModalSystem, Modes, state_matrix
from aerojax.static.loaded import frequency_system

#: Fixed-point iterations of the p-k method per speed (converges in ~5–15).
PK_ITERATIONS = 40
#: |Δk|/max(k, 1e-3) at which a p-k branch counts as converged.
PK_TOL = 1e-12


def pk_state_matrix(split, aero, omega):
    """The first-order matrix with 𝒞 evaluated at frequency ``omega`` [rad/s]."""
    factor = aero.lift_deficiency(split.reduced_frequencies(omega))
    return state_matrix(ModalSystem(*split.with_factor(factor)))


def _pk_branch(split, aero, p, iterations):
    """Fixed-point p-k iteration of one branch from the guess ``p`` (complex).

    Stops when the relative change of k is below :data:`PK_TOL` or after ``iterations``;
    returns the eigenvalue and that last change.
    """
    b, u = split.semichord, jnp.maximum(split.speed, 1e-300)

    def cond(carry):
        _, change, it = carry
        return (change > PK_TOL) & (it < iterations)

    def body(carry):
        p, _, it = carry
        k = jnp.abs(p.imag) * b / u
        lam = dense_eigvals(pk_state_matrix(split, aero, jnp.abs(p.imag)))
        new = lam[jnp.argmin(jnp.abs(lam - p))]
        change = jnp.abs(jnp.abs(new.imag) - jnp.abs(p.imag)) * b / u
        return new, change / jnp.maximum(k, 1e-3), it + 1

    p, change, _ = jax.lax.while_loop(cond, body, (p, jnp.inf, 0))
    return p, change


def pk_eigenvalues(model, speed, modes: Modes, aero, guess, iterations=PK_ITERATIONS):
    """p-k eigenvalues of every branch at ``speed`` from ``guess`` (n complex values).

    Returns ``(p, residual)``: the converged eigenvalues and each branch's last relative
    change of k.
    """
    return _pk_eigenvalues(frequency_system(model, modes), speed, aero, guess, iterations)


def _pk_eigenvalues(system, speed, aero, guess, iterations=PK_ITERATIONS):
    split = system.at(speed)
    return jax.vmap(lambda p: _pk_branch(split, aero, p, iterations))(guess)


def _initial_branches(system, speed):
    """The n oscillatory quasi-steady eigenvalues at a low speed (Im λ > 0), one per
    coordinate of ``system`` (:func:`~aerojax.static.loaded.frequency_system`)."""
    split = system.at(speed)
    lam = dense_eigvals(pk_state_matrix(split, QuasiSteady(), 0.0))
    return lam[jnp.argsort(-lam.imag)[: split.mass.shape[0]]]


def pk_branches(model, speeds, modes: Modes, aero="theodorsen"):
    """p-k roots (s × n, Im p > 0) continued along ``speeds`` from the quasi-steady roots
    at ``speeds[0]``: the V-g / V-ω data of the frequency-domain model."""
    aero = as_aero(aero)
    system = frequency_system(model, modes)
    guess = _initial_branches(system, speeds[0])

    def step(p, u):
        p_new, _ = _pk_eigenvalues(system, u, aero, p)
        return p_new, p_new

    return jax.lax.scan(step, guess, speeds)[1]


def _scaled_det(system, z):
    """``det(K_s⁻¹ Z)``: the determinant scaled by the still-air stiffness, as
    ``det(D⁻¹Z) / det(D⁻¹K_s)`` with D = diag(K_s) (rows scaled, so neither overflows):
    one complex factorization, not a solve with n right-hand sides and then another."""
    k = system.still_air_stiffness
    rows = 1.0 / jnp.diagonal(k)[:, None]
    return dense_det(rows * z) / dense_det(rows * k)


def matched_point_residual(system, aero, y):
    """``F(y) = (Re, Im) det(K_s⁻¹ Z(U, ω))`` at ``y = (U, ω)`` — zero at flutter.

    ``K_s`` (the still-air stiffness, structural only) just scales the determinant;
    ``system``: :func:`~aerojax.static.loaded.frequency_system`.
    """
    speed, omega = y[0], y[1]
    split = system.at(speed)
    z = frequency_matrix(split, omega, aero.lift_deficiency(split.reduced_frequencies(omega)))
    d = _scaled_det(system, z)
    return jnp.stack([d.real, d.imag])


def _factor_path(aero, t):
    """𝒞_t(k) = (1 − t)·Jones(k) + t·𝒞(k): from R.T. Jones' approximation (t = 0, the
    Wagner model's exact frequency-domain factor) to the model's factor (t = 1;
    Theodorsen's C(k))."""
    return lambda k: ((1 - t) * Wagner().lift_deficiency(k) + t * aero.lift_deficiency(k))


def _path_residual(system, aero, t, y):
    """:func:`matched_point_residual` with the factor 𝒞_t of :func:`_factor_path`
    (pure JAX: no LAPACK)."""
    speed, omega = y[0], y[1]
    split = system.at(speed)
    z = frequency_matrix(split, omega, _factor_path(aero, t)(split.reduced_frequencies(omega)))
    d = _scaled_det(system, z)
    return jnp.stack([d.real, d.imag])


#: Steps of the homotopy from Jones' to Theodorsen's factor, Newton steps per step, and
#: Newton steps at Theodorsen's factor at the end.
HOMOTOPY_STEPS = 4
NEWTON_PER_STEP = 4
NEWTON_FINAL = 6
#: Relative size of the last Newton step below which the matched point is certified.
MATCHED_TOL = 1e-10


def _newton(system, aero, t, y):
    """One Newton step on the matched-point equations at 𝒞_t → (y, relative step)."""
    f = _path_residual(system, aero, t, y)
    jac = jax.jacfwd(lambda v: _path_residual(system, aero, t, v))(y)
    step = dense_solve(jac, f)
    return y - step, jnp.max(jnp.abs(step) / jnp.abs(y))


def homotopy_matched_point(system, aero, y0):
    """Theodorsen's matched point ``(U, ω)`` followed by continuation from ``y0``, the
    Wagner model's flutter point (a matched point of Jones' factor): Newton on the two
    real equations ``det Z = 0`` along 𝒞_t, t = 0 → 1 (:func:`_factor_path`). Returns
    ``(y, last relative step)``; pure JAX (no eigenvalues), so it batches under vmap."""
    ts = np.repeat(np.arange(1, HOMOTOPY_STEPS + 1) / HOMOTOPY_STEPS, NEWTON_PER_STEP)
    return _newton_steps(system, aero, y0, np.r_[ts, np.ones(NEWTON_FINAL)])


def _newton_steps(system, aero, y, ts):
    """Newton steps at the factors 𝒞_t, t in ``ts`` (a scan: one compiled step)."""
    def step(carry, t):
        return _newton(system, aero, t, carry[0]), None

    return jax.lax.scan(step, (y, jnp.asarray(jnp.inf)), jnp.asarray(ts))[0]


def _null_shape(system, aero, y):
    """The flutter shape on q: the null vector of Z(U_F, ω_F) by one inverse iteration
    (entry of largest modulus = 1)."""
    split = system.at(y[0])
    z = frequency_matrix(split, y[1], aero.lift_deficiency(split.reduced_frequencies(y[1])))
    n = z.shape[0]
    shift = 1e-12 * jnp.max(jnp.abs(z)) * jnp.eye(n)
    x = dense_solve(z + shift, jnp.ones(n, dtype=z.dtype))
    x = dense_solve(z + shift, x / x[jnp.argmax(jnp.abs(x))])
    return x / x[jnp.argmax(jnp.abs(x))]


def wagner_start(system, model, modes, u_max, n_grid, rtol):
    """``(U, status, λ)``: the Wagner model's first flutter crossing on the eigenvalue
    grid, where the continuation to Theodorsen's matched point starts; its state matrices
    from the assembled ``system`` (:class:`~aerojax.aero.unsteady.HarmonicSystem`)."""
    def state(_wing, speed, _modes):
        return Wagner().split_state_matrix(system.at(speed))

    root, status = flutter_grid_search(state, model, modes, u_max, n_grid, rtol)
    lam, _ = critical_eigenpair(model, root, modes, state=state)
    return root, status, lam


def matched_point_search(model, modes, aero, u_max, n_grid, rtol, *, march, start,
                         certify=True):
    """``(y, status, shape)``, ``y = (U_F, ω_F)`` with the tangent of the matched-point
    equations (traceable; the model screened). ``start(system, model, modes, u_max, n_grid,
    rtol) -> (U, status, λ)`` gives the Wagner crossing continued to Theodorsen's matched
    point (:func:`homotopy_matched_point`); with ``march`` the search driven by the count
    of unstable roots instead (:func:`~aerojax.linear.root_count.count_search` on
    ``n_grid`` speeds, then Newton on the matched point), which cannot miss a crossing
    that a branch march misses. Either way ``FOUND`` only where Newton converges to a
    matched point in the search range that the count certifies as the first crossing
    (:func:`~aerojax.linear.root_count.count_certificate`, docs/theory.md §6.9); with
    ``certify=False`` that certificate is left to the caller (:func:`certified`).
    ``model`` may be a :class:`~aerojax.static.loaded.LoadedWing`: then every step runs on
    the wing linearized about its equilibrium. The frequency-domain system is assembled
    once (:func:`~aerojax.static.loaded.frequency_system`) and handed to every step."""

    def search(params):  # traced values enter through params, never by closure
        m, um, rt = params
        system = frequency_system(m, modes)
        grid = grid_speeds(m, um, n_grid)
        if march:
            root, status, lam = count_search(system, aero, grid)
            y, change = _newton_steps(system, aero, jnp.stack([root, jnp.abs(lam.imag)]),
                                      np.ones(NEWTON_FINAL + COUNT_NEWTON_EXTRA))
        else:
            root, status, lam = start(system, m, modes, um, n_grid, rt)
            y, change = homotopy_matched_point(system, aero,
                                               jnp.stack([root, jnp.abs(lam.imag)]))
        converged = (jnp.all(jnp.isfinite(y)) & (change <= MATCHED_TOL) & (y[0] > 0)
                     & (y[0] <= um) & (y[1] > 0)
                     & (crossing_rate(system, aero, y) * y[0] / y[1] > TRANSVERSAL))
        y = jnp.where(jnp.isfinite(y), y, jnp.stack([um, 1.0]))
        if certify:
            converged = converged & count_certificate(system, aero, grid[0], y[0], y[1])
        status = jnp.where((status == Status.FOUND) & ~converged, Status.NOT_CONVERGED,
                           status).astype(jnp.int32)
        return y, status, _null_shape(system, aero, y)

    def residual(y, params, shape):
        return matched_point_residual(frequency_system(params[0], modes), aero, y)

    return implicit_root(search, residual, (model, u_max, rtol))


#: Newton steps beyond NEWTON_FINAL from the count search's start (its speed within a
#: 512th of a grid step, its frequency where the phase falls fastest).
COUNT_NEWTON_EXTRA = 6


#: A certified matched point needs ``Re dp/dU · U/ω`` above this: a root crossing into the
#: right half-plane (Hopf transversality). An undamped mode that nothing couples (lag at
#: zero load) solves det Z(U, iω) = 0 at every U, with rate 0 to rounding.
TRANSVERSAL = 1e-6


def crossing_rate(system, aero, y):
    """``Re dp/dU`` [1/s per m/s] of the root through the matched point ``y = (U, ω)``:
    ``dp/dU = −H_U/H_p`` of ``H(U, p) = det K_s⁻¹(p²M + pC + K)`` with 𝒞 at ``k = ωb/U``
    (p-k's convention), at ``p = iω``. Positive where the root crosses into the right
    half-plane as U grows."""
    omega = jax.lax.stop_gradient(y[1])

    def h(speed, p):  # Z(−ip) = p²M + pC + K: the frequency matrix at ω = p/i
        split = system.at(speed)
        factor = aero.lift_deficiency(split.reduced_frequencies(omega))
        return _scaled_det(system, frequency_matrix(split, -1j * p, factor))

    u, p = jax.lax.stop_gradient(y[0]), 1j * omega
    h_u = jax.jvp(lambda v: h(v, p), (u,), (jnp.ones_like(u),))[1]
    h_p = jax.jvp(lambda z: h(u, z), (p,), (jnp.ones_like(p),))[1]
    return (-h_u / h_p).real


def _pk_result(model, modes, aero, u_max, n_grid, rtol, march=False):
    """Theodorsen flutter of the straight wing (see :func:`aerojax.flutter`,
    :func:`matched_point_search`), its certificate left to :func:`certified`."""
    model, u_max, rtol, invalid = screen(model, u_max, rtol, modes)
    y, status, shape = matched_point_search(model, modes, aero, u_max, n_grid, rtol,
                                            march=march, start=wagner_start, certify=False)
    return matched_result(model, y, mark_invalid(status, invalid), shape, u_max)


def _certificate(model, modes, aero, u_max, speed, frequency):
    """:func:`~aerojax.linear.root_count.count_certificate` of ``speed`` (flutter
    frequency ``frequency``) as the first flutter speed of the wing above its lowest
    searched speed (a stand-in speed where ``speed`` is not finite, the answer then
    unused)."""
    model, u_max, _, _ = screen(model, u_max, 1e-12, modes)
    u_low = grid_speeds(model, u_max, 1)[0]  # the grids' first speed, whatever n_grid
    speed = jnp.where(jnp.isfinite(speed) & (speed > u_low), speed, u_max)
    return count_certificate(frequency_system(model, modes), aero, u_low, speed, frequency)


# Its own program, compiled at LLVM level 1 (BALANCED): the count's loops run ~4x faster
# than at level 0 for ~1 s more compilation, and the default search, the count search
# and every n_grid share it (docs/theory.md §6.9).
_certificate_jit = partial(jit, profile=BALANCED, static_argnames=("modes", "aero"))(
    _certificate)


def certified(model, modes, aero, u_max, result: FlutterResult) -> FlutterResult:
    """``result`` with every ``FOUND`` that the count does not certify
    (:func:`_certificate`) turned ``NOT_CONVERGED``; nothing is counted where nothing was
    found (concrete calls). The count is not differentiated (its inputs stopped)."""
    found = result.status == Status.FOUND
    if is_concrete(found) and not bool(jnp.any(found)):
        return result
    wing, u_max, speed, frequency = jax.lax.stop_gradient(
        (model, u_max, result.speed, result.frequency))
    ok = _certificate_jit(wing, modes, aero, u_max, speed, frequency)
    status = jnp.where(found & ~ok, Status.NOT_CONVERGED, result.status).astype(jnp.int32)
    return eqx.tree_at(lambda r: r.status, result, status)


def matched_result(model, y, status, shape, u_max, **extra) -> FlutterResult:
    """The :class:`FlutterResult` of a matched point ``y = (U_F, ω_F)`` with flutter shape
    ``shape`` (:func:`aerojax.linear.boundary.crossing_result` with λ = iω_F: Re λ = 0 at
    flutter, differentiable through ω_F; the null vector carries no derivative)."""
    return crossing_result(model, y[0], status, 1j * y[1], shape, u_max, shape.shape[0],
                           **extra)


_pk_jit = partial(jit, static_argnames=("modes", "aero", "n_grid", "march"))(_pk_result)


def with_march_fallback(result, march):
    """``result`` with its ``NOT_CONVERGED`` members replaced by those of ``march()``
    (the search driven by the root count), where the call is concrete (outside
    ``jit``/``vmap``)."""
    status = result.status
    if not is_concrete(status) or not bool(jnp.any(status == Status.NOT_CONVERGED)):
        return result
    return replace_not_converged(result, march())


def pk_result(model, modes, aero, u_max, n_grid, rtol, march=False):
    """Theodorsen flutter; where the continuation from the Wagner point is not certified
    (``NOT_CONVERGED``) and the call is concrete, the search driven by the count of
    unstable roots instead (certified the same way; on
    :func:`~aerojax.linear.boundary.fallback_n_grid` speeds).
    ``march``: that count search only. ``aero``: a model object or its name."""
    aero = as_aero(aero)

    def solve(n, count_search_only):
        result = _pk_jit(model, modes, aero, u_max, n, rtol, march=count_search_only)
        return certified(model, modes, aero, u_max, result)

    result = solve(n_grid, march)
    if march:
        return result
    return with_march_fallback(result, lambda: solve(fallback_n_grid(aero, n_grid), True))
