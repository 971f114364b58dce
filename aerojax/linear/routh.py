"""Flutter search by the Routh–Hurwitz criterion, with no eigenvalue decomposition
(docs/theory.md §6.3; the paper's §3.1).

For the quasi-steady model ``A(U) = [[0, I], [−M⁻¹K(U), −M⁻¹C(U)]]`` with
``K = K₀ + U²K₁`` and ``C = C₀ + U C₁``, the coefficient ``a_k(U)`` of ``s^(n−k)`` in the
characteristic polynomial ``det(sI − A(U))`` is a polynomial in U of degree ≤ k (each
entry of ``A`` is homogeneous of degree ≤ 1 in (s, U) after the companion scaling), and
of degree ≤ ``n_w + 2n_θ`` for strip theory, where U² multiplies only the pitch angle
(:func:`aerojax.aero.unsteady.speed_degree`). So that many + 1 characteristic polynomials at
Chebyshev speeds (Householder–Hessenberg reduction and La Budde's recurrence, pure JAX)
give the polynomial at *every* speed, to rounding.

The Hurwitz determinant ``Δ_{n−1} = ±∏_{i<j}(λ_i + λ_j)`` (Orlando's formula, ``a₀ = 1``)
vanishes exactly where the spectrum holds a pair ``λ, −λ``. The Routh table gives its
sign and, at a zero, the pair itself from the auxiliary polynomial ``c s² + d``:
``±iω`` with ``ω² = d/c > 0`` is a flutter (Hopf) crossing, ``±σ`` a real pair (after
divergence) that is not. The speed search therefore runs on a cheap scalar
``h(U) = Δ_{n−1}/|Δ_{n−2}|`` (> 0 while stable): sampled densely, with cubic-Hermite
detection of narrow "humps" (an eigenvalue that crosses and re-crosses the axis between
two samples) and Illinois refinement. The eigenpair at the crossing comes from inverse
iteration at the auxiliary frequency (:func:`crossing_eigenpair`), so the whole search is
pure JAX: no LAPACK call, hence no CPU thread-pool deadlock, and it vectorizes under vmap.
Valid for any model whose state matrix has this polynomial structure (the quasi-steady
wing and typical section); Wagner's augmented states use the eigenvalue grid.
"""

import jax
import jax.numpy as jnp
import numpy as np

from aerojax.core.dense import spd_inverse
from aerojax.core.implicit import eigenpair_near
from aerojax.core.root import search_status
from aerojax.model.assembly import companion

#: Resampling of a candidate interval before refinement.
_SUBDIVISIONS = 8
#: A sample interval is resampled where the Hermite cubic of h comes within this
#: fraction of the larger end value of zero.
_NEAR_DIP = 0.1
#: Most candidate crossings examined (spurious real pairs, dips that stay positive).
_MAX_CANDIDATES = 16
#: Brackets of E(w) refined by :func:`crossing_omega2` beyond its degree.
_SPARE_BRACKETS = 4


def hessenberg(a):
    """Upper Hessenberg matrix similar to ``a`` (Householder reflections; Golub & Van
    Loan Alg. 7.4.2), pure JAX so that it vectorizes under ``vmap``.

    Each step applies ``H = I − βvvᵀ`` from both sides in one rank-2 update,
    ``HAH = A − βv wᵀ − β(z − c v)vᵀ`` with ``w = Aᵀv``, ``z = Av``, ``c = β wᵀv``: one
    pass over the matrix instead of two.
    """
    n = a.shape[-1]
    rows = jnp.arange(n)

    def step(k, a):
        x = jnp.where(rows > k, a[:, k], 0.0)
        alpha = -jnp.where(x[k + 1] >= 0, 1.0, -1.0) * jnp.sqrt(jnp.sum(x * x))
        v = x.at[k + 1].add(-alpha)
        vv = jnp.sum(v * v)
        beta = jnp.where(vv > 0, 2.0 / jnp.where(vv > 0, vv, 1.0), 0.0)
        w, z = v @ a, a @ v
        bv = beta * v
        return a - bv[:, None] * w[None, :] - (z - jnp.dot(w, bv) * v)[:, None] * bv[None, :]

    return jax.lax.fori_loop(0, max(n - 2, 0), step, a)


def characteristic_polynomial(a):
    """Coefficients ``(1, a₁, …, a_n)`` of ``det(sI − a)``, highest power first.

    Hessenberg reduction, then La Budde's recurrence on the leading principal minors
    (Rehman & Ipsen, 2011: backward stable in practice),
    ``p_{i+1} = (s − h_ii) p_i − Σ_m h_{i−m,i} (h_{i,i−1}⋯h_{i−m+1,i−m}) p_{i−m}``,
    one ``fori_loop`` step per minor (the sum as a masked matrix–vector product).
    """
    h = hessenberg(a)
    n = h.shape[-1]
    index = jnp.arange(n)

    def step(i, carry):
        p, products = carry  # p[j]: p_j in ascending powers; products[j] = h[i,i−1]⋯h[j+1,j]
        products = jnp.where(index < i, products * h[i, i - 1], 0.0).at[i].set(1.0)
        weights = jnp.where(index <= i, h[:, i] * products, 0.0)
        new = jnp.roll(p[i], 1) - weights @ p[:n]
        return p.at[i + 1].set(new), products

    p = jnp.zeros((n + 1, n + 1), h.dtype).at[0, 0].set(1.0)
    p, _ = jax.lax.fori_loop(0, n, step, (p, jnp.zeros(n, h.dtype)))
    return p[n][::-1]


def _routh_table(coefficients):
    """First column of the Routh table of a real polynomial (highest power first) and
    its row ``n − 2`` (the auxiliary row ``c s² + d``): row k is
    ``r_k[j] = r_{k−2}[j+1] − (r_{k−2}[0]/r_{k−1}[0]) r_{k−1}[j+1]``, one vector operation
    per row on rows zero-padded to one width (the entries past a row's length held at 0,
    as the scalar table has them). Unrolled over the rows: a ``scan`` costs 50 % more
    steady-state time in the vmapped search (Fig. 33(a)); one vector per row instead of one
    scalar per entry made the flutter program's table 5× fewer equations, same numbers."""
    n = coefficients.shape[0] - 1
    width = n // 2 + 1
    lengths = [width, (n + 1) // 2]
    for k in range(2, n + 1):
        lengths.append(lengths[k - 2] - 1)
    padded = jnp.zeros(2 * width, coefficients.dtype).at[:n + 1].set(coefficients)
    rows = [padded[0::2], padded[1::2]]
    zero = jnp.zeros(1, coefficients.dtype)
    for k in range(2, n + 1):
        before, last = rows[-2], rows[-1]
        row = jnp.concatenate([before[1:] - (before[0] / last[0]) * last[1:], zero])
        if lengths[k] < width:  # the entries past the row's length: 0, as in the table
            row = jnp.where(np.arange(width) < lengths[k], row, 0.0)
        rows.append(row)
    return jnp.stack([row[0] for row in rows]), rows[n - 2][:lengths[n - 2]]


def routh_margin(coefficients):
    """``(h, ω²)`` of a monic real polynomial (highest power first), via the Routh table.

    ``h = Δ_{n−1}/|Δ_{n−2}|`` has the sign of the Hurwitz determinant ``Δ_{n−1}``: > 0 for
    a stable polynomial, 0 exactly when roots ``λ, −λ`` exist. ``ω² = d/c`` from the
    auxiliary row ``c s² + d``: at a zero of h, the pair is ``±i√ω²`` (> 0, oscillatory)
    or real (< 0).
    """
    lead, auxiliary = _routh_table(coefficients)
    return _hurwitz_sign(lead) * lead[-2], auxiliary[1] / auxiliary[0]


def _hurwitz_sign(lead):
    """Sign that turns the table's row n − 1 into the sign of ``Δ_{n−1}``."""
    return jnp.prod(jnp.sign(lead[1:-2]))


def _unstable_count(lead, coefficients):
    """``Q``: the roots in the right half-plane (Routh: the sign changes of the table's
    first column), less one real root where ``a_n < 0`` (past divergence). ``Q`` changes
    only at a Hopf crossing ``±iω``, by 2: a robust integer indicator of flutter, unlike
    the sign of ``h``, which also flips where ``Δ_{n−2}`` vanishes with ``Δ_{n−1}``."""
    changes = jnp.sum(jnp.sign(lead[1:]) != jnp.sign(lead[:-1]))
    return changes - (coefficients[-1] < 0)


def _margin_values(coefficients):
    """``(h, Q, a_n, ω²)``: the margin of :func:`routh_margin`, :func:`_unstable_count`, the
    constant coefficient and the auxiliary row's ω², without the slope (the refinement
    needs none: its loop body is half the size)."""
    lead, aux = _routh_table(coefficients)
    return (_hurwitz_sign(lead) * lead[-2], _unstable_count(lead, coefficients),
            coefficients[-1], aux[1] / aux[0])


def _margin_and_slope(coefficients, d_coefficients):
    """``(h, dh, Q, a_n, ω²)``: :func:`_margin_values` and the derivative of ``h`` along
    the coefficients' tangent, from one table (forward mode)."""
    (h, q, a_n, omega2), (dh, *_) = jax.jvp(_margin_values, (coefficients,), (d_coefficients,))
    return h, dh, q, a_n, omega2


def _balanced_companion(system, inverse_mass, r):
    """``A/r`` after the similarity ``(q, q̇) → (q, q̇/r)``:
    ``[[0, I], [−M⁻¹K/r², −M⁻¹C/r]]``, eigenvalues ``s = λ/r`` of order one."""
    return companion(inverse_mass @ system.stiffness / r ** 2,
                     inverse_mass @ system.damping / r)


def _frequency_scale(system, inverse_mass):
    """Geometric mean of the extreme uncoupled frequencies, ``diag(M⁻¹K)`` [rad/s]."""
    omega2 = jnp.abs(jnp.diagonal(inverse_mass @ system.stiffness))
    omega2 = jnp.where(omega2 > 0, omega2, jnp.max(omega2))
    return jnp.sqrt(jnp.sqrt(jnp.min(omega2) * jnp.max(omega2)))


def _chebyshev(n_nodes: int):
    """Nodes on [−1, 1] and the matrix taking node values to Chebyshev coefficients."""
    j = np.arange(n_nodes)
    x = np.cos(np.pi * (j + 0.5) / n_nodes)
    to_coeff = 2.0 / n_nodes * np.cos(np.outer(j, np.pi * (j + 0.5) / n_nodes))
    to_coeff[0] /= 2
    return x, to_coeff


def _clenshaw(coeffs, x):
    """``Σ_m coeffs[m] T_m(x)`` (rows of coefficients), by Clenshaw's recurrence
    (unrolled: as a ``scan`` it cost 25 % more steady-state time in the search)."""
    b1 = b2 = jnp.zeros_like(coeffs[0])
    for c in coeffs[:0:-1]:
        b1, b2 = 2 * x * b1 - b2 + c, b1
    return x * b1 - b2 + coeffs[0]


def speed_polynomial(system, wing, modes, lo, hi=None, degree=None):
    """Chebyshev coefficients in U ∈ [lo, hi] of the balanced characteristic polynomial.

    ``system(wing, U, modes)`` is the quasi-steady :class:`~aerojax.model.assembly.ModalSystem`
    (constant mass, ``C`` linear and ``K`` quadratic in U); ``degree`` bounds the degree
    in U (default: the number of states n, true for any such system). With one speed
    argument the interval is [0, lo]. Returns ``(coeffs, r)``: ``coeffs[m]`` multiplies
    ``T_m((2U − lo − hi)/(hi − lo))``, shape ``(degree + 1, n + 1)`` (m, power); ``r`` is
    the frequency scale [rad/s] (``s = λ/r``). The fit is exact in exact arithmetic; in
    floating point its error is relative to the coefficients' size on the interval, which
    is why the search fits one interval at a time (:func:`routh_search`).
    """
    lo, hi = (0.0, lo) if hi is None else (lo, hi)
    still = system(wing, 0.0, modes)
    inverse_mass = spd_inverse(still.mass)
    r = _frequency_scale(still, inverse_mass)
    states = 2 * still.mass.shape[0]
    x, to_coeff = _chebyshev((states if degree is None else min(degree, states)) + 1)

    def at(u):
        return characteristic_polynomial(
            _balanced_companion(system(wing, u, modes), inverse_mass, r))

    values = jax.vmap(at)(lo + (hi - lo) * (1 + jnp.asarray(x)) / 2)
    return jnp.asarray(to_coeff) @ values, r


def _hermite_dips(u, h, dh, near=0.0):
    """Intervals whose ends have the same sign of h but whose cubic Hermite interpolant
    of h comes within ``near`` × the larger end value of zero, or crosses it (a hump
    crossing between samples) → ``(dip, U at the cubic's extremum)``."""
    du = u[1:] - u[:-1]
    sign = jnp.where(h[:-1] >= 0, 1.0, -1.0)  # reflect so that both ends are positive
    h0, h1, m0, m1 = sign * h[:-1], sign * h[1:], sign * dh[:-1] * du, sign * dh[1:] * du
    # p(t) = h0 + m0 t + c2 t² + c3 t³ on t ∈ [0, 1]; stationary where p'(t) = 0
    c2 = 3 * (h1 - h0) - 2 * m0 - m1
    c3 = 2 * (h0 - h1) + m0 + m1
    disc = c2 ** 2 - 3 * c3 * m0
    root = jnp.sqrt(jnp.maximum(disc, 0.0))
    linear = jnp.abs(c3) < 1e-12 * (jnp.abs(c2) + jnp.abs(m0) + 1e-300)
    t_lin = -m0 / jnp.where(c2 == 0, 1.0, 2 * c2)
    safe_c3 = jnp.where(linear, 1.0, c3)
    ts = [jnp.where(linear, t_lin, (-c2 + root) / (3 * safe_c3)),
          jnp.where(linear, t_lin, (-c2 - root) / (3 * safe_c3))]

    def value(t):
        inside = (t > 0) & (t < 1) & (disc >= 0)
        return jnp.where(inside, h0 + m0 * t + c2 * t ** 2 + c3 * t ** 3, jnp.inf)

    v1, v2 = value(ts[0]), value(ts[1])
    t_min = jnp.where(v1 <= v2, ts[0], ts[1])
    low = jnp.minimum(jnp.minimum(v1, v2), jnp.minimum(h0, h1))
    dip = (h0 > 0) & (h1 > 0) & (low <= near * jnp.maximum(h0, h1))
    return dip, u[:-1] + jnp.clip(t_min, 0.0, 1.0) * du


#: The first search interval is [0, FIRST_SEGMENT · U_ref] (U_ref: the model's
#: ``reference_speed()``); each later one is twice as long as all before it together
#: ([S, 2S]), up to u_max. Each has its own polynomial fit, so that the fit's rounding is
#: relative to the coefficients' size on that interval, not on the whole range.
FIRST_SEGMENT = 2.0
#: The lowest speed searched, in multiples of U_ref: the search starts there whatever
#: u_max is (below it, a wing whose structure is undamped is neutrally stable).
START = 1e-4
#: Geometrically spaced samples from START·U_ref to the first linear sample.
_LOW_SAMPLES = 8
#: Most search intervals (the last ends at FIRST_SEGMENT·2^(_MAX_SEGMENTS−1)·U_ref).
_MAX_SEGMENTS = 40


def search_range_start(u_ref, u_max):
    """The lowest speed the searches sample [m/s]: START·U_ref (at most u_max/2)."""
    return jnp.minimum(START * u_ref, 0.5 * u_max)


def segment_speeds(u_ref, u_max, j, lo, hi, n_grid: int):
    """The ``_LOW_SAMPLES + n_grid`` sample speeds of search interval ``j`` = [lo, hi]: the
    first interval starts with geometric samples from :func:`search_range_start`, the
    others are evenly spaced from ``lo``."""
    start = search_range_start(u_ref, u_max)
    step = (hi - start) / n_grid
    low = jnp.geomspace(start, start + step, _LOW_SAMPLES + 1)[:-1]
    first = jnp.concatenate([low, jnp.linspace(start + step, hi, n_grid)])
    later = jnp.linspace(lo, hi, _LOW_SAMPLES + n_grid)
    return jnp.where(j == 0, first, later)


def _refine(evaluate, lo, hi, at_lo, at_hi, q_lo, rtol, max_iter: int = 100):
    """The speed in [lo, hi] where Q first exceeds ``q_lo`` (Q(lo) = q_lo < Q(hi)), to
    ``rtol``: Illinois steps on h, the bracket kept by Q, bisection where the secant
    leaves the bracket (h may change sign through a pole instead of a zero).

    ``evaluate(U) -> (h, Q, …)``; ``at_lo``, ``at_hi``: it at the ends (the caller has
    them). Returns ``(U, converged, evaluate at the final bracket's ends)``; one
    ``evaluate`` in the loop body is the only one compiled here."""

    def cond(state):
        a, b, *_, it = state
        return (b - a > rtol * b) & (it < max_iter)

    def body(state):
        a, b, fa, fb, at_a, at_b, side, checked, it = state
        c = (a * fb - b * fa) / (fb - fa)
        width = b - a
        inside = jnp.isfinite(c) & (c > a) & (c < b)
        # every 4th step, bisect unless the last three shrank the bracket 8-fold (a pole
        # of h can slow the secant; bisecting regardless took 24 steps instead of ~8)
        check = it % 4 == 3
        slow = check & (width > 0.125 * checked)
        c = jnp.where(inside & ~slow, c, 0.5 * (a + b))
        at_c = evaluate(c)
        fc, qc = at_c[0], at_c[1]
        above = qc > q_lo  # c replaces b
        new_a, new_b = jnp.where(above, a, c), jnp.where(above, c, b)
        # Illinois: halve the value of the end kept twice in a row
        new_fa = jnp.where(above, jnp.where(side == 1, fa / 2, fa), fc)
        new_fb = jnp.where(above, fc, jnp.where(side == -1, fb / 2, fb))
        keep = jax.tree_util.tree_map(lambda x, y: jnp.where(above, x, y), at_a, at_c)
        move = jax.tree_util.tree_map(lambda x, y: jnp.where(above, x, y), at_c, at_b)
        return (new_a, new_b, new_fa, new_fb, keep, move, jnp.where(above, 1, -1),
                jnp.where(check, new_b - new_a, checked), it + 1)

    a, b, _, _, at_a, at_b, *_ = jax.lax.while_loop(
        cond, body, (lo, hi, at_lo[0], at_hi[0], at_lo, at_hi, jnp.array(0), hi - lo,
                     jnp.array(0)))
    # the secant point of the final bracket, where h changes sign there (far inside rtol)
    fa, fb = at_a[0], at_b[0]
    c = (a * fb - b * fa) / (fb - fa)
    c = jnp.where(jnp.isfinite(c) & (c >= a) & (c <= b) & (fa * fb < 0), c, b)
    return c, b - a <= rtol * b, (at_a, at_b)


def _segment_search(margin_of, speeds, rtol):
    """The first Hopf crossing among ``speeds`` (one interval's samples): Q rising
    between samples, or a dip of h between two samples with the same Q (a hump),
    resampled and refined → ``(found, root, ω²_scaled, converged, Q at the first
    sample)``. A rise of Q at a real pair (a second divergence: ω² < 0) is passed over."""
    n_s = speeds.shape[0]
    evaluate = jax.vmap(margin_of)
    h, dh, q, *_ = evaluate(speeds)
    rises = q[1:] > q[:-1]
    # between samples, look closer wherever the cubic comes near zero: a hump can hide
    # between two samples whose cubic stays (just) positive
    dip, _ = _hermite_dips(speeds, h, dh, near=_NEAR_DIP)
    candidate = rises | (dip & (q[1:] == q[:-1]))
    index = jnp.arange(n_s - 1)
    sub_index = jnp.arange(_SUBDIVISIONS)

    def body(carry):
        first, sub_first, floor, _, root, omega2, converged, count = carry
        open_ = candidate & (index >= first)
        i = jnp.argmax(open_)
        # resample the candidate interval (from ``floor``, past a real pair passed over in
        # it): the first crossing in it (an interval may hold several roots; refining the
        # whole interval would find any one of them)
        sub = jnp.linspace(jnp.maximum(speeds[i], floor), speeds[i + 1], _SUBDIVISIONS + 1)
        at_sub = evaluate(sub)
        h_sub, dh_sub, q_sub = at_sub[:3]
        sub_rise = q_sub[1:] > q_sub[:-1]
        sub_dip, sub_at = _hermite_dips(sub, h_sub, dh_sub)
        sub_dip = sub_dip & (q_sub[1:] == q_sub[:-1])
        sub_open = (sub_rise | sub_dip) & (sub_index >= sub_first)
        j = jnp.argmax(sub_open)
        lo, hi = sub[j], sub[j + 1]
        # a dip: bracket [lo, bottom] when Q at its bottom (the cubic's extremum; the
        # resampled interval is short enough for the cubic) is really higher
        bottom = sub_at[j]
        hi = jnp.where(sub_rise[j], hi, bottom)
        q_lo = q_sub[j]
        at_lo = tuple(x[j] for k, x in enumerate(at_sub) if k != 1)  # (h, Q, a_n, ω²)
        at_hi = margin_of.values(hi)
        bracketed = open_[i] & sub_open[j] & (at_hi[1] > q_lo)
        at_hi = jax.tree_util.tree_map(lambda x, y: jnp.where(bracketed, x, y), at_hi, at_lo)
        got, ok, (at_a, at_b) = _refine(margin_of.values, lo, jnp.where(bracketed, hi, lo), at_lo,
                                        at_hi, q_lo, rtol)
        got_omega2 = at_b[3]  # the auxiliary row's ω² within rtol of the crossing
        # ±iω, not a real root through 0 (a second divergence: a_n changes sign there)
        accept = bracketed & (jnp.sign(at_a[2]) == jnp.sign(at_b[2]))
        passed_over = bracketed & ~accept  # a real pair: look on from just past it
        more_here = sub_open[j] & jnp.any(sub_open & (sub_index > j))
        next_first = jnp.where(~open_[i], n_s, jnp.where(passed_over | more_here, i, i + 1))
        next_sub = jnp.where(~passed_over & more_here, j + 1, 0)
        next_floor = jnp.where(passed_over, got * (1 + 1e-9), floor)
        return (next_first, next_sub, next_floor, accept, jnp.where(accept, got, root),
                jnp.where(accept, got_omega2, omega2),
                jnp.where(accept, ok, converged), count + 1)

    def cond(carry):
        first, _, _, accepted, *_, count = carry
        return ~accepted & (first < n_s - 1) & (count < _MAX_CANDIDATES)

    init = (jnp.array(0), jnp.array(0), speeds[0], jnp.array(False), speeds[-1],
            jnp.array(0.0), jnp.array(False), jnp.array(0))
    _, _, _, found, root, omega2, converged, _ = jax.lax.while_loop(cond, body, init)
    return found, root, omega2, converged, q[0]


class _SegmentMargin:
    """``U ↦ (h, dh/dU, Q, a_n, ω²)`` (:func:`_margin_and_slope`) on one search
    interval's polynomial fit; :meth:`values` without the slope."""

    def __init__(self, coeffs, lo, hi):
        self.coeffs, self.lo, self.hi = coeffs, lo, hi

    def _x(self, u):
        return (2 * u - self.lo - self.hi) / (self.hi - self.lo)

    def __call__(self, u):
        return _margin_and_slope(*jax.jvp(lambda v: _clenshaw(self.coeffs, self._x(v)),
                                          (u,), (jnp.ones_like(u),)))

    def values(self, u):
        """``(h, Q, a_n, ω²)`` at ``u``: the margin without its slope."""
        return _margin_values(_clenshaw(self.coeffs, self._x(u)))


def crossing_omega2(coefficients, omega2_guess, n_samples: int = 160):
    """``ω²`` of the imaginary pair ``±iω`` of a real polynomial (highest power first) at
    a Hopf point: the positive root ``w`` of ``E(w) = Re p(i√w)`` where
    ``O(w) = Im p(i√w)/√w`` also vanishes (relative to its terms' size).

    The auxiliary row of the Routh table gives ω² directly (``omega2_guess``) where the
    table is regular; where it degenerates (the crossing mode nearly decoupled, another
    Hurwitz determinant vanishing with Δ_{n−1}) that row belongs to another pair. Here
    E's sign changes on a log grid of ``n_samples`` values of ``w`` in [1e-8, 1e8]
    (scaled units: the balanced ``s = λ/r``), each refined by Illinois steps; the root
    where ``O`` is smallest competes with the guess: the one with the smaller relative
    ``|p(iω)|`` is returned."""
    b = coefficients[::-1]  # ascending powers of s
    signs = (-1.0) ** np.arange((b.shape[0] + 1) // 2)
    even, odd = b[0::2] * signs[: b[0::2].shape[0]], b[1::2] * signs[: b[1::2].shape[0]]

    def poly(c, w):
        return (jnp.polyval(c[::-1], w, unroll=1),
                jnp.polyval(jnp.abs(c[::-1]), jnp.abs(w), unroll=1))

    def misfit(w):
        (e, e_size), (o, o_size) = poly(even, w), poly(odd, w)
        return jnp.abs(e) / e_size + jnp.abs(o) / o_size

    log_w = jnp.linspace(-8.0, 8.0, n_samples)
    w = 10.0 ** log_w
    e = jax.vmap(lambda x: poly(even, x)[0])(w)
    change = jnp.sign(e[1:]) != jnp.sign(e[:-1])
    # E has at most deg E real roots, so only the first brackets holding a sign change
    # need refining (a few more allow for rounding's spurious pairs): refining all
    # n_samples − 1 brackets cost a sixth of the whole search (Fig. 33(a))
    n_brackets = even.shape[0] + _SPARE_BRACKETS
    (pick,) = jnp.nonzero(change, size=n_brackets, fill_value=0)
    held = jnp.arange(n_brackets) < jnp.sum(change)

    def illinois_step(_, bounds):  # the brackets of E at once, on w
        a, b, fa, fb = bounds
        c = (a * fb - b * fa) / (fb - fa)
        c = jnp.where(jnp.isfinite(c) & (c > a) & (c < b), c, 0.5 * (a + b))
        fc = jax.vmap(lambda x: poly(even, x)[0])(c)
        left = jnp.sign(fc) == jnp.sign(fa)
        return (jnp.where(left, c, a), jnp.where(left, b, c),
                jnp.where(left, fc, fa), jnp.where(left, fb / 2, fc))

    lo, hi, f_lo, f_hi = jax.lax.fori_loop(0, 24, illinois_step,
                                           (w[pick], w[pick + 1], e[pick], e[pick + 1]))
    roots = jnp.where(jnp.abs(f_lo) < jnp.abs(f_hi), lo, hi)
    fits = jnp.where(held, jax.vmap(misfit)(roots), jnp.inf)
    found = roots[jnp.argmin(fits)]
    guess_ok = omega2_guess > 0
    use_found = jnp.any(change) & (~guess_ok | (misfit(found) < misfit(
        jnp.where(guess_ok, omega2_guess, 1.0))))
    return jnp.where(use_found, found, omega2_guess)


def routh_search(system, wing, modes, u_ref, u_max, n_grid: int, rtol, *, degree=None):
    """First flutter (Hopf) crossing in [START·U_ref, u_max] → ``(root, status, ω)``.

    The range is searched one interval at a time ([0, 2U_ref], then doubling; see
    :data:`FIRST_SEGMENT`), each with its own polynomial fit and ``_LOW_SAMPLES + n_grid``
    Routh samples, stopping at the first interval that holds a crossing, so the answer
    does not depend on u_max beyond it. ``status``: :func:`aerojax.core.root.search_status`.
    ``ω`` [rad/s] is the crossing frequency from the auxiliary polynomial. ``degree``: as
    for :func:`speed_polynomial`.
    """
    first_hi = jnp.minimum(u_max, FIRST_SEGMENT * u_ref)

    def cond(carry):
        j, lo, _, found, unstable, *_ = carry
        return ~found & ~unstable & (lo < u_max) & (j < _MAX_SEGMENTS)

    def body(carry):
        j, lo, hi, *_ = carry
        coeffs, r = speed_polynomial(system, wing, modes, lo, hi, degree)
        speeds = segment_speeds(u_ref, u_max, j, lo, hi, n_grid)
        margin_of = _SegmentMargin(coeffs, lo, hi)
        found, root, omega2, converged, q_first = _segment_search(margin_of, speeds, rtol)
        omega2 = crossing_omega2(_clenshaw(coeffs, margin_of._x(root)), omega2)
        unstable = (j == 0) & (q_first > 0)
        return (j + 1, hi, jnp.minimum(2 * hi, u_max), found, unstable, root,
                r * jnp.sqrt(jnp.maximum(omega2, 0.0)), converged)

    init = (jnp.array(0), jnp.zeros_like(u_max), first_hi, jnp.array(False),
            jnp.array(False), u_max, jnp.zeros_like(u_max), jnp.array(False))
    *_, found, unstable, root, omega, converged = jax.lax.while_loop(cond, body, init)
    return root, search_status(unstable, found, converged), omega


def divergence_polynomial(stiffness, wing, modes, scale):
    """``U ↦ −det(K₀⁻¹K(U))`` (negative below the first divergence speed) as a polynomial.

    With ``K(U) = K₀ + U²K₁``, ``det(K₀⁻¹K(U)) = det(I + x B)`` with ``x = (U/scale)²``
    and ``B = scale² K₀⁻¹K₁``: the polynomial ``Σ e_k(B) xᵏ`` whose coefficients are those
    of the characteristic polynomial of ``−B``. One small pure-JAX characteristic
    polynomial replaces a determinant per speed. ``stiffness(wing, U, modes)`` gives K(U);
    ``scale`` [m/s] is a speed of the order of the answer (the reference speed).
    """
    k0 = stiffness(wing, 0.0, modes)
    k1 = stiffness(wing, 1.0, modes) - k0
    e = characteristic_polynomial(-(scale ** 2) * (spd_inverse(k0) @ k1))
    return lambda u: -jnp.polyval(e[::-1], (u / scale) ** 2)  # Σ e_k x^k: e_k at x^k


def all_segment_speeds(u_ref, u_max, n_grid: int, count: int):
    """The sample speeds of the first ``count`` search intervals (:func:`segment_speeds`),
    clipped to u_max: a static set of speeds independent of u_max below it."""
    his = jnp.minimum(FIRST_SEGMENT * u_ref * 2.0 ** jnp.arange(count), u_max)
    los = jnp.concatenate([jnp.zeros(1), his[:-1]])
    speeds = jax.vmap(lambda j, lo, hi: segment_speeds(u_ref, u_max, j, lo, hi, n_grid))(
        jnp.arange(count), los, his)
    return jnp.minimum(speeds.reshape(-1), u_max)


def crossing_eigenpair(system, wing, speed, modes, shift=None):
    """The eigenvalue on (or nearest) the imaginary axis at a flutter crossing and its
    state-space eigenvector, in pure JAX and differentiable
    (:func:`aerojax.core.implicit.eigenpair_near`). The shift ``iω`` [1/s] is the search's
    crossing frequency, or else comes from the Routh auxiliary polynomial at ``speed``;
    no full eigen-decomposition is needed."""
    current = system(wing, speed, modes)
    inverse_mass = spd_inverse(current.mass)  # M does not depend on U
    if shift is None:
        still = system(wing, 0.0, modes)
        r = jax.lax.stop_gradient(_frequency_scale(still, inverse_mass))
        balanced = jax.lax.stop_gradient(_balanced_companion(current, inverse_mass, r))
        _, omega2 = routh_margin(characteristic_polynomial(balanced))
        shift = 1j * r * jnp.sqrt(jnp.maximum(omega2, 0.0))
    return eigenpair_near(_balanced_companion(current, inverse_mass, 1.0), shift)
