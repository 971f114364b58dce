"""Quasi-steady flutter of the geometrically exact beam about its static equilibrium
(docs/theory.md §14.6).

At speed U the beam is first solved for its equilibrium q*(U) (steady strips on the
deformed sections, :func:`aerojax.beam_equilibrium`). About it the small motions obey

    (M(q*) + M_a) δq̈ + C_a(U) δq̇ + K_T(q*, U) δq = 0,

M the beam's mass matrix at q*, K_T its tangent stiffness (the steady strips' stiffness
included), the structural viscous damping (:meth:`ExactBeam.damping_matrix`) with C_a, and
M_a, C_a(U) the quasi-steady strip mass and damping of docs/theory.md §5.1
acting on each element's deformed section (its plunge along t₃ and pitch about t₁,
:meth:`ExactBeam.section_rows`). The system is reduced to the ``modes`` lowest vibration
modes of the loaded beam in vacuum about q* (the bending slopes of an Euler–Bernoulli
section carry no mass, so the full system has no first-order form); the flutter speed is
the first zero of the largest real part of its oscillatory eigenvalues, by the eigenvalue
grid of :func:`aerojax.linear.boundary.eigenvalue_crossing`.
"""

from __future__ import annotations

import functools

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float, Int

from aerojax.aero.quasi_steady import quasi_steady_section
from aerojax.core import dense
from aerojax.core.compile import jit
from aerojax.core.errors import AerojaxInputError, check_scalar, check_static_number
from aerojax.linear.boundary import eigenvalue_crossing, oscillatory_real_parts
from aerojax.model import exact_beam as eb
from aerojax.model.structure import StripParts
from aerojax.static import exact_equilibrium as ee

#: Default vibration modes of the reduced system, grid speeds and relative tolerance.
DEFAULT_MODES = 12
DEFAULT_GRID = 24
DEFAULT_RTOL = 1e-8


class BeamFlutter(eqx.Module):
    """The quasi-steady flutter point of an exact beam about its equilibrium.

    Attributes:
        speed: U_F [m/s] (nan unless found).
        status: :class:`~aerojax.Status` code of the grid search (``found``,
            ``not_found`` below ``u_max``, ``unstable_at_start``, ``not_converged``).
        u_max: the upper end of the search [m/s].
    """

    speed: Float[Array, ""]
    status: Int[Array, ""]
    u_max: Float[Array, ""]


def _reduced_system(beam, loads, speed, q, count):
    """Mass, damping, stiffness on the ``count`` lowest in-vacuo modes about q."""
    m_s = beam.mass_matrix(q)
    k_vacuum = ee.tangent_stiffness(beam, loads, jnp.zeros_like(speed), q)
    k = ee.tangent_stiffness(beam, loads, speed, q)
    _, basis = ee.lowest_modes(k_vacuum, m_s, count)
    rows = beam.section_rows(q)[:, :2]  # (E, 2, m): plunge and pitch
    strips = StripParts(beam.chord / 2, beam.a_h, None)
    section = quasi_steady_section(beam, speed, strips)
    weight = beam.lengths[:, None, None]

    def strip_matrix(local):
        return jnp.einsum("eam,eab,ebn->mn", rows, weight * local, rows)

    mass = m_s + strip_matrix(section.mass)
    damping = beam.damping_matrix(q) + strip_matrix(section.damping)
    return tuple(basis.T @ x @ basis for x in (mass, damping, k))


def _eigenvalues(beam, loads, speed, count, steps):
    eq = ee.beam_equilibrium(beam, loads, speed, steps=steps)
    mass, damping, stiffness = _reduced_system(beam, loads, speed, eq.coordinates, count)
    n = mass.shape[0]
    minv = dense.solve_matrix(mass, jnp.eye(n))
    state = jnp.block([[jnp.zeros((n, n)), jnp.eye(n)],
                       [-minv @ stiffness, -minv @ damping]])
    lam = dense.eigvals(state)
    # no equilibrium, no eigenvalues: the margin is nan there (the search says so)
    found = eq.status == ee.BeamEquilibriumStatus.CONVERGED
    return jnp.where(found, lam, jnp.nan + 0j)


def beam_eigenvalues(beam: eb.ExactBeam, loads=None, speed=0.0, *,
                     modes: int = DEFAULT_MODES,
                     steps: int = ee.DEFAULT_LOAD_STEPS) -> Float[Array, " k"]:
    """The eigenvalues [1/s] of the quasi-steady aeroelastic system of ``beam`` linearized
    about its equilibrium under ``loads`` at ``speed`` [m/s], reduced to ``modes``
    vibration modes (see the module docstring); nan where the equilibrium did not
    converge or is unstable."""
    check_static_number("modes", modes, integer=True, minimum=1)
    if modes > 6 * beam.n_elements:
        raise AerojaxInputError(f"modes = {modes!r} is not allowed: the beam has "
                                f"{6 * beam.n_elements} coordinates")
    loads = eb.beam_loads(beam, eb.BeamLoads() if loads is None else loads)
    return _jit_eigenvalues(beam, loads, jnp.asarray(speed, float), modes, steps)


@functools.partial(jit, static_argnames=("count", "steps"))
def _jit_eigenvalues(beam, loads, speed, count, steps):
    return _eigenvalues(beam, loads, speed, count, steps)


def beam_flutter(beam: eb.ExactBeam, loads=None, *, u_max, modes: int = DEFAULT_MODES,
                 n_grid: int = DEFAULT_GRID, rtol: float = DEFAULT_RTOL,
                 steps: int = ee.DEFAULT_LOAD_STEPS) -> BeamFlutter:
    """The quasi-steady flutter speed of ``beam`` about its equilibrium under ``loads``
    (docs/theory.md §14.6), searched on (0, ``u_max``] [m/s] over ``n_grid`` grid speeds
    and refined to ``rtol``. Not yet differentiable (no implicit derivative of the
    crossing)."""
    check_scalar("u_max", u_max, positive=True)
    check_static_number("modes", modes, integer=True, minimum=1)
    check_static_number("n_grid", n_grid, integer=True, minimum=2)
    loads = eb.beam_loads(beam, eb.BeamLoads() if loads is None else loads)
    return _flutter(beam, loads, jnp.asarray(u_max, float), modes, n_grid,
                    jnp.asarray(rtol, float), steps)


@functools.partial(jit, static_argnames=("count", "n_grid", "steps"))
def _flutter(beam, loads, u_max, count, n_grid, rtol, steps):
    grid = jnp.linspace(u_max / n_grid, u_max, n_grid)
    speed, status = eigenvalue_crossing(
        lambda u: _eigenvalues(beam, loads, u, count, steps), oscillatory_real_parts, grid,
        rtol)
    return BeamFlutter(speed, status, u_max)
