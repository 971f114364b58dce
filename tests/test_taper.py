"""Tapered wings (docs/theory.md §11.1): chord and elastic axis per element, each element's
strips with their own aerodynamics. Checked against the strip loads of docs/theory.md §5.1
written here from the equations and integrated point by point over the wing's own mode
shapes, and against the constant-section wing where the table repeats one section."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.special

import aerojax as aj
from aerojax.aero.theodorsen import JONES_EPS, JONES_PSI
from aerojax.model.spanwise import SpanwiseWing

MODES = (3, 2, 1)
RHO = 1.225


def _tapered(n=4, divisions=2, **changes):
    """A 1 m cantilever tapering from 0.2 to 0.1 m chord, properties sampled at the
    element midpoints."""
    x = np.linspace(0.0, 1.0, n + 1)
    mid = 0.5 * (x[:-1] + x[1:])
    scale = 1.0 - 0.5 * mid
    base = dict(stations=x, mass=1.2 * scale, inertia=0.004 * scale**3,
                cg_offset=0.01 * scale, ei_flap=40.0 * scale**3, ei_lag=800.0 * scale**3,
                gj=12.0 * scale**3, chord=0.2 * scale, a_h=-0.2 + 0.1 * mid, rho=RHO,
                divisions=divisions)
    return SpanwiseWing(**(base | changes))


def _points(wing, order=8):
    """Gauss points [m], weights [m] and each point's element: ``order`` per finite
    element of the wing's basis (its shapes are polynomials on each)."""
    g, w = np.polynomial.legendre.leggauss(order)
    cuts = max(wing.divisions, 1)
    x = np.asarray(wing.stations)
    fine = np.concatenate([np.linspace(x[e], x[e + 1], cuts + 1)[:-1]
                           for e in range(len(x) - 1)] + [x[-1:]])
    left, length = fine[:-1], np.diff(fine)
    pts = (left[:, None] + 0.5 * (g + 1) * length[:, None]).ravel()
    wts = (0.5 * w * length[:, None]).ravel()
    return pts, wts, np.repeat(np.arange(len(x) - 1), cuts * order)


def _shapes(wing, x):
    """(flap rows, twist rows) at x on the flap–torsion coordinates."""
    nf, nt, _ = MODES
    rows = np.asarray(wing.field_shapes(wing.layout(MODES), x / float(wing.span)))
    return rows[0, :, : nf + nt], rows[1, :, : nf + nt]


def _section(wing, e):
    b = float(np.broadcast_to(np.asarray(wing.chord), (wing.n_elements,))[e]) / 2
    a = float(np.broadcast_to(np.asarray(wing.a_h), (wing.n_elements,))[e])
    return b, a


def _project(wing, section_of):
    """Σ_q w_q P_qᵀ A(x_q) P_q with P_q = [flap row; twist row] (docs/theory.md §3.3)."""
    x, w, element = _points(wing)
    fw, ft = _shapes(wing, x)
    total = 0.0
    for q in range(len(x)):
        p = np.stack([fw[q], ft[q]])
        total = total + w[q] * p.T @ section_of(element[q]) @ p
    return total


def _quasi_steady(wing, speed):
    """The section mass, damping and stiffness of docs/theory.md §5.1 on (w, θ), loads on
    the left-hand side (flap +L, torsion −M), from the equations."""
    q, u = np.pi * RHO, speed

    def of(e):
        b, a = _section(wing, e)
        # L = πρb²(ẅ + Uθ̇ − baθ̈) + 2πρUb(ẇ + Uθ + b(½−a)θ̇)
        # M = πρb²(baẅ − Ub(½−a)θ̇ − b²(⅛+a²)θ̈) + 2πρUb²(a+½)(ẇ + Uθ + b(½−a)θ̇)
        lift = dict(mass=[q * b**2, -q * b**3 * a],
                    damping=[2 * q * u * b, q * b**2 * u + 2 * q * u * b**2 * (0.5 - a)],
                    stiffness=[0.0, 2 * q * u**2 * b])
        moment = dict(mass=[q * b**3 * a, -q * b**4 * (1 / 8 + a**2)],
                      damping=[2 * q * u * b**2 * (a + 0.5),
                               -q * b**3 * u * (0.5 - a)
                               + 2 * q * u * b**3 * (a + 0.5) * (0.5 - a)],
                      stiffness=[0.0, 2 * q * u**2 * b**2 * (a + 0.5)])
        return {k: np.array([lift[k], [-m for m in moment[k]]]) for k in lift}

    return {k: _project(wing, lambda e: of(e)[k]) for k in ("mass", "damping", "stiffness")}


def _harmonic_det(wing, speed, omega, factor):
    """det(K_s⁻¹ Z(U, ω)) with each strip's circulatory lift multiplied by factor(k),
    k = ωb/U of its own semichord (docs/theory.md §5.1, §6.4)."""
    s = aj.structural_system(wing, MODES, include_lag=False)
    m, c, k = (np.asarray(v) for v in (s.mass, s.damping, s.stiffness))
    q, u = np.pi * RHO, speed

    def of(e):
        b, a = _section(wing, e)
        cf = factor(omega * b / u)
        # w₃/₄ = iωW + UΘ + b(½−a)iωΘ;  motion e^{iωt}
        w34 = np.array([1j * omega, u + b * (0.5 - a) * 1j * omega])
        lift = q * b**2 * np.array([-omega**2, u * 1j * omega + b * a * omega**2]) \
            + 2 * q * u * b * cf * w34
        moment = q * b**2 * np.array([-b * a * omega**2,
                                      -u * b * (0.5 - a) * 1j * omega
                                      + b**2 * (1 / 8 + a**2) * omega**2]) \
            + 2 * q * u * b**2 * (a + 0.5) * cf * w34
        return np.array([lift, -moment])

    z = -omega**2 * m + 1j * omega * c + k + _project(wing, of)
    return np.linalg.det(np.linalg.solve(k, z))


def _theodorsen(k):
    h0, h1 = scipy.special.hankel2(0, k), scipy.special.hankel2(1, k)
    return h1 / (h1 + 1j * h0)


def _jones(k):
    return 1.0 - sum(p * 1j * k / (1j * k + e) for p, e in zip(JONES_PSI, JONES_EPS))


@pytest.mark.slow  # moved out of the 5-minute default tier (~47 s there)
@pytest.mark.parametrize("aero", ["quasi_steady", "wagner", "theodorsen"])
def test_a_repeated_section_per_element_is_the_constant_section_wing(aero):
    """Chord and a_h given per element but all equal: one strip part per element, the
    same answers as one number for the span."""
    wing = _tapered(chord=0.15, a_h=-0.15)
    per_element = wing.replace(chord=np.full(4, 0.15), a_h=np.full(4, -0.15))
    assert (wing.strip_count, per_element.strip_count) == (1, 4)
    a, b = (aj.flutter(w, MODES, aero=aero) for w in (wing, per_element))
    assert int(a.status) == int(b.status) == 0
    np.testing.assert_allclose(float(b.speed), float(a.speed), rtol=1e-10)
    np.testing.assert_allclose(float(b.frequency), float(a.frequency), rtol=1e-10)


@pytest.mark.slow  # moved out of the 5-minute default tier (~17 s there)
def test_quasi_steady_matrices_of_a_tapered_wing_are_the_strip_integrals():
    wing = _tapered()
    assert wing.strip_count == 4
    speed = 20.0
    total = aj.assemble(wing, speed, MODES, include_lag=False)
    structure = aj.structural_system(wing, MODES, include_lag=False)
    expected = _quasi_steady(wing, speed)
    for name in ("mass", "damping", "stiffness"):
        got = np.asarray(getattr(total, name)) - np.asarray(getattr(structure, name))
        np.testing.assert_allclose(got, expected[name], rtol=0,
                                   atol=1e-11 * np.abs(expected[name]).max(), err_msg=name)


@pytest.mark.parametrize("aero, factor", [
    pytest.param("theodorsen", _theodorsen, marks=pytest.mark.slow),
    # moved out of the 5-minute default tier (~14 s there)
    pytest.param("wagner", _jones, marks=pytest.mark.slow)])
def test_tapered_flutter_is_a_root_of_the_strip_by_strip_flutter_determinant(aero, factor):
    """At (U_F, ω_F) the frequency-domain equations with each strip's own k = ωb/U are
    singular: Theodorsen's C(k) and, for the Wagner state space, R.T. Jones' C(k)."""
    wing = _tapered()
    res = aj.flutter(wing, MODES, aero=aero)
    assert int(res.status) == 0
    u, w = float(res.speed), float(res.frequency)
    at_root = abs(_harmonic_det(wing, u, w, factor))
    nearby = abs(_harmonic_det(wing, 1.01 * u, w, factor))
    assert at_root < 1e-7 * nearby, (at_root, nearby)


@pytest.mark.slow  # moved out of the 5-minute default tier (~12 s there)
def test_flutter_speed_derivative_with_respect_to_the_chord_of_each_element():
    wing = _tapered()

    def speed(chord):
        return aj.flutter(wing.replace(chord=chord), MODES).speed

    chord = jnp.asarray(wing.chord)
    grad = np.asarray(jax.grad(speed)(chord))
    h = 1e-6
    for e in range(4):
        step = np.zeros(4)
        step[e] = h
        fd = (float(speed(chord + step)) - float(speed(chord - step))) / (2 * h)
        np.testing.assert_allclose(grad[e], fd, rtol=1e-5, atol=1e-6 * np.abs(grad).max())


@pytest.mark.slow  # moved out of the 5-minute default tier (~24 s there)
def test_a_staircase_taper_converges_with_the_number_of_elements():
    """Linear chord taper sampled at element midpoints: U_F converges as O(1/n²)."""
    speeds = [float(aj.flutter(_tapered(n, divisions=1), MODES).speed) for n in (4, 8, 16)]
    first, second = abs(speeds[1] - speeds[0]), abs(speeds[2] - speeds[1])
    assert second < first / 3, speeds


@pytest.mark.slow  # moved out of the 5-minute default tier (~12 s there)
def test_section_geometry_and_time_response_of_a_tapered_wing():
    wing = _tapered()
    b, a = wing.section_geometry(np.array([0.1, 0.3, 0.6, 0.9]))
    np.testing.assert_allclose(np.asarray(b), np.asarray(wing.chord) / 2)
    np.testing.assert_allclose(np.asarray(a), np.asarray(wing.a_h))
    res = aj.simulate(wing, 5.0, MODES, t_end=0.05, n_save=11, aero="wagner")
    layout = wing.layout(MODES)
    assert res.y.shape[-1] == 2 * layout.total + 2 * 4 * layout.linear
    assert np.all(np.isfinite(np.asarray(res.y)))


@pytest.mark.parametrize("changes, match", [
    (dict(chord=[0.2, 0.1]), "chord has 2 entries"),
    (dict(chord=[0.2, 0.1, -0.1, 0.1]), r"elements.chord\[2\] = -0.1 \(element 2\)"),
    (dict(a_h=[0.0, 0.0, 1.2, 0.0]), r"elements.a_h\[2\] = 1.2 \(element 2\)"),
    (dict(rho=[1.2, 1.2]), "rho = .* one number"),
])
def test_bad_section_columns_are_refused(changes, match):
    with pytest.raises(aj.AerojaxInputError, match=match):
        _tapered(**changes)
