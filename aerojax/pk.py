"""Frequency-domain flutter: the p-k method with Theodorsen's C(k), refined to the matched
point, with derivatives by the implicit function theorem.

At speed U the loads of harmonic motion at reduced frequency ``k = ωb/U`` are those of
:mod:`aerojax.unsteady` with the circulatory factor 𝒞 = C(k). The p-k method (Hassig
1971) finds, for each aeroelastic branch, the eigenvalue ``p = g + iω`` of the first-order
matrix built with C(k) evaluated at its own frequency, ``k = ω b/U``, by fixed-point
iteration; branches are continued along a grid of speeds. Flutter is the lowest U where
an oscillatory branch has ``Re p = 0``: there p-k is exact, i.e. the matched point

    det Z(U, ω) = det(−ω²M + iω C(C(k)) + K(C(k))) = 0,    k = ωb/U,

two real equations for (U_F, ω_F). The search brackets the first sign change of
``max_j Re p_j(U)`` and refines it with the Illinois method (:mod:`aerojax._root`).

Derivatives: the returned ``(speed, frequency)`` carry the tangent of the matched-point
equations, ``d(U_F, ω_F)/dθ = −J⁻¹ ∂F/∂θ`` with ``F = (Re, Im) det Z̃`` and J its
Jacobian in (U, ω) (see :func:`matched_point_tangent`) — never the derivative of the
iteration. The same equations with 𝒞 = 1 or R.T. Jones' C(k) are the exact flutter
conditions of the quasi-steady and Wagner state-space models, so the tangent applies to
all three aerodynamic models.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from ._compile import jit
from ._root import Bracket, illinois
from .assembly import ModalSystem, Modes
from .stability import state_matrix
from .theodorsen import jones_approximation, theodorsen
from .unsteady import block_sizes, frequency_matrix, split_system
from .wagner import JONES_EPS, JONES_PSI

#: Fixed-point iterations of the p-k method per speed (converges in ~5–15).
PK_ITERATIONS = 40
#: |Δk|/max(k, 1e-3) at which a p-k branch counts as converged.
PK_TOL = 1e-12


def lift_deficiency(aero: str, k):
    """The circulatory factor 𝒞(k) of an aerodynamic model at reduced frequency k."""
    if aero == "quasi_steady":
        return jnp.ones_like(k) + 0j
    if aero == "theodorsen":
        return theodorsen(k)
    if aero == "wagner":
        return jones_approximation(k, JONES_PSI, JONES_EPS)
    raise ValueError(aero)


def _matrix_at(split, aero, k):
    return state_matrix(ModalSystem(*split.with_factor(lift_deficiency(aero, k))))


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
        lam = jnp.linalg.eigvals(_matrix_at(split, aero, k))
        new = lam[jnp.argmin(jnp.abs(lam - p))]
        change = jnp.abs(jnp.abs(new.imag) - jnp.abs(p.imag)) * b / u
        return new, change / jnp.maximum(k, 1e-3), it + 1

    p, change, _ = jax.lax.while_loop(cond, body, (p, jnp.inf, 0))
    return p, change


def pk_eigenvalues(model, speed, modes: Modes, aero: str, guess, iterations=PK_ITERATIONS):
    """p-k eigenvalues of every branch at ``speed`` from ``guess`` (n complex values).

    Returns ``(p, residual)``: the converged eigenvalues and each branch's last relative
    change of k.
    """
    split = split_system(model, speed, modes)
    return jax.vmap(lambda p: _pk_branch(split, aero, p, iterations))(guess)


def _initial_branches(model, speed, modes, n):
    """The n oscillatory quasi-steady eigenvalues at a low speed (Im λ > 0)."""
    split = split_system(model, speed, modes)
    lam = jnp.linalg.eigvals(_matrix_at(split, "quasi_steady", 0.0))
    return lam[jnp.argsort(-lam.imag)[:n]]


def pk_branches(model, speeds, modes: Modes, aero: str = "theodorsen"):
    """p-k roots (s × n, Im p > 0) continued along ``speeds`` from the quasi-steady roots
    at ``speeds[0]``: the V-g / V-ω data of the frequency-domain model."""
    n = sum(block_sizes(model, modes))
    guess = _initial_branches(model, speeds[0], modes, n)

    def step(p, u):
        p_new, _ = pk_eigenvalues(model, u, modes, aero, p)
        return p_new, p_new

    return jax.lax.scan(step, guess, speeds)[1]


def _margin(p):
    oscillatory = p.imag > 1e-9 * jnp.abs(p)
    return jnp.max(jnp.where(oscillatory, p.real, -jnp.inf))


def matched_point_residual(model, modes, aero, y):
    """``F(y) = (Re, Im) det(K_s⁻¹ Z(U, ω))`` at ``y = (U, ω)`` — zero at flutter.

    ``K_s`` (the still-air stiffness, structural only) just scales the determinant.
    """
    speed, omega = y[0], y[1]
    split = split_system(model, speed, modes)
    k = omega * split.semichord / speed
    z = frequency_matrix(split, omega, lift_deficiency(aero, k))
    scale = split_system(model, 0.0, modes).stiffness
    d = jnp.linalg.det(jnp.linalg.solve(scale + 0j, z))
    return jnp.stack([d.real, d.imag])


@partial(jax.custom_jvp, nondiff_argnums=(0, 1))
def matched_point(search, residual, params):
    """``(y, status, extra)`` from ``search(params)``, ``y = (U_F, ω_F)`` differentiable by
    the implicit function theorem on ``residual(y, params) = 0`` (two real equations).

    The tangent ``ẏ = −J⁻¹ (∂F/∂p)·ṗ``, ``J = ∂F/∂y``, is itself plain differentiable JAX, so
    derivatives of any order work; it is NaN where ``status != 0``. ``extra`` (the
    eigenvalue data of the search) carries no derivative. As in
    :func:`aerojax._implicit.implicit_root`, traced values must enter through ``params``.
    """
    return search(params)


@matched_point.defjvp
def _matched_point_jvp(search, residual, primals, tangents):
    (params,), (d_params,) = primals, tangents
    y, status, extra = matched_point(search, residual, params)
    found = status == 0
    jac = jax.jacfwd(lambda v: residual(v, params))(y)
    _, d_f = jax.jvp(lambda p: residual(y, p), (params,), (d_params,))
    jac = jnp.where(found, jac, jnp.eye(2))
    d_y = -jnp.linalg.solve(jac, d_f) * jnp.where(found, 1.0, jnp.nan)
    zero = jax.tree_util.tree_map(jnp.zeros_like, extra)
    return (y, status, extra), (d_y, np.zeros(jnp.shape(status), jax.dtypes.float0), zero)


def pk_search(model, modes: Modes, aero: str, u_max, n_grid: int, rtol):
    """Bracket and refine the first p-k flutter crossing (internal, traceable).

    Returns ``(bracket, refined, p_at_root, residual_at_root)``.
    """
    grid = jnp.linspace(1e-3 * u_max, u_max, n_grid)
    n = sum(block_sizes(model, modes))
    guess = _initial_branches(model, grid[0], modes, n)
    p_first, _ = pk_eigenvalues(model, grid[0], modes, aero, guess)
    g_first = _margin(p_first)

    # March up the grid, continuing the branches, and stop at the first sign change (the
    # grid beyond it is never needed).
    def cond(carry):
        i, _, g_prev, _, g_cur = carry
        return (i < n_grid - 1) & ~((g_prev <= 0) & (g_cur > 0)) & (g_first <= 0)

    def body(carry):
        i, _, _, p_cur, g_cur = carry
        p_next, _ = pk_eigenvalues(model, grid[i + 1], modes, aero, p_cur)
        return i + 1, p_cur, g_cur, p_next, _margin(p_next)

    i, p_lo, g_lo, _, g_hi = jax.lax.while_loop(
        cond, body, (jnp.array(0), p_first, g_first, p_first, g_first))
    found = (i > 0) & (g_lo <= 0) & (g_hi > 0)
    bracket = Bracket(grid[jnp.maximum(i - 1, 0)], grid[i], g_lo, g_hi, found, g_first > 0)

    def g(u):
        p, _ = pk_eigenvalues(model, u, modes, aero, p_lo)
        return _margin(p)

    refined = illinois(g, bracket, rtol=rtol)
    p_root, residual = pk_eigenvalues(model, refined.root, modes, aero, p_lo,
                                      iterations=2 * PK_ITERATIONS)
    return bracket, refined, p_root, residual


@partial(jit, static_argnames=("modes", "aero", "n_grid"))
def pk_flutter_raw(model, modes, aero, u_max, n_grid, rtol):
    """Jitted p-k search; see :func:`aerojax.flutter` with ``aero=`` for the public API."""
    return pk_search(model, modes, aero, u_max, n_grid, rtol)


def critical_mode(model, modes, aero, speed, p):
    """The flutter eigenvalue (branch of largest Re p) and its shape on q."""
    split = split_system(model, speed, modes)
    j = jnp.argmax(jnp.where(p.imag > 1e-9 * jnp.abs(p), p.real, -jnp.inf))
    lam_c = p[j]
    k = jnp.abs(lam_c.imag) * split.semichord / speed
    lam, vec = jnp.linalg.eig(_matrix_at(split, aero, k))
    i = jnp.argmin(jnp.abs(lam - lam_c))
    n = split.mass.shape[0]
    shape = vec[:n, i]
    return lam[i], shape / shape[jnp.argmax(jnp.abs(shape))]


def _pk_result(model, modes, aero, u_max, n_grid, rtol):
    from .flutter import FlutterResult, Status, _u_max

    u_max = _u_max(model, u_max)

    def search(params):  # traced values enter through params, never by closure
        m, um, rt = params
        bracket, refined, p_root, residual = pk_search(m, modes, aero, um, n_grid, rt)
        # only the flutter branch must be converged (heavily damped, nearly real branches
        # are where the p-k iteration is slow, and they do not decide flutter)
        oscillatory = p_root.imag > 1e-9 * jnp.abs(p_root)
        critical = jnp.argmax(jnp.where(oscillatory, p_root.real, -jnp.inf))
        converged = refined.converged & (residual[critical] <= 1e3 * PK_TOL)
        status = jnp.where(
            bracket.starts_positive, Status.UNSTABLE_AT_START,
            jnp.where(~bracket.found, Status.NOT_FOUND,
                      jnp.where(converged, Status.FOUND, Status.NOT_CONVERGED)))
        lam, shape = critical_mode(m, modes, aero, refined.root, p_root)
        y = jnp.stack([refined.root, lam.imag])
        return y, status.astype(jnp.int32), (lam, shape)

    def residual(y, params):
        return matched_point_residual(params[0], modes, aero, y)

    y, status, (lam, shape) = matched_point(search, residual, (model, u_max, rtol))
    nan = jnp.where(status == Status.FOUND, 0.0, jnp.nan)
    return FlutterResult(
        speed=y[0] + jnp.where(status == Status.FOUND, 0.0, jnp.inf),
        frequency=y[1] + nan,
        reduced_frequency=y[1] * model.semichord / y[0] + nan,
        eigenvalue=1j * y[1] + nan,  # Re λ = 0 at flutter; differentiable through ω_F
        eigenvector=shape + nan,  # (no derivative: the p-k eigenvector is not tracked)
        status=status,
        u_max=u_max,
    )


pk_result = partial(jit, static_argnames=("modes", "aero", "n_grid"))(_pk_result)
