"""Flutter and divergence (docs/theory.md §6.2, §9): Table 2, frequency, closed form, statuses."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax import Status
from aerojax.core.root import first_crossing
from aerojax.model import paper_data

MODES = (4, 2, 2)


@pytest.fixture(scope="module")
def case1():
    return aj.paper_wing(1)


def test_case1_flutter_frequency_is_paper_value(case1):
    res = aj.flutter(case1, MODES)
    assert int(res.status) == Status.FOUND
    assert abs(float(res.frequency_hz) / 83.75 - 1) < 1e-3


def test_flutter_is_a_zero_crossing_of_the_critical_root(case1):
    res = aj.flutter(case1, MODES)
    u = float(res.speed)
    assert abs(res.eigenvalue.real) < 1e-9 * abs(res.eigenvalue)
    below = aj.eigenvalues(case1, jnp.array([0.5 * u, 0.999 * u]), MODES, track=False)
    above = aj.eigenvalues(case1, jnp.array([1.001 * u]), MODES, track=False)
    assert np.all(below.damping < 0)
    assert np.sum(above.damping > 0) == 2  # one conjugate pair goes unstable
    np.testing.assert_allclose(np.abs(res.eigenvector).max(), 1.0, rtol=1e-12)


@pytest.mark.parametrize("case", [1, 2])
def test_divergence_equals_closed_form(case):
    wing = aj.paper_wing(case)
    closed = float(wing.divergence_speed_closed_form)
    for modes in [(2, 1, 1), (4, 2, 2), (5, 3, 3)]:
        res = aj.divergence(wing, modes)
        assert int(res.status) == Status.FOUND
        assert abs(float(res.speed) / closed - 1) < 1e-9


def test_divergence_closed_form_other_geometry():
    wing = aj.paper_wing_parameters(1).replace(a_h=0.2, mu=30.0).to_wing()
    res = aj.divergence(wing, MODES)
    assert abs(float(res.speed) / float(wing.divergence_speed_closed_form) - 1) < 1e-9


def test_no_flutter_below_search_limit_is_a_status(case1):
    res = aj.flutter(case1, MODES, u_max=80.0)
    assert int(res.status) == Status.NOT_FOUND
    assert np.isinf(res.speed) and np.isnan(res.frequency)
    div = aj.divergence(case1, MODES, u_max=150.0)
    assert int(div.status) == Status.NOT_FOUND and np.isinf(div.speed)


def test_no_divergence_with_elastic_axis_ahead_of_quarter_chord():
    wing = aj.paper_wing_parameters(1).replace(a_h=-0.6).to_wing()
    assert int(aj.divergence(wing, MODES).status) == Status.NOT_FOUND
    assert np.isinf(wing.divergence_speed_closed_form)


def test_vacuum_wing_never_flutters(case1):
    res = aj.flutter(case1.replace(rho=0.0), MODES, u_max=500.0)
    assert int(res.status) == Status.NOT_FOUND


def test_unstable_at_start_is_reported():
    grid = jnp.linspace(1.0, 5.0, 5)
    b = first_crossing(grid, jnp.array([0.1, 0.2, -0.1, 0.3, 0.4]))
    assert bool(b.starts_positive)
    b = first_crossing(grid, jnp.array([-1.0, -0.5, 0.5, 1.0, 2.0]))
    assert bool(b.found) and float(b.lo) == 2.0 and float(b.hi) == 3.0


def test_flutter_jit_and_vmap_match_loop():
    params = aj.paper_wing_parameters(1)
    mus = jnp.array([30.0, 48.0, 60.0])

    @jax.jit
    def speed(mu):
        return aj.flutter(params.replace(mu=mu), MODES).speed

    batched = jax.vmap(speed)(mus)
    loop = [float(aj.flutter(params.replace(mu=float(m)), MODES).speed) for m in mus]
    np.testing.assert_allclose(batched, loop, rtol=1e-10)
    assert batched[0] < batched[1] < batched[2]  # Fig. 33(a): U_F rises with μ


def test_branches_are_tracked_continuously(case1):
    speeds = jnp.linspace(1.0, 130.0, 200)
    tracked = aj.eigenvalues(case1, speeds, MODES).values
    steps = np.abs(np.diff(np.asarray(tracked), axis=0))
    scale = np.abs(np.asarray(tracked)).max()
    assert steps.max() < 0.02 * scale
    # exactly one tracked branch (with its conjugate) changes sign of its real part
    crossing = np.any(tracked.real[:-1] < 0, axis=0) & (tracked.real[-1] > 0)
    assert int(np.sum(crossing)) == 2


@pytest.mark.parametrize("modes", paper_data.TABLE2_MODES)
def test_table2_flutter_and_divergence(modes):
    """Every entry of the paper's Table 2 within 0.1 % (both cases in one vmapped call)."""
    wings = [aj.paper_wing_parameters(c) for c in (1, 2)]
    both = jax.tree.map(lambda *x: jnp.stack(x), *wings)
    flut = jax.vmap(lambda w: aj.flutter(w, modes))(both)
    div = jax.vmap(lambda w: aj.divergence(w, modes))(both)
    for i, case in enumerate((1, 2)):
        u_f, u_d = paper_data.table2(case, modes)
        assert int(flut.status[i]) == Status.FOUND and int(div.status[i]) == Status.FOUND
        assert abs(float(flut.speed[i]) / u_f - 1) < paper_data.PAPER_RTOL
        assert abs(float(div.speed[i]) / u_d - 1) < paper_data.PAPER_RTOL


def test_wings_differing_only_by_name_share_compiled_code():
    """Names are static metadata that never splits jit caches (aerojax.core.errors.Label)."""
    a, b = aj.paper_wing(1), aj.paper_wing(2)
    assert jax.tree.structure(a) == jax.tree.structure(b.replace(name="renamed"))
    assert a.name == "case 1" and b.name == "case 2" and str(b.replace(name="x").name) == "x"
    both = jax.tree.map(lambda *x: jnp.stack(x), a, b)  # stackable for vmap
    assert both.mass.shape == (2,)
