"""Gradient-based tuning of the flutter speed with optax (docs/theory.md §10).

:func:`tune` maximizes the flutter speed — or drives it to a target — over chosen fields
of a wing within bounds, optionally minus a penalty (e.g. a mass-balance budget: moving
the CG forward costs added mass). The gradient is the exact implicit-function-theorem
derivative of :func:`aerojax.flutter`. Bounds are enforced by the change of variables
``p = lo + (hi − lo)·sigmoid(z)``; the optimizer (Adam by default) works on ``z``.

Objective (minimized):

* target speed ``U*``: ``((U_F − U*)/U*)² + penalty(p)/U*``,
* otherwise: ``−U_F/U_ref + penalty(p)/U_ref`` with ``U_ref`` the starting U_F,

so that the penalty is in m/s either way.

Each field stays inside its bounds, but a combination can break a coupled rule of the
model (e.g. r_α² > x_α²): such a step is recorded with status ``INVALID_INPUT`` and the
optimization stops at the last valid design.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optax
from jaxtyping import Array, Float, Int

from aerojax.core.compile import jit
from aerojax.core.errors import (
    AerojaxInputError,
    Validated,
    check_scalar,
    check_static_number,
    real_array,
)
from aerojax.linear.flutter import Status, flutter
from aerojax.model.assembly import check_modes
from aerojax.model.wing import NondimensionalWing, Wing
from aerojax.studies import parameters


class TuningResult(eqx.Module):
    """Outcome of :func:`tune`.

    Attributes:
        names: the tuned fields (static).
        values: final value of each tuned field.
        speed: flutter speed of the final design [m/s].
        status: its flutter :class:`~aerojax.Status`, or ``INVALID_INPUT`` when the last
            step broke a coupled rule of the model (the optimization stopped there;
            ``values``, ``speed`` and ``wing`` are the last valid design's).
        history_values: ``(steps + 1, len(names))`` parameter path (start included).
        history_speed: flutter speed along the path [m/s] (nan at an invalid design).
        history_objective: objective along the path (nan at an invalid design).
        history_status: flutter :class:`~aerojax.Status` along the path.
        wing: the final wing.
    """

    names: tuple[str, ...] = eqx.field(static=True)
    values: Float[Array, " k"]
    speed: Float[Array, ""]
    status: Array
    history_values: Float[Array, "s k"]
    history_speed: Float[Array, " s"]
    history_objective: Float[Array, " s"]
    history_status: Int[Array, " s"]
    wing: NondimensionalWing | Wing

    def as_dict(self) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, self.values)}


def tune(base: NondimensionalWing | Wing, vary: Sequence[str],
         bounds: Mapping[str, tuple[float, float]], modes=(4, 2, 2), *,
         target_speed: float | None = None,
         penalty: Callable[[dict], Array] | None = None, steps: int = 60,
         optimizer: optax.GradientTransformation | None = None,
         learning_rate: float = 0.1, tol: float | None = None,
         verbose: bool = True) -> TuningResult:
    """Maximize U_F (or reach ``target_speed``) over the fields ``vary`` of ``base``.

    Args:
        base: starting wing; the other fields stay fixed.
        vary: parameters to tune (e.g. ``("x_alpha", "a_h")``; of a station table also
            entries, ``("gj[3]", "masses.chordwise[0]")``, :mod:`aerojax.studies.parameters`).
        bounds: ``{field: (lo, hi)}`` for every tuned field (the start must lie inside).
        modes: mode counts.
        target_speed: reach this flutter speed [m/s] instead of maximizing.
        penalty: ``{field: value} -> cost in m/s`` subtracted from the speed (e.g. a
            mass-balance budget); jax-traceable.
        steps: optimizer iterations.
        optimizer: an optax transformation (default Adam, ``learning_rate`` with cosine
            decay to 1 % over ``steps``); steps whose
            gradient is not finite (flutter not found) are skipped.
        tol: with a target, stop once ``|U_F − U*| ≤ tol·U*``.
        verbose: print one progress line every few steps.
    """
    modes = check_modes(modes)
    names, lo, hi = _check_design_space(base, vary, bounds)
    if target_speed is not None:
        check_scalar("target_speed", target_speed, positive=True, scalar=True)
    if penalty is not None and not callable(penalty):
        raise AerojaxInputError(f"penalty = {penalty!r} is not allowed: it must be None or "
                                "a function {field: value} -> cost [m/s]")
    check_static_number("steps", steps, integer=True, minimum=0)
    if optimizer is not None and not isinstance(optimizer, optax.GradientTransformation):
        raise AerojaxInputError(f"optimizer = {optimizer!r} is not allowed: it must be None "
                                "or an optax.GradientTransformation (e.g. optax.adam(0.1))")
    check_scalar("learning_rate", learning_rate, positive=True, scalar=True)
    if tol is not None:
        check_scalar("tol", tol, positive=True, scalar=True)
    if not isinstance(verbose, bool):
        raise AerojaxInputError(f"verbose = {verbose!r} is not allowed: it must be a bool")

    def to_params(z):
        return lo + (hi - lo) * jax.nn.sigmoid(z)

    def design(z):
        p = to_params(z)
        return parameters.with_values(base, {n: p[i] for i, n in enumerate(names)}), p

    u_ref = float(flutter(base, modes).speed)
    if not np.isfinite(u_ref):
        raise AerojaxInputError("base wing has no flutter below the search limit: nothing "
                                "to tune")
    scale = float(target_speed) if target_speed is not None else u_ref

    def objective(z):
        wing, p = design(z)
        res = flutter(wing, modes)
        cost = 0.0 if penalty is None else penalty({n: p[i] for i, n in enumerate(names)})
        if target_speed is None:
            obj = (-res.speed + cost) / scale
        else:
            obj = ((res.speed - target_speed) / scale) ** 2 + cost / scale
        invalid = jnp.any(wing.invalid_input())
        status = jnp.where(invalid, Status.INVALID_INPUT, res.status)
        return jnp.where(invalid, jnp.nan, obj), (jnp.where(invalid, jnp.nan, res.speed),
                                                  status)

    step_fn = jit(jax.value_and_grad(objective, has_aux=True))
    default = optax.adam(optax.cosine_decay_schedule(learning_rate, max(steps, 1), 0.01))
    opt = optax.apply_if_finite(optimizer or default, 20)
    x0 = (jnp.array([float(parameters.get(base, n)) for n in names]) - lo) / (hi - lo)
    z = jnp.log(x0 / (1 - x0))
    state = opt.init(z)
    hist_p, hist_u, hist_o, hist_s = [], [], [], []
    z_valid = z
    for k in range(steps + 1):
        (obj, (u, st)), g = step_fn(z)
        hist_p.append(np.asarray(to_params(z))), hist_u.append(float(u))
        hist_o.append(float(obj)), hist_s.append(int(st))
        invalid = int(st) == Status.INVALID_INPUT
        if verbose and (k % max(1, steps // 10) == 0 or k == steps or invalid):
            vals = ", ".join(f"{n}={v:.5g}" for n, v in zip(names, hist_p[-1]))
            note = "  invalid design: stopped" if invalid else ""
            print(f"step {k:4d}  U_F = {float(u):9.4f} m/s  objective = {float(obj):.6g}  "
                  f"{vals}{note}", flush=True)
        done = (target_speed is not None and tol is not None and int(st) == Status.FOUND
                and abs(float(u) - target_speed) <= tol * target_speed)
        if k == steps or done or invalid:
            break
        z_valid = z
        updates, state = opt.update(g, state, z)
        z = optax.apply_updates(z, updates)
    wing, p = design(z_valid if invalid else z)
    speed = hist_u[-2] if invalid else hist_u[-1]
    return TuningResult(
        names=names, values=p, speed=jnp.asarray(speed), status=st,
        history_values=jnp.asarray(np.array(hist_p)), history_speed=jnp.asarray(hist_u),
        history_objective=jnp.asarray(hist_o), history_status=jnp.asarray(hist_s),
        wing=wing)


def _check_design_space(base, vary, bounds):
    """Validated tuned field names and their bounds (arrays lo, hi)."""
    if not isinstance(base, Validated):
        raise AerojaxInputError(f"base = {base!r} is not allowed: it must be an aerojax.Wing "
                                "or aerojax.NondimensionalWing")
    if isinstance(vary, str) or not isinstance(vary, Sequence):
        raise AerojaxInputError(f"vary = {vary!r} is not allowed: it must be a sequence of "
                                "field names, e.g. ('x_alpha',)")
    names = tuple(vary)
    if not names:
        raise AerojaxInputError("vary = () is not allowed: name at least one field")
    if len(set(map(repr, names))) != len(names):
        raise AerojaxInputError(f"vary = {vary!r} is not allowed: a field is named twice")
    if not isinstance(bounds, Mapping):
        raise AerojaxInputError(f"bounds = {bounds!r} is not allowed: it must be a mapping "
                                "{field: (lo, hi)}")
    lo, hi = [], []
    for n in names:
        parameters.check_name(base, n, "vary")
        if n not in bounds:
            raise AerojaxInputError(f"bounds[{n!r}] is missing: give (lo, hi) for every "
                                    "tuned field")
        pair = real_array(f"bounds[{n!r}]", bounds[n])
        if pair.shape != (2,) or not np.all(np.isfinite(pair)) or not pair[0] < pair[1]:
            raise AerojaxInputError(f"bounds[{n!r}] = {bounds[n]!r} is not allowed: it must "
                                    "be two finite numbers (lo, hi) with lo < hi")
        a, b = map(float, pair)
        value = parameters.get(base, n)
        if np.ndim(value) != 0:
            raise AerojaxInputError(f"{n} has shape {np.shape(value)}, which is not "
                                    f"allowed: a tuned parameter must be a single number "
                                    f"(tune one entry, e.g. {n}[0])")
        x = float(value)
        if not a < x < b:
            raise AerojaxInputError(f"{n} = {x!r} is not allowed: the start must lie inside "
                                    f"its bounds ({a!r}, {b!r})")
        for end in (a, b):  # both ends must be valid wings
            try:
                parameters.with_values(base, {n: end})
            except AerojaxInputError as err:
                raise AerojaxInputError(f"bounds[{n!r}] = ({a!r}, {b!r}) is not allowed: "
                                        f"at the bound, {err}") from None
        lo.append(a), hi.append(b)
    return names, jnp.array(lo), jnp.array(hi)
