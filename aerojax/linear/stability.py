"""Linear stability: eigenvalues of the first-order aeroelastic system versus U
(the paper's §3.1, Figs. 3–8).

The linearized equations ``M q̈ + C(U) q̇ + K(U) q = 0`` become ``ẋ = A(U) x`` with
``x = (q, q̇)`` and ``A = [[0, I], [−M⁻¹K, −M⁻¹C]]``. Each eigenvalue λ gives damping
``Re λ`` [1/s] and frequency ``Im λ`` [rad/s]. Lag decouples from flap and torsion when
θ₀ = 0, so only the flap–torsion block enters (its lag modes are structural only).
"""

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Complex, Float

from aerojax.aero.models import as_aero
from aerojax.core import dense
from aerojax.core.compile import jit
from aerojax.core.errors import NONNEGATIVE, AerojaxInputError, is_concrete, real_array
from aerojax.core.precision import require_x64
from aerojax.linear.deformed import deformed_eigenvalues
from aerojax.linear.pk import pk_branches
from aerojax.linear.state_space import linear_state_matrix
from aerojax.model.loads import StaticLoads
from aerojax.model.structure import model_and_layout
from aerojax.model.wing import AnyWing
from aerojax.static.equilibrium import check_loads


def track_branches(values: Complex[Array, "s k"]) -> Complex[Array, "s k"]:
    """Reorder eigenvalues along the first axis so that each column is a continuous branch.

    Each step matches the new eigenvalues to a linear extrapolation of the previous two
    (greedy nearest assignment), so crossing and veering branches keep their identity
    instead of being re-sorted.
    """
    k = values.shape[1]

    def match(prediction, current):
        cost = jnp.abs(prediction[:, None] - current[None, :])
        order = jnp.zeros(k, dtype=int)

        def pick(_, carry):
            cost, order = carry
            flat = jnp.argmin(cost)
            i, j = flat // k, flat % k
            order = order.at[i].set(j)
            cost = cost.at[i, :].set(jnp.inf).at[:, j].set(jnp.inf)
            return cost, order

        _, order = jax.lax.fori_loop(0, k, pick, (cost, order))
        return current[order]

    def step(carry, current):
        prev2, prev1 = carry
        ordered = match(2 * prev1 - prev2, current)
        return (prev1, ordered), ordered

    first = values[0][jnp.lexsort((values[0].imag, values[0].real))]
    if values.shape[0] == 1:
        return first[None]
    second = match(first, values[1])
    _, rest = jax.lax.scan(step, (first, second), values[2:])
    return jnp.concatenate([first[None], second[None], rest], axis=0)


class EigenBranches(eqx.Module):
    """Eigenvalues of the linear system over a speed grid (Figs. 3–8).

    Attributes:
        speeds: the freestream speeds [m/s], shape (s,).
        values: eigenvalues λ [1/s], shape (s, 2n); with tracking, column j is one
            continuous branch.
    """

    speeds: Float[Array, " s"]
    values: Complex[Array, "s k"]

    @property
    def damping(self) -> Float[Array, "s k"]:
        """Re λ [1/s]."""
        return self.values.real

    @property
    def frequency_hz(self) -> Float[Array, "s k"]:
        """Im λ / 2π [Hz]."""
        return self.values.imag / (2 * jnp.pi)


@partial(jit, static_argnames=("modes", "track", "aero"))
def _eigenvalues(wing, speeds, modes, track, aero, loads=None):
    wing = wing.prepared(modes)
    if loads is not None:
        values = deformed_eigenvalues(wing, loads, speeds, modes, aero)
        tracked = track and aero.has_state_matrix  # p-k roots: tracked by construction
        return EigenBranches(speeds, track_branches(values) if tracked else values)
    if not aero.has_state_matrix:
        return EigenBranches(speeds, pk_branches(wing, speeds, modes, aero))
    values = jax.vmap(
        lambda u: dense.eigvals(linear_state_matrix(wing, u, modes, aero)))(speeds)
    return EigenBranches(speeds, track_branches(values) if track else values)


def eigenvalues(wing: AnyWing, speeds, modes=(4, 2, 2), *, track: bool = True,
                aero="quasi_steady", loads: StaticLoads | None = None) -> EigenBranches:
    """Eigenvalues of the linear aeroelastic system at each of ``speeds`` [m/s].

    Args:
        wing: a :class:`Wing`, :class:`NondimensionalWing` or
            :class:`~aerojax.TypicalSection` (whose ``modes`` are ignored).
        speeds: 1-D array of freestream speeds [m/s], finite and >= 0.
        modes: (flap, torsion, lag) mode counts; lag does not enter the linear system.
        track: order the eigenvalues into continuous branches (see :func:`track_branches`).
        aero: an aerodynamic model (:mod:`aerojax.aero.models`) or its name:
            ``"quasi_steady"`` (strip theory; 2n eigenvalues), ``"wagner"`` (4n: the
            2n structural ones and the 2n real aerodynamic-lag roots, :mod:`aerojax.aero.wagner`)
            or ``"theodorsen"`` (the n p-k roots p = g + iω with ω > 0 of
            :mod:`aerojax.linear.pk`, continued from ``speeds[0]`` in the given order, which
            should be increasing; tracked by construction).
        loads: :class:`~aerojax.StaticLoads`: the eigenvalues of the deformed wing,
            linearized about its static equilibrium at each speed on all coordinates
            (2N, Wagner 2N + its lag roots; Theodorsen the N p-k roots; docs/theory.md
            §13.3). None (default): the straight wing.
    """
    require_x64()
    aero = as_aero(aero)
    model, modes = model_and_layout(wing, modes)
    given = speeds
    if is_concrete(speeds):
        speeds = real_array("speeds", speeds)
    if jnp.ndim(speeds) > 1 or jnp.size(speeds) == 0:
        raise AerojaxInputError(
            f"speeds = {given!r} (shape {jnp.shape(speeds)}) is not allowed: it must be one "
            "speed or a non-empty 1-D array of them")
    NONNEGATIVE.check("speeds", speeds)
    if not isinstance(track, bool):
        raise AerojaxInputError(f"track = {track!r} is not allowed: it must be a bool")
    speeds = jnp.atleast_1d(jnp.asarray(speeds, dtype=jnp.float64))
    if loads is not None:
        loads = check_loads(loads)
    return _eigenvalues(model, speeds, modes, track, aero, loads)
