"""Flutter of the deformed wing (docs/theory.md §13.3): zero loads give today's answers,
small loads change the flutter speed quadratically, the derivatives through both implicit
functions match finite differences, and vmap runs over root angles."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj

WING = aj.paper_wing(1)
MODES = (4, 2, 2)


def _speed(root_angle, wing=WING, **kw):
    return aj.flutter(wing, MODES, loads=aj.StaticLoads(root_angle=root_angle), **kw).speed


@pytest.mark.slow  # moved out of the 5-minute default tier (~34 s there)
def test_zero_loads_give_the_straight_wing_flutter():
    straight = aj.flutter(WING, MODES)
    loaded = aj.flutter(WING, MODES, loads=aj.StaticLoads())
    assert loaded.status == aj.Status.FOUND
    assert float(loaded.speed) == pytest.approx(float(straight.speed), rel=1e-12)
    assert float(loaded.frequency) == pytest.approx(float(straight.frequency), rel=1e-10)
    np.testing.assert_array_equal(np.asarray(loaded.static_tip), 0.0)


def test_zero_loads_eigenvalues_are_the_straight_wing_and_its_lag_modes():
    speeds = jnp.array([20.0, 60.0, 100.0])
    straight = np.asarray(aj.eigenvalues(WING, speeds, MODES, track=False).values)
    loaded = np.asarray(aj.eigenvalues(WING, speeds, MODES, track=False,
                                       loads=aj.StaticLoads()).values)
    assert loaded.shape == (3, 2 * 8)
    for s in range(3):  # every flap–torsion eigenvalue is among the full system's
        distance = np.abs(straight[s][:, None] - loaded[s][None, :]).min(axis=1)
        assert distance.max() < 1e-9 * np.abs(straight[s]).max()


@pytest.mark.slow  # moved out of the 5-minute default tier (~64 s there)
def test_small_loads_change_the_flutter_speed_quadratically():
    """U_F(α₀) − U_F(0) ∝ α₀² (the straight wing is symmetric in α₀ to second order):
    doubling a small root angle quadruples the change, and −α₀ changes it alike."""
    u0 = float(aj.flutter(WING, MODES).speed)
    a = np.radians(0.01)
    d1, d2 = float(_speed(a)) - u0, float(_speed(2 * a)) - u0
    assert d1 > 0
    assert d2 / d1 == pytest.approx(4.0, rel=0.02)
    assert abs(float(_speed(-a)) - u0 - d1) < 0.02 * abs(d1)


@pytest.mark.slow
def test_second_derivative_in_the_root_angle_matches_finite_differences():
    """d²U_F/dα₀² at 0.01° by forward over forward mode (both implicit functions twice)
    against the second difference of U_F (≈ 80 s of compilation)."""
    u0 = float(aj.flutter(WING, MODES).speed)
    a = np.radians(0.01)
    second = float(jax.jacfwd(jax.jacfwd(_speed))(jnp.asarray(a)))
    fd = (float(_speed(2 * a)) - 2 * float(_speed(a)) + u0) / a**2
    assert second == pytest.approx(fd, rel=0.02)


def _check_root_angle_and_gj_gradient(aero, rel):
    """dU_F/dα₀ and dU_F/dGJ at 0.2° by ``jax.grad`` against central differences
    (h = 1e-6 rad: the speed is strongly curved in α₀; 1e-7 GJ)."""
    def f(p):
        return _speed(p[0], WING.replace(gj=p[1]), aero=aero)

    p = jnp.array([np.radians(0.2), float(WING.gj)])
    exact = np.asarray(jax.grad(f)(p))
    for i, h in enumerate([1e-6, 1e-7 * float(WING.gj)]):
        step = np.zeros(2)
        step[i] = h
        fd = (float(f(p + step)) - float(f(p - step))) / (2 * h)
        assert exact[i] == pytest.approx(fd, rel=rel), i


@pytest.mark.slow  # moved out of the 5-minute default tier (~79 s there)
def test_flutter_speed_gradient_matches_finite_differences():
    """Through the equilibrium and the stability condition (quasi-steady)."""
    _check_root_angle_and_gj_gradient("quasi_steady", rel=1e-5)


@pytest.mark.slow  # moved out of the 5-minute default tier (~112 s there)
def test_vmap_over_root_angles_and_the_static_tip_at_flutter():
    angles = jnp.radians(jnp.array([0.0, 0.1, 0.2]))
    r = jax.vmap(lambda a: aj.flutter(WING, MODES, loads=aj.StaticLoads(root_angle=a)))(
        angles)
    assert (np.asarray(r.status) == aj.Status.FOUND).all()
    speeds = np.asarray(r.speed)
    assert speeds[0] == pytest.approx(float(aj.flutter(WING, MODES).speed), rel=1e-12)
    for i, a in enumerate(angles):  # the static tip at U_F is the equilibrium there
        e = aj.equilibrium(WING, speeds[i], MODES, aj.StaticLoads(root_angle=a))
        np.testing.assert_allclose(np.asarray(r.static_tip[i]), np.asarray(e.tip),
                                   rtol=1e-8, atol=1e-15)
    assert float(r.static_tip_deflection[2]) > float(r.static_tip_deflection[1]) > 0


@pytest.mark.slow  # moved out of the 5-minute default tier (~53 s there)
def test_load_sweep_is_flutter_point_by_point():
    angles = np.radians([0.0, 0.1])
    result, static = aj.load_sweep(WING, {"root_angle": angles}, MODES)
    assert result.names == ("root_angle",)
    for i, a in enumerate(angles):
        r = aj.flutter(WING, MODES, loads=aj.StaticLoads(root_angle=a))
        assert float(result.speed[i]) == float(r.speed)
        assert static["static_tip_deflection_m"][i] == pytest.approx(
            float(r.static_tip_deflection), rel=1e-12, abs=1e-15)
    # a wing parameter swept with the load: each point is that wing under that load
    gj = float(WING.gj)
    mixed, _ = aj.load_sweep(WING, {"root_angle": angles[1:], "gj": [gj, 1.05 * gj]}, MODES)
    assert mixed.names == ("root_angle", "gj") and mixed.speed.shape == (1, 2)
    stiffer = aj.flutter(WING.replace(gj=1.05 * gj), MODES,
                         loads=aj.StaticLoads(root_angle=angles[1]))
    assert float(mixed.speed[0, 1]) == pytest.approx(float(stiffer.speed), rel=1e-12)
    assert float(mixed.speed[0, 0]) == pytest.approx(float(result.speed[1]), rel=1e-12)
    with pytest.raises(aj.AerojaxInputError, match="grid field 'mu' is not allowed"):
        aj.load_sweep(WING, {"mu": [1.0]}, MODES)


@pytest.mark.slow  # moved out of the 5-minute default tier (~17 s there)
def test_a_lost_equilibrium_is_not_a_flutter_speed():
    """At 2° the equilibrium folds near 93 m/s, below the crossing: not certified."""
    r = aj.flutter(WING, MODES, loads=aj.StaticLoads(root_angle=np.radians(2.0)))
    assert r.status == aj.Status.NOT_CONVERGED
    assert not np.isfinite(float(r.speed))


@pytest.mark.slow  # moved out of the 5-minute default tier (~164 s there)
def test_theodorsen_about_the_deformed_wing():
    """Theodorsen's C(k) about the equilibrium (the deformed Wagner crossing continued to
    the matched point): zero loads give the straight wing's p-k answer exactly; at 0.2°
    the speed is found, close to the deformed Wagner model's (R.T. Jones' approximation of
    the same C(k)), with the equilibrium's static tip."""
    straight = aj.flutter(WING, MODES, aero="theodorsen")
    zero = aj.flutter(WING, MODES, aero="theodorsen", loads=aj.StaticLoads())
    assert zero.status == aj.Status.FOUND
    assert float(zero.speed) == pytest.approx(float(straight.speed), rel=1e-12)
    assert float(zero.frequency) == pytest.approx(float(straight.frequency), rel=1e-12)
    loads = aj.StaticLoads(root_angle=np.radians(0.2))
    r = aj.flutter(WING, MODES, aero="theodorsen", loads=loads)
    wagner = aj.flutter(WING, MODES, aero="wagner", loads=loads)
    assert r.status == aj.Status.FOUND and wagner.status == aj.Status.FOUND
    assert float(r.speed) < float(straight.speed)  # the deformed wing flutters earlier
    assert float(r.speed) == pytest.approx(float(wagner.speed), rel=5e-3)
    e = aj.equilibrium(WING, float(r.speed), MODES, loads)
    np.testing.assert_allclose(np.asarray(r.static_tip), np.asarray(e.tip), rtol=1e-8)


@pytest.mark.slow
def test_theodorsen_deformed_march_gradient_and_vmap():
    """The p-k march (method="grid") certifies the same matched point; dU_F/dα₀ and dU_F/dGJ
    through the equilibrium and the matched-point equations against central differences;
    vmap over root angles (≈ 3 min of compilation)."""
    a0 = np.radians(0.2)
    auto = aj.flutter(WING, MODES, aero="theodorsen", loads=aj.StaticLoads(root_angle=a0))
    march = aj.flutter(WING, MODES, aero="theodorsen", loads=aj.StaticLoads(root_angle=a0),
                       method="grid")
    assert march.status == aj.Status.FOUND
    assert float(march.speed) == pytest.approx(float(auto.speed), rel=1e-10)
    _check_root_angle_and_gj_gradient("theodorsen", rel=1e-6)
    angles = jnp.radians(jnp.array([0.0, 0.2]))
    batch = jax.vmap(lambda a: aj.flutter(WING, MODES, aero="theodorsen",
                                          loads=aj.StaticLoads(root_angle=a)))(angles)
    np.testing.assert_allclose(np.asarray(batch.speed),
                               [float(aj.flutter(WING, MODES, aero="theodorsen").speed),
                                float(auto.speed)], rtol=1e-10)


@pytest.mark.slow
def test_theodorsen_eigenvalues_about_the_deformed_wing():
    """The p-k roots of the loaded wing on all coordinates: at zero load the straight
    wing's p-k roots and its lag modes; under load they follow the deformed Wagner model's
    oscillatory roots (Jones' approximation of the same C(k)) to a few per cent, where they
    are lightly damped (p-k's damping has its meaning only near Re p = 0)."""
    speeds = jnp.array([20.0, 60.0, 100.0])
    straight = np.asarray(aj.eigenvalues(WING, speeds, MODES, aero="theodorsen").values)
    zero = np.asarray(aj.eigenvalues(WING, speeds, MODES, aero="theodorsen",
                                     loads=aj.StaticLoads()).values)
    assert zero.shape == (3, 8)
    for s in range(3):
        distance = np.abs(straight[s][:, None] - zero[s][None, :]).min(axis=1)
        assert distance.max() < 1e-9 * np.abs(straight[s]).max()
    loads = aj.StaticLoads(root_angle=np.radians(0.2))
    pk = np.asarray(aj.eigenvalues(WING, speeds, MODES, aero="theodorsen", loads=loads).values)
    wagner = np.asarray(aj.eigenvalues(WING, speeds, MODES, aero="wagner", loads=loads,
                                       track=False).values)
    for s in range(3):
        oscillatory = wagner[s][wagner[s].imag > 1.0]
        light = pk[s][np.abs(pk[s].real) < 0.05 * np.abs(pk[s])]
        assert light.size >= 6
        distance = np.abs(light[:, None] - oscillatory[None, :]).min(axis=1)
        assert (distance < 0.03 * np.abs(light)).all(), s


def test_loads_are_refused_where_they_cannot_apply():
    with pytest.raises(aj.AerojaxInputError, match="method = 'routh' is not allowed with"):
        aj.flutter(WING, MODES, method="routh", loads=aj.StaticLoads())
    with pytest.raises(aj.AerojaxInputError, match="loads = 3 is not allowed"):
        aj.flutter(WING, MODES, loads=3)


@pytest.mark.slow  # moved out of the 5-minute default tier (~63 s there)
def test_an_uncoupled_undamped_mode_is_not_a_flutter_crossing():
    """det Z(U, iω) = 0 holds at every U on the line ω = ω_lag of an undamped lag mode that
    no load couples (zero loads, no lag damping): the matched-point certificate's crossing
    rate Re dp/dU is 0 there to rounding, and clearly positive at the real flutter point."""
    from aerojax.aero.models import Theodorsen
    from aerojax.linear.pk import TRANSVERSAL, crossing_rate
    from aerojax.model.assembly import Modes
    from aerojax.static.loaded import LoadedWing, frequency_system

    modes = Modes(*MODES)
    wing = WING.replace(c_lag=0.0).prepared(modes)
    loaded = frequency_system(LoadedWing(wing, aj.StaticLoads()), modes)
    structure = wing.structural_system(modes)
    lag = slice(modes.linear, modes.total)
    omega_lag = np.sqrt(np.linalg.eigvals(np.linalg.solve(
        np.asarray(structure.mass)[lag, lag], np.asarray(structure.stiffness)[lag, lag])).real)
    for u in (60.0, 120.0):
        for w in omega_lag:
            rate = float(crossing_rate(loaded, Theodorsen(), jnp.array([u, w])))
            assert abs(rate * u / w) < 1e-3 * TRANSVERSAL
    flutter = aj.flutter(WING.replace(c_lag=0.0), MODES, aero="theodorsen")
    y = jnp.array([float(flutter.speed), float(flutter.frequency)])
    assert float(crossing_rate(loaded, Theodorsen(), y)) * y[0] / y[1] > 0.1


@pytest.mark.slow
def test_pazy_theodorsen_march_at_zero_load_is_the_straight_wing():
    """The Pazy wing has undamped lag modes on the axis at zero load: the p-k march of the
    loaded wing must follow the branch that crossed (not a lag mode, whose frequency
    solves det Z at any speed) and land on the straight wing's matched point (≈ 2 min)."""
    pazy, modes = aj.pazy_wing(), (8, 4, 2)
    options = dict(aero="theodorsen", u_max=120.0, n_grid=96)
    straight = aj.flutter(pazy, modes, **options)
    march = aj.flutter(pazy, modes, method="grid", loads=aj.StaticLoads(), **options)
    assert march.status == aj.Status.FOUND
    assert float(march.speed) == pytest.approx(float(straight.speed), rel=1e-10)
    assert float(march.frequency) == pytest.approx(float(straight.frequency), rel=1e-10)
