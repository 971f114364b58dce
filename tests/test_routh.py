"""The Routh–Hurwitz flutter search (aerojax/linear/routh.py) against eigenvalues and against the
eigenvalue grid search it replaces."""

import itertools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax.aero.unsteady import block_sizes, speed_degree
from aerojax.linear import routh
from aerojax.linear.boundary import divergence_margin, static_stiffness
from aerojax.linear.state_space import linear_state_matrix, linear_system
from aerojax.model.assembly import check_modes

MODES = check_modes((4, 2, 2))


def _wing(**changes):
    return aj.as_wing(aj.paper_wing_parameters(1).replace(name="routh", **changes))


def test_characteristic_polynomial_matches_eigenvalues():
    rng = np.random.default_rng(0)
    for n in (2, 5, 12):
        a = rng.normal(size=(n, n))
        ours = np.asarray(routh.characteristic_polynomial(jnp.asarray(a)))
        ref = np.real(np.poly(np.linalg.eigvals(a)))
        np.testing.assert_allclose(ours, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())


def test_characteristic_polynomial_of_the_wing_companion():
    """The balanced companion of case 1 (zero blocks: Householder pivots of sign 0)."""
    wing = _wing()
    for u in (1.0, 100.0, 300.0):
        a = np.asarray(linear_state_matrix(wing, u, MODES))
        r = 473.0
        d = np.r_[np.ones(6), np.full(6, 1 / r)]
        balanced = a * (d[:, None] / d[None, :]) / r
        ours = np.asarray(routh.characteristic_polynomial(jnp.asarray(balanced)))
        ref = np.real(np.poly(np.linalg.eigvals(balanced)))
        np.testing.assert_allclose(ours, ref, rtol=1e-11)


def _hurwitz_sign_from_roots(roots):
    """sign of Δ_{n−1} = (−1)^{n(n−1)/2} ∏_{i<j}(λ_i + λ_j) (Orlando's formula, monic)."""
    n = len(roots)
    prod = np.prod([roots[i] + roots[j] for i, j in itertools.combinations(range(n), 2)])
    return (-1) ** (n * (n - 1) // 2) * np.sign(prod.real)


@pytest.mark.parametrize("seed", range(6))
def test_routh_margin_sign_is_orlandos_product(seed):
    rng = np.random.default_rng(seed)
    # complex pairs with mixed damping signs plus two real roots
    sigma = rng.normal(scale=0.3, size=4)
    omega = rng.uniform(0.5, 3.0, size=4)
    roots = np.r_[sigma + 1j * omega, sigma - 1j * omega, -rng.uniform(0.1, 2, size=2)]
    h, _ = routh.routh_margin(jnp.asarray(np.real(np.poly(roots))))
    assert np.sign(float(h)) == _hurwitz_sign_from_roots(roots)


def test_routh_margin_positive_iff_stable_and_auxiliary_frequency():
    stable = np.r_[-0.1 + 2j, -0.1 - 2j, -0.3 + 1j, -0.3 - 1j, -1.0]
    assert float(routh.routh_margin(jnp.asarray(np.real(np.poly(stable))))[0]) > 0
    # a pair exactly on the axis at ±1.7i: h = 0 and the auxiliary row gives ω² = 1.7²
    on_axis = np.r_[1.7j, -1.7j, -0.3 + 1j, -0.3 - 1j, -1.0]
    h, omega2 = routh.routh_margin(jnp.asarray(np.real(np.poly(on_axis))))
    assert abs(float(h)) < 1e-12
    np.testing.assert_allclose(float(omega2), 1.7 ** 2, rtol=1e-12)
    # a real pair ±0.8 (after divergence): h = 0 too, but ω² < 0 — not flutter
    real_pair = np.r_[0.8, -0.8, -0.3 + 1j, -0.3 - 1j, -1.0]
    h, omega2 = routh.routh_margin(jnp.asarray(np.real(np.poly(real_pair))))
    assert abs(float(h)) < 1e-12
    np.testing.assert_allclose(float(omega2), -0.8 ** 2, rtol=1e-12)


def test_speed_polynomial_is_exact_between_nodes():
    """The coefficients are polynomials in U of degree ≤ n_w + 2n_θ: the Chebyshev fit
    through that many + 1 nodes (what the search uses) reproduces the characteristic
    polynomial at any other speed."""
    wing = _wing(mu=30.0, a_h=0.2)
    u_max = 2 * float(wing.reference_speed())
    coeffs, r = routh.speed_polynomial(linear_system, wing, MODES, u_max,
                                       degree=speed_degree(wing, MODES))
    assert coeffs.shape == (4 + 2 * 2 + 1, 13)
    d = np.r_[np.ones(6), np.full(6, 1 / float(r))]
    for u in (3.3, 77.7, 0.93 * u_max):
        fitted = np.asarray(routh._clenshaw(coeffs, 2 * u / u_max - 1))
        a = np.asarray(linear_state_matrix(wing, u, MODES)) * (d[:, None] / d[None, :]) / float(r)
        np.testing.assert_allclose(fitted, np.real(np.poly(np.linalg.eigvals(a))), rtol=1e-10)


@pytest.mark.parametrize("model, modes", [
    (_wing(mu=30.0, a_h=0.2), MODES),
    (_wing(mu=55.0, a_h=-0.4, x_alpha=0.4), check_modes((3, 3, 1))),
    (aj.hodges_pierce_section(), MODES),
])
@pytest.mark.slow  # moved out of the 5-minute default tier (~16 s there)
def test_speed_degree_bounds_the_polynomial(model, modes):
    """U² enters K only in the pitch columns (docs/theory.md §5.1): flap columns of K(U) − K(0)
    are exactly zero, and the degree-n fit's Chebyshev coefficients above
    ``speed_degree`` vanish, so the shorter fit is the same polynomial."""
    n_w = block_sizes(model, modes)[0]
    k_aero = linear_system(model, 1.0, modes).stiffness - linear_system(model, 0.0, modes).stiffness
    assert np.all(np.asarray(k_aero)[:, :n_w] == 0.0)
    assert np.any(np.asarray(k_aero)[:, n_w:] != 0.0)
    u_max = 2 * float(model.reference_speed())
    full, _ = routh.speed_polynomial(linear_system, model, modes, u_max)
    degree = speed_degree(model, modes)
    short, _ = routh.speed_polynomial(linear_system, model, modes, u_max, degree=degree)
    scale = np.max(np.abs(np.asarray(full)), axis=0)
    assert full.shape[0] == 2 * sum(block_sizes(model, modes)) + 1 > degree + 1
    assert np.all(np.abs(np.asarray(full)[degree + 1:]) < 1e-11 * scale)
    np.testing.assert_allclose(np.asarray(short), np.asarray(full)[:degree + 1],
                               atol=1e-11 * float(np.max(scale)))


@pytest.mark.parametrize("case", [1, 2])
@pytest.mark.parametrize("modes", [(2, 1, 1), (4, 2, 2), (6, 3, 1)])
@pytest.mark.slow  # moved out of the 5-minute default tier (~34 s there)
def test_routh_equals_grid_search_on_the_paper_wings(case, modes):
    wing = aj.paper_wing(case)
    fast = aj.flutter(wing, modes, method="routh")
    grid = aj.flutter(wing, modes, method="grid")
    assert int(fast.status) == int(grid.status) == 0
    np.testing.assert_allclose(float(fast.speed), float(grid.speed), rtol=1e-10)
    np.testing.assert_allclose(float(fast.frequency), float(grid.frequency), rtol=1e-9)


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
def test_narrow_hump_is_found_where_the_grid_steps_over_it():
    """Case 1 with μ = 56, a_h = −0.05 (a Fig. 33(a) point): a branch crosses at
    86.70 m/s, returns below the axis and crosses again near 99 m/s, between two of 36
    sample speeds; the Routh search (cubic Hermite dip detection, resampling) and the
    eigenvalue grid (resampling where a branch peaks below zero) find it, as a 1600-point
    grid does."""
    wing = aj.paper_wing_parameters(1).replace(name="hump", mu=56.0, a_h=-0.05)
    dense = float(aj.flutter(wing, n_grid=1600, method="grid").speed)
    # the hump is real and hides between the 36 speeds: no sample below 1.05 U_F is
    # unstable, so a plain first sign change would return the later crossing
    from aerojax.linear.boundary import grid_speeds
    speeds = np.asarray(grid_speeds(aj.as_wing(wing), float(aj.flutter(wing).u_max), 36))
    for u in speeds[speeds < 1.05 * dense]:
        lam = np.linalg.eigvals(np.asarray(linear_state_matrix(aj.as_wing(wing), u, MODES)))
        assert np.max(lam.real[lam.imag > 0]) <= 0
    for method in ("routh", "grid"):  # the Routh dips and the grid's peak resampling
        fast = aj.flutter(wing, n_grid=36, method=method)
        assert int(fast.status) == 0
        np.testing.assert_allclose(float(fast.speed), dense, rtol=1e-10)
    lam = np.linalg.eigvals(np.asarray(linear_state_matrix(aj.as_wing(wing), 0.99 * dense, MODES)))
    assert np.max(lam.real[lam.imag > 0]) < 0  # stable just below: it is the first crossing


@pytest.mark.slow  # moved out of the 5-minute default tier (~22 s there)
def test_statuses_not_found_and_unstable_at_start():
    wing = aj.paper_wing(1)
    below = aj.flutter(wing, u_max=90.0, method="routh")
    assert int(below.status) == int(aj.Status.NOT_FOUND) and np.isinf(float(below.speed))
    # undamped structure, elastic axis aft of mid-chord, centre of mass on it:
    # quasi-steady pitch damping is negative at any U > 0, so the wing is unstable from
    # the lowest searched speed, START·U_ref, on
    still = aj.paper_wing_parameters(1).replace(zeta_torsion=0.0, zeta_flap=0.0, a_h=0.3,
                                                x_alpha=0.0, pitch_rate_moment=False)
    lam = np.linalg.eigvals(np.asarray(linear_state_matrix(
        aj.as_wing(still), routh.START * float(aj.as_wing(still).reference_speed()), MODES)))
    assert np.max(lam.real[lam.imag > 0]) > 0
    for method in ("routh", "grid"):
        assert int(aj.flutter(still, method=method).status) == int(aj.Status.UNSTABLE_AT_START)


@pytest.mark.parametrize("u_max", [1e3, 1e4, 2e4, 1.1e5, 1e6])
def test_answers_do_not_depend_on_u_max(u_max):
    """Case 1 (U_F = 102.3, U_D = 205.3 m/s): any u_max above the answer gives the same
    speeds to 1e-10 (the search starts at START·U_ref and fits one interval at a time)."""
    wing = aj.paper_wing(1)
    ref_f, ref_d = aj.flutter(wing), aj.divergence(wing)
    far_f, far_d = aj.flutter(wing, u_max=u_max), aj.divergence(wing, u_max=u_max)
    assert int(far_f.status) == int(far_d.status) == 0
    np.testing.assert_allclose(float(far_f.speed), float(ref_f.speed), rtol=1e-10)
    np.testing.assert_allclose(float(far_f.frequency), float(ref_f.frequency), rtol=1e-9)
    np.testing.assert_allclose(float(far_d.speed), float(ref_d.speed), rtol=1e-10)


def test_typical_section_routh_equals_grid():
    section = aj.hodges_pierce_section()
    fast, grid = aj.flutter(section, method="routh"), aj.flutter(section, method="grid")
    np.testing.assert_allclose(float(fast.speed), float(grid.speed), rtol=1e-10)


def test_divergence_polynomial_equals_the_determinant():
    wing = _wing(mu=35.0, a_h=0.3)
    margin = routh.divergence_polynomial(static_stiffness, wing, MODES, 400.0)
    for u in (10.0, 150.0, 390.0):
        np.testing.assert_allclose(float(margin(u)),
                                   float(divergence_margin(wing, u, MODES)), rtol=1e-10,
                                   atol=1e-13)


def test_method_validation():
    wing = aj.paper_wing(1)
    with pytest.raises(aj.AerojaxInputError, match="method = 'bogus'"):
        aj.flutter(wing, method="bogus")
    with pytest.raises(aj.AerojaxInputError, match="method = 'routh' is not allowed with aero"):
        aj.flutter(wing, method="routh", aero="wagner")


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_routh_search_vmaps_over_wings():
    base = aj.paper_wing_parameters(1).replace(name="vm")
    mus = jnp.array([25.0, 40.0, 55.0])
    batched = jax.jit(jax.vmap(lambda m: aj.flutter(base.replace(mu=m)).speed))(mus)
    for m, s in zip(mus, batched):
        np.testing.assert_allclose(float(s), float(aj.flutter(base.replace(mu=m)).speed),
                                   rtol=1e-11)


def test_dense_solve_matches_numpy():
    from aerojax.core.dense import solve, spd_inverse

    rng = np.random.default_rng(3)
    for n in (1, 4, 13):
        a = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
        b = rng.normal(size=n)
        np.testing.assert_allclose(np.asarray(solve(jnp.asarray(a), jnp.asarray(b))),
                                   np.linalg.solve(a, b), rtol=1e-11, atol=1e-12)
        m = rng.normal(size=(n, n))
        spd = m @ m.T + n * np.eye(n)
        np.testing.assert_allclose(np.asarray(spd_inverse(jnp.asarray(spd))),
                                   np.linalg.inv(spd), rtol=1e-11, atol=1e-13)


def test_eigenpair_near_equals_lapack_eigenpair_and_its_derivative():
    from aerojax.core.implicit import eigenpair, eigenpair_near
    from aerojax.linear.boundary import critical_index

    a = linear_state_matrix(aj.as_wing(aj.paper_wing(1)), 102.3, MODES)
    lam, x = eigenpair(critical_index, a)
    lam2, x2 = eigenpair_near(a, 1j * lam.imag)
    np.testing.assert_allclose(complex(lam2), complex(lam), rtol=1e-12)
    np.testing.assert_allclose(np.asarray(x2), np.asarray(x), atol=1e-12)
    da = jnp.asarray(np.random.default_rng(0).normal(size=a.shape))
    ref = jax.jvp(lambda m: eigenpair(critical_index, m), (a,), (da,))[1]
    ours = jax.jvp(lambda m: eigenpair_near(m, 1j * lam.imag), (a,), (da,))[1]
    np.testing.assert_allclose(complex(ours[0]), complex(ref[0]), rtol=1e-10)
    np.testing.assert_allclose(np.asarray(ours[1]), np.asarray(ref[1]), atol=1e-9)
    # reverse mode through the pure-JAX solve (linear in the tangent)
    g = jax.grad(lambda m: eigenpair_near(m, 1j * lam.imag)[0].real)(a)
    g_ref = jax.grad(lambda m: eigenpair(critical_index, m)[0].real)(a)
    np.testing.assert_allclose(np.asarray(g), np.asarray(g_ref), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("mu", [39.0, 43.0])
def test_hump_between_samples_whose_cubic_stays_positive(mu):
    """Case 1 with a_h = 0 (Fig. 33(a) points): a branch is unstable on 72.9–77.4 m/s,
    inside one sample interval whose Hermite cubic of h stays just positive (h ≈ 1 at its
    right end, ~90 at its left): the interval is resampled because the cubic comes near
    zero, and the search returns the first crossing, as a 4000-speed grid does (it once
    returned the second one, 78.8 m/s)."""
    wing = aj.paper_wing_parameters(1).replace(name="hump2", mu=mu, a_h=0.0)
    dense = aj.flutter(wing, n_grid=4000, method="grid")
    fast = aj.flutter(wing, method="routh")
    assert int(fast.status) == int(dense.status) == 0
    np.testing.assert_allclose(float(fast.speed), float(dense.speed), rtol=1e-10)
