"""The number of unstable roots of the frequency-domain flutter determinant at one speed,
by the argument principle (docs/theory.md §6.9): the Routh count of transcendental
aerodynamics (Theodorsen's C(k)).

With H(p) = det Z(U, p) = det(p²M + pC(𝒞) + K(𝒞)), 𝒞 = 𝒞(k), k = −ipb/U per strip part,
the count is the winding number of

    g(p) = det(E(p) Z(p)) / det(E_∞ M),   E(p) = diag(1 / (M_jj (p + a_j)²)),

a_j = (K_s,jj/M_jj)^½ the uncoupled still-air frequencies, as p runs up the imaginary axis:
g is analytic in Re p > 0 (C continued as K₁/(K₀ + K₁) has its cut on Re p ≤ 0), has no
poles there, g(0) = det K(U)·… is real and g → 1 as |p| → ∞ (M holds the noncirculatory
apparent mass, so p²M dominates), hence

    N = −(arg g(i∞) − arg g(0)) / π

counted on ω ≥ 0 only (g(−iω) is the conjugate of g(iω): 𝒞(−k) = conj 𝒞(k)). The phase is
sampled on a logarithmic grid (seeded, where the caller knows them, around the frequencies
near which roots are expected) and every interval whose phase increment exceeds
:data:`MAX_TURN`, or that may hide a pair of roots (:data:`NEWTON_REACH`), is split
(:data:`SPLIT` parts, :data:`PER_PASS` intervals a pass, most urgent first, at most
:data:`PASSES` passes), so a root near the axis, which turns the phase by ≈ ±π within a
width of its distance to the axis, is always resolved; the positive real axis, where the
divergence-type roots lie, is sampled in the same loop. Where the budget runs out, a root
sits on the axis or the far end has not yet converged, the count says it is uncertain —
never a silently wrong integer.

For a :class:`~aerojax.static.loaded.LoadedWing` the contour is the ray
p = (ν + i)ω, ν = :data:`~aerojax.static.loaded.NEUTRAL`: undamped modes that no load
couples sit on the axis and count as neutral, as in the eigenvalue searches (𝒞 there
from its first-order expansion in the tiny imaginary part of k).

The certificate of every Theodorsen flutter answer (:func:`count_certificate`) and the
search driven by the count (:func:`count_search`) are built on it (docs/theory.md §6.6,
§6.9).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Bool, Float, Int

from aerojax.aero.models import as_aero
from aerojax.core.dense import det as dense_det
from aerojax.core.dense import eigvals as dense_eigvals
from aerojax.core.dense import spd_inverse
from aerojax.core.status import Status
from aerojax.static.loaded import frequency_system

#: Base grid: points per decade of ω, and the span below the lowest and above the highest
#: frequency scale (uncoupled frequencies a_j and U/b) in decades; BASE_POINTS in all
#: (11.9 decades at most), evaluated with the real axis's in the loop's first passes.
PER_DECADE = 8
LOW_DECADES = 3.0
HIGH_DECADES = 3.0
BASE_POINTS = 96
#: Relative offsets of the points added to the base grid on both sides of each expected
#: root frequency (:func:`root_count`'s ``centers``: the natural frequencies, the flutter
#: frequency): a root ~1e-4|p| from the axis otherwise takes ~8 passes of splits to
#: resolve (measured, Goland certificate: 10 passes after the base → 1).
SEED_OFFSETS = 10.0 ** -np.arange(2.0, 8.0)  # numpy: importing starts no JAX backend
#: The real axis starts from every REAL_BASE_STRIDE-th point of the base grid: g is real
#: there, its sign changes are its roots, and a pair that may hide in a wide interval
#: makes it split (the Newton reach), so it needs no fine start.
REAL_BASE_STRIDE = 3
#: An interval is split while its phase increment exceeds this [rad] (a root nearer the
#: axis than the interval is wide turns it by ≈ π).
MAX_TURN = 0.25 * jnp.pi
#: An interval is split too where NEWTON_REACH × its width exceeds the sum of the Newton
#: distances |g/g'| at its ends: a pair of roots, whose turns may cancel, may lie inside.
NEWTON_REACH = 0.8
#: Refinement budget: passes, intervals split per pass (most urgent first), parts each.
#: A pass evaluates PER_PASS·(SPLIT − 1) = 18 points: a speed's refinement splits 1–7
#: intervals a pass (measured on the Goland wing), so larger passes were mostly padding
#: (the Goland certificate's three counts at LLVM level 1: 11 ms with 6 intervals a pass,
#: 15 ms with 8, 29 ms with 16; 32 a pass evaluated 4× the points and took as many passes).
PASSES = 54
#: Passes on the ray of a loaded wing, where an undamped mode that no load couples lies
#: ν|p| from the contour: splits by 4 down to ~1e-10 of |p| take about 16 more.
LOADED_PASSES = 80
PER_PASS = 6
SPLIT = 4
#: New samples a row may take beyond its base (the Pazy wing's contour at its lowest
#: searched speed takes 321): the arrays every pass scans and merges are this long, not
#: as long as every pass could fill (measured, same process: the Goland certificate
#: 13.2 → 9.8 ms with 540 instead of 972); a row that would overflow is left uncertain.
REFINED_POINTS = 540
#: Intervals narrower than this (relative) are not split: a turn left there is a root on
#: the contour, and the count is uncertain.
MIN_WIDTH = 1e-13
#: At the last sample |g − 1| must be below this (no winding left beyond it).
FAR_TOLERANCE = 0.5


class RootCount(eqx.Module):
    """Unstable roots at one speed (docs/theory.md §6.9).

    Attributes:
        count: roots of det Z(U, p) in Re p > 0 (Re p > ν|p| for a loaded wing), int32.
        real: those on the positive real axis (divergence type; sign changes of det Z(U, σ)
            on the base grid of σ > 0), int32. ``count − real`` are the oscillatory ones
            (complex pairs: flutter).
        certain: False where the count cannot be trusted (refinement budget exhausted, a
            root on the contour, the far end unresolved, non-finite values).
        frequency: ω [rad/s] where the phase falls fastest — near the unstable root
            closest to the axis (a seed for the matched point); NaN if the phase never falls.
    """

    count: Int[Array, ...]
    real: Int[Array, ...]
    certain: Bool[Array, ...]
    frequency: Float[Array, ...]


def _scales(system, split):
    """(a_j, lowest and highest frequency scale) [rad/s]."""
    mass = split.mass
    a = jnp.sqrt(jnp.diagonal(system.still_air_stiffness) / jnp.diagonal(mass))
    aero_rate = jnp.maximum(split.speed, 0.0) / jnp.min(split.semichords)
    return a, jnp.min(a), jnp.maximum(jnp.max(a), aero_rate)


def _evaluator(system, split, aero, a):
    """``evaluate(x, real) -> (g, dg/dx)`` for vectors of abscissae x ≥ 0: on the contour
    (x = ω) where ``real`` is False, on the positive real axis (x = σ) where it is True;
    one determinant for both (``inf`` slots give g = 1, slope 0)."""
    nu = system.neutral_band
    mass = split.mass
    norm = dense_det(mass / jnp.diagonal(mass)[:, None])

    def factor(x, real):  # 𝒞 at k = x (contour) or s = x (real axis)
        if nu == 0.0:
            return aero.deficiency_on(x, real)
        c, dc = jax.jvp(aero.lift_deficiency, (x,), (jnp.ones_like(x),))
        # 𝒞(k(1 − iν)) to first order in ν on the ray
        return jnp.where(real, aero.laplace_deficiency(x) + 0j, c - 1j * nu * x * dc)

    def g(x, real):
        p = jnp.where(real, x + 0j, (nu + 1j) * x)
        reduced = split.reduced_frequencies(x)  # k, or s = σb/U on the real axis
        m, c, k = split.with_factor(factor(reduced, real))
        rows = 1.0 / (jnp.diagonal(mass) * (p + a) ** 2)
        return dense_det(rows[:, None] * (p**2 * m + p * c + k)) / norm

    def one(x, real):
        finite = jnp.isfinite(x)
        value, slope = jax.jvp(lambda y: g(y, real), (jnp.where(finite, x, 1.0),),
                               (jnp.ones(()),))
        return jnp.where(finite, value, 1.0 + 0j), jnp.where(finite, slope, 0j)

    return jax.vmap(one)


def _turns(x, g):
    """Phase increments [rad] of consecutive samples (0 past the last finite one)."""
    d = jnp.angle(g[1:] / g[:-1])
    return jnp.where(jnp.isfinite(x[1:]), d, 0.0)


def _base_grid(lo, hi):
    """0, then BASE_POINTS − 1 geometric points, :data:`PER_DECADE` a decade, from
    10^−LOW·lo to 10^HIGH·hi (fewer decades where they span less; more are cut, and the
    far-end check then fails)."""
    n = BASE_POINTS - 1
    start = lo * 10.0 ** (-LOW_DECADES)
    span = jnp.minimum(jnp.log(hi * 10.0 ** HIGH_DECADES / start),
                       (n - 1) / PER_DECADE * jnp.log(10.0))
    t = jnp.linspace(0.0, 1.0, n)
    return jnp.concatenate([jnp.zeros(1), start * jnp.exp(span * t)])


def _seeds(centers):
    """Points around each of ``centers`` at the relative offsets :data:`SEED_OFFSETS`
    (non-finite or non-positive centers give ``inf``: none)."""
    c = jnp.where(jnp.isfinite(centers) & (centers > 0), centers, jnp.inf)[:, None]
    return jnp.concatenate([c * (1 - SEED_OFFSETS), c * (1 + SEED_OFFSETS)], axis=1).ravel()


def _split_points(lo, hi):
    """``SPLIT − 1`` interior points of [lo, hi]: geometric, arithmetic from lo = 0."""
    s = jnp.arange(1, SPLIT) / SPLIT
    geometric = lo * (hi / jnp.where(lo > 0, lo, 1.0)) ** s
    return jnp.where(lo > 0, geometric, hi * s)


def _urgency(x, g, slope, turn_limit):
    """Per interval: how far it is from resolved (> 1: split it) — the larger of its
    phase turn over ``turn_limit`` and its width over NEWTON_REACH⁻¹ × the sum of the
    Newton distances |g/g'| at its ends. One root inside (or near) an interval leaves that
    sum ≳ its width; a pair, whose turns may cancel, about half of it (docs/theory.md
    §6.9). 0 past the last sample and below :data:`MIN_WIDTH`."""
    newton = jnp.abs(g) / jnp.maximum(jnp.abs(slope), 1e-300)
    width = x[1:] - x[:-1]
    reach = NEWTON_REACH * width / (newton[1:] + newton[:-1])
    turn = jnp.abs(_turns(x, g)) / turn_limit
    score = jnp.maximum(turn, reach)
    valid = jnp.isfinite(x[1:]) & (width > MIN_WIDTH * x[1:])
    return jnp.where(valid & jnp.isfinite(score), score, jnp.where(valid, jnp.inf, 0.0))


def _most_urgent(urgency):
    """``(urgency, index)`` of the :data:`PER_PASS` largest entries, by repeated argmax
    (``lax.top_k`` sorts the whole array on the CPU: measured, half the count's time)."""
    tops, picks = [], []
    for _ in range(PER_PASS):
        i = jnp.argmax(urgency)
        tops.append(urgency[i])
        picks.append(i)
        urgency = urgency.at[i].set(-jnp.inf)
    return jnp.stack(tops), jnp.stack(picks)


def _merged(x, g, slope, new_x, new_g, new_slope):
    """The sorted samples ``(x, g, slope)`` (``inf`` slots last) with the new samples
    merged in (``inf`` ones left out): the few new ones sorted, every sample placed by a
    binary search in the other array (measured: a sort of the whole array each pass was a
    third of the count's time)."""
    capacity = x.shape[0]
    order = jnp.argsort(new_x)
    new_x, new_g, new_slope = new_x[order], new_g[order], new_slope[order]
    at_new = jnp.arange(new_x.shape[0]) + jnp.searchsorted(x, new_x, side="right")
    at_old = jnp.arange(capacity) + jnp.searchsorted(new_x, x, side="left")
    at_new = jnp.where(jnp.isfinite(new_x), at_new, capacity)  # out of range: dropped
    at_old = jnp.where(jnp.isfinite(x), at_old, capacity)

    def place(old, fresh, empty):
        out = jnp.full_like(old, empty)
        return out.at[at_old].set(old, mode="drop").at[at_new].set(fresh, mode="drop")

    return place(x, new_x, jnp.inf), place(g, new_g, 1.0 + 0j), place(slope, new_slope, 0j)


#: Turn limits of the two sequences of :func:`_refined`: the contour's, and none on the
#: real axis (there g is real: a sign change is a root, no reason to split).
_TURN_LIMITS = (MAX_TURN, jnp.inf)


def _refined(evaluate, base, real_base, passes=PASSES):
    """``(x, g, resolved)``, each with a row for the contour and one for the real axis:
    ``evaluate`` at ``base`` (the contour's, sorted; ``inf`` entries are none) and at
    ``real_base``, then every interval with :func:`_urgency` above 1 split into
    :data:`SPLIT` (:data:`PER_PASS` a pass over both rows, most urgent first, at most
    ``passes``); ``resolved`` where none is left (none below :data:`MIN_WIDTH` either, and
    no row past its :data:`REFINED_POINTS` new samples). The bases are evaluated at once
    before the loop (measured, Goland certificate: 8.7 → 4.6 ms against evaluating them
    PER_PASS·(SPLIT − 1) points a pass in the loop, for a second trace of ``evaluate``)."""
    n_contour, n_real = base.shape[0], real_base.shape[0]
    capacity = n_contour + REFINED_POINTS
    limits = jnp.asarray(_TURN_LIMITS)
    urgency_of = jax.vmap(_urgency)
    rows = jnp.arange(2)[:, None]
    g0, slope0 = evaluate(jnp.concatenate([base, real_base]),
                          jnp.arange(n_contour + n_real) >= n_contour)

    def padded(values, empty):  # the contour's then the real axis's samples, as rows
        return jnp.stack([
            jnp.concatenate([values[:n_contour], jnp.full(capacity - n_contour, empty)]),
            jnp.concatenate([values[n_contour:], jnp.full(capacity - n_real, empty)])])

    def cond(carry):
        *_, urgency, full, it = carry
        return (it < passes) & jnp.any(urgency > 1) & ~full

    def body(carry):
        x, g, slope, urgency, full, it = carry
        top, idx = _most_urgent(urgency.reshape(-1))
        row, j = idx // (capacity - 1), idx % (capacity - 1)
        new = jax.vmap(_split_points)(x[row, j], x[row, j + 1])  # (PER_PASS, SPLIT−1)
        new = jnp.where((top > 1)[:, None], new, jnp.inf).reshape(-1)
        row = jnp.repeat(row, SPLIT - 1)
        g_new, s_new = evaluate(new, row == 1)
        mine = (row[None, :] == rows) & jnp.isfinite(new)  # (2, batch): each point's row
        full = full | jnp.any(jnp.sum(jnp.isfinite(x), axis=1) + jnp.sum(mine, axis=1)
                              > capacity)  # the merge would drop samples: stop, unresolved
        x, g, slope = jax.vmap(_merged, in_axes=(0, 0, 0, 0, None, None))(
            x, g, slope, jnp.where(mine, new, jnp.inf), g_new, s_new)
        return x, g, slope, urgency_of(x, g, slope, limits), full, it + 1

    x0 = padded(jnp.concatenate([base, real_base]), jnp.inf)
    g0, slope0 = padded(g0, 1.0 + 0j), padded(slope0, 0j)
    start = (x0, g0, slope0, urgency_of(x0, g0, slope0, limits), jnp.array(False),
             jnp.array(0))
    x, g, slope, urgency, full, _ = jax.lax.while_loop(cond, body, start)
    width = x[:, 1:] - x[:, :-1]
    turns = jax.vmap(_turns)(x, g)
    left = (urgency > 1) | (jnp.isfinite(x[:, 1:]) & (width <= MIN_WIDTH * x[:, 1:])
                            & (jnp.abs(turns) > jnp.minimum(limits, jnp.pi / 2)[:, None]))
    return x, g, ~jnp.any(left, axis=1) & ~full


def unstable_root_count(model, speed, modes, aero="theodorsen") -> RootCount:
    """Number of roots of det Z(U, p) in the right half-plane at ``speed`` [m/s], by the
    argument principle on the imaginary axis (docs/theory.md §6.9). ``model``: a
    prepared structural model or a :class:`~aerojax.static.loaded.LoadedWing`; ``aero``:
    any model with a lift-deficiency factor (𝒞 = 1 and R.T. Jones' 𝒞 give the eigenvalue
    counts of the quasi-steady and Wagner state spaces). Traceable and vmappable."""
    return root_count(frequency_system(model, modes), speed, as_aero(aero))


def root_count(system, speed, aero, centers=None) -> RootCount:
    """:func:`unstable_root_count` of an assembled system
    (:func:`~aerojax.static.loaded.frequency_system`) and an aerodynamic model object.
    ``centers``: frequencies [rad/s] near which roots are expected; the base grid gets
    points around each (:data:`SEED_OFFSETS`), which saves the passes that would split
    down to a root near the axis. They change what is sampled first, never the rule that
    decides when the phase is resolved."""
    split = system.at(speed)
    a, lo, hi = _scales(system, split)
    passes = PASSES if system.neutral_band == 0.0 else LOADED_PASSES
    base = _base_grid(lo, hi)
    contour = base if centers is None else jnp.sort(jnp.concatenate([base, _seeds(centers)]))
    x, gs, resolved = _refined(_evaluator(system, split, aero, a), contour,
                               base[::REAL_BASE_STRIDE], passes)
    (omega, sigma), (g, g_sigma) = x, gs
    # The real axis: sign changes of g(σ) (real), refined where a pair of roots may hide
    # between two samples (a sign change itself is no reason to split).
    finite = jnp.isfinite(sigma[1:])
    real = jnp.sum(finite & (jnp.sign(g_sigma[1:].real) != jnp.sign(g_sigma[:-1].real)))
    d = _turns(omega, g)
    last = jnp.sum(jnp.isfinite(omega)) - 1
    g_far = g[last]
    total = jnp.sum(d) + jnp.angle(1.0 / g_far)
    count = -total / jnp.pi
    rounded = jnp.round(count)
    rate = d / jnp.where(jnp.isfinite(omega[1:]) & (omega[:-1] > 0),
                         jnp.log(omega[1:] / jnp.where(omega[:-1] > 0, omega[:-1], 1.0)),
                         jnp.inf)
    steepest = jnp.argmin(rate)
    frequency = jnp.where(rate[steepest] < 0,
                          jnp.sqrt(omega[steepest] * omega[steepest + 1]), jnp.nan)
    g_real_far = g_sigma[jnp.sum(jnp.isfinite(sigma)) - 1].real
    certain = (jnp.all(resolved) & jnp.all(jnp.isfinite(g))
               & jnp.all(jnp.isfinite(g_sigma))
               & (jnp.abs(g_far - 1.0) < FAR_TOLERANCE) & (jnp.abs(count - rounded) < 0.1)
               & (jnp.abs(g[0].imag) <= 1e-8 * jnp.abs(g[0].real)) & (rounded >= 0)
               & (g_real_far > 0) & (real <= rounded) & ((rounded - real) % 2 == 0))
    return RootCount(rounded.astype(jnp.int32), real.astype(jnp.int32), certain, frequency)


def _counts(system, speeds, aero, centers=None) -> RootCount:
    """:func:`root_count` at each of ``speeds`` (vmapped)."""
    return jax.vmap(lambda u: root_count(system, u, aero, centers))(speeds)


def natural_frequencies(system) -> Float[Array, " n"]:
    """The undamped natural frequencies [rad/s] of ``system``'s mass (apparent mass
    included) on its still-air stiffness: where the roots lie at low speed. One LAPACK
    call per matrix under ``vmap`` (:func:`aerojax.core.dense.eigvals`: the certificate
    runs inside users' vmapped sweeps)."""
    omega2 = dense_eigvals(spd_inverse(system.mass) @ system.still_air_stiffness).real
    return jnp.sqrt(jnp.abs(omega2))


#: The certificate counts at U_F(1 ∓ CERTIFY_DELTA).
CERTIFY_DELTA = 1e-4


def count_certificate(system, aero, u_low, u_f, omega_f=None) -> Bool[Array, ""]:
    """Whether the count certifies ``u_f`` as the first flutter speed above ``u_low``
    (docs/theory.md §6.9): certain counts of 0 unstable oscillatory roots (``count −
    real``: a divergence is not flutter) at ``u_low`` (the lowest searched speed) and at
    U_F(1 − δ), and at least 2 at U_F(1 + δ) (a complex pair crossed),
    δ = :data:`CERTIFY_DELTA`. Each count's contour is seeded (:func:`root_count`) at the
    natural frequencies and, where given, the flutter frequency ``omega_f`` [rad/s]."""
    speeds = jnp.stack([u_low, u_f * (1 - CERTIFY_DELTA), u_f * (1 + CERTIFY_DELTA)])
    centers = natural_frequencies(system)
    if omega_f is not None:
        centers = jnp.append(centers, omega_f)
    counts = _counts(system, speeds, aero, centers)
    n = counts.count - counts.real
    return (jnp.all(counts.certain) & (n[0] == 0) & (n[1] == 0) & (n[2] >= 2)
            & (u_low < u_f * (1 - CERTIFY_DELTA)))


#: Speeds counted at once by :func:`count_search`, and the levels of its refinement of
#: the interval where the count rises (each divides it by CHUNK).
CHUNK = 8
LEVELS = 3


def count_search(system, aero, grid):
    """``(U, status, λ)``: the first speed of ``grid`` where the count of unstable
    oscillatory roots (``count − real``) rises above 0, found :data:`CHUNK` speeds at a
    time up the grid (nothing above the rise is counted); then that grid interval divided
    :data:`LEVELS` times into CHUNK parts, each time keeping the first part where the count
    rises (an uncertain count there counts as risen: a root on the axis); and λ = iω at
    the end (ω where the phase falls fastest: the root that crossed) — the start of Newton
    on the matched point. ``NOT_CONVERGED`` where a count up to the rise is uncertain;
    ``UNSTABLE_AT_START`` where the count is positive at ``grid[0]``; else ``NOT_FOUND``
    where it stays 0. One lax loop, so the count is compiled once (traceable)."""
    n = grid.shape[0]
    chunks = -(-n // CHUNK)
    padded = jnp.concatenate([grid, jnp.full(chunks * CHUNK - n, grid[-1])])

    def cond(carry):
        chunk, level, *_ = carry
        return (chunk < chunks) & (level <= LEVELS)

    def body(carry):
        chunk, level, lo, hi, status, omega = carry
        scanning = level == 0
        speeds = jnp.where(scanning, jax.lax.dynamic_slice(padded, (chunk * CHUNK,), (CHUNK,)),
                           lo + (hi - lo) * jnp.arange(1, CHUNK + 1) / CHUNK)
        counts = _counts(system, speeds, aero)
        positive = counts.count > counts.real
        rises = positive | (~counts.certain & ~scanning)
        i = jnp.argmax(rises)
        risen = jnp.any(rises)
        doubtful = jnp.any(~counts.certain & (jnp.arange(CHUNK) <= jnp.where(risen, i, CHUNK)))
        at_start = scanning & (chunk == 0) & positive[0]
        before = jnp.where(i > 0, speeds[jnp.maximum(i - 1, 0)],
                           jnp.where(scanning, padded[jnp.maximum(chunk * CHUNK - 1, 0)], lo))
        status = jnp.where(scanning & doubtful, Status.NOT_CONVERGED,
                           jnp.where(at_start, Status.UNSTABLE_AT_START,
                                     jnp.where(scanning & risen, Status.FOUND, status)))
        stop = scanning & (doubtful | at_start)
        next_level = jnp.where(stop, LEVELS + 1, jnp.where(risen | ~scanning, level + 1, 0))
        lo, hi = jnp.where(risen, before, lo), jnp.where(risen, speeds[i], hi)
        omega = jnp.where(risen, counts.frequency[i], omega)
        chunk = jnp.where(scanning & ~risen, chunk + 1, chunk)
        return chunk, next_level, lo, hi, status.astype(jnp.int32), omega

    start = (jnp.array(0), jnp.array(0), grid[0], grid[-1],
             jnp.asarray(Status.NOT_FOUND, jnp.int32), jnp.asarray(jnp.nan))
    _, _, _, hi, status, omega = jax.lax.while_loop(cond, body, start)
    status = jnp.where((status == Status.FOUND) & ~jnp.isfinite(omega), Status.NOT_CONVERGED,
                       status)
    return hi, status.astype(jnp.int32), 1j * jnp.where(jnp.isfinite(omega), omega, 1.0)
