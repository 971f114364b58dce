"""Limit-cycle oscillations: integrate until periodic (docs/theory.md §9; the paper's §3.3,
Figs. 14–32).

Above the linear flutter speed the quadratic Hodges–Dowell terms (docs/theory.md §1.3) bound the
growing flutter oscillation in a limit cycle; far above it the response runs away (the
quadratic model has no bounded LCO there). :func:`lco` integrates the nonlinear
equations (:mod:`aerojax.nonlinear.response`) in segments of ``segment`` seconds, sampled every
``sample_dt`` seconds, and after each segment compares the tip flap, twist and lag
amplitudes (half peak-to-peak, peaks refined by parabolic interpolation) with those of the
previous segment:

* ``LCO``: all three changed by less than ``lco_rtol`` (relative) — a periodic orbit;
* ``DECAYED``: ``|w_tip|/L + |θ_tip|`` amplitude fell below ``decay_ratio`` times its value in
  the first segment;
* ``RUNAWAY``: the tip passed ``runaway_limit`` (|w|/L, |θ| [rad] or |v|/L; default 1;
  a typical section: |h|/b or |α|, default 10) —
  detected inside the step loop by a diffrax event, so it stops at once and never
  overflows;
* ``NOT_CONVERGED``: none of these by ``t_max`` (or the step budget ran out).
* ``INVALID_INPUT``: a traced parameter (inside jit/vmap) is non-finite or out of range —
  a model field (its ``invalid_input()``), the speed, ``y0`` or a tolerance; nothing is
  integrated and the measured fields are nan (concrete bad values raise instead).

On the last segment the amplitude, mean (the static lag offset of Fig. 23 is the lag
mean) and frequency are measured per field and at ``n_stations`` spanwise stations.

Default initial condition: the wing at rest with 1 mm of tip flap in the first flap mode
(:func:`aerojax.nonlinear.response.tip_flap_state`). Near the upper end of the bounded-LCO range the
outcome depends on the disturbance: a large initial deflection can run away at a speed
where the 1 mm disturbance settles on a limit cycle. The runaway thresholds quoted in
docs/theory.md §9 (~1.16 U_F case 1, ~1.06 U_F case 2) are for small disturbances.

A :class:`~aerojax.TypicalSection` (e.g. Lee, Price & Wong's with cubic pitch stiffness
β_α, a supercritical Hopf bifurcation at the linear flutter speed U*) goes through the
same loop on ``q = (h, α)`` (:mod:`aerojax.nonlinear.response`): "flap" is the plunge h [m], "twist"
the pitch α [rad], the lag is absent (zeros), there is one station (``stations = [0]``),
the decay measure is ``|h|/b + |α|``, and the default disturbance is α₀ = 1° at rest. Its
default windows are in pitch periods T_α = 2π/ω_α: ``segment = 20 T_α``, ``sample_dt =
T_α/100``, ``t_max = 2000 T_α``.

At U = U_F exactly the Hopf point is degenerate: the neutral oscillation decays only
algebraically, its amplitude changes by less than ``lco_rtol`` per window, and it is
reported as ``LCO`` with the (tiny) amplitude of the disturbance's flutter-mode content.
"""

import math
from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from aerojax.aero.models import QuasiSteady, as_time_domain_aero
from aerojax.core.compile import THROUGHPUT, jit
from aerojax.core.errors import (
    FINITE,
    NONNEGATIVE,
    AerojaxInputError,
    any_invalid,
    check_scalar,
    check_static_number,
    is_concrete,
    scalar_bound,
)
from aerojax.core.precision import require_x64
from aerojax.core.status import StatusCode
from aerojax.model.assembly import Modes
from aerojax.model.structure import as_model, model_and_layout
from aerojax.model.typical_section import TypicalSection
from aerojax.model.wing import AnyWing
from aerojax.nonlinear.response import (
    DEFAULT_ATOL,
    DEFAULT_MAX_STEPS,
    DEFAULT_RTOL,
    ResponseStatus,
    check_options,
    first_order_rhs,
    initial_state,
    integrate,
    option_checks,
    trimmed_start,
)
from aerojax.static.equilibrium import check_loads

DEFAULT_SEGMENT = 0.1  #: [s] length of one convergence window (≈ 8 cycles at 84 Hz)
DEFAULT_SAMPLE_DT = 1e-4  #: [s] sampling of the response inside a window
DEFAULT_T_MAX = 20.0  #: [s] give up (NOT_CONVERGED) after this much simulated time
DEFAULT_LCO_RTOL = 1e-4
DEFAULT_DECAY_RATIO = 1e-3
DEFAULT_N_STATIONS = 33
#: Typical-section defaults, in pitch periods T_α = 2π/ω_α: window, sampling, longest time.
SECTION_SEGMENT_PERIODS = 20.0
SECTION_SAMPLES_PER_PERIOD = 100
SECTION_T_MAX_PERIODS = 2000.0

#: Most segments (t_max/segment) and samples per segment (segment/sample_dt) of a run:
#: they size its arrays.
MAX_SEGMENTS = 1_000_000
MAX_SAMPLES = 1_000_000

FIELDS = ("flap", "twist", "lag")


class LCOStatus(StatusCode):
    """Outcome of :func:`lco`."""

    DECAYED = 0, "the disturbance died out (stable equilibrium)"
    LCO = 1, "a bounded periodic orbit was reached"
    NOT_CONVERGED = 2, "neither settled nor decayed by t_max (or step budget exhausted)"
    RUNAWAY = 3, "grew without bound (past runaway_limit); stopped early"
    INVALID_INPUT = 4, ("a traced model field, speed, y0 or option is non-finite or out of "
                        "range; nothing was integrated and the measured fields are nan")


#: Readable name of an integer :class:`LCOStatus` code.
status_label = LCOStatus.label_of


class LCOResult(eqx.Module):
    """Limit cycle (or its absence) at one speed.

    Fields are indexed (flap, twist, lag) = (0, 1, 2); flap and lag in m, twist in rad.

    Attributes:
        speed: freestream speed U [m/s].
        status: :class:`LCOStatus` code. With ``INVALID_INPUT`` every measured field
            (amplitude, mean, frequency, times, histories, window) is nan.
        stations: span positions x [m], shape (k,), root to tip ([0] for a typical
            section, whose "flap" and "twist" are the plunge h and pitch α).
        amplitude: half peak-to-peak of each field at each station over the last window,
            shape (3, k); inf when ``RUNAWAY``.
        mean: time average over whole cycles, shape (3, k) (the static lag offset is
            ``mean[2]``); nan when ``RUNAWAY``.
        frequency_hz: mean-crossing frequency of each field, shape (3, k) [Hz]; nan where
            the signal has fewer than two crossings in the window.
        t_end: simulated time when it stopped [s].
        history_t: end time of each segment [s], shape (h,) (inf after the stop).
        history_amplitude: tip amplitudes (3, h) of each segment (inf after the stop).
        window_t: sample times of the last window [s], shape (p,).
        window_y: state (q, q̇) over the last window, shape (p, 2n) (phase portraits,
            cross-section motion).
        modes: the mode counts, or :data:`aerojax.nonlinear.response.SECTION` (static).
    """

    speed: Float[Array, ""]
    status: Int[Array, ""]
    stations: Float[Array, " k"]
    amplitude: Float[Array, "3 k"]
    mean: Float[Array, "3 k"]
    frequency_hz: Float[Array, "3 k"]
    t_end: Float[Array, ""]
    history_t: Float[Array, " h"]
    history_amplitude: Float[Array, "3 h"]
    window_t: Float[Array, " p"]
    window_y: Float[Array, "p m"]
    modes: Modes = eqx.field(static=True)

    @property
    def tip_amplitude(self) -> Float[Array, " 3"]:
        """Tip flap [m], twist [rad], lag [m] amplitudes."""
        return self.amplitude[..., -1]

    @property
    def tip_mean(self) -> Float[Array, " 3"]:
        return self.mean[..., -1]

    @property
    def frequency(self) -> Float[Array, ""]:
        """LCO frequency [Hz]: that of the tip flap."""
        return self.frequency_hz[..., 0, -1]

    def window_fields(self, x, wing=None) -> Float[Array, "... 3 p k"]:
        """Flap [m], twist [rad], lag [m] over the last window at span positions ``x`` [m]
        (a typical section: h, α, 0 whatever ``x``). ``wing``: the wing solved, needed
        where its Galerkin functions are its own (a :class:`~aerojax.SpanwiseWing` with
        ``divisions``)."""
        xi = np.atleast_1d(np.asarray(x, dtype=np.float64))
        if self.modes.spanwise:
            xi = xi / float(np.asarray(self.stations).reshape(
                -1, self.stations.shape[-1])[0, -1])
        shapes = (self.modes.field_shapes(xi) if wing is None else
                  as_model(wing).field_shapes(self.modes, xi))
        q = self.window_y[..., : self.modes.total]
        return jnp.einsum("fkn,...pn->...fpk", shapes, q)

    def window_tip_rate(self, wing=None) -> Float[Array, "... 3 p"]:
        """Tip flap, twist and lag rates over the last window (phase portraits); ``wing``
        as for :meth:`window_fields`."""
        tips = self.modes.tip_shapes() if wing is None else as_model(wing).tip_shapes(
            self.modes)
        return jnp.einsum("fn,...pn->...fp", tips,
                          self.window_y[..., self.modes.total:2 * self.modes.total])


def _peak(s: Float[Array, "p ..."]) -> Float[Array, "..."]:
    """Maximum along axis 0, refined by a parabola through the largest sample and its
    neighbours (exact to O(h⁴) for smooth peaks; the raw maximum at the window ends)."""
    p = s.shape[0]
    i = jnp.argmax(s, axis=0)
    j = jnp.clip(i, 1, p - 2)
    y0 = jnp.take_along_axis(s, j[None], 0)[0]
    ym = jnp.take_along_axis(s, (j - 1)[None], 0)[0]
    yp = jnp.take_along_axis(s, (j + 1)[None], 0)[0]
    curv = ym - 2 * y0 + yp
    safe = jnp.where(curv < 0, curv, -1.0)
    refined = y0 - (ym - yp) ** 2 / (8 * safe)
    interior = (i > 0) & (i < p - 1) & (curv < 0)
    return jnp.where(interior, refined, jnp.max(s, axis=0))


def half_peak_to_peak(s: Float[Array, "p ..."]) -> Float[Array, "..."]:
    """``(max − min)/2`` along axis 0 with refined extrema."""
    return 0.5 * (_peak(s) + _peak(-s))


def _crossings(s, t):
    """Upward zero crossings of ``s`` (axis 0) at sample times ``t``: (count, first, last)."""
    a, b = s[:-1], s[1:]
    up = (a < 0) & (b >= 0)
    dt = t[1] - t[0]
    frac = jnp.where(up, a / jnp.where(up, a - b, 1.0), 0.0)
    tc = t[:-1].reshape((-1,) + (1,) * (s.ndim - 1)) + frac * dt
    count = jnp.sum(up, axis=0)
    first = jnp.min(jnp.where(up, tc, jnp.inf), axis=0)
    last = jnp.max(jnp.where(up, tc, -jnp.inf), axis=0)
    return count, first, last


def cycle_statistics(t: Float[Array, " p"], s: Float[Array, "p ..."], ref: Float[Array, " p"]):
    """Amplitude, mean and frequency [Hz] of periodic samples ``s`` (axis 0 = time).

    The mean is the time average over the whole cycles of ``ref`` (between its first and
    last upward mean crossing); the frequency counts upward crossings of each signal's
    own mid-range level.
    """
    amp = half_peak_to_peak(s)
    mid = 0.5 * (_peak(s) - _peak(-s))
    count, first, last = _crossings(s - mid, t)
    freq = jnp.where(count >= 2, (count - 1) / (last - first), jnp.nan)
    rcount, rfirst, rlast = _crossings(ref - 0.5 * (_peak(ref) - _peak(-ref)), t)
    inside = (t >= rfirst) & (t < rlast)
    inside = jnp.where(rcount >= 2, inside, jnp.ones_like(inside))
    w = inside.astype(s.dtype).reshape((-1,) + (1,) * (s.ndim - 1))
    mean = jnp.sum(w * s, axis=0) / jnp.sum(w)
    return amp, mean, freq


class _Carry(eqx.Module):
    k: Int[Array, ""]
    t: Float[Array, ""]
    y: Float[Array, " m"]
    amp_prev: Float[Array, " 3"]
    measure0: Float[Array, ""]
    status: Int[Array, ""]
    done: Array
    window: Float[Array, "p m"]
    hist_t: Float[Array, " h"]
    hist_amp: Float[Array, "3 h"]


@partial(jit, profile=THROUGHPUT,
         static_argnames=("modes", "n_per_segment", "n_segments", "n_stations", "solver",
                          "max_steps", "aero", "from_trim"))
def _lco(wing, speed, y0, modes, segment, n_per_segment, n_segments, n_stations, solver,
         rtol, atol, max_steps, runaway_limit, lco_rtol, decay_ratio, aero=QuasiSteady(),
         invalid=False, loads=None, from_trim=False):
    span_given, speed_given = wing.reference_length, speed
    # invalid members run (as finished ones under vmap) on allowed stand-in values
    wing = wing.neutralized(invalid).prepared(modes)
    speed, y0 = jnp.where(invalid, 0.0, speed), jnp.where(invalid, 0.0, y0)
    rtol, atol, runaway_limit, lco_rtol, decay_ratio = (
        jnp.where(invalid, safe, v) for v, safe in (
            (rtol, DEFAULT_RTOL), (atol, DEFAULT_ATOL), (runaway_limit, 1.0),
            (lco_rtol, DEFAULT_LCO_RTOL), (decay_ratio, DEFAULT_DECAY_RATIO)))
    loads, y0 = trimmed_start(wing, speed, modes, loads, y0, from_trim)
    rhs = first_order_rhs(wing, speed, modes, aero=aero, loads=loads)
    tips = wing.tip_shapes(modes)
    n = modes.total
    span = wing.reference_length
    offsets = jnp.linspace(0.0, segment, n_per_segment)

    def body(c: _Carry) -> _Carry:
        t1 = c.t + segment
        # under vmap finished members still run the body: give them a trivial start
        y_start = jnp.where(c.done, jnp.zeros_like(c.y), c.y)
        sol, rstatus = integrate(rhs, y_start, c.t, t1, c.t + offsets, modes=modes, wing=wing,
                                 solver=solver, rtol=rtol, atol=atol, max_steps=max_steps,
                                 runaway_limit=runaway_limit)
        ys = sol.ys[:-1]
        tip = ys[:, :n] @ tips.T  # (p, 3)
        amp = half_peak_to_peak(tip)
        measure = amp[0] / span + amp[1]
        measure0 = jnp.where(c.k == 0, measure, c.measure0)
        change = jnp.max(jnp.abs(amp - c.amp_prev) / jnp.maximum(amp, 1e-300))
        status = jnp.where(
            rstatus == ResponseStatus.RUNAWAY, LCOStatus.RUNAWAY,
            jnp.where(rstatus != ResponseStatus.COMPLETED, LCOStatus.NOT_CONVERGED,
                      jnp.where(measure < decay_ratio * measure0, LCOStatus.DECAYED,
                                jnp.where((c.k > 0) & (change < lco_rtol), LCOStatus.LCO,
                                          LCOStatus.NOT_CONVERGED))))
        last = c.k + 1 >= n_segments
        done = (status != LCOStatus.NOT_CONVERGED) | (rstatus != ResponseStatus.COMPLETED) | last
        new = _Carry(
            k=c.k + 1, t=t1, y=ys[-1], amp_prev=amp, measure0=measure0,
            status=status.astype(jnp.int32), done=done, window=ys,
            hist_t=c.hist_t.at[c.k].set(t1), hist_amp=c.hist_amp.at[:, c.k].set(amp),
        )
        return jax.tree_util.tree_map(lambda a, b: jnp.where(c.done, a, b), c, new)

    init = _Carry(
        k=jnp.array(0), t=jnp.array(0.0), y=y0, amp_prev=jnp.full(3, jnp.inf),
        measure0=jnp.array(jnp.inf),
        status=jnp.where(invalid, LCOStatus.INVALID_INPUT, LCOStatus.NOT_CONVERGED).astype(
            jnp.int32),
        done=jnp.asarray(invalid), window=jnp.zeros((n_per_segment, y0.shape[-1])),
        hist_t=jnp.full(n_segments, jnp.inf), hist_amp=jnp.full((3, n_segments), jnp.inf),
    )
    c = jax.lax.while_loop(lambda c: ~c.done, body, init)

    xi = np.linspace(0.0, 1.0, n_stations) if modes.spanwise else np.zeros(1)
    shapes = wing.field_shapes(modes, xi)
    q = c.window[:, :n]
    fields = jnp.einsum("fkn,pn->pfk", shapes, q)  # (p, 3, k)
    window_t = c.t - segment + offsets
    amp, mean, freq = cycle_statistics(window_t, fields, fields[:, 0, -1])
    runaway = c.status == LCOStatus.RUNAWAY
    nan_if_invalid = lambda a: jnp.where(invalid, jnp.nan, a)  # noqa: E731
    return LCOResult(
        speed=jnp.asarray(speed_given, dtype=jnp.float64), status=c.status,
        stations=span_given * jnp.asarray(xi),
        amplitude=nan_if_invalid(jnp.where(runaway, jnp.inf, amp)),
        mean=jnp.where(runaway | invalid, jnp.nan, mean),
        frequency_hz=jnp.where(runaway | invalid, jnp.nan, freq),
        t_end=nan_if_invalid(c.t), history_t=nan_if_invalid(c.hist_t),
        history_amplitude=nan_if_invalid(c.hist_amp), window_t=nan_if_invalid(window_t),
        window_y=nan_if_invalid(c.window), modes=modes,
    )


def _section_time_defaults(section: TypicalSection, t_max, segment, sample_dt):
    """Fill unset windows in pitch periods T_α = 2π/ω_α of a concrete section."""
    if all(v is not None for v in (t_max, segment, sample_dt)):
        return t_max, segment, sample_dt
    omega = section.omega_torsion
    if not is_concrete(omega):
        raise AerojaxInputError(
            "segment, sample_dt and t_max must be given for a traced typical section (their "
            "defaults scale with its pitch period 2π/ω_α, which is not known here)")
    period = 2 * math.pi / float(omega)
    return (SECTION_T_MAX_PERIODS * period if t_max is None else t_max,
            SECTION_SEGMENT_PERIODS * period if segment is None else segment,
            period / SECTION_SAMPLES_PER_PERIOD if sample_dt is None else sample_dt)


def lco(wing: AnyWing | TypicalSection, speed, modes=(4, 2, 2), *, y0=None, t_max=None,
        segment=None, sample_dt=None, lco_rtol=DEFAULT_LCO_RTOL,
        decay_ratio=DEFAULT_DECAY_RATIO, n_stations: int | None = None,
        solver: str = "dopri8", rtol=DEFAULT_RTOL, atol=DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        runaway_limit=None, aero="quasi_steady", loads=None) -> LCOResult:
    """Integrate the nonlinear wing at ``speed`` until it decays, settles on a limit cycle
    or runs away (Figs. 14–23); see the module docstring for the criteria.

    Args:
        wing: a :class:`Wing`, :class:`NondimensionalWing` or
            :class:`~aerojax.TypicalSection` (see the module docstring).
        speed: freestream speed U [m/s] (traced: ``jax.vmap`` over it for a sweep).
        modes: (flap, torsion, lag) mode counts; ignored for a typical section.
        y0: initial state (q, q̇), shape (2n,) (traced); default 1 mm tip flap in flap
            mode 1, at rest; for a section (4,) = ``(h, α, ḣ, α̇)``, default α₀ = 1° at
            rest (:func:`aerojax.nonlinear.response.section_pitch_state`).
        t_max: the longest simulated time [s], default 20 s (a section: 2000 T_α). Static
            (sets the history length).
        segment: window length [s], default 0.1 s (a section: 20 T_α); it should hold
            several LCO cycles. Static.
        sample_dt: sampling interval inside a window [s], default 1e-4 s (a section:
            T_α/100); ≲ 1/100 of the LCO period keeps the refined amplitudes accurate to
            ~1e-7. Static.
        lco_rtol: relative change of the tip amplitudes between windows that counts as
            periodic.
        decay_ratio: amplitude ratio (to the first window) that counts as decayed.
        n_stations: spanwise stations (root to tip, equally spaced) of the outputs,
            default 33; a section has one (leave it None, or 1). Static.
        solver, rtol, atol, max_steps, runaway_limit: as in :func:`aerojax.simulate`
            (``max_steps`` is per window).
        aero: ``"quasi_steady"`` (the paper's) or ``"wagner"`` (R.T. Jones' two-lag Wagner
            model; ``window_y`` then also holds the aerodynamic lag states).
        loads: :class:`~aerojax.StaticLoads`: the LCO of the loaded wing, started (default
            ``y0``) from its static equilibrium plus the disturbance; ``amplitude`` is then
            about the static mean, which ``mean`` holds (docs/theory.md §13.4).

    Returns:
        :class:`LCOResult`.
    """
    require_x64()
    aero = as_time_domain_aero(aero)
    model, modes = model_and_layout(wing, modes)
    runaway_limit = model.runaway_limit if runaway_limit is None else runaway_limit
    check_scalar("speed", speed, nonnegative=True, scalar=True)
    if not modes.spanwise:  # no stations; windows in the section's pitch periods
        t_max, segment, sample_dt = _section_time_defaults(model, t_max, segment, sample_dt)
        if n_stations not in (None, 1) or isinstance(n_stations, bool):
            raise AerojaxInputError(
                f"n_stations = {n_stations!r} is not allowed for a typical section: it has no "
                "span, so it must be None or 1")
        n_stations = 1
    else:
        t_max = DEFAULT_T_MAX if t_max is None else t_max
        segment = DEFAULT_SEGMENT if segment is None else segment
        sample_dt = DEFAULT_SAMPLE_DT if sample_dt is None else sample_dt
        n_stations = DEFAULT_N_STATIONS if n_stations is None else n_stations
        check_static_number("n_stations", n_stations, integer=True, minimum=2)
    for name, value in (("t_max", t_max), ("segment", segment), ("sample_dt", sample_dt)):
        check_static_number(name, value)
    n_per_segment = int(round(segment / sample_dt)) + 1
    if n_per_segment < 16:
        raise AerojaxInputError(
            f"sample_dt = {sample_dt!r} is not allowed with segment = {segment!r}: a segment "
            "must hold at least 15 samples")
    n_segments = max(1, int(math.ceil(t_max / segment - 1e-9)))
    for what, count, limit in (("segments", n_segments, MAX_SEGMENTS),
                               ("samples per segment", n_per_segment, MAX_SAMPLES)):
        if count > limit:
            raise AerojaxInputError(
                f"t_max = {t_max!r}, segment = {segment!r}, sample_dt = {sample_dt!r} are not "
                f"allowed together: they make {count} {what}, at most {limit} are allowed")
    bounds = dict(lco_rtol=scalar_bound(positive=True),
                  decay_ratio=scalar_bound(positive=True, upper=1.0, allowed="in (0, 1)"))
    for name, value in (("lco_rtol", lco_rtol), ("decay_ratio", decay_ratio)):
        bounds[name].check(name, value, scalar=True)
    check_options(solver=solver, rtol=rtol, atol=atol, max_steps=max_steps,
                  runaway_limit=runaway_limit)
    from_trim = loads is not None and y0 is None
    loads = None if loads is None else check_loads(loads)
    y0 = initial_state(y0, model, modes, aero)
    invalid = any_invalid(
        wing, (speed, NONNEGATIVE), (y0, FINITE), (lco_rtol, bounds["lco_rtol"]),
        (decay_ratio, bounds["decay_ratio"]), *option_checks(rtol, atol, runaway_limit))
    if loads is not None:
        invalid = invalid | loads.invalid_input()
    return _lco(model, jnp.asarray(speed, dtype=jnp.float64), y0, modes, float(segment),
                n_per_segment, n_segments, n_stations, solver, rtol, atol, max_steps,
                runaway_limit, lco_rtol, decay_ratio, aero, invalid, loads, from_trim)


class NodalLine(eqx.Module):
    """The flap nodal line of an LCO (the paper's Figs. 24–30).

    At each span station the section's vertical motion at the chordwise point ``d`` aft
    of the elastic axis is ``w + dθ``; the point minimizing its mean-square oscillation is
    ``d* = −⟨w̃θ̃⟩/⟨θ̃²⟩`` (tildes: oscillation about the mean). Where flap and twist
    oscillate exactly in (anti)phase, coherence ``⟨w̃θ̃⟩²/(⟨w̃²⟩⟨θ̃²⟩) = 1`` and the section
    rotates about a fixed node — the paper's "nodal line of w displacement".

    Attributes:
        station: span position [m] of the most coherent interior station (refined by a
            parabola), where the section rotates about a node; nan unless ``LCO``.
        chord_position: the node at ``station``, from the leading edge [m] (outside
            [0, c] means the node lies off the section).
        coherence: per station, shape (k,).
        node_chord: ``d*`` per station from the leading edge [m], shape (k,).
    """

    station: Float[Array, "..."]
    chord_position: Float[Array, "..."]
    coherence: Float[Array, "... k"]
    node_chord: Float[Array, "... k"]


def nodal_line(result: LCOResult, wing: AnyWing) -> NodalLine:
    """The flap nodal line of ``result`` (see :class:`NodalLine`); vmapped results give
    one per member."""
    if not result.modes.spanwise:
        raise AerojaxInputError(
            f"result.modes = {result.modes} is not allowed: a nodal line needs a wing's LCO "
            "(stations along a span), not a typical section's")
    wing = as_model(wing)
    x = result.stations
    fields = jnp.einsum("fkn,...pn->...fpk", wing.field_shapes(result.modes, np.linspace(
        0.0, 1.0, x.shape[-1])), result.window_y[..., : result.modes.total])
    w = fields[..., 0, :, :] - result.mean[..., 0, None, :]
    th = fields[..., 1, :, :] - result.mean[..., 1, None, :]
    ww, tt, wt = (jnp.mean(a * b, axis=-2) for a, b in ((w, w), (th, th), (w, th)))
    coherence = wt**2 / jnp.maximum(ww * tt, 1e-300)
    d_star = -wt / jnp.maximum(tt, 1e-300)
    b, a_h = wing.section_geometry(x / wing.reference_length)
    ea = b * (1 + a_h)  # the elastic axis aft of the leading edge at each station [m]
    k = x.shape[-1]
    i = jnp.argmax(coherence[..., 1:-1], axis=-1) + 1
    take = lambda a, o: jnp.take_along_axis(a, (i + o)[..., None], -1)[..., 0]  # noqa: E731
    cm, c0, cp = take(coherence, -1), take(coherence, 0), take(coherence, 1)
    curv = cm - 2 * c0 + cp
    off = jnp.where(curv < 0, 0.5 * (cm - cp) / jnp.where(curv < 0, curv, -1.0), 0.0)
    off = jnp.clip(off, -0.5, 0.5)
    h = x[..., 1] - x[..., 0]
    station = x[..., 0] + (i + off) * h
    # d* interpolated linearly to the refined station
    lo = jnp.clip(jnp.floor(i + off).astype(int), 0, k - 2)
    frac = i + off - lo
    node = ea + d_star
    d = (1 - frac) * take(node, lo - i) + frac * take(node, lo + 1 - i)
    ok = result.status == LCOStatus.LCO
    return NodalLine(
        station=jnp.where(ok, station, jnp.nan), chord_position=jnp.where(ok, d, jnp.nan),
        coherence=coherence, node_chord=node,
    )


def flap_envelope_minimum(result: LCOResult) -> Float[Array, "..."]:
    """Span position [m] of the interior minimum of the flap amplitude envelope
    ``amplitude[0]`` (Fig. 20), refined by a parabola; nan without one or unless ``LCO``.
    (Not the nodal line: see :func:`nodal_line`.)"""
    a = result.amplitude[..., 0, :]
    x = result.stations
    k = a.shape[-1]
    inner = (a[..., 1:-1] < a[..., :-2]) & (a[..., 1:-1] < a[..., 2:])
    # the outermost interior minimum (the envelope rises from the clamped root)
    idx = jnp.arange(1, k - 1)
    i = jnp.max(jnp.where(inner, idx, -1), axis=-1)
    found = i > 0
    j = jnp.clip(i, 1, k - 2)
    take = lambda o: jnp.take_along_axis(a, (j + o)[..., None], -1)[..., 0]  # noqa: E731
    ym, y0, yp = take(-1), take(0), take(1)
    curv = ym - 2 * y0 + yp
    offset = jnp.where(curv > 0, 0.5 * (ym - yp) / jnp.where(curv > 0, curv, 1.0), 0.0)
    h = x[..., 1] - x[..., 0]
    return jnp.where(found & (result.status == LCOStatus.LCO), x[..., 0] + (j + offset) * h,
                     jnp.nan)
