"""The static limit of a loaded wing (docs/theory.md §13.2): the lowest speed at which its
stable static equilibrium ceases to exist, followed in speed from rest — a fold of the
equilibrium branch (a static limit point) or divergence. With no loads it is the
divergence speed, det K(U) = 0 (§6.2). Above it no deformed-wing flutter speed exists.

The equilibrium is continued over a grid of speeds (each solve from the previous
equilibrium, :func:`aerojax.static.equilibrium.solve`), and the first speed without a
converged stable equilibrium is bisected against the last with one, each trial started
from the last equilibrium found. A loss narrower than one grid step is not seen.
"""

from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float, Int

from aerojax.core.compile import jit
from aerojax.core.errors import AerojaxInputError, check_scalar
from aerojax.core.precision import require_x64
from aerojax.core.status import Status
from aerojax.model.loads import StaticLoads
from aerojax.model.structure import model_and_layout
from aerojax.static.equilibrium import EquilibriumStatus, check_loads, invalid_inputs, solve

#: Speeds of the continuation grid in (0, u_max].
LIMIT_GRID = 48
#: Relative width of the final bisection bracket.
LIMIT_RTOL = 1e-10
#: Bisection steps at most (the grid step halved this many times is far below rtol).
_BISECTIONS = 60


class StaticLimit(eqx.Module):
    """The static limit of a loaded wing.

    Attributes:
        speed: the lowest speed without a stable equilibrium [m/s]; inf where the
            equilibrium holds up to ``u_max``; 0 where there is none even at rest; NaN for
            invalid input.
        status: :class:`~aerojax.Status` — ``found``; ``not_found`` (stable to u_max);
            ``unstable_at_start`` (no stable equilibrium at rest); ``invalid_input``.
        tip: the tip deflection (flap w [m, down], twist [rad], lag [m]) of the last
            stable equilibrium, just below ``speed``.
        u_max: the end of the search [m/s].
    """

    speed: Float[Array, "..."]
    status: Int[Array, "..."]
    tip: Float[Array, "... 3"]
    u_max: Float[Array, "..."]

    @property
    def tip_deflection(self) -> Float[Array, "..."]:
        """Static tip deflection just below the limit [m, up positive]."""
        return -self.tip[..., 0]


def _stable(status):
    return status == EquilibriumStatus.CONVERGED


@partial(jit, static_argnames=("modes", "n_grid"))
def _static_limit(model, modes, loads, u_max, n_grid, rtol):
    invalid = invalid_inputs(model, u_max, loads) | ~(u_max > 0)
    model = model.neutralized(model.invalid_input()).prepared(modes)
    loads = loads.neutralized(loads.invalid_input())
    u_max = jnp.where(invalid, 1.0, u_max)
    grid = jnp.linspace(0.0, u_max, n_grid + 1)
    model, loads = jax.lax.stop_gradient((model, loads))

    def march(carry, u):
        q_prev, lost = carry
        q, status, _, _ = solve(model, u, modes, loads, q_prev)
        ok = _stable(status) & ~lost
        q = jnp.where(ok, q, q_prev)
        return (q, lost | ~ok), (ok, q)

    q0 = jnp.zeros(model.layout(modes).total)
    _, (ok, qs) = jax.lax.scan(march, (q0, jnp.asarray(False)), grid)
    at_rest = ok[0]
    lost = ~jnp.all(ok)
    first = jnp.argmin(ok)  # the first grid speed without a stable equilibrium
    lo, hi, q_lo = grid[jnp.maximum(first - 1, 0)], grid[first], qs[jnp.maximum(first - 1, 0)]

    def narrow(carry):
        lo, hi, q_lo, it = carry
        mid = 0.5 * (lo + hi)
        q, status, _, _ = solve(model, mid, modes, loads, q_lo)
        ok = _stable(status)
        return (jnp.where(ok, mid, lo), jnp.where(ok, hi, mid), jnp.where(ok, q, q_lo),
                it + 1)

    def wide(carry):
        lo, hi, _, it = carry
        return (hi - lo > rtol * hi) & (it < _BISECTIONS) & lost & at_rest

    lo, hi, q_lo, _ = jax.lax.while_loop(wide, narrow, (lo, hi, q_lo, 0))
    status = jnp.where(~at_rest, Status.UNSTABLE_AT_START,
                       jnp.where(lost, Status.FOUND, Status.NOT_FOUND))
    status = jnp.where(invalid, Status.INVALID_INPUT, status).astype(jnp.int32)
    speed = jnp.where(status == Status.FOUND, hi,
                      jnp.where(status == Status.NOT_FOUND, jnp.inf, 0.0))
    speed = jnp.where(invalid, jnp.nan, speed)
    return StaticLimit(speed=speed, status=status, tip=model.tip_shapes(modes) @ q_lo,
                       u_max=u_max)


def static_limit(wing, modes=(4, 2, 2), loads: StaticLoads | None = None, *, u_max=None,
                 n_grid: int = LIMIT_GRID, rtol: float = LIMIT_RTOL) -> StaticLimit:
    """The lowest speed at which ``wing`` under ``loads`` has no stable static
    equilibrium (docs/theory.md §13.2): where its deformed-wing flutter search must stop.

    Args:
        wing: any structural model :func:`aerojax.equilibrium` takes.
        modes: (flap, torsion, lag) mode counts.
        loads: :class:`~aerojax.StaticLoads` (None: no loads — the divergence speed).
        u_max: end of the search [m/s]; default 2 × ``wing.reference_speed()``.
        n_grid: speeds of the continuation grid in (0, u_max].
        rtol: relative width of the bisected bracket.

    Returns:
        :class:`StaticLimit`. A status, not derivatives: the speed carries none.
    """
    require_x64()
    model, modes = model_and_layout(wing, modes)
    loads = check_loads(loads)
    if u_max is None:
        u_max = 2.0 * model.reference_speed()
    else:
        check_scalar("u_max", u_max, positive=True)
    if not isinstance(n_grid, int) or isinstance(n_grid, bool) or n_grid < 2:
        raise AerojaxInputError(f"n_grid = {n_grid!r} is not allowed: it must be an integer >= 2")
    check_scalar("rtol", rtol, positive=True)
    return _static_limit(model, modes, loads, jnp.asarray(u_max, jnp.float64), n_grid,
                         jnp.asarray(rtol, jnp.float64))
