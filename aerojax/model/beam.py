"""The Galerkin projection of the uniform cantilever beam (docs/theory.md §1, §3; the
paper's Eqs. (21)–(24)): structural mass, damping and stiffness on the flap, torsion and
lag modes, the Hodges–Dowell potential and the projections of static loads (§13.1). The
functions read the section properties of a :class:`~aerojax.Wing` (``span``, ``mass``,
``inertia``, ``static_moment``, the stiffnesses and dampings); :class:`~aerojax.Wing`'s
structural-model methods call them.
"""

import jax.numpy as jnp
from jaxtyping import Array, Float

from aerojax.model.assembly import ModalSystem, Modes, project, with_lag
from aerojax.model.modes import mode_integrals


def structural_system(wing, modes, *, include_lag: bool = True) -> ModalSystem:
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


def nonlinear_potential(wing, q: Float[Array, " n"], modes) -> Float[Array, ""]:
    """Hodges–Dowell cubic potential ``V_nl = (EI₂−EI₁)/L³ Σ T_ikj W_i Θ_k V_j`` [J]."""
    modes = Modes(*modes)
    w, t, v = jnp.split(q, [modes.flap, modes.linear])
    coef = (wing.ei_lag - wing.ei_flap) / wing.span**3
    return coef * jnp.einsum("ikj,i,k,j->", nonlinear_tensor(modes), w, t, v)


def strip_projection(wing, modes):
    """The Galerkin projection of a (w, θ) strip operator on the flap and torsion modes
    (docs/theory.md §3.3): a function of the 2×2 section matrix."""
    modes = Modes(*modes)
    ints = mode_integrals(*modes)
    return lambda section: project(section, wing.span, modes, ints)


def weight(wing, modes) -> Float[Array, "2 n"]:
    """Generalized weight per unit acceleration along +w (row 0: ∫mψ_i, ∫Sφ_k) and along
    +v (row 1: ∫mψ_j of the lag modes) [kg], the virtual work of gravity
    (docs/theory.md §13.1)."""
    modes = Modes(*modes)
    ints = mode_integrals(*modes)
    nf, nt, nl = modes
    L = wing.span
    zero = jnp.zeros
    vertical = jnp.concatenate([wing.mass * L * ints.psi_1[:nf],
                                wing.static_moment * L * ints.phi_1, zero(nl)])
    chordwise = jnp.concatenate([zero(nf + nt), wing.mass * L * ints.psi_1[:nl]])
    return jnp.stack([vertical, chordwise])


def line_loads(wing, modes):
    """The projection of a strip load the same along the span, ``(1, 2)``: force along +w
    [N/m] and nose-up moment [N·m/m], onto all coordinates (docs/theory.md §13.1)."""
    modes = Modes(*modes)
    ints = mode_integrals(*modes)
    nf, nl = modes.flap, modes.lag
    return lambda loads: wing.span * jnp.concatenate(
        [loads[0, 0] * ints.psi_1[:nf], loads[0, 1] * ints.phi_1, jnp.zeros(nl)])
