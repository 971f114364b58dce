"""LCO branches by pseudo-arclength continuation from the Hopf point (docs/theory.md §12.3).

The branch of limit cycles born at the flutter speed U_F (a Hopf bifurcation of the
equilibrium) is followed through the orbit equations of :mod:`aerojax.nonlinear.periodic`
(Fourier collocation) with the continuation parameter p as one more unknown. Unknowns are
scaled (samples by the size of the flutter mode's unit orbit, ω by ω_F, p by its Hopf
value) and each step solves

    ω D Y − F(Y; p) = 0,   Σ⟨Y, D Y_prev⟩ = 0 (phase),   ⟨x − x_prev, τ_prev⟩ = Δs,

by Newton from the predictor ``x_prev + Δs τ_prev``; the new tangent τ solves the bordered
system ``[∂G/∂x; τ_prevᵀ] τ = [0; 1]``. Folds (turning points in p) are passed like any
other point. The step grows after easy corrections and halves after failed ones.

The first point is the flutter mode itself at a tiny amplitude ε₀: with
``x_prev = (0, ω_F, U_F)`` and ``τ_prev`` the flutter mode's unit orbit, the arclength
equation anchors the amplitude, and Newton finds the speed and frequency of the smallest
orbit (U_F + O(ε₀²)). Each point is certified and its Floquet multipliers computed by one
integrated period (:func:`aerojax.nonlinear.periodic.certify`).

Events between consecutive points: ``"fold"`` where dp/ds changes sign (a real multiplier
through +1), ``"period_doubling"`` where one crosses −1, ``"neimark_sacker"`` where a
complex pair crosses the unit circle. The Hopf bifurcation is ``supercritical`` when the
orbits are born above U_F (stable, growing with U) and ``subcritical`` when below.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections.abc import Callable
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from aerojax.aero.loads import applied_loads
from aerojax.aero.models import as_time_domain_aero
from aerojax.core.compile import THROUGHPUT, jit
from aerojax.core.errors import AerojaxInputError, check_scalar, check_static_number
from aerojax.core.precision import require_x64
from aerojax.core.root import Bracket, illinois
from aerojax.linear.flutter import flutter
from aerojax.model.structure import as_model, model_and_layout
from aerojax.nonlinear.periodic import (
    DEFAULT_CLOSURE_TOL,
    DEFAULT_HARMONICS,
    OrbitStatus,
    PeriodicOrbit,
    block_sizes,
    certify,
    collocation_residual,
    fourier_derivative_matrix,
    nontrivial,
    orbit_field,
    resample,
)
from aerojax.static.equilibrium import check_loads
from aerojax.static.equilibrium import solve as solve_equilibrium
from aerojax.studies import parameters

#: Event labels of a branch point (None: a regular point).
EVENTS = ("hopf", "fold", "period_doubling", "neimark_sacker")
DEFAULT_START_AMPLITUDE = 1e-5  #: ε₀: the first orbit's size in units of the unit orbit
DEFAULT_STEP = 0.01  #: first arclength step (unit orbit ≈ tip |w|/L + |θ| = 1)
DEFAULT_MAX_STEP = 0.04
DEFAULT_MIN_STEP = 1e-6
DEFAULT_MAX_POINTS = 120
NEWTON_STEPS = 12  #: corrector iterations before a step is halved


@dataclasses.dataclass(frozen=True)
class LCOBranch:
    """A branch of limit cycles (docs/theory.md §12.3); arrays have one entry per point.

    Attributes:
        speed: U [m/s].    speed_ratio: U/U_F.
        tip_amplitude: tip flap [m], twist [rad], lag [m] half peak-to-peak, (p, 3).
        tip_mean: their means over a period, (p, 3).
        frequency_hz: orbit frequency [Hz].
        max_multiplier: largest |μ| of the Floquet multipliers but the phase's.
        stable: orbit stability (all those multipliers inside the unit circle).
        status: :class:`~aerojax.nonlinear.periodic.OrbitStatus` code of each point.
        closure: relative miss of one integrated period.
        events: None or one of :data:`EVENTS` per point (the Hopf point first).
        orbits: the :class:`~aerojax.nonlinear.periodic.PeriodicOrbit` of each point (a
            ``guess`` for :func:`aerojax.periodic_orbit`).
        hopf_speed, hopf_frequency_hz: the linear flutter point the branch starts from.
        criticality: ``"supercritical"`` or ``"subcritical"``.
        stop: why the continuation ended.
        continuation: the scaled unknowns ``x`` and tangents of each point and their
            scales (what :func:`aerojax.fold_speed` re-solves from).
        parameter: the continued parameter (``"speed"``, or a wing parameter at the fixed
            speed of the start orbit).
        values: its value at each point (None for a speed branch: ``speed``); then
            ``hopf_speed`` is nan and ``speed_ratio`` is U/U_F of nothing (nan).
    """

    speed: np.ndarray
    speed_ratio: np.ndarray
    tip_amplitude: np.ndarray
    tip_mean: np.ndarray
    frequency_hz: np.ndarray
    max_multiplier: np.ndarray
    stable: np.ndarray
    status: np.ndarray
    closure: np.ndarray
    events: tuple
    orbits: tuple
    hopf_speed: float
    hopf_frequency_hz: float
    criticality: str
    stop: str
    continuation: dict = dataclasses.field(default_factory=dict, repr=False)
    parameter: str = "speed"
    values: np.ndarray | None = None

    @property
    def folds(self) -> np.ndarray:
        """Indices of the fold points."""
        return np.array([i for i, e in enumerate(self.events) if e == "fold"], dtype=int)

    @property
    def fold_speeds(self) -> np.ndarray:
        """Speeds [m/s] of the folds (the branch point nearest each turning point)."""
        return self.speed[self.folds]

    def guess_at(self, speed: float, *, stable: bool = True):
        """``(states, period)``: an orbit guess at ``speed`` for
        :func:`aerojax.periodic_orbit`, interpolated linearly in U between the two
        consecutive (``stable``, or any converged) branch points around it — the branch's
        own phases are aligned point to point — else the nearest such point's."""
        ok = (self.status == OrbitStatus.CONVERGED) & (self.stable if stable else True)
        ok = np.asarray(ok, dtype=bool)
        if not ok.any():
            raise AerojaxInputError(
                f"the branch has no {'stable ' if stable else ''}converged orbit to guess from")
        u = float(speed)
        for i in range(len(self.speed) - 1):
            a, b = self.speed[i], self.speed[i + 1]
            if ok[i] and ok[i + 1] and min(a, b) <= u <= max(a, b) and a != b:
                w = (u - a) / (b - a)
                states = (1 - w) * np.asarray(self.orbits[i].states) + w * np.asarray(
                    self.orbits[i + 1].states)
                period = 1.0 / ((1 - w) * self.frequency_hz[i] + w * self.frequency_hz[i + 1])
                return states, period
        i = int(np.flatnonzero(ok)[np.argmin(np.abs(self.speed[ok] - u))])
        return np.asarray(self.orbits[i].states), 1.0 / float(self.frequency_hz[i])

    def rows(self) -> list[dict]:
        """One dict per point (the keys of ``aerojax branch --json``)."""
        return [dict(
            speed=float(self.speed[i]), speed_ratio=float(self.speed_ratio[i]),
            tip_flap_amplitude_m=float(self.tip_amplitude[i, 0]),
            tip_twist_amplitude_deg=float(np.degrees(self.tip_amplitude[i, 1])),
            tip_lag_amplitude_m=float(self.tip_amplitude[i, 2]),
            tip_lag_mean_m=float(self.tip_mean[i, 2]),
            frequency_hz=float(self.frequency_hz[i]),
            max_multiplier=float(self.max_multiplier[i]), stable=bool(self.stable[i]),
            event=self.events[i], status=OrbitStatus.label_of(self.status[i]),
            **({} if self.values is None else {self.parameter: float(self.values[i])}),
        ) for i in range(len(self.speed))]

    def write_csv(self, path) -> None:
        rows = self.rows()
        with open(path, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)

    def summary(self) -> dict:
        """Hopf point, criticality, folds and why it stopped (JSON-ready)."""
        return dict(hopf_speed=self.hopf_speed, hopf_frequency_hz=self.hopf_frequency_hz,
                    criticality=self.criticality,
                    fold_speeds=[float(u) for u in self.fold_speeds], stop=self.stop,
                    points=len(self.speed))

    def to_json(self) -> str:
        return json.dumps(dict(self.summary(), rows=self.rows()), indent=2)


def hopf_orbit(model, speed, omega, modes, aero, harmonics, rest=None):
    """The flutter mode at (U_F, ω_F) as a unit orbit: samples (N, m) of
    ``Re(v e^{iθ_j})``, v the eigenvector of the linearized equations ∂f/∂y at ``rest``
    (default zero; with loads the equilibrium, docs/theory.md §13.3) with the eigenvalue
    nearest iω_F, scaled so that its tip |w|/L + |θ| amplitude is 1."""
    rhs, _ = aero.first_order_rhs(model, speed, modes)
    size = aero.state_size(model, modes)
    rest = jnp.zeros(size) if rest is None else rest
    jac = np.asarray(jax.jacfwd(lambda y: rhs(0.0, y))(rest))
    lam, vec = np.linalg.eig(jac)
    i = int(np.argmin(np.abs(lam - 1j * omega)))
    n = 2 * harmonics + 1
    theta = 2 * np.pi * np.arange(n) / n
    v = vec[:, i]
    orbit = np.real(np.exp(1j * theta)[:, None] * v[None, :])
    tips = np.asarray(model.tip_shapes(modes))
    tip = orbit[:, : modes.total] @ tips.T
    amp = 0.5 * (tip.max(0) - tip.min(0))
    return orbit / (amp[0] / float(model.reference_length) + amp[1]), lam[i]


def block_scale(orbit, sizes) -> np.ndarray:
    """One scale per block (q, q̇, lag states): the block's largest |sample|."""
    out, start = [], 0
    for s in sizes:
        peak = float(np.max(np.abs(orbit[:, start:start + s])))
        out.append(np.full(s, peak if peak > 0 else 1.0))
        start += s
    return np.concatenate(out)


def system_at(base, value, parameter: str, fixed_speed, modes):
    """``(model, speed)`` at the continued parameter's ``value``: the speed itself
    (``parameter = "speed"``, ``base`` the prepared model), or the wing ``base`` with
    ``parameter`` set to ``value`` at ``fixed_speed``."""
    if parameter == "speed":
        return base, value
    design = parameters.with_values(base, {parameter: value})
    return as_model(design).prepared(modes), fixed_speed


def _force(model, speed, modes, loads):
    """The constant generalized force of ``loads`` at ``speed`` (None without loads)."""
    return None if loads is None else applied_loads(model, speed, modes, loads)


def _corrector(base, x_guess, x_prev, tangent, ds, phase_ref, scale, omega_ref, value_ref,
               modes, aero, harmonics, max_steps, parameter="speed", fixed_speed=0.0,
               loads=None):
    """Newton on the orbit, phase and arclength equations from ``x_guess``, then the new
    tangent (bordered solve, oriented along ``tangent``). Unknowns
    ``x = (Y/S flattened, ω/ω_ref, p/p_ref)`` with p the continued parameter
    (:func:`system_at`): ``(x, ok, Newton steps, tangent)``."""
    n = 2 * harmonics + 1
    m = scale.shape[0]
    derivative = jnp.asarray(fourier_derivative_matrix(n))
    weights = _weights(n, m)

    def orbit_equations(x, base_):
        y, omega, value = _unpack(x, n, scale, omega_ref, value_ref)
        model_, speed = system_at(base_, value, parameter, fixed_speed, modes)
        field = orbit_field(model_, speed, modes, aero, _force(model_, speed, modes, loads))
        residual = collocation_residual(y, omega, field, derivative) / (omega_ref * scale)
        phase = jnp.sum(x[: n * m].reshape(n, m) * phase_ref) / n
        return jnp.concatenate([residual.ravel(), phase[None]])

    def equations(x, args):
        base_, = args
        arclength = jnp.sum(weights * (x - x_prev) * tangent) - ds
        return jnp.concatenate([orbit_equations(x, base_), arclength[None]])

    sol = optx.root_find(equations, optx.Newton(rtol=1e-10, atol=1e-13), x_guess,
                         args=(base,), max_steps=max_steps, throw=False)
    x = sol.value
    ok = (sol.result == optx.RESULTS.successful) & jnp.all(jnp.isfinite(x))
    jac = jax.jacfwd(orbit_equations)(x, base)
    bordered = jnp.concatenate([jac, (weights * tangent)[None]], axis=0)
    new_tangent = jnp.linalg.solve(bordered, jnp.zeros(x.shape[0]).at[-1].set(1.0))
    new_tangent = new_tangent / jnp.sqrt(jnp.sum(weights * new_tangent**2))
    return x, ok, sol.stats["num_steps"], new_tangent


def _weights(n, m):
    """Weights of the arclength inner product: samples averaged over the period."""
    return jnp.concatenate([jnp.full(n * m, 1.0 / n), jnp.ones(2)])


def _unpack(x, n, scale, omega_ref, value_ref):
    m = scale.shape[0]
    return x[: n * m].reshape(n, m) * scale, x[n * m] * omega_ref, x[n * m + 1] * value_ref


def _point(base, x, ok, steps, tangent, scale, omega_ref, value_ref, modes, aero, harmonics,
           closure_tol, runaway_limit, parameter, fixed_speed, loads=None):
    """A branch point: the corrector's answer with its certificate and measurements."""
    y, omega, value = _unpack(x, 2 * harmonics + 1, scale, omega_ref, value_ref)
    model, speed = system_at(base, value, parameter, fixed_speed, modes)
    status, multipliers, closure, amplitude, mean = certify(
        model, speed, modes, aero, y, omega, closure_tol=closure_tol,
        runaway_limit=runaway_limit, newton_ok=ok, scale_ref=scale,
        force=_force(model, speed, modes, loads))
    return dict(x=x, ok=ok, steps=steps, tangent=tangent, status=status,
                multipliers=multipliers, closure=closure, amplitude=amplitude, mean=mean,
                states=y, omega=omega, speed=jnp.asarray(speed, dtype=jnp.float64),
                value=value)


_STATIC = ("modes", "aero", "harmonics", "max_steps", "parameter")


@partial(jit, profile=THROUGHPUT, static_argnames=_STATIC)
def _step(base, x_guess, x_prev, tangent, ds, phase_ref, scale, omega_ref, value_ref,
          modes, aero, harmonics, max_steps, closure_tol, runaway_limit, parameter="speed",
          fixed_speed=0.0, loads=None):
    """One continuation step: predictor ``x_guess``, corrector, certificate."""
    x, ok, steps, new_tangent = _corrector(base, x_guess, x_prev, tangent, ds, phase_ref,
                                           scale, omega_ref, value_ref, modes, aero,
                                           harmonics, max_steps, parameter, fixed_speed,
                                           loads)
    return _point(base, x, ok, steps, new_tangent, scale, omega_ref, value_ref, modes, aero,
                  harmonics, closure_tol, runaway_limit, parameter, fixed_speed, loads)


@partial(jit, profile=THROUGHPUT, static_argnames=_STATIC)
def _fold(base, x_prev, tangent, ds, phase_ref, scale, omega_ref, value_ref, modes, aero,
          harmonics, max_steps, closure_tol, runaway_limit, parameter="speed",
          fixed_speed=0.0, loads=None):
    """The turning point between ``x_prev`` (arclength 0) and the point ``ds`` along
    ``tangent``: the arclength where dp/ds = 0 (Illinois on the tangent's parameter part)."""
    def solve(s):
        return _corrector(base, x_prev + s * tangent, x_prev, tangent, s, phase_ref, scale,
                          omega_ref, value_ref, modes, aero, harmonics, max_steps, parameter,
                          fixed_speed, loads)

    def speed_slope(s):
        return solve(s)[3][-1]

    f_lo, f_hi = tangent[-1], speed_slope(ds)
    refined = illinois(speed_slope, Bracket(jnp.asarray(0.0), ds, f_lo, f_hi,
                                            jnp.asarray(True), jnp.asarray(False)),
                       rtol=1e-7, max_iter=40)
    x, ok, steps, new_tangent = solve(refined.root)
    return _point(base, x, ok & refined.converged, steps, new_tangent, scale, omega_ref,
                  value_ref, modes, aero, harmonics, closure_tol, runaway_limit, parameter,
                  fixed_speed, loads)


def _others(point: dict) -> np.ndarray:
    """A point's Floquet multipliers but the phase's (:func:`nontrivial`), on the host."""
    return np.asarray(nontrivial(jnp.asarray(point["multipliers"])))


def _classify(previous: dict, current: dict) -> str | None:
    """The event between two consecutive converged points, or None."""
    i_p, i_c = previous["tangent"][-1], current["tangent"][-1]
    if np.sign(i_p) != np.sign(i_c):
        return "fold"
    if np.sum(np.abs(_others(previous)) > 1.0) == np.sum(np.abs(_others(current)) > 1.0):
        return None
    mu = _others(current)
    crossing = mu[np.argmin(np.abs(np.abs(mu) - 1.0))]
    if abs(crossing.imag) > 1e-6 * abs(crossing):
        return "neimark_sacker"
    return "fold" if crossing.real > 0 else "period_doubling"


def lco_branch(wing, modes=(4, 2, 2), *, aero="quasi_steady", harmonics: int =
               DEFAULT_HARMONICS, speed_range=None, max_points: int = DEFAULT_MAX_POINTS,
               step=DEFAULT_STEP, max_step=DEFAULT_MAX_STEP,
               start_amplitude=DEFAULT_START_AMPLITUDE, closure_tol=DEFAULT_CLOSURE_TOL,
               runaway_limit=None, hopf=None, parameter: str = "speed", start=None,
               value_range=None, direction: int = 1,
               progress: Callable[[str], None] | None = None, loads=None) -> LCOBranch:
    """The branch of limit cycles born at the flutter speed, followed in speed through
    folds — or, from a given orbit, in any scalar parameter of the wing at its speed
    (docs/theory.md §12.3).

    Args:
        wing: a wing (any structural model with a time-domain form) or a typical section.
        modes: (flap, torsion, lag) mode counts; ignored for a typical section.
        aero: ``"quasi_steady"`` or ``"wagner"``.
        harmonics: H of the orbits (N = 2H + 1 collocation phases).
        speed_range: ``(low, high)`` [m/s]; the branch stops when it leaves it. Default
            (0.5 U_F, 2 U_F).
        max_points: the most branch points.
        step, max_step: first and largest arclength step (in units of the flutter mode's
            unit orbit, tip |w|/L + |θ| amplitude 1, and of U_F, ω_F; from ``start``: of
            its own size, frequency and parameter value).
        start_amplitude: ε₀, the size of the first orbit (in the same unit).
        closure_tol: as in :func:`aerojax.periodic_orbit`.
        runaway_limit: stop when the tip |w|/L, |θ| or |v|/L passes it (default the
            model's).
        hopf: a concrete :class:`~aerojax.FlutterResult` to start from (default
            ``aerojax.flutter(wing, modes, aero=aero)``).
        parameter: ``"speed"`` (from the Hopf point), or a parameter of ``wing``
            (:mod:`aerojax.studies.parameters`: ``"x_alpha"``, ``"gj[3]"``, …), continued
            at the speed of ``start``.
        start: a converged :class:`~aerojax.PeriodicOrbit` of ``wing`` (required for a
            parameter other than the speed).
        value_range: ``(low, high)`` of the parameter (default: unbounded).
        direction: +1 or −1, the sense in which the parameter first moves from ``start``.
        progress: called with one line per branch point (e.g. ``print``).
        loads: :class:`~aerojax.StaticLoads`: the branch of the loaded wing, born at the
            flutter point of the deformed wing (``aerojax.flutter(..., loads=loads)``) and
            oscillating about its equilibrium (docs/theory.md §13.4); ``start`` must then
            be an orbit with the same loads.

    Returns:
        :class:`LCOBranch`.
    """
    require_x64()
    aero = as_time_domain_aero(aero)
    model, layout = model_and_layout(wing, modes)
    check_static_number("harmonics", harmonics, integer=True, minimum=2)
    check_static_number("max_points", max_points, integer=True, minimum=2)
    for name, value in (("step", step), ("max_step", max_step),
                        ("start_amplitude", start_amplitude), ("closure_tol", closure_tol)):
        check_scalar(name, value, positive=True, scalar=True)
    runaway_limit = model.runaway_limit if runaway_limit is None else runaway_limit
    check_scalar("runaway_limit", runaway_limit, positive=True, scalar=True)
    loads = None if loads is None else check_loads(loads)
    if parameter != "speed":
        return _parameter_branch(wing, model, layout, aero, harmonics, parameter, start,
                                 value_range, direction, max_points, step, max_step,
                                 closure_tol, runaway_limit, progress, loads)
    if start is not None:
        raise AerojaxInputError(
            "start is not allowed with parameter = 'speed': a speed branch starts at the "
            "Hopf point (give parameter to continue an orbit in a wing parameter)")
    if hopf is None:
        hopf = flutter(wing, modes, aero=aero, loads=loads)
    if not bool(np.asarray(hopf.found)):
        raise AerojaxInputError(
            f"the wing has no flutter point to start an LCO branch from (flutter status "
            f"{int(np.asarray(hopf.status))}): a branch starts at a Hopf bifurcation")
    u_f, omega_f = float(hopf.speed), float(hopf.frequency)
    low, high = (0.5 * u_f, 2.0 * u_f) if speed_range is None else speed_range
    check_scalar("speed_range", np.array([low, high]), positive=True)
    if not low < u_f < high:
        raise AerojaxInputError(
            f"speed_range = ({low}, {high}) is not allowed: it must hold the flutter speed "
            f"{u_f:.6g} m/s")
    model = model.prepared(layout)
    rest = jnp.zeros(aero.state_size(model, layout))
    if loads is not None:  # the Hopf point of the deformed wing, about its equilibrium
        q_star = solve_equilibrium(model, u_f, layout, loads)[0]
        rest = rest.at[: layout.total].set(q_star)
    unit, eigenvalue = hopf_orbit(model, u_f, omega_f, layout, aero, harmonics, rest)
    scale = block_scale(unit, block_sizes(layout, unit.shape[1]))
    n, m = unit.shape
    weights = np.asarray(_weights(n, m))
    unit_x = np.concatenate([(unit / scale).ravel(), [0.0, 0.0]])
    tangent = unit_x / np.sqrt(np.sum(weights * unit_x**2))
    x_start = np.concatenate([np.tile(np.asarray(rest) / scale, n), [1.0, 1.0]])
    ds0 = float(start_amplitude) * math.sqrt(np.sum(weights * unit_x**2))
    step_args = dict(scale=jnp.asarray(scale), omega_ref=float(eigenvalue.imag),
                     value_ref=u_f, modes=layout, aero=aero, harmonics=harmonics,
                     max_steps=NEWTON_STEPS, closure_tol=closure_tol,
                     runaway_limit=runaway_limit)
    zero_size = 10 * float(start_amplitude) * float(np.max(np.abs(unit_x)))
    points, events, stop = _continue(
        model, x_start, tangent, ds0, unit / scale, step_args, "speed", 0.0, (low, high),
        "speed_range", max_points, step, max_step, harmonics, progress, zero_size, "hopf",
        loads)
    continuation = dict(x=np.stack([np.asarray(p["x"]) for p in points]),
                        tangent=np.stack([np.asarray(p["tangent"]) for p in points]),
                        **step_args)
    return _assemble(points, events, layout, u_f, omega_f, stop, continuation)


def _parameter_branch(wing, model, layout, aero, harmonics, parameter, start, value_range,
                      direction, max_points, step, max_step, closure_tol, runaway_limit,
                      progress, loads=None) -> LCOBranch:
    """:func:`lco_branch` in a wing parameter from the orbit ``start``."""
    parameters.check_name(wing, parameter, "parameter")
    if not isinstance(start, PeriodicOrbit) or int(np.asarray(start.status)) != \
            OrbitStatus.CONVERGED or np.ndim(start.speed) != 0:
        raise AerojaxInputError(
            f"start = {type(start).__name__} is not allowed with parameter = {parameter!r}: "
            "it must be one converged PeriodicOrbit of the wing (aerojax.periodic_orbit)")
    if direction not in (1, -1) or isinstance(direction, bool):
        raise AerojaxInputError(f"direction = {direction!r} is not allowed: it must be 1 or -1")
    n = 2 * harmonics + 1
    states = np.asarray(resample(jnp.asarray(start.states), n))
    if states.shape[1] != 2 * layout.total + aero.lag_states * model.strip_count * \
            layout.linear:
        raise AerojaxInputError(
            f"start has {states.shape[1]} states, which is not allowed: it must be an orbit "
            f"of this wing with aero = {aero.name!r}")
    p0 = float(parameters.get(wing, parameter))
    low, high = (-np.inf, np.inf) if value_range is None else map(float, value_range)
    if not low <= p0 <= high:
        raise AerojaxInputError(
            f"value_range = {value_range!r} is not allowed: it must hold the start's "
            f"{parameter} = {p0:g}")
    scale = block_scale(states, block_sizes(layout, states.shape[1]))
    m = states.shape[1]
    step_args = dict(scale=jnp.asarray(scale), omega_ref=float(start.frequency),
                     value_ref=p0 if p0 != 0 else 1.0, modes=layout, aero=aero,
                     harmonics=harmonics, max_steps=NEWTON_STEPS, closure_tol=closure_tol,
                     runaway_limit=runaway_limit)
    x_start = np.concatenate([(states / scale).ravel(), [1.0, p0 / step_args["value_ref"]]])
    tangent = np.zeros(n * m + 2)
    tangent[-1] = float(direction)
    speed = float(start.speed)
    points, events, stop = _continue(
        wing, x_start, tangent, 0.0, states / scale, step_args, parameter, speed,
        (low, high), "value_range", max_points, step, max_step, harmonics, progress, 0.0,
        None, loads)
    continuation = dict(x=np.stack([np.asarray(p["x"]) for p in points]),
                        tangent=np.stack([np.asarray(p["tangent"]) for p in points]),
                        parameter=parameter, fixed_speed=speed, **step_args)
    branch = _assemble(points, events, layout, math.nan, float(start.frequency) / (2 * np.pi),
                       stop, continuation)
    return dataclasses.replace(branch, parameter=parameter,
                               values=np.array([float(p["value"]) for p in points]),
                               criticality="n/a")


def _continue(base, x_prev, tangent, ds, phase_states, step_args, parameter, fixed_speed,
              bounds, bounds_name, max_points, step, max_step, harmonics, progress,
              zero_size, first_event, loads=None):
    """The predictor–corrector loop: ``(points, events, why it stopped)``."""
    derivative = fourier_derivative_matrix(2 * harmonics + 1)
    phase_ref = derivative @ phase_states
    nm = phase_states.size
    system = dict(parameter=parameter, fixed_speed=fixed_speed, loads=loads)
    points: list[dict] = []
    events: list = []
    stop = f"max_points = {max_points} reached"
    what = "U" if parameter == "speed" else parameter

    def record(r, event):
        events.append(event)
        points.append(r)
        if progress is not None:
            progress(f"point {len(points)}: {what} = {float(r['value']):.6g}, tip twist "
                     f"{math.degrees(float(r['amplitude'][1])):.4g} deg, "
                     f"{OrbitStatus.label_of(r['status'])}" + (f", {event}" if event else ""))

    while len(points) < max_points:
        r = jax.device_get(_step(base, jnp.asarray(x_prev + ds * tangent), x_prev,
                                 tangent, ds, jnp.asarray(phase_ref), **step_args, **system))
        status = int(r["status"])
        if bool(r["ok"]) and status == OrbitStatus.DIVERGED:
            stop = "the orbit passed runaway_limit"
            break
        if not (bool(r["ok"]) and status in (OrbitStatus.CONVERGED, OrbitStatus.UNRESOLVED)):
            if not points:
                stop = f"no orbit at the start (status {OrbitStatus.label_of(status)})"
                break
            ds *= 0.5
            if ds < DEFAULT_MIN_STEP:
                stop = "the step size fell below its minimum (the corrector fails here)"
                break
            continue
        if status == OrbitStatus.UNRESOLVED:
            stop = (f"at {what} = {float(r['value']):.6g} the orbit needs more than "
                    f"{harmonics} harmonics (closure {float(r['closure']):.2g}): rerun with "
                    "more harmonics to go on")
            break
        event = first_event if not points else (
            _classify(points[-1], r) if len(points) > 1 else None)
        if event == "fold":  # refine the turning point, then go on from r
            f = jax.device_get(_fold(base, x_prev, tangent, ds, jnp.asarray(phase_ref),
                                     **step_args, **system))
            if bool(f["ok"]) and int(f["status"]) == OrbitStatus.CONVERGED:
                record(f, "fold")
                event = None
        record(r, event)
        value = float(r["value"])
        if not bounds[0] <= value <= bounds[1]:
            stop = f"the branch left {bounds_name} at {what} = {value:.6g}"
            break
        swing = np.asarray(r["x"][:nm]).reshape(phase_states.shape)
        if len(points) > 2 and float(np.max(np.abs(swing - swing.mean(0)))) < zero_size:
            stop = "the branch returned to zero amplitude"
            break
        x_prev, tangent = np.asarray(r["x"]), np.asarray(r["tangent"])
        phase_ref = derivative @ np.asarray(r["x"][:nm]).reshape(phase_states.shape)
        if len(points) == 1:
            ds = float(step)
        elif int(r["steps"]) <= 4:
            ds = min(1.5 * ds, float(max_step))
    if not points:
        raise AerojaxInputError(f"no LCO branch could be started: {stop}")
    return points, events, stop


def _assemble(points, events, layout, u_f, omega_f, stop, continuation) -> LCOBranch:
    stack = lambda key: np.stack([np.asarray(p[key]) for p in points])  # noqa: E731
    speed = stack("speed")
    max_mult = np.array([float(np.max(np.abs(_others(p)))) for p in points])
    status = stack("status")
    orbits = tuple(PeriodicOrbit(
        speed=jnp.asarray(p["speed"]), status=jnp.asarray(p["status"]),
        frequency=jnp.asarray(p["omega"]), states=jnp.asarray(p["states"]),
        tip_amplitude=jnp.asarray(p["amplitude"]), tip_mean=jnp.asarray(p["mean"]),
        multipliers=jnp.asarray(p["multipliers"]), closure=jnp.asarray(p["closure"]),
        newton_steps=jnp.asarray(p["steps"]), modes=layout) for p in points)
    later = speed[1:] if len(speed) > 1 else speed
    criticality = "supercritical" if later[0] >= u_f else "subcritical"
    return LCOBranch(
        speed=speed, speed_ratio=speed / u_f, tip_amplitude=stack("amplitude"),
        tip_mean=stack("mean"), frequency_hz=stack("omega") / (2 * np.pi),
        max_multiplier=max_mult,
        stable=(max_mult < 1.0) & (status == OrbitStatus.CONVERGED), status=status,
        closure=stack("closure"), events=tuple(events), orbits=orbits,
        hopf_speed=u_f, hopf_frequency_hz=omega_f / (2 * np.pi), criticality=criticality,
        stop=stop, continuation=continuation)
