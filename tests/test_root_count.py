"""The count of unstable roots by the argument principle (aerojax/linear/root_count.py,
docs/theory.md §6.9): an exact integer, equal to the eigenvalue count of the quasi-steady
state matrix with 𝒞 = 1 and of the Wagner/Jones augmented state space with Jones' 𝒞
(its lag states are stable), at speeds below and above flutter; its real roots equal the
real unstable eigenvalues; and, as the certificate and the search of every Theodorsen
flutter answer (docs/theory.md §6.6, §6.9), it settles the two random wings where the
former p-k march answered at about three times the flutter speed."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import aerojax as aj
import aerojax.linear.root_count as rc
from aerojax.linear.root_count import CERTIFY_DELTA, unstable_root_count
from aerojax.linear.routh import search_range_start
from aerojax.linear.state_space import linear_state_matrix
from aerojax.model.structure import model_and_layout

#: Two random wings where the p-k march answered at ~3 U_F (377.61 and 168.46 m/s).
ISSUE_WINGS = [
    aj.NondimensionalWing(
        mu=40.040591366991244, r_alpha=0.6539043293582624, a_h=-0.04033210907562301,
        x_alpha=0.30579775275002424, omega_flap=29.861306750856404,
        omega_lag=177.2321045331495, omega_torsion=1106.297077361794,
        zeta_flap=0.017813024121479632, zeta_lag=0.02491093525106979,
        zeta_torsion=0.02974165431919612, span=1.2912456592871049,
        chord=0.0670974188031995, rho=0.6924834606549913, pitch_rate_moment=True),
    aj.NondimensionalWing(
        mu=37.34043645375957, r_alpha=0.2968075136308751, a_h=0.154437804320534,
        x_alpha=-0.16656047926446352, omega_flap=14.307489642556785,
        omega_lag=111.52828039751458, omega_torsion=138.47209585910142,
        zeta_flap=0.04352385207311202, zeta_lag=0.0001651572256847367,
        zeta_torsion=0.0030220393078518484, span=1.3465758697617671,
        chord=0.369567848553885, rho=1.0835736128979057, pitch_rate_moment=False),
]
#: (speed, frequency) of their matched points (the default search on main c4d93e6).
ISSUE_ANSWERS = [(126.9453637344387, 504.41159520466795),
                 (51.771517190341434, 41.18307361584958)]
MODES = (4, 2, 2)


def _prepared(wing, modes=MODES):
    model, layout = model_and_layout(wing, modes)
    return model.prepared(layout), layout


def _counter(model, layout, aero):
    """The count at a vector of speeds (the model traced: one compilation per shape)."""
    run = jax.jit(jax.vmap(lambda m, u: unstable_root_count(m, u, layout, aero),
                           in_axes=(None, 0)))
    return lambda speeds: run(model, speeds)


def _eigen_counts(model, layout, aero, speeds):
    """(all, real) unstable eigenvalues of the state matrix at each speed."""
    out = []
    for u in speeds:
        lam = np.linalg.eigvals(np.asarray(linear_state_matrix(model, u, layout, aero)))
        unstable = lam.real > 0
        out.append((int(unstable.sum()),
                    int((unstable & (np.abs(lam.imag) <= 1e-9 * np.abs(lam))).sum())))
    return np.array(out)


def _tapered():
    from aerojax.model.spanwise import SpanwiseWing
    x = np.linspace(0.0, 1.0, 5)
    mid = 0.5 * (x[:-1] + x[1:])
    s = 1.0 - 0.5 * mid
    return SpanwiseWing(stations=x, mass=1.2 * s, inertia=0.004 * s**3, cg_offset=0.01 * s,
                        ei_flap=40.0 * s**3, ei_lag=800.0 * s**3, gj=12.0 * s**3,
                        chord=0.2 * s, a_h=-0.2 + 0.1 * mid, rho=1.225, divisions=2)


CASES = {
    "case1": (lambda: aj.paper_wing(1), MODES),
    "case2": (lambda: aj.paper_wing(2), MODES),
    "issue_wing_1": (lambda: ISSUE_WINGS[0], MODES),
    "issue_wing_2": (lambda: ISSUE_WINGS[1], MODES),
    "section": (aj.lee_price_wong_section, MODES),
    "tapered": (_tapered, (3, 2, 1)),
}


#: The default run; the others are slow (one compilation each, ~8 s).
_QUICK = {("issue_wing_2", "quasi_steady")}  # (section, wagner) moved out (~12 s)


@pytest.mark.parametrize("name, aero", [
    pytest.param(n, a, marks=() if (n, a) in _QUICK else pytest.mark.slow)
    for n in CASES for a in ("quasi_steady", "wagner")])
def test_count_is_the_eigenvalue_count(name, aero):
    """With 𝒞 = 1 or Jones' 𝒞 the count (and its real part) is the number of unstable
    (real) eigenvalues of the state matrix, from still air to 3× the flutter speed."""
    make, modes = CASES[name]
    model, layout = _prepared(make(), modes)
    u_f = float(aj.flutter(model, modes, aero=aero).speed)
    u_f = u_f if np.isfinite(u_f) else float(model.reference_speed())
    speeds = np.array([1e-3, 0.5, 0.95, 0.999, 1.001, 1.05, 1.5, 2.2, 3.0]) * u_f
    counts = _counter(model, layout, aero)(jnp.asarray(speeds))
    assert bool(jnp.all(counts.certain)), counts
    got = np.stack([np.asarray(counts.count), np.asarray(counts.real)], axis=1)
    np.testing.assert_array_equal(got, _eigen_counts(model, layout, aero, speeds))
    oscillatory = got[:, 0] - got[:, 1]  # a divergence below flutter is no flutter
    assert oscillatory[:4].max() == 0 and oscillatory[4] >= 2  # flutter at u_f


@pytest.mark.slow  # ~10 s: a quasi-steady search and a seeded count compiled
def test_seeds_change_no_count():
    """Seeding the contour's base grid (the certificate seeds the natural frequencies and
    the flutter frequency; here also a frequency where no root lies and a non-finite one,
    which adds nothing) changes what is sampled first, not the count: still the
    quasi-steady eigenvalue count, below and above flutter."""
    from aerojax.aero.models import as_aero
    from aerojax.static.loaded import frequency_system

    model, layout = _prepared(ISSUE_WINGS[1])
    aero = as_aero("quasi_steady")
    u_f = float(aj.flutter(model, MODES, aero=aero).speed)
    speeds = np.array([1e-3, 0.9, 1.001, 1.5]) * u_f

    @jax.jit
    def counts(model, speeds):
        system = frequency_system(model, layout)
        centers = jnp.concatenate([rc.natural_frequencies(system),
                                   jnp.array([0.37 * u_f, jnp.nan])])
        return rc._counts(system, speeds, aero, centers)

    got = counts(model, jnp.asarray(speeds))
    assert bool(jnp.all(got.certain)), got
    np.testing.assert_array_equal(
        np.stack([np.asarray(got.count), np.asarray(got.real)], axis=1),
        _eigen_counts(model, layout, aero, speeds))


@pytest.mark.slow  # ~12 s: the deformed state matrix compiled
def test_count_of_the_loaded_wing_is_the_deformed_eigenvalue_count():
    """The loaded wing (all coordinates, lag included) about its equilibrium, with 𝒞 = 1:
    the count on the ray p = (ν + i)ω is the number of eigenvalues of the deformed state
    matrix with Re λ > ν|λ| (docs/theory.md §13.3)."""
    from aerojax.linear.deformed import deformed_state_matrix
    from aerojax.static.loaded import NEUTRAL, LoadedWing

    model, layout = _prepared(aj.paper_wing(1))
    loaded = LoadedWing(model, aj.StaticLoads(root_angle=np.radians(0.2)))
    speeds = np.array([20.0, 80.0, 100.0, 120.0, 160.0])
    counts = _counter(loaded, layout, "quasi_steady")(jnp.asarray(speeds))
    assert bool(jnp.all(counts.certain))
    want = []
    for u in speeds:
        lam = np.linalg.eigvals(np.asarray(deformed_state_matrix(loaded, u, layout,
                                                                 aj.QuasiSteady())))
        want.append(int((lam.real > NEUTRAL * np.abs(lam)).sum()))
    np.testing.assert_array_equal(np.asarray(counts.count), want)


def test_an_exhausted_budget_is_uncertain(monkeypatch):
    """Without refinement passes a root near the axis (just above flutter) cannot be
    resolved: the count says it is uncertain rather than give an integer."""
    model, layout = _prepared(aj.paper_wing(1))
    u_f = float(aj.flutter(model, MODES, aero="quasi_steady").speed)
    monkeypatch.setattr(rc, "PASSES", 0)
    r = jax.jit(lambda u: unstable_root_count(model, u, layout, "quasi_steady"))(
        u_f * (1 + 1e-6))
    assert not bool(r.certain)


@pytest.mark.slow  # ~40 s each: two searches compiled per wing
@pytest.mark.parametrize("index", [0, 1])
def test_the_count_settles_the_wings_the_march_misses(index):
    """The default search and ``method="grid"`` (the count search, which replaced the p-k
    march that answered 377.61 and 168.46 m/s) both return the matched point; the count is
    0 at the lowest searched speed and just below it and ≥ 2 just above, and ≥ 2 below the
    former march's answer."""
    wing = ISSUE_WINGS[index]
    u_f, w_f = ISSUE_ANSWERS[index]
    for method in ("auto", "grid"):
        result = aj.flutter(wing, MODES, aero="theodorsen", method=method)
        assert int(result.status) == 0, method
        assert float(result.speed) == pytest.approx(u_f, rel=1e-10), method
        assert float(result.frequency) == pytest.approx(w_f, rel=1e-9), method
    model, layout = _prepared(wing)
    low = float(search_range_start(model.reference_speed(), result.u_max))
    former_march = (377.608884, 168.458900)[index]
    speeds = jnp.array([low, u_f * (1 - CERTIFY_DELTA), u_f * (1 + CERTIFY_DELTA),
                        former_march * (1 - CERTIFY_DELTA)])
    counts = _counter(model, layout, "theodorsen")(speeds)
    oscillatory = np.asarray(counts.count - counts.real)
    assert bool(jnp.all(counts.certain))
    assert oscillatory[0] == 0 and oscillatory[1] == 0 and oscillatory[2] >= 2
    assert oscillatory[3] >= 2


_FIELDS = dict(mu=(5.0, 300.0), r_alpha=(0.3, 0.9), a_h=(-0.6, 0.6), x_alpha=(-0.2, 0.2),
               omega_flap=(10.0, 300.0), omega_torsion=(60.0, 2000.0), chord=(0.05, 2.0),
               span=(0.3, 20.0), rho=(0.1, 1.3), zeta_flap=(0.0, 0.05),
               zeta_torsion=(0.0, 0.05))


@pytest.mark.slow  # ~150 s: 12 random wings, each compiled anew
@settings(max_examples=12, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.fixed_dictionaries({k: st.floats(*v) for k, v in _FIELDS.items()}),
       st.floats(0.05, 3.0))
def test_count_equals_the_quasi_steady_eigenvalue_count_on_random_wings(params, factor):
    """Random physical wings, one compilation (traced fields): the count with 𝒞 = 1 is
    the number of unstable eigenvalues, at a random speed up to 3 U_ref."""
    params["x_alpha"] = min(params["x_alpha"], 0.9 * params["r_alpha"])
    wing = aj.NondimensionalWing(**params, omega_lag=500.0, zeta_lag=0.01)
    model, layout = _prepared(wing)
    speed = factor * float(model.reference_speed())
    r = _random_count(model, speed)
    assert bool(r.certain)
    want = _eigen_counts(model, layout, "quasi_steady", [speed])[0]
    assert (int(r.count), int(r.real)) == tuple(want)


@jax.jit
def _random_count(model, speed):
    return unstable_root_count(model, speed, model.layout(MODES), "quasi_steady")


@pytest.mark.slow  # ~20 s: the Pazy wing's count compiled at 8-4-1
def test_a_hidden_pair_of_lightly_damped_roots_is_resolved():
    """The Pazy wing at the lowest searched speeds: two lightly damped modes (1004 and
    1014 rad/s) inside one base interval turn the phase by 2π together, which the ends of
    the interval cannot see; the Newton-distance rule splits it (docs/theory.md §6.9), so
    the count is the eigenvalue count, 0, not a certain 2."""
    modes = (8, 4, 1)
    model, layout = _prepared(aj.pazy_wing(), modes)
    low = float(search_range_start(model.reference_speed(), 1e9))
    speeds = np.array([low, 0.1, 0.3, 1.0])
    for aero in ("quasi_steady", "wagner"):
        counts = _counter(model, layout, aero)(jnp.asarray(speeds))
        assert bool(jnp.all(counts.certain)), aero
        np.testing.assert_array_equal(np.asarray(counts.count),
                                      _eigen_counts(model, layout, aero, speeds)[:, 0])
