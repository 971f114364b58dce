"""Bad arguments to the public Python API: each raises AerojaxInputError whose message
names the parameter and the offending value (and says what is allowed)."""

import math

import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax import AerojaxInputError

ND = aj.paper_wing_parameters(1)
WING = aj.paper_wing(1)
SECTION = aj.lee_price_wong_section()
ND_FIELDS = dict(span=0.6299, chord=0.1018, a_h=-0.3, x_alpha=0.22, mu=48.0, r_alpha=0.558,
                 omega_flap=81.7, omega_lag=542.2, omega_torsion=659.7, rho=1.1)
TS_ARGS = dict(mu=100.0, a_h=-0.5, x_alpha=0.25, r_alpha=0.5, frequency_ratio=0.2)
TUNE = dict(vary=("x_alpha",), bounds={"x_alpha": (0.0, 0.3)}, verbose=False)
NAN, INF = math.nan, math.inf

# (id, call, parameter named in the message, the bad value as the message shows it)
CASES = [
    # constructors: types
    ("nd-mu-string", lambda: aj.NondimensionalWing(**{**ND_FIELDS, "mu": "abc"}), "mu", "'abc'"),
    ("nd-mu-none", lambda: aj.NondimensionalWing(**{**ND_FIELDS, "mu": None}), "mu", "None"),
    ("nd-rho-dict", lambda: aj.NondimensionalWing(**{**ND_FIELDS, "rho": {}}), "rho", "{}"),
    ("nd-mu-bool", lambda: aj.NondimensionalWing(**{**ND_FIELDS, "mu": True}), "mu", "True"),
    ("nd-span-numeric-string", lambda: ND.replace(span="0.6"), "span", "'0.6'"),
    ("nd-mu-complex", lambda: ND.replace(mu=1 + 2j), "mu", "(1+2j)"),
    ("nd-mu-bool-array", lambda: ND.replace(mu=np.array([True])), "mu", "array([ True])"),
    ("nd-mu-ragged", lambda: ND.replace(mu=[1.0, [2.0]]), "mu", "[1.0, [2.0]]"),
    ("pitch-rate-string", lambda: ND.replace(pitch_rate_moment="yes"), "pitch_rate_moment",
     "'yes'"),
    ("pitch-rate-int", lambda: WING.replace(pitch_rate_moment=1), "pitch_rate_moment", "1"),
    ("name-int", lambda: WING.replace(name=3), "name", "3"),
    ("wing-unknown-field", lambda: WING.replace(mu=3.0), "mu", "3.0"),
    ("section-unknown-field", lambda: SECTION.replace(span=1.0), "span", "1.0"),
    # constructors: values, elementwise over arrays
    ("nd-array-element", lambda: ND.replace(mu=np.array([48.0, -1.0])), "mu", "-1.0"),
    ("wing-jax-array-nan", lambda: WING.replace(gj=jnp.array([[1.0, NAN]])), "gj", "nan"),
    ("nd-coupled-array", lambda: ND.replace(x_alpha=np.array([0.1, 0.6])), "r_alpha", "0.6"),
    ("wing-coupled-array", lambda: WING.replace(x_alpha=jnp.array([0.2, 5.0])), "inertia",
     "centre of mass"),
    ("section-coupled", lambda: SECTION.replace(x_alpha=0.6), "inertia", "r_α² > x_α²"),
    ("shapes-do-not-broadcast", lambda: ND.replace(mu=np.full(2, 48.0), span=np.ones(3)),
     "mu", "(2,)"),
    ("section-cubic-inf", lambda: SECTION.replace(cubic_pitch=INF), "cubic_pitch", "inf"),
    ("paper-case-bool", lambda: aj.paper_wing(True), "case", "True"),
    ("paper-case-list", lambda: aj.paper_wing([1]), "case", "[1]"),
    # typical_section()
    ("ts-a_h-string", lambda: aj.typical_section(**{**TS_ARGS, "a_h": "x"}), "a_h", "'x'"),
    ("ts-a_h-outside", lambda: aj.typical_section(**{**TS_ARGS, "a_h": 1.5}), "a_h", "1.5"),
    ("ts-zeta-negative", lambda: aj.typical_section(**TS_ARGS, zeta_pitch=-0.1),
     "zeta_pitch", "-0.1"),
    ("ts-mu-bool", lambda: aj.typical_section(**{**TS_ARGS, "mu": True}), "mu", "True"),
    ("ts-cubic-nan", lambda: aj.typical_section(**TS_ARGS, cubic_pitch=NAN), "cubic_pitch",
     "nan"),
    ("ts-name-none", lambda: aj.typical_section(**TS_ARGS, name=None), "name", "None"),
    # benchmark_wing, load_wing, wing_from_dict
    ("benchmark-unknown", lambda: aj.benchmark_wing("concorde"), "wing", "'concorde'"),
    ("benchmark-list", lambda: aj.benchmark_wing([]), "wing", "[]"),
    ("benchmark-cubic-string", lambda: aj.lee_price_wong_section("x"), "cubic_pitch", "'x'"),
    ("load-wing-none", lambda: aj.load_wing(None), "path", "None"),
    ("load-wing-missing", lambda: aj.load_wing("no/such/wing.toml"), "wing file",
     "no/such/wing.toml"),
    ("wing-dict-source", lambda: aj.wing_from_dict({}, source=3), "source", "3"),
    ("wing-dict-not-table", lambda: aj.wing_from_dict([1]), "wing data", "[1]"),
    ("wing-dict-string-number", lambda: aj.wing_from_dict(
        {"nondimensional": {**ND_FIELDS, "mu": "48"}}), "mu", "'48'"),
    ("wing-dict-bool-number", lambda: aj.wing_from_dict(
        {"nondimensional": {**ND_FIELDS, "span": True}}), "span", "True"),
    ("wing-dict-unknown-key", lambda: aj.wing_from_dict(
        {"nondimensional": {**ND_FIELDS, "mass": 1.0}}), "mass", "'mass'"),
    ("wing-dict-flag", lambda: aj.wing_from_dict(
        {"nondimensional": ND_FIELDS, "aerodynamics": {"pitch_rate_moment": 1}}),
     "pitch_rate_moment", "1"),
    # flutter (its check goes through _errors.check_scalar)
    ("flutter-u_max-string", lambda: aj.flutter(WING, u_max="x"), "u_max", "'x'"),
    # lco
    ("lco-speed-string", lambda: aj.lco(WING, "fast"), "speed", "'fast'"),
    ("lco-speed-none", lambda: aj.lco(WING, None), "speed", "None"),
    ("lco-speed-negative", lambda: aj.lco(WING, -1.0), "speed", "-1.0"),
    ("lco-speed-nan", lambda: aj.lco(WING, NAN), "speed", "nan"),
    ("lco-speed-array", lambda: aj.lco(WING, [50.0, 60.0]), "speed", "[50.0, 60.0]"),
    ("lco-t_max-bool", lambda: aj.lco(WING, 50.0, t_max=True), "t_max", "True"),
    ("lco-t_max-inf", lambda: aj.lco(WING, 50.0, t_max=INF), "t_max", "inf"),
    ("lco-segment-string", lambda: aj.lco(WING, 50.0, segment="0.1"), "segment", "'0.1'"),
    ("lco-sample_dt-negative", lambda: aj.lco(WING, 50.0, sample_dt=-1e-4), "sample_dt",
     "-0.0001"),
    ("lco-sample_dt-coarse", lambda: aj.lco(WING, 50.0, sample_dt=0.05), "sample_dt", "0.05"),
    ("lco-t_max-huge", lambda: aj.lco(WING, 50.0, t_max=1e12), "t_max", "1000000000000.0"),
    ("lco-sample_dt-tiny", lambda: aj.lco(WING, 50.0, sample_dt=1e-12), "sample_dt",
     "1e-12"),
    ("lco-lco_rtol-zero", lambda: aj.lco(WING, 50.0, lco_rtol=0.0), "lco_rtol", "0.0"),
    ("lco-decay_ratio-above-one", lambda: aj.lco(WING, 50.0, decay_ratio=2.0), "decay_ratio",
     "2.0"),
    ("lco-n_stations-bool", lambda: aj.lco(WING, 50.0, n_stations=True), "n_stations", "True"),
    ("lco-n_stations-one", lambda: aj.lco(WING, 50.0, n_stations=1), "n_stations", "1"),
    ("lco-section-n_stations", lambda: aj.lco(SECTION, 5.0, n_stations=5), "n_stations", "5"),
    ("lco-solver-unknown", lambda: aj.lco(WING, 50.0, solver="euler"), "solver", "'euler'"),
    ("lco-solver-list", lambda: aj.lco(WING, 50.0, solver=[]), "solver", "[]"),
    ("lco-rtol-negative", lambda: aj.lco(WING, 50.0, rtol=-1e-8), "rtol", "-1e-08"),
    ("lco-atol-string", lambda: aj.lco(WING, 50.0, atol="tiny"), "atol", "'tiny'"),
    ("lco-max_steps-bool", lambda: aj.lco(WING, 50.0, max_steps=True), "max_steps", "True"),
    ("lco-max_steps-float", lambda: aj.lco(WING, 50.0, max_steps=1e6), "max_steps",
     "1000000.0"),
    ("lco-runaway-zero", lambda: aj.lco(WING, 50.0, runaway_limit=0.0), "runaway_limit",
     "0.0"),
    ("lco-y0-string", lambda: aj.lco(WING, 50.0, y0="x"), "y0", "'x'"),
    ("lco-y0-nan", lambda: aj.lco(WING, 50.0, y0=jnp.full(16, NAN)), "y0", "nan"),
    ("lco-y0-shape", lambda: aj.lco(WING, 50.0, y0=jnp.zeros(3)), "y0", "(3,)"),
    ("lco-aero-unknown", lambda: aj.lco(WING, 50.0, aero="doublet"), "aero", "'doublet'"),
    ("lco-wing-dict", lambda: aj.lco({"mu": 48}, 50.0), "wing", "{'mu': 48}"),
    ("lco-modes", lambda: aj.lco(WING, 50.0, (4, 2, 0)), "modes.lag", "0"),
    # simulate
    ("simulate-speed-string", lambda: aj.simulate(WING, "x", t_end=1.0), "speed", "'x'"),
    ("simulate-t_end-inf", lambda: aj.simulate(WING, 50.0, t_end=INF), "t_end", "inf"),
    ("simulate-t_end-zero", lambda: aj.simulate(WING, 50.0, t_end=0.0), "t_end", "0.0"),
    ("simulate-t_end-array", lambda: aj.simulate(WING, 50.0, t_end=[1.0, 2.0]), "t_end",
     "[1.0, 2.0]"),
    ("simulate-n_save-float", lambda: aj.simulate(WING, 50.0, t_end=1.0, n_save=2.5),
     "n_save", "2.5"),
    ("simulate-n_save-one", lambda: aj.simulate(WING, 50.0, t_end=1.0, n_save=1), "n_save",
     "1"),
    ("simulate-n_stations-negative", lambda: aj.simulate(WING, 50.0, t_end=1.0,
                                                         n_stations=-2), "n_stations", "-2"),
    ("simulate-nonlinear-string", lambda: aj.simulate(WING, 50.0, t_end=1.0, nonlinear="no"),
     "nonlinear", "'no'"),
    ("simulate-y0-inf", lambda: aj.simulate(WING, 50.0, t_end=1.0, y0=np.full(16, INF)),
     "y0", "inf"),
    ("simulate-atol-nan", lambda: aj.simulate(WING, 50.0, t_end=1.0, atol=NAN), "atol",
     "nan"),
    # eigenvalues
    ("eig-empty", lambda: aj.eigenvalues(WING, []), "speeds", "[]"),
    ("eig-nan", lambda: aj.eigenvalues(WING, [NAN]), "speeds", "nan"),
    ("eig-inf", lambda: aj.eigenvalues(WING, jnp.array([0.0, INF])), "speeds", "inf"),
    ("eig-negative", lambda: aj.eigenvalues(WING, [-10.0]), "speeds", "-10.0"),
    ("eig-2d", lambda: aj.eigenvalues(WING, [[1.0, 2.0]]), "speeds", "[[1.0, 2.0]]"),
    ("eig-string", lambda: aj.eigenvalues(WING, "fast"), "speeds", "'fast'"),
    ("eig-none", lambda: aj.eigenvalues(WING, None), "speeds", "None"),
    ("eig-track", lambda: aj.eigenvalues(WING, [1.0], track="yes"), "track", "'yes'"),
    ("eig-aero", lambda: aj.eigenvalues(WING, [1.0], aero="vlm"), "aero", "'vlm'"),
    # tune
    ("tune-steps-negative", lambda: aj.tune(ND, **TUNE, steps=-1), "steps", "-1"),
    ("tune-steps-float", lambda: aj.tune(ND, **TUNE, steps=2.5), "steps", "2.5"),
    ("tune-steps-bool", lambda: aj.tune(ND, **TUNE, steps=True), "steps", "True"),
    ("tune-base", lambda: aj.tune("case 1", **TUNE), "base", "'case 1'"),
    ("tune-vary-string", lambda: aj.tune(ND, "x_alpha", TUNE["bounds"], verbose=False),
     "vary", "'x_alpha'"),
    ("tune-vary-unknown", lambda: aj.tune(ND, ("bogus",), {"bogus": (0, 1)}, verbose=False),
     "vary", "'bogus'"),
    ("tune-vary-static", lambda: aj.tune(ND, ("name",), {"name": (0, 1)}, verbose=False),
     "vary", "'name'"),
    ("tune-vary-twice", lambda: aj.tune(ND, ("x_alpha", "x_alpha"), TUNE["bounds"],
                                        verbose=False), "vary", "('x_alpha', 'x_alpha')"),
    ("tune-bounds-list", lambda: aj.tune(ND, ("x_alpha",), [(0.0, 0.3)], verbose=False),
     "bounds", "[(0.0, 0.3)]"),
    ("tune-bounds-missing", lambda: aj.tune(ND, ("x_alpha",), {}, verbose=False),
     "bounds['x_alpha']", "missing"),
    ("tune-bounds-reversed", lambda: aj.tune(ND, ("x_alpha",), {"x_alpha": (0.3, 0.0)},
                                             verbose=False), "bounds['x_alpha']", "(0.3, 0.0)"),
    ("tune-bounds-nan", lambda: aj.tune(ND, ("x_alpha",), {"x_alpha": (NAN, 0.3)},
                                        verbose=False), "bounds['x_alpha']", "nan"),
    ("tune-bounds-three", lambda: aj.tune(ND, ("x_alpha",), {"x_alpha": (0.0, 0.1, 0.3)},
                                          verbose=False), "bounds['x_alpha']", "(0.0, 0.1, 0.3)"),
    ("tune-bounds-string", lambda: aj.tune(ND, ("x_alpha",), {"x_alpha": "0,1"},
                                           verbose=False), "bounds['x_alpha']", "'0,1'"),
    ("tune-bound-invalid-wing", lambda: aj.tune(ND, ("x_alpha",), {"x_alpha": (0.0, 0.9)},
                                                verbose=False), "bounds['x_alpha']", "0.9"),
    ("tune-start-outside", lambda: aj.tune(ND, ("x_alpha",), {"x_alpha": (0.3, 0.4)},
                                           verbose=False), "x_alpha", "0.22"),
    ("tune-target-string", lambda: aj.tune(ND, **TUNE, target_speed="fast"), "target_speed",
     "'fast'"),
    ("tune-target-negative", lambda: aj.tune(ND, **TUNE, target_speed=-100.0),
     "target_speed", "-100.0"),
    ("tune-learning-rate-nan", lambda: aj.tune(ND, **TUNE, learning_rate=NAN),
     "learning_rate", "nan"),
    ("tune-tol-zero", lambda: aj.tune(ND, **TUNE, tol=0.0), "tol", "0.0"),
    ("tune-penalty", lambda: aj.tune(ND, **TUNE, penalty=3.0), "penalty", "3.0"),
    ("tune-optimizer", lambda: aj.tune(ND, **TUNE, optimizer="adam"), "optimizer", "'adam'"),
    ("tune-verbose", lambda: aj.tune(ND, TUNE["vary"], TUNE["bounds"], verbose="no"),
     "verbose", "'no'"),
    ("tune-modes", lambda: aj.tune(ND, **TUNE, modes=(4, 2)), "modes", "(4, 2)"),
    ("tune-batched-base", lambda: aj.tune(ND.replace(x_alpha=np.array([0.2, 0.22])),
                                          **TUNE), "x_alpha", "(2,)"),
]


@pytest.mark.parametrize("call, parameter, shown", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_input_is_named(call, parameter, shown):
    with pytest.raises(AerojaxInputError) as info:
        call()
    message = str(info.value)
    assert parameter in message, message
    assert shown in message, message
    assert "\n" not in message, message


def test_case_ids_are_unique():
    assert len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize("value", [np.float32(0.5), np.int64(1), 1, jnp.float32(0.5),
                                   np.array(0.5), [0.5, 0.7], np.full((2, 3), 0.5)])
def test_numbers_of_any_numeric_type_are_accepted(value):
    wing = WING.replace(span=value)
    assert wing.span.dtype == jnp.float64
    assert wing.span.shape == np.shape(value)
