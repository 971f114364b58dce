"""Jit-compiled scalar root search: first sign change on a grid, then Illinois refinement.

Used for the flutter condition ``max Re λ(U) = 0`` and the divergence condition
``det K(U) = 0``. Everything runs inside ``jit``/``vmap``: no Python control flow on
traced values, and the loops are bounded.
"""

from typing import NamedTuple

import jax
import jax.numpy as jnp


class Bracket(NamedTuple):
    lo: jax.Array
    hi: jax.Array
    f_lo: jax.Array
    f_hi: jax.Array
    found: jax.Array  # a sign change − → + exists on the grid
    starts_positive: jax.Array  # f > 0 already at the first grid point


def first_crossing(grid, values) -> Bracket:
    """The first grid interval where ``values`` goes from ≤ 0 to > 0."""
    positive = values > 0
    k = jnp.argmax(positive)  # first positive index (0 if none)
    found = jnp.any(positive) & (k > 0)
    lo_i = jnp.maximum(k - 1, 0)
    return Bracket(grid[lo_i], grid[k], values[lo_i], values[k], found, positive[0])


class Refined(NamedTuple):
    root: jax.Array
    converged: jax.Array
    iterations: jax.Array


def illinois(f, bracket: Bracket, *, rtol: float = 1e-13, max_iter: int = 80) -> Refined:
    """Refine a sign-changing bracket of ``f`` by the Illinois (modified regula falsi) rule.

    Superlinear and always bracketing; stops when the bracket is narrower than
    ``rtol·|hi|`` or ``f`` vanishes. ``f`` must be jit-traceable, scalar to scalar.
    """

    def cond(state):
        a, b, fa, fb, side, it = state
        return (jnp.abs(b - a) > rtol * jnp.abs(b)) & (fb != 0) & (fa != 0) & (it < max_iter)

    def body(state):
        a, b, fa, fb, side, it = state
        c = (a * fb - b * fa) / (fb - fa)
        # an infinite end value (e.g. a margin of −inf: no oscillatory root) makes the
        # secant step NaN: bisect instead (a NaN speed would reach LAPACK, which can hang)
        c = jnp.where(jnp.isfinite(c), c, 0.5 * (a + b))
        c = jnp.clip(c, jnp.minimum(a, b), jnp.maximum(a, b))
        fc = f(c)
        same_as_b = jnp.sign(fc) == jnp.sign(fb)
        # c replaces b; if it lies on b's side, a stays and its value is halved when the
        # same side was kept twice in a row (the Illinois modification).
        new_a = jnp.where(same_as_b, a, b)
        new_fa = jnp.where(same_as_b, jnp.where(side == 1, fa / 2, fa), fb)
        new_side = jnp.where(same_as_b, 1, -1)
        return new_a, c, new_fa, fc, new_side, it + 1

    init = (bracket.lo, bracket.hi, bracket.f_lo, bracket.f_hi, jnp.array(0), jnp.array(0))
    a, b, fa, fb, _, it = jax.lax.while_loop(cond, body, init)
    root = jnp.where(fa == 0, a, b)
    converged = (jnp.abs(b - a) <= rtol * jnp.abs(b)) | (fb == 0) | (fa == 0)
    return Refined(root, converged, it)


def search_status(starts_positive, found, converged):
    """The :class:`aerojax.flutter.Status` code of a first-root search: 2 already past
    the boundary at the first speed, 1 no crossing, 0 refined to tolerance, 3 bracketed
    but not refined."""
    return jnp.where(starts_positive, 2,
                     jnp.where(~found, 1, jnp.where(converged, 0, 3))).astype(jnp.int32)


def first_root(f, grid, *, rtol):
    """First sign change (≤ 0 → > 0) of the scalar ``f`` on ``grid``, refined by
    :func:`illinois` → ``(root, status)`` (:func:`search_status`)."""
    bracket = first_crossing(grid, jax.vmap(f)(grid))
    refined = illinois(f, bracket, rtol=rtol)
    return refined.root, search_status(bracket.starts_positive, bracket.found,
                                       refined.converged)
