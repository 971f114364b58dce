"""A finite-element Ritz basis on a station table, reduced to its uncoupled in-vacuo modes
(docs/theory.md §11.2): what makes a real wing's modes converge.

Each table element is cut into ``divisions`` sub-elements: Hermite cubics for the flap
and lag deflections (nodal w, w'), quadratic elements for the twist (nodal and mid-side θ),
clamped at the root. Their mass and stiffness, with the concentrated masses, give three
uncoupled eigenproblems (flap with the flap inertia, torsion with the pitch inertia, lag);
the lowest modes of each are the Galerkin functions of the wing — pure flap, pure torsion
and pure lag shapes of *this* beam, tip masses, tip inertias and stiffness steps included —
and the flap–torsion coupling (static moments, chordwise offsets) is kept in the projected
mass matrix. Everything is pure JAX: the functions depend on the table and differentiate
with it.

A degree of freedom that carries no inertia (a beam whose mass is all lumped) gets a
mass of ``REGULARIZATION`` × the mean diagonal, which keeps the mass matrix definite and
moves its modes far above the retained ones.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

#: Gauss–Legendre points per sub-element (exact for the cubic × cubic mass products).
POINTS_PER_SUBELEMENT = 4
#: Relative mass given to inertia-free degrees of freedom.
REGULARIZATION = 1e-12


class Basis(NamedTuple):
    """The Galerkin functions at the quadrature points (``x``, ``weight`` [m], ``element``
    index) and at the concentrated masses: ``psi``/``psi1``/``psi2`` the flap functions and
    their first and second x-derivatives, ``phi``/``phi1`` the torsion functions, ``lag``/
    ``lag1``/``lag2`` the lag functions; ``*_p`` the same at the masses' stations. For the
    finite-element modes also ``nodes`` (the mesh) and ``modal``, their (flap, torsion, lag)
    matrices on the clamped degrees of freedom, to evaluate them anywhere
    (:func:`fe_field_rows`); None for the clamped–free functions."""

    x: Array
    weight: Array
    element: np.ndarray
    psi: Array
    psi2: Array
    phi: Array
    phi1: Array
    lag: Array
    lag2: Array
    psi_p: Array
    psi1_p: Array
    phi_p: Array
    lag_p: Array
    lag1_p: Array
    nodes: Array | None = None
    modal: tuple | None = None


def _hermite(s, h):
    """Cubic Hermite shape functions on a sub-element of length h at local s ∈ [0, 1]:
    values, first and second x-derivatives, each (..., 4) for (w_a, w'_a, w_b, w'_b)."""
    s = s[..., None]
    h = h[..., None]
    n = jnp.concatenate([1 - 3 * s**2 + 2 * s**3, h * (s - 2 * s**2 + s**3),
                         3 * s**2 - 2 * s**3, h * (-s**2 + s**3)], axis=-1)
    d1 = jnp.concatenate([(-6 * s + 6 * s**2) / h, 1 - 4 * s + 3 * s**2,
                          (6 * s - 6 * s**2) / h, -2 * s + 3 * s**2], axis=-1)
    d2 = jnp.concatenate([(-6 + 12 * s) / h**2, (-4 + 6 * s) / h,
                          (6 - 12 * s) / h**2, (-2 + 6 * s) / h], axis=-1)
    return n, d1, d2


def _quadratic(s, h):
    """Quadratic Lagrange shape functions (nodes at s = 0, ½, 1): values and x-derivatives."""
    s = s[..., None]
    h = h[..., None]
    n = jnp.concatenate([2 * (s - 0.5) * (s - 1), -4 * s * (s - 1), 2 * s * (s - 0.5)], -1)
    d1 = jnp.concatenate([4 * s - 3, -8 * s + 4, 4 * s - 1], axis=-1) / h
    return n, d1


def _scatter(rows, dofs, values, size):
    """Dense (k, size) matrix with ``values`` (k, m) at columns ``dofs`` (k, m)."""
    out = jnp.zeros((rows, size))
    return out.at[jnp.arange(rows)[:, None], dofs].add(values)


class _Mesh(NamedTuple):
    nodes: Array  # (n_sub + 1,)
    lengths: Array  # (n_sub,)
    parent: np.ndarray  # table element of each sub-element


def _mesh(stations, divisions: int) -> _Mesh:
    n_el = stations.shape[0] - 1
    frac = np.arange(divisions) / divisions
    left, length = stations[:-1], jnp.diff(stations)
    inner = (left[:, None] + frac[None, :] * length[:, None]).reshape(-1)
    nodes = jnp.concatenate([inner, stations[-1:]])
    return _Mesh(nodes, jnp.diff(nodes), np.repeat(np.arange(n_el), divisions))


def _flap_dofs(sub):
    return np.stack([2 * sub, 2 * sub + 1, 2 * sub + 2, 2 * sub + 3], axis=-1)


def _twist_dofs(sub):
    return np.stack([2 * sub, 2 * sub + 1, 2 * sub + 2], axis=-1)


def _at_points(mesh: _Mesh, x):
    """Hermite and quadratic rows (global, root DOFs included) at traced positions x."""
    n_sub = mesh.lengths.shape[0]
    sub = jnp.clip(jnp.searchsorted(mesh.nodes, x, side="right") - 1, 0, n_sub - 1)
    h = mesh.lengths[sub]
    s = (x - mesh.nodes[sub]) / h
    wn, w1, w2 = _hermite(s, h)
    tn, t1 = _quadratic(s, h)
    k = x.shape[0]
    fdofs = 2 * sub[:, None] + jnp.arange(4)[None, :]
    tdofs = 2 * sub[:, None] + jnp.arange(3)[None, :]
    nw, nt = 2 * (n_sub + 1), 2 * n_sub + 1
    return (_scatter(k, fdofs, wn, nw), _scatter(k, fdofs, w1, nw), _scatter(k, fdofs, w2, nw),
            _scatter(k, tdofs, tn, nt), _scatter(k, tdofs, t1, nt))


def _lowest_modes(stiffness, mass, n: int):
    """The n lowest M-orthonormal modes of K φ = ω² M φ, lowest first, from the largest
    eigenvalues 1/ω² of L⁻¹ M L⁻ᵀ (K = L Lᵀ, definite for the clamped beam): accurate for
    the low modes even where M is nearly singular (lumped masses, REGULARIZATION)."""
    size = mass.shape[0]
    mass = mass + REGULARIZATION * jnp.trace(mass) / size * jnp.eye(size)
    chol = jnp.linalg.cholesky(stiffness)
    inv = jax.scipy.linalg.solve_triangular(chol, jnp.eye(size), lower=True)
    _, vectors = jnp.linalg.eigh(inv @ mass @ inv.T)
    modes = inv.T @ vectors[:, ::-1][:, :n]
    return modes / jnp.sqrt(jnp.einsum("ik,ij,jk->k", modes, mass, modes))


def _signed(modes, tip_row):
    """Flip each mode so that its tip value (``tip_row @ mode``) is ≥ 0."""
    tip = tip_row @ modes
    return modes * jnp.where(tip >= 0, 1.0, -1.0)


class _Model(NamedTuple):
    mesh: _Mesh
    flap: Array  # modal matrices on the clamped DOFs
    twist: Array
    lag: Array
    quadrature: tuple  # x, weight, element, bw, bw2, bt, bt1
    points: tuple  # pw, pw1, pt at the masses


def _clamped(rows):
    """Drop the root's w, w' (flap/lag rows) or θ (twist rows) DOFs."""
    pw, pw1, pw2, pt, pt1 = rows
    return pw[:, 2:], pw1[:, 2:], pw2[:, 2:], pt[:, 1:], pt1[:, 1:]


def _fe_model(wing, modes, divisions: int) -> _Model:
    nf, nt, nl = modes
    mesh = _mesh(wing.stations, divisions)
    n_sub = mesh.lengths.shape[0]
    g, w = np.polynomial.legendre.leggauss(POINTS_PER_SUBELEMENT)
    s = np.tile(0.5 * (g + 1.0), n_sub)
    sub = np.repeat(np.arange(n_sub), POINTS_PER_SUBELEMENT)
    h = mesh.lengths[sub]
    x = mesh.nodes[sub] + s * h
    weight = np.tile(0.5 * w, n_sub) * h
    element = mesh.parent[sub]
    wn, _, w2 = _hermite(jnp.asarray(s), h)
    tn, t1 = _quadratic(jnp.asarray(s), h)
    q = x.shape[0]
    nw, ntw = 2 * (n_sub + 1), 2 * n_sub + 1
    bw = _scatter(q, _flap_dofs(sub), wn, nw)[:, 2:]
    bw2 = _scatter(q, _flap_dofs(sub), w2, nw)[:, 2:]
    bt, bt1 = (_scatter(q, _twist_dofs(sub), tn, ntw)[:, 1:],
               _scatter(q, _twist_dofs(sub), t1, ntw)[:, 1:])

    def column(name):
        return jnp.broadcast_to(getattr(wing, name), (wing.n_elements,))[element]

    def gram(weights, a, b):
        return jnp.einsum("q,qi,qj->ij", weight * weights, a, b)

    p = wing.masses
    pw, pw1, _, pt, _ = _clamped(_at_points(mesh, p.station))
    pitch = p.pitch_inertia + p.mass * (p.chordwise**2 + p.vertical**2)
    down = pw + p.spanwise[:, None] * pw1

    def lumped(weights, rows):
        return jnp.einsum("p,pi,pj->ij", weights, rows, rows)

    m_ww = gram(column("mass"), bw, bw) + lumped(p.mass, down) + lumped(p.flap_inertia, pw1)
    m_tt = gram(column("inertia"), bt, bt) + lumped(pitch, pt)
    m_vv = gram(column("mass"), bw, bw) + lumped(p.mass, down) + lumped(p.lag_inertia, pw1)
    tip_w, _, _, tip_t, _ = _clamped(_at_points(mesh, wing.stations[-1:]))
    flap = _signed(_lowest_modes(gram(column("ei_flap"), bw2, bw2), m_ww, nf), tip_w)
    twist = _signed(_lowest_modes(gram(column("gj"), bt1, bt1), m_tt, nt), tip_t)
    lag = _signed(_lowest_modes(gram(column("ei_lag"), bw2, bw2), m_vv, nl), tip_w)
    return _Model(mesh, flap, twist, lag, (x, weight, element, bw, bw2, bt, bt1),
                  (pw, pw1, pt))


def fe_basis(wing, modes, divisions: int) -> Basis:
    """The uncoupled in-vacuo modes of ``wing``'s finite-element model (``divisions``
    sub-elements per table element) as Galerkin functions: ``modes`` = (flap, torsion, lag)
    counts (see the module docstring)."""
    fe = _fe_model(wing, modes, divisions)
    x, weight, element, bw, bw2, bt, bt1 = fe.quadrature
    pw, pw1, pt = fe.points
    return Basis(
        x=x, weight=weight, element=element,
        psi=bw @ fe.flap, psi2=bw2 @ fe.flap, phi=bt @ fe.twist, phi1=bt1 @ fe.twist,
        lag=bw @ fe.lag, lag2=bw2 @ fe.lag,
        psi_p=pw @ fe.flap, psi1_p=pw1 @ fe.flap, phi_p=pt @ fe.twist, lag_p=pw @ fe.lag,
        lag1_p=pw1 @ fe.lag, nodes=fe.mesh.nodes, modal=(fe.flap, fe.twist, fe.lag),
    )


def fe_field_rows(basis: Basis, x) -> Float[Array, "3 k n"]:
    """``S[f, s, :] @ q`` = field f (flap [m], twist [rad], lag [m]) at positions ``x`` [m]
    on the coordinates of a :func:`fe_basis` result."""
    flap, twist, lag = basis.modal
    nf, nt, nl = flap.shape[1], twist.shape[1], lag.shape[1]
    mesh = _Mesh(basis.nodes, jnp.diff(basis.nodes), np.zeros(0, dtype=int))
    pw, _, _, pt, _ = _clamped(_at_points(mesh, jnp.atleast_1d(
        jnp.asarray(x, dtype=jnp.float64))))
    w, t, v = pw @ flap, pt @ twist, pw @ lag
    zeros = [jnp.zeros((w.shape[0], c)) for c in (nf, nt, nl)]
    return jnp.stack([jnp.concatenate([w, zeros[1], zeros[2]], axis=1),
                      jnp.concatenate([zeros[0], t, zeros[2]], axis=1),
                      jnp.concatenate([zeros[0], zeros[1], v], axis=1)])
