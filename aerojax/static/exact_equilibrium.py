"""Large-deflection static equilibrium of the geometrically exact beam and its vibration
about it (docs/theory.md §14.2–14.3).

The equilibrium solves R(q) = 0 (:func:`aerojax.model.exact_beam.residual`) by Newton
(``optimistix.Newton``) with continuation in load: the loads are applied in ``steps``
equal increments, each solve starting from the previous equilibrium. Derivatives with
respect to the beam and the loads are the implicit function theorem's at the full-load
root, never derivatives of the iterations. A solve that does not converge,
or whose tangent stiffness is not positive at the answer (a buckled or unstable
equilibrium), says so in its status.
"""

from __future__ import annotations

import functools

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float, Int

from aerojax.aero.beam_strips import aerodynamic_forces
from aerojax.core import block_tridiagonal, dense
from aerojax.core.compile import jit
from aerojax.core.errors import AerojaxInputError, check_static_number
from aerojax.core.precision import require_x64
from aerojax.core.status import StatusCode
from aerojax.model import exact_beam as eb
from aerojax.model import rotation

#: Newton's relative tolerance on the scaled coordinates and its iterations per load step.
DEFAULT_RTOL = 1e-10
DEFAULT_MAX_STEPS = 40
#: Load increments of the continuation.
DEFAULT_LOAD_STEPS = 8
#: A converged equilibrium has ‖R‖ (scaled) at most this, or ten times its rounding floor
#: (:func:`rounding_floor`).
RESIDUAL_TOL = 1e-8


class BeamEquilibriumStatus(StatusCode):
    """Outcome of :func:`beam_equilibrium`."""

    CONVERGED = 0, "Newton converged at every load step and the residual is small"
    NOT_CONVERGED = 1, ("Newton did not converge at some load step in max_steps iterations "
                        "(more load steps may help)")
    UNSTABLE = 2, ("an equilibrium was found but its tangent stiffness is not positive: "
                   "it is buckled or unstable")


class BeamEquilibrium(eqx.Module):
    """A static equilibrium of an exact beam.

    Attributes:
        coordinates: q, shape (N, 6): each node's displacement [m] and Wiener–Milenković
            rotation parameters (:mod:`aerojax.model.rotation`).
        positions: deformed node positions, root included, shape (N + 1, 3) [m] (span,
            aft, down).
        status: :class:`BeamEquilibriumStatus` code.
        residual: the scaled residual ‖R‖∞.
        stiffness_margin: the smallest real part of the eigenvalues of the tangent
            stiffness K_T at the equilibrium (aerodynamic stiffness included), on the
            scaled coordinates and equations (bending stiffness / span ≈ 1): ≤ 0 where
            the equilibrium has buckled or diverged (a status: no derivatives).
        newton_steps: Newton iterations over all load steps.
    """

    coordinates: Float[Array, "n 6"]
    positions: Float[Array, "n1 3"]
    status: Int[Array, ""]
    residual: Float[Array, ""]
    stiffness_margin: Float[Array, ""]
    newton_steps: Int[Array, ""]

    @property
    def tip_displacement(self) -> Float[Array, " 3"]:
        """The tip's displacement (span, aft, down) [m]."""
        return self.coordinates[..., -1, :3]

    @property
    def tip_deflection(self) -> Float[Array, ""]:
        """The tip's deflection up (−b₃) [m]."""
        return -self.coordinates[..., -1, 2]

    @property
    def tip_rotation(self) -> Float[Array, " 3"]:
        """The tip section's rotation vector φ n in the wing frame [rad] (its b₁ component
        is the tip twist, nose up, where the rotation is small about the other axes)."""
        return rotation.rotation_vector(rotation.quaternion(self.coordinates[..., -1, 3:]))

    @property
    def status_label(self) -> str:
        return BeamEquilibriumStatus.label_of(self.status)


def _scales(beam: eb.ExactBeam):
    """Coordinate scale (span for displacements, 1 for rotations) and residual scale
    (bending stiffness / span; force rows × span): the scaled tangent is O(1) in bending."""
    span = jax.lax.stop_gradient(beam.span)
    stiff = jax.lax.stop_gradient(jnp.max(beam.stiffness[:, 3:, 3:]))
    coordinate = jnp.array([span, span, span, 1.0, 1.0, 1.0])
    return coordinate, coordinate / (stiff / span)


def static_residual(beam: eb.ExactBeam, loads: eb.BeamLoads, speed, q):
    """R(q) of the beam in the air at ``speed`` U [m/s]: the structural residual
    (:func:`aerojax.model.exact_beam.residual`) less the steady strip loads
    (:func:`aerojax.aero.beam_strips.aerodynamic_forces`), docs/theory.md §14.4."""
    return eb.residual(beam, loads, q) - aerodynamic_forces(beam, speed, loads.root_angle, q)


def scaled_residual(beam, loads, speed, x):
    """The residual on scaled coordinates x = q/scale, scaled to O(1)."""
    coordinate, force = _scales(beam)
    return static_residual(beam, loads, speed, x * coordinate) * force


def tangent_stiffness(beam: eb.ExactBeam, loads: eb.BeamLoads, speed,
                      q) -> Float[Array, "m m"]:
    """∂R/∂q on the flattened coordinates, the aerodynamic stiffness at ``speed``
    included (the block-tridiagonal Jacobian of the residual, as dense)."""
    return block_tridiagonal.jacobian(lambda x: static_residual(beam, loads, speed, x),
                                      q).dense()


def rounding_floor(beam: eb.ExactBeam):
    """The scaled residual's rounding floor: the element chords are differences of node
    positions, so an extension or shear strain carries an error of about N·eps, which the
    stiff extension (EA ≫ EI/L²) turns into a force."""
    stiff = jnp.max(beam.stiffness[:, 3:, 3:])
    axial = jnp.max(beam.stiffness[:, :3, :3])
    return jax.lax.stop_gradient(
        64 * beam.n_elements * jnp.finfo(jnp.float64).eps * axial * beam.span**2 / stiff)


def _newton(beam, loads, speed, start, rtol, max_steps):
    """Newton from ``start`` (scaled coordinates) with the block-tridiagonal tangent
    (:func:`aerojax.core.block_tridiagonal.newton`). The residual's tolerance is its
    rounding floor, or rtol/100."""
    return block_tridiagonal.newton(
        lambda x: scaled_residual(beam, loads, speed, x), start, rtol=rtol,
        atol=jnp.maximum(rtol * 1e-2, rounding_floor(beam)), max_steps=max_steps)


@functools.partial(jit, static_argnames=("steps", "max_steps"))
def _solve(beam, loads, speed, start, rtol, steps, max_steps):
    """The equilibrium from ``start`` (scaled coordinates) with the loads applied in
    ``steps`` increments (1: Newton at the full load from ``start``)."""
    coordinate, _ = _scales(beam)
    n = beam.n_elements
    fixed_beam, fixed_loads, fixed_speed, start = jax.lax.stop_gradient(
        (beam, loads, speed, start))

    def step(carry, factor):
        x, ok, count, _ = carry
        result = _newton(fixed_beam, fixed_loads.scaled(factor), fixed_speed, x, rtol,
                         max_steps)
        return (result.value, ok & result.converged, count + result.steps,
                result.jacobian), None

    factors = jnp.arange(1, steps + 1) / steps
    empty = block_tridiagonal.Blocks(*(jnp.zeros((n, 6, 6)) for _ in range(3)))
    (root, ok, count, tangent), _ = jax.lax.scan(
        step, (start, jnp.array(True), jnp.array(0), empty), factors)

    def equations(beam_, loads_, speed_, v):
        return scaled_residual(beam_, loads_, speed_, v)

    # The derivatives: x = x* − J⁻¹ R(x*; beam, loads) with x* and J held fixed has the
    # value of x* (one more Newton correction) and the implicit function theorem's
    # derivative −J⁻¹ ∂R/∂p, J the tangent at the root that Newton returns. (Measured:
    # differentiating optimistix's implicit adjoint through the continuation instead
    # compiles the gradient of a 16-element beam in ~30 s.)
    x = root - block_tridiagonal.solve(tangent, equations(beam, loads, speed, root))
    q = x * coordinate
    res = jnp.max(jnp.abs(equations(fixed_beam, fixed_loads, fixed_speed,
                                    jax.lax.stop_gradient(x))))
    margin = jnp.min(dense.eigvals(tangent.dense()).real)
    ok = ok & (res <= jnp.maximum(RESIDUAL_TOL, 10 * rounding_floor(beam)))
    status = jnp.where(ok, jnp.where(margin > 0, BeamEquilibriumStatus.CONVERGED,
                                     BeamEquilibriumStatus.UNSTABLE),
                       BeamEquilibriumStatus.NOT_CONVERGED)
    return BeamEquilibrium(q, beam.positions(q), status, res, margin, count)


def beam_equilibrium(beam: eb.ExactBeam, loads=None, speed=0.0, *,
                     steps: int = DEFAULT_LOAD_STEPS,
                     rtol: float = DEFAULT_RTOL,
                     max_steps: int = DEFAULT_MAX_STEPS) -> BeamEquilibrium:
    """The static equilibrium of ``beam`` (:func:`aerojax.exact_beam`) under ``loads``
    (:class:`~aerojax.model.exact_beam.BeamLoads`, or a :class:`~aerojax.StaticLoads`:
    root angle, gravity and a dead force and moment at a node; default none) in the air
    at ``speed`` U [m/s] (steady strip loads on the deformed beam, docs/theory.md §14.4;
    0: in vacuum), by Newton with ``steps`` load increments (docs/theory.md §14.2).
    Differentiable with respect to the beam's properties, the loads and the speed
    (implicit function theorem); jit-compiled, vmappable over loads and speeds."""
    require_x64()
    loads = eb.BeamLoads() if loads is None else loads
    check_static_number("steps", steps, integer=True, minimum=1)
    check_static_number("max_steps", max_steps, integer=True, minimum=1)
    return _solve(beam, eb.beam_loads(beam, loads), jnp.asarray(speed, float),
                  jnp.zeros((beam.n_elements, 6)), jnp.asarray(rtol, float), steps, max_steps)


@functools.partial(jit, static_argnames=("steps", "continuation"))
def _equilibria(beam, loads, speeds, steps, continuation):
    rtol = jnp.asarray(DEFAULT_RTOL)
    rest = jnp.zeros((beam.n_elements, 6))
    if not continuation:
        return jax.vmap(lambda u: _solve(beam, loads, u, rest, rtol, steps,
                                         DEFAULT_MAX_STEPS))(speeds)
    coordinate, _ = _scales(beam)
    first = _solve(beam, loads, speeds[0], rest, rtol, steps, DEFAULT_MAX_STEPS)

    def along(start, speed):
        eq = _solve(beam, loads, speed, start, rtol, 1, DEFAULT_MAX_STEPS)
        # the next speed starts from this equilibrium if there is one, else from the last
        found = eq.status != BeamEquilibriumStatus.NOT_CONVERGED
        return jnp.where(found, eq.coordinates / coordinate, start), eq

    _, others = jax.lax.scan(along, first.coordinates / coordinate, speeds[1:])
    return jax.tree_util.tree_map(lambda a, b: jnp.concatenate([a[None], b]), first, others)


def beam_equilibria(beam: eb.ExactBeam, loads, speeds, *, steps: int = DEFAULT_LOAD_STEPS,
                    continuation: bool = False) -> BeamEquilibrium:
    """:func:`beam_equilibrium` at each of the 1-D array ``speeds`` [m/s] in one program
    (compiled once per mesh and batch size). ``continuation=False``: each from rest by
    continuation in load, vmapped; True: in order, the first from rest, each next one by
    Newton at the full load from the previous equilibrium (continuation in speed: it
    reaches equilibria near divergence that a solve from rest misses; a speed that fails
    says ``not_converged`` and the next starts from the last equilibrium found)."""
    require_x64()
    if not isinstance(continuation, bool):
        raise AerojaxInputError(f"continuation = {continuation!r} is not allowed: it must "
                                "be a bool")
    check_static_number("steps", steps, integer=True, minimum=1)
    return _equilibria(beam, eb.beam_loads(beam, loads),
                       jnp.atleast_1d(jnp.asarray(speeds, dtype=jnp.float64)), steps,
                       continuation)


def beam_vibration(beam: eb.ExactBeam, loads, q, count: int = 6, *, speed=0.0):
    """The lowest ``count`` natural frequencies [rad/s] of the beam linearized about the
    configuration q (an equilibrium under ``loads``): K_T φ = ω² M(q) φ with K_T = ∂R/∂q,
    the load stiffness (and at ``speed`` the steady aerodynamic stiffness) included
    (docs/theory.md §14.3). Massless coordinates (the bending
    slopes of an Euler–Bernoulli section) have no frequency; the eigenvalues of K_T⁻¹M
    are used so that they drop out. Returns (frequencies, mode shapes (count, N, 6));
    jit-compiled."""
    check_static_number("count", count, integer=True, minimum=1)
    if count > 6 * beam.n_elements:
        raise AerojaxInputError(f"count = {count!r} is not allowed: the beam has "
                                f"{6 * beam.n_elements} coordinates")
    return _vibration(beam, eb.beam_loads(beam, loads), jnp.asarray(speed, float), q, count)


def lowest_modes(stiffness, mass, count):
    """The ``count`` lowest modes of K φ = ω² M φ with a singular M (massless coordinates):
    from the largest eigenvalues μ = 1/ω² of K⁻¹M. Returns (ω [rad/s], shapes as the
    columns of a (m, count) matrix)."""
    mu, vectors = dense.eig(dense.solve_matrix(stiffness, mass))
    order = jnp.argsort(-mu.real)[:count]
    return 1.0 / jnp.sqrt(mu.real[order]), vectors[:, order].real


@functools.partial(jit, static_argnames=("count",))
def _vibration(beam, loads, speed, q, count):
    omega, shapes = lowest_modes(tangent_stiffness(beam, loads, speed, q),
                                 beam.mass_matrix(q), count)
    return omega, shapes.T.reshape(count, q.shape[0], 6)
