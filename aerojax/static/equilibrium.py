"""The static aeroelastic equilibrium of a loaded wing (docs/theory.md §13.2).

At speed U the deflection q* solves the nonlinear static equations

    R(q) = K(U) q + f_nl(q) − F(U) = 0,      K(U) = K_s + K_a(U),

with the structural stiffness K_s, the steady aerodynamic stiffness K_a(U) (strip theory
at k = 0, the same for every aerodynamic model: 𝒞(0) = 1, Wagner's φ(∞) = 1), the
Hodges–Dowell force f_nl (:meth:`StructuralModel.nonlinear_force`) and the loads
F(U) = weight and concentrated loads (:func:`aerojax.model.loads.structural_loads`) plus
the steady lift and moment of the root incidence α₀ (the strip stiffness acting on α₀).

Newton (``optimistix.Newton``) starts from the linear solution K(U)⁻¹F; where it fails
the loads are applied in steps (continuation in load), and a list of speeds is solved in
order from each previous equilibrium (continuation in speed). Derivatives with respect
to the wing, the speed and the loads come from optimistix's implicit-function adjoint,
never from the iterations. Past divergence (K(U) or the tangent stiffness at the solution
no longer positive, docs/theory.md §6.2) there is no stable equilibrium: the status says so.
"""

from __future__ import annotations

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from aerojax.aero.loads import applied_loads
from aerojax.aero.quasi_steady import assemble
from aerojax.core import dense
from aerojax.core.compile import jit
from aerojax.core.errors import (
    NONNEGATIVE,
    AerojaxInputError,
    check_scalar,
    check_static_number,
    is_concrete,
    real_array,
)
from aerojax.core.precision import require_x64
from aerojax.core.status import StatusCode
from aerojax.model.loads import StaticLoads
from aerojax.model.structure import model_and_layout

#: Newton's relative tolerance on the deflection, and its iteration limit.
DEFAULT_RTOL = 1e-12
DEFAULT_MAX_STEPS = 50
#: Load steps of the continuation that runs where the direct Newton solve fails.
LOAD_STEPS = 8
#: A continuation in load that fails after a step whose tangent-stiffness margin
#: (:func:`stiffness_margin`) fell below this has met a fold: NO_EQUILIBRIUM.
FOLD_MARGIN = 0.2
#: A converged equilibrium must satisfy ‖R‖ ≤ this × ‖F‖ (or × ‖K_s q‖).
RESIDUAL_TOL = 1e-10


class EquilibriumStatus(StatusCode):
    """Outcome of :func:`equilibrium`."""

    CONVERGED = 0, "Newton converged and the residual is below RESIDUAL_TOL"
    NOT_CONVERGED = 1, ("Newton did not converge, directly or by continuation in load, in "
                        "max_steps iterations")
    NO_EQUILIBRIUM = 2, ("past divergence: the stiffness K(U), or the tangent stiffness at "
                         "the solution, is no longer positive, or the continuation in load "
                         "met a fold of the equilibrium branch (a static limit point) — "
                         "there is no stable equilibrium continued from the unloaded wing")
    INVALID_INPUT = 3, ("a traced model field, speed or load is non-finite or out of range; "
                        "nothing was solved and the deflections are nan")


#: Readable name of an integer :class:`EquilibriumStatus` code.
equilibrium_status_label = EquilibriumStatus.label_of


class Equilibrium(eqx.Module):
    """A static aeroelastic equilibrium (or a batch of them, one per speed).

    Attributes:
        speed: U [m/s].
        coordinates: q*, the generalized coordinates (flap, torsion, lag).
        status: :class:`EquilibriumStatus` code.
        tip: (tip flap w [m, down], tip twist θ [rad, nose up], tip lag v [m, aft]).
        residual: ‖R(q*)‖ relative to ‖F‖.
        newton_steps: Newton iterations of the last solve.
        modes: the coordinate layout (static).
    """

    speed: Float[Array, ...]
    coordinates: Float[Array, "... n"]
    status: Int[Array, ...]
    tip: Float[Array, "... 3"]
    residual: Float[Array, ...]
    newton_steps: Int[Array, ...]
    modes: tuple = eqx.field(static=True)

    @property
    def converged(self):
        return self.status == EquilibriumStatus.CONVERGED

    @property
    def tip_deflection(self):
        """Tip deflection, positive up (−w) [m]."""
        return -self.tip[..., 0]

    @property
    def tip_twist(self):
        """Tip twist θ [rad], nose up (the elastic twist; the incidence adds α₀)."""
        return self.tip[..., 1]

    @property
    def tip_lag(self):
        """Tip lag deflection v [m], aft."""
        return self.tip[..., 2]

    @property
    def status_label(self) -> str:
        return equilibrium_status_label(self.status)

    def fields(self, wing, xi) -> Float[Array, "... 3 k"]:
        """The deflection along the span: (flap w [m], twist θ [rad], lag v [m]) at the
        span fractions ``xi`` (``wing`` the model this equilibrium is of)."""
        model, modes = model_and_layout(wing, self.modes)
        shapes = model.prepared(modes).field_shapes(modes, np.asarray(xi, dtype=np.float64))
        return jnp.einsum("fkn,...n->...fk", shapes, self.coordinates)


def static_stiffness(model, speed, modes) -> Float[Array, "n n"]:
    """K(U) = K_s + K_a(U) on all coordinates (steady loads)."""
    return assemble(model, speed, modes).stiffness


def residual_with(model, modes, stiffness, force, q) -> Float[Array, " n"]:
    """``K q + f_nl(q) − F`` with K and F already assembled."""
    return stiffness @ q + model.nonlinear_force(q, modes) - force


def tangent_with(model, modes, stiffness, q) -> Float[Array, "n n"]:
    """``K + ∂f_nl/∂q`` at q with K already assembled (autodiff of the same force)."""
    return stiffness + jax.jacfwd(lambda q_: model.nonlinear_force(q_, modes))(q)


def static_residual(model, speed, modes, loads: StaticLoads, q) -> Float[Array, " n"]:
    """R(q) = K(U) q + f_nl(q) − F(U) (docs/theory.md §13.2) [N, N·m]."""
    return residual_with(model, modes, static_stiffness(model, speed, modes),
                         applied_loads(model, speed, modes, loads), q)


def tangent_stiffness(model, speed, modes, q) -> Float[Array, "n n"]:
    """∂R/∂q = K(U) + ∂f_nl/∂q at q (by autodiff of the same force)."""
    return tangent_with(model, modes, static_stiffness(model, speed, modes), q)


def stiffness_margin(structural, stiffness) -> jax.Array:
    """The smallest real part of the eigenvalues of K_s⁻¹ K (``structural`` = K_s): 1 at
    U = 0 and no load, 0 where the static system diverges (docs/theory.md §6.2, §13.2).
    A status: no derivatives flow through it."""
    matrix = jax.lax.stop_gradient(dense.solve_matrix(structural, stiffness))
    return jnp.min(dense.eigvals(matrix).real)


def _newton(model, modes, stiffness, force, guess, scale, force_scale, rtol, max_steps):
    """One optimistix Newton solve of ``K q + f_nl(q) = F`` on q/scale from ``guess``, K
    and F assembled once (their derivatives reach the model, the speed and the loads
    through the implicit adjoint's ``args``): (q, ok, steps)."""
    import optimistix as optx  # here, not at import: the straight-wing commands never load it

    def equations(x, args):
        model_, stiffness_, force_ = args
        return residual_with(model_, modes, stiffness_, force_, x * scale) / force_scale

    # atol bounds |residual| (scaled) at termination, where optimistix ignores rtol: a
    # hundredth of the step tolerance, well above the rounding floor (≈ 1e-15)
    solver = optx.Newton(rtol=rtol, atol=rtol * 1e-2)
    sol = optx.root_find(equations, solver, guess / scale, args=(model, stiffness, force),
                         max_steps=max_steps, throw=False)
    return sol.value * scale, sol.result == optx.RESULTS.successful, sol.stats["num_steps"]


def solve(model, speed, modes, loads: StaticLoads, guess=None, *, rtol=DEFAULT_RTOL,
          max_steps: int = DEFAULT_MAX_STEPS, check_stability: bool = True):
    """q*, its status, relative residual and Newton steps at one speed (traceable; the
    model already prepared for ``modes``). ``guess``: a starting deflection (default the
    linear solution K(U)⁻¹F). ``check_stability=False`` skips the two eigenvalue tests
    of NO_EQUILIBRIUM (inside a search that only needs q*)."""
    k_s = model.structural_system(modes).stiffness
    k_u = static_stiffness(model, speed, modes)
    force = applied_loads(model, speed, modes, loads)
    linear = dense.solve(k_u, force)
    start = linear if guess is None else guess
    scale = jax.lax.stop_gradient(
        jnp.maximum(jnp.max(jnp.abs(linear)), 1e-12 * model.reference_length))
    # residuals are measured against the internal forces too (as RESIDUAL_TOL is): near
    # divergence K_s q* ≫ F and the rounding floor of K q − F is eps·|K_s q*|, not eps·|F|
    force_scale = jax.lax.stop_gradient(jnp.maximum(
        jnp.maximum(jnp.max(jnp.abs(force)), jnp.max(jnp.abs(k_s @ linear))), 1e-300))
    # Derivatives come from one final solve only (optimistix's implicit adjoint at the
    # root): the search for a start — direct Newton, else continuation in load — runs on
    # frozen inputs, so that no reverse pass ever goes through an abandoned branch (under
    # vmap both branches of the cond run, and a failed one may hold a singular Jacobian).
    options = dict(scale=scale, force_scale=force_scale, rtol=rtol, max_steps=max_steps)
    f_model, f_speed, f_loads, f_k_s, f_k_u, f_force = jax.lax.stop_gradient(
        (model, speed, loads, k_s, k_u, force))
    search = partial(_newton, f_model, modes, f_k_u, **options)
    q, ok, steps = search(f_force, jax.lax.stop_gradient(start))

    def margin_at(q_):
        if not check_stability:
            return jnp.zeros(())
        return stiffness_margin(f_k_s, tangent_with(f_model, modes, f_k_u,
                                                    jax.lax.stop_gradient(q_)))

    def by_continuation(_):
        def step(carry, factor):
            q_prev, ok_prev, margin_prev = carry
            part = applied_loads(f_model, f_speed, modes, f_loads.scaled(factor))
            q_next, ok_next, n = search(part, q_prev)
            ok_next = ok_prev & ok_next
            margin_next = jnp.where(ok_next, margin_at(q_next), margin_prev)
            return (jnp.where(ok_next, q_next, q_prev), ok_next, margin_next), n

        factors = jnp.arange(1, LOAD_STEPS + 1) / LOAD_STEPS
        (q_c, ok_c, margin_c), ns = jax.lax.scan(
            step, (jnp.zeros_like(linear), jnp.asarray(True), jnp.ones(())), factors)
        return q_c, ok_c, jnp.sum(ns), margin_c

    q, ok, steps, last_margin = jax.lax.cond(
        ok, lambda _: (q, ok, steps, jnp.ones(())), by_continuation, None)
    q = jax.lax.stop_gradient(jnp.where(jnp.all(jnp.isfinite(q)), q, 0.0))
    q, polished, polish_steps = _newton(model, modes, k_u, force, q, **options)
    ok, steps = ok & polished, steps + polish_steps
    residual = jnp.linalg.norm(residual_with(model, modes, k_u, force, q)) / jnp.maximum(
        jnp.linalg.norm(force), jnp.linalg.norm(k_s @ q))
    residual = jnp.where(jnp.linalg.norm(force) > 0, residual, jnp.linalg.norm(q))
    stable = True
    if check_stability:
        # a statically unstable state, or a continuation in load that stopped where the
        # tangent stiffness was nearly singular (the branch folds: a static limit point)
        stable = ((stiffness_margin(f_k_s, f_k_u) > 0) & (margin_at(q) > 0)
                  & (ok | (last_margin > FOLD_MARGIN)))
    status = jnp.where(
        ~stable, EquilibriumStatus.NO_EQUILIBRIUM,
        jnp.where(ok & (residual <= RESIDUAL_TOL), EquilibriumStatus.CONVERGED,
                  EquilibriumStatus.NOT_CONVERGED))
    return q, status.astype(jnp.int32), residual, steps


def invalid_inputs(model, speed, loads) -> jax.Array:
    """True where a traced model field, the speed or a load is invalid."""
    return (model.invalid_input() | loads.invalid_input()
            | ~(jnp.isfinite(speed) & (speed >= 0)))


@partial(jit, static_argnames=("modes", "max_steps"))
def _equilibria(model, speeds, modes, loads, rtol, max_steps):
    invalid = invalid_inputs(model, speeds, loads)
    model = model.neutralized(model.invalid_input()).prepared(modes)
    loads = loads.neutralized(loads.invalid_input())
    safe = jnp.where(invalid, 0.0, speeds)
    tip_rows = model.tip_shapes(modes)

    def at(previous, u):
        q, status, residual, steps = solve(model, u, modes, loads, previous, rtol=rtol,
                                           max_steps=max_steps)
        ok = status == EquilibriumStatus.CONVERGED
        return jnp.where(ok, jax.lax.stop_gradient(q), previous), (q, status, residual, steps)

    first = dense.solve(static_stiffness(model, safe[0], modes),
                        applied_loads(model, safe[0], modes, loads))
    _, (q, status, residual, steps) = jax.lax.scan(at, first, safe)
    status = jnp.where(invalid, EquilibriumStatus.INVALID_INPUT, status).astype(jnp.int32)
    q = jnp.where(invalid[:, None], jnp.nan, q)
    return Equilibrium(speed=speeds, coordinates=q, status=status, tip=q @ tip_rows.T,
                       residual=jnp.where(invalid, jnp.nan, residual), newton_steps=steps,
                       modes=modes)


def equilibrium(wing, speed, modes=(4, 2, 2), loads: StaticLoads | None = None, *,
                rtol: float = DEFAULT_RTOL,
                max_steps: int = DEFAULT_MAX_STEPS) -> Equilibrium:
    """The static aeroelastic equilibrium of ``wing`` under ``loads`` at ``speed``
    (docs/theory.md §13.2).

    Args:
        wing: a :class:`~aerojax.Wing`, :class:`~aerojax.SpanwiseWing`,
            :class:`~aerojax.NondimensionalWing` or :class:`~aerojax.TypicalSection`.
        speed: U [m/s] >= 0, or a 1-D array of speeds, solved in order, each from the
            previous equilibrium (continuation in speed).
        modes: (flap, torsion, lag) mode counts; lag takes part (the deformed wing couples it).
        loads: :class:`~aerojax.StaticLoads` (default none: the straight wing, q* = 0).
        rtol: Newton's relative tolerance on the deflection.
        max_steps: Newton iterations per solve.

    Returns:
        :class:`Equilibrium` (batched over the speeds of an array ``speed``); its
        ``status`` says whether it converged and whether an equilibrium exists.
        Differentiable with respect to the wing, the speed and the loads (implicit
        function theorem).
    """
    require_x64()
    model, modes = model_and_layout(wing, modes)
    loads = check_loads(loads)
    given = speed
    if is_concrete(speed):
        speed = real_array("speed", speed)
        NONNEGATIVE.check("speed", speed)
    if jnp.ndim(speed) > 1 or jnp.size(speed) == 0:
        raise AerojaxInputError(
            f"speed = {given!r} is not allowed: it must be one speed [m/s] or a non-empty "
            "1-D array of them")
    check_static_number("max_steps", max_steps, integer=True, minimum=1)
    check_scalar("rtol", rtol, positive=True)
    speeds = jnp.atleast_1d(jnp.asarray(speed, dtype=jnp.float64))
    result = _equilibria(model, speeds, modes, loads, jnp.asarray(rtol, jnp.float64),
                         max_steps)
    if jnp.ndim(speed) == 0:
        return jax.tree_util.tree_map(lambda a: a[0], result)
    return result


def check_loads(loads) -> StaticLoads:
    """``loads`` as :class:`StaticLoads` (None: no loads), or a clear error."""
    if loads is None:
        return StaticLoads()
    if not isinstance(loads, StaticLoads):
        raise AerojaxInputError(
            f"loads = {loads!r} is not allowed: it must be an aerojax.StaticLoads "
            "(root_angle=…, gravity=…, tip_force=…, tip_moment=…) or None")
    return loads
