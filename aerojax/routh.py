"""Flutter search by the Routh–Hurwitz criterion, with no eigenvalue decomposition
(MODEL.md §7; the paper's §3.1).

For the quasi-steady model ``A(U) = [[0, I], [−M⁻¹K(U), −M⁻¹C(U)]]`` with
``K = K₀ + U²K₁`` and ``C = C₀ + U C₁``, the coefficient ``a_k(U)`` of ``s^(n−k)`` in the
characteristic polynomial ``det(sI − A(U))`` is a polynomial in U of degree ≤ k (each
entry of ``A`` is homogeneous of degree ≤ 1 in (s, U) after the companion scaling), and
of degree ≤ ``n_w + 2n_θ`` for strip theory, where U² multiplies only the pitch angle
(:func:`aerojax.unsteady.speed_degree`). So that many + 1 characteristic polynomials at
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

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from ._dense import spd_inverse
from ._implicit import eigenpair_near
from ._root import Bracket, illinois, search_status
from .stability import companion

#: Resampling of a candidate interval before refinement.
_SUBDIVISIONS = 8
#: Most candidate crossings examined (spurious real pairs, dips that stay positive).
_MAX_CANDIDATES = 16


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
    unrolled into n(n+1)/2 fused vector updates (the matrices are small).
    """
    h = hessenberg(a)
    n = h.shape[-1]
    p = [jnp.zeros(n + 1, dtype=h.dtype).at[0].set(1.0)]  # p_i, ascending powers
    products = []  # products[j] = h[i, i−1] ⋯ h[j+1, j]
    for i in range(n):
        products = [q * h[i, i - 1] for q in products] + [1.0]
        new = jnp.roll(p[i], 1)  # s p_i
        for j in range(i + 1):
            new = new - (h[j, i] * products[j]) * p[j]
        p.append(new)
    return p[n][::-1]


def _routh_table(coefficients):
    """First column of the Routh table of a real polynomial (highest power first) and
    its row ``n − 2`` (the auxiliary row ``c s² + d``), unrolled on scalars: row k is
    ``r_k[j] = r_{k−2}[j+1] − (r_{k−2}[0]/r_{k−1}[0]) r_{k−1}[j+1]``."""
    n = coefficients.shape[0] - 1
    rows = [[coefficients[i] for i in range(0, n + 1, 2)],
            [coefficients[i] for i in range(1, n + 1, 2)]]
    for _ in range(2, n + 1):
        before, last = rows[-2], rows[-1]
        ratio = before[0] / last[0]
        rows.append([before[j + 1] - ratio * (last[j + 1] if j + 1 < len(last) else 0.0)
                     for j in range(len(before) - 1)])
    return jnp.stack([row[0] for row in rows]), jnp.stack(rows[n - 2])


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


def _margin_and_slope(coefficients, d_coefficients):
    """``(h, dh, stable)``: the margin of :func:`routh_margin`, its derivative along the
    coefficients' tangent, and Routh's criterion, from one table (forward mode)."""
    (lead, _), (d_lead, _) = jax.jvp(_routh_table, (coefficients,), (d_coefficients,))
    sign = _hurwitz_sign(lead)
    return sign * lead[-2], sign * d_lead[-2], jnp.all(lead > 0)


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


def _chebyshev_basis(x, n_terms: int):
    """``T_m(x)`` and ``T_m'(x)`` at the points ``x`` (numpy), m < n_terms."""
    x = np.asarray(x, dtype=float)
    t = [np.ones_like(x), x]
    dt = [np.zeros_like(x), np.ones_like(x)]
    for m in range(2, n_terms):
        t.append(2 * x * t[m - 1] - t[m - 2])
        dt.append(2 * t[m - 1] + 2 * x * dt[m - 1] - dt[m - 2])
    return np.stack(t[:n_terms], -1), np.stack(dt[:n_terms], -1)


def _clenshaw(coeffs, x):
    """``Σ_m coeffs[m] T_m(x)`` (rows of coefficients), by Clenshaw's recurrence."""
    b1 = b2 = jnp.zeros_like(coeffs[0])
    for c in coeffs[:0:-1]:
        b1, b2 = 2 * x * b1 - b2 + c, b1
    return x * b1 - b2 + coeffs[0]


def speed_polynomial(system, wing, modes, u_max, degree=None):
    """Chebyshev coefficients in U ∈ [0, u_max] of the balanced characteristic polynomial.

    ``system(wing, U, modes)`` is the quasi-steady :class:`~aerojax.assembly.ModalSystem`
    (constant mass, ``C`` linear and ``K`` quadratic in U); ``degree`` bounds the degree
    in U (default: the number of states n, true for any such system). Returns
    ``(coeffs, r)``: ``coeffs[m]`` multiplies ``T_m(2U/u_max − 1)``, shape
    ``(degree + 1, n + 1)`` (m, power); ``r`` is the frequency scale [rad/s] (``s = λ/r``).
    """
    still = system(wing, 0.0, modes)
    inverse_mass = spd_inverse(still.mass)
    r = _frequency_scale(still, inverse_mass)
    states = 2 * still.mass.shape[0]
    x, to_coeff = _chebyshev((states if degree is None else min(degree, states)) + 1)

    def at(u):
        return characteristic_polynomial(
            _balanced_companion(system(wing, u, modes), inverse_mass, r))

    values = jax.vmap(at)(u_max * (1 + jnp.asarray(x)) / 2)
    return jnp.asarray(to_coeff) @ values, r


def _margin(coeffs, u_max, u):
    """``h(U)`` (> 0 stable) and ``ω²`` (scaled) at one speed."""
    return routh_margin(_clenshaw(coeffs, 2 * u / u_max - 1))


def _hermite_dips(u, h, dh):
    """Intervals whose ends are both stable but whose cubic Hermite interpolant of h
    dips below zero (a hump crossing between samples) → ``(dip, U at the cubic's
    minimum)``."""
    du = u[1:] - u[:-1]
    h0, h1, m0, m1 = h[:-1], h[1:], dh[:-1] * du, dh[1:] * du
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
    dip = (h0 > 0) & (h1 > 0) & (jnp.minimum(v1, v2) <= 0.0)
    return dip, u[:-1] + jnp.clip(t_min, 0.0, 1.0) * du


def routh_search(system, wing, modes, u_max, n_grid: int, rtol, *, start: float,
                 degree=None):
    """First flutter (Hopf) crossing in [start·u_max, u_max] → ``(root, status, ω)``.

    ``status``: :func:`aerojax._root.search_status`. ``ω`` [rad/s] is the crossing
    frequency from the auxiliary polynomial. ``degree``: as for :func:`speed_polynomial`.
    """
    coeffs, r = speed_polynomial(system, wing, modes, u_max, degree)
    margin = partial(_margin, coeffs, u_max)
    h_of = lambda u: margin(u)[0]  # noqa: E731
    x = np.linspace(2 * start - 1, 1, n_grid)
    basis, d_basis = _chebyshev_basis(x, coeffs.shape[0])
    grid = u_max * (1 + jnp.asarray(x)) / 2
    h, dh, stable = jax.vmap(_margin_and_slope)(
        jnp.asarray(basis) @ coeffs, (2 / u_max) * jnp.asarray(d_basis) @ coeffs)
    crossing = (h[:-1] > 0) & (h[1:] <= 0)
    dip, dip_at = _hermite_dips(grid, h, dh)
    candidate = crossing | dip
    index = jnp.arange(n_grid - 1)

    def sampled(u):  # (h, dh/dU) at the speeds u
        def at(u):
            return _margin_and_slope(*jax.jvp(
                lambda u: _clenshaw(coeffs, 2 * u / u_max - 1), (u,), (jnp.ones_like(u),)))

        return jax.vmap(at)(u)[:2]

    def body(carry):
        first, sub_first, _, root, omega2, converged, count = carry
        open_ = candidate & (index >= first)
        i = jnp.argmax(open_)
        # resample the candidate interval: the first crossing in it (an interval may hold
        # several roots; Illinois alone would find any one of them)
        sub = jnp.linspace(grid[i], grid[i + 1], _SUBDIVISIONS + 1)
        h_sub, dh_sub = sampled(sub)
        sub_crossing = (h_sub[:-1] > 0) & (h_sub[1:] <= 0)
        sub_dip, sub_at = _hermite_dips(sub, h_sub, dh_sub)
        sub_open = (sub_crossing | sub_dip) & (jnp.arange(_SUBDIVISIONS) >= sub_first)
        j = jnp.argmax(sub_open)
        lo, hi, h_lo, h_hi = sub[j], sub[j + 1], h_sub[j], h_sub[j + 1]
        # a dip: bracket [lo, bottom] when its bottom (the cubic's minimum; the
        # resampled interval is short enough for the cubic) is really unstable
        bottom = sub_at[j]
        h_bottom = h_of(bottom)
        hi = jnp.where(sub_crossing[j], hi, bottom)
        h_hi = jnp.where(sub_crossing[j], h_hi, h_bottom)
        bracketed = open_[i] & sub_open[j] & (h_hi <= 0)
        refined = illinois(lambda u: -h_of(u),
                           Bracket(lo, hi, -h_lo, -h_hi, bracketed, False), rtol=rtol)
        root_omega2 = margin(refined.root)[1]
        accept = bracketed & (root_omega2 > 0)  # ±iω, not a real pair
        more_here = sub_open[j] & jnp.any(sub_open & (jnp.arange(_SUBDIVISIONS) > j))
        next_first = jnp.where(~open_[i], n_grid, jnp.where(more_here, i, i + 1))
        next_sub = jnp.where(more_here, j + 1, 0)
        return (next_first, next_sub, accept, jnp.where(accept, refined.root, root),
                jnp.where(accept, root_omega2, omega2),
                jnp.where(accept, refined.converged, converged), count + 1)

    def cond(carry):
        first, _, accepted, *_, count = carry
        return ~accepted & (first < n_grid - 1) & (count < _MAX_CANDIDATES)

    init = (jnp.array(0), jnp.array(0), jnp.array(False), grid[-1], jnp.array(0.0),
            jnp.array(False), jnp.array(0))
    _, _, found, root, omega2, converged, _ = jax.lax.while_loop(cond, body, init)
    omega = r * jnp.sqrt(jnp.maximum(omega2, 0.0))
    return root, search_status(~stable[0], found, converged), omega


def divergence_polynomial(stiffness, wing, modes, u_max):
    """``U ↦ −det(K₀⁻¹K(U))`` (negative below the first divergence speed) as a polynomial.

    With ``K(U) = K₀ + U²K₁``, ``det(K₀⁻¹K(U)) = det(I + x B)`` with ``x = (U/u_max)²``
    and ``B = u_max² K₀⁻¹K₁``: the polynomial ``Σ e_k(B) xᵏ`` whose coefficients are those
    of the characteristic polynomial of ``−B``. One small pure-JAX characteristic
    polynomial replaces a determinant per speed. ``stiffness(wing, U, modes)`` gives K(U).
    """
    k0 = stiffness(wing, 0.0, modes)
    k1 = stiffness(wing, 1.0, modes) - k0
    e = characteristic_polynomial(-(u_max ** 2) * (spd_inverse(k0) @ k1))
    return lambda u: -jnp.polyval(e[::-1], (u / u_max) ** 2)  # Σ e_k x^k: e_k at x^k


def crossing_eigenpair(system, wing, speed, modes, shift=None):
    """The eigenvalue on (or nearest) the imaginary axis at a flutter crossing and its
    state-space eigenvector, in pure JAX and differentiable
    (:func:`aerojax._implicit.eigenpair_near`). The shift ``iω`` [1/s] is the search's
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
