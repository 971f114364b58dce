"""In-vacuo natural modes of a structural model (docs/theory.md §11.2): the generalized
eigenproblem ``K φ = ω² M φ`` of its structural system on the Galerkin (Ritz)
coordinates, flap–torsion and lag apart (they decouple linearly), with each mode named
by the field that carries most of its kinetic energy — ``OOP`` (out-of-plane: flap),
``T`` (torsion), ``IP`` (in-plane: lag), numbered by frequency, as the Pazy wing's
published modes are.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.model.structure import model_and_layout


class VacuumModes(eqx.Module):
    """Natural modes in vacuum, lowest first.

    Attributes:
        frequency_hz: flap–torsion natural frequencies [Hz], shape (n,), n = flap + torsion
            coordinates.
        shapes: their mass-normalized eigenvectors on ``(W, Θ)``, columns, shape (n, n).
        lag_frequency_hz: lag natural frequencies [Hz], shape (n_lag,).
        lag_shapes: their eigenvectors on ``V``, shape (n_lag, n_lag).
        flap_fraction: the share of each flap–torsion mode's kinetic energy in the flap
            coordinates (the rest is in torsion), shape (n,).
    """

    frequency_hz: Float[Array, " n"]
    shapes: Float[Array, "n n"]
    lag_frequency_hz: Float[Array, " l"]
    lag_shapes: Float[Array, "l l"]
    flap_fraction: Float[Array, " n"]

    def flap_torsion_labels(self) -> tuple[str, ...]:
        """The label of each flap–torsion mode (column of ``shapes``), in their order:
        "OOP" (flap share of the kinetic energy > ½) or "T", numbered by frequency
        (concrete results only)."""
        count: dict[str, int] = {}
        named = []
        for f in np.asarray(self.flap_fraction):
            kind = "OOP" if f > 0.5 else "T"
            count[kind] = count.get(kind, 0) + 1
            named.append(f"{kind}{count[kind]}")
        return tuple(named)

    def labels(self) -> list[tuple[str, float]]:
        """``[(label, frequency_hz), …]`` of all modes sorted by frequency: "OOP1", "T1",
        "IP1", … (concrete results only)."""
        rows = list(zip(self.flap_torsion_labels(), map(float, np.asarray(self.frequency_hz))))
        rows += [(f"IP{i + 1}", float(hz)) for i, hz in
                 enumerate(np.asarray(self.lag_frequency_hz))]
        rows.sort(key=lambda r: r[1])
        return rows


def _generalized_eigh(stiffness, mass):
    """Eigenvalues ω² (ascending) and M-orthonormal eigenvectors of K φ = ω² M φ."""
    chol = jnp.linalg.cholesky(mass)
    inv = jnp.linalg.inv(chol)
    values, vectors = jnp.linalg.eigh(inv @ stiffness @ inv.T)
    return values, inv.T @ vectors


def modal_damping(system, linear: int, ratios) -> Float[Array, "N N"]:
    """The viscous damping matrix that gives the in-vacuo modes of ``system`` (all N
    coordinates, the first ``linear`` flap–torsion, the rest lag) the damping ratios
    ``ratios``, lowest mode first (modes beyond them undamped; docs/theory.md §11.1):
    ``C = M Φ diag(2ζ_r ω_r) Φᵀ M`` over the M-orthonormal modes Φ of each block."""
    total = system.mass.shape[0]
    blocks = [slice(0, linear)] + ([slice(linear, total)] if total > linear else [])
    pairs = [_generalized_eigh(system.stiffness[b, b], system.mass[b, b]) for b in blocks]
    omega = jnp.sqrt(jnp.maximum(jnp.concatenate([v for v, _ in pairs]), 0.0))
    ratios = jnp.asarray(ratios, dtype=jnp.float64)[:total]
    ranked = jnp.zeros(total).at[: ratios.shape[0]].set(ratios)
    zeta = jnp.zeros(total).at[jnp.argsort(omega)].set(ranked)
    damping = jnp.zeros((total, total))
    start = 0
    for b, (_, shapes) in zip(blocks, pairs):
        k = shapes.shape[1]
        mp = system.mass[b, b] @ shapes
        rates = 2 * zeta[start:start + k] * omega[start:start + k]
        damping = damping.at[b, b].set(jnp.einsum("ir,r,jr->ij", mp, rates, mp))
        start += k
    return damping


def vacuum_modes(wing, modes=(4, 2, 2)) -> VacuumModes:
    """In-vacuo natural modes of ``wing`` (any structural model) on ``modes`` Galerkin
    coordinates per field (docs/theory.md §11.2)."""
    model, layout = model_and_layout(wing, modes)
    system = model.structural_system(layout, include_lag=True)
    n, total = layout.linear, layout.total
    values, shapes = _generalized_eigh(system.stiffness[:n, :n], system.mass[:n, :n])
    hz = jnp.sqrt(jnp.maximum(values, 0.0)) / (2 * jnp.pi)
    nf = layout.flap
    m_ww = system.mass[:nf, :nf]
    flap = jnp.einsum("ik,ij,jk->k", shapes[:nf], m_ww, shapes[:nf])
    if total > n:
        lag_values, lag_shapes = _generalized_eigh(system.stiffness[n:, n:],
                                                   system.mass[n:, n:])
        lag_hz = jnp.sqrt(jnp.maximum(lag_values, 0.0)) / (2 * jnp.pi)
    else:
        lag_hz, lag_shapes = jnp.zeros(0), jnp.zeros((0, 0))
    return VacuumModes(frequency_hz=hz, shapes=shapes, lag_frequency_hz=lag_hz,
                       lag_shapes=lag_shapes, flap_fraction=flap)
