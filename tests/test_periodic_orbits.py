"""Periodic orbits, LCO branches and their derivatives (docs/theory.md §12).

References: the time-marching ``lco()`` (a different method: diffrax integration until the
tip amplitudes settle), the linear eigenvalues (``exp(λT)`` near the Hopf point, and
``aerojax.flutter`` for the branch start), single-harmonic balance of the cubic/quintic
typical section (written here from the equivalent-stiffness formula), and central finite
differences for the derivatives.
"""

import equinox as eqx
import jax
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import aerojax
from aerojax import AerojaxInputError, OrbitStatus
from aerojax.model.structure import model_and_layout
from aerojax.nonlinear.response import first_order_rhs
from aerojax.studies import parameters
from aerojax.studies.lco_sensitivity import fold_speed, lco_sensitivity

MODES = (4, 2, 2)


@pytest.fixture(scope="module")
def case1_branch():
    """Case 1 from the Hopf point through both folds (H = 12 resolves it to 1.07 U_F on
    the unstable return)."""
    return aerojax.lco_branch(aerojax.paper_wing_parameters(1), MODES, max_points=80)


def _marching(case, ratios):
    wing = aerojax.paper_wing(case)
    u_f = float(aerojax.flutter(wing, MODES).speed)
    speeds = np.asarray(ratios) * u_f
    res = jax.vmap(lambda u: aerojax.lco(wing, u, MODES, lco_rtol=1e-6))(speeds)
    return wing, speeds, res


@pytest.mark.parametrize("case, ratios", [
    (1, (1.04, 1.08, 1.14)),
    pytest.param(2, (1.02, 1.03, 1.045), marks=pytest.mark.slow),
])
@pytest.mark.slow  # moved out of the 5-minute default tier (~16 s there)
def test_orbit_equals_settled_march(case, ratios):
    """On stable cycles the collocation orbit is the settled time march: tip amplitudes to
    1e-4, frequency to 1e-5, and it is certified stable."""
    wing, speeds, res = _marching(case, ratios)
    for i, u in enumerate(speeds):
        march = jax.tree_util.tree_map(lambda a, i=i: a[i], res)
        assert int(march.status) == aerojax.LCOStatus.LCO
        orbit = aerojax.periodic_orbit(wing, u, MODES, guess=march)
        assert int(orbit.status) == OrbitStatus.CONVERGED, OrbitStatus.label_of(orbit.status)
        rel = np.abs(np.asarray(orbit.tip_amplitude) / np.asarray(march.tip_amplitude) - 1)
        assert np.all(rel[:2] < 1e-4), rel
        assert rel[2] < 1e-3, rel  # the lag (≈ 1e-5 m) settles slowest in the march
        assert abs(float(orbit.frequency_hz) / float(march.frequency) - 1) < 1e-5
        assert bool(orbit.stable)
        np.testing.assert_allclose(orbit.tip_mean[2], march.tip_mean[2], rtol=1e-3)


@pytest.mark.slow  # moved out of the 5-minute default tier (~27 s there)
def test_branch_starts_at_flutter_point(case1_branch):
    """The first orbit (amplitude ε₀) sits at the flutter speed and frequency to 1e-8."""
    b = case1_branch
    flutter = aerojax.flutter(aerojax.paper_wing_parameters(1), MODES)
    assert b.events[0] == "hopf"
    assert abs(b.speed[0] / float(flutter.speed) - 1) < 1e-8
    assert abs(b.frequency_hz[0] / float(flutter.frequency_hz) - 1) < 1e-8
    assert b.tip_amplitude[0, 1] < 1e-4


@pytest.mark.slow  # moved out of the 5-minute default tier (~68 s there)
def test_case1_hopf_is_subcritical_with_a_fold(case1_branch):
    """Case 1: the orbits are born just below U_F, unstable, and turn back at a fold
    (0.998 U_F) into the stable branch the time march settles on."""
    b = case1_branch
    assert b.criticality == "subcritical"
    assert b.folds.size >= 1
    i = int(b.folds[0])
    assert 0.99 < b.speed_ratio[i] < 1.0
    assert np.all(b.speed[1:i + 1] <= b.speed[0])  # born below U_F
    assert not b.stable[1] and b.stable[i + 1]
    # the fold is a turning point: the neighbours lie on the same side in speed
    assert b.speed[i - 1] > b.speed[i] < b.speed[i + 1]


# The small-disturbance runaway thresholds that time marching brackets by bisection
# (tests/test_lco.py::test_runaway_threshold checks both ends; docs/theory.md §9.4).
MARCHING_RUNAWAY = {1: (1.16327, 1.16347), 2: (1.05112, 1.05122)}


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_upper_folds_are_where_marching_runs_away(case1_branch):
    """Bounded LCOs end at a fold: its speed falls inside the bisected marching runaway
    bracket — case 1 (subcritical Hopf, two folds) and case 2 (supercritical, one)."""
    b1 = case1_branch
    assert b1.folds.size == 2
    lo, hi = MARCHING_RUNAWAY[1]
    assert lo < b1.speed_ratio[b1.folds[1]] < hi
    b2 = aerojax.lco_branch(aerojax.paper_wing(2), MODES, max_points=40)
    assert b2.criticality == "supercritical" and np.all(b2.stable[1:int(b2.folds[0])])
    lo, hi = MARCHING_RUNAWAY[2]
    assert b2.folds.size == 1 and lo < b2.speed_ratio[b2.folds[0]] < hi
    assert not b2.stable[b2.folds[0] + 1]


@pytest.mark.slow  # moved out of the 5-minute default tier (shares the module's long fixture)
def test_stable_lco_below_flutter_is_confirmed_by_marching(case1_branch):
    """The subcritical loop is real: between the lower fold (0.9983 U_F) and U_F a time
    march started on the branch's stable orbit stays on it."""
    b = case1_branch
    i = int(b.folds[0]) + 1
    assert b.speed_ratio[i] < 1.0 and b.stable[i]
    orbit = b.orbits[i]
    march = aerojax.lco(aerojax.paper_wing_parameters(1), float(orbit.speed), MODES,
                        y0=orbit.states[0], lco_rtol=1e-6)
    assert int(march.status) == aerojax.LCOStatus.LCO
    np.testing.assert_allclose(march.tip_amplitude[:2], orbit.tip_amplitude[:2], rtol=1e-4)


@pytest.mark.slow  # moved out of the 5-minute default tier (shares the module's long fixture)
def test_phase_multiplier_is_one_and_small_orbit_multipliers_are_linear(case1_branch):
    """One multiplier is 1 (the phase) to 1e-8; near the Hopf point the others are
    exp(λT) of the linear eigenvalues at that speed."""
    checked = 0
    for orbit, event in zip(case1_branch.orbits, case1_branch.events):
        # at the Hopf point and at folds a second multiplier meets the phase's at 1 (a
        # double root, split by √(rounding)): the phase's alone elsewhere. On unstable
        # orbits the integration spreads the orbit's own error (there ≈ 1e-6 at H = 12).
        if bool(orbit.stable) and event is None:
            assert np.min(np.abs(np.asarray(orbit.multipliers) - 1.0)) < 1e-8
            checked += 1
    assert checked >= 4
    orbit = case1_branch.orbits[0]  # amplitude ε₀ = 1e-5 of the unit orbit
    model, layout = model_and_layout(aerojax.paper_wing_parameters(1), MODES)
    rhs = first_order_rhs(model, float(orbit.speed), layout)
    lam = np.linalg.eigvals(np.asarray(jax.jacfwd(lambda y: rhs(0.0, y))(
        np.zeros(2 * layout.total))))
    expected = np.exp(lam * float(orbit.period))
    mu = np.asarray(orbit.multipliers)
    for e in expected:
        assert np.min(np.abs(mu - e)) < 1e-5 * max(1.0, abs(e)), (e, mu)


@pytest.mark.slow  # moved out of the 5-minute default tier (~33 s there)
def test_no_orbit_below_the_fold_is_not_reported_converged(case1_branch):
    """At 0.95 U_F (below both folds) the only attractor is the equilibrium: from an
    orbit guess the solver must not report a converged orbit."""
    b = case1_branch
    orbit = aerojax.periodic_orbit(aerojax.paper_wing_parameters(1), 0.95 * b.hopf_speed,
                                   MODES, guess=b.orbits[-1])
    assert int(orbit.status) != OrbitStatus.CONVERGED


@pytest.mark.slow  # moved out of the 5-minute default tier (~32 s there)
def test_fold_speed_derivatives_match_finite_differences(case1_branch):
    wing = aerojax.paper_wing_parameters(1)
    names = ("mu", "x_alpha")
    fold = fold_speed(wing, case1_branch, names)
    assert bool(fold.converged)
    assert abs(float(fold.speed) - case1_branch.fold_speeds[0]) < 1e-9 * float(fold.speed)
    for name in names:
        v = float(parameters.get(wing, name))
        h = 1e-5 * abs(v)
        up, down = (float(fold_speed(parameters.with_values(wing, {name: v + s}),
                                     case1_branch).speed) for s in (h, -h))
        fd = (up - down) / (2 * h)
        assert abs(fd - fold.as_dict()[name]) < 1e-6 * abs(fd) + 1e-9, (name, fd, fold)


@pytest.mark.slow  # moved out of the 5-minute default tier (~11 s there)
def test_lco_amplitude_derivatives_match_finite_differences(case1_branch):
    wing = aerojax.paper_wing_parameters(1)
    guess = case1_branch.orbits[-1]  # a stable orbit just above the fold
    speed = float(guess.speed) * 1.002
    names = ("mu", "x_alpha")
    sens = lco_sensitivity(wing, speed, names, guess=guess)
    for name in names:
        v = float(parameters.get(wing, name))
        h = 1e-5 * abs(v)
        up, down = (np.asarray(aerojax.periodic_orbit(
            parameters.with_values(wing, {name: v + s}), speed, MODES, guess=guess
        ).tip_amplitude) for s in (h, -h))
        fd = (up - down) / (2 * h)
        np.testing.assert_allclose(sens.as_dict()[name], fd, rtol=1e-6, atol=1e-12)


def _harmonic_balance_speed(section, amplitude):
    """Single-harmonic balance: α = A cos ωt makes K_α(α + β₃α³ + β₅α⁵) act as the
    linear stiffness K_α(1 + ¾β₃A² + ⅝β₅A⁴) (the first Fourier coefficient)."""
    factor = (1 + 0.75 * section.cubic_pitch * amplitude**2
              + 0.625 * section.quintic_pitch * amplitude**4)
    linear = eqx.tree_at(lambda s: s.k_pitch, section, section.k_pitch * factor)
    return float(aerojax.flutter(linear, aero="wagner").speed)


def _check_against_harmonic_balance(section, branch, max_deg=6.0):
    checked = 0
    for i in range(1, len(branch.speed)):
        a = float(branch.tip_amplitude[i, 1])
        if np.degrees(a) > max_deg or int(branch.status[i]) != OrbitStatus.CONVERGED:
            continue
        rel = abs(branch.speed[i] / _harmonic_balance_speed(section, a) - 1)
        # higher harmonics shift U by O(A⁴): 1e-4 of U up to 6°
        assert rel < 1e-4, (np.degrees(a), rel)
        checked += 1
    assert checked >= 2


@pytest.mark.slow
def test_hardening_cubic_section_is_supercritical():
    section = aerojax.lee_price_wong_section(cubic_pitch=3.0)
    b = aerojax.lco_branch(section, aero="wagner", max_points=10, step=0.02)
    assert b.criticality == "supercritical"
    assert b.folds.size == 0
    assert np.all(b.speed[1:] > b.hopf_speed) and np.all(b.stable[1:])
    _check_against_harmonic_balance(section, b)


@pytest.mark.slow  # moved out of the 5-minute default tier (~40 s there)
def test_softening_cubic_hardening_quintic_section_is_subcritical_with_a_fold():
    section = aerojax.lee_price_wong_section(cubic_pitch=-3.0, quintic_pitch=20.0)
    b = aerojax.lco_branch(section, aero="wagner", max_points=40, step=0.02)
    assert b.criticality == "subcritical"
    assert not b.stable[1]
    assert b.folds.size >= 1
    i = int(b.folds[0])
    # single-harmonic balance puts the fold where U_HB(A) is smallest
    grid = np.radians(np.linspace(10.0, 22.0, 25))
    u_hb = np.array([_harmonic_balance_speed(section, a) for a in grid])
    assert abs(b.speed[i] / u_hb.min() - 1) < 2e-3
    assert bool(b.stable[i + 1])  # the outer branch past the fold is stable
    _check_against_harmonic_balance(section, b)


@pytest.mark.slow
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(beta=st.floats(0.5, 20.0))
def test_property_hardening_branch_matches_harmonic_balance(beta):
    """For any hardening cubic the small-amplitude branch is single-harmonic balance's."""
    section = aerojax.lee_price_wong_section(cubic_pitch=beta)
    b = aerojax.lco_branch(section, aero="wagner", max_points=8, step=0.01)
    assert b.criticality == "supercritical"
    _check_against_harmonic_balance(section, b, max_deg=4.0)


def test_bad_input_is_refused():
    wing = aerojax.paper_wing(1)
    guess = (np.zeros((10, 16)), 0.01)  # well formed: (orbit samples, period)
    with pytest.raises(AerojaxInputError, match="speed"):
        aerojax.periodic_orbit(wing, 0.0, MODES, guess=guess)
    with pytest.raises(AerojaxInputError, match=r"must be \(p, 16\)"):
        aerojax.periodic_orbit(wing, 110.0, MODES, guess=(np.zeros((10, 7)), 0.01))
    with pytest.raises(AerojaxInputError, match="guess"):
        aerojax.periodic_orbit(wing, 110.0, MODES, guess=np.zeros((10, 16)))
    with pytest.raises(AerojaxInputError, match="harmonics"):
        aerojax.periodic_orbit(wing, 110.0, MODES, guess=guess, harmonics=1)
    with pytest.raises(AerojaxInputError, match="aero"):
        aerojax.periodic_orbit(wing, 110.0, MODES, guess=guess, aero="theodorsen")
    with pytest.raises(AerojaxInputError, match="nope"):
        lco_sensitivity(aerojax.paper_wing_parameters(1), 110.0, ("nope",), guess=guess)
    with pytest.raises(AerojaxInputError, match="speed_range"):
        aerojax.lco_branch(wing, MODES, speed_range=(200.0, 300.0))


@pytest.mark.slow  # needs the module's long fixture
def test_a_fold_the_branch_does_not_have_is_refused(case1_branch):
    with pytest.raises(AerojaxInputError, match="fold"):
        fold_speed(aerojax.paper_wing_parameters(1), case1_branch, fold=5)


@pytest.mark.slow
def test_tune_lco_raises_the_fold_speed():
    """Gradient steps on x_α raise the speed where bounded LCOs end (case 1)."""
    from aerojax.studies.lco_tuning import tune_lco

    res = tune_lco(aerojax.paper_wing_parameters(1), ("x_alpha",), {"x_alpha": (-0.2, 0.3)},
                   MODES, steps=2, learning_rate=0.2, verbose=False)
    assert res["status"] == "converged"
    assert res["history_value"][-1] > res["history_value"][0] + 1.0


@pytest.mark.slow
def test_tune_lco_lowers_the_lco_amplitude_at_a_speed():
    """Gradient steps on x_α lower the tip twist LCO amplitude at 1.08 U_F (case 1)."""
    from aerojax.studies.lco_tuning import tune_lco

    wing = aerojax.paper_wing_parameters(1)
    speed = 1.08 * float(aerojax.flutter(wing, MODES).speed)
    res = tune_lco(wing, ("x_alpha",), {"x_alpha": (0.1, 0.3)}, MODES,
                   objective="lco_amplitude", speed=speed, steps=2, learning_rate=0.1,
                   verbose=False)
    assert res["status"] == "converged"
    assert res["history_value"][-1] < 0.99 * res["history_value"][0]


@pytest.mark.parametrize("argv, option", [
    (["--objective", "lco-amplitude"], "--objective"),
    (["--lco-speed", "110"], "--lco-speed"),
    (["--objective", "fold", "--target-flutter-speed", "120"], "--target-flutter-speed"),
])
def test_tune_lco_objective_cli_errors(argv, option, capsys, monkeypatch):
    from aerojax.cli import main

    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    assert main(["tune", "--case", "1", "--vary", "x_alpha", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"aerojax: error: {option} = "), err


@pytest.mark.slow
def test_wagner_wing_branch_starts_at_wagner_flutter_point():
    """Wings with Wagner's lag states: the orbit equations (2n + 2·6 states) start at the
    Wagner flutter point of the linear search; case 1's Hopf is then subcritical with an
    unstable branch (and time marching runs away just above U_F)."""
    wing = aerojax.paper_wing(1)
    flutter = aerojax.flutter(wing, MODES, aero="wagner")
    b = aerojax.lco_branch(wing, MODES, aero="wagner", max_points=4)
    assert b.orbits[0].states.shape[1] == 2 * 8 + 2 * 6
    assert abs(b.speed[0] / float(flutter.speed) - 1) < 1e-8
    assert abs(b.frequency_hz[0] / float(flutter.frequency_hz) - 1) < 1e-8
    assert b.criticality == "subcritical" and not np.any(b.stable[1:])
    orbit = aerojax.periodic_orbit(wing, float(b.speed[-1]) * 0.9999, MODES, aero="wagner",
                                   guess=b.orbits[-1])
    assert int(orbit.status) == OrbitStatus.CONVERGED and not bool(orbit.stable)


@pytest.mark.slow  # moved out of the 5-minute default tier (~33 s there)
def test_branch_in_a_wing_parameter(case1_branch):
    """Continuation in x_α at a fixed speed from a stable orbit: every point solves the
    orbit equations of the wing with that x_α, and the amplitude's slope along the branch
    is lco_sensitivity's derivative."""
    wing = aerojax.paper_wing_parameters(1)
    speed = 1.08 * case1_branch.hopf_speed
    start = aerojax.periodic_orbit(wing, speed, MODES, guess=case1_branch.guess_at(speed))
    b = aerojax.lco_branch(wing, MODES, parameter="x_alpha", start=start, max_points=3,
                           step=0.005, direction=-1)
    assert b.parameter == "x_alpha" and b.values[0] == pytest.approx(0.22, abs=1e-12)
    assert np.all(np.diff(b.values) < 0)  # direction −1
    assert np.allclose(b.speed, speed)
    assert "x_alpha" in b.rows()[1]
    for k in (1, 2):
        design = parameters.with_values(wing, {"x_alpha": float(b.values[k])})
        again = aerojax.periodic_orbit(design, speed, MODES, guess=b.orbits[k])
        assert int(again.status) == OrbitStatus.CONVERGED
        np.testing.assert_allclose(again.tip_amplitude, b.tip_amplitude[k], rtol=1e-8)
    slope = (b.tip_amplitude[1, 1] - b.tip_amplitude[0, 1]) / (b.values[1] - b.values[0])
    exact = float(lco_sensitivity(wing, speed, ("x_alpha",), guess=start
                                  ).amplitude_gradient[1, 0])
    assert abs(slope / exact - 1) < 0.05, (slope, exact)
    with pytest.raises(AerojaxInputError, match="speed branch"):
        fold_speed(wing, b)
    with pytest.raises(AerojaxInputError, match="start"):
        aerojax.lco_branch(wing, MODES, parameter="x_alpha")
    with pytest.raises(AerojaxInputError, match="parameter"):
        aerojax.lco_branch(wing, MODES, parameter="nope", start=start)


def test_event_classification_of_multiplier_crossings():
    """Fold (dp/ds changes sign, or a real multiplier through +1), period doubling
    (through −1), Neimark–Sacker (a complex pair through the unit circle)."""
    from aerojax.studies.lco_branch import _classify

    def point(slope, *mu):
        return dict(tangent=np.array([0.3, slope]),
                    multipliers=np.array([1.0 + 0j, *mu], dtype=complex))

    stable = point(1.0, 0.5, 0.3 + 0.2j, 0.3 - 0.2j)
    assert _classify(stable, point(1.0, 0.6, 0.3 + 0.2j, 0.3 - 0.2j)) is None
    assert _classify(stable, point(-1.0, 0.6, 0.3 + 0.2j, 0.3 - 0.2j)) == "fold"
    assert _classify(stable, point(1.0, 1.02, 0.3 + 0.2j, 0.3 - 0.2j)) == "fold"
    assert _classify(stable, point(1.0, -1.03, 0.3 + 0.2j, 0.3 - 0.2j)) == "period_doubling"
    assert _classify(stable, point(1.0, 0.5, 0.7 + 0.72j, 0.7 - 0.72j)) == "neimark_sacker"
