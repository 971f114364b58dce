"""Nonlinear time response (aerojax.nonlinear.response): energy conservation, the nonlinear forces
against the field equations of docs/theory.md §1.3, linear decay/growth rates against the
eigenvalues, vmap/jit, input validation."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import aerojax
from aerojax.model.modes import bending_modes, quadrature, torsion_modes
from aerojax.model.structure import nonlinear_force, nonlinear_potential
from aerojax.nonlinear.response import ResponseStatus, energy, simulate, tip_flap_state

MODES = aerojax.Modes(4, 2, 2)


@pytest.fixture(scope="module")
def wing():
    return aerojax.paper_wing(1)


@pytest.fixture(scope="module")
def flutter_speed(wing):
    return float(aerojax.flutter(wing, MODES).speed)


def test_default_initial_state_is_1mm_tip_flap():
    y0 = tip_flap_state(MODES)
    tip = float(bending_modes(np.ones(1), 1)[0, 0]) * float(y0[0])
    assert tip == pytest.approx(1e-3, rel=1e-14)
    assert np.count_nonzero(np.asarray(y0)) == 1


def test_nonlinear_force_matches_field_equations(wing):
    """f_nl against the weak form of the quadratic terms of docs/theory.md §1.3, by quadrature:
    flap (EI2−EI1)(θv'')'' → ∫θv''ψ_i'', torsion (EI2−EI1)w''v'' → ∫w''v''φ_k,
    lag (EI2−EI1)(θw'')'' → ∫θw''ψ_j'' (each divided by L³)."""
    rng = np.random.default_rng(0)
    q = rng.normal(size=MODES.total) * np.r_[np.full(4, 1e-2), np.full(2, 0.05), np.full(2, 1e-3)]
    xi, wq = quadrature()
    psi2 = bending_modes(xi, 4, 2)
    phi = torsion_modes(xi, 2)
    W, T, V = q[:4], q[4:6], q[6:]
    w2, th, v2 = psi2 @ W, phi @ T, psi2[:, :2] @ V
    coef = (float(wing.ei_lag) - float(wing.ei_flap)) / float(wing.span) ** 3
    expected = coef * np.concatenate([
        np.einsum("q,qi->i", wq * th * v2, psi2),
        np.einsum("q,qk->k", wq * w2 * v2, phi),
        np.einsum("q,qj->j", wq * th * w2, psi2[:, :2]),
    ])
    got = np.asarray(nonlinear_force(wing, jnp.asarray(q), MODES))
    np.testing.assert_allclose(got, expected, rtol=1e-11, atol=1e-12 * np.abs(expected).max())
    v_nl = coef * np.sum(wq * th * v2 * w2)
    assert float(nonlinear_potential(wing, jnp.asarray(q), MODES)) == pytest.approx(v_nl, rel=1e-11)


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
def test_energy_conserved_over_100_torsion_periods(wing):
    """U = 0, ρ = 0, no damping, large deflection: E = T + U_strain + V_nl is constant to
    ≤ 1e-8 relative over ≥ 100 periods of the first torsion mode, while V_nl swings
    through a sizeable fraction (> 10 %) of E. In vacuo the first torsion mode couples
    with the second flap mode (x_α = 0.22) into modes at 80.6 and 115.1 Hz (uncoupled
    105 Hz): the run covers 100 periods of the lower one. Needs rtol = 1e-10 (the
    default rtol = 1e-8 drifts ≈ 8e-8 over 1 s)."""
    vac = wing.replace(rho=0.0, c_flap=0.0, c_lag=0.0, c_torsion=0.0)
    lam = np.asarray(aerojax.eigenvalues(vac, [0.0], MODES, track=False).values[0])
    freqs = np.sort(lam.imag[lam.imag > 0]) / (2 * np.pi)
    f_torsion = freqs[(freqs > 0.7 * 105.0) & (freqs < 1.3 * 105.0)].min()
    t_end = 100 / f_torsion * 1.02
    y0 = np.zeros(2 * MODES.total)
    y0[0], y0[4], y0[6] = 0.025, 0.08, -0.0025  # 5 cm tip flap, 0.08 rad twist, 5 mm lag
    r = simulate(vac, 0.0, MODES, t_end=t_end, y0=jnp.asarray(y0), n_save=4001, rtol=1e-10)
    assert int(r.status) == ResponseStatus.COMPLETED
    e = np.asarray(energy(vac, r.y, MODES))
    v_nl = np.asarray(jax.vmap(lambda y: nonlinear_potential(vac, y[:MODES.total], MODES))(r.y))
    assert np.max(np.abs(e - e[0])) / e[0] <= 1e-8
    assert np.max(np.abs(v_nl)) / e[0] > 0.1
    # the twist really oscillated for ≥ 100 cycles
    twist = np.asarray(r.tip_twist)
    assert np.sum((twist[:-1] < 0) & (twist[1:] >= 0)) >= 100


def test_energy_conserved_in_still_air_with_apparent_mass(wing):
    """U = 0 with air (ρ = 1.1): the apparent mass joins the kinetic energy and the total
    is still conserved (aerodynamic damping and stiffness vanish at U = 0)."""
    still = wing.replace(c_flap=0.0, c_lag=0.0, c_torsion=0.0)
    y0 = np.zeros(2 * MODES.total)
    y0[0], y0[4], y0[6] = 0.025, 0.08, -0.0025
    r = simulate(still, 0.0, MODES, t_end=0.3, y0=jnp.asarray(y0), n_save=4001, rtol=1e-10)
    e = np.asarray(energy(still, r.y, MODES))
    assert np.max(np.abs(e - e[0])) / e[0] <= 1e-8
    # ... and the apparent mass matters: the vacuum energy of the same motion is not constant
    e_vac = np.asarray(energy(still.replace(rho=0.0), r.y, MODES))
    assert np.max(np.abs(e_vac - e_vac[0])) / e_vac[0] > 1e-6


@settings(max_examples=20, deadline=None)
@given(t_end=st.floats(max_value=0.0) | st.just(float("nan")) | st.just(float("inf")))
def test_non_positive_or_non_finite_t_end_refused(wing, t_end):
    with pytest.raises(aerojax.AerojaxInputError, match="t_end"):
        simulate(wing, 100.0, MODES, t_end=t_end)


def _peak_envelope(t, s):
    """Local maxima of s, refined by parabolas: (times, values)."""
    i = np.where((s[1:-1] > s[:-2]) & (s[1:-1] >= s[2:]))[0] + 1
    ym, y0, yp = s[i - 1], s[i], s[i + 1]
    off = 0.5 * (ym - yp) / (ym - 2 * y0 + yp)
    return t[i] + off * (t[1] - t[0]), y0 - 0.25 * (ym - yp) * off


@pytest.mark.parametrize("ratio,window", [(0.9, (0.4, 0.8)), (1.01, (0.5, 1.5))])
@pytest.mark.slow  # moved out of the 5-minute default tier (~19 s there)
def test_linear_response_rate_matches_least_damped_eigenvalue(wing, flutter_speed, ratio,
                                                              window):
    """Linearized response (nonlinear=False) decays (0.9 U_F) or grows (1.01 U_F) at
    Re λ of the least-damped eigenvalue of aerojax.eigenvalues, to 1e-4 relative
    (measured: 1e-5 and 5e-7)."""
    speed = ratio * flutter_speed
    lam = np.asarray(aerojax.eigenvalues(wing, [speed], MODES, track=False).values[0])
    sigma = lam.real.max()
    r = simulate(wing, speed, MODES, t_end=window[1], n_save=int(window[1] / 1e-4) + 1,
                 nonlinear=False)
    t, s = np.asarray(r.ts), np.asarray(r.tip_flap)
    tp, sp = _peak_envelope(t, s)
    keep = (tp > window[0]) & (sp > 0)
    slope = np.polyfit(tp[keep], np.log(sp[keep]), 1)[0]
    assert slope == pytest.approx(sigma, rel=1e-4)


@pytest.mark.slow  # moved out of the 5-minute default tier (~18 s there)
def test_simulate_vmaps_over_speed_and_initial_condition(wing, flutter_speed):
    speeds = jnp.array([0.9, 1.05]) * flutter_speed
    y0s = jnp.stack([tip_flap_state(MODES, 1e-3), tip_flap_state(MODES, 2e-3)])
    batch = jax.vmap(lambda u, y: simulate(wing, u, MODES, t_end=0.05, y0=y, n_save=51))(
        speeds, y0s)
    one = simulate(wing, speeds[1], MODES, t_end=0.05, y0=y0s[1], n_save=51)
    np.testing.assert_allclose(np.asarray(batch.tip[1]), np.asarray(one.tip), rtol=1e-9,
                               atol=1e-15)
    assert batch.tip.shape == (2, 3, 51)
    assert float(batch.tip_flap[1, 0]) == pytest.approx(2e-3, rel=1e-12)


def test_spanwise_fields_match_tip(wing, flutter_speed):
    r = simulate(wing, flutter_speed, MODES, t_end=0.02, n_save=21, n_stations=5)
    assert r.fields.shape == (3, 21, 5)
    np.testing.assert_allclose(np.asarray(r.fields[:, :, -1]), np.asarray(r.tip), rtol=1e-12)
    np.testing.assert_allclose(np.asarray(r.fields[:, :, 0]), 0.0, atol=1e-15)  # clamped root
    assert float(r.stations[-1]) == pytest.approx(float(wing.span))


def test_runaway_stops_without_overflow(wing, flutter_speed):
    r = simulate(wing, 1.3 * flutter_speed, MODES, t_end=5.0, n_save=101)
    assert int(r.status) == ResponseStatus.RUNAWAY
    assert float(r.t_stop) < 5.0
    finite = np.asarray(r.tip[:, np.all(np.isfinite(np.asarray(r.tip)), axis=0)])
    assert np.all(np.abs(finite) < 2.0)


@pytest.mark.parametrize("kwargs,name", [
    (dict(t_end=-1.0), "t_end"), (dict(t_end=1.0, solver="euler"), "solver"),
    (dict(t_end=1.0, rtol=0.0), "rtol"), (dict(t_end=1.0, n_save=1), "n_save"),
    (dict(t_end=1.0, y0=np.zeros(3)), "y0"), (dict(t_end=1.0, n_stations=1), "n_stations"),
])
def test_bad_input(wing, kwargs, name):
    with pytest.raises(aerojax.AerojaxInputError, match=name):
        simulate(wing, 100.0, MODES, **kwargs)
