"""Periodic orbits (limit cycles) as a boundary-value problem (docs/theory.md §12).

A limit cycle of ``ẏ = f(y)`` (:mod:`aerojax.nonlinear.response`: the wing's Galerkin
equations, or the typical section's, with quasi-steady or Wagner aerodynamics) is found
directly, not by waiting for a time march to settle. With ``θ = ωt`` the orbit ``y(θ)`` is
2π-periodic and ``ω y'(θ) = f(y)``. It is sampled at ``N = 2H + 1`` equally spaced phases
θ_j = 2πj/N (``H`` harmonics) and ``y'`` is the exact derivative of the trigonometric
interpolant (the Fourier differentiation matrix ``D``): Fourier collocation, the
pseudo-spectral form of harmonic balance with its nonlinear terms evaluated in time.
Unknowns are the ``N × m`` samples and ω; equations ``ω D Y − f(Y) = 0`` plus the integral
phase condition ``Σ_j ⟨Y_j, (D Y_ref)_j⟩ = 0`` against the guess. Newton
(:class:`optimistix.Newton`, dense Jacobian by forward-mode autodiff) solves them, and the
result is differentiable: optimistix's implicit adjoint gives the exact derivatives of the
orbit (docs/theory.md §12.4).

The collocation answer is certified by time integration: one period of the full equations
and their variational equations (diffrax Dopri8) from ``Y_0`` gives the closure defect
``‖y(T) − y(0)‖`` and the monodromy matrix Φ(T), whose eigenvalues are the Floquet
multipliers. One of them is 1 (the phase); the orbit is stable when all the others lie
inside the unit circle. An orbit whose integration does not close to ``closure_tol`` is
reported ``UNRESOLVED`` (more harmonics are needed), never ``CONVERGED``.

Amplitudes and means use the definitions of :func:`aerojax.lco` (half peak-to-peak of the
tip flap, twist and lag; the mean over whole cycles), with the extrema of the trigonometric
interpolant found exactly (Newton on its derivative).
"""

from __future__ import annotations

import math
from functools import partial

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx
from jaxtyping import Array, Complex, Float, Int

from aerojax.aero.loads import applied_loads
from aerojax.aero.models import AerodynamicModel, as_time_domain_aero
from aerojax.core.compile import THROUGHPUT, jit
from aerojax.core.errors import (
    FINITE,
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
from aerojax.nonlinear.lco import LCOResult, LCOStatus, lco
from aerojax.static.equilibrium import check_loads

DEFAULT_HARMONICS = 12  #: H: N = 2H + 1 collocation phases (docs/theory.md §12.1)
DEFAULT_RTOL = 1e-10  #: Newton's relative step tolerance (scaled unknowns)
DEFAULT_CLOSURE_TOL = 1e-6  #: largest closure defect of a CONVERGED orbit
DEFAULT_MAX_STEPS = 40  #: Newton iterations
#: Tolerances and step budget of the one-period certifying integration.
FLOQUET_RTOL, FLOQUET_ATOL, FLOQUET_MAX_STEPS = 1e-11, 1e-14, 100_000
#: Samples per period taken from a time march used as a guess.
GUESS_SAMPLES = 64
#: An orbit smaller than this fraction of its guess has collapsed onto the equilibrium.
EQUILIBRIUM_RATIO = 1e-8


class OrbitStatus(StatusCode):
    """Outcome of :func:`periodic_orbit`."""

    CONVERGED = 0, ("the collocation equations are solved and one period of time integration "
                    "closes the orbit to closure_tol")
    NOT_CONVERGED = 1, "Newton did not converge in max_steps iterations"
    DIVERGED = 2, ("the iterates left the bounded region (tip past runaway_limit, non-finite, "
                   "or a frequency <= 0): no bounded orbit near the guess")
    EQUILIBRIUM = 3, ("Newton converged onto the equilibrium (zero amplitude): there is no "
                      "orbit near the guess")
    UNRESOLVED = 4, ("the collocation equations are solved but one period of time integration "
                     "misses closing by more than closure_tol: use more harmonics")
    INVALID_INPUT = 5, ("a traced model field, speed, guess or option is non-finite or out "
                        "of range; nothing was solved and the measured fields are nan")


#: Readable name of an integer :class:`OrbitStatus` code.
orbit_status_label = OrbitStatus.label_of


def fourier_derivative_matrix(n: int) -> np.ndarray:
    """``D`` with ``(D y)_j = y'(θ_j)`` for the trigonometric interpolant of ``n`` (odd)
    equally spaced samples on [0, 2π): ``D_jk = ½ (−1)^{j−k} / sin((j−k)π/n)``."""
    d = np.arange(n)[:, None] - np.arange(n)[None, :]
    with np.errstate(divide="ignore"):
        matrix = 0.5 * (-1.0) ** d / np.sin(d * np.pi / n)
    matrix[d == 0] = 0.0
    return matrix


def resample(states: Float[Array, "p m"], n: int) -> Float[Array, "n m"]:
    """Samples of a periodic signal (``p`` equally spaced over one period, axis 0) at ``n``
    equally spaced phases, by trigonometric interpolation (the Nyquist term of an even
    ``p`` is dropped)."""
    p = states.shape[0]
    c = jnp.fft.rfft(states, axis=0) / p
    h = (min(p, n) - 1) // 2
    k = jnp.arange(h + 1)
    theta = 2 * jnp.pi * jnp.arange(n) / n
    basis = jnp.exp(1j * theta[:, None] * k[None, :])  # (n, h+1)
    weights = jnp.where(k == 0, 1.0, 2.0)
    return jnp.real(basis @ (weights[:, None] * c[: h + 1]))


def _trig(c: Complex[Array, "h f"], theta, order: int):
    """``order``-th derivative at phases ``theta`` (t,) of the real signals whose rfft/N
    coefficients are ``c`` (h+1, f): shape (t, f)."""
    k = jnp.arange(c.shape[0])
    weights = jnp.where(k == 0, 1.0, 2.0) * (1j * k) ** order
    return jnp.real(jnp.exp(1j * theta[:, None] * k[None, :]) @ (weights[:, None] * c))


def signal_statistics(samples: Float[Array, "n f"]):
    """Half peak-to-peak and mean of each periodic signal sampled at ``n`` equally spaced
    phases (axis 0), extrema of the trigonometric interpolant refined by Newton on its
    derivative: ``(amplitude (f,), mean (f,))``."""
    n = samples.shape[0]
    c = jnp.fft.rfft(samples, axis=0) / n
    fine = 2 * jnp.pi * jnp.arange(16 * n) / (16 * n)
    values = _trig(c, fine, 0)

    def extremum(sign):
        theta = fine[jnp.argmax(sign * values, axis=0)]  # (f,)
        theta = jax.lax.stop_gradient(theta)
        for _ in range(4):  # Newton on s'(θ) = 0 (the grid point is within h/32 of it)
            d1 = jax.vmap(lambda th, cf: _trig(cf[:, None], th[None], 1)[0, 0],
                          in_axes=(0, 1))(theta, c)
            d2 = jax.vmap(lambda th, cf: _trig(cf[:, None], th[None], 2)[0, 0],
                          in_axes=(0, 1))(theta, c)
            theta = theta - jnp.where(d2 != 0, d1 / jnp.where(d2 != 0, d2, 1.0), 0.0)
        theta = jax.lax.stop_gradient(theta)  # the value's derivative needs no dθ (s' = 0)
        return jax.vmap(lambda th, cf: _trig(cf[:, None], th[None], 0)[0, 0],
                        in_axes=(0, 1))(theta, c)

    top, bottom = extremum(1.0), extremum(-1.0)
    return 0.5 * (top - bottom), jnp.real(c[0])


def orbit_field(model: StructuralModel, speed, modes: Modes, aero: AerodynamicModel,
                force=None):
    """``F(Y)``: the right-hand side ``f`` applied to each row of the samples ``Y``
    (``force``: the constant generalized force of static loads, docs/theory.md §13.4)."""
    rhs, _ = aero.first_order_rhs(model, speed, modes, force=force)
    return jax.vmap(lambda y: rhs(0.0, y))


def collocation_residual(states, omega, field, derivative):
    """``ω D Y − F(Y)``, shape (N, m) (docs/theory.md §12.2)."""
    return omega * (derivative @ states) - field(states)


def state_scale(states: Float[Array, "n m"]) -> Float[Array, " m"]:
    """Per-component scale of an orbit: its largest |sample|, floored at 1e-9 of the
    largest over all components (the unknowns Newton sees are the samples over this)."""
    peak = jnp.max(jnp.abs(states), axis=0)
    return jnp.maximum(peak, 1e-9 * jnp.max(peak))


def monodromy(model: StructuralModel, speed, modes: Modes, aero: AerodynamicModel, y0,
              period, *, rtol=FLOQUET_RTOL, atol=FLOQUET_ATOL,
              max_steps: int = FLOQUET_MAX_STEPS, force=None):
    """One period of ``ẏ = f(y)`` and of its variational equations ``Φ̇ = ∂f/∂y Φ``,
    Φ(0) = I, from ``y0`` (diffrax Dopri8): ``(y(T), Φ(T), ok)``. Not differentiated
    (its inputs are held constant)."""
    y0, period, speed = (jax.lax.stop_gradient(v) for v in (y0, period, speed))
    model, force = jax.lax.stop_gradient((model, force))
    rhs, _ = aero.first_order_rhs(model, speed, modes, force=force)

    def vector_field(t, z, args):
        y, phi = z
        fy, jvp = jax.linearize(lambda y_: rhs(t, y_), y)
        return fy, jax.vmap(jvp, in_axes=1, out_axes=1)(phi)

    m = y0.shape[-1]
    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(vector_field), diffrax.Dopri8(), 0.0, period, dt0=None,
        y0=(y0, jnp.eye(m)), saveat=diffrax.SaveAt(t1=True),
        stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol, pcoeff=0.4,
                                                  icoeff=1.0),
        max_steps=max_steps, throw=False)
    y_end, phi = sol.ys[0][-1], sol.ys[1][-1]
    ok = (sol.result == diffrax.RESULTS.successful) & jnp.all(jnp.isfinite(phi))
    return y_end, phi, ok


def closure_defect(states, y_end, layout_sizes) -> Float[Array, ""]:
    """``max`` over the blocks (q, q̇, lag states) of ``‖y(T) − y(0)‖∞ / ‖Y‖∞`` of the
    block: the relative miss of one integrated period."""
    start, out = 0, jnp.asarray(0.0)
    for size in layout_sizes:
        block = slice(start, start + size)
        peak = jnp.max(jnp.abs(states[:, block]))
        miss = jnp.max(jnp.abs(y_end[block] - states[0, block]))
        out = jnp.maximum(out, miss / jnp.maximum(peak, 1e-300))
        start += size
    return out


def nontrivial(multipliers: Complex[Array, " m"]) -> Complex[Array, " m"]:
    """The multipliers with the one nearest 1 (the phase's) replaced by 0."""
    i = jnp.argmin(jnp.abs(multipliers - 1.0))
    return multipliers.at[i].set(0.0)


def floquet_multipliers(phi) -> Complex[Array, " m"]:
    """Eigenvalues of the monodromy matrix, largest modulus first."""
    mu = jnp.linalg.eigvals(jax.lax.stop_gradient(phi))
    return mu[jnp.argsort(-jnp.abs(mu))]


class PeriodicOrbit(eqx.Module):
    """A limit cycle at one speed (docs/theory.md §12).

    Fields are indexed (flap, twist, lag) = (0, 1, 2): tip flap and lag in m, tip twist in
    rad (a typical section: plunge h [m], pitch α [rad], 0).

    Attributes:
        speed: freestream speed U [m/s].
        status: :class:`OrbitStatus` code.
        frequency: ω [rad/s] of the orbit.
        states: the state ``y`` (q, q̇ and any aerodynamic lag states) at the N = 2H + 1
            phases θ_j = 2πj/N, t_j = θ_j/ω, shape (N, m).
        tip_amplitude: half peak-to-peak of the tip flap, twist, lag, shape (3,).
        tip_mean: their mean over the period, shape (3,) (the static lag offset is
            ``tip_mean[2]``).
        multipliers: Floquet multipliers, largest modulus first, shape (m,).
        closure: relative miss of one integrated period (:func:`closure_defect`).
        newton_steps: Newton iterations taken.
        modes: the coordinate layout (static).
    """

    speed: Float[Array, ""]
    status: Int[Array, ""]
    frequency: Float[Array, ""]
    states: Float[Array, "N m"]
    tip_amplitude: Float[Array, " 3"]
    tip_mean: Float[Array, " 3"]
    multipliers: Complex[Array, " m"]
    closure: Float[Array, ""]
    newton_steps: Int[Array, ""]
    modes: Modes = eqx.field(static=True)

    @property
    def frequency_hz(self) -> Float[Array, ...]:
        return self.frequency / (2 * jnp.pi)

    @property
    def period(self) -> Float[Array, ...]:
        """T = 2π/ω [s]."""
        return 2 * jnp.pi / self.frequency

    @property
    def harmonics(self) -> int:
        return (self.states.shape[-2] - 1) // 2

    @property
    def max_multiplier(self) -> Float[Array, ...]:
        """Largest |μ| of the multipliers other than the phase's (the one nearest 1)."""
        return jnp.max(jnp.abs(jnp.vectorize(nontrivial, signature="(m)->(m)")(
            self.multipliers)), axis=-1)

    @property
    def stable(self) -> Array:
        """All multipliers but the phase's inside the unit circle (False unless
        ``CONVERGED``)."""
        return (self.max_multiplier < 1.0) & (self.status == OrbitStatus.CONVERGED)

    @property
    def converged(self) -> Array:
        return self.status == OrbitStatus.CONVERGED

    def sample(self, n: int = 256):
        """``(t (n,), y (n, m))``: the orbit at ``n`` equally spaced times over one period
        (trigonometric interpolation of ``states``)."""
        return (jnp.arange(n) / n * self.period[..., None],
                jnp.vectorize(lambda s: resample(s, n), signature="(p,m)->(n,m)")(
                    self.states))


def orbit_from_guess(guess, state_size: int, what: str = "guess"):
    """``(samples (p, m) over one period from t = 0, ω [rad/s])`` of a guess: a
    :class:`PeriodicOrbit`, an :class:`~aerojax.LCOResult` (its last window: the last full
    period) or a tuple ``(samples, period)``."""
    if isinstance(guess, PeriodicOrbit):
        states, omega = guess.states, guess.frequency
    elif isinstance(guess, LCOResult):
        f = np.asarray(guess.frequency)
        if f.shape != () or not np.isfinite(f) or f <= 0:
            raise AerojaxInputError(
                f"{what} is an LCOResult without a finite frequency (status "
                f"{int(np.asarray(guess.status))}): it must be a settled limit cycle")
        t, y = np.asarray(guess.window_t), np.asarray(guess.window_y)
        period = 1.0 / float(f)
        p = GUESS_SAMPLES  # a fixed count: guesses from any march share compiled code
        ts = t[-1] - period + period * np.arange(p) / p
        states = np.stack([np.interp(ts, t, y[:, i]) for i in range(y.shape[1])], axis=1)
        omega = 2 * math.pi / period
    elif isinstance(guess, tuple) and len(guess) == 2:
        states, period = guess
        if is_concrete(period):
            POSITIVE.check(f"{what} period", real_array(f"{what} period", period))
        omega = 2 * jnp.pi / jnp.asarray(period, dtype=jnp.float64)
    else:
        raise AerojaxInputError(
            f"{what} = {type(guess).__name__} is not allowed: it must be a PeriodicOrbit, an "
            "LCOResult or a tuple (states over one period (p, m), period [s])")
    states = jnp.asarray(states, dtype=jnp.float64)
    if states.ndim != 2 or states.shape[1] != state_size or states.shape[0] < 3:
        raise AerojaxInputError(
            f"{what} states have shape {states.shape}, which is not allowed: they must be "
            f"(p, {state_size}) with p >= 3 samples over one period of the state "
            f"(q, q̇{', lag states' if state_size else ''})")
    if is_concrete(states):
        FINITE.check(f"{what} states", real_array(f"{what} states", states))
    return states, jnp.asarray(omega, dtype=jnp.float64)


def block_sizes(modes: Modes, state_size: int) -> tuple[int, ...]:
    """Sizes of the (q, q̇[, lag states]) blocks of a state of ``state_size``."""
    n = modes.total
    rest = state_size - 2 * n
    return (n, n, rest) if rest else (n, n)


def measure(model: StructuralModel, modes: Modes, states):
    """``(tip amplitude (3,), tip mean (3,))`` of an orbit's samples."""
    tip = states[:, : modes.total] @ model.tip_shapes(modes).T
    return signal_statistics(tip)


def certify(model, speed, modes, aero, states, omega, *, closure_tol, runaway_limit,
            newton_ok, scale_ref, force=None):
    """Status, multipliers, closure, amplitude and mean of a solved orbit."""
    amplitude, mean = measure(model, modes, states)
    period = 2 * jnp.pi / jnp.where(omega > 0, omega, 1.0)
    finite = jnp.all(jnp.isfinite(states)) & jnp.isfinite(omega)
    safe_states = jnp.where(finite, states, 0.0)
    y_end, phi, ok = monodromy(model, speed, modes, aero, safe_states[0],
                               jnp.where(finite, period, 1.0), force=force)
    closure = closure_defect(safe_states, y_end, block_sizes(modes, states.shape[1]))
    length = model.reference_length
    tip_scale = jnp.array([1.0 / length, 1.0, 1.0 / length])
    size = jnp.max(jnp.abs(amplitude + jnp.abs(mean)) * tip_scale)
    diverged = ~finite | (omega <= 0) | (size > runaway_limit)
    orbit_size = jnp.max(jnp.abs(states - jnp.mean(states, axis=0)) / scale_ref)
    multipliers = jnp.where(ok, floquet_multipliers(jnp.where(ok, phi, 0.0)), jnp.nan)
    # an orbit off by δ misses closing by about (Φ − I)δ: allow the spread of an unstable one
    spread = jnp.maximum(1.0, jnp.max(jnp.abs(nontrivial(multipliers))))
    status = jnp.where(
        diverged, OrbitStatus.DIVERGED,
        jnp.where(~newton_ok, OrbitStatus.NOT_CONVERGED,
                  jnp.where(orbit_size < EQUILIBRIUM_RATIO, OrbitStatus.EQUILIBRIUM,
                            jnp.where(~ok | ~(closure <= closure_tol * spread),
                                      OrbitStatus.UNRESOLVED, OrbitStatus.CONVERGED))))
    return status.astype(jnp.int32), multipliers, closure, amplitude, mean


@partial(jit, profile=THROUGHPUT, static_argnames=("modes", "aero", "harmonics", "max_steps"))
def _periodic_orbit(model, speed, guess_states, guess_omega, modes, aero, harmonics, rtol,
                    closure_tol, runaway_limit, max_steps, invalid=False, loads=None):
    speed_given = speed
    model = model.neutralized(invalid).prepared(modes)
    speed = jnp.where(invalid, 0.0, speed)
    if loads is not None:
        loads = loads.neutralized(loads.invalid_input())
    n = 2 * harmonics + 1
    guess = jnp.where(invalid, 1.0, resample(guess_states, n))
    omega0 = jnp.where(invalid | ~(guess_omega > 0), 1.0, guess_omega)
    derivative = jnp.asarray(fourier_derivative_matrix(n))
    scale = state_scale(guess)
    reference = derivative @ guess / scale  # phase condition Σ⟨Y/s, D Y_ref/s⟩ = 0

    def equations(x, args):
        model_, speed_, loads_ = args
        y = x[0] * scale
        omega = x[1] * omega0
        force = None if loads_ is None else applied_loads(model_, speed_, modes, loads_)
        field = orbit_field(model_, speed_, modes, aero, force)
        residual = collocation_residual(y, omega, field, derivative) / (omega0 * scale)
        return residual, jnp.sum(x[0] * reference) / n

    solver = optx.Newton(rtol=rtol, atol=1e-3 * rtol)
    sol = optx.root_find(equations, solver, (guess / scale, jnp.asarray(1.0)),
                         args=(model, speed, loads), max_steps=max_steps, throw=False)
    states, omega = sol.value[0] * scale, sol.value[1] * omega0
    status, multipliers, closure, amplitude, mean = certify(
        model, speed, modes, aero, states, omega, closure_tol=closure_tol,
        runaway_limit=runaway_limit, newton_ok=sol.result == optx.RESULTS.successful,
        scale_ref=scale,
        force=None if loads is None else applied_loads(model, speed, modes, loads))
    status = jnp.where(invalid, OrbitStatus.INVALID_INPUT, status).astype(jnp.int32)
    nan = lambda a: jnp.where(invalid, jnp.nan, a)  # noqa: E731
    return PeriodicOrbit(
        speed=jnp.asarray(speed_given, dtype=jnp.float64), status=status,
        frequency=nan(omega), states=nan(states), tip_amplitude=nan(amplitude),
        tip_mean=nan(mean), multipliers=nan(multipliers), closure=nan(closure),
        newton_steps=sol.stats["num_steps"], modes=modes)


def periodic_orbit(wing, speed, modes=(4, 2, 2), *, guess=None, harmonics: int =
                   DEFAULT_HARMONICS, aero="quasi_steady", rtol=DEFAULT_RTOL,
                   closure_tol=DEFAULT_CLOSURE_TOL, runaway_limit=None,
                   max_steps: int = DEFAULT_MAX_STEPS, loads=None) -> PeriodicOrbit:
    """The limit cycle of ``wing`` at ``speed`` near ``guess`` (docs/theory.md §12).

    Args:
        wing: a :class:`~aerojax.Wing`, :class:`~aerojax.NondimensionalWing`,
            :class:`~aerojax.SpanwiseWing` or :class:`~aerojax.TypicalSection`.
        speed: freestream speed U [m/s] (traced: vmap over it, with one guess each).
        modes: (flap, torsion, lag) mode counts; ignored for a typical section.
        guess: a :class:`PeriodicOrbit` (a neighbour on a branch), an
            :class:`~aerojax.LCOResult` (a settled time march) or ``(states, period)``:
            the state at p >= 3 equally spaced times over one period from t = 0, shape
            (p, m), and the period [s]. Default: one time march
            ``aerojax.lco(wing, speed, modes, aero=aero)`` (a stable cycle only; pass a
            guess for an unstable one, e.g. from :func:`aerojax.lco_branch`).
        harmonics: H, the orbit's harmonics; N = 2H + 1 collocation phases (static).
        aero: ``"quasi_steady"`` or ``"wagner"`` (a model with a time-domain form).
        rtol: Newton's step tolerance on the scaled unknowns.
        closure_tol: the largest relative miss of one integrated period of a
            ``CONVERGED`` orbit (:func:`closure_defect`).
        runaway_limit: an orbit whose tip |w|/L, |θ| or |v|/L (a section: |h|/b, |α|)
            passes it is ``DIVERGED``; default the model's (1; a section 10).
        max_steps: Newton iterations (static).
        loads: :class:`~aerojax.StaticLoads`: the orbit of the loaded wing, about its static
            mean (``tip_mean``; docs/theory.md §13.4); the default guess marches with them.

    Returns:
        :class:`PeriodicOrbit`; its ``status`` says whether it is trustworthy.
    """
    require_x64()
    aero = as_time_domain_aero(aero)
    model, layout = model_and_layout(wing, modes)
    loads = None if loads is None else check_loads(loads)
    check_scalar("speed", speed, positive=True, scalar=True)
    check_static_number("harmonics", harmonics, integer=True, minimum=2)
    check_static_number("max_steps", max_steps, integer=True, minimum=1)
    for name, value in (("rtol", rtol), ("closure_tol", closure_tol)):
        check_scalar(name, value, positive=True, scalar=True)
    runaway_limit = model.runaway_limit if runaway_limit is None else runaway_limit
    check_scalar("runaway_limit", runaway_limit, positive=True, scalar=True)
    state_size = aero.state_size(model, layout)
    if guess is None:
        if not is_concrete(speed):
            raise AerojaxInputError(
                "guess must be given for a traced speed (the default guess is a time march)")
        march = lco(wing, speed, modes, aero=aero, loads=loads)
        if int(march.status) != LCOStatus.LCO:
            status = (OrbitStatus.DIVERGED if int(march.status) == LCOStatus.RUNAWAY else
                      OrbitStatus.EQUILIBRIUM)
            return _failed(speed, status, state_size, harmonics, layout)
        guess = march
    states, omega = orbit_from_guess(guess, state_size)
    invalid = any_invalid(model, (speed, POSITIVE), (states, FINITE), (omega, POSITIVE),
                          (rtol, POSITIVE), (closure_tol, POSITIVE),
                          (runaway_limit, POSITIVE))
    if loads is not None:
        invalid = invalid | loads.invalid_input()
    return _periodic_orbit(model, jnp.asarray(speed, dtype=jnp.float64), states, omega,
                           layout, aero, harmonics, rtol, closure_tol, runaway_limit,
                           max_steps, invalid, loads)


def _failed(speed, status, state_size, harmonics, layout) -> PeriodicOrbit:
    """An orbit result with nothing solved (the default guess could not be formed)."""
    nan = jnp.nan
    return PeriodicOrbit(
        speed=jnp.asarray(speed, dtype=jnp.float64), status=jnp.asarray(status, jnp.int32),
        frequency=jnp.asarray(nan), states=jnp.full((2 * harmonics + 1, state_size), nan),
        tip_amplitude=jnp.full(3, nan), tip_mean=jnp.full(3, nan),
        multipliers=jnp.full(state_size, nan + 0j), closure=jnp.asarray(nan),
        newton_steps=jnp.asarray(0), modes=layout)

