"""invalid_input() of the structural models (truth tables written out per rule), batched
fields, and the INVALID_INPUT statuses of lco, simulate and tune for traced parameters."""

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax import (
    AerojaxInputError,
    LCOStatus,
    NondimensionalWing,
    ResponseStatus,
    Status,
    TypicalSection,
    Wing,
)

NAN, INF = math.nan, math.inf

# Unit bases with the centre of mass on the elastic axis, so that each single-field case
# below tests one rule; the coupled rules have their own cases.
WING = Wing(span=1.0, chord=1.0, a_h=0.0, x_alpha=0.0, mass=1.0, inertia=1.0, ei_flap=1.0,
            ei_lag=1.0, gj=1.0, c_flap=0.0, c_lag=0.0, c_torsion=0.0, rho=1.0)
ND = NondimensionalWing(span=1.0, chord=1.0, a_h=0.0, x_alpha=0.0, mu=1.0, r_alpha=1.0,
                        omega_flap=1.0, omega_lag=1.0, omega_torsion=1.0, rho=1.0)
SECTION = TypicalSection(semichord=1.0, a_h=0.0, x_alpha=0.0, mass=1.0, inertia=1.0,
                         k_plunge=1.0, k_pitch=1.0, rho=1.0)

# value -> invalid?
POSITIVE = [(2.0, False), (1e-100, False), (0.0, True), (-1.0, True), (NAN, True),
            (INF, True), (-INF, True)]
NONNEGATIVE = [(0.0, False), (2.0, False), (-1e-100, True), (-1.0, True), (NAN, True),
               (INF, True)]
A_H = [(0.0, False), (0.99, False), (-0.99, False), (1.0, True), (-1.0, True), (1.5, True),
       (NAN, True), (-INF, True)]
FINITE = [(-5.0, False), (5.0, False), (NAN, True), (INF, True), (-INF, True)]

TABLES = {
    "Wing": (WING, {
        **{f: POSITIVE for f in ("span", "chord", "mass", "inertia", "ei_flap", "ei_lag",
                                 "gj")},
        **{f: NONNEGATIVE for f in ("c_flap", "c_lag", "c_torsion", "rho")},
        "a_h": A_H,
        # I_α − m(x_α c/2)² = 1 − x²/4 > 0  ⇔  |x_α| < 2
        "x_alpha": [(1.9, False), (-1.9, False), (2.0, True), (-2.5, True), (NAN, True),
                    (INF, True)],
    }, [
        (dict(inertia=0.25, x_alpha=1.0), True),  # 0.25 − 1·(1·1/2)² = 0
        (dict(inertia=0.26, x_alpha=1.0), False),
        (dict(mass=2.0, inertia=0.5, x_alpha=1.0), True),  # 0.5 − 2·0.25 = 0
        (dict(chord=0.5, inertia=0.25, x_alpha=1.9), False),  # 0.25 − 0.475² > 0
        (dict(chord=3.0, x_alpha=0.7), True),  # 1 − 1.05² < 0
    ]),
    "NondimensionalWing": (ND, {
        **{f: POSITIVE for f in ("span", "chord", "mu", "r_alpha", "omega_flap", "omega_lag",
                                 "omega_torsion", "rho")},
        **{f: NONNEGATIVE for f in ("zeta_flap", "zeta_lag", "zeta_torsion")},
        "a_h": A_H,
        # r_α² > x_α² with r_α = 1
        "x_alpha": [(0.9, False), (-0.9, False), (1.0, True), (-1.0, True), (NAN, True)],
    }, [
        (dict(r_alpha=0.5, x_alpha=0.49), False),
        (dict(r_alpha=0.5, x_alpha=-0.5), True),
        (dict(r_alpha=0.5, x_alpha=0.6), True),
        (dict(r_alpha=2.0, x_alpha=-1.9), False),
    ]),
    "TypicalSection": (SECTION, {
        **{f: POSITIVE for f in ("semichord", "mass", "inertia", "k_plunge", "k_pitch")},
        **{f: NONNEGATIVE for f in ("c_plunge", "c_pitch", "rho")},
        "a_h": A_H,
        "cubic_pitch": FINITE,
        "quintic_pitch": FINITE,
        # I_α − m(x_α b)² = 1 − x² > 0  ⇔  |x_α| < 1
        "x_alpha": [(0.9, False), (-0.9, False), (1.0, True), (-1.5, True), (NAN, True)],
    }, [
        (dict(semichord=0.5, x_alpha=1.9), False),  # 1 − 0.95² > 0
        (dict(inertia=0.25, x_alpha=0.5), True),  # 0.25 − 0.25 = 0
        (dict(mass=4.0, x_alpha=0.5), True),  # 1 − 4·0.25 = 0
        (dict(mass=0.5, x_alpha=1.2), False),  # 1 − 0.5·1.44 > 0
    ]),
}


def _cases(key):
    base, single, coupled = TABLES[key]
    cases = [({f: v}, bad) for f, rows in single.items() for v, bad in rows]
    return base, cases + coupled


def _batch(base, cases):
    """The changed fields as arrays over the cases (the base value where unchanged)."""
    names = sorted({f for changes, _ in cases for f in changes})
    return {f: jnp.array([ch.get(f, getattr(base, f)) for ch, _ in cases]) for f in names}


@pytest.mark.parametrize("key", TABLES)
def test_every_numeric_field_has_a_truth_table(key):
    base, single, _ = TABLES[key]
    numeric = [f.name for f in dataclasses.fields(base)
               if f.name not in ("pitch_rate_moment", "name")]
    assert sorted(single) == sorted(numeric)


@pytest.mark.parametrize("key", TABLES)
def test_invalid_input_truth_table_traced(key):
    """One compiled call per model: vmap over every case, each field a tracer."""
    base, cases = _cases(key)
    got = jax.jit(jax.vmap(lambda ch: base.replace(**ch).invalid_input()))(_batch(base, cases))
    expected = [bad for _, bad in cases]
    wrong = [(ch, bad) for (ch, bad), g in zip(cases, np.asarray(got)) if bool(g) != bad]
    assert not wrong, wrong
    assert got.dtype == jnp.bool_ and sum(expected) > 0 and not all(expected)


@pytest.mark.parametrize("key", TABLES)
def test_constructor_refuses_exactly_the_invalid_cases(key):
    base, cases = _cases(key)
    for changes, bad in cases:
        if bad:
            with pytest.raises(AerojaxInputError):
                base.replace(**changes)
        else:
            assert not bool(base.replace(**changes).invalid_input())


@pytest.mark.parametrize("key", TABLES)
def test_invalid_input_elementwise_over_a_concrete_batch(key):
    """Built past the constructor (as vmap outputs are): the mask is per member and
    invalid_fields names the fields that break a rule somewhere."""
    base, cases = _cases(key)
    batch = jax.vmap(lambda ch: base.replace(**ch))(_batch(base, cases))
    assert np.array_equal(np.asarray(batch.invalid_input()), [bad for _, bad in cases])
    assert np.array_equal(np.asarray(jax.vmap(lambda m: m.invalid_input())(batch)),
                          [bad for _, bad in cases])
    assert base.invalid_fields() == ()


def test_invalid_fields_names_the_offenders():
    mu_bad = jax.vmap(lambda mu: ND.replace(mu=mu))(jnp.array([1.0, -5.0]))
    assert mu_bad.invalid_fields() == ("mu",)
    coupled = jax.vmap(lambda x: ND.replace(x_alpha=x, a_h=x))(jnp.array([0.5, 1.5]))
    assert coupled.invalid_fields() == ("a_h", "r_alpha")
    wing = jax.vmap(lambda m, c: WING.replace(mass=m, c_lag=c))(
        jnp.array([1.0, 8.0]), jnp.array([-1.0, 0.0]))
    assert wing.invalid_fields() == ("c_lag",)
    wing = jax.vmap(lambda x: WING.replace(x_alpha=x))(jnp.array([0.0, 3.0]))
    assert wing.invalid_fields() == ("inertia",)
    section = jax.vmap(lambda b: SECTION.replace(cubic_pitch=b))(jnp.array([0.0, NAN]))
    assert section.invalid_fields() == ("cubic_pitch",)


@pytest.mark.parametrize("key", TABLES)
@pytest.mark.parametrize("as_array", [np.asarray, jnp.asarray], ids=["numpy", "jax"])
def test_every_field_accepts_arrays(key, as_array):
    base, single, _ = TABLES[key]
    for name in single:
        value = as_array(np.full((2, 3), float(getattr(base, name))))
        model = base.replace(**{name: value})
        assert getattr(model, name).shape == (2, 3)
        assert getattr(model, name).dtype == jnp.float64
        assert model.invalid_input().shape == (2, 3)
        assert not np.any(model.invalid_input())


def test_batched_wings_vmap():
    x = jnp.array([0.1, 0.2, 0.3])
    case1 = aj.paper_wing_parameters(1)
    batch = case1.replace(x_alpha=x, mu=np.array([40.0, 48.0, 56.0]))
    assert batch.invalid_input().shape == (3,)
    # a batch in every field, vmapped whole
    full = jax.tree_util.tree_map(lambda leaf: jnp.stack([leaf] * 3), case1.to_wing())
    assert full.replace(x_alpha=x).x_alpha.shape == (3,)
    assert np.array_equal(jax.vmap(lambda w: w.invalid_input())(full), [False] * 3)
    assert np.allclose(full.replace(x_alpha=x).to_nondimensional().x_alpha, x)


# Solvers: traced invalid parameters give INVALID_INPUT instead of garbage -------------

LCO_OPTIONS = dict(modes=(2, 1, 1), t_max=0.1, segment=0.05, sample_dt=5e-4,
                   n_stations=3)


def test_lco_invalid_input_status_under_vmap():
    case1 = aj.paper_wing_parameters(1)
    omega = float(case1.omega_flap)
    rows = [  # (mu, omega_flap, speed, decay_ratio, y0 scale) -> invalid?
        (48.0, omega, 60.0, 1e-3, 1.0, False),
        (-5.0, omega, 60.0, 1e-3, 1.0, True),
        (NAN, omega, 60.0, 1e-3, 1.0, True),
        (48.0, -omega, 60.0, 1e-3, 1.0, True),  # harmless once squared in EI: caught here
        (48.0, omega, -1.0, 1e-3, 1.0, True),
        (48.0, omega, 60.0, 2.0, 1.0, True),
        (48.0, omega, 60.0, 1e-3, NAN, True),
    ]
    cols = [jnp.array(c) for c in list(zip(*rows))[:5]]
    y0 = aj.tip_flap_state((2, 1, 1))

    def run(mu, om, u, decay, scale):
        return aj.lco(case1.replace(mu=mu, omega_flap=om), u, y0=scale * y0,
                      decay_ratio=decay, **LCO_OPTIONS)

    batched = jax.jit(jax.vmap(run))
    res = batched(*cols)
    invalid = np.array([r[-1] for r in rows])
    status = np.asarray(res.status)
    assert np.array_equal(status == LCOStatus.INVALID_INPUT, invalid), status
    for field in (res.amplitude, res.mean, res.frequency_hz, res.t_end, res.window_y,
                  res.history_t, res.history_amplitude):
        assert np.all(np.isnan(np.asarray(field)[invalid]))
    # the valid member is as in a batch of valid members only (same compiled call): the
    # invalid ones do not leak into it
    alone = batched(*(jnp.full_like(c, c[0]) for c in cols))
    assert np.all(np.asarray(alone.status) == status[0])
    assert status[0] in (LCOStatus.LCO, LCOStatus.NOT_CONVERGED, LCOStatus.DECAYED)
    np.testing.assert_allclose(res.amplitude[0], alone.amplitude[0], rtol=1e-12)
    assert np.all(np.isfinite(np.asarray(res.amplitude[0])))
    assert LCOStatus.INVALID_INPUT == 4 and LCOStatus(4).label == "invalid_input"


def test_simulate_invalid_input_status_under_vmap():
    section = aj.lee_price_wong_section()
    rows = [(1.0, 5.0, 10.0, False), (-1.0, 5.0, 10.0, True), (1.0, NAN, 10.0, True),
            (1.0, 5.0, -1.0, True), (1.0, 5.0, INF, True)]
    b, u, t_end = (jnp.array(c) for c in list(zip(*rows))[:3])
    res = jax.vmap(lambda b, u, t: aj.simulate(section.replace(semichord=b), u, t_end=t,
                                               n_save=11))(b, u, t_end)
    invalid = np.array([r[-1] for r in rows])
    status = np.asarray(res.status)
    assert np.array_equal(status == ResponseStatus.INVALID_INPUT, invalid), status
    assert status[0] == ResponseStatus.COMPLETED
    assert np.all(np.isnan(np.asarray(res.tip)[invalid]))
    assert np.all(np.isnan(np.asarray(res.t_stop)[invalid]))
    assert np.all(np.asarray(res.n_steps)[invalid] == 0) and int(res.n_steps[0]) > 0
    assert np.all(np.isfinite(np.asarray(res.tip[0])))


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
def test_tune_stops_at_an_invalid_design():
    """Each field inside its bounds, but the pair breaks r_α² > x_α²: a large first step
    (a penalty pushes x_α up and r_α down) lands on an invalid design."""
    case1 = aj.paper_wing_parameters(1)
    res = aj.tune(case1, ("x_alpha", "r_alpha"), {"x_alpha": (0.0, 0.55),
                                                  "r_alpha": (0.25, 0.9)}, (2, 1, 1),
                  penalty=lambda p: 1e6 * (p["r_alpha"] - p["x_alpha"]), steps=3,
                  learning_rate=5.0, verbose=False)
    hist_x, hist_r = np.asarray(res.history_values).T
    assert hist_r[-1] ** 2 < hist_x[-1] ** 2  # the last evaluated design is invalid
    assert list(np.asarray(res.history_status)) == [Status.FOUND, Status.INVALID_INPUT]
    assert int(res.status) == Status.INVALID_INPUT
    assert np.isnan(float(res.history_speed[-1])) and np.isnan(float(res.history_objective[-1]))
    # the result is the last valid design, which is the start here
    assert np.allclose(res.values, [0.22, 0.558])
    assert float(res.speed) == pytest.approx(float(res.history_speed[0]))
    assert not bool(res.wing.invalid_input())


@pytest.mark.slow  # moved out of the 5-minute default tier (~28 s there)
def test_flutter_and_divergence_mark_invalid_traced_inputs():
    """Inside vmap nothing can raise: μ = −5, μ = NaN and a negative frequency (which the
    dimensional stiffness would square away) are INVALID_INPUT with a NaN speed, for the
    quasi-steady, Theodorsen and divergence searches; the valid member is unchanged."""
    base = aj.paper_wing_parameters(1)
    mus = jnp.array([-5.0, jnp.nan, 48.0, 48.0])
    oms = jnp.array([80.0, 80.0, -80.0, float(base.omega_flap)])
    invalid = int(aj.Status.INVALID_INPUT)
    single = aj.flutter(base)
    qs = jax.vmap(lambda m, o: aj.flutter(base.replace(mu=m, omega_flap=o)))(mus, oms)
    assert list(np.asarray(qs.status)) == [invalid] * 3 + [0]
    assert np.all(np.isnan(np.asarray(qs.speed[:3])))
    assert float(qs.speed[3]) == pytest.approx(float(single.speed), rel=1e-12)
    div = jax.vmap(lambda m: aj.divergence(base.replace(mu=m)))(mus[1:])
    assert list(np.asarray(div.status)) == [invalid, 0, 0]
    th = jax.vmap(lambda m: aj.flutter(base.replace(mu=m), aero="theodorsen"))(mus[::2])
    assert list(np.asarray(th.status)) == [invalid, 0]
