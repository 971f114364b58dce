"""Independent reference flutter search in numpy/scipy, and adjudication of aerojax results.

Only the linear matrices come from aerojax (its assembly is tested elsewhere against a
from-scratch numpy model): the state matrix ``A(U)`` for quasi-steady and Wagner
aerodynamics, the split frequency-domain system for Theodorsen's C(k). The search is
numpy/scipy throughout:

* state space: ``numpy.linalg.eigvals`` on a dense speed grid (geometric near the start,
  then linear), margin ``g(U) = max Re λ`` over oscillatory eigenvalues, the first sign
  change ≤ 0 → > 0 refined by ``scipy.optimize.brentq``;
* Theodorsen: p-k (Hassig) branches continued with adaptive sub-steps, C(k) from
  ``scipy.special.hankel2``, the first crossing refined by brentq and then to the matched
  point ``det(K_s⁻¹ Z(U, ω)) = 0`` by ``scipy.optimize.root``. A march follows branches and
  can miss the first crossing (so can aerojax's, which is why aerojax counts), so every
  answer is checked by an independent count of unstable roots (:func:`reference_count`:
  the winding of det Z / det Z_qs on a dense, adaptively refined ω grid, plus numpy's
  count of the quasi-steady eigenvalues); where the count says the march missed a crossing,
  the count's own first rise is the reference.

Statuses use aerojax's codes (0 found, 1 not_found, 2 unstable_at_start); a result whose
crossing is tangential, discontinuous, or at the ends of the range is flagged
``ambiguous`` (the reason, else an empty string).
"""

from __future__ import annotations

import dataclasses
import functools
import math

import jax
import numpy as np
import scipy.optimize
import scipy.special

import aerojax
from aerojax.aero.unsteady import split_system
from aerojax.linear.state_space import linear_state_matrix
from aerojax.model.structure import model_and_layout

FOUND, NOT_FOUND, UNSTABLE_AT_START, NOT_CONVERGED, INVALID_INPUT = 0, 1, 2, 3, 4
STATUS_NAMES = {0: "found", 1: "not_found", 2: "unstable_at_start", 3: "not_converged",
                4: "invalid_input"}
#: Lowest searched speed, as a fraction of u_max.
START = 1e-3
#: Im λ > OSCILLATORY·|λ| counts as oscillatory.
OSCILLATORY = 1e-9
#: |g| below MARGINAL·(largest |λ|) is "zero" for the ambiguity checks.
MARGINAL = 1e-9
#: Relative distance to u_max (or to the start) within which a crossing is ambiguous.
END_MARGIN = 1e-6
#: A crossing with U·dg/dU below SLOPE_TOL·|λ| is tangential: its speed is not
#: determined to 1e-8 by a margin known to ~1e-15·|λ|.
SLOPE_TOL = 1e-7
#: Largest scaled residual σ_min/σ_max of K_s⁻¹Z at an accepted matched point.
MATCHED_TOL = 1e-10


@dataclasses.dataclass(frozen=True)
class Reference:
    """Reference flutter boundary.

    ``speed`` is inf and ``frequency`` nan unless ``status == 0``; ``ambiguous`` is the
    reason the answer is not clear-cut ('' when it is); ``residual`` the scaled matched
    point residual (Theodorsen; nan otherwise).
    """

    status: int
    speed: float
    frequency: float
    ambiguous: str
    u_max: float
    start: float
    residual: float = math.nan

    @property
    def label(self) -> str:
        return STATUS_NAMES[self.status]


# --- matrices from aerojax's assembly, in padded chunks (few compiled shapes) ---------------

_BUCKETS = (1, 2048)


@functools.cache
def _state_fn(modes, aero):
    return jax.jit(jax.vmap(lambda m, u: linear_state_matrix(m, u, modes, aero),
                            in_axes=(None, 0)))


def _split_parts(model, u, modes):
    s = split_system(model, u, modes)  # one strip part: a model of one section
    return (s.mass, s.damping, s.stiffness, (s.load @ s.rate)[0],
            (s.load @ s.displacement)[0])


@functools.cache
def _split_fn(modes):
    return jax.jit(jax.vmap(lambda m, u: _split_parts(m, u, modes), in_axes=(None, 0)))


def _chunked(fn, model, speeds):
    speeds = np.atleast_1d(np.asarray(speeds, dtype=np.float64))
    outs = []
    for i in range(0, len(speeds), _BUCKETS[-1]):
        part = speeds[i:i + _BUCKETS[-1]]
        size = next(b for b in _BUCKETS if b >= len(part))
        padded = np.concatenate([part, np.full(size - len(part), part[-1])])
        res = fn(model, padded)
        outs.append([np.asarray(r)[:len(part)] for r in jax.tree_util.tree_leaves(res)])
    return [np.concatenate(x) for x in zip(*outs)]


def speed_grid(lo: float, hi: float, n: int, knee: float = 0.05) -> np.ndarray:
    """``n`` speeds on [lo, hi]: a fifth geometric from lo to knee·hi, the rest linear."""
    if lo >= knee * hi:
        return np.linspace(lo, hi, n)
    n_geo = max(n // 5, 2)
    geo = np.geomspace(lo, knee * hi, n_geo)
    return np.concatenate([geo[:-1], np.linspace(knee * hi, hi, n - n_geo + 1)])


# --- state-space models (quasi-steady, Wagner) ------------------------------------------

class _StateSpace:
    def __init__(self, model, modes, aero):
        self.model, self.modes, self.aero = model, modes, aero
        self.fn = _state_fn(modes, aero)

    def eigs(self, speeds):
        (a,) = _chunked(self.fn, self.model, speeds)
        return np.linalg.eigvals(a)

    def margins(self, speeds):
        """(g, critical λ, largest |λ|) at each speed."""
        lam = self.eigs(speeds)
        osc = lam.imag > OSCILLATORY * np.abs(lam)
        re = np.where(osc, lam.real, -np.inf)
        j = np.argmax(re, axis=1)
        crit = lam[np.arange(len(lam)), j]
        return re.max(axis=1), crit, np.abs(lam).max(axis=1)

    def g(self, u):
        return self.margins([u])[0][0]


def _finite(x):
    return max(x, -1e300)


def _state_space_reference(ss, u_max, start, n):
    lo = start * u_max
    grid = speed_grid(lo, u_max, n)
    g, _, scale = ss.margins(grid)
    grid, g, scale = _hidden_humps(ss, grid, g, scale)
    return _classify(grid, g, scale, u_max, start,
                     refine=lambda a, b: _refine_state(ss, a, b, u_max, start))


def _hidden_humps(ss, grid, g, scale, reach=1e-2, most=20):
    """Look between the samples for humps that reach zero: each strict local maximum of
    g below its first sign change (at most ``most``, those within ``reach``·|λ| of zero)
    is maximized by bounded Brent, and the peak speed added to the samples."""
    up = np.nonzero((g[:-1] <= 0) & (g[1:] > 0))[0]
    end = up[0] if len(up) else len(g) - 1
    i = np.arange(1, end)
    peaks = i[(g[i] > g[i - 1]) & (g[i] >= g[i + 1]) & (g[i] > -reach * scale[i])]
    peaks = peaks[np.argsort(g[peaks] / scale[peaks])[::-1][:most]]
    extra = []
    for i in np.sort(peaks):
        res = scipy.optimize.minimize_scalar(
            lambda u: -_finite(ss.g(u)), bounds=(grid[i - 1], grid[i + 1]), method="bounded",
            options={"xatol": 1e-12 * grid[i]})
        if -res.fun > g[i]:
            extra.append(res.x)
        if -res.fun > 0:
            break
    if not extra:
        return grid, g, scale
    g_x, _, s_x = ss.margins(extra)
    order = np.argsort(np.concatenate([grid, extra]), kind="stable")
    return (np.concatenate([grid, extra])[order], np.concatenate([g, g_x])[order],
            np.concatenate([scale, s_x])[order])


def _refine_state(ss, a, b, u_max, start):
    root = scipy.optimize.brentq(lambda u: _finite(ss.g(u)), a, b, xtol=1e-14 * b,
                                 rtol=4 * np.finfo(float).eps, maxiter=500)
    lam = ss.eigs([root])[0]
    osc = lam.imag > OSCILLATORY * np.abs(lam)
    re = np.where(osc, lam.real, -np.inf)
    order = np.argsort(-re)
    crit = lam[order[0]]
    scale = np.abs(lam).max()
    near = [ss.g(root * (1 - END_MARGIN)), ss.g(root * (1 + END_MARGIN))]
    why = _crossing_doubts(root, re[order[0]], near, scale, u_max, start)
    h = 1e-6
    slope = (ss.g(root * (1 + h)) - ss.g(root * (1 - h))) / (2 * h)  # dg/d(ln U)
    if not why and slope < SLOPE_TOL * scale:
        why = f"tangential crossing (U dg/dU = {slope:.2e}, |λ| = {scale:.3g})"
    if not why and np.sum(osc) > 1:  # two modes at the axis at once
        other = lam[order[1]]
        if abs(other.real - crit.real) < MARGINAL * scale and abs(other - crit) > 1e-6 * scale:
            why = "two modes cross at the same speed"
    return root, float(crit.imag), why, math.nan


def _crossing_doubts(root, g_root, near, scale, u_max, start):
    """Reason a refined crossing is not clear-cut, or ''."""
    if not abs(g_root) <= 1e-7 * scale:
        return "discontinuous margin at the crossing (a real pair turns oscillatory)"
    if near[1] <= 0 or near[0] > 0:
        return "tangential crossing (margin does not change sign across it)"
    if root >= u_max * (1 - END_MARGIN):
        return "crossing within 1e-6 of u_max"
    if root <= start * u_max * (1 + END_MARGIN):
        return "crossing within 1e-6 of the start"
    return ""


def _classify(grid, g, scale, u_max, start, refine):
    tol = MARGINAL * scale
    if g[0] > 0:
        why = "marginal at the start" if g[0] <= tol[0] else ""
        return Reference(UNSTABLE_AT_START, math.inf, math.nan, why, u_max, start)
    up = np.nonzero((g[:-1] <= 0) & (g[1:] > 0))[0]
    if len(up) == 0:
        close = np.nonzero(g > -tol)[0]
        why = ""
        if len(close):
            where = "at u_max" if close[-1] == len(g) - 1 else f"near U = {grid[close[0]]:.6g}"
            why = f"margin touches zero without crossing ({where})"
        return Reference(NOT_FOUND, math.inf, math.nan, why, u_max, start)
    i = up[0]
    why = "marginal at the start" if g[0] > -tol[0] else ""
    root, freq, doubt, residual = refine(grid[i], grid[i + 1])
    return Reference(FOUND, float(root), float(freq), why or doubt, u_max, start, residual)


# --- Theodorsen: p-k ---------------------------------------------------------------------

def theodorsen_c(k):
    """C(k) = H₁⁽²⁾/(H₁⁽²⁾ + iH₀⁽²⁾) (scipy), 1 at k = 0; motion e^{iωt}."""
    k = np.asarray(k, dtype=np.float64)
    ks = np.where(k < 1e-14, 1.0, k)
    h1, h0 = scipy.special.hankel2(1, ks), scipy.special.hankel2(0, ks)
    return np.where(k < 1e-14, 1.0 + 0j, h1 / (h1 + 1j * h0))


class _PK:
    """p-k iteration and continuation on the split system of a model."""

    def __init__(self, model, modes):
        self.model, self.modes = model, modes
        self.fn = _split_fn(modes)
        self.b = float(model.semichord)
        m, _, ks, _, _ = self.parts_at([0.0])
        self.k_struct = ks[0]
        self.n = m.shape[1]
        self._cache = {}

    def parts_at(self, speeds):
        return _chunked(self.fn, self.model, speeds)

    def _reduced(self, u):
        """(M⁻¹K₀, M⁻¹LD, M⁻¹C₀, M⁻¹LR) at speed u."""
        if u not in self._cache:
            m, c, k, lr, ld = (x[0] for x in self.parts_at([u]))
            inv = np.linalg.inv(m)
            self._cache[u] = (inv @ k, inv @ ld, inv @ c, inv @ lr)
        return self._cache[u]

    def prefetch(self, speeds):
        m, c, k, lr, ld = self.parts_at(speeds)
        inv = np.linalg.inv(m)
        for j, u in enumerate(speeds):
            self._cache[float(u)] = (inv[j] @ k[j], inv[j] @ ld[j], inv[j] @ c[j],
                                     inv[j] @ lr[j])

    def matrices(self, u, factors):
        """State matrices (len(factors), 2n, 2n) with circulatory factor 𝒞 each."""
        kk, ld, cc, lr = self._reduced(float(u))
        f = np.asarray(factors)[:, None, None]
        n = self.n
        a = np.zeros((len(factors), 2 * n, 2 * n), dtype=complex)
        a[:, :n, n:] = np.eye(n)
        a[:, n:, :n] = -(kk + f * ld)
        a[:, n:, n:] = -(cc + f * lr)
        return a

    def solve(self, u, guess, max_iter=100, tol=1e-13):
        """p-k roots of every branch at speed u from ``guess``: (p, converged).

        Each branch solves k = |Im p(k)|·b/U, p(k) the eigenvalue nearest the branch's
        last one with 𝒞 = C(k): fixed-point steps first, then secant steps on that scalar
        equation (the plain iteration crawls on heavily damped branches)."""
        p = np.array(guess, dtype=complex)
        k = np.abs(p.imag) * self.b / u
        conv = np.zeros(len(p), dtype=bool)
        k_prev = f_prev = None
        for it in range(max_iter):
            todo = np.nonzero(~conv)[0]
            lam = np.linalg.eigvals(self.matrices(u, theodorsen_c(k[todo])))
            _pick_distinct(p, todo, lam)
            k_fixed = np.abs(p[todo].imag) * self.b / u
            f = k_fixed - k[todo]
            conv[todo[np.abs(f) <= tol * np.maximum(k[todo], 1e-3)]] = True
            step = k_fixed
            if it >= 2:
                with np.errstate(divide="ignore", invalid="ignore"):
                    sec = k[todo] - f * (k[todo] - k_prev[todo]) / (f - f_prev[todo])
                good = np.isfinite(sec) & (sec >= 0)
                step = np.where(good, sec, k_fixed)
            if k_prev is None:
                k_prev, f_prev = np.zeros_like(k), np.zeros_like(k)
            k_prev[todo], f_prev[todo] = k[todo], f
            k[todo] = np.where(conv[todo], k[todo], step)
            if conv.all():
                break
        return p, conv

    def initial(self, u):
        """The n quasi-steady roots of largest Im λ at u, then p-k converged there."""
        lam = np.linalg.eigvals(self.matrices(u, [1.0])[0])
        guess = lam[np.argsort(-lam.imag)[: self.n]]
        return self.solve(u, guess)

    def advance(self, u0, p0, u1, depth=0):
        """Continue the branches p0 at u0 to u1, halving the step (at most 6 times) where
        a branch would jump by more than a quarter of its distance to the next one or two
        distinct branches would merge."""
        p1, conv = self.solve(u1, p0)
        scale = np.abs(p0).max()
        jump = np.abs(p1 - p0) > np.maximum(0.25 * _separation(p0), 1e-3 * scale)
        merge = _separation(p1).min() < 1e-6 * scale <= _separation(p0).min()
        if depth < 6 and (jump.any() or merge):
            mid = 0.5 * (u0 + u1)
            pm, _ = self.advance(u0, p0, mid, depth + 1)
            return self.advance(mid, pm, u1, depth + 1)
        return p1, conv

    def residual(self, u, omega):
        """σ_min/σ_max of K_s⁻¹ Z(U, ω) and det(K_s⁻¹ Z) (complex)."""
        z = self.z(u, omega)
        sv = np.linalg.svd(z, compute_uv=False)
        return sv[-1] / sv[0], np.linalg.det(z)

    def z(self, u, omega):
        m, c, k, lr, ld = (x[0] for x in self.parts_at([u]))
        f = theodorsen_c(omega * self.b / u)
        z = -omega**2 * m + 1j * omega * (c + f * lr) + (k + f * ld)
        return np.linalg.solve(self.k_struct, z)


def _pick_distinct(p, todo, lam, tol=1e-7):
    """Update ``p[todo]`` in place to the eigenvalue (row of ``lam``) nearest each, but
    never onto a root another branch holds: a branch whose nearest eigenvalue is taken
    gets the nearest free one (so two branches cannot merge)."""
    dist = np.abs(lam - p[todo][:, None])
    for row in np.argsort(dist.min(axis=1)):
        j = todo[row]
        others = np.delete(p, j)
        choice = None
        for c in lam[row, np.argsort(dist[row])]:
            if not np.any(np.abs(others - c) <= tol * abs(c)):
                choice = c
                break
        p[j] = lam[row, np.argmin(dist[row])] if choice is None else choice


def _separation(p):
    """Distance from each root to its nearest other root (inf for a single one)."""
    d = np.abs(p[:, None] - p[None, :])
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1)


def _pk_margin(p):
    osc = p.imag > OSCILLATORY * np.abs(p)
    re = np.where(osc, p.real, -np.inf)
    return re.max(), p[np.argmax(re)]


#: Reference count: geometric ω samples, the span around the system's frequencies
#: (decades), samples clustered at each quasi-steady root, the phase step refined below.
COUNT_SAMPLES = 4000
COUNT_DECADES = 4.0
COUNT_CLUSTER = np.r_[-np.geomspace(64, 0.25, 9), 0.0, np.geomspace(0.25, 64, 9)]
COUNT_TURN = np.pi / 6


def reference_count(pk, u):
    """``(oscillatory count, certain)``: the complex (flutter-type) roots of
    det Z(U, p) = det(p²M + p(C₀ + 𝒞 LR) + K₀ + 𝒞 LD) in Re p > 0, 𝒞 = C(−ipb/U): the
    winding number of det Z / det Z_qs (Z_qs: 𝒞 = 1, a polynomial, whose unstable roots
    numpy's eigvals count) as ω runs over [0, ∞), by samples that are geometric, clustered
    at every quasi-steady root (±64 of its damping) and bisected where the phase steps by
    more than π/6, less the real roots (sign changes of det Z(σ) on σ > 0, scipy's K₀, K₁).
    Independent of aerojax's count (another normalisation, another sampling rule) so that
    their blind spots differ."""
    m, c, k, lr, ld = (x[0] for x in pk.parts_at([u]))
    lam_qs = np.linalg.eigvals(pk.matrices(u, [1.0])[0])
    n_qs = int(np.sum(lam_qs.real > 0))
    freq = np.abs(lam_qs.imag[np.abs(lam_qs.imag) > 0])
    lo = min(freq.min() if len(freq) else 1.0, u / pk.b) * 10.0 ** -COUNT_DECADES
    hi = max(freq.max() if len(freq) else 1.0, u / pk.b) * 10.0 ** COUNT_DECADES
    clusters = (np.abs(lam_qs.imag)[:, None]
                + np.abs(lam_qs.real)[:, None] * COUNT_CLUSTER[None, :]).ravel()
    w = np.unique(np.r_[0.0, np.geomspace(lo, hi, COUNT_SAMPLES), clusters[clusters > 0]])

    def ratio(w):
        f = theodorsen_c(w * pk.b / u)[:, None, None]
        p = 1j * w[:, None, None]
        z = p**2 * m + p * (c + f * lr) + (k + f * ld)
        z_qs = p**2 * m + p * (c + lr) + (k + ld)
        return np.linalg.det(z) / np.linalg.det(z_qs)

    r = ratio(w)
    for _ in range(60):
        step = np.abs(np.angle(r[1:] / r[:-1]))
        bad = np.nonzero((step > COUNT_TURN) & (np.diff(w) > 1e-13 * w[1:]))[0]
        if not len(bad):
            break
        mid = 0.5 * (w[bad] + w[bad + 1])
        w, r = np.insert(w, bad + 1, mid), np.insert(r, bad + 1, ratio(mid))
    step = np.angle(r[1:] / r[:-1])
    total = np.sum(step) + np.angle(1.0 / r[-1])
    count = -total / np.pi + n_qs
    # real unstable roots (divergence type, not flutter): sign changes of det Z(σ), σ > 0,
    # with C on the real axis K₁/(K₀ + K₁) (exponentially scaled Bessel functions)
    sigma = np.r_[0.0, np.geomspace(lo, hi, COUNT_SAMPLES)]
    x = np.maximum(sigma * pk.b / u, 1e-300)
    f = np.where(sigma > 0, scipy.special.kve(1, x) / (scipy.special.kve(0, x)
                                                       + scipy.special.kve(1, x)), 1.0)
    sg = sigma[:, None, None]
    d = np.linalg.det(sg**2 * m + sg * (c + f[:, None, None] * lr) + (k + f[:, None, None] * ld))
    real = int(np.sum(np.sign(d[1:]) != np.sign(d[:-1])))
    rounded = int(round(count))
    certain = (np.all(np.abs(step) <= COUNT_TURN) and abs(count - rounded) < 0.05
               and abs(r[-1] - 1) < 0.1 and abs(r[0].imag) <= 1e-8 * abs(r[0])
               and (rounded - real) % 2 == 0 and real <= rounded)
    return rounded - real, bool(certain)


def _count_crossing(pk, grid, u_max, start):
    """The first crossing by the count: the first grid speed where it is positive,
    bisected (60 times) on the count, then the matched point from the speed above, at the
    frequency of the p-k root nearest the axis there. A :class:`Reference`."""
    counts = [reference_count(pk, u) for u in grid]
    if not all(ok for _, ok in counts):
        return Reference(NOT_CONVERGED, math.inf, math.nan, "the reference count is uncertain",
                         u_max, start)
    positive = np.array([n > 0 for n, _ in counts])
    if positive[0]:
        return Reference(UNSTABLE_AT_START, math.inf, math.nan, "", u_max, start)
    if not positive.any():
        return Reference(NOT_FOUND, math.inf, math.nan, "", u_max, start)
    i = int(np.argmax(positive))
    a, b = grid[i - 1], grid[i]
    for _ in range(60):
        mid = 0.5 * (a + b)
        if reference_count(pk, mid)[0] > 0:
            b = mid
        else:
            a = mid
        if b - a <= 1e-14 * b:
            break
    p, _ = pk.initial(b)
    crit = p[np.argmax(np.where(p.imag > 0, p.real, -np.inf))]
    u, omega, res = _matched_point(pk, b, abs(crit.imag))
    why = "" if res <= MATCHED_TOL and abs(u / b - 1) < 1e-6 else (
        f"the count's crossing has no matched point (residual {res:.2e})")
    return Reference(FOUND, u, omega, why, u_max, start, res)


def _counted(pk, ref, grid, u_max, start):
    """``ref`` (the march's answer) checked by :func:`reference_count`: 0 unstable roots
    at the start and just below U_F, ≥ 2 just above; where the count is positive below the
    march's answer (or at u_max when it found none) the march missed the first crossing,
    and the count's own first crossing is the reference."""
    if ref.status == FOUND and math.isfinite(ref.speed):
        below = [reference_count(pk, grid[0]), reference_count(pk, ref.speed * (1 - 1e-4))]
        above = reference_count(pk, ref.speed * (1 + 1e-4))
        if all(ok and n == 0 for n, ok in below):
            if above[1] and above[0] >= 2:
                return ref
            return dataclasses.replace(ref, ambiguous=ref.ambiguous or (
                f"the count does not rise at the march's crossing ({above[0]})"))
        upto = grid[grid < ref.speed]
        return _count_crossing(pk, np.r_[upto, ref.speed * (1 - 1e-4)], u_max, start)
    if ref.status == NOT_FOUND:
        n, ok = reference_count(pk, grid[-1])
        if ok and n == 0:
            return ref
        return _count_crossing(pk, grid, u_max, start)
    return ref


def _pk_reference(pk, u_max, start, n):
    grid = speed_grid(start * u_max, u_max, n)
    pk.prefetch(grid)
    p, _ = pk.initial(grid[0])
    states, g, scale = [p], [_pk_margin(p)[0]], [np.abs(p).max()]
    for i in range(1, len(grid)):
        if g[0] > 0 or (len(g) > 1 and g[-2] <= 0 < g[-1]):
            break  # the rest of the grid is not needed
        p, _ = pk.advance(grid[i - 1], p, grid[i])
        states.append(p)
        g.append(_pk_margin(p)[0])
        scale.append(np.abs(p).max())
    g, scale = np.array(g), np.array(scale)
    used = grid[:len(g)]

    def refine(a, b):
        return _refine_pk(pk, a, b, states[int(np.searchsorted(used, a))], u_max, start)

    ref = _classify(used, g, scale, u_max, start, refine)
    return _counted(pk, ref, grid, u_max, start), used, g


def _refine_pk(pk, a, b, p_lo, u_max, start):
    def margin(u):
        return _finite(_pk_margin(pk.solve(u, p_lo)[0])[0])

    try:
        root = scipy.optimize.brentq(margin, a, b, xtol=1e-14 * b,
                                     rtol=4 * np.finfo(float).eps, maxiter=500)
    except ValueError:  # re-solved from p_lo, the branches at a and b need not be the march's
        return b, math.nan, "the march's bracket has no sign change when re-solved", math.inf
    p, conv = pk.solve(root, p_lo)
    g_root, crit = _pk_margin(p)
    scale = np.abs(p).max()
    near = [margin(root * (1 - END_MARGIN)), margin(root * (1 + END_MARGIN))]
    why = _crossing_doubts(root, g_root, near, scale, u_max, start)
    slope = (margin(root * (1 + 1e-6)) - margin(root * (1 - 1e-6))) / 2e-6  # dg/d(ln U)
    if not why and slope < SLOPE_TOL * scale:
        why = f"tangential crossing (U dg/dU = {slope:.2e}, |p| = {scale:.3g})"
    j = int(np.argmin(np.abs(p - crit)))
    if not why and not conv[j]:
        why = "p-k iteration of the critical branch did not converge"
    u, omega, res = _matched_point(pk, root, crit.imag)
    if not why and (res > MATCHED_TOL or abs(u / root - 1) > 1e-7):
        why = f"matched point not reached (residual {res:.2e}, U {u:.12g} vs {root:.12g})"
    return u, omega, why, res


def _matched_point(pk, u0, w0):
    """(U, ω) with det(K_s⁻¹Z) = 0 near (u0, w0), and its scaled residual."""
    def f(y):
        d = pk.residual(u0 * y[0], w0 * y[1])[1]
        return [d.real, d.imag]

    sol = scipy.optimize.root(f, [1.0, 1.0], method="hybr", options={"xtol": 1e-15})
    u, w = u0 * sol.x[0], w0 * sol.x[1]
    return float(u), float(w), float(pk.residual(u, w)[0])


# --- public API -------------------------------------------------------------------------

def aerojax_start(model, aero, u_max):
    """The lowest speed aerojax's default search samples [m/s]:
    ``aerojax.linear.routh.search_range_start`` where the search module of ``aero`` uses it,
    else START·u_max (the fixed fraction of the original searches)."""
    import importlib

    import aerojax.linear.routh

    module = importlib.import_module(
        "aerojax.linear.pk" if aero == "theodorsen" else "aerojax.linear.boundary")
    uses = any(hasattr(module, f) for f in ("search_range_start", "segment_speeds"))
    if uses and hasattr(aerojax.linear.routh, "search_range_start"):
        return float(aerojax.linear.routh.search_range_start(float(model.reference_speed()),
                                                       float(u_max)))
    return START * float(u_max)


def reference_flutter(wing, modes=(4, 2, 2), aero="quasi_steady", u_max=None, start=None,
                      n=3000):
    """Reference flutter of ``wing`` on [start·u_max, u_max] (default u_max: aerojax's,
    2 × reference speed; default start: :func:`aerojax_start`); ``n`` grid speeds
    (p-k: n/6, at least 400)."""
    model, modes = model_and_layout(wing, modes)
    if u_max is None:
        u_max = 2.0 * float(model.reference_speed())
    u_max = float(u_max)
    if start is None:
        start = aerojax_start(model, aero, u_max) / u_max
    if aero == "theodorsen":
        return _pk_reference(_PK(model, modes), u_max, start, max(n // 6, 400))[0]
    return _state_space_reference(_StateSpace(model, modes, aero), u_max, start, n)


def matched_residual(wing, modes, speed, frequency):
    """σ_min/σ_max of K_s⁻¹Z(U, ω) with Theodorsen's C(k): ~0 at a p-k flutter point."""
    model, modes = model_and_layout(wing, modes)
    return float(_PK(model, modes).residual(float(speed), float(frequency))[0])


@dataclasses.dataclass(frozen=True)
class Comparison:
    """aerojax vs a reference: ``kind`` is 'agree', 'ambiguous', 'wrong_status',
    'not_converged' or 'speed_off'."""

    kind: str
    speed_error: float = 0.0
    frequency_error: float = 0.0

    @property
    def ok(self):
        return self.kind in ("agree", "ambiguous")


def compare(result, ref: Reference, speed_rtol=1e-8, frequency_rtol=1e-7) -> Comparison:
    """Classify an aerojax :class:`~aerojax.FlutterResult` (one wing) against ``ref``."""
    status = int(result.status)
    if ref.ambiguous:
        return Comparison("ambiguous")
    if status != ref.status:
        return Comparison("not_converged" if status == NOT_CONVERGED else "wrong_status")
    if status != FOUND:
        return Comparison("agree")
    de = abs(float(result.speed) / ref.speed - 1)
    fe = abs(float(result.frequency) / ref.frequency - 1)
    kind = "agree" if de <= speed_rtol and fe <= frequency_rtol else "speed_off"
    return Comparison(kind, de, fe)


@dataclasses.dataclass(frozen=True)
class Verdict:
    """Adjudicated disagreement.

    ``outcome``: 'agree' (no disagreement), 'ambiguous' (the fine reference is not
    clear-cut), 'aerojax_wrong', 'reference_wrong' (the coarse reference erred, aerojax
    holds up on the fine grid; or, for Theodorsen, aerojax's matched point is a first
    crossing by the independent count while both marches followed other branches) or
    'unresolved' (the direct check of aerojax's claim and
    the fine reference contradict each other). ``kind`` is the comparison against the
    truth; ``claim_holds`` whether aerojax's own answer survives the direct check.
    """

    outcome: str
    kind: str
    truth: Reference
    coarse: Reference
    claim_holds: bool
    detail: str


def _claim_holds_state(ss, result, truth, u_max, start, n_fine):
    status = int(result.status)
    lo = start * u_max
    if status == UNSTABLE_AT_START:
        return ss.g(lo) > 0, ""
    if status == NOT_FOUND:
        grid = speed_grid(lo, u_max, n_fine)
        g = ss.margins(grid)[0]
        bad = np.nonzero(g > 0)[0]
        return len(bad) == 0, (f"g > 0 at U = {grid[bad[0]]:.10g}" if len(bad) else "")
    if status != FOUND:
        return False, "aerojax did not converge"
    ua = float(result.speed)
    if ua < lo * (1 - 1e-12):
        return False, f"aerojax's speed is below the lowest searched speed {lo:.10g}"
    below = np.concatenate([speed_grid(lo, ua * (1 - 1e-9), n_fine),
                            np.linspace(ua * (1 - 1e-3), ua * (1 - 1e-9), 2000)])
    g = ss.margins(below)[0]
    g_at, crit, scale = (x[0] for x in ss.margins([ua]))
    above = ss.g(ua * (1 + END_MARGIN))
    bad = np.nonzero(g > 0)[0]
    if len(bad):
        return False, f"g > 0 below aerojax's speed, at U = {below[bad[0]]:.10g}"
    if abs(g_at) > 1e-7 * scale or above <= 0:
        return False, f"no crossing at aerojax's speed (g = {g_at:.3e}, g above = {above:.3e})"
    if abs(crit.imag / float(result.frequency) - 1) > 1e-7:
        return False, f"frequency at aerojax's speed is {crit.imag:.12g}"
    return True, ""


def _count_confirms(pk, speed, u_max, start):
    """Whether the independent count (:func:`reference_count`) sees a first crossing at
    ``speed``: certain counts of 0 at the start and just below it, ≥ 2 just above."""
    counts = [reference_count(pk, u) for u in (start * u_max, speed * (1 - 1e-4),
                                                speed * (1 + 1e-4))]
    return (all(ok for _, ok in counts) and counts[0][0] == 0 and counts[1][0] == 0
            and counts[2][0] >= 2)


def _claim_holds_pk(pk, wing, modes, result, truth, u_max, start):
    status = int(result.status)
    if status == FOUND:
        res = matched_residual(wing, modes, result.speed, result.frequency)
        if res > 1e-8:
            return False, f"aerojax's (U, ω) is not a matched point (residual {res:.2e})"
        if truth.status == FOUND and truth.speed < float(result.speed) * (1 - 1e-8):
            return False, "a matched crossing lies below aerojax's speed"
        return True, f"matched residual {res:.2e}"
    if status == NOT_FOUND:
        return truth.status == NOT_FOUND, ""
    if status == UNSTABLE_AT_START:
        return truth.status == UNSTABLE_AT_START, ""
    return False, "aerojax did not converge"


def adjudicate(wing, modes, aero, result, *, start=None, n=3000, n_fine=50000,
               coarse: Reference | None = None) -> Verdict:
    """Compare ``result`` (aerojax, one wing) with the reference; on disagreement rerun
    the reference on ``n_fine`` speeds (p-k: n_fine/10) and check aerojax's claim
    directly. Uses the result's ``u_max``; ``start`` as in :func:`reference_flutter`."""
    u_max = float(result.u_max)
    model, mm = model_and_layout(wing, modes)
    if start is None:
        start = coarse.start if coarse is not None else aerojax_start(model, aero, u_max) / u_max
    if coarse is None:
        coarse = reference_flutter(wing, modes, aero, u_max, start, n)
    first = compare(result, coarse)
    if first.kind == "agree":
        return Verdict("agree", "agree", coarse, coarse, True, "")
    if aero == "theodorsen":
        pk = _PK(model, mm)
        truth = _pk_reference(pk, u_max, start, max(n_fine // 10, 400))[0]
        holds, detail = _claim_holds_pk(pk, wing, modes, result, truth, u_max, start)
        # a matched point where the independent count rises from 0 below to a pair above
        # is a first crossing, whatever the march (coarse and fine) followed
        counted = (holds and int(result.status) == FOUND
                   and _count_confirms(pk, float(result.speed), u_max, start))
        detail += "; the independent count rises there" if counted else ""
    else:
        ss = _StateSpace(model, mm, aero)
        truth = _state_space_reference(ss, u_max, start, n_fine)
        holds, detail = _claim_holds_state(ss, result, truth, u_max, start, n_fine)
        counted = False
    kind = compare(result, truth).kind
    if truth.ambiguous:
        outcome = "ambiguous"
    elif kind == "agree":
        outcome = "reference_wrong" if holds else "unresolved"
    elif counted:
        outcome = "reference_wrong"
    else:
        outcome = "unresolved" if holds else "aerojax_wrong"
    return Verdict(outcome, kind, truth, coarse, bool(holds), detail)


# --- wings as reproducible constructor calls -----------------------------------------

WING_FIELDS = ("mu", "r_alpha", "a_h", "x_alpha", "omega_flap", "omega_lag", "omega_torsion",
               "zeta_flap", "zeta_lag", "zeta_torsion", "span", "chord", "rho")
SECTION_FIELDS = ("mu", "a_h", "x_alpha", "r_alpha", "frequency_ratio", "semichord",
                  "omega_pitch", "rho", "zeta_plunge", "zeta_pitch")


def build(params: dict):
    """A NondimensionalWing or TypicalSection from a parameter dict (key 'kind':
    'wing' or 'section'; 'pitch_rate_moment' bool)."""
    prm = bool(params.get("pitch_rate_moment", False))
    if params.get("kind", "wing") == "section":
        sec = aerojax.typical_section(**{f: params[f] for f in SECTION_FIELDS})
        return sec.replace(pitch_rate_moment=True) if prm else sec
    return aerojax.NondimensionalWing(**{f: params[f] for f in WING_FIELDS},
                                      pitch_rate_moment=prm)


def constructor(params: dict) -> str:
    """``params`` as a copy-pasteable aerojax constructor call."""
    prm = bool(params.get("pitch_rate_moment", False))
    if params.get("kind", "wing") == "section":
        args = ", ".join(f"{f}={float(params[f])!r}" for f in SECTION_FIELDS)
        return f"aerojax.typical_section({args})" + (
            ".replace(pitch_rate_moment=True)" if prm else "")
    args = ", ".join(f"{f}={float(params[f])!r}" for f in WING_FIELDS)
    return f"aerojax.NondimensionalWing({args}, pitch_rate_moment={prm})"


def describe(result, ref: Reference) -> str:
    """One line: aerojax's answer and the reference's."""
    return (f"aerojax: {STATUS_NAMES[int(result.status)]} U={float(result.speed):.12g} "
            f"w={float(result.frequency):.12g}; reference: {ref.label} U={ref.speed:.12g} "
            f"w={ref.frequency:.12g}" + (f" ({ref.ambiguous})" if ref.ambiguous else ""))


def linear_state_matrices(wing, modes, aero, speeds):
    """The state matrices the reference uses, (len(speeds), k, k) (for tests)."""
    model, modes = model_and_layout(wing, modes)
    return _chunked(_state_fn(modes, aero), model, speeds)[0]


# --- the campaign's distribution of wings ---------------------------------------------

TWO_PI = 2 * math.pi
#: (low, high, log-uniform) per field; frequencies in rad/s.
WING_RANGES = {
    "mu": (5.0, 300.0, True), "r_alpha": (0.25, 0.9, False), "a_h": (-0.7, 0.7, False),
    "x_alpha": (-0.3, 0.6, False), "omega_flap": (TWO_PI * 2, TWO_PI * 50, True),
    "omega_lag": (TWO_PI * 10, TWO_PI * 300, True),
    "omega_torsion": (TWO_PI * 10, TWO_PI * 300, True), "zeta_flap": (0.0, 0.05, False),
    "zeta_lag": (0.0, 0.05, False), "zeta_torsion": (0.0, 0.05, False),
    "span": (0.3, 20.0, True), "chord": (0.05, 2.0, True), "rho": (0.1, 1.3, False),
}
SECTION_RANGES = {
    "mu": (5.0, 300.0, True), "a_h": (-0.7, 0.7, False), "x_alpha": (-0.3, 0.6, False),
    "r_alpha": (0.25, 0.9, False), "frequency_ratio": (0.1, 2.0, True),
    "semichord": (0.025, 1.0, True), "omega_pitch": (TWO_PI * 2, TWO_PI * 100, True),
    "rho": (0.1, 1.3, False), "zeta_plunge": (0.0, 0.05, False),
    "zeta_pitch": (0.0, 0.05, False),
}
#: Least r_α² − x_α² (the inertia about the centre of mass, in m b²).
MIN_CG_INERTIA = 0.005


def admissible(params: dict) -> bool:
    """r_α² > x_α² with margin :data:`MIN_CG_INERTIA`."""
    return params["r_alpha"] ** 2 - params["x_alpha"] ** 2 > MIN_CG_INERTIA


def sample(rng: np.random.Generator, kind: str = "wing", pitch_rate_moment=None) -> dict:
    """One random wing ('wing') or typical section ('section') as a parameter dict;
    damping ratios are exactly 0 with probability 0.1 each."""
    ranges = SECTION_RANGES if kind == "section" else WING_RANGES
    while True:
        params = {"kind": kind}
        for name, (lo, hi, log) in ranges.items():
            x = rng.uniform(math.log(lo), math.log(hi)) if log else rng.uniform(lo, hi)
            params[name] = math.exp(x) if log else x
            if name.startswith("zeta") and rng.uniform() < 0.1:
                params[name] = 0.0
        if admissible(params):
            break
    prm = bool(rng.integers(2)) if pitch_rate_moment is None else bool(pitch_rate_moment)
    params["pitch_rate_moment"] = prm
    return params
