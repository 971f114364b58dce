"""Gradient tuning of limit cycles with optax (docs/theory.md §12.4).

:func:`tune_lco` changes chosen parameters of a wing within bounds to

* ``objective="fold"``: raise the fold speed where the bounded LCOs end (the upper end of
  the stable branch: above it the response runs away), or
* ``objective="lco_amplitude"``: lower the tip twist amplitude of the LCO at ``speed``,

with the exact derivatives of :func:`aerojax.fold_speed` / :func:`aerojax.lco_sensitivity`.
Bounds are kept by ``p = lo + (hi − lo)·sigmoid(z)`` as in :func:`aerojax.tune`. Each step
re-solves from the last design's orbit; when the fold can no longer be re-located from the
branch (the design moved far), the branch is recomputed for the current design.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import jax
import jax.numpy as jnp
import numpy as np
import optax

from aerojax.core.errors import AerojaxInputError, check_scalar, check_static_number
from aerojax.studies import parameters
from aerojax.studies.lco_branch import LCOBranch, lco_branch
from aerojax.studies.lco_sensitivity import fold_speed, lco_sensitivity
from aerojax.studies.tuning import _check_design_space

OBJECTIVES = ("fold", "lco_amplitude")


def bounded_lco_fold(branch: LCOBranch) -> int:
    """The number (in ``branch.folds``) of the fold where the stable branch ends: its
    point before is stable and its point after is not."""
    for k, i in enumerate(branch.folds):
        if 0 < i < len(branch.speed) - 1 and branch.stable[i - 1] and not branch.stable[i + 1]:
            return k
    raise AerojaxInputError(
        "the branch has no fold where a stable branch ends (its folds: "
        f"{list(np.round(branch.fold_speeds, 4))} m/s; it stopped because {branch.stop})")


def tune_lco(base, vary: Sequence[str], bounds: Mapping[str, tuple[float, float]],
             modes=(4, 2, 2), *, objective: str = "fold", speed=None, steps: int = 20,
             learning_rate: float = 0.05, verbose: bool = True) -> dict:
    """Tune ``vary`` of ``base`` for its limit cycles (see the module docstring).

    Returns a dict: ``names``, ``values`` (final), ``value`` (fold speed [m/s] or tip twist
    amplitude [rad] of the final design), ``history_values``, ``history_value``,
    ``objective``, ``wing`` (final design), ``status`` ("converged" when every step was
    certified, else why it stopped).
    """
    if objective not in OBJECTIVES:
        raise AerojaxInputError(
            f"objective = {objective!r} is not allowed: it must be one of {OBJECTIVES}")
    names, lo, hi = _check_design_space(base, vary, bounds)
    check_static_number("steps", steps, integer=True, minimum=0)
    check_scalar("learning_rate", learning_rate, positive=True, scalar=True)
    if objective == "lco_amplitude":
        if speed is None:
            raise AerojaxInputError("speed must be given for objective = 'lco_amplitude' "
                                    "(the speed [m/s] whose LCO amplitude is lowered)")
        check_scalar("speed", speed, positive=True, scalar=True)

    def design(z):
        p = lo + (hi - lo) * jax.nn.sigmoid(z)
        return parameters.with_values(base, {n: p[i] for i, n in enumerate(names)}), p

    x0 = (jnp.array([float(parameters.get(base, n)) for n in names]) - lo) / (hi - lo)
    z = jnp.log(x0 / (1 - x0))
    opt = optax.adam(learning_rate)
    state = opt.init(z)
    branch = lco_branch(base, modes)
    fold = bounded_lco_fold(branch) if objective == "fold" else None
    guess = None
    if objective == "lco_amplitude":
        stable = [o for o in branch.orbits if bool(o.stable)]
        if not stable:
            raise AerojaxInputError("the branch has no stable LCO to start from")
        guess = min(stable, key=lambda o: abs(float(o.speed) - float(speed)))
    history_values, history_value, status = [], [], "converged"
    for k in range(steps + 1):
        wing, p = design(z)
        if objective == "fold":
            res = fold_speed(wing, branch, names, fold=fold, modes=modes)
            if not bool(res.converged):  # the fold moved off the branch's bracket
                branch = lco_branch(wing, modes)
                fold = bounded_lco_fold(branch)
                res = fold_speed(wing, branch, names, fold=fold, modes=modes)
            ok, value, grad_p = bool(res.converged), float(res.speed), -np.asarray(
                res.gradient)
        else:
            try:
                res = lco_sensitivity(wing, speed, names, modes, guess=guess)
            except AerojaxInputError:  # no converged orbit for this design
                ok = False
            else:
                ok, guess = True, res.orbit
                value, grad_p = float(res.tip_amplitude[1]), np.asarray(
                    res.amplitude_gradient[1])
        if not ok:
            status = f"step {k}: the LCO could not be certified; stopped at the last design"
            break
        history_values.append(np.asarray(p)), history_value.append(value)
        final = wing
        if verbose:
            vals = ", ".join(f"{n}={v:.5g}" for n, v in zip(names, np.asarray(p)))
            what = "U_fold" if objective == "fold" else "tip twist amplitude"
            unit = "m/s" if objective == "fold" else "rad"
            print(f"step {k:3d}  {what} = {value:.6g} {unit}  {vals}", flush=True)
        if k == steps:
            break
        sig = jax.nn.sigmoid(z)
        scale = value if value > 0 else 1.0
        grad_z = jnp.asarray(grad_p) / scale * (hi - lo) * sig * (1 - sig)
        updates, state = opt.update(grad_z, state, z)
        z = optax.apply_updates(z, updates)
    if not history_values:
        raise AerojaxInputError(f"the starting design has no certified LCO: {status}")
    return dict(names=names, values=dict(zip(names, map(float, history_values[-1]))),
                value=history_value[-1], history_values=np.array(history_values),
                history_value=np.array(history_value), objective=objective, wing=final,
                status=status)
