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

from . import _dense as dense
from ._compile import jit
from ._errors import NONNEGATIVE, AerojaxInputError, is_concrete, real_array
from ._precision import require_x64
from .assembly import ModalSystem, Modes
from .wing import AnyWing, Wing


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


def linear_system(wing: Wing, speed, modes: Modes) -> ModalSystem:
    """Quasi-steady ``M, C(U), K(U)`` of the flap–torsion system (the paper's Eqs. of motion) of a
    :class:`Wing` or :class:`~aerojax.TypicalSection` (``q = (h, α)``)."""
    from .unsteady import quasi_steady_system

    return quasi_steady_system(wing, speed, modes, include_lag=False)


def linear_state_matrix(wing: Wing, speed, modes: Modes,
                        aero: str = "quasi_steady") -> Float[Array, "k k"]:
    """State matrix of the flap–torsion system at ``speed``.

    ``aero="quasi_steady"`` (strip theory): ``x = (q, q̇)``, 2n states. ``aero="wagner"``:
    Wagner/Jones augmented states ``x = (q, q̇, z₁, z₂)``, 4n states
    (:mod:`aerojax.wagner`). ``wing`` may also be a :class:`~aerojax.TypicalSection`.
    Theodorsen's C(k) has no state matrix (frequency domain; see :mod:`aerojax.pk`).
    """
    if aero == "quasi_steady":
        return state_matrix(linear_system(wing, speed, modes))
    if aero == "wagner":
        from .unsteady import split_system
        from .wagner import wagner_state_matrix

        return wagner_state_matrix(split_system(wing, speed, modes))
    raise AerojaxInputError(
        f"aero = {aero!r} is not allowed here: a state matrix exists for 'quasi_steady' and "
        "'wagner' (Theodorsen's C(k) is frequency-domain: use the p-k search)")


def system_eigenvalues(wing: Wing, speed, modes: Modes) -> Complex[Array, " 2n"]:
    """Eigenvalues of the linear flap–torsion system at one speed (unordered)."""
    return dense.eigvals(linear_state_matrix(wing, speed, modes))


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
def _eigenvalues(wing, speeds, modes, track, aero="quasi_steady"):
    if aero == "theodorsen":
        from .pk import pk_branches

        return EigenBranches(speeds, pk_branches(wing, speeds, modes, aero))
    values = jax.vmap(
        lambda u: dense.eigvals(linear_state_matrix(wing, u, modes, aero)))(speeds)
    return EigenBranches(speeds, track_branches(values) if track else values)


def eigenvalues(wing: AnyWing, speeds, modes=(4, 2, 2), *, track: bool = True,
                aero: str = "quasi_steady") -> EigenBranches:
    """Eigenvalues of the linear aeroelastic system at each of ``speeds`` [m/s].

    Args:
        wing: a :class:`Wing`, :class:`NondimensionalWing` or
            :class:`~aerojax.TypicalSection` (whose ``modes`` are ignored).
        speeds: 1-D array of freestream speeds [m/s], finite and >= 0.
        modes: (flap, torsion, lag) mode counts; lag does not enter the linear system.
        track: order the eigenvalues into continuous branches (see :func:`track_branches`).
        aero: ``"quasi_steady"`` (strip theory; 2n eigenvalues), ``"wagner"`` (4n: the
            2n structural ones and the 2n real aerodynamic-lag roots, :mod:`aerojax.wagner`)
            or ``"theodorsen"`` (the n p-k roots p = g + iω with ω > 0 of
            :mod:`aerojax.pk`, continued from ``speeds[0]`` in the given order, which
            should be increasing; tracked by construction).
    """
    require_x64()
    from .unsteady import check_aero, model_and_modes

    aero = check_aero(aero)
    model, modes = model_and_modes(wing, modes)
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
    return _eigenvalues(model, speeds, modes, track, aero)
