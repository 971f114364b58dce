"""aerojax against the independent numpy/scipy implementation in benchmarks/baseline_numpy.py.

The baseline is written from docs/theory.md alone (unnormalized beam modes, its own quadrature,
its own section matrices and its own brentq search), so agreement checks aerojax's
assembly and flutter search independently. The two use different bending-mode
normalizations; the test relates them through the tip values of the mode shapes, so
``q_baseline = D q_aerojax`` with ``D = diag(ψ_aerojax(1)/ψ_baseline(1), 1, …)``.
"""

import importlib.util
import pathlib

import jax.numpy as jnp
import numpy as np
import pytest
import scipy.integrate

import aerojax
from aerojax.model import modes as ajmodes

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "baseline_numpy.py"
_spec = importlib.util.spec_from_file_location("baseline_numpy", _PATH)
bl = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bl)

MODES = (4, 2, 2)
SPEED = 80.0  # m/s, a generic speed below flutter for the matrix comparison


def _scaling(modes):
    """D with q_baseline = D q_aerojax (flap, torsion, lag)."""
    nf, nt, nl = modes
    nb = max(nf, nl)
    ratio = ajmodes.bending_modes(np.array([1.0]), nb)[0] / bl.bending_modes(np.array([1.0]), nb)[0]
    return np.concatenate([ratio[:nf], np.ones(nt), ratio[:nl]])


def test_parameters_match_aerojax_preset():
    for case in (1, 2):
        ref = aerojax.paper_wing_parameters(case)
        p = bl.paper_case(case)
        for key in ("span", "chord", "a_h", "x_alpha", "mu", "r_alpha", "omega_flap",
                    "omega_lag", "omega_torsion", "zeta_flap", "zeta_lag", "zeta_torsion",
                    "rho"):
            assert p[key] == pytest.approx(float(getattr(ref, key)), rel=1e-15), key
        assert p["pitch_rate_moment"] == ref.pitch_rate_moment


def test_mode_shapes_and_integrals():
    xi = np.linspace(0.0, 1.0, 101)
    n = 12
    d = _scaling((n, 1, 1))[:n]
    # same functions up to one constant per mode (the normalization)
    for k in (0, 1, 2):
        np.testing.assert_allclose(ajmodes.bending_modes(xi, n, k), bl.bending_modes(xi, n, k) * d,
                                   atol=1e-11)
    # the scale aerojax documents: σ_n = −1/α_n with α_n = (cos β + cosh β)/(sin β − sinh β)
    beta = bl.beam_roots(4)
    alpha = (np.cos(beta) + np.cosh(beta)) / (np.sin(beta) - np.sinh(beta))
    np.testing.assert_allclose(d[:4], -1 / alpha, rtol=1e-12)
    # the baseline's own modes are orthogonal (stable form): ∫ψ_iψ_j diagonal for 12 modes
    ww = bl.mode_integrals(n, 2, 2)["ww"]
    off = ww - np.diag(np.diag(ww))
    assert np.max(np.abs(off)) < 1e-11


@pytest.mark.parametrize("case", [1, 2])
def test_linear_matrices_agree(case):
    wing = aerojax.paper_wing(case)
    sysj = aerojax.assemble(wing, SPEED, MODES, include_lag=True)
    M, C, K = bl.linear_matrices(bl.paper_case(case), SPEED, MODES, include_lag=True)
    D = np.diag(_scaling(MODES))
    for name, mine, theirs in (("M", M, sysj.mass), ("C", C, sysj.damping),
                               ("K", K, sysj.stiffness)):
        expected = D @ mine @ D
        np.testing.assert_allclose(np.asarray(theirs), expected, rtol=1e-10,
                                   atol=1e-12 * np.max(np.abs(expected)), err_msg=name)


@pytest.mark.parametrize("case", [1, 2])
def test_nonlinear_force_agrees(case):
    wing = aerojax.paper_wing(case)
    d = _scaling(MODES)
    rng = np.random.default_rng(case)
    nf, nt, nl = MODES
    T = bl.nonlinear_tensor(MODES)
    np.testing.assert_allclose(
        np.asarray(aerojax.nonlinear_tensor(MODES)),
        np.einsum("ikj,i,j->ikj", T, d[:nf], d[nf + nt:]), atol=1e-10 * np.max(np.abs(T)))
    params = bl.paper_case(case)
    for _ in range(3):
        q = rng.normal(size=sum(MODES)) * 1e-2
        ours = d * bl.nonlinear_force(params, d * q, MODES)
        theirs = np.asarray(aerojax.nonlinear_force(wing, jnp.asarray(q), MODES))
        np.testing.assert_allclose(theirs, ours, rtol=1e-10, atol=1e-12 * np.max(np.abs(ours)))
    # the ODE right-hand side carries the same force: y = (q, 0) at U = 0 gives
    # q̈ = −M⁻¹(K q + f_nl(q))
    f = bl.nonlinear_rhs(params, 0.0, MODES)
    q = rng.normal(size=sum(MODES)) * 1e-2
    M, C, K = bl.linear_matrices(params, 0.0, MODES, include_lag=True)
    acc = -np.linalg.solve(M, K @ q + bl.nonlinear_force(params, q, MODES))
    np.testing.assert_allclose(f(0.0, np.concatenate([q, np.zeros_like(q)]))[sum(MODES):], acc,
                               rtol=1e-12, atol=1e-12 * np.max(np.abs(acc)))


@pytest.mark.parametrize("case", [1, 2])
def test_flutter_and_divergence_agree(case):
    params = bl.paper_case(case)
    res = aerojax.flutter(aerojax.paper_wing(case), modes=MODES)
    assert int(res.status) == aerojax.Status.FOUND
    speed, freq_hz = bl.flutter_speed(params, MODES)
    assert float(res.speed) == pytest.approx(speed, rel=1e-8)
    assert float(res.frequency_hz) == pytest.approx(freq_hz, rel=1e-8)
    div = aerojax.divergence(aerojax.paper_wing(case), modes=MODES)
    ud = bl.divergence_speed(params, MODES)
    assert float(div.speed) == pytest.approx(ud, rel=1e-8)
    assert ud == pytest.approx(bl.divergence_closed_form(params), rel=1e-9)


def test_baseline_reproduces_paper_table2_422():
    # docs/theory.md §9: 4-2-2 flutter 102.271 / 100.924 m/s, case-1 frequency ≈ 83.75 Hz
    u1, f1 = bl.flutter_speed(bl.paper_case(1))
    u2, _ = bl.flutter_speed(bl.paper_case(2))
    assert u1 == pytest.approx(102.271, rel=1e-3)
    assert u2 == pytest.approx(100.924, rel=1e-3)
    assert f1 == pytest.approx(83.75, rel=1e-3)


def test_baseline_nonlinear_rhs_conserves_energy():
    # docs/theory.md §1.3: undamped, U = 0 ⇒ E = ½q̇ᵀMq̇ + ½qᵀKq + V_nl is constant. Amplitudes
    # large enough for V_nl to be ~2 % of E (tip flap ~1 cm, twist ~0.04 rad) but below
    # the run-away of the quadratic model.
    params = {**bl.paper_case(1), "zeta_flap": 0.0, "zeta_lag": 0.0, "zeta_torsion": 0.0}
    n = sum(MODES)
    q0 = np.zeros(n)
    q0[0], q0[4], q0[6] = 0.004, 0.04, 0.004  # W_1, Θ_1, V_1
    y0 = np.concatenate([q0, np.zeros(n)])
    e0 = bl.energy(params, y0, MODES)
    v0 = bl.nonlinear_potential(params, q0, MODES)
    assert abs(v0) > 0.01 * abs(e0)
    sol = scipy.integrate.solve_ivp(bl.nonlinear_rhs(params, 0.0, MODES), (0.0, 0.05), y0,
                                    method="DOP853", rtol=1e-11, atol=1e-13, dense_output=True)
    assert sol.success
    ys = [sol.sol(t) for t in np.linspace(0.0, 0.05, 11)]
    drift = max(abs(bl.energy(params, y, MODES) / e0 - 1) for y in ys)
    assert drift < 1e-9
    # the same energy with V_nl's sign flipped is far from constant: the check is sensitive
    # to the sign of f_nl in the right-hand side
    wrong = [bl.energy(params, y, MODES) - 2 * bl.nonlinear_potential(params, y[:n], MODES)
             for y in ys]
    assert max(abs(w / wrong[0] - 1) for w in wrong) > 1e-3
