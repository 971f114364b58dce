"""The Theodorsen flutter search on 500 random wings with the count of unstable roots as
the reference (docs/theory.md §6.9): every aerojax answer is checked by the independent
numpy/scipy count of ``tests/reference.py`` (another normalisation and sampling than
aerojax's own certificate), so a ``found`` that is not the first crossing, or a
``not_found`` with an unstable root at u_max, fails. Slow: one vmapped compilation per
``pitch_rate_moment`` (a static field), then ~0.2 s of reference counts per wing."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from reference import _PK, build, constructor, reference_count, sample

import aerojax
from aerojax.linear.routh import search_range_start
from aerojax.model.structure import model_and_layout

MODES = (4, 2, 2)
WINGS = 500
DELTA = 1e-4


def _stack(wings):
    return jax.tree_util.tree_map(lambda *x: jnp.stack(x), *wings)


def _check(params, status, speed, u_max):
    """'' where the reference count confirms aerojax's answer, None where it cannot tell
    (uncertain), else why not."""
    model, layout = model_and_layout(build(params), MODES)
    pk = _PK(model, layout)
    low = float(search_range_start(model.reference_speed(), u_max))
    if status == 0:
        counts = [reference_count(pk, u) for u in (low, speed * (1 - DELTA),
                                                    speed * (1 + DELTA))]
        if not all(ok for _, ok in counts):
            return None  # the reference cannot tell: not a failure of aerojax
        (n_low, _), (n_below, _), (n_above, _) = counts
        if n_low or n_below:
            return f"found {speed:.10g} m/s, but the count is {n_low}, {n_below} below it"
        if n_above < 2:
            return f"found {speed:.10g} m/s, but the count is {n_above} just above it"
    elif status == 1:
        n, ok = reference_count(pk, u_max)
        if not ok:
            return None
        if n:
            return f"not_found, but the count at u_max = {u_max:.6g} m/s is {n}"
    return ""


@pytest.mark.slow  # ~3 min: 500 wings, two compilations, 1500 reference counts
@pytest.mark.parametrize("pitch_rate_moment", [False, True])
def test_theodorsen_answers_agree_with_the_count(pitch_rate_moment):
    rng = np.random.default_rng(2026 + pitch_rate_moment)
    batch = [sample(rng, "wing", pitch_rate_moment) for _ in range(WINGS // 2)]
    result = jax.vmap(lambda w: aerojax.flutter(w, MODES, aero="theodorsen"))(
        _stack([build(p) for p in batch]))
    status = np.asarray(result.status)
    speed, u_max = np.asarray(result.speed), np.asarray(result.u_max)
    problems, untold = [], 0
    for j, params in enumerate(batch):
        why = _check(params, int(status[j]), float(speed[j]), float(u_max[j]))
        untold += why is None
        if why:
            problems.append(f"{why}: {constructor(params)}")
    tally = {label: int(np.sum(status == code)) for code, label in enumerate(
        ("found", "not_found", "unstable_at_start", "not_converged", "invalid_input"))}
    print(f"pitch_rate_moment={pitch_rate_moment}: {tally}, reference uncertain on {untold}")
    assert not problems, "\n".join(problems)
    assert untold <= WINGS // 50  # the reference decides nearly every wing
    assert tally["found"] > WINGS // 4  # the campaign tests answers, not refusals
