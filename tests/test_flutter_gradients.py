"""Exact derivatives of flutter speed/frequency and divergence speed (implicit function
theorem, :mod:`aerojax.core.implicit`) against central finite differences of the solver."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax import Status

MODES = (4, 2, 2)
RTOL = 1e-5  # the agreement bar for gradient vs central finite differences

#: NondimensionalWing fields that affect flutter, and the absolute FD step of each.
ND_FIELDS = {"mu": 1e-4, "a_h": 1e-6, "x_alpha": 1e-6, "r_alpha": 1e-6,
             "omega_flap": 1e-3, "omega_torsion": 1e-3, "chord": 1e-7,
             "zeta_flap": 1e-6, "zeta_torsion": 1e-6}
#: Wing (dimensional) fields, FD step relative to the value.
DIM_FIELDS = ("mass", "inertia", "ei_flap", "gj", "rho", "chord", "span", "a_h",
              "x_alpha", "c_flap", "c_torsion")


def _speed(w):
    return aj.flutter(w, MODES).speed


def _freq(w):
    return aj.flutter(w, MODES).frequency


def _div(w):
    return aj.divergence(w, MODES).speed


def _central(fun, wing, field, h):
    x = float(getattr(wing, field))
    return (float(fun(wing.replace(**{field: x + h}))) -
            float(fun(wing.replace(**{field: x - h})))) / (2 * h)


def _rel(a, b):
    return abs(a - b) / abs(b)


@pytest.fixture(scope="module", params=[1, 2], ids=["case1", "case2"])
def nd_wing(request):
    return aj.paper_wing_parameters(request.param).replace(name="grad")


@pytest.mark.parametrize("fun", [_speed, _freq], ids=["speed", "frequency"])
def test_flutter_gradient_nondimensional_matches_fd(nd_wing, fun):
    grad = jax.grad(fun)(nd_wing)
    for field, h in ND_FIELDS.items():
        fd = _central(fun, nd_wing, field, h)
        g = float(getattr(grad, field))
        if fun is _freq and field == "chord":  # ω_F = k U/b with U_F ∝ b: chord drops out
            assert abs(g) * float(nd_wing.chord) < 1e-10 * abs(float(fun(nd_wing)))
            assert abs(fd) * float(nd_wing.chord) < 1e-6 * abs(float(fun(nd_wing)))
        elif field.startswith("zeta"):  # small sensitivities: absolute scale of U_F
            assert abs(g - fd) <= RTOL * max(abs(fd), 1.0), (field, g, fd)
        else:
            assert _rel(g, fd) <= RTOL, (field, g, fd)


def test_flutter_speed_independent_of_density_and_span_at_fixed_mu_and_frequencies(nd_wing):
    """With μ and the frequencies held, every force scales with ρ, and the span drops out
    of the uniform strip model: U_F depends on neither, so both derivatives vanish to
    rounding. (The dimensional wing's ρ and L do matter; tested below.)"""
    g = jax.grad(_speed)(nd_wing)
    u = float(_speed(nd_wing))
    assert abs(float(g.rho)) * float(nd_wing.rho) < 1e-10 * u
    assert abs(float(g.span)) * float(nd_wing.span) < 1e-10 * u


def test_flutter_gradient_dimensional_matches_fd(nd_wing):
    wing = nd_wing.to_wing()
    grad = jax.grad(_speed)(wing)
    u = float(_speed(wing))
    for field in DIM_FIELDS:
        x = float(getattr(wing, field))
        h = 1e-6 * max(abs(x), 1e-2)
        fd = _central(_speed, wing, field, h)
        g = float(getattr(grad, field))
        # compare the sensitivity scaled to a unit relative change of the field
        assert abs(g - fd) * max(abs(x), 1e-2) <= RTOL * max(abs(fd) * abs(x), 1e-3 * u), \
            (field, g, fd)


def test_divergence_gradient_matches_fd_and_closed_form(nd_wing):
    grad = jax.grad(_div)(nd_wing)
    closed = jax.grad(lambda w: w.to_wing().divergence_speed_closed_form)(nd_wing)
    for field in ("mu", "a_h", "r_alpha", "omega_torsion", "chord"):
        fd = _central(_div, nd_wing, field, ND_FIELDS[field])
        g = float(getattr(grad, field))
        assert _rel(g, fd) <= RTOL, (field, g, fd)
        assert _rel(g, float(getattr(closed, field))) <= 1e-8, field
    # divergence of the strip model does not depend on x_α or the flap stiffness
    assert abs(float(grad.x_alpha)) < 1e-6 and abs(float(grad.omega_flap)) < 1e-6


def test_lag_parameters_have_exactly_zero_derivative(nd_wing):
    g = jax.grad(_speed)(nd_wing)
    assert float(g.omega_lag) == 0.0 and float(g.zeta_lag) == 0.0
    gd = jax.grad(_speed)(nd_wing.to_wing())
    assert float(gd.ei_lag) == 0.0 and float(gd.c_lag) == 0.0
    gf = jax.grad(_freq)(nd_wing)
    assert float(gf.omega_lag) == 0.0 and float(gf.zeta_lag) == 0.0


def _speed_of(nd):
    def f(p):
        return _speed(nd.replace(mu=p[0], a_h=p[1], x_alpha=p[2]))
    return f


@pytest.mark.slow  # moved out of the 5-minute default tier (~39 s there)
def test_hessian_matches_fd_of_gradient(nd_wing):
    f = _speed_of(nd_wing)
    p0 = jnp.array([nd_wing.mu, nd_wing.a_h, nd_wing.x_alpha])
    hess = np.asarray(jax.hessian(f)(p0))
    grad = jax.jit(jax.grad(f))
    steps = np.array([1e-3, 1e-4, 1e-4])
    fd = np.stack([(np.asarray(grad(p0.at[i].add(steps[i]))) -
                    np.asarray(grad(p0.at[i].add(-steps[i])))) / (2 * steps[i])
                   for i in range(3)])
    np.testing.assert_allclose(hess, hess.T, rtol=1e-9, atol=1e-12 * np.abs(hess).max())
    np.testing.assert_allclose(hess, fd, rtol=1e-5, atol=1e-6 * np.abs(hess).max())
    jf = np.asarray(jax.jacfwd(jax.jacfwd(f))(p0))
    np.testing.assert_allclose(jf, hess, rtol=1e-9, atol=1e-12 * np.abs(hess).max())


@pytest.mark.slow  # moved out of the 5-minute default tier (~12 s there)
def test_jacfwd_equals_jacrev():
    f = _speed_of(aj.paper_wing_parameters(1).replace(name="grad"))
    p0 = jnp.array([48.0, -0.3, 0.22])
    np.testing.assert_allclose(jax.jacfwd(f)(p0), jax.jacrev(f)(p0), rtol=1e-12)


@pytest.mark.slow  # moved out of the 5-minute default tier (~23 s there)
def test_gradient_composes_with_jit_and_vmap():
    base = aj.paper_wing_parameters(1).replace(name="grad")

    def f(mu, a_h):
        return _speed(base.replace(mu=mu, a_h=a_h))

    mus = jnp.array([30.0, 48.0, 55.0])
    ahs = jnp.array([-0.3, 0.0, 0.2])
    batched = jax.jit(jax.vmap(jax.grad(f, argnums=(0, 1))))(mus, ahs)
    for i in range(3):
        one = jax.grad(f, argnums=(0, 1))(mus[i], ahs[i])
        # the batched and the single search land within rtol = 1e-12 of the same root;
        # the gradient there agrees to a few times that
        np.testing.assert_allclose([batched[0][i], batched[1][i]], one, rtol=1e-10)
    # and vmap of value_and_grad inside jit with the speed itself
    vals, _ = jax.jit(jax.vmap(jax.value_and_grad(f)))(mus, ahs)
    np.testing.assert_allclose(vals, [f(m, a) for m, a in zip(mus, ahs)], rtol=1e-12)


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
def test_derivative_where_not_found_is_nan_not_zero():
    base = aj.paper_wing_parameters(1).replace(name="grad")

    def f(mu):
        return aj.flutter(base.replace(mu=mu), MODES, u_max=80.0)

    res = f(48.0)
    assert int(res.status) == Status.NOT_FOUND and np.isinf(res.speed)
    assert np.isnan(jax.grad(lambda m: f(m).speed)(48.0))
    assert np.isnan(jax.jacfwd(lambda m: f(m).speed)(48.0))
    assert np.isnan(jax.grad(lambda m: f(m).frequency)(48.0))


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_eigenvalue_derivative_matches_fd():
    """The bordered eigen-system derivative of the critical eigenvalue at a fixed speed."""
    from aerojax.linear.boundary import critical_eigenpair

    wing = aj.paper_wing(1)
    modes = aj.Modes(*MODES)

    def lam(u):
        return critical_eigenpair(wing, u, modes)[0]

    u, h = 90.0, 1e-4
    d = jax.jacfwd(lambda s: jnp.stack([lam(s).real, lam(s).imag]))(u)
    fd = (np.array([lam(u + h).real, lam(u + h).imag]) -
          np.array([lam(u - h).real, lam(u - h).imag])) / (2 * h)
    np.testing.assert_allclose(d, fd, rtol=1e-6)
