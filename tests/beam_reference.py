"""Independent finite-element and closed-form reference for cantilever beam vibration.

numpy/scipy only; nothing here imports aerojax, so aerojax's structural model can be compared
against it. The beam is straight, clamped at the root ``y = 0`` and free at the tip ``y = L``;
the problem is linear, undamped and in vacuum. Unknowns:

* flap deflection ``w(y)`` [m], positive down;
* twist ``θ(y)`` [rad], nose up, about the elastic axis;
* lag (in-plane) deflection ``v(y)`` [m], positive aft.

Energies (distributed properties are functions of ``y``)::

    T = ½∫(m ẇ² + 2 s ẇ θ̇ + i_theta θ̇²) dy + ½∫ m v̇² dy + Σ T_point
    V = ½∫(ei_flap w''² + gj θ'² + ei_lag v''²) dy

with ``m`` [kg/m], static moment ``s = m·e`` [kg] (``e`` = centre of mass aft of the elastic
axis [m]), ``i_theta`` [kg·m] about the elastic axis, ``ei_flap``, ``ei_lag``, ``gj`` [N·m²].
A point mass at station ``y_p`` adds::

    T_point = ½M(ẇ + dy·ẇ' + dx·θ̇)² + ½M(v̇ + dy·v̇')² + ½ i_pitch θ̇² + ½ i_flap ẇ'² + ½ i_lag v̇'²

(all fields evaluated at ``y_p``). Flap and torsion are coupled through ``s`` and through the
chordwise offsets ``dx`` of point masses; lag is uncoupled from both.

Contents:

* :func:`fe_frequencies` — finite elements: Hermite cubic elements for ``w`` and ``v``,
  quadratic (3-node) Lagrange elements for ``θ``, consistent matrices by 6-point
  Gauss–Legendre quadrature per element. The stiffness is kept in factored form
  ``K = Gᵀ G`` (``G``: nodal DOFs → element strain coordinates) and the frequencies come
  from the dominant eigenvalues of the flexibility operator ``G⁻ᵀ M G⁻¹``, which keeps
  every frequency accurate to ~1e-11 relative at any mesh size. A plain
  ``scipy.linalg.eigh(K, M)`` loses about ε·λ_max/λ_min — 1e-4 relative on the first flap
  frequency at 400 elements — so it is not used.
* :func:`tip_mass_flap_betas` — closed-form roots for a uniform cantilever with a tip mass.
* :func:`tip_inertia_torsion_betas` — closed-form roots for a uniform shaft with a tip disc.

Run ``python tests/beam_reference.py`` for a self-check of the finite elements against the
closed forms.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.sparse
import scipy.sparse.linalg

__all__ = [
    "PointMass",
    "fe_frequencies",
    "tip_mass_flap_betas",
    "tip_inertia_torsion_betas",
]

#: Gauss–Legendre points per element (exact for polynomial integrands of degree ≤ 11).
N_GAUSS = 6
#: Relative tolerance [-] (of the beam length) under which two mesh stations are merged.
STATION_TOL = 1e-12
#: Subspace iteration: residual ‖F x − μ x‖ per wanted mode, relative to the largest μ.
SUBSPACE_TOL = 1e-12
MAX_SUBSPACE_ITERATIONS = 1000
#: Flexibility eigenvalues below this fraction of the largest are treated as 0 (ω = inf).
NULL_MU = 1e-13

Property = Callable[[np.ndarray], Any]


@dataclasses.dataclass(frozen=True)
class PointMass:
    """A concentrated mass attached to the beam.

    Attributes:
        y_p: station along the span [m], ``0 < y_p ≤ L``.
        mass: mass ``M`` [kg].
        dx: chordwise offset of its centre of mass aft of the elastic axis [m].
        dy: spanwise rigid arm outboard of the station [m].
        i_pitch: pitch inertia about its own centre of mass [kg·m²] (multiplies θ̇²).
        i_flap: flap-rotation inertia [kg·m²] (multiplies ẇ'²).
        i_lag: lag-rotation inertia [kg·m²] (multiplies v̇'²).
    """

    y_p: float
    mass: float = 0.0
    dx: float = 0.0
    dy: float = 0.0
    i_pitch: float = 0.0
    i_flap: float = 0.0
    i_lag: float = 0.0


_ALIASES = {
    "y_p": ("y_p", "y", "station"),
    "mass": ("mass", "M", "m"),
    "dx": ("dx",),
    "dy": ("dy",),
    "i_pitch": ("i_pitch",),
    "i_flap": ("i_flap",),
    "i_lag": ("i_lag",),
}


def _as_point_mass(pm: PointMass | Mapping[str, float] | Any) -> PointMass:
    """Normalise a dict (keys as :class:`PointMass`, ``y``/``M`` accepted) or object."""
    if isinstance(pm, PointMass):
        return pm
    values = {}
    for field, names in _ALIASES.items():
        for name in names:
            if isinstance(pm, Mapping) and name in pm:
                values[field] = float(pm[name])
                break
            if not isinstance(pm, Mapping) and hasattr(pm, name):
                values[field] = float(getattr(pm, name))
                break
    if "y_p" not in values:
        raise ValueError(f"point mass without a station (y_p): {pm!r}")
    return PointMass(**values)


def _evaluate(prop: Property, y: np.ndarray) -> np.ndarray:
    """Evaluate a distributed property at the points ``y`` [m]; scalars are broadcast."""
    return np.broadcast_to(np.asarray(prop(y), dtype=float), y.shape)


def _mesh(length: float, n_elements: int, stations: Iterable[float]) -> np.ndarray:
    """Nodes [m] of a near-uniform mesh on ``[0, length]`` having every station as a node.

    The stations (with ``0`` and ``length``) split the beam into segments; each segment is
    divided into ``ceil(segment / h)`` equal elements, ``h = length / n_elements``. No element
    is longer than ``h``, and none is shorter than necessary (no slivers next to stations).
    """
    tol = STATION_TOL * length
    fixed = [0.0, length]
    for y in stations:
        y = float(y)
        if y < -tol or y > length + tol:
            raise ValueError(f"station {y} outside the beam [0, {length}]")
        fixed.append(min(max(y, 0.0), length))
    fixed = np.sort(np.asarray(fixed))
    fixed = fixed[np.concatenate(([True], np.diff(fixed) > tol))]
    fixed[-1] = length
    h = length / n_elements
    pieces = []
    for a, b in zip(fixed[:-1], fixed[1:], strict=True):
        k = max(1, math.ceil((b - a) / h - 1e-9))
        pieces.append(np.linspace(a, b, k + 1)[:-1])
    pieces.append(np.array([length]))
    return np.concatenate(pieces)


def _hermite(xi: np.ndarray, h: np.ndarray):
    """Hermite cubic shape functions on elements of lengths ``h`` [m] at ``xi`` ∈ [0, 1].

    Local DOFs are ``(w₁, w₁', w₂, w₂')``. Returns ``(N, N_y, N_yy)`` of shape
    ``(n_elements, n_gauss, 4)``: values [-, m], first [1/m, -] and second [1/m², 1/m]
    derivatives with respect to ``y``.
    """
    x = xi[None, :]
    hh = h[:, None]
    n = np.stack([1 - 3 * x**2 + 2 * x**3 + 0 * hh,
                  hh * (x - 2 * x**2 + x**3),
                  3 * x**2 - 2 * x**3 + 0 * hh,
                  hh * (-(x**2) + x**3)], axis=-1)
    n_y = np.stack([(-6 * x + 6 * x**2) / hh,
                    1 - 4 * x + 3 * x**2 + 0 * hh,
                    (6 * x - 6 * x**2) / hh,
                    -2 * x + 3 * x**2 + 0 * hh], axis=-1)
    n_yy = np.stack([(-6 + 12 * x) / hh**2,
                     (-4 + 6 * x) / hh,
                     (6 - 12 * x) / hh**2,
                     (-2 + 6 * x) / hh], axis=-1)
    return n, n_y, n_yy


def _lagrange2(xi: np.ndarray, h: np.ndarray):
    """Quadratic Lagrange shape functions (nodes at ξ = 0, ½, 1) on elements of lengths ``h``.

    Returns ``(L, L_y)`` of shape ``(n_elements, n_gauss, 3)``: values [-] and derivatives
    with respect to ``y`` [1/m].
    """
    x = xi[None, :]
    hh = h[:, None]
    n = np.stack([(1 - x) * (1 - 2 * x) + 0 * hh,
                  4 * x * (1 - x) + 0 * hh,
                  x * (2 * x - 1) + 0 * hh], axis=-1)
    n_y = np.stack([(4 * x - 3) / hh, (4 - 8 * x) / hh, (4 * x - 1) / hh], axis=-1)
    return n, n_y


def _chol2(w: np.ndarray) -> np.ndarray:
    """Lower Cholesky factors of a stack of symmetric positive semi-definite 2×2 matrices."""
    l11 = np.sqrt(np.clip(w[:, 0, 0], 0.0, None))
    l21 = np.divide(w[:, 1, 0], l11, out=np.zeros_like(l11), where=l11 > 0)
    l22 = np.sqrt(np.clip(w[:, 1, 1] - l21**2, 0.0, None))
    out = np.zeros_like(w)
    out[:, 0, 0], out[:, 1, 0], out[:, 1, 1] = l11, l21, l22
    return out


def _lowest_frequencies(g: scipy.sparse.spmatrix, m: scipy.sparse.spmatrix,
                        n_modes: int) -> np.ndarray:
    """Lowest ``n_modes`` natural frequencies [Hz] of ``Gᵀ G φ = ω² M φ``.

    ``G`` (square, invertible: the cantilever is statically determinate) maps nodal DOFs to
    element strain coordinates, so ``K = Gᵀ G``. The frequencies come from the largest
    eigenvalues ``μ = 1/ω²`` of the symmetric positive semi-definite flexibility operator
    ``F = G⁻ᵀ M G⁻¹`` in strain coordinates. Working with ``G`` (condition ~ n²) instead of
    ``K`` (~ n⁴) and with the dominant eigenvalues of ``F`` keeps the relative error of every
    returned frequency near machine precision (a direct ``eigh(K, M)`` loses ~ ε·λ_max/λ_min,
    about 1e-4 at 400 elements). Small systems are solved densely; larger ones by block
    subspace iteration with Rayleigh–Ritz (robust to multiple eigenvalues), each step a
    sparse LU solve, so the cost is linear in the number of DOFs.
    """
    n = g.shape[0]
    k = min(n_modes, n)
    block = min(n, max(2 * k + 8, 24))
    if n <= 4 * block:
        lu = scipy.linalg.lu_factor(g.toarray())
        x = scipy.linalg.lu_solve(lu, m.toarray(), trans=1)  # G⁻ᵀ M
        f = scipy.linalg.lu_solve(lu, x.T, trans=1)  # G⁻ᵀ (G⁻ᵀ M)ᵀ = G⁻ᵀ M G⁻¹
        mu = scipy.linalg.eigh(0.5 * (f + f.T), eigvals_only=True)[::-1][:k]
        return _omega_hz(mu)

    lu = scipy.sparse.linalg.splu(scipy.sparse.csc_matrix(g))
    m_sp = scipy.sparse.csr_matrix(m)

    def apply_f(x: np.ndarray) -> np.ndarray:
        return lu.solve(m_sp @ lu.solve(x), trans="T")

    rng = np.random.default_rng(12345)
    q = np.linalg.qr(rng.standard_normal((n, block)))[0]
    fq = apply_f(q)
    for _ in range(MAX_SUBSPACE_ITERATIONS):
        h = q.T @ fq
        theta, v = np.linalg.eigh(0.5 * (h + h.T))
        theta, v = theta[::-1], v[:, ::-1]
        x, fx = q @ v, fq @ v
        residual = np.linalg.norm(fx[:, :k] - x[:, :k] * theta[:k], axis=0)
        if np.all(residual <= SUBSPACE_TOL * theta[0]):
            return _omega_hz(theta[:k])
        q = np.linalg.qr(fx)[0]
        fq = apply_f(q)
    raise RuntimeError("subspace iteration did not converge")


def _omega_hz(mu: np.ndarray) -> np.ndarray:
    """Frequencies [Hz] from flexibility eigenvalues ``μ = 1/ω²`` [s²], descending.

    Eigenvalues at round-off level (≤ 1e-13 of the largest: directions without inertia,
    e.g. a massless beam carrying a point mass) are returned as ``inf``.
    """
    mu = np.asarray(mu, dtype=float)
    real = mu > NULL_MU * max(float(mu.max(initial=0.0)), 0.0)
    with np.errstate(divide="ignore"):
        return np.where(real, 1.0 / np.sqrt(np.where(real, mu, 1.0)), np.inf) / (2 * math.pi)


def fe_frequencies(
    length: float,
    m: Property,
    s: Property,
    i_theta: Property,
    ei_flap: Property,
    gj: Property,
    ei_lag: Property,
    point_masses: Sequence[PointMass | Mapping[str, float]] = (),
    n_elements: int = 400,
    breakpoints: Sequence[float] = (),
    n_modes: int = 8,
) -> dict[str, np.ndarray]:
    """Natural frequencies of a clamped–free beam by finite elements.

    Args:
        length: beam length ``L`` [m].
        m: mass per length [kg/m], a callable of a numpy array of stations ``y`` [m].
        s: static moment per length ``m·e`` [kg] (``e`` = centre of mass aft of the axis).
        i_theta: torsional inertia per length about the elastic axis [kg·m].
        ei_flap: flap bending stiffness [N·m²].
        gj: torsional stiffness [N·m²].
        ei_lag: lag bending stiffness [N·m²].
        point_masses: :class:`PointMass` instances, or dicts with the same keys
            (``y_p``, ``mass``, ``dx``, ``dy``, ``i_pitch``, ``i_flap``, ``i_lag``; ``y`` and
            ``M`` are accepted as aliases; missing ones are 0).
        n_elements: target number of elements; the mesh is uniform with spacing
            ``L / n_elements`` between consecutive stations (point masses and breakpoints),
            so the element count is at least ``n_elements``.
        breakpoints: stations [m] where properties jump; made into nodes, so that each element
            sees smooth properties and the quadrature is accurate.
        n_modes: number of frequencies returned per problem.

    Returns:
        ``{"flap_torsion": f, "lag": f}``: the lowest ``n_modes`` frequencies [Hz], ascending,
        of the coupled flap–torsion problem and of the lag problem (fewer if the mesh has
        fewer DOFs; ``inf`` for directions without inertia).

    Elements: Hermite cubic (``w, w'`` and ``v, v'``) and quadratic Lagrange for ``θ`` (one
    interior node per element), consistent mass and stiffness by 6-point Gauss–Legendre
    quadrature; flap–torsion coupling is the mass block ``∫ s N_wᵀ N_θ dy``. Root clamped
    (``w = w' = θ = v = v' = 0`` at ``y = 0``). Eigenvalues: see :func:`_lowest_frequencies`
    (dense for small meshes, else sparse LU + block subspace iteration; cost linear in the
    number of elements). Directions without inertia give ``inf``.
    """
    length = float(length)
    if length <= 0 or n_elements < 1 or n_modes < 1:
        raise ValueError("need length > 0, n_elements ≥ 1, n_modes ≥ 1")
    pms = [_as_point_mass(pm) for pm in point_masses]
    for pm in pms:
        if not 0.0 < pm.y_p <= length * (1 + STATION_TOL):
            raise ValueError(f"point mass station {pm.y_p} not in (0, {length}]")
    nodes = _mesh(length, n_elements, [pm.y_p for pm in pms] + [float(b) for b in breakpoints])
    n_el = nodes.size - 1
    h = np.diff(nodes)

    xi_g, wt_g = np.polynomial.legendre.leggauss(N_GAUSS)
    xi_g = 0.5 * (xi_g + 1.0)
    wt_g = 0.5 * wt_g
    y_g = nodes[:-1, None] + h[:, None] * xi_g[None, :]
    jw = h[:, None] * wt_g[None, :]  # dy weights [m], (n_el, n_gauss)

    m_g, s_g, it_g = (_evaluate(f, y_g) for f in (m, s, i_theta))
    eif_g, gj_g, eil_g = (_evaluate(f, y_g) for f in (ei_flap, gj, ei_lag))

    # Slope DOFs are carried as h_ref·w' [m] (and h_ref·v'), which keeps the mass matrix well
    # conditioned; the frequencies do not depend on this choice of units.
    h_ref = length / n_elements
    slope = np.array([1.0, 1.0 / h_ref, 1.0, 1.0 / h_ref])
    nw = _hermite(xi_g, h)[0] * slope
    nt = _lagrange2(xi_g, h)[0]
    ends = np.array([0.0, 1.0])
    curv_ends = _hermite(ends, h)[2] * slope  # w'' at ξ = 0, 1 per local DOF, (n_el, 2, 4)
    twist_ends = _lagrange2(ends, h)[1]  # θ' at ξ = 0, 1 per local DOF, (n_el, 2, 3)

    def integrate(coef, a, b):
        """Element matrices ∫ coef a_i b_j dy, shape (n_el, i, j)."""
        return np.einsum("eg,egi,egj->eij", coef * jw, a, b)

    mww = integrate(m_g, nw, nw)
    mwt = integrate(s_g, nw, nt)
    mtt = integrate(it_g, nt, nt)

    # Stiffness in factored form K = Gᵀ G. Within an element w'' and θ' are linear in ξ, so
    # they are fixed by their end values c = C d; with the Gram matrix
    # W = ∫ stiffness·[1 − ξ, ξ]ᵀ[1 − ξ, ξ] dy = L Lᵀ the strain energy is |Lᵀ C d|².
    lin = np.stack([1.0 - xi_g, xi_g], axis=-1)[None].repeat(n_el, axis=0)
    g_flap = _chol2(integrate(eif_g, lin, lin)).transpose(0, 2, 1) @ curv_ends
    g_lag = _chol2(integrate(eil_g, lin, lin)).transpose(0, 2, 1) @ curv_ends
    g_tors = _chol2(integrate(gj_g, lin, lin)).transpose(0, 2, 1) @ twist_ends

    # Global numbering: w_i → 2i, h_ref·w_i' → 2i+1 (i = 0..n_el); θ on the half-node grid
    # θ_j → base + j (j = 0..2 n_el; even j at nodes, odd j at element midpoints).
    e = np.arange(n_el)
    bend_dofs = np.stack([2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3], axis=1)
    base = 2 * (n_el + 1)
    tors_dofs = base + np.stack([2 * e, 2 * e + 1, 2 * e + 2], axis=1)
    n_ft = base + 2 * n_el + 1
    bend_rows = np.stack([2 * e, 2 * e + 1], axis=1)
    tors_rows = 2 * n_el + bend_rows

    g_ft, m_ft, g_lg, m_lg = (_Triplets() for _ in range(4))
    g_ft.add(bend_rows, bend_dofs, g_flap)
    g_ft.add(tors_rows, tors_dofs, g_tors)
    m_ft.add(bend_dofs, bend_dofs, mww)
    m_ft.add(bend_dofs, tors_dofs, mwt)
    m_ft.add(tors_dofs, bend_dofs, np.swapaxes(mwt, 1, 2))
    m_ft.add(tors_dofs, tors_dofs, mtt)
    g_lg.add(bend_rows, bend_dofs, g_lag)
    m_lg.add(bend_dofs, bend_dofs, mww)

    for pm in pms:
        i = int(np.argmin(np.abs(nodes - pm.y_p)))
        dofs = np.array([[2 * i, 2 * i + 1, base + 2 * i]])  # w, h_ref·w', θ at the station
        a = np.array([1.0, pm.dy / h_ref, pm.dx])
        m_ft.add(dofs, dofs, (pm.mass * np.outer(a, a)
                              + np.diag([0.0, pm.i_flap / h_ref**2, pm.i_pitch]))[None])
        dofs = np.array([[2 * i, 2 * i + 1]])  # v, h_ref·v'
        a = np.array([1.0, pm.dy / h_ref])
        m_lg.add(dofs, dofs, (pm.mass * np.outer(a, a)
                              + np.diag([0.0, pm.i_lag / h_ref**2]))[None])

    # Clamp: drop the root DOFs (w₀, h_ref·w₀', θ₀ and v₀, h_ref·v₀').
    free_ft = np.setdiff1d(np.arange(n_ft), [0, 1, base])
    free_lag = np.arange(2, base)
    all_rows_ft, all_rows_lag = np.arange(4 * n_el), np.arange(2 * n_el)
    return {
        "flap_torsion": _lowest_frequencies(g_ft.matrix(all_rows_ft, free_ft, n_ft),
                                            m_ft.matrix(free_ft, free_ft, n_ft), n_modes),
        "lag": _lowest_frequencies(g_lg.matrix(all_rows_lag, free_lag, base),
                                   m_lg.matrix(free_lag, free_lag, base), n_modes),
    }


class _Triplets:
    """Sparse matrix assembly from stacks of element matrices (coordinate format)."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []

    def add(self, rows: np.ndarray, cols: np.ndarray, local: np.ndarray) -> None:
        """Add ``local[e, a, b]`` at global ``(rows[e, a], cols[e, b])``, summing repeats."""
        shape = local.shape
        self.rows.append(np.broadcast_to(rows[:, :, None], shape).ravel())
        self.cols.append(np.broadcast_to(cols[:, None, :], shape).ravel())
        self.vals.append(np.asarray(local, dtype=float).ravel())

    def matrix(self, keep_rows: np.ndarray, keep_cols: np.ndarray,
               n_global: int) -> scipy.sparse.csc_matrix:
        """The assembled matrix restricted to the given global rows and columns, renumbered."""
        size = max(n_global, int(keep_rows.max()) + 1)
        row_map = np.full(size, -1)
        row_map[keep_rows] = np.arange(keep_rows.size)
        col_map = np.full(size, -1)
        col_map[keep_cols] = np.arange(keep_cols.size)
        r = row_map[np.concatenate(self.rows)]
        c = col_map[np.concatenate(self.cols)]
        keep = (r >= 0) & (c >= 0)
        return scipy.sparse.csc_matrix(
            (np.concatenate(self.vals)[keep], (r[keep], c[keep])),
            shape=(keep_rows.size, keep_cols.size))


def _tip_mass_equation(beta: np.ndarray, r: float) -> np.ndarray:
    """``(1 + cos β cosh β + r β (cos β sinh β − sin β cosh β)) / cosh β``, overflow-free."""
    beta = np.asarray(beta, dtype=float)
    sech = 2.0 * np.exp(-beta) / (1.0 + np.exp(-2.0 * beta))
    return sech + np.cos(beta) + r * beta * (np.cos(beta) * np.tanh(beta) - np.sin(beta))


def tip_mass_flap_betas(mass_ratio: float, n: int) -> np.ndarray:
    """First ``n`` roots β [-] for a uniform cantilever with a tip point mass.

    Frequency equation (no rotary inertia of the tip mass)::

        1 + cos β cosh β + r β (cos β sinh β − sin β cosh β) = 0,   r = M_tip / (m L)

    solved in the form divided by ``cosh β``. Natural frequencies are
    ``ω = β² √(EI / (m L⁴))`` [rad/s]. ``r = 0`` gives the clamped–free roots
    1.8751040687, 4.6940911330, ….

    Args:
        mass_ratio: ``r`` ≥ 0 [-].
        n: number of roots.
    """
    r = float(mass_ratio)
    if r < 0 or n < 1:
        raise ValueError("need mass_ratio ≥ 0 and n ≥ 1")
    # Consecutive roots are about π apart (they interlace the r = 0 and r → ∞ roots), so a
    # scan with step π/400 cannot step over a pair; the function is 2 at β → 0.
    step = math.pi / 400
    upper = (n + 1) * math.pi
    while True:
        grid = np.arange(1e-6, upper + step, step)
        g = _tip_mass_equation(grid, r)
        idx = np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) <= 0)[0]
        if idx.size >= n:
            break
        upper *= 2
    roots = []
    for i in idx[:n]:
        a, b = grid[i], grid[i + 1]
        if g[i] == 0.0:
            roots.append(a)
            continue
        roots.append(scipy.optimize.brentq(_tip_mass_equation, a, b, args=(r,),
                                           xtol=1e-15, rtol=4 * np.finfo(float).eps))
    return np.asarray(roots)


def tip_inertia_torsion_betas(inertia_ratio: float, n: int) -> np.ndarray:
    """First ``n`` roots β [-] of ``β tan β = I_theta L / I_tip`` (shaft with a tip disc).

    A uniform shaft (``GJ``, ``I_theta`` per length) clamped at the root with a rigid disc of
    polar inertia ``I_tip`` [kg·m²] at the free end. Natural frequencies are
    ``ω = (β / L) √(GJ / I_theta)`` [rad/s]. The equation is solved as
    ``β sin β − ratio·cos β = 0`` (no poles), the k-th root (k = 0, 1, …) bracketed in
    ``[kπ, (k + ½)π]``; ``inertia_ratio = inf`` (no disc) gives ``(k + ½)π``.

    Args:
        inertia_ratio: ``I_theta L / I_tip`` > 0 [-].
        n: number of roots.
    """
    q = float(inertia_ratio)
    if not q > 0 or n < 1:
        raise ValueError("need inertia_ratio > 0 and n ≥ 1")
    k = np.arange(n)
    if math.isinf(q):
        return (k + 0.5) * math.pi

    def g(beta):
        return beta * math.sin(beta) - q * math.cos(beta)

    return np.array([scipy.optimize.brentq(g, kk * math.pi, (kk + 0.5) * math.pi,
                                           xtol=1e-15, rtol=4 * np.finfo(float).eps)
                     for kk in k])


def _merged(*lists: np.ndarray, n: int) -> np.ndarray:
    """The ``n`` smallest entries of the union of several frequency lists, ascending."""
    return np.sort(np.concatenate(lists))[:n]


def _self_check() -> None:
    """Compare :func:`fe_frequencies` with the closed forms on uniform beams; print results."""
    length, n_modes, n_el = 1.0, 8, 400
    one = lambda y: np.ones_like(y)  # noqa: E731
    zero = lambda y: np.zeros_like(y)  # noqa: E731
    two_pi = 2 * math.pi

    def report(name, fe, ref):
        rel = np.abs(fe / ref - 1.0)
        print(f"{name}: max |rel diff| = {rel.max():.2e}")
        for a, b, d in zip(fe, ref, rel, strict=True):
            print(f"    FE {a:.12f} Hz  ref {b:.12f} Hz  rel {d:.1e}")
        return rel.max()

    worst = 0.0
    # Uniform beam, L = m = EI = GJ = I_theta = 1, s = 0.
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        fe = fe_frequencies(length, one, zero, one, one, one, one, n_elements=n_el,
                            n_modes=n_modes)
        times.append(time.perf_counter() - t0)
    flap = tip_mass_flap_betas(0.0, n_modes) ** 2 / two_pi
    tors = (np.arange(n_modes) + 0.5) * math.pi / two_pi
    f1_literal = 1.8751040687**2 / two_pi
    print(f"fe_frequencies, n_elements={n_el}: best of 3 {min(times):.3f} s")
    print(f"first flap root vs 1.8751040687: "
          f"{abs(tip_mass_flap_betas(0.0, 1)[0] / 1.8751040687 - 1):.1e}")
    print(f"first flap frequency vs 1.8751040687²/(2π): {abs(flap[0] / f1_literal - 1):.1e}")
    worst = max(worst, report("uniform, flap-torsion", fe["flap_torsion"],
                              _merged(flap, tors, n=n_modes)))
    worst = max(worst, report("uniform, lag", fe["lag"], flap))

    # Tip point mass M = r m L at y = L (no offsets, no rotary inertia).
    r = 0.7
    fe = fe_frequencies(length, one, zero, one, one, one, one,
                        point_masses=[{"y_p": length, "mass": r}], n_elements=n_el,
                        n_modes=n_modes)
    flap_r = tip_mass_flap_betas(r, n_modes) ** 2 / two_pi
    worst = max(worst, report(f"tip mass r={r}, flap-torsion", fe["flap_torsion"],
                              _merged(flap_r, tors, n=n_modes)))
    worst = max(worst, report(f"tip mass r={r}, lag", fe["lag"], flap_r))

    # Tip disc of pitch inertia I_tip at y = L, massless.
    i_tip = 0.4
    fe = fe_frequencies(length, one, zero, one, one, one, one,
                        point_masses=[PointMass(y_p=length, i_pitch=i_tip)], n_elements=n_el,
                        n_modes=n_modes)
    tors_i = tip_inertia_torsion_betas(1.0 * length / i_tip, n_modes) / length / two_pi
    worst = max(worst, report(f"tip inertia I_tip={i_tip}, flap-torsion", fe["flap_torsion"],
                              _merged(flap, tors_i, n=n_modes)))

    # Massless uniform beam carrying one point mass with every offset and inertia at an
    # interior station: a 3-DOF (w, w', θ) and a 2-DOF (v, v') system on the exact tip
    # stiffness of a cantilever of length y_p (Hermite cubics are exact for end loads).
    pm = PointMass(y_p=0.37, mass=2.0, dx=0.1, dy=0.05, i_pitch=0.03, i_flap=0.02, i_lag=0.04)
    ei, gj_c, ei_l = 3.0, 1.5, 7.0
    fe = fe_frequencies(length, zero, zero, zero, lambda y: ei + 0 * y, lambda y: gj_c + 0 * y,
                        lambda y: ei_l + 0 * y, point_masses=[pm], n_elements=n_el, n_modes=3)
    a = pm.y_p
    bend = np.array([[12.0, -6.0 * a], [-6.0 * a, 4.0 * a**2]]) / a**3
    k3 = np.zeros((3, 3))
    k3[:2, :2], k3[2, 2] = ei * bend, gj_c / a
    c = np.array([1.0, pm.dy, pm.dx])
    m3 = pm.mass * np.outer(c, c) + np.diag([0.0, pm.i_flap, pm.i_pitch])
    c = np.array([1.0, pm.dy])
    m2 = pm.mass * np.outer(c, c) + np.diag([0.0, pm.i_lag])
    ref3 = np.sqrt(scipy.linalg.eigh(k3, m3, eigvals_only=True)) / two_pi
    ref2 = np.sqrt(scipy.linalg.eigh(ei_l * bend, m2, eigvals_only=True)) / two_pi
    worst = max(worst, report("massless beam + offset point mass, flap-torsion",
                              fe["flap_torsion"], ref3))
    worst = max(worst, report("massless beam + offset point mass, lag", fe["lag"][:2], ref2))
    print(f"worst relative difference: {worst:.2e} ({'PASS' if worst <= 1e-7 else 'FAIL'})")

    # Coupled case (printed only): s = 0.2 (e = 0.2 m), a point mass with offsets mid-span,
    # and a step in EI at y = 0.6; the change from 400 to 1600 elements shows convergence.
    def coupled(n_elements):
        return fe_frequencies(
            length, one, lambda y: 0.2 * np.ones_like(y), one,
            lambda y: np.where(y < 0.6, 2.0, 1.0), one, lambda y: 20.0 * np.ones_like(y),
            point_masses=[PointMass(y_p=0.55, mass=0.3, dx=0.1, dy=0.05, i_pitch=0.01,
                                    i_flap=0.002, i_lag=0.003)],
            breakpoints=[0.6], n_elements=n_elements, n_modes=n_modes)

    fe, fine = coupled(n_el), coupled(4 * n_el)
    print("coupled case (s = 0.2, point mass at 0.55, EI step at 0.6), n_elements=400:")
    for key in ("flap_torsion", "lag"):
        change = np.abs(fe[key] / fine[key] - 1).max()
        print(f"    {key} [Hz]: {np.array2string(fe[key], precision=10)}")
        print(f"    {key}: max |rel change| 400 → 1600 elements = {change:.1e}")


if __name__ == "__main__":
    _self_check()
