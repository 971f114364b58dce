"""Unsteady aerodynamics: exact Theodorsen C(k), the Wagner/Jones state-space model, the
p-k search and its derivatives, the typical section (docs/theory.md §5, §8)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.special as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import aerojax
from aerojax.aero.quasi_steady import assemble
from aerojax.aero.theodorsen import bessel_j0_j1_y0_y1, jones_approximation, theodorsen
from aerojax.aero.unsteady import split_system
from aerojax.aero.wagner import wagner_state_matrix
from aerojax.linear.pk import pk_result
from aerojax.model.assembly import Modes, state_matrix
from aerojax.model.typical_section import TypicalSection, typical_section

SECTION_MODES = Modes(1, 1, 1)


def hodges_pierce(**changes):
    params = dict(mu=20.0, a_h=-0.2, x_alpha=0.1, r_alpha=np.sqrt(6 / 25), frequency_ratio=0.4)
    params.update(changes)
    return typical_section(**params)


# --- Theodorsen's function ----------------------------------------------------------
X = np.concatenate([np.logspace(-7, 3, 700), [24.999999, 25.0, 25.000001]])


@pytest.mark.parametrize("index, reference", [(0, sp.j0), (1, sp.j1), (2, sp.y0), (3, sp.y1)])
def test_bessel_functions_match_scipy(index, reference):
    x = X[X <= 25.0]  # the range the interpolant of C(k) is built on
    value = bessel_j0_j1_y0_y1(x)[index]
    ref = reference(x)
    # relative to the envelope √(2/πx) of the oscillating functions (absolute near zeros)
    scale = np.maximum(np.abs(ref), np.sqrt(2 / (np.pi * x)))
    assert np.max(np.abs(value - ref) / scale) < 1e-14


def test_theodorsen_matches_scipy_hankel_functions():
    h0, h1 = sp.hankel2(0, X), sp.hankel2(1, X)
    ref = h1 / (h1 + 1j * h0)
    value = np.asarray(jax.jit(theodorsen)(X))
    assert np.max(np.abs(value - ref)) < 1e-14


def test_theodorsen_interpolant_matches_scipy_between_its_nodes():
    # random points inside every piece of the Chebyshev interpolant, its derivative too
    k = np.exp(np.random.default_rng(5).uniform(np.log(1e-14), np.log(25.0), 4000))
    h0, h1 = sp.hankel2(0, k), sp.hankel2(1, k)
    assert np.max(np.abs(np.asarray(jax.jit(theodorsen)(k)) - h1 / (h1 + 1j * h0))) < 1e-14
    kd = np.exp(np.linspace(np.log(1e-3), np.log(24.0), 40))  # (smaller: FD noise)
    slope = jax.vmap(jax.jacfwd(theodorsen))(kd)
    step = 1e-5 * kd
    hp0, hp1 = sp.hankel2(0, kd + step), sp.hankel2(1, kd + step)
    hm0, hm1 = sp.hankel2(0, kd - step), sp.hankel2(1, kd - step)
    fd = (hp1 / (hp1 + 1j * hp0) - hm1 / (hm1 + 1j * hm0)) / (2 * step)
    assert np.max(np.abs(np.asarray(slope) - fd) / np.maximum(np.abs(fd), 1.0)) < 1e-7


def test_continued_theodorsen_matches_scipy_on_the_real_axis():
    from aerojax.aero.theodorsen import theodorsen_laplace

    s = np.concatenate([np.exp(np.random.default_rng(6).uniform(np.log(1e-14), np.log(1e3),
                                                               3000)), [25.0, 25.000001]])
    k0, k1 = sp.kve(0, s), sp.kve(1, s)
    assert np.max(np.abs(np.asarray(jax.jit(theodorsen_laplace)(s)) - k1 / (k0 + k1))) < 1e-14
    assert float(theodorsen_laplace(0.0)) == 1.0


def test_both_axes_in_one_evaluation_match_scipy():
    """``deficiency_on``: Theodorsen's C(k) and its continuation to real s in one call (the
    root count's evaluator), against scipy on both axes, k and s across every piece and
    beyond the switch to the asymptotic series."""
    x = np.exp(np.random.default_rng(7).uniform(np.log(1e-14), np.log(1e3), 3000))
    real = np.arange(x.size) % 2 == 0
    h0, h1 = sp.hankel2(0, x), sp.hankel2(1, x)
    k0, k1 = sp.kve(0, x), sp.kve(1, x)
    want = np.where(real, k1 / (k0 + k1), h1 / (h1 + 1j * h0))
    got = jax.jit(aerojax.Theodorsen().deficiency_on)(x, real)
    assert np.max(np.abs(np.asarray(got) - want)) < 1e-14


def test_theodorsen_limits_and_sign():
    assert complex(theodorsen(0.0)) == 1.0
    assert abs(complex(theodorsen(1e6)) - 0.5) < 1e-6
    c = complex(theodorsen(0.1))
    assert 0.5 < c.real < 1 and c.imag < 0  # e^{+iωt}: lag, G < 0


def test_theodorsen_derivative_matches_finite_difference():
    for k in (0.05, 0.7, 30.0):
        h = 1e-6 * max(k, 1)
        for part in (jnp.real, jnp.imag):
            grad = jax.grad(lambda k: part(theodorsen(k)))(k)
            fd = (part(theodorsen(k + h)) - part(theodorsen(k - h))) / (2 * h)
            assert abs(grad - fd) < 1e-7


def test_jones_approximates_theodorsen():
    k = np.linspace(0.01, 2.0, 50)
    assert np.max(np.abs(jones_approximation(k) - theodorsen(k))) < 0.02


# --- the split into circulatory and noncirculatory parts -----------------------------
def test_split_with_unit_factor_is_the_quasi_steady_assembly():
    wing = aerojax.paper_wing(1)
    modes = Modes(4, 2, 2)
    split = split_system(wing, 90.0, modes)
    ref = assemble(wing, 90.0, modes, include_lag=False)
    for a, b in zip(split.with_factor(1.0), (ref.mass, ref.damping, ref.stiffness)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max())


def test_typical_section_is_a_one_strip_wing():
    """A wing with one flap and one torsion mode and mode integrals 1 would give the same
    aerodynamic matrices: check the quasi-steady section loads directly (docs/theory.md §5.1)."""
    sec = hodges_pierce()
    u = 1.3
    m, c, k = split_system(sec, u, SECTION_MODES).with_factor(1.0)
    b, a, rho = 1.0, -0.2, 1.0
    q = np.pi * rho
    s = sec.structural_system()
    np.testing.assert_allclose(
        m - s.mass, q * b**2 * np.array([[1, -b * a], [-b * a, b**2 * (1 / 8 + a**2)]]),
        atol=1e-14)
    np.testing.assert_allclose(
        k - s.stiffness, q * b * u**2 * np.array([[0, 2], [0, -2 * b * (a + 0.5)]]), atol=1e-14)
    np.testing.assert_allclose(
        c - s.damping,
        q * b * u * np.array([[2, 2 * b * (1 - a)],
                              [-2 * b * (a + 0.5), -2 * b**2 * a * (0.5 - a)]]),
        atol=1e-14)


# --- Wagner state space --------------------------------------------------------------
def test_wagner_eigenvalues_satisfy_jones_frequency_domain_equation():
    """Each eigenvalue s of the augmented model makes det(s²M + sC(𝒞) + K(𝒞)) vanish with
    𝒞 = 1 − Σψ_j s̄/(s̄+ε_j), s̄ = sb/U (Jones' C(k) continued to complex k = −is̄)."""
    wing = aerojax.paper_wing(1)
    modes = Modes(3, 2, 1)
    u = 80.0
    split = split_system(wing, u, modes)
    values = np.linalg.eigvals(np.asarray(wagner_state_matrix(split)))
    b = float(wing.semichord)
    structural = values[np.abs(values.imag) > 1.0]
    assert structural.size == 2 * modes.linear
    for s in structural:
        sb = s * b / u
        factor = 1 - sum(p * sb / (sb + e) for p, e in zip((0.165, 0.335), (0.0455, 0.3)))
        m, c, k = (np.asarray(x) for x in split.with_factor(factor))
        z = s**2 * m + s * c + k
        scale = np.linalg.det(np.asarray(split.stiffness))
        assert abs(np.linalg.det(z) / scale) < 1e-8


# --- p-k search, derivatives, jit/vmap ---------------------------------------------
@pytest.mark.parametrize("aero", ["quasi_steady", "wagner", "theodorsen"])
@pytest.mark.slow  # moved out of the 5-minute default tier (~60 s there)
def test_flutter_speed_gradient_matches_finite_difference(aero):
    def speed(mu):
        return pk_result(hodges_pierce(mu=mu), SECTION_MODES, aero, 9.0, 48, 1e-12).speed

    grad = jax.grad(speed)(20.0)
    h = 1e-4
    fd = (speed(20.0 + h) - speed(20.0 - h)) / (2 * h)
    assert np.isfinite(grad) and grad != 0
    assert abs(grad - fd) < 1e-6 * abs(fd)


@pytest.mark.slow  # ~25 s: compiling the second-order rule
def test_flutter_speed_second_derivative_matches_finite_difference_of_gradient():
    def speed(mu):
        return pk_result(hodges_pierce(mu=mu), SECTION_MODES, "theodorsen", 9.0, 48,
                         1e-12).speed

    hess = jax.hessian(speed)(20.0)
    h = 1e-3
    fd = (jax.grad(speed)(20.0 + h) - jax.grad(speed)(20.0 - h)) / (2 * h)
    assert abs(hess - fd) < 1e-6 * abs(fd)


@pytest.mark.slow  # moved out of the 5-minute default tier (~46 s there)
def test_pk_not_found_has_inf_speed_and_nan_derivative():
    def speed(mu):
        return pk_result(hodges_pierce(mu=mu), SECTION_MODES, "theodorsen", 1.0, 48,
                         1e-12).speed

    res = pk_result(hodges_pierce(), SECTION_MODES, "theodorsen", 1.0, 48, 1e-12)
    assert int(res.status) == aerojax.Status.NOT_FOUND
    assert np.isinf(res.speed) and np.isnan(res.frequency)
    assert np.isnan(jax.grad(speed)(20.0))


@pytest.mark.slow  # moved out of the 5-minute default tier (~13 s there)
def test_pk_vmaps_over_sections():
    mus = jnp.array([15.0, 20.0, 30.0])
    batch = jax.vmap(lambda mu: pk_result(hodges_pierce(mu=mu), SECTION_MODES, "theodorsen",
                                          9.0, 48, 1e-12))(mus)
    one = pk_result(hodges_pierce(mu=30.0), SECTION_MODES, "theodorsen", 9.0, 48, 1e-12)
    assert batch.speed.shape == (3,)
    assert abs(batch.speed[2] - one.speed) < 1e-9 * one.speed
    assert np.all(np.diff(np.asarray(batch.speed)) > 0)  # heavier section flutters later


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
def test_pk_quasi_steady_equals_state_space_flutter():
    wing = aerojax.paper_wing(1)
    ref = aerojax.flutter(wing, (4, 2, 2))
    res = pk_result(wing, Modes(4, 2, 2), "quasi_steady", ref.u_max, 48, 1e-12)
    assert abs(res.speed - ref.speed) < 1e-9 * ref.speed
    assert abs(res.frequency - ref.frequency) < 1e-9 * ref.frequency


# --- the typical section -----------------------------------------------------------
def test_typical_section_rejects_bad_input():
    with pytest.raises(aerojax.AerojaxInputError, match="mu"):
        typical_section(mu=-1.0, a_h=0.0, x_alpha=0.0, r_alpha=0.5, frequency_ratio=0.5)
    with pytest.raises(aerojax.AerojaxInputError, match="inertia"):
        TypicalSection(semichord=1.0, a_h=0.0, x_alpha=0.6, mass=1.0, inertia=0.25,
                       k_plunge=1.0, k_pitch=1.0)


def test_typical_section_frequencies_and_closed_form_divergence():
    sec = hodges_pierce()
    assert abs(sec.omega_torsion - 1.0) < 1e-15
    assert abs(sec.omega_plunge - 0.4) < 1e-15
    assert abs(sec.divergence_speed_closed_form - np.sqrt(8.0)) < 1e-12
    # the still-air, vacuum frequencies are the uncoupled ones when x_α = 0
    vac = hodges_pierce(x_alpha=0.0).replace(rho=0.0)
    lam = np.linalg.eigvals(np.asarray(state_matrix(vac.structural_system())))
    np.testing.assert_allclose(np.sort(lam.imag[lam.imag > 0]), [0.4, 1.0], rtol=1e-13)


@pytest.mark.parametrize("aero, count", [("quasi_steady", 4), ("wagner", 8), ("theodorsen", 2)])
@pytest.mark.slow  # moved out of the 5-minute default tier (~30 s there)
def test_eigenvalues_with_each_model_cross_zero_at_its_flutter_speed(aero, count):
    sec = hodges_pierce()
    flutter = pk_result(sec, SECTION_MODES, aero, 9.0, 48, 1e-12)
    speeds = jnp.array([0.5, 0.99, 1.0, 1.01]) * flutter.speed
    values = np.asarray(aerojax.eigenvalues(sec, speeds, aero=aero).values)
    assert values.shape == (4, count)
    oscillatory = np.where(values.imag > 1e-6, values.real, -np.inf).max(axis=1)
    assert oscillatory[0] < 0 and oscillatory[1] < 0 and oscillatory[3] > 0
    assert abs(oscillatory[2]) < 1e-8
    at_flutter = values[2][np.argmax(np.where(values[2].imag > 1e-6, values[2].real, -np.inf))]
    assert abs(at_flutter.imag - flutter.frequency) < 1e-7


def test_eigenvalues_rejects_unknown_aero():
    with pytest.raises(aerojax.AerojaxInputError, match="aero"):
        aerojax.eigenvalues(hodges_pierce(), [1.0], aero="vortex_lattice")


# --- Wagner time-domain model with the structural nonlinearity ----------------------
def test_wagner_rhs_linearization_is_the_full_state_matrix():
    from aerojax.aero.wagner import first_order_rhs, full_state_matrix

    wing, modes = aerojax.paper_wing(1), Modes(3, 2, 2)
    rhs, n_all = first_order_rhs(wing, 90.0, modes)
    y0 = jnp.zeros(2 * n_all + 2 * modes.linear)
    jac = jax.jacfwd(lambda y: rhs(0.0, y))(y0)
    a = full_state_matrix(wing, 90.0, modes)
    np.testing.assert_allclose(jac, a, rtol=0, atol=1e-12 * np.abs(a).max())
    # its eigenvalues: the flap–torsion Wagner model's and the (structural) lag modes'
    ft = np.linalg.eigvals(np.asarray(wagner_state_matrix(split_system(wing, 90.0, modes))))
    full = np.linalg.eigvals(np.asarray(a))
    for lam in ft:
        assert np.min(np.abs(full - lam)) < 1e-8 * max(abs(lam), 1)


def test_wagner_cubic_typical_section_has_a_bounded_lco_above_flutter():
    """Lee–Price–Wong section, cubic pitch β_α = 3: decay below U* = 6.2851, a bounded
    limit cycle above it whose amplitude grows like √(U − U*) (supercritical Hopf)."""
    import diffrax

    from aerojax.aero.wagner import first_order_rhs
    from aerojax.model.benchmark_wings import lee_price_wong_section

    sec = lee_price_wong_section(cubic_pitch=3.0)

    @jax.jit
    def pitch_amplitude(speed):
        rhs, _ = first_order_rhs(sec, speed, SECTION_MODES)
        sol = diffrax.diffeqsolve(
            diffrax.ODETerm(rhs), diffrax.Dopri8(), 0.0, 3000.0, None,
            jnp.zeros(8).at[1].set(0.05), saveat=diffrax.SaveAt(ts=jnp.linspace(2000, 3000, 801)),
            stepsize_controller=diffrax.PIDController(rtol=1e-9, atol=1e-12), max_steps=100_000)
        return jnp.max(jnp.abs(sol.ys[:, 1]))

    below, near, above = (float(pitch_amplitude(u)) for u in (6.0, 6.5, 7.0))
    assert below < 1e-6
    assert 0.05 < near < above < 1.0
    ratio = above / near
    expected = np.sqrt((7.0 - 6.2851) / (6.5 - 6.2851))
    assert abs(ratio / expected - 1) < 0.1


@pytest.mark.slow  # moved out of the 5-minute default tier (~47 s there)
def test_vg_comparison_figure_marks_each_models_flutter_speed():
    from aerojax.plots.unsteady import theodorsen_figure, vg_comparison_figure

    sec = hodges_pierce()
    speeds = jnp.linspace(0.05, 3.0, 12)
    models = ("quasi_steady", "theodorsen", "wagner")
    branches = {a: aerojax.eigenvalues(sec, speeds, aero=a) for a in models}
    results = {a: pk_result(sec, SECTION_MODES, a, 9.0, 48, 1e-12) for a in models}
    fig = vg_comparison_figure(branches, flutter=results, speed_unit="U*")
    axes = fig.axes
    assert len(axes) == 6
    for col, a in enumerate(models):
        top = axes[col]  # subplots(2, 3) orders the axes row by row
        assert len(top.lines) >= 2 + 1  # two oscillatory branches (+ zero line, flutter mark)
        marks = [ln.get_xdata()[0] for ln in top.lines if ln.get_linestyle() == "--"]
        assert any(abs(x - float(results[a].speed)) < 1e-9 for x in marks)
    k = np.linspace(0.01, 2, 20)
    fig = theodorsen_figure(k, theodorsen(k), jones_approximation(k))
    assert len(fig.axes[0].lines) == 4


@settings(max_examples=25, deadline=None)
@given(r_alpha=st.floats(0.05, 2.0), x_alpha=st.floats(-2.0, 2.0))
def test_typical_section_inertia_check_property(r_alpha, x_alpha):
    """Valid exactly when r_α² > x_α² (positive inertia about the centre of mass)."""
    if r_alpha**2 > x_alpha**2 * (1 + 1e-9):
        sec = typical_section(mu=10.0, a_h=0.0, x_alpha=x_alpha, r_alpha=r_alpha,
                              frequency_ratio=0.5)
        assert sec.inertia.dtype == jnp.float64
    elif r_alpha**2 < x_alpha**2 * (1 - 1e-9):
        with pytest.raises(aerojax.AerojaxInputError, match="inertia"):
            typical_section(mu=10.0, a_h=0.0, x_alpha=x_alpha, r_alpha=r_alpha,
                            frequency_ratio=0.5)


def test_float32_inputs_are_promoted():
    sec = typical_section(mu=np.float32(20.0), a_h=np.float32(-0.2), x_alpha=0.1,
                          r_alpha=np.float32(0.5), frequency_ratio=0.4)
    assert sec.mass.dtype == jnp.float64 and sec.a_h.dtype == jnp.float64
    assert theodorsen(np.float32(0.3)).dtype == jnp.complex128


# --- the public entry points with aero= ---------------------------------------------
@pytest.mark.parametrize("aero", ["quasi_steady", "wagner", "theodorsen"])
@pytest.mark.slow  # moved out of the 5-minute default tier (~20 s there)
def test_public_flutter_with_each_model(aero):
    sec = hodges_pierce()
    res = aerojax.flutter(sec, aero=aero)
    ref = pk_result(sec, SECTION_MODES, aero, float(res.u_max), 48, 1e-12)
    assert int(res.status) == aerojax.Status.FOUND
    assert abs(res.speed - ref.speed) < 1e-9 * ref.speed  # state space = p-k at Re p = 0
    assert abs(res.frequency - ref.frequency) < 1e-8 * ref.frequency
    assert abs(res.reduced_frequency - res.frequency * sec.semichord / res.speed) < 1e-14
    assert abs(ref.reduced_frequency - res.reduced_frequency) < 1e-8


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_wagner_state_space_flutter_derivatives_via_public_api():
    """aero="wagner" goes through the eigenvalue search and its implicit derivatives."""
    def speed(mu):
        return aerojax.flutter(hodges_pierce(mu=mu), aero="wagner").speed

    h = 1e-4
    fd = (speed(20.0 + h) - speed(20.0 - h)) / (2 * h)
    assert abs(jax.grad(speed)(20.0) - fd) < 1e-6 * abs(fd)
    ref = jax.grad(lambda mu: pk_result(hodges_pierce(mu=mu), SECTION_MODES, "wagner", 9.0,
                                        48, 1e-12).speed)(20.0)
    assert abs(jax.grad(speed)(20.0) - ref) < 1e-8 * abs(ref)


@pytest.mark.slow  # moved out of the 5-minute default tier (~51 s there)
def test_wing_flutter_gradient_with_theodorsen():
    wing = aerojax.goland_wing()

    def speed(gj):
        return aerojax.flutter(wing.replace(gj=gj), (3, 2, 1), aero="theodorsen").speed

    h = 1e-4 * 0.987e6
    fd = (speed(0.987e6 + h) - speed(0.987e6 - h)) / (2 * h)
    assert abs(jax.grad(speed)(0.987e6) - fd) < 1e-6 * abs(fd)


@pytest.mark.parametrize("aero", ["quasi_steady", "wagner", "theodorsen"])
def test_typical_section_divergence_is_the_closed_form(aero):
    sec = hodges_pierce()
    res = aerojax.divergence(sec, aero=aero)
    assert abs(res.speed / sec.divergence_speed_closed_form - 1) < 1e-9


def test_public_entry_points_reject_unknown_aero():
    for fn in (aerojax.flutter, aerojax.divergence):
        with pytest.raises(aerojax.AerojaxInputError, match="aero"):
            fn(hodges_pierce(), aero="doublet_lattice")


# --- time integration with Wagner aerodynamics (aerojax.simulate / aerojax.lco) --------
@pytest.mark.slow  # moved out of the 5-minute default tier (~17 s there)
def test_simulate_with_wagner_decays_and_grows_at_the_eigenvalue_rate():
    wing, modes = aerojax.paper_wing(1), (3, 2, 2)
    u_f = float(aerojax.flutter(wing, modes, aero="wagner").speed)
    for factor, t_end in ((0.95, 0.3), (1.005, 0.4)):
        speed = factor * u_f
        res = aerojax.simulate(wing, speed, modes, t_end=t_end, aero="wagner",
                               nonlinear=False, n_save=1201)
        assert int(res.status) == aerojax.ResponseStatus.COMPLETED
        assert res.y.shape[1] == 2 * 7 + 2 * 5  # (q, q̇) of 3-2-2 modes and 2×5 lag states
        lam = np.asarray(aerojax.eigenvalues(wing, [speed], modes, aero="wagner",
                                             track=False).values[0])
        rate = lam.real[lam.imag > 1.0].max()
        twist = np.abs(np.asarray(res.tip_twist))
        n = twist.size
        measured = np.log(twist[3 * n // 4:].max() / twist[n // 2: 3 * n // 4].max()) / (t_end / 4)
        assert np.sign(measured) == np.sign(rate) == np.sign(factor - 1)
        assert abs(measured / rate - 1) < 0.1


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
def test_lco_with_wagner_decays_below_flutter_and_rejects_theodorsen():
    wing, modes = aerojax.paper_wing(1), (3, 2, 2)
    u_f = float(aerojax.flutter(wing, modes, aero="wagner").speed)
    res = aerojax.lco(wing, 0.97 * u_f, modes, aero="wagner")
    assert int(res.status) == aerojax.LCOStatus.DECAYED
    with pytest.raises(aerojax.AerojaxInputError, match="theodorsen"):
        aerojax.lco(wing, u_f, modes, aero="theodorsen")
    with pytest.raises(aerojax.AerojaxInputError, match="theodorsen"):
        aerojax.simulate(wing, u_f, modes, t_end=0.1, aero="theodorsen")


@pytest.mark.parametrize("aero", ["wagner", "theodorsen"])
@pytest.mark.slow  # moved out of the 5-minute default tier (~68 s there)
def test_unsteady_answers_do_not_depend_on_u_max(aero):
    """Case 1: any u_max above the answer gives the same flutter point to 1e-10 (the
    eigenvalue grid starts at START·U_ref whatever u_max, and resamples its humps)."""
    wing = aerojax.paper_wing(1)
    ref = aerojax.flutter(wing, aero=aero)
    assert int(ref.status) == 0
    for u_max in (300.0, 1e5):
        far = aerojax.flutter(wing, aero=aero, u_max=u_max)
        assert int(far.status) == 0, u_max
        np.testing.assert_allclose(float(far.speed), float(ref.speed), rtol=1e-10)
        np.testing.assert_allclose(float(far.frequency), float(ref.frequency), rtol=1e-10)
