"""Aeroelastic branches labelled by the in-vacuo modes they start from (docs/theory.md
§11.6): the V-g / V-f data of any structural and aerodynamic model, each branch followed
along the speeds by its mode shape and named "OOP2", "T1", … after the in-vacuo mode
(:func:`aerojax.vacuum_modes`) it resembles most at the first speed.

Roots and shapes. For ``"quasi_steady"`` and ``"wagner"`` the eigenpairs of the state
matrix (:func:`aerojax.linear.state_space.linear_state_matrix`); the structural branches
are the roots with Im λ ≥ 0 (Wagner's real aerodynamic-lag roots are dropped). For
``"theodorsen"`` the p-k roots of :func:`aerojax.linear.pk.pk_branches`, each with the
eigenvector of the first-order matrix built with C(k) at its own ``k = |Im p| b/U`` —
the null vector of the frequency matrix ``p²M + pC(C(k)) + K(C(k))`` at the converged p.
A shape is the displacement part φ (on the flap–torsion Galerkin coordinates q) of the
eigenvector, normalised to ``φᴴ M_s φ = 1`` with its largest entry real and positive.

MAC. Shapes are compared by the modal assurance criterion weighted by the structural
mass matrix M_s of those coordinates (the in-vacuo modes are M_s-orthonormal, so their
mutual MAC is the identity, whatever the Galerkin functions):

    MAC(a, b) = |aᴴ M_s b|² / ((aᴴ M_s a)(bᴴ M_s b))  ∈ [0, 1].

Tracking. Between consecutive speeds each branch is matched one-to-one to the root whose
shape has the largest MAC with its shape at the previous speed, so a branch keeps its
identity where two frequencies cross (ordering by frequency would swap them there).
"""

from __future__ import annotations

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Complex, Float

from aerojax.aero.models import as_aero
from aerojax.aero.unsteady import split_system
from aerojax.core import dense
from aerojax.core.compile import jit
from aerojax.core.errors import NONNEGATIVE, AerojaxInputError, is_concrete, real_array
from aerojax.core.precision import require_x64
from aerojax.linear.boundary import OSCILLATORY
from aerojax.linear.pk import pk_branches, pk_state_matrix
from aerojax.linear.stability import EigenBranches
from aerojax.linear.state_space import linear_state_matrix
from aerojax.model.structure import model_and_layout
from aerojax.model.vacuum import vacuum_modes

#: Names of a typical section's two in-vacuo modes, by the field that dominates them.
SECTION_LABELS = {"OOP": "plunge", "T": "pitch"}


class LabelledBranches(EigenBranches):
    """The structural aeroelastic branches over a speed grid, each named after the
    in-vacuo mode it starts from (docs/theory.md §11.6).

    Attributes:
        speeds: freestream speeds U [m/s], shape (s,), increasing.
        values: roots λ = Re λ + i ω [1/s] (ω ≥ 0 [rad/s]), shape (s, k): column j is one
            branch, followed by mode shape.
        shapes: the branches' shapes on the flap–torsion coordinates, shape (s, n, k),
            each normalised to ``φᴴ M_s φ = 1`` (M_s the structural mass matrix) with its
            entry of largest modulus real and positive.
        start_mac: MAC (mass-weighted) of each branch's shape at ``speeds[0]`` with the
            in-vacuo mode it is named after, shape (k,).
        labels: the branch names, e.g. ``("OOP1", "OOP2", "T1", …)`` (a typical section:
            ``"plunge"``, ``"pitch"``); columns are ordered by their in-vacuo frequency.
        vacuum_frequency_hz: the in-vacuo frequency of each branch's mode [Hz], shape (k,).
        mass: the structural mass matrix M_s of the flap–torsion coordinates, shape (n, n),
            which weights the MAC (:func:`mac_matrix`).
    """

    shapes: Complex[Array, "s n k"]
    start_mac: Float[Array, " k"]
    vacuum_frequency_hz: Float[Array, " k"]
    mass: Float[Array, "n n"]
    labels: tuple[str, ...] = eqx.field(static=True)

    @property
    def g(self) -> Float[Array, "s k"]:
        """The damping ratio of the V-g plots, ``g = 2 Re λ / |Im λ|`` [-] (±inf on a real
        root)."""
        return 2 * self.values.real / jnp.abs(self.values.imag)

    def index(self, label: str) -> int:
        """The column of the branch called ``label``."""
        if label not in self.labels:
            raise AerojaxInputError(
                f"label = {label!r} is not allowed: it must be one of {', '.join(self.labels)}")
        return self.labels.index(label)

    def crossings(self) -> list[tuple[str, float, float]]:
        """Every rise of a branch's damping through zero, ``[(label, U [m/s], f [Hz]),
        …]`` by speed: U and f linearly interpolated between the two speeds around it (a
        frequency 0: a real root, divergence). Concrete results only."""
        u = np.asarray(self.speeds)
        damping, hz = np.asarray(self.damping), np.asarray(self.frequency_hz)
        found = []
        for j, label in enumerate(self.labels):
            for i in np.flatnonzero((damping[:-1, j] <= 0) & (damping[1:, j] > 0)):
                t = -damping[i, j] / (damping[i + 1, j] - damping[i, j])
                found.append((label, float(u[i] + t * (u[i + 1] - u[i])),
                              float(hz[i, j] + t * (hz[i + 1, j] - hz[i, j]))))
        return sorted(found, key=lambda row: row[1])

    def consecutive_mac(self) -> Float[Array, "s-1 k"]:
        """MAC of each branch's shape between consecutive speeds (1: the same shape)."""
        a, b = self.shapes[:-1], self.shapes[1:]  # M-normalised: MAC = |aᴴ M b|²
        return jnp.abs(jnp.einsum("sik,ij,sjk->sk", jnp.conj(a), self.mass, b)) ** 2


def mac_matrix(a, b, mass) -> np.ndarray:
    """``MAC[i, j]`` of the columns ``a[:, i]`` and ``b[:, j]`` weighted by ``mass``
    (symmetric positive definite): ``|aᴴ M b|² / ((aᴴ M a)(bᴴ M b))``; 0 where a column
    vanishes."""
    a, b, mass = np.asarray(a), np.asarray(b), np.asarray(mass)
    cross = np.abs(a.conj().T @ mass @ b) ** 2
    norm_a = np.einsum("ik,ij,jk->k", a.conj(), mass, a).real
    norm_b = np.einsum("ik,ij,jk->k", b.conj(), mass, b).real
    denominator = np.outer(norm_a, norm_b)
    tiny = np.finfo(float).tiny
    return np.where(denominator > tiny, cross / np.maximum(denominator, tiny), 0.0)


def _assign(score: np.ndarray) -> np.ndarray:
    """``column[i]``: a one-to-one choice of a column of ``score`` (k × m, m ≥ k) for each
    row, greedily by the largest remaining score.

    Greedy rather than an optimal (Hungarian) assignment: between close speeds the MAC
    matrix is nearly a permutation matrix, where the two agree, and greedy is a few lines
    of numpy for the ≤ ~40 branches of a modal model. numpy (on the host), since the
    choice is discrete — nothing to differentiate or trace."""
    score = np.array(score, dtype=float)
    column = np.empty(score.shape[0], dtype=int)
    for _ in range(score.shape[0]):
        i, j = np.unravel_index(np.argmax(score), score.shape)
        column[i] = j
        score[i, :] = -np.inf
        score[:, j] = -np.inf
    return column


@partial(jit, static_argnames=("modes", "aero"))
def _state_eigenpairs(model, speeds, modes, aero):
    """All eigenvalues (s, N) and the displacement parts (s, n, N) of the right
    eigenvectors of the state matrix at each speed."""
    model = model.prepared(modes)
    values, vectors = jax.vmap(
        lambda u: dense.eig(linear_state_matrix(model, u, modes, aero)))(speeds)
    return values, vectors[:, :modes.linear, :]


@partial(jit, static_argnames=("modes", "aero"))
def _pk_eigenpairs(model, speeds, modes, aero):
    """The p-k roots (s, n) continued along ``speeds`` and their shapes (s, n, n): the
    eigenvector, at the eigenvalue nearest the converged p, of the first-order matrix
    with C(k) at that root's frequency |Im p| (each strip part's own k)."""
    model = model.prepared(modes)
    roots = pk_branches(model, speeds, modes, aero)
    n = modes.linear

    def shapes_at(speed, row):
        split = split_system(model, speed, modes)

        def shape(p):
            lam, vec = dense.eig(pk_state_matrix(split, aero, jnp.abs(p.imag)))
            return vec[:n, jnp.argmin(jnp.abs(lam - p))]

        return jax.vmap(shape, out_axes=1)(row)

    return roots, jax.vmap(shapes_at)(speeds, roots)


@partial(jit, static_argnames=("modes",))
def _structure(model, modes):
    """The in-vacuo modes and the structural mass matrix of the flap–torsion coordinates
    (one compiled program: op by op, a station-table wing's finite-element basis costs
    several times its compilation)."""
    model = model.prepared(modes)
    return vacuum_modes(model, modes), model.structural_system(modes, include_lag=False).mass


def _normalised(shapes: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """Columns scaled to ``φᴴ M φ = 1``, entry of largest modulus real positive."""
    norm = np.sqrt(np.maximum(np.einsum("ik,ij,jk->k", shapes.conj(), mass, shapes).real,
                              np.finfo(float).tiny))
    big = shapes[np.argmax(np.abs(shapes), axis=0), np.arange(shapes.shape[1])]
    phase = np.where(np.abs(big) > 0, np.conj(big) / np.maximum(np.abs(big), 1e-300), 1.0)
    return shapes * phase / norm


def _checked_speeds(speeds) -> np.ndarray:
    if not is_concrete(speeds):
        raise AerojaxInputError(
            "speeds is a traced array, which is not allowed: labelled_branches tracks the "
            "branches on the host (numpy) and needs concrete speeds")
    given = speeds
    speeds = real_array("speeds", speeds)
    if speeds.ndim != 1 or speeds.size == 0:
        raise AerojaxInputError(
            f"speeds = {given!r} (shape {speeds.shape}) is not allowed: it must be a "
            "non-empty 1-D array of speeds [m/s]")
    NONNEGATIVE.check("speeds", speeds)
    steps = np.diff(speeds)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise AerojaxInputError(
            f"speeds = {given!r} is not allowed: speeds must be strictly increasing "
            f"(speeds[{i}] = {speeds[i]!r}, speeds[{i + 1}] = {speeds[i + 1]!r})")
    return speeds


def labelled_branches(wing, speeds, modes=(8, 4, 1), *,
                      aero="theodorsen") -> LabelledBranches:
    """The structural aeroelastic branches of ``wing`` at ``speeds`` [m/s], tracked by mode
    shape and named after the in-vacuo modes they start from (docs/theory.md §11.6).

    Args:
        wing: any structural model (a :class:`~aerojax.Wing`, a
            :class:`~aerojax.SpanwiseWing`, a :class:`~aerojax.TypicalSection`, …).
        speeds: strictly increasing, non-negative, finite speeds [m/s] (concrete: the
            tracking runs in numpy). The labels are read at ``speeds[0]``: start low
            (a shape at U → 0 is the in-vacuo mode, up to the air's added mass).
        modes: (flap, torsion, lag) Galerkin counts; one branch per flap/torsion
            coordinate (lag decouples from the linear aerodynamics and has none).
        aero: ``"theodorsen"`` (p-k roots, default), ``"quasi_steady"``, ``"wagner"`` or a
            model object (:mod:`aerojax.aero.models`).

    Returns:
        :class:`LabelledBranches`, columns ordered by in-vacuo frequency.
    """
    require_x64()
    aero = as_aero(aero)
    model, layout = model_and_layout(wing, modes)
    speeds = _checked_speeds(speeds)
    n = layout.linear
    vacuum, mass = _structure(model, layout)
    mass = np.asarray(mass)
    u = jnp.asarray(speeds)
    if aero.has_state_matrix:
        values, vectors = map(np.asarray, _state_eigenpairs(model, u, layout, aero))
        # The roots with Im λ ≥ 0 are the candidates (one of each conjugate pair).
        scale = np.maximum(np.max(np.abs(values), axis=1, keepdims=True), 1.0)
        candidate = values.imag >= -OSCILLATORY * scale
    else:
        values, vectors = map(np.asarray, _pk_eigenpairs(model, u, layout, aero))
        # Every p-k root is a branch; one continued to Im p < 0 stands for its conjugate.
        flip = values.imag < 0
        values = np.where(flip, values.conj(), values)
        vectors = np.where(flip[:, None, :], vectors.conj(), vectors)
        candidate = np.ones(values.shape, dtype=bool)
    # Real roots (Wagner's aerodynamic lags, a pair split into two real roots) are taken
    # only once the oscillatory ones run out.
    oscillatory = values.imag > OSCILLATORY * np.abs(values)
    penalty = np.where(oscillatory, 0.0, -2.0)  # below any MAC of an oscillatory root

    first = np.flatnonzero(candidate[0])
    first = first[np.argsort(-values[0, first].imag, kind="stable")[:n]]
    if first.size < n:  # pragma: no cover - a real matrix has n roots with Im ≥ 0
        raise AerojaxInputError(f"speeds[0] = {speeds[0]!r}: fewer than {n} structural roots")
    chosen = np.empty((speeds.size, n), dtype=int)
    chosen[0] = first
    shapes = np.empty((speeds.size, n, n), dtype=complex)
    shapes[0] = _normalised(vectors[0][:, first], mass)
    for i in range(1, speeds.size):
        pool = np.flatnonzero(candidate[i])
        pool_shapes = _normalised(vectors[i][:, pool], mass)
        score = mac_matrix(shapes[i - 1], pool_shapes, mass) + penalty[i, pool][None, :]
        pick = _assign(score)
        chosen[i] = pool[pick]
        shapes[i] = pool_shapes[:, pick]
    roots = np.take_along_axis(values, chosen, axis=1)

    # Labels: each branch's shape at speeds[0] against the in-vacuo modes (one-to-one).
    names = vacuum.flap_torsion_labels()
    if not layout.spanwise:  # a typical section: plunge and pitch
        names = _section_names(names)
    start = mac_matrix(shapes[0], np.asarray(vacuum.shapes), mass)
    mode_of = _assign(start)  # branch -> in-vacuo mode
    order = np.argsort(mode_of)  # columns by in-vacuo frequency
    return LabelledBranches(
        speeds=jnp.asarray(speeds),
        values=jnp.asarray(roots[:, order]),
        shapes=jnp.asarray(shapes[:, :, order]),
        start_mac=jnp.asarray(start[order, mode_of[order]]),
        vacuum_frequency_hz=jnp.asarray(np.asarray(vacuum.frequency_hz)[mode_of[order]]),
        mass=jnp.asarray(mass),
        labels=tuple(names[j] for j in mode_of[order]),
    )


def _section_names(names) -> tuple[str, ...]:
    """A typical section's mode names: "plunge"/"pitch" (numbered if one kind repeats)."""
    kinds = [SECTION_LABELS[name.rstrip("0123456789")] for name in names]
    return tuple(kind + (name[len(name.rstrip("0123456789")):] if kinds.count(kind) > 1
                         else "") for kind, name in zip(kinds, names))
