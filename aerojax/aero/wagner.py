"""Wagner's indicial lift in R.T. Jones' two-lag approximation, as augmented aerodynamic
states per Galerkin mode: a time-domain state-space model.

For a step change of 3/4-chord downwash the circulatory lift grows as Wagner's function,
approximated by R.T. Jones (NACA Report 681) as

    φ(s) = 1 − ψ₁ e^{−ε₁ s} − ψ₂ e^{−ε₂ s},   s = Ut/b,
    ψ₁ = 0.165, ψ₂ = 0.335, ε₁ = 0.0455, ε₂ = 0.3.

Duhamel's integral of φ gives the circulatory lift per unit span

    L_c = 2πρUb [ φ(0) w₃/₄ + Σ_j ψ_j ε_j (U/b) z_j ],   ż_j = w₃/₄ − ε_j (U/b) z_j,

one pair of lag states per strip. With strip theory the downwash field is a combination
of the flap and torsion modes, so each lag-state field is too: ``z_j = Σ_r z_{j,r}·mode_r``
with one augmented state per lag and per Galerkin mode (per plunge/pitch coordinate for
the typical section). On ``x = (q, q̇, z₁, z₂)`` (notation of :mod:`aerojax.aero.unsteady`):

    M q̈ = −(C₀ + φ₀ F D₁) q̇ − (K₀ + φ₀ F D₀) q − Σ_j ψ_j ε_j (U/b) F z_j
    ż_j = D₀ q + D₁ q̇ − ε_j (U/b) z_j,            φ₀ = 1 − ψ₁ − ψ₂.

A wing whose section varies along the span has these lag states per part of constant
section g (its own rates ε_j U/b_g and loads F_g, :class:`~aerojax.aero.unsteady.SplitSystem`).

In the frequency domain this is strip theory with C(k) = 1 − Σ ψ_j ik/(ik + ε_j)
(:func:`aerojax.aero.theodorsen.jones_approximation`), which the tests check.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.aero.theodorsen import JONES_EPS, JONES_PSI
from aerojax.aero.unsteady import split_system
from aerojax.core.dense import solve_matrix, spd_inverse
from aerojax.model.assembly import ModalSystem, state_matrix

__all__ = ["JONES_EPS", "JONES_PSI", "first_order_rhs", "full_state_matrix", "lag_rates",
           "wagner_state_matrix"]


def lag_rates(split, eps=JONES_EPS) -> Float[Array, "2 g"]:
    """The lag-state decay rates ε_j U/b_g [1/s] of every strip part g."""
    return jnp.asarray(eps)[:, None] * split.speed / split.semichords[None, :]


def wagner_state_matrix(split, psi=JONES_PSI, eps=JONES_EPS) -> Float[Array, "m m"]:
    """First-order matrix A on ``x = (q, q̇, z₁, z₂)`` of a :class:`SplitSystem`, with the
    indicial coefficients ``psi`` = (ψ₁, ψ₂) and ``eps`` = (ε₁, ε₂) (default R.T. Jones').

    ``z_j`` holds the lag states of every strip part, part by part (G·n each, G = 1 for a
    uniform wing): ``m = 2n + 2Gn``."""

    n = split.mass.shape[0]
    parts = split.semichords.shape[0]
    phi0 = 1.0 - sum(psi)
    structural = state_matrix(ModalSystem(*split.with_factor(phi0)))
    rates = lag_rates(split, eps)  # (2, G)
    # q̈ ← z_{j,g}: −M⁻¹ ψ_j (ε_j U/b_g) F_g, blocks ordered j-major, then g
    per_part = solve_matrix(split.mass, jnp.concatenate(list(split.load), axis=1))
    coupling = -jnp.einsum("jg,igk->ijgk", jnp.asarray(psi)[:, None] * rates,
                           per_part.reshape(n, parts, n)).reshape(n, 2 * parts * n)
    top = jnp.concatenate(
        [structural, jnp.concatenate([jnp.zeros((n, 2 * parts * n)), coupling], axis=0)],
        axis=1)
    # ż_{j,g} = D₀ q + D₁,g q̇ − (ε_j U/b_g) z_{j,g}
    drive = jnp.concatenate([jnp.broadcast_to(split.displacement, (2, parts, n, n)),
                             jnp.broadcast_to(split.rate, (2, parts, n, n))], axis=-1)
    lag_rows = jnp.concatenate(
        [drive.reshape(2 * parts * n, 2 * n), -jnp.diag(jnp.repeat(rates.reshape(-1), n))],
        axis=1)
    return jnp.concatenate([top, lag_rows], axis=0)


def _full_structure(model, modes):
    """(lag-block ModalSystem or None, number of all coordinates N)."""
    modes = model.layout(modes)
    if modes.total == modes.linear:
        return None, modes.total
    full = model.structural_system(modes, include_lag=True)
    n = modes.linear
    lag = ModalSystem(full.mass[n:, n:], full.damping[n:, n:], full.stiffness[n:, n:])
    return lag, modes.total


def full_state_matrix(model, speed, modes, psi=JONES_PSI,
                      eps=JONES_EPS) -> Float[Array, "m m"]:
    """Linear Wagner model on ALL coordinates, ``y = (q, q̇, z₁, z₂)``.

    ``q`` holds every generalized coordinate (flap, torsion and lag for a wing, N of
    them; lag is structural only), ``z`` the 2Gn lag states of the flap–torsion modes
    (G strip parts): ``m = 2N + 2Gn`` states. The typical section has ``q = (h, α)``.
    """

    split = split_system(model, speed, modes)
    a_ft = wagner_state_matrix(split, psi, eps)
    lag, n_all = _full_structure(model, modes)
    n = split.mass.shape[0]
    if lag is None:
        return a_ft
    n_lag = a_ft.shape[0] - 2 * n
    ft = np.concatenate([np.arange(n), n_all + np.arange(n), 2 * n_all + np.arange(n_lag)])
    lg = np.concatenate([np.arange(n, n_all), n_all + np.arange(n, n_all)])
    size = 2 * n_all + n_lag
    a = jnp.zeros((size, size))
    a = a.at[np.ix_(ft, ft)].set(a_ft)
    return a.at[np.ix_(lg, lg)].set(state_matrix(lag))


def first_order_rhs(model, speed, modes, *, nonlinear: bool = True, psi=JONES_PSI,
                    eps=JONES_EPS, force=None):
    """``f(t, y)`` of the Wagner time-domain model, ``y = (q, q̇, z₁, z₂)``.

    Linear part :func:`full_state_matrix`; the structural nonlinearity enters the
    accelerations as ``−M⁻¹ f_nl(q)``: the Hodges–Dowell terms for a wing
    (:func:`aerojax.nonlinear_force`) or the cubic pitch stiffness of a
    :class:`~aerojax.model.typical_section.TypicalSection`; a constant generalized force
    F (``force``, static loads, docs/theory.md §13.1) as ``+M⁻¹F``. Returns ``(rhs, N)``.
    """

    a = full_state_matrix(model, speed, modes, psi, eps)
    lag, n_all = _full_structure(model, modes)
    mass = split_system(model, speed, modes).mass
    if lag is not None:
        n = mass.shape[0]
        mass = jnp.block([[mass, jnp.zeros((n, n_all - n))],
                          [jnp.zeros((n_all - n, n)), lag.mass]])
    inv_mass = spd_inverse(mass)

    def rhs(t, y, args=None):
        dy = a @ y
        if nonlinear:
            acc = inv_mass @ model.nonlinear_force(y[:n_all], modes)
            dy = dy.at[n_all:2 * n_all].add(-acc)
        if force is not None:
            dy = dy.at[n_all:2 * n_all].add(inv_mass @ force)
        return dy

    return rhs, n_all
