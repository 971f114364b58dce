"""Exact derivatives of limit cycles: the LCO amplitude at a speed and the fold speed
(docs/theory.md §12.4).

Both are implicit-function-theorem derivatives of the orbit equations, taken in reverse
mode through optimistix's implicit adjoint (no differentiation through Newton's
iterations):

* the amplitude at a fixed speed U: the orbit ``Y(p)`` solves ``ω D Y − F(Y; U, p) = 0``
  with its phase condition; the tip amplitude is a smooth function of Y (the extrema of
  its trigonometric interpolant);
* the fold speed U_fold (the largest speed of the stable branch, where bounded LCOs end):
  along the branch parametrized by an anchor c (the arclength equation held at the fold's
  point and tangent), ``U_fold(p) = max_c U(c; p)``, so by the envelope theorem
  ``dU_fold/dp = ∂U/∂p`` at fixed c — the derivative of the speed of the anchored orbit
  equations at the fold. The fold itself is re-located for each design by the same
  Illinois search as :func:`aerojax.lco_branch` (between the branch points around it).

Parameter names are those of :mod:`aerojax.studies.parameters` (``"mu"``, ``"a_h"``,
``"x_alpha"``, ``"gj[3]"``, …).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from aerojax.core.compile import jit
from aerojax.core.errors import AerojaxInputError
from aerojax.model.structure import as_model, model_and_layout
from aerojax.nonlinear.periodic import (
    DEFAULT_HARMONICS,
    OrbitStatus,
    PeriodicOrbit,
    fourier_derivative_matrix,
    periodic_orbit,
)
from aerojax.studies import parameters
from aerojax.studies.lco_branch import LCOBranch, _corrector, _fold, _weights


def _names(wing, names) -> tuple[str, ...]:
    if isinstance(names, str) or not isinstance(names, Sequence) or not names:
        raise AerojaxInputError(
            f"names = {names!r} is not allowed: it must be a non-empty sequence of parameter "
            "names, e.g. ('mu', 'x_alpha')")
    for name in names:
        parameters.check_name(wing, name, "names")
    return tuple(names)


def _values(wing, names):
    return jnp.array([float(parameters.get(wing, n)) for n in names])


class LCOSensitivity(eqx.Module):
    """The LCO at one speed and its derivatives with respect to ``names``.

    Attributes:
        names: the parameters (static).
        orbit: the converged :class:`~aerojax.PeriodicOrbit` the derivatives hold on.
        amplitude_gradient: d tip_amplitude / d p, shape (3, k) (per unit of each
            parameter).
        frequency_gradient: d frequency_hz / d p, shape (k,).
    """

    names: tuple[str, ...] = eqx.field(static=True)
    orbit: PeriodicOrbit
    amplitude_gradient: Float[Array, "3 k"]
    frequency_gradient: Float[Array, " k"]

    @property
    def tip_amplitude(self) -> Float[Array, " 3"]:
        """Tip flap [m], twist [rad], lag [m] amplitudes."""
        return self.orbit.tip_amplitude

    @property
    def frequency_hz(self) -> Float[Array, ""]:
        return self.orbit.frequency_hz

    def as_dict(self) -> dict[str, np.ndarray]:
        """``{name: d(flap, twist, lag amplitude)/d name}``."""
        return {n: np.asarray(self.amplitude_gradient[:, i]) for i, n in enumerate(self.names)}


def lco_sensitivity(wing, speed, names, modes=(4, 2, 2), *, guess=None,
                    aero="quasi_steady", harmonics: int = DEFAULT_HARMONICS) -> LCOSensitivity:
    """The LCO at ``speed`` and the exact derivatives of its tip amplitudes and frequency
    with respect to the parameters ``names`` (docs/theory.md §12.4).

    ``guess`` as in :func:`aerojax.periodic_orbit` (default: a time march at ``speed``);
    the derivatives hold on the orbit it leads to, which must be ``CONVERGED`` (else a
    clear error).
    """
    names = _names(wing, names)
    if guess is None:  # the default guess, formed once outside the differentiated solve
        guess = periodic_orbit(wing, speed, modes, aero=aero, harmonics=harmonics)
        if int(guess.status) != OrbitStatus.CONVERGED:
            guess = None

    def outputs(values):
        design = parameters.with_values(wing, dict(zip(names, values)))
        orbit = periodic_orbit(design, speed, modes, guess=guess, aero=aero,
                               harmonics=harmonics)
        return jnp.concatenate([orbit.tip_amplitude, orbit.frequency_hz[None]]), orbit

    jac, orbit = (None, None) if guess is None else jax.jacrev(outputs, has_aux=True)(
        _values(wing, names))
    if orbit is None or int(orbit.status) != OrbitStatus.CONVERGED:
        status = "no guess" if orbit is None else OrbitStatus.label_of(orbit.status)
        raise AerojaxInputError(
            f"no converged LCO at speed = {float(speed)!r} near the guess (status "
            f"{status}): derivatives need a converged orbit")
    return LCOSensitivity(names=names, orbit=orbit, amplitude_gradient=jac[:3],
                          frequency_gradient=jac[3])


class FoldSensitivity(eqx.Module):
    """The fold speed of an LCO branch and its derivatives.

    Attributes:
        names: the parameters (static).
        speed: U_fold [m/s], where the branch turns (bounded LCOs end there when it is the
            stable branch's upper end).
        gradient: dU_fold/dp [m/s per unit of each parameter], shape (k,).
        tip_amplitude: the fold orbit's tip amplitudes, (3,).
        converged: the fold was re-located and certified.
    """

    names: tuple[str, ...] = eqx.field(static=True)
    speed: Float[Array, ""]
    gradient: Float[Array, " k"]
    tip_amplitude: Float[Array, " 3"]
    converged: Array

    def as_dict(self) -> dict[str, float]:
        return {n: float(self.gradient[i]) for i, n in enumerate(self.names)}


def _bracket(branch: LCOBranch, fold: int):
    """``(x_a, τ_a, Δs)``: the point before fold number ``fold`` and the arclength from it
    to the point after."""
    folds = branch.folds
    if not isinstance(fold, int) or isinstance(fold, bool) or not 0 <= fold < folds.size:
        raise AerojaxInputError(
            f"fold = {fold!r} is not allowed: the branch has {folds.size} fold(s), so it "
            f"must be an integer in [0, {folds.size})")
    i = int(folds[fold])
    if not 0 < i < len(branch.speed) - 1:
        raise AerojaxInputError(
            f"fold {fold} is the branch's last point: continue the branch past it first")
    c = branch.continuation
    x_a, tangent, x_b = c["x"][i - 1], c["tangent"][i - 1], c["x"][i + 1]
    n = 2 * c["harmonics"] + 1
    weights = np.asarray(_weights(n, c["scale"].shape[0]))
    return x_a, tangent, float(np.sum(weights * (x_b - x_a) * tangent)), c


@partial(jit, static_argnames=("names", "modes", "aero", "harmonics", "max_steps"))
def _anchored_speed_gradient(wing, values, x_star, t_star, phase_star, *, names, scale,
                             omega_ref, value_ref, modes, aero, harmonics, max_steps):
    """dU/dp of the orbit equations anchored at the fold (x*, τ*): the fold speed's
    derivative by the envelope theorem."""
    def anchored_speed(values_):
        design = parameters.with_values(wing, dict(zip(names, values_)))
        model = as_model(design).prepared(modes)
        x, *_ = _corrector(model, x_star, x_star, t_star, 0.0, phase_star, scale, omega_ref,
                           value_ref, modes, aero, harmonics, max_steps)
        return x[-1] * value_ref

    return jax.grad(anchored_speed)(values)


def fold_speed(wing, branch: LCOBranch, names=None, *, fold: int = 0,
               modes=(4, 2, 2)) -> FoldSensitivity:
    """The speed of fold number ``fold`` of ``branch`` for ``wing`` (the branch's wing or a
    nearby design: the fold is re-located between the branch points around it) and its
    exact derivatives with respect to ``names`` (docs/theory.md §12.4).

    For the paper's wings the first fold above U_F is where the bounded LCOs end; use
    ``branch.events`` / ``branch.fold_speeds`` to pick one.
    """
    if not isinstance(branch, LCOBranch):
        raise AerojaxInputError(
            f"branch = {type(branch).__name__} is not allowed: it must be an LCOBranch "
            "(aerojax.lco_branch)")
    if branch.parameter != "speed":
        raise AerojaxInputError(
            f"branch is continued in {branch.parameter!r}, which is not allowed: fold_speed "
            "needs a speed branch (aerojax.lco_branch(wing, modes))")
    names = () if names is None else _names(wing, names)
    x_a, tangent, ds, c = _bracket(branch, fold)
    model, layout = model_and_layout(wing, modes)
    if layout != c["modes"]:
        raise AerojaxInputError(
            f"modes = {modes!r} is not allowed: the branch was computed with {c['modes']}")
    keys = ("scale", "omega_ref", "value_ref", "modes", "aero", "harmonics", "max_steps",
            "closure_tol", "runaway_limit")
    args = {k: c[k] for k in keys}
    n = 2 * c["harmonics"] + 1
    derivative = jnp.asarray(fourier_derivative_matrix(n))
    phase = derivative @ jnp.asarray(x_a[:-2]).reshape(n, -1)
    point = jax.device_get(_fold(model.prepared(layout), jnp.asarray(x_a), jnp.asarray(tangent),
                                 ds, phase, **args))
    converged = bool(point["ok"]) and int(point["status"]) == OrbitStatus.CONVERGED
    x_star, t_star = jnp.asarray(point["x"]), jnp.asarray(point["tangent"])
    phase_star = derivative @ x_star[:-2].reshape(n, -1)
    if names:
        gradient = _anchored_speed_gradient(
            wing, _values(wing, names), x_star, t_star, phase_star, names=names,
            **{k: args[k] for k in ("scale", "omega_ref", "value_ref", "modes", "aero",
                                    "harmonics", "max_steps")})
    else:
        gradient = jnp.zeros(0)
    return FoldSensitivity(names=names, speed=jnp.asarray(point["speed"]),
                           gradient=jnp.where(converged, gradient, jnp.nan),
                           tip_amplitude=jnp.asarray(point["amplitude"]),
                           converged=jnp.asarray(converged))
