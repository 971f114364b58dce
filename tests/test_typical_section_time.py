"""The typical section in the time domain (docs/theory.md §8): ``aerojax.simulate`` and
``aerojax.lco`` on a :class:`~aerojax.TypicalSection`, quasi-steady and Wagner, linear and
with Lee, Price & Wong's cubic pitch stiffness; the ``aerojax lco`` CLI on the presets.

References that are not the code under test: the eigenvalues of the linear state matrix
(``aerojax.eigenvalues``), the section's equations written out below from docs/theory.md §5.1
(integrated with scipy), energy conservation in still air, a direct diffrax integration of
the Wagner right-hand side, and the single-harmonic balance of the cubic stiffness
(asymptotically exact at a Hopf point with a purely cubic nonlinearity) solved with the
linear flutter search.
"""

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.integrate
import scipy.optimize
from cli_support import no_persistent_cache, run_main  # noqa: F401 (autouse fixture)

import aerojax
from aerojax.model.benchmark_wings import lee_price_wong_section
from aerojax.nonlinear.lco import LCOStatus
from aerojax.nonlinear.response import SECTION, ResponseStatus, energy, section_pitch_state

BETA = 3.0  #: Lee, Price & Wong's hardening cubic pitch coefficient
LPW = lee_price_wong_section(cubic_pitch=BETA)
AEROS = ("quasi_steady", "wagner")
N_SAVE = 401  #: one save count everywhere: simulate compiles once per (aero, nonlinear)
U_STAR = {"wagner": 6.2851}  # docs/theory.md §9.6 (flutter is tested there to 0.1 %)


@pytest.fixture(scope="module")
def flutter_speed():
    return {aero: float(aerojax.flutter(LPW, aero=aero).speed) for aero in AEROS}


def test_wagner_flutter_speed_is_the_published_hopf_point(flutter_speed):
    assert flutter_speed["wagner"] == pytest.approx(U_STAR["wagner"], rel=1e-3)


def _section_matrices(sec, speed):
    """M, C, K on (h, α) written out from docs/theory.md §5.1 (quasi-steady, no pitch-rate term):
    m ḧ + S α̈ + K_h h = −L,  S ḧ + I_α α̈ + K_α(α + β α³) = M."""
    b, a, rho = float(sec.semichord), float(sec.a_h), float(sec.rho)
    m, s, i = float(sec.mass), float(sec.static_moment), float(sec.inertia)
    pr = np.pi * rho
    lift_arm = b * (a + 0.5)
    e = b * (0.5 - a)
    # L = πρb²(ḧ + Uα̇ − b a α̈) + 2πρUb(ḣ + Uα + e α̇)
    # M = πρb²(b a ḧ − U e α̇ − b²(⅛+a²) α̈) + 2πρUb·lift_arm·(ḣ + Uα + e α̇)
    mass = np.array([[m + pr * b**2, s - pr * b**3 * a],
                     [s - pr * b**3 * a, i + pr * b**4 * (0.125 + a**2)]])
    damping = np.array([[float(sec.c_plunge) + 2 * pr * speed * b,
                         pr * b**2 * speed + 2 * pr * speed * b * e],
                        [-2 * pr * speed * b * lift_arm,
                         float(sec.c_pitch) + pr * b**3 * speed * (0.5 - a)
                         - 2 * pr * speed * b * lift_arm * e]])
    stiffness = np.array([[float(sec.k_plunge), 2 * pr * speed**2 * b],
                          [0.0, float(sec.k_pitch) - 2 * pr * speed**2 * b * lift_arm]])
    return mass, damping, stiffness


def _identified_rates(response, dt):
    """Continuous-time eigenvalues identified from the sampled trajectory alone: the
    least-squares propagator y_{k+1} = A_d y_k (exact for a linear system), λ = log(eig)/Δt."""
    y = np.asarray(response.y)
    a_d = y[1:].T @ np.linalg.pinv(y[:-1].T)
    return np.log(np.linalg.eigvals(a_d).astype(complex)) / dt


# --- linear response: rates are the eigenvalues --------------------------------------
@pytest.mark.parametrize("aero", AEROS)
@pytest.mark.parametrize("ratio", [0.9, 1.02])
def test_linear_response_rate_is_the_least_damped_eigenvalue(flutter_speed, aero, ratio):
    speed = ratio * flutter_speed[aero]
    t_end = 100.0
    r = aerojax.simulate(LPW, speed, t_end=t_end, n_save=N_SAVE, nonlinear=False, aero=aero)
    assert int(r.status) == ResponseStatus.COMPLETED
    assert r.y.shape == (N_SAVE, 4 if aero == "quasi_steady" else 8)
    lam = _identified_rates(r, t_end / (N_SAVE - 1))
    ref = np.asarray(aerojax.eigenvalues(LPW, [speed], aero=aero).values[0])
    least, found = ref[np.argmax(ref.real)], lam[np.argmax(lam.real)]
    assert np.sign(least.real) == (1 if ratio > 1 else -1)
    assert abs(found.real - least.real) < 1e-5 * abs(least.real)
    assert abs(abs(found.imag) - abs(least.imag)) < 1e-6 * abs(least.imag)


@pytest.mark.parametrize("ratio", [0.9, 1.05])
def test_quasi_steady_pitch_envelope_grows_at_the_eigenvalue_rate(flutter_speed, ratio):
    """Late peaks of α(t) (the least-damped mode dominates) fit e^{Re λ t}."""
    speed = ratio * flutter_speed["quasi_steady"]
    dt = 0.5
    r = aerojax.simulate(LPW, speed, t_end=200.0, n_save=N_SAVE, nonlinear=False)
    t, a = np.asarray(r.ts), np.asarray(r.tip_twist)
    i = np.where((a[1:-1] > a[:-2]) & (a[1:-1] > a[2:]))[0] + 1
    ym, y0, yp = a[i - 1], a[i], a[i + 1]
    off = 0.5 * (ym - yp) / (ym - 2 * y0 + yp)
    peaks, times = y0 - 0.25 * (ym - yp) * off, t[i] + off * dt
    late = times > 100
    slope = np.polyfit(times[late], np.log(peaks[late]), 1)[0]
    ref = np.asarray(aerojax.eigenvalues(LPW, [speed]).values[0]).real.max()
    assert abs(slope / ref - 1) < 1e-3


# --- the same equations, written independently ----------------------------------------
@pytest.mark.parametrize("nonlinear", [False, True])
def test_quasi_steady_trajectory_matches_the_written_out_equations(nonlinear):
    speed = 5.0
    mass, damping, stiffness = _section_matrices(LPW, speed)
    k_alpha = float(LPW.k_pitch)
    inv = np.linalg.inv(mass)

    def rhs(t, y):
        q, qd = y[:2], y[2:]
        f = stiffness @ q + damping @ qd
        if nonlinear:
            f = f + np.array([0.0, k_alpha * BETA * q[1] ** 3])
        return np.concatenate([qd, -inv @ f])

    y0 = np.array([0.02, 0.2, 0.0, 0.0])
    ts = np.linspace(0.0, 60.0, N_SAVE)
    ref = scipy.integrate.solve_ivp(rhs, (0, 60.0), y0, method="DOP853", t_eval=ts,
                                    rtol=1e-11, atol=1e-13).y.T
    r = aerojax.simulate(LPW, speed, t_end=60.0, n_save=N_SAVE, y0=y0, nonlinear=nonlinear,
                         rtol=1e-10)
    np.testing.assert_allclose(np.asarray(r.y), ref, rtol=0, atol=1e-8)
    np.testing.assert_allclose(np.asarray(r.tip[0]), ref[:, 0], rtol=0, atol=1e-8)  # h
    np.testing.assert_allclose(np.asarray(r.tip[1]), ref[:, 1], rtol=0, atol=1e-8)  # α
    np.testing.assert_array_equal(np.asarray(r.tip[2]), 0.0)  # no lag
    if nonlinear:  # the cubic term matters at α ≈ 0.2 rad
        lin = aerojax.simulate(LPW, speed, t_end=60.0, n_save=N_SAVE, y0=y0,
                               nonlinear=False)
        assert np.max(np.abs(np.asarray(lin.y) - ref)) > 1e-2


def test_still_air_energy_is_conserved_with_the_cubic_stiffness():
    """U = 0, no damping: ½q̇ᵀ(M_s + M_a)q̇ + ½qᵀKq + ¼K_αβα⁴ is a constant of motion."""
    mass, _, stiffness = _section_matrices(LPW, 0.0)
    y0 = jnp.array([0.0, 0.5, 0.0, 0.0])
    r = aerojax.simulate(LPW, 0.0, t_end=100.0, n_save=N_SAVE, y0=y0, rtol=1e-10)
    y = np.asarray(r.y)
    q, qd = y[:, :2], y[:, 2:]
    quartic = 0.25 * float(LPW.k_pitch) * BETA * q[:, 1] ** 4
    e = (0.5 * np.einsum("si,ij,sj->s", qd, mass, qd)
         + 0.5 * np.einsum("si,ij,sj->s", q, stiffness, q) + quartic)
    assert np.max(np.abs(e / e[0] - 1)) < 1e-8
    assert quartic[0] > 0.25 * e[0]  # the cubic stiffness holds a good part of the energy
    np.testing.assert_allclose(np.asarray(energy(LPW, r.y, None)), e, rtol=1e-13)
    force = np.asarray(LPW.nonlinear_force(jnp.array([0.1, 0.3])))
    np.testing.assert_allclose(force, [0.0, float(LPW.k_pitch) * BETA * 0.027], rtol=1e-14)


def test_wagner_simulate_equals_the_direct_diffrax_integration():
    import diffrax

    from aerojax.aero.wagner import first_order_rhs

    speed, y0 = 6.5, jnp.zeros(8).at[1].set(0.05)
    ts = jnp.linspace(0.0, 200.0, N_SAVE)
    rhs, _ = first_order_rhs(LPW, speed, SECTION)
    ref = diffrax.diffeqsolve(
        diffrax.ODETerm(rhs), diffrax.Dopri8(), 0.0, 200.0, None, y0,
        saveat=diffrax.SaveAt(ts=ts),
        stepsize_controller=diffrax.PIDController(rtol=1e-10, atol=1e-13),
        max_steps=100_000).ys
    r = aerojax.simulate(LPW, speed, t_end=200.0, n_save=N_SAVE, y0=y0, aero="wagner",
                         rtol=1e-10, atol=1e-13)
    # both at rtol 1e-10 (different step-size controllers): the same to ~1e-9
    np.testing.assert_allclose(np.asarray(r.y), np.asarray(ref), rtol=0, atol=1e-8)
    # (h, α, ḣ, α̇) alone: the wake starts at rest
    short = aerojax.simulate(LPW, speed, t_end=200.0, n_save=N_SAVE, y0=y0[:4], aero="wagner",
                             rtol=1e-10, atol=1e-13)
    np.testing.assert_array_equal(np.asarray(short.y), np.asarray(r.y))


def test_section_response_layout_and_defaults():
    r = aerojax.simulate(LPW, 5.0, (4, 2, 2), t_end=10.0, n_save=N_SAVE)
    assert r.modes == SECTION and r.stations.shape == (0,)
    assert r.fields.shape == (3, N_SAVE, 0)
    np.testing.assert_array_equal(np.asarray(r.y[0]), [0.0, np.radians(1.0), 0.0, 0.0])
    np.testing.assert_array_equal(np.asarray(section_pitch_state()), r.y[0])
    same = aerojax.simulate(LPW, 5.0, (2, 1, 1), t_end=10.0, n_save=N_SAVE)  # modes ignored
    np.testing.assert_array_equal(np.asarray(same.y), np.asarray(r.y))
    np.testing.assert_array_equal(np.asarray(r.tip_rate[:2]), np.asarray(r.y[:, 2:4]).T)


def test_runaway_reads_plunge_over_semichord():
    """Linear section above flutter with b = 0.25 m: stops when |h|/b (not |h|) passes
    the limit; the flutter mode's plunge/b is about 3× its pitch, so plunge trips it."""
    sec = aerojax.typical_section(mu=100.0, a_h=-0.5, x_alpha=0.25, r_alpha=0.5,
                                  frequency_ratio=0.2, semichord=0.25)
    speed = 1.1 * 0.25 * U_STAR["wagner"]
    r = aerojax.simulate(sec, speed, t_end=40.0, n_save=N_SAVE, nonlinear=False,
                         aero="wagner", runaway_limit=0.5)
    assert int(r.status) == ResponseStatus.RUNAWAY and float(r.t_stop) < 40.0
    tip = np.asarray(r.tip)
    finite = np.all(np.isfinite(tip), axis=0)
    assert not finite[-1]
    last = tip[:, np.where(finite)[0][-1]]
    assert 0.45 < abs(last[0]) / 0.25 < 0.6 and abs(last[1]) < 0.5
    # the default limit (10) lets the bounded cubic LCO be, even with |h|/b > 1 at 1.2 U*
    lco = aerojax.lco(LPW, 1.2 * U_STAR["wagner"], aero="wagner")
    assert int(lco.status) == LCOStatus.LCO and float(lco.tip_amplitude[0]) > 1.0


# --- Lee, Price & Wong cubic pitch: a supercritical Hopf bifurcation at U* -------------
def _harmonic_balance(aero, speed):
    """Single-harmonic balance: with α = A cos ωt the cubic spring acts as K_α(1 + ¾βA²);
    the LCO amplitude is the A whose stiffened section flutters exactly at ``speed``."""
    def flutter(amplitude):
        stiff = LPW.replace(k_pitch=LPW.k_pitch * (1 + 0.75 * BETA * amplitude**2))
        return aerojax.flutter(stiff, aero=aero)

    amplitude = scipy.optimize.brentq(lambda a: float(flutter(a).speed) - speed, 1e-4, 1.0,
                                      xtol=1e-12)
    return amplitude, float(flutter(amplitude).frequency)


@pytest.mark.parametrize("aero", AEROS)
@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_cubic_pitch_lco_decays_below_and_follows_harmonic_balance_above(flutter_speed,
                                                                         aero):
    ratios = np.array([0.95, 1.01, 1.05, 1.1])
    res = jax.vmap(lambda u: aerojax.lco(LPW, u, aero=aero))(
        jnp.asarray(ratios * flutter_speed[aero]))
    status = [int(s) for s in res.status]
    assert status == [LCOStatus.DECAYED] + [LCOStatus.LCO] * 3
    pitch = np.asarray(res.tip_amplitude[:, 1])
    assert pitch[0] < 1e-5 and 0 < pitch[1] < pitch[2] < pitch[3]
    np.testing.assert_array_equal(np.asarray(res.tip_amplitude[:, 2]), 0.0)
    assert np.all(np.abs(np.asarray(res.tip_mean[1:, 1])) < 1e-4)  # symmetric cycle
    for k, tol_a, tol_f in ((1, 5e-3, 5e-4), (2, 2e-2, 3e-3)):
        amplitude, omega = _harmonic_balance(aero, ratios[k] * flutter_speed[aero])
        assert pitch[k] == pytest.approx(amplitude, rel=tol_a)
        assert 2 * np.pi * float(res.frequency_hz[k, 1, 0]) == pytest.approx(omega, rel=tol_f)


def test_softening_cubic_pitch_runs_away_above_flutter(flutter_speed):
    soft = lee_price_wong_section(cubic_pitch=-BETA)
    r = aerojax.lco(soft, 1.05 * flutter_speed["wagner"], aero="wagner")
    assert int(r.status) == LCOStatus.RUNAWAY and np.isinf(float(r.tip_amplitude[1]))


# --- bad input -----------------------------------------------------------------------
@pytest.mark.parametrize("call, words", [
    (lambda: aerojax.simulate(LPW, 5.0, t_end=1.0, n_stations=5), "n_stations = 5"),
    (lambda: aerojax.simulate(LPW, 5.0, t_end=1.0, y0=jnp.zeros(3)), r"y0 has shape \(3,\)"),
    (lambda: aerojax.simulate(LPW, 5.0, t_end=1.0, y0=jnp.zeros(6), aero="wagner"),
     r"y0 has shape \(6,\).*\(8,\)"),
    (lambda: aerojax.simulate(LPW, 5.0, t_end=1.0, aero="theodorsen"), "aero = 'theodorsen'"),
    (lambda: aerojax.lco(LPW, 5.0, n_stations=33), "n_stations = 33"),
    (lambda: aerojax.lco(LPW, 5.0, y0=jnp.zeros(2)), r"y0 has shape \(2,\)"),
    (lambda: aerojax.lco(LPW, 5.0, aero="theodorsen"), "aero = 'theodorsen'"),
    (lambda: aerojax.simulate(LPW, -1.0, t_end=1.0), "speed = -1.0"),
    (lambda: jax.vmap(lambda k: aerojax.lco(LPW.replace(k_pitch=k), 5.0))(
        jnp.array([1.0, 2.0]) * LPW.k_pitch), "pitch period"),
    (lambda: aerojax.simulate("section", 5.0, t_end=1.0), "wing = 'section'"),
])
def test_bad_input_names_the_parameter(call, words):
    with pytest.raises(aerojax.AerojaxInputError, match=words):
        call()


def test_lco_vmaps_over_the_cubic_stiffness():
    """q → q/√β scales β out of the equations: the cycle at 4β is exactly half as big."""
    res = jax.vmap(lambda beta: aerojax.lco(
        LPW.replace(cubic_pitch=beta), 1.05 * U_STAR["wagner"], aero="wagner"))(
        jnp.array([BETA, 4 * BETA]))
    assert [int(s) for s in res.status] == [LCOStatus.LCO] * 2
    a = np.asarray(res.tip_amplitude[:, :2])
    np.testing.assert_allclose(a[1], a[0] / 2, rtol=1e-3)


# --- CLI -----------------------------------------------------------------------------
def test_cli_lco_typical_section_json(capsys, flutter_speed):
    code, out, _ = run_main(capsys, "lco", "--wing", "typical-section-lpw", "--aero", "wagner",
                            "--cubic-pitch", "3", "--speed-ratio", "1.05", "--json")
    assert code == 0
    report = json.loads(out)
    u = 1.05 * flutter_speed["wagner"]
    assert report["speed"] == pytest.approx(u, rel=1e-12) and report["modes"] is None
    assert report["status"] == "lco" and report["cubic_pitch"] == 3.0
    ref = aerojax.lco(LPW, u, aero="wagner")
    assert report["tip_twist_amplitude_deg"] == pytest.approx(
        np.degrees(float(ref.tip_amplitude[1])), rel=1e-9)
    assert report["tip_flap_amplitude_m"] == pytest.approx(float(ref.tip_amplitude[0]),
                                                           rel=1e-9)
    assert report["tip_lag_amplitude_m"] is None and report["nodal_station_m"] is None
    # the linear preset above U* has no bounded cycle
    code, out, _ = run_main(capsys, "lco", "--wing", "typical-section-lpw", "--aero", "wagner",
                            "--speed-ratio", "1.05", "--json")
    assert code == 0 and json.loads(out)["status"] == "runaway"


def test_cli_lco_typical_section_text(capsys):
    code, out, _ = run_main(capsys, "lco", "--wing", "typical-section-lpw", "--cubic-pitch",
                            "3", "--speed-ratio", "0.95", "--pitch", "2")
    assert code == 0
    assert "status             decayed" in out and "pitch alpha" in out and "lag" not in out


@pytest.mark.parametrize("argv, words", [
    (["--wing", "typical-section-lpw", "--speed-ratio", "-1"], "--speed-ratio"),
    (["--wing", "typical-section-lpw", "--speed", "5", "--pitch", "0"], "--pitch"),
    (["--wing", "typical-section-lpw", "--speed", "5", "--tip-flap", "1"], "--tip-flap"),
    (["--wing", "typical-section-lpw", "--speed", "5", "--aero", "theodorsen"], "aero"),
    (["--case", "1", "--speed", "100", "--cubic-pitch", "3"], "--cubic-pitch"),
    (["--case", "1", "--speed", "100", "--pitch", "1"], "--pitch"),
])
def test_cli_lco_bad_input_one_line_exit_2(capsys, argv, words):
    code, out, err = run_main(capsys, "lco", *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("aerojax: error:") and words in err
