"""Nonlinear time response of the wing or the typical section (docs/theory.md §1.3, §3; the
paper's §3.3, Figs. 12–13).

The Galerkin equations ``M q̈ + C(U) q̇ + K(U) q + f_nl(q) = 0`` (flap, torsion and lag
modes, :func:`aerojax.assemble` and :func:`aerojax.nonlinear_force`) are written in first
order, ``y = (q, q̇)``,

    ẏ = [q̇,  −M⁻¹ (C q̇ + K q + f_nl(q))],

and integrated with diffrax: by default the explicit 8th-order Dormand–Prince method
(``Dopri8``) with an adaptive PI(D) step-size controller at ``rtol = 1e-8`` and
``atol = 1e-12`` (the state mixes metres, radians and their rates, whose LCO values lie
between 1e-4 and 10, so the relative tolerance governs). Everything is pure JAX and jitted;
:func:`simulate` can be ``jax.vmap``-ed over the speed and the initial condition.

Fields are ``w(x,t) = Σ W_i ψ_i(x/L)`` (flap, m, down), ``θ(x,t) = Σ Θ_k φ_k(x/L)`` (twist,
rad, nose up), ``v(x,t) = Σ V_j ψ_j(x/L)`` (lag, m, aft), with the mode shapes of
:mod:`aerojax.model.modes` (normalized to ψ_n(1) = ±2). A response whose tip deflection passes
``runaway_limit`` (default: tip flap or lag of one span, or one radian of twist — far
outside the second-order model's validity) stops there with status ``RUNAWAY``; it never
overflows.

A :class:`~aerojax.TypicalSection` runs through the same code on ``q = (h, α)`` (plunge
[m], down; pitch [rad], nose up; its ``modes`` argument is ignored): ``M, C, K`` are the
one-strip quasi-steady (or Wagner) operators of :mod:`aerojax.aero.unsteady`, ``f_nl`` its cubic
pitch stiffness ``(0, K_α β_α α³)``. Its results carry :data:`SECTION` as ``modes``: the
"tip" flap is the plunge h, the "tip" twist the pitch α, the lag is absent (zeros), there
are no spanwise stations, and the runaway test reads ``|h|/b`` and ``|α|``. The default
disturbance is α₀ = 1° at rest (:func:`section_pitch_state`, as Lee, Price & Wong start
their cubic-stiffness runs).
"""

from functools import partial

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from aerojax.aero.loads import applied_loads
from aerojax.aero.models import QuasiSteady, as_aero, as_time_domain_aero
from aerojax.aero.quasi_steady import assemble
from aerojax.core.compile import THROUGHPUT, jit
from aerojax.core.errors import (
    FINITE,
    NONNEGATIVE,
    POSITIVE,
    AerojaxInputError,
    any_invalid,
    check_scalar,
    check_static_number,
    is_concrete,
    real_array,
)
from aerojax.core.precision import require_x64
from aerojax.core.status import StatusCode
from aerojax.model.assembly import Modes
from aerojax.model.structure import StructuralModel, model_and_layout
from aerojax.model.typical_section import (
    DEFAULT_SECTION_PITCH,
    SECTION,
    TypicalSection,
    section_pitch_state,
)
from aerojax.model.wing import AnyWing, Wing, tip_flap_state
from aerojax.static.equilibrium import check_loads
from aerojax.static.equilibrium import solve as solve_equilibrium

#: Default tolerances of the adaptive step-size controller.
DEFAULT_RTOL = 1e-8
DEFAULT_ATOL = 1e-12
#: Default step budget per :func:`simulate` call (ample for seconds of simulated time).
DEFAULT_MAX_STEPS = 1_000_000
#: Default runaway thresholds (each structural model's ``runaway_limit``): tip |w|/L, |θ|
#: [rad], |v|/L for a wing; |h|/b, |α| [rad] for a typical section.
DEFAULT_RUNAWAY_LIMIT = Wing.runaway_limit
DEFAULT_SECTION_RUNAWAY_LIMIT = TypicalSection.runaway_limit

__all__ = ["DEFAULT_SECTION_PITCH", "SECTION", "ResponseStatus", "TimeResponse", "energy",
           "first_order_rhs", "section_pitch_state", "simulate", "tip_flap_state"]

_SOLVERS = {
    "dopri8": diffrax.Dopri8,
    "dopri5": diffrax.Dopri5,
    "tsit5": diffrax.Tsit5,
}


class ResponseStatus(StatusCode):
    """Outcome of a time integration."""

    COMPLETED = 0, "integrated to t_end"
    RUNAWAY = 1, "the tip deflection passed runaway_limit; later samples are inf"
    MAX_STEPS = 2, "the step budget ran out before t_end; later samples are inf"
    FAILED = 3, "the solver failed otherwise (step size collapse, non-finite state)"
    INVALID_INPUT = 4, ("a traced model field, speed, t_end, y0 or option is non-finite or "
                        "out of range; nothing was integrated and the samples are nan")


def first_order_rhs(wing: StructuralModel, speed, modes: Modes, *,
                    nonlinear: bool = True, aero=QuasiSteady(), loads=None):
    """``f(t, y)`` of ``ẏ = f`` with ``y = (q, q̇)``: the model's equations of motion.

    ``modes`` is the model's coordinate layout (a typical section: :data:`SECTION`,
    ``q = (h, α)``). With Wagner aerodynamics ``y = (q, q̇, z₁, z₂)``, two lag states per
    flap/torsion coordinate (:func:`aerojax.aero.wagner.first_order_rhs`). ``loads``
    (:class:`~aerojax.StaticLoads`) add their constant generalized force (docs/theory.md
    §13.1).
    """
    force = None if loads is None else applied_loads(wing, speed, modes, loads)
    return as_aero(aero).first_order_rhs(wing, speed, modes, nonlinear=nonlinear,
                                         force=force)[0]


def trimmed_start(wing, speed, modes, loads, y0, from_trim: bool):
    """``(loads, y0)`` inside a solver: invalid traced loads replaced by none (the caller
    marks the result), and with ``from_trim`` the static equilibrium q* added to the
    default disturbance ``y0`` (docs/theory.md §13.4)."""
    if loads is None:
        return None, y0
    loads = loads.neutralized(loads.invalid_input())
    if from_trim:
        q_star = solve_equilibrium(wing, speed, modes, loads)[0]
        y0 = y0.at[: q_star.shape[0]].add(q_star)
    return loads, y0


def energy(wing: Wing, y: Float[Array, "... 2n"], modes, *, speed=0.0) -> Float[Array, "..."]:
    """Total mechanical energy ``½q̇ᵀMq̇ + ½qᵀKq + V_nl(q)`` [J] (docs/theory.md §1.3).

    ``M`` includes the apparent (added) air mass, ``K`` the aerodynamic stiffness at
    ``speed``; at ``speed = 0`` without structural damping this is a constant of motion.
    A :class:`TypicalSection` (``y = (h, α, ḣ, α̇)``, ``modes`` ignored) gives J/m with
    ``V_nl = ¼K_αβ_αα⁴``.
    """
    model, modes = model_and_layout(wing, modes)
    system = assemble(model, speed, modes)
    n = modes.total

    def one(y):
        q, qd = y[:n], y[n:]
        return (0.5 * qd @ system.mass @ qd + 0.5 * q @ system.stiffness @ q
                + model.nonlinear_potential(q, modes))

    flat = jnp.reshape(y, (-1, 2 * n))
    return jnp.reshape(jax.vmap(one)(flat), jnp.shape(y)[:-1])


class TimeResponse(eqx.Module):
    """Time history of the wing (Figs. 12–13) or of a typical section.

    Attributes:
        ts: save times [s], shape (s,).
        y: state ``(q, q̇)`` at ``ts``, shape (s, 2n) (Wagner: then the lag states);
            samples after an early stop are inf. A section: ``(h, α, ḣ, α̇)`` (+ 4).
        tip: tip flap [m], twist [rad], lag [m] at ``ts``, shape (3, s); a section: plunge
            h [m], pitch α [rad], zeros.
        tip_rate: their time derivatives [m/s, rad/s, m/s], shape (3, s) (phase portraits).
        stations: span positions x [m] of ``fields``, shape (k,) (k = 0 unless requested;
            always 0 for a section).
        fields: flap [m], twist [rad], lag [m] at ``stations``, shape (3, s, k).
        status: :class:`ResponseStatus` code.
        n_steps: accepted steps taken (0 with ``INVALID_INPUT``).
        t_stop: t_end, or the last save time before an early stop [s] (nan with
            ``INVALID_INPUT``, as are ``y``, ``tip``, ``tip_rate`` and ``fields``).
        modes: the mode counts, or :data:`SECTION` for a typical section (static).
    """

    ts: Float[Array, " s"]
    y: Float[Array, "s m"]
    tip: Float[Array, "3 s"]
    tip_rate: Float[Array, "3 s"]
    stations: Float[Array, " k"]
    fields: Float[Array, "3 s k"]
    status: Int[Array, ""]
    n_steps: Int[Array, ""]
    t_stop: Float[Array, ""]
    modes: Modes = eqx.field(static=True)

    @property
    def tip_flap(self) -> Float[Array, "... s"]:
        return self.tip[..., 0, :]

    @property
    def tip_twist(self) -> Float[Array, "... s"]:
        return self.tip[..., 1, :]

    @property
    def tip_lag(self) -> Float[Array, "... s"]:
        return self.tip[..., 2, :]


def integrate(rhs, y0, t0, t1, ts, *, modes: Modes, wing: StructuralModel, solver: str,
              rtol, atol, max_steps: int, runaway_limit):
    """One diffrax solve of ``rhs`` from (t0, y0), saving at ``ts``; returns the solution
    and a :class:`ResponseStatus` code. Internal building block of :func:`simulate` and
    :func:`aerojax.nonlinear.lco.lco`."""
    tips = wing.tip_shapes(modes)
    length = wing.reference_length
    scale = jnp.array([1.0 / length, 1.0, 1.0 / length])
    n = modes.total

    def runaway(t, y, args, **kwargs):
        return jnp.max(jnp.abs(tips @ y[:n]) * scale) > runaway_limit

    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(rhs), _SOLVERS[solver](), t0, t1, dt0=None, y0=y0,
        saveat=diffrax.SaveAt(ts=ts, t1=True),
        stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol, pcoeff=0.4,
                                                  icoeff=1.0),
        max_steps=max_steps, event=diffrax.Event(runaway), throw=False,
    )
    res = sol.result
    status = jnp.where(
        res == diffrax.RESULTS.successful, ResponseStatus.COMPLETED,
        jnp.where(res == diffrax.RESULTS.event_occurred, ResponseStatus.RUNAWAY,
                  jnp.where(res == diffrax.RESULTS.max_steps_reached,
                            ResponseStatus.MAX_STEPS, ResponseStatus.FAILED)))
    y_end = sol.ys[-1]
    status = jnp.where((status == ResponseStatus.COMPLETED) & ~jnp.all(jnp.isfinite(y_end)),
                       ResponseStatus.FAILED, status)
    return sol, status.astype(jnp.int32)


@partial(jit, profile=THROUGHPUT,
         static_argnames=("modes", "n_save", "n_stations", "solver", "max_steps", "nonlinear",
                          "aero", "from_trim"))
def _simulate(wing, speed, y0, t_end, modes, n_save, n_stations, solver, rtol, atol,
              max_steps, runaway_limit, nonlinear, aero=QuasiSteady(), invalid=False,
              loads=None, from_trim=False):
    ts_given, length = jnp.linspace(0.0, t_end, n_save), wing.reference_length
    # an invalid member runs at rest on allowed stand-in values, then is marked
    wing = wing.neutralized(invalid).prepared(modes)
    speed, y0, t_end = (jnp.where(invalid, 0.0, speed), jnp.where(invalid, 0.0, y0),
                        jnp.where(invalid, 1.0, t_end))
    rtol, atol, runaway_limit = (jnp.where(invalid, safe, v) for v, safe in (
        (rtol, DEFAULT_RTOL), (atol, DEFAULT_ATOL), (runaway_limit, DEFAULT_RUNAWAY_LIMIT)))
    loads, y0 = trimmed_start(wing, speed, modes, loads, y0, from_trim)
    rhs = first_order_rhs(wing, speed, modes, nonlinear=nonlinear, aero=aero, loads=loads)
    ts = jnp.linspace(0.0, t_end, n_save)
    sol, status = integrate(rhs, y0, 0.0, t_end, ts, modes=modes, wing=wing, solver=solver,
                            rtol=rtol, atol=atol, max_steps=max_steps,
                            runaway_limit=runaway_limit)
    ys = jnp.where(invalid, jnp.nan, sol.ys[:-1])
    q = ys[:, : modes.total]
    tips = wing.tip_shapes(modes)
    tip = tips @ q.T
    tip_rate = tips @ ys[:, modes.total:2 * modes.total].T
    xi = np.linspace(0.0, 1.0, n_stations)
    fields = jnp.einsum("fkn,sn->fsk", wing.field_shapes(modes, xi), q)
    t_stop = jnp.where(status == ResponseStatus.COMPLETED, t_end,
                       jnp.max(jnp.where(jnp.all(jnp.isfinite(ys), axis=1), ts, 0.0)))
    return TimeResponse(
        ts=ts_given, y=ys, tip=tip, tip_rate=tip_rate,
        stations=length * jnp.asarray(xi),
        fields=fields,
        status=jnp.where(invalid, ResponseStatus.INVALID_INPUT, status).astype(jnp.int32),
        n_steps=jnp.where(invalid, 0, sol.stats["num_accepted_steps"]),
        t_stop=jnp.where(invalid, jnp.nan, t_stop),
        modes=modes,
    )


def option_checks(rtol, atol, runaway_limit):
    """``(value, bound)`` of the integration tolerances and the runaway threshold."""
    return ((rtol, POSITIVE), (atol, POSITIVE), (runaway_limit, POSITIVE))


def check_options(*, solver, rtol, atol, max_steps, runaway_limit):
    """Validate the integration options shared by :func:`simulate` and the LCO solver."""
    if not isinstance(solver, str) or solver not in _SOLVERS:
        raise AerojaxInputError(
            f"solver = {solver!r} is not allowed: it must be one of {sorted(_SOLVERS)}")
    for (value, bound), name in zip(option_checks(rtol, atol, runaway_limit),
                                    ("rtol", "atol", "runaway_limit")):
        bound.check(name, value, scalar=True)
    check_static_number("max_steps", max_steps, integer=True, minimum=1)


def initial_state(y0, model: StructuralModel, modes: Modes, aero=QuasiSteady()):
    """``y0`` as a float64 state (2n,); None gives the model's ``rest_state``
    (:func:`tip_flap_state`; a section: :func:`section_pitch_state`,
    ``(h, α, ḣ, α̇) = (0, 1°, 0, 0)``).

    With Wagner aerodynamics the 2·(flap+torsion) aerodynamic lag states per strip part
    follow, zero (wake at rest) unless ``y0`` already holds them.
    """
    n_lag = as_aero(aero).state_size(model, modes) - 2 * modes.total
    if y0 is None:
        y0 = model.rest_state(modes)
    elif is_concrete(y0):
        FINITE.check("y0", real_array("y0", y0))
    y0 = jnp.asarray(y0, dtype=jnp.float64)
    if n_lag and y0.shape == (2 * modes.total + n_lag,):
        return y0
    if y0.shape != (2 * modes.total,):
        what = modes.state_description
        lags = (f", or ({2 * modes.total + n_lag},) with the {n_lag} Wagner lag states "
                "appended" if n_lag else "")
        raise AerojaxInputError(
            f"y0 has shape {y0.shape}, which is not allowed: it must be (2n,) = "
            f"({2 * modes.total},), {what}{lags}")
    return jnp.concatenate([y0, jnp.zeros(n_lag)])


def simulate(wing: AnyWing, speed, modes=(4, 2, 2), *, t_end, y0=None, n_save: int = 2001,
             n_stations: int = 0, solver: str = "dopri8", rtol=DEFAULT_RTOL,
             atol=DEFAULT_ATOL, max_steps: int = DEFAULT_MAX_STEPS,
             runaway_limit=None, nonlinear: bool = True,
             aero="quasi_steady", loads=None) -> TimeResponse:
    """Integrate the nonlinear aeroelastic equations from rest-plus-disturbance.

    Args:
        wing: a :class:`Wing`, :class:`NondimensionalWing` or
            :class:`~aerojax.TypicalSection` (``q = (h, α)``; see the module docstring for
            what its result holds).
        speed: freestream speed U [m/s] (traced: vmap over it).
        modes: (flap, torsion, lag) mode counts, e.g. the paper's (4, 2, 2); ignored for a
            typical section.
        t_end: simulated time [s]; saves at ``n_save`` equally spaced times in [0, t_end].
        y0: initial state ``(q, q̇)`` of shape (2n,) (traced: vmap over it); default
            :func:`tip_flap_state` — the wing at rest with 1 mm of tip flap in flap mode 1;
            for a section (4,) = ``(h, α, ḣ, α̇)``, default :func:`section_pitch_state`
            (α₀ = 1° at rest). With Wagner aerodynamics the lag states may follow
            (default zero: the wake at rest).
        n_stations: also save the spanwise fields at this many equally spaced stations
            (root and tip included); 0 = tip only (the only value for a section).
        solver: "dopri8" (default), "dopri5" or "tsit5" — explicit adaptive Runge–Kutta.
        rtol, atol: tolerances of the PI step-size controller.
        max_steps: step budget; exhausting it gives status ``MAX_STEPS``.
        runaway_limit: stop when tip |w|/L, |θ| [rad] or |v|/L exceeds it (``RUNAWAY``),
            default 1; for a section |h|/b or |α| [rad], default 10
            (:data:`DEFAULT_SECTION_RUNAWAY_LIMIT`).
        nonlinear: include the Hodges–Dowell quadratic terms, or the section's cubic pitch
            stiffness (False: the linear model).
        aero: ``"quasi_steady"`` (the paper's) or ``"wagner"`` (R.T. Jones' two-lag
            Wagner model, :mod:`aerojax.aero.wagner`; ``y`` then also holds the lag states).
        loads: :class:`~aerojax.StaticLoads` (root angle, gravity, concentrated loads):
            their constant force acts throughout, and the default ``y0`` starts from the
            static equilibrium at ``speed`` plus the default disturbance, so the response
            is about the trimmed, deformed wing (docs/theory.md §13.4).

    Returns:
        :class:`TimeResponse`.
    """
    require_x64()
    aero = as_time_domain_aero(aero)
    model, modes = model_and_layout(wing, modes)
    runaway_limit = model.runaway_limit if runaway_limit is None else runaway_limit
    check_scalar("speed", speed, nonnegative=True, scalar=True)
    check_scalar("t_end", t_end, positive=True, scalar=True)
    check_options(solver=solver, rtol=rtol, atol=atol, max_steps=max_steps,
                  runaway_limit=runaway_limit)
    check_static_number("n_save", n_save, integer=True, minimum=2)
    check_static_number("n_stations", n_stations, integer=True, minimum=0)
    if n_stations == 1:
        raise AerojaxInputError("n_stations = 1 is not allowed: it must be 0 or >= 2")
    if not modes.spanwise and n_stations != 0:
        raise AerojaxInputError(
            f"n_stations = {n_stations!r} is not allowed for a typical section: it has no "
            "span, so it must be 0 (h and α are in TimeResponse.tip)")
    if not isinstance(nonlinear, bool | np.bool_):
        raise AerojaxInputError(
            f"nonlinear = {nonlinear!r} is not allowed: it must be a bool (True or False)")
    from_trim = loads is not None and y0 is None
    loads = None if loads is None else check_loads(loads)
    y0 = initial_state(y0, model, modes, aero)
    invalid = any_invalid(wing, (speed, NONNEGATIVE), (t_end, POSITIVE), (y0, FINITE),
                          *option_checks(rtol, atol, runaway_limit))
    if loads is not None:
        invalid = invalid | loads.invalid_input()
    return _simulate(model, jnp.asarray(speed, dtype=jnp.float64), y0,
                     jnp.asarray(t_end, dtype=jnp.float64), modes, n_save, n_stations, solver,
                     rtol, atol, max_steps, runaway_limit, bool(nonlinear), aero, invalid,
                     loads, from_trim)
