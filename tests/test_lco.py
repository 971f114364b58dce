"""Limit cycles (aerojax.lco) and the paper's qualitative LCO findings (docs/theory.md §9,
Figs. 9–32), with margins set by what this model gives (see the figures in each test)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax
from aerojax.nonlinear.lco import (
    LCOStatus,
    cycle_statistics,
    flap_envelope_minimum,
    half_peak_to_peak,
    lco,
    nodal_line,
)
from aerojax.nonlinear.response import tip_flap_state

MODES = aerojax.Modes(4, 2, 2)
# one batch size for every sweep: jit compiles the vmapped solver once per process
CASE1_RATIOS = (0.9, 1.01, 1.04, 1.08, 1.12, 1.18)
CASE2_RATIOS = (0.9, 1.01, 1.03, 1.05, 1.07, 1.1)


def _sweep(case, ratios):
    wing = aerojax.paper_wing(case)
    u_f = float(aerojax.flutter(wing, MODES).speed)
    speeds = jnp.asarray(ratios) * u_f
    return jax.vmap(lambda u: lco(wing, u, MODES))(speeds)


@pytest.fixture(scope="module")
def case1():
    return _sweep(1, CASE1_RATIOS)


@pytest.fixture(scope="module")
def case2():
    return _sweep(2, CASE2_RATIOS)


def _at(result, i):
    return jax.tree_util.tree_map(lambda x: x[i], result)


def test_statistics_of_a_known_signal():
    t = np.arange(0, 0.2, 1e-4)
    s = 0.3 + 2.0 * np.sin(2 * np.pi * 83.0 * t + 0.4) + 0.1 * np.sin(2 * np.pi * 166 * t)
    amp, mean, freq = cycle_statistics(jnp.asarray(t), jnp.asarray(s)[:, None],
                                       jnp.asarray(np.sin(2 * np.pi * 83.0 * t)))
    ref = 0.5 * (s.max() - s.min())  # sampled; the refined value is a little larger
    assert float(amp[0]) == pytest.approx(ref, rel=2e-4)
    assert float(mean[0]) == pytest.approx(0.3, abs=1e-3)
    assert float(freq[0]) == pytest.approx(83.0, rel=1e-4)
    fine = np.sin(np.linspace(0, 2 * np.pi, 101))
    assert float(half_peak_to_peak(jnp.asarray(np.sin(np.linspace(0.1, 7, 120))))) == \
        pytest.approx(1.0, rel=1e-5)
    assert float(half_peak_to_peak(jnp.asarray(fine))) == pytest.approx(1.0, rel=1e-6)


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
def test_decay_below_flutter(case1, case2):
    """Fig. 12: the response decays below U_F (0.9 U_F, both cases)."""
    assert int(case1.status[0]) == LCOStatus.DECAYED
    assert int(case2.status[0]) == LCOStatus.DECAYED


def test_bounded_lco_above_flutter_case1(case1):
    """Fig. 13–16: bounded LCO from 1.01 to 1.12 U_F. This model gives tip flap
    4.6–5.0 mm and tip twist 0.090→0.054 rad (5.2°→3.1°) at 81.5→75 Hz."""
    status = np.asarray(case1.status)
    assert np.all(status[1:5] == LCOStatus.LCO)
    amp = np.asarray(case1.tip_amplitude[1:5])
    assert np.all((amp[:, 0] > 3e-3) & (amp[:, 0] < 7e-3))
    assert np.all((amp[:, 1] > 0.04) & (amp[:, 1] < 0.12))
    f = np.asarray(case1.frequency[1:5])
    assert np.all((f > 70) & (f < 84)) and np.all(np.diff(f) < 0)


def test_case1_flap_nearly_constant_torsion_falls(case1):
    """docs/theory.md §9 / Figs. 14–15: tip flap amplitude nearly constant (here within ±6 %)
    while the torsion amplitude falls as U rises past U_F (here by ≥ 35 % from 1.01 to
    1.12 U_F)."""
    amp = np.asarray(case1.tip_amplitude[1:5])
    assert amp[:, 0].max() / amp[:, 0].min() < 1.12
    assert np.all(np.diff(amp[:, 1]) < 0)
    assert amp[-1, 1] / amp[0, 1] < 0.65


def test_case2_amplitude_rises_with_speed(case2):
    """docs/theory.md §9 / Figs. 17–19: case 2 LCO amplitude rises with U (flap 2.3→4.3 mm,
    twist 0.019→0.023 rad from 1.01 to 1.05 U_F)."""
    status = np.asarray(case2.status)
    assert np.all(status[1:4] == LCOStatus.LCO)
    amp = np.asarray(case2.tip_amplitude[1:4])
    assert np.all(np.diff(amp[:, 0]) > 0) and np.all(np.diff(amp[:, 1]) > 0)
    assert amp[-1, 0] / amp[0, 0] > 1.5


def test_runaway_beyond_the_bounded_range(case1, case2):
    """docs/theory.md §9: from the 1 mm disturbance, runaway beyond ~1.16 U_F (case 1) and
    ~1.06 U_F (case 2). Here case 1 is bounded at 1.12 and runs away at 1.18; case 2 is
    bounded at 1.05 and runs away at 1.07 and 1.1 (thresholds in the slow test)."""
    assert int(case1.status[-1]) == LCOStatus.RUNAWAY
    assert np.all(np.asarray(case2.status[-2:]) == LCOStatus.RUNAWAY)
    # stopped early, no overflow: amplitude reported as inf, the history finite before
    assert float(case1.t_end[-1]) < 3.0
    hist = np.asarray(case1.history_amplitude[-1])
    assert np.all(np.isfinite(hist[:, 0]))
    assert np.isinf(np.asarray(case1.amplitude[-1])).all()


def test_static_lag_offset(case1):
    """Figs. 16, 23: the lag oscillates about a static offset larger than its amplitude,
    largest at the tip, at twice the LCO frequency. (This model puts the tip offset
    forward, v < 0, ≈ −0.12 to −0.15 mm; it is small and aft on the inner 40 % of span.)"""
    for i in range(1, 5):
        r = _at(case1, i)
        lag_mean, lag_amp = float(r.tip_mean[2]), float(r.tip_amplitude[2])
        assert abs(lag_mean) > 2 * lag_amp
        assert abs(lag_mean) > 100 * abs(float(r.tip_mean[0]))  # flap oscillates about 0
        profile = np.abs(np.asarray(r.mean[2]))
        assert np.argmax(profile) == profile.size - 1  # largest at the tip
        assert float(r.frequency_hz[2, -1]) == pytest.approx(2 * float(r.frequency), rel=1e-3)


def test_flap_nodal_line_near_054m_at_1_01(case1):
    """Figs. 24–30: at 1.01 U_F the section at 0.54 m rotates about a fixed node (flap and
    twist in phase); the node reaches the section's edge near 1.06 U_F and lies off it
    beyond. Here: station 0.538 m, node 10 mm aft of the leading edge at 1.01 U_F; 3.3 mm
    at 1.04; 8.7 mm ahead of the leading edge at 1.08 U_F."""
    wing = aerojax.paper_wing(1)
    line = nodal_line(_at(case1, 1), wing)
    assert float(line.station) == pytest.approx(0.54, abs=0.02)
    assert float(np.max(np.asarray(line.coherence))) > 0.99
    assert 0.0 < float(line.chord_position) < float(wing.chord) / 2
    lines = nodal_line(case1, wing)
    chord_pos = np.asarray(lines.chord_position)
    assert chord_pos[2] > 0.0 > chord_pos[3]  # inside at 1.04 U_F, off the section at 1.08
    assert np.all(np.diff(chord_pos[1:5]) < 0)  # moves forward with U
    # the flap amplitude envelope itself dips (not to zero) a little inboard of the node
    x_min = float(flap_envelope_minimum(_at(case1, 1)))
    assert 0.45 < x_min < float(line.station)


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_mode_count_convergence(case1):
    """Figs. 9–11: 3-2-2 and 4-2-2 give nearly the same LCO (here 0.1 % at 1.04 U_F)."""
    wing = aerojax.paper_wing(1)
    modes = aerojax.Modes(3, 2, 2)
    u_f = float(aerojax.flutter(wing, modes).speed)
    r = lco(wing, 1.04 * u_f, modes)
    assert int(r.status) == LCOStatus.LCO
    np.testing.assert_allclose(np.asarray(r.tip_amplitude), np.asarray(case1.tip_amplitude[2]),
                               rtol=5e-3)


def test_vmapped_equals_single(case1):
    wing = aerojax.paper_wing(1)
    r = lco(wing, float(case1.speed[2]), MODES)
    np.testing.assert_allclose(np.asarray(r.amplitude), np.asarray(case1.amplitude[2]),
                               rtol=1e-8, atol=1e-14)
    assert int(r.status) == int(case1.status[2])


def test_not_converged_when_t_max_too_short():
    wing = aerojax.paper_wing(1)
    u_f = float(aerojax.flutter(wing, MODES).speed)
    r = lco(wing, 1.01 * u_f, MODES, t_max=0.3)
    assert int(r.status) == LCOStatus.NOT_CONVERGED
    assert float(r.t_end) == pytest.approx(0.3)


@pytest.mark.parametrize("kwargs,name", [
    (dict(t_max=0.0), "t_max"), (dict(segment=1e-3), "sample_dt"),
    (dict(lco_rtol=-1.0), "lco_rtol"), (dict(decay_ratio=2.0), "decay_ratio"),
    (dict(n_stations=1), "n_stations"), (dict(solver="rk4"), "solver"),
    (dict(y0=np.zeros(4)), "y0"),
])
def test_bad_input(kwargs, name):
    with pytest.raises(aerojax.AerojaxInputError, match=name):
        lco(aerojax.paper_wing(1), 100.0, MODES, **kwargs)


@pytest.mark.slow
@pytest.mark.parametrize("case,bounded,runaway", [(1, 1.163, 1.164), (2, 1.051, 1.052)])
def test_runaway_threshold(case, bounded, runaway):
    """The small-disturbance runaway threshold lies in (bounded, runaway) U_F; docs/theory.md §9
    quotes ~1.16 (case 1) and ~1.06 (case 2). Bisection with this model (4-2-2, 1 mm
    tip flap, rtol 1e-8) puts it in (1.16327, 1.16347) and (1.05112, 1.05122)."""
    wing = aerojax.paper_wing(case)
    u_f = float(aerojax.flutter(wing, MODES).speed)
    a = lco(wing, bounded * u_f, MODES, t_max=30.0)
    b = lco(wing, runaway * u_f, MODES, t_max=30.0)
    assert int(a.status) == LCOStatus.LCO
    assert int(b.status) == LCOStatus.RUNAWAY


@pytest.mark.slow
def test_large_disturbance_runs_away_where_small_one_settles():
    """Near the top of the bounded range the outcome depends on the disturbance: at
    1.15 U_F (case 1) 1 mm of tip flap settles, 10 cm (16 % of span) runs away."""
    wing = aerojax.paper_wing(1)
    u_f = float(aerojax.flutter(wing, MODES).speed)
    small = lco(wing, 1.15 * u_f, MODES)
    large = lco(wing, 1.15 * u_f, MODES, y0=tip_flap_state(MODES, 0.1))
    assert int(small.status) == LCOStatus.LCO
    assert int(large.status) == LCOStatus.RUNAWAY


@pytest.mark.slow
def test_lco_amplitude_needs_three_lag_modes():
    """Beyond the paper's Figs. 9–11: at 1.04 U_F (case 1) a third lag mode lowers the tip
    flap amplitude by ≈ 10 % (4.94 mm with 4-2-2, 4.42 mm with 4-2-3); from three lag
    modes on it is converged to ~0.5 % (6-4-4: 4.42 mm)."""
    wing = aerojax.paper_wing(1)
    amp = {}
    for modes in ((4, 2, 2), (4, 2, 3), (6, 4, 4)):
        u_f = float(aerojax.flutter(wing, modes).speed)
        r = lco(wing, 1.04 * u_f, modes)
        assert int(r.status) == LCOStatus.LCO
        amp[modes] = float(r.tip_amplitude[0])
    assert amp[(4, 2, 2)] / amp[(4, 2, 3)] > 1.05
    assert amp[(4, 2, 3)] == pytest.approx(amp[(6, 4, 4)], rel=5e-3)
