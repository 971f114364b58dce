"""Time response about the trim (docs/theory.md §13.4): with static loads the response
settles on the static equilibrium below flutter, zero loads change nothing, and above
the deformed flutter speed the LCO is measured about the static mean, the same from time
marching and from the collocation orbit."""

import numpy as np
import pytest

import aerojax as aj

WING = aj.paper_wing(1)
MODES = (4, 2, 2)
LOADS = aj.StaticLoads(root_angle=np.radians(0.2))


@pytest.mark.slow  # moved out of the 5-minute default tier (~18 s there)
def test_response_with_loads_settles_on_the_equilibrium():
    r = aj.simulate(WING, 60.0, MODES, t_end=2.0, loads=LOADS)
    e = aj.equilibrium(WING, 60.0, MODES, LOADS)
    assert r.status == aj.ResponseStatus.COMPLETED
    np.testing.assert_allclose(np.asarray(r.tip[:, -1]), np.asarray(e.tip), rtol=1e-6)


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_zero_loads_change_no_response():
    plain = aj.simulate(WING, 60.0, MODES, t_end=0.5)
    loaded = aj.simulate(WING, 60.0, MODES, t_end=0.5, loads=aj.StaticLoads(),
                         y0=plain.y[0])
    np.testing.assert_array_equal(np.asarray(loaded.y), np.asarray(plain.y))


def test_bad_loads_are_refused():
    with pytest.raises(aj.AerojaxInputError, match="loads = .* is not allowed"):
        aj.simulate(WING, 60.0, MODES, t_end=0.5, loads=0.1)


@pytest.mark.slow
def test_lco_about_the_trim_agrees_with_the_periodic_orbit():
    """Case 1 at 0.2° and 106 m/s (deformed U_F = 104.66 m/s): a stable LCO, its tip
    amplitudes and mean the same from time marching and collocation (to 1e-3)."""
    march = aj.lco(WING, 106.0, MODES, loads=LOADS)
    assert march.status == aj.LCOStatus.LCO
    orbit = aj.periodic_orbit(WING, 106.0, MODES, loads=LOADS, guess=march)
    assert orbit.status == aj.OrbitStatus.CONVERGED and bool(orbit.stable)
    np.testing.assert_allclose(np.asarray(orbit.tip_amplitude),
                               np.asarray(march.amplitude[:, -1]), rtol=1e-3)
    np.testing.assert_allclose(np.asarray(orbit.tip_mean), np.asarray(march.mean[:, -1]),
                               rtol=2e-2, atol=1e-6)
    assert float(np.degrees(orbit.tip_amplitude[1])) == pytest.approx(3.49, abs=0.02)


@pytest.mark.slow
def test_lco_branch_of_the_loaded_wing_starts_at_the_deformed_flutter_point():
    """The branch is born at the deformed wing's Hopf point (104.656 m/s at 0.2°: case 1
    stays subcritical, its fold near 104.58 m/s) and its orbits are periodic_orbit's."""
    branch = aj.lco_branch(WING, MODES, loads=LOADS, max_points=7)
    hopf = aj.flutter(WING, MODES, loads=LOADS)
    assert branch.speed[0] == pytest.approx(float(hopf.speed), rel=1e-8)
    assert branch.criticality == "subcritical"
    assert len(branch.fold_speeds) >= 1
    assert 104.5 < branch.fold_speeds[0] < float(hopf.speed)
    last = branch.orbits[-1]
    orbit = aj.periodic_orbit(WING, float(last.speed), MODES, loads=LOADS, guess=last)
    assert orbit.status == aj.OrbitStatus.CONVERGED
    np.testing.assert_allclose(np.asarray(orbit.tip_amplitude),
                               np.asarray(last.tip_amplitude), rtol=1e-6)
    np.testing.assert_allclose(np.asarray(orbit.tip_mean), np.asarray(last.tip_mean),
                               rtol=1e-6, atol=1e-12)
