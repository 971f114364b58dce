"""Jit-compiled scalar root search: first sign change on a grid, then Illinois refinement.

Used for the flutter condition ``max Re λ(U) = 0`` and the divergence condition
``det K(U) = 0``. Everything runs inside ``jit``/``vmap``: no Python control flow on
traced values, and the loops are bounded.
"""

from typing import NamedTuple

import jax
import jax.numpy as jnp

from aerojax.core.status import Status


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


def search_status(starts_positive, found, converged=True):
    """The :class:`~aerojax.core.status.Status` of a first-root search: UNSTABLE_AT_START
    already past the boundary at the first speed, NOT_FOUND no crossing, FOUND refined to
    tolerance, NOT_CONVERGED bracketed but not refined."""
    return jnp.where(starts_positive, Status.UNSTABLE_AT_START,
                     jnp.where(~found, Status.NOT_FOUND,
                               jnp.where(converged, Status.FOUND, Status.NOT_CONVERGED))
                     ).astype(jnp.int32)


#: Speeds of the resampling around a local maximum of the margin.
HUMP_SAMPLES = 16


def local_peaks(values):
    """Interior local maxima of ``values`` along the first axis that lie below zero: their
    values (−inf elsewhere), maximized over any further axes (e.g. one column per
    eigenvalue branch)."""
    inner = values[1:-1]
    peak = (inner > values[:-2]) & (inner >= values[2:]) & (inner <= 0)
    score = jnp.where(peak, inner, -jnp.inf)
    return score.reshape(score.shape[0], -1).max(axis=1)


def _hump_bracket(f, grid, bracket, peaks, humps: int) -> Bracket:
    """An earlier bracket than ``bracket`` from resampling, on :data:`HUMP_SAMPLES`
    speeds, around the ``humps`` highest of ``peaks`` (:func:`local_peaks`, before the
    first crossing): a hump that rises above zero between grid speeds peaks there."""
    n = grid.shape[0]
    first = jnp.where(bracket.found, jnp.searchsorted(grid, bracket.hi), n)
    score = jnp.where(jnp.arange(1, n - 1) < first, peaks, -jnp.inf)
    picks, candidates = [], []
    for _ in range(humps):  # the highest peaks, in order
        j = jnp.argmax(score)
        picks.append(j)
        candidates.append(jnp.isfinite(score[j]))
        score = score.at[j].set(-jnp.inf)
    # every resampling in one evaluation of f: one copy of f in the program, not one per
    # hump; none at all where no peak lies below the first crossing (under vmap, a select)
    subs = jax.vmap(lambda j: jnp.linspace(grid[j], grid[j + 2], HUMP_SAMPLES + 1))(
        jnp.stack(picks))
    values = jax.lax.cond(jnp.any(jnp.stack(candidates)),
                          lambda s: jax.vmap(f)(s.reshape(-1)).reshape(s.shape),
                          lambda s: jnp.full(s.shape, -jnp.inf), subs)
    for sub, at_sub, candidate in zip(subs, values, candidates):
        inner = first_crossing(sub, at_sub)
        use = (candidate & inner.found & ~inner.starts_positive & ~bracket.starts_positive
               & (~bracket.found | (inner.lo < bracket.lo)))
        bracket = Bracket(*(jnp.where(use, a, b) for a, b in zip(inner[:4], bracket[:4])),
                          bracket.found | use, bracket.starts_positive)
    return bracket


#: Speeds evaluated at a time by :func:`until_positive`.
GRID_CHUNK = 8


def until_positive(evaluate, grid, chunk: int = GRID_CHUNK):
    """``evaluate(speeds) -> (values, *rest)`` (leading axis: the speeds) on ``grid``,
    :data:`GRID_CHUNK` speeds at a time, stopping after the first chunk where a value is
    positive: the first crossing and every peak before it (:func:`first_root`) need
    nothing beyond, so the searches pay only for the grid they use (docs/theory.md §6.2).
    Entries past the stop are −inf. Under ``vmap`` the loop runs until every member has
    stopped; each member's entries are its own."""
    n = grid.shape[0]
    n_chunks = -(-n // chunk)
    padded = jnp.concatenate([grid, jnp.broadcast_to(grid[-1:], (n_chunks * chunk - n,))])
    shapes = jax.eval_shape(evaluate, padded[:chunk])
    out = jax.tree_util.tree_map(
        lambda s: jnp.full((n_chunks, *s.shape), -jnp.inf, s.dtype), shapes)

    def body(state):
        i, _, out = state
        new = evaluate(jax.lax.dynamic_slice_in_dim(padded, i * chunk, chunk))
        out = jax.tree_util.tree_map(lambda o, v: o.at[i].set(v), out, new)
        return i + 1, jnp.any(new[0] > 0), out

    _, _, out = jax.lax.while_loop(lambda state: (state[0] < n_chunks) & ~state[1], body,
                                   (jnp.array(0), jnp.array(False), out))
    return jax.tree_util.tree_map(lambda o: o.reshape(-1, *o.shape[2:])[:n], out)


def first_root(f, grid, *, rtol, humps: int = 0, values=None, peaks=None):
    """First sign change (≤ 0 → > 0) of the scalar ``f`` on ``grid`` (with ``humps``,
    also between grid speeds around the highest ``peaks``, default the local maxima of
    ``f``: :func:`_hump_bracket`), refined by :func:`illinois` → ``(root, status)``
    (:func:`search_status`). ``values``: ``f`` on ``grid``, if known."""
    values = jax.vmap(f)(grid) if values is None else values
    bracket = first_crossing(grid, values)
    if humps:
        peaks = local_peaks(values) if peaks is None else peaks
        bracket = _hump_bracket(f, grid, bracket, peaks, humps)
    refined = illinois(f, bracket, rtol=rtol)
    return refined.root, search_status(bracket.starts_positive, bracket.found,
                                       refined.converged)
