"""Jit-compiled scalar root search: first sign change on a grid, then Illinois refinement.

Used for the flutter condition ``max Re λ(U) = 0`` and the divergence condition
``det K(U) = 0``. Everything runs inside ``jit``/``vmap``: no Python control flow on
traced values, and the loops are bounded.
"""

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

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
#: Speeds evaluated at a time by :func:`chunked_first_root`.
GRID_CHUNK = 8
#: Where :func:`chunked_first_root` places its refinement samples, in multiples of the
#: estimate's expected error on either side of it (beside the estimate and the midpoint).
REFINE_OFFSETS = np.array([1.0, 1e-2, 1e-4])
#: Refinement rounds of :func:`chunked_first_root` at most (each at least halves the bracket).
MAX_REFINE = 60


def local_peaks(values):
    """Interior local maxima of ``values`` along the first axis that lie below zero: their
    values (−inf elsewhere), maximized over any further axes (e.g. one column per
    eigenvalue branch)."""
    inner = values[1:-1]
    peak = (inner > values[:-2]) & (inner >= values[2:]) & (inner <= 0)
    score = jnp.where(peak, inner, -jnp.inf)
    return score.reshape(score.shape[0], -1).max(axis=1)


class _Chunked(NamedTuple):
    phase: jax.Array  # _GRID, _HUMPS, _REFINE or _DONE
    i: jax.Array  # chunks evaluated in this phase
    values: jax.Array  # (grid chunks, chunk): the margin on the grid (−inf: not evaluated)
    branches: jax.Array  # (grid chunks, chunk, branches)
    hump_speeds: jax.Array  # (humps, HUMP_SAMPLES + 1): the resampling, ends included
    hump_ends: jax.Array  # (humps, 2): the margin at its ends (grid speeds, known)
    sub_values: jax.Array  # the margin at the resamplings' inner speeds, chunk-padded
    hump_chunks: jax.Array  # chunks of inner speeds to evaluate (candidate humps first)
    candidates: jax.Array  # (humps,)
    bracket: Bracket
    guess: jax.Array  # the refinement's next estimate of the root
    spread: jax.Array  # and its expected error


_GRID, _HUMPS, _REFINE, _DONE = range(4)


def chunked_first_root(evaluate, grid, *, rtol, humps: int, chunk: int = GRID_CHUNK):
    """:func:`first_root` of an expensive margin with one evaluation site in the program
    (docs/theory.md §6.5): ``evaluate(speeds) -> (values, branches)`` on ``chunk`` speeds at
    a time (``branches``: one column per branch, −inf where none, whose peaks below zero are
    resampled) inside one ``lax.while_loop`` that runs, phase after phase, the grid up to
    its first chunk with a positive value; the resampling of the ``humps`` highest peaks
    before the first crossing (:data:`HUMP_SAMPLES` sub-intervals each; none where no peak
    exists); and the refinement, each round sampling the bracket at an estimate of the root,
    ± :data:`REFINE_OFFSETS` times its expected error from it and the midpoint
    (:func:`_refine_points`), keeping the first sign change, until the bracket is narrower
    than ``rtol·U`` or ``f`` vanishes at its low end. Returns ``(root, status)`` as
    :func:`first_root` (the root the estimate inside the last bracket)."""
    evaluate = jax.jit(evaluate)  # traced once: for its output shapes and in the loop
    n = grid.shape[0]
    n_chunks = -(-n // chunk)
    padded = jnp.concatenate([grid, jnp.broadcast_to(grid[-1:], (n_chunks * chunk - n,))])
    values0, branches0 = jax.eval_shape(evaluate, padded[:chunk])
    per_hump = HUMP_SAMPLES - 1  # the inner speeds of a resampling: its ends are grid speeds
    n_subs = max(-(-humps * per_hump // chunk), 1) * chunk
    nothing = -jnp.inf * jnp.ones((), values0.dtype)
    init = _Chunked(
        jnp.array(_GRID), jnp.array(0),
        jnp.full((n_chunks, chunk), nothing),
        jnp.full((n_chunks, *branches0.shape), -jnp.inf, branches0.dtype),
        jnp.zeros((humps, HUMP_SAMPLES + 1), grid.dtype), jnp.zeros((humps, 2), values0.dtype),
        jnp.full(n_subs, nothing), jnp.array(0), jnp.zeros(humps, bool),
        Bracket(grid[0], grid[0], nothing, nothing, jnp.array(False), jnp.array(False)),
        grid[0], grid[0])

    def refine_or_done(bracket):
        done = (~bracket.found | bracket.starts_positive | _narrow(bracket, rtol))
        return jnp.where(done, _DONE, _REFINE)

    def start_refining(state, bracket):  # the secant point, its error up to a tenth
        return state._replace(phase=refine_or_done(bracket), i=jnp.array(0), bracket=bracket,
                              guess=_secant(bracket), spread=0.1 * (bracket.hi - bracket.lo))

    def after_grid(state):
        values = state.values.reshape(-1)[:n]
        bracket = first_crossing(grid, values)
        first = jnp.where(bracket.found, jnp.searchsorted(grid, bracket.hi), n)
        peaks = local_peaks(state.branches.reshape(-1, *branches0.shape[1:])[:n])
        score = jnp.where(jnp.arange(1, n - 1) < first, peaks, -jnp.inf)
        picks = jnp.argsort(-score)[:humps]  # the highest peaks first
        candidates = jnp.isfinite(score[picks]) & ~bracket.starts_positive
        hump_speeds = jax.vmap(
            lambda j: jnp.linspace(grid[j], grid[j + 2], HUMP_SAMPLES + 1))(picks)
        hump_chunks = -(-jnp.sum(candidates) * per_hump // chunk)
        state = start_refining(state, bracket)._replace(
            hump_speeds=hump_speeds, hump_ends=jnp.stack([values[picks], values[picks + 2]], -1),
            hump_chunks=hump_chunks, candidates=candidates)
        return state._replace(phase=jnp.where(hump_chunks > 0, _HUMPS, state.phase))

    def after_humps(state):
        bracket = state.bracket
        at_subs = jnp.concatenate([state.hump_ends[:, :1],
                                   state.sub_values[:humps * per_hump].reshape(humps, per_hump),
                                   state.hump_ends[:, 1:]], axis=1)
        for h in range(humps):
            inner = first_crossing(state.hump_speeds[h], at_subs[h])
            use = (state.candidates[h] & inner.found & ~inner.starts_positive
                   & (~bracket.found | (inner.lo < bracket.lo)))
            bracket = Bracket(*(jnp.where(use, a, b) for a, b in zip(inner[:4], bracket[:4])),
                              bracket.found | use, bracket.starts_positive)
        return start_refining(state, bracket)

    # each phase: the speeds it asks for, and what it does with the margin there
    def grid_speeds_of(state):
        return jax.lax.dynamic_slice_in_dim(padded, state.i * chunk, chunk)

    def hump_speeds_of(state):
        inner = jnp.concatenate([state.hump_speeds[:, 1:-1].reshape(-1),
                                 jnp.broadcast_to(grid[-1:], (n_subs - humps * per_hump,))])
        return jax.lax.dynamic_slice_in_dim(inner, state.i * chunk, chunk)

    def refine_speeds_of(state):
        return _refine_points(state.bracket, state.guess, state.spread, chunk)

    def on_grid(state, speeds, values, branches):
        state = state._replace(i=state.i + 1, values=state.values.at[state.i].set(values),
                               branches=state.branches.at[state.i].set(branches))
        return jax.lax.cond(jnp.any(values > 0) | (state.i == n_chunks), after_grid,
                            lambda s: s, state)

    def on_humps(state, speeds, values, branches):
        sub_values = jax.lax.dynamic_update_slice_in_dim(state.sub_values, values,
                                                         state.i * chunk, 0)
        state = state._replace(i=state.i + 1, sub_values=sub_values)
        return jax.lax.cond(state.i == state.hump_chunks, after_humps, lambda s: s, state)

    def on_bracket(state, speeds, values, branches):
        # the first sign change among the bracket's ends and the samples; the next estimate
        # by inverse quadratic interpolation on it and its nearer neighbour
        b = state.bracket
        order = jnp.argsort(speeds)
        points = jnp.concatenate([b.lo[None], speeds[order], b.hi[None]])
        at_points = jnp.concatenate([b.f_lo[None], values[order], b.f_hi[None]])
        inner = first_crossing(points, at_points)
        refined = Bracket(*inner[:4], b.found, b.starts_positive)
        k = jnp.argmax(at_points > 0)
        left, right = points[jnp.maximum(k - 2, 0)], points[jnp.minimum(k + 1, chunk + 1)]
        third = jnp.where(jnp.abs(refined.lo - left) < jnp.abs(right - refined.hi), k - 2, k + 1)
        third = jnp.clip(third, 0, chunk + 1)
        guess, spread = _estimate(refined, points[third], at_points[third], rtol)
        phase = jnp.where(state.i + 1 >= MAX_REFINE, _DONE, refine_or_done(refined))
        return state._replace(i=state.i + 1, bracket=refined, guess=guess, spread=spread,
                              phase=phase)

    def body(state):  # one evaluation per pass; under vmap every branch runs, selected
        speeds = jax.lax.switch(state.phase, [grid_speeds_of, hump_speeds_of,
                                              refine_speeds_of], state)
        values, branches = evaluate(speeds)
        return jax.lax.switch(state.phase, [on_grid, on_humps, on_bracket],
                              state, speeds, values, branches)

    final = jax.lax.while_loop(lambda s: s.phase != _DONE, body, init)
    b = final.bracket
    # inside a refined bracket, the interpolated estimate of its last round (the unstable
    # end could be a whole bracket width, up to rtol·U, from the root)
    refined = b.found & ~b.starts_positive & (final.i > 0) & jnp.isfinite(final.guess)
    root = jnp.where(b.f_lo == 0, b.lo,
                     jnp.where(refined, jnp.clip(final.guess, b.lo, b.hi), b.hi))
    return root, search_status(b.starts_positive, b.found, _narrow(b, rtol))


def _narrow(bracket, rtol):
    """A refined bracket: narrower than ``rtol·|hi|``, or the margin vanishes at its low
    end (its high end is positive)."""
    return (jnp.abs(bracket.hi - bracket.lo) <= rtol * jnp.abs(bracket.hi)) | (bracket.f_lo == 0)


def _secant(bracket):
    """The secant (regula falsi) point of ``bracket``, its midpoint where that is not
    finite (e.g. an end value of −inf: no oscillatory eigenvalue)."""
    lo, hi, f_lo, f_hi = bracket[:4]
    c = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
    return jnp.where(jnp.isfinite(c), c, 0.5 * (lo + hi))


def _estimate(bracket, x, f, rtol):
    """``(guess, spread)``: the root by inverse quadratic interpolation through the
    bracket's ends and ``(x, f)``, and its expected error: twice its distance from the
    secant point, at least a quarter of the tolerance, at most a tenth of the bracket;
    where the interpolation falls outside the bracket, the secant point and a tenth."""
    secant, tenth = _secant(bracket), 0.1 * (bracket.hi - bracket.lo)
    guess = _inverse_quadratic(x, f, bracket)
    inside = jnp.isfinite(guess) & (guess > bracket.lo) & (guess < bracket.hi)
    spread = jnp.clip(2 * jnp.abs(guess - secant), 0.25 * rtol * jnp.abs(bracket.hi), tenth)
    return jnp.where(inside, guess, secant), jnp.where(inside, spread, tenth)


def _inverse_quadratic(x, f, bracket):
    """The root of the quadratic in ``f`` through the bracket's ends and ``(x, f)``."""
    xs, fs = (bracket.lo, bracket.hi, x), (bracket.f_lo, bracket.f_hi, f)
    total = 0.0
    for i in range(3):
        term = xs[i]
        for j in range(3):
            if j != i:
                term = term * fs[j] / (fs[i] - fs[j])
        total = total + term
    return total


def _refine_points(bracket, guess, spread, chunk):
    """``chunk`` speeds inside the bracket: the estimate ``guess``, ± ``spread`` ×
    :data:`REFINE_OFFSETS` from it, the midpoint, and the estimate again to fill the
    chunk."""
    lo, hi = bracket.lo, bracket.hi
    steps = jnp.concatenate([-REFINE_OFFSETS, REFINE_OFFSETS]) * spread
    points = jnp.concatenate([guess[None], guess + steps, (0.5 * (lo + hi))[None]])
    fill = jnp.broadcast_to(guess, (max(chunk - points.shape[0], 0),))
    return jnp.clip(jnp.concatenate([points, fill])[:chunk], lo, hi)


def first_root(f, grid, *, rtol):
    """First sign change (≤ 0 → > 0) of the scalar ``f`` on ``grid``, refined by
    :func:`illinois` → ``(root, status)`` (:func:`search_status`)."""
    bracket = first_crossing(grid, jax.vmap(f)(grid))
    refined = illinois(f, bracket, rtol=rtol)
    return refined.root, search_status(bracket.starts_positive, bracket.found,
                                       refined.converged)
