"""Galerkin assembly of the modal equations (docs/theory.md §3; the paper's Eqs. (21)–(24)).

Generalized coordinates ``q = (W_1..W_nf, Θ_1..Θ_nt, V_1..V_nl)`` (flap, torsion, lag)
obey ``M q̈ + C(U) q̇ + K(U) q + f_nl(q) = 0``. All matrices are dimensional (SI): a row
is the virtual work of one mode, in N (flap, lag) or N·m (torsion) per unit modal
amplitude. Pure JAX, jit- and vmap-able over wings and speeds; mode counts are static.
"""

from typing import NamedTuple

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.core import dense
from aerojax.core.errors import AerojaxInputError, is_concrete
from aerojax.model.modes import MAX_MODES, bending_modes, torsion_modes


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

    # The coordinate layout of a spanwise model: what its results hold ------------------
    #: Whether the coordinates describe fields along a span (False for the typical section).
    spanwise = True

    @property
    def state_description(self) -> str:
        """What a first-order state ``(q, q̇)`` holds, for error messages."""
        return f"the modal displacements then velocities for modes {self}"

    def field_shapes(self, xi) -> Float[Array, "3 k n"]:
        """``S[f, s, :] @ q`` is field f (flap [m], twist [rad], lag [m]) at the span
        fractions ``xi`` (docs/theory.md §3.1)."""
        nf, nt, nl = self
        if not is_concrete(xi):  # a traced station (a load's): the same rows in JAX
            xi = jnp.reshape(xi, (-1,))
            zeros = jnp.zeros((xi.size, self.total))
            return jnp.stack([zeros.at[:, :nf].set(bending_modes(xi, nf, xp=jnp)),
                              zeros.at[:, nf:nf + nt].set(torsion_modes(xi, nt, xp=jnp)),
                              zeros.at[:, nf + nt:].set(bending_modes(xi, nl, xp=jnp))])
        xi = np.asarray(xi, dtype=np.float64)
        out = np.zeros((3, xi.size, self.total))
        out[0, :, :nf] = bending_modes(xi, nf)
        out[1, :, nf:nf + nt] = torsion_modes(xi, nt)
        out[2, :, nf + nt:] = bending_modes(xi, nl)
        return jnp.asarray(out)

    def tip_shapes(self) -> Float[Array, "3 n"]:
        """Rows map ``q`` to the tip flap [m], tip twist [rad] and tip lag [m]."""
        return self.field_shapes(np.ones(1))[:, 0, :]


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
