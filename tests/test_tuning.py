"""Gradient-based tuning (optax) against the target and a brute-force grid search."""

import numpy as np
import pytest

import aerojax as aj
from aerojax import Status
from aerojax.studies.sweep import sweep
from aerojax.studies.tuning import tune

MODES = (4, 2, 2)


@pytest.fixture(scope="module")
def base():
    return aj.paper_wing_parameters(1).replace(name="sweep")


@pytest.mark.slow  # moved out of the 5-minute default tier (~21 s there)
def test_reaches_target_flutter_speed(base):
    # 112 m/s: inside the smooth part of the (x_α, a_h) map around case 1; near 120 m/s a
    # hump mode makes U_F jump by ~15 m/s over Δx_α ≈ 0.003 (a different critical branch)
    res = tune(base, ("x_alpha", "a_h"), {"x_alpha": (0.0, 0.3), "a_h": (-0.45, 0.0)},
               MODES, target_speed=112.0, steps=100, learning_rate=0.1, tol=1e-4,
               verbose=False)
    assert int(res.status) == Status.FOUND
    assert abs(float(res.speed) / 112.0 - 1) <= 1e-4
    # the returned design really has that flutter speed
    again = aj.flutter(res.wing, MODES)
    assert float(again.speed) == pytest.approx(float(res.speed), rel=1e-10)
    assert res.history_values.shape[1] == 2 and len(res.history_speed) >= 2


@pytest.mark.slow  # moved out of the 5-minute default tier (~32 s there)
def test_penalized_maximum_agrees_with_grid_search(base):
    """Maximize U_F(x_α) − c (0.22 − x_α)² (a mass-balance cost for moving the CG
    forward) over x_α ∈ [0.02, 0.3]; compare with the best point of a dense sweep."""
    c = 1500.0

    def cost(p):
        return c * (0.22 - p["x_alpha"]) ** 2

    res = tune(base, ("x_alpha",), {"x_alpha": (0.02, 0.3)}, MODES, penalty=cost,
               steps=60, learning_rate=0.3, verbose=False)
    xs = np.linspace(0.02, 0.3, 57)
    grid = sweep(base, {"x_alpha": xs}, MODES)
    objective = np.asarray(grid.speed) - c * (0.22 - xs) ** 2
    best = xs[np.argmax(objective)]
    x_opt = float(res.values[0])
    assert abs(x_opt - best) <= 0.005 + 1e-9  # one grid spacing
    u_opt = float(res.speed) - c * (0.22 - x_opt) ** 2
    assert u_opt >= objective.max() * (1 - 1e-4)


def test_bad_tuning_input(base):
    with pytest.raises(aj.AerojaxInputError, match="bounds"):
        tune(base, ("x_alpha",), {}, MODES, verbose=False)
    with pytest.raises(aj.AerojaxInputError, match="inside its bounds"):
        tune(base, ("x_alpha",), {"x_alpha": (0.3, 0.4)}, MODES, verbose=False)
    with pytest.raises(aj.AerojaxInputError, match="vary"):
        tune(base, ("bogus",), {"bogus": (0, 1)}, MODES, verbose=False)
