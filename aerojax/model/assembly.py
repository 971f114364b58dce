"""Galerkin assembly of the modal equations (docs/theory.md §3; the paper's Eqs. (21)–(24)).

Generalized coordinates ``q = (W_1..W_nf, Θ_1..Θ_nt, V_1..V_nl)`` (flap, torsion, lag)
obey ``M q̈ + C(U) q̇ + K(U) q + f_nl(q) = 0``. All matrices are dimensional (SI): a row
is the virtual work of one mode, in N (flap, lag) or N·m (torsion) per unit modal
amplitude. Pure JAX, jit- and vmap-able over wings and speeds; mode counts are static.
"""

from typing import NamedTuple

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.core import dense
from aerojax.core.errors import AerojaxInputError
from aerojax.model.modes import MAX_MODES, mode_integrals
from aerojax.model.wing import Wing


class Modes(NamedTuple):
    """Mode counts per field; the paper's "4-2-2" is ``Modes(4, 2, 2)``."""

    flap: int
    torsion: int
    lag: int

    @property
    def linear(self) -> int:
        """Size of the linear flap–torsion system (lag decouples linearly, θ0 = 0)."""
        return self.flap + self.torsion

    @property
    def total(self) -> int:
        return self.flap + self.torsion + self.lag

    def __str__(self) -> str:
        return f"{self.flap}-{self.torsion}-{self.lag}"


def check_modes(modes) -> Modes:
    """Validate mode counts (flap, torsion, lag), each an integer in 1..MAX_MODES."""
    try:
        values = tuple(modes)
    except TypeError:
        values = None
    if values is None or len(values) != 3:
        raise AerojaxInputError(
            f"modes = {modes!r} is not allowed: it must be three integers "
            "(flap, torsion, lag), e.g. (4, 2, 2)"
        )
    for name, n in zip(Modes._fields, values):
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 1 <= n <= MAX_MODES:
            raise AerojaxInputError(
                f"modes.{name} = {n!r} is not allowed: it must be an integer in 1..{MAX_MODES}"
            )
    return Modes(*(int(n) for n in values))


class ModalSystem(eqx.Module):
    """``M q̈ + C q̇ + K q (+ f_nl(q)) = 0`` at one freestream speed."""

    mass: Float[Array, "n n"]
    damping: Float[Array, "n n"]
    stiffness: Float[Array, "n n"]


def project(section: Float[Array, "2 2"], span, modes: Modes, integrals) -> Array:
    """Project a (w, θ) section matrix on the flap and torsion modes: (nf+nt)².

    ``∫ψ_iψ_j``, ``∫ψ_iφ_k``, ``∫φ_kφ_l`` weight the ww, wθ/θw and θθ coefficients; the
    factor L converts ∫dξ to ∫dx.
    """
    nf, nt = modes.flap, modes.torsion
    pp = integrals.psi_psi[:nf, :nf]
    pf = integrals.psi_phi[:nf, :nt]
    ff = integrals.phi_phi
    top = jnp.concatenate([section[0, 0] * pp, section[0, 1] * pf], axis=1)
    bottom = jnp.concatenate([section[1, 0] * pf.T, section[1, 1] * ff], axis=1)
    return span * jnp.concatenate([top, bottom], axis=0)


def with_lag(flap_torsion: Array, lag: Array) -> Array:
    """Block-diagonal (flap–torsion, lag) matrix."""
    n1, n2 = flap_torsion.shape[0], lag.shape[0]
    return jnp.block([[flap_torsion, jnp.zeros((n1, n2))], [jnp.zeros((n2, n1)), lag]])


def structural_system(wing: Wing, modes, *, include_lag: bool = True) -> ModalSystem:
    """Structural mass, damping and stiffness (docs/theory.md §1, §3.4, §4)."""
    modes = Modes(*modes)
    ints = mode_integrals(*modes)
    L = wing.span
    zero = jnp.zeros(())
    mass = project(jnp.array([[wing.mass, wing.static_moment],
                               [wing.static_moment, wing.inertia]]), L, modes, ints)
    damping = project(jnp.array([[wing.c_flap, zero], [zero, wing.c_torsion]]), L, modes, ints)
    nf = modes.flap
    stiffness = jnp.block([
        [wing.ei_flap / L**3 * ints.psi2_psi2[:nf, :nf], jnp.zeros((nf, modes.torsion))],
        [jnp.zeros((modes.torsion, nf)), wing.gj / L * ints.phi1_phi1],
    ])
    if not include_lag:
        return ModalSystem(mass, damping, stiffness)
    nl = modes.lag
    lag_pp = ints.psi_psi[:nl, :nl]
    return ModalSystem(
        with_lag(mass, wing.mass * L * lag_pp),
        with_lag(damping, wing.c_lag * L * lag_pp),
        with_lag(stiffness, wing.ei_lag / L**3 * ints.psi2_psi2[:nl, :nl]),
    )


def nonlinear_tensor(modes) -> Float[Array, "nf nt nl"]:
    """``T_ikj = ∫ψ_i'' φ_k ψ_j'' dξ`` (docs/theory.md §3.5)."""
    modes = Modes(*modes)
    return jnp.asarray(mode_integrals(*modes).nonlinear)


def nonlinear_potential(wing: Wing, q: Float[Array, " n"], modes) -> Float[Array, ""]:
    """Hodges–Dowell cubic potential ``V_nl = (EI₂−EI₁)/L³ Σ T_ikj W_i Θ_k V_j`` [J]."""
    modes = Modes(*modes)
    w, t, v = jnp.split(q, [modes.flap, modes.linear])
    coef = (wing.ei_lag - wing.ei_flap) / wing.span**3
    return coef * jnp.einsum("ikj,i,k,j->", nonlinear_tensor(modes), w, t, v)


def nonlinear_force(wing: Wing, q: Float[Array, " n"], modes) -> Float[Array, " n"]:
    """``f_nl(q) = ∂V_nl/∂q`` — the quadratic Hodges–Dowell terms (docs/theory.md §1.4, §3.5)."""
    return jax.grad(nonlinear_potential, argnums=1)(wing, q, modes)


def companion(stiffness_term, damping_term) -> Float[Array, "2n 2n"]:
    """``[[0, I], [−S, −D]]`` from ``S = M⁻¹K`` and ``D = M⁻¹C`` (possibly scaled)."""
    n = stiffness_term.shape[0]
    top = jnp.concatenate([jnp.zeros((n, n)), jnp.eye(n)], axis=1)
    return jnp.concatenate([top, -jnp.concatenate([stiffness_term, damping_term], 1)], 0)


def state_matrix(system: ModalSystem) -> Float[Array, "2n 2n"]:
    """``A = [[0, I], [−M⁻¹K, −M⁻¹C]]`` of the first-order form."""
    n = system.mass.shape[0]
    rhs = dense.solve_matrix(system.mass, jnp.concatenate([system.stiffness, system.damping], 1))
    return companion(rhs[:, :n], rhs[:, n:])
