"""Modal damping ratios of a station-table wing (docs/theory.md §11.1): each in-vacuo mode
gets exactly its ratio, the rest none; differentiable; bad ratios refused."""

from pathlib import Path

import jax
import numpy as np
import pytest

import aerojax as aj

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
MODES = (4, 2, 2)


def _wing(**changes):
    return aj.load_wing(EXAMPLES / "stepped_wing.toml").replace(**changes)


def _still_air_roots(wing):
    s = aj.structural_system(wing.replace(rho=0.0), MODES, include_lag=True)
    m, c, k = (np.asarray(x) for x in (s.mass, s.damping, s.stiffness))
    n = m.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    lam = np.linalg.eigvals(a)
    lam = lam[lam.imag > 0]
    return lam[np.argsort(np.abs(lam))]


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_each_in_vacuo_mode_gets_exactly_its_damping_ratio():
    zeta = np.array([0.02, 0.05, 0.01, 0.03])
    wing = _wing(c_flap=0.0, c_lag=0.0, c_torsion=0.0)
    undamped = _still_air_roots(wing)
    np.testing.assert_allclose(undamped.real, 0.0, atol=1e-9 * np.abs(undamped).max())
    lam = _still_air_roots(wing.replace(modal_damping=zeta))
    ratio = -lam.real / np.abs(lam)
    expected = np.r_[zeta, np.zeros(len(lam) - len(zeta))]
    np.testing.assert_allclose(ratio, expected, atol=1e-10)
    # the natural frequencies ω_r = |λ| are those of the undamped wing
    np.testing.assert_allclose(np.abs(lam), np.abs(undamped), rtol=1e-10)
    # the ranking is the one vacuum_modes lists (lag modes included)
    hz = [hz for _, hz in aj.vacuum_modes(wing, MODES).labels()]
    np.testing.assert_allclose(np.abs(undamped) / (2 * np.pi), hz, rtol=1e-10)


@pytest.mark.slow  # moved out of the 5-minute default tier (~29 s there)
def test_flutter_speed_derivative_with_respect_to_a_modal_damping_ratio():
    wing = _wing(modal_damping=np.array([0.02, 0.02, 0.02]))
    modes = (4, 2, 1)

    def speed(zeta):
        return aj.flutter(wing.replace(modal_damping=zeta), modes).speed

    zeta = wing.modal_damping
    grad = np.asarray(jax.grad(speed)(zeta))
    base = float(speed(zeta))
    assert base > float(aj.flutter(wing.replace(modal_damping=np.zeros(3)), modes).speed)
    h = 1e-5
    step = np.array([0.0, h, 0.0])  # OOP2, the mode that flutters
    fd = (float(speed(zeta + step)) - float(speed(zeta - step))) / (2 * h)
    np.testing.assert_allclose(grad[1], fd, rtol=1e-5)


@pytest.mark.parametrize("value, match", [
    ([0.02, 1.2], r"modal_damping\[1\] = 1.2 \(mode 2\).*\[0, 1\)"),
    ([-0.01], r"modal_damping\[0\] = -0.01"),
    ([[0.02]], "modal_damping = .* list"),
])
def test_bad_modal_damping_is_refused(value, match):
    with pytest.raises(aj.AerojaxInputError, match=match):
        _wing(modal_damping=np.asarray(value))


def test_modal_damping_from_a_wing_file(tmp_path):
    text = (EXAMPLES / "stepped_wing.toml").read_text().replace(
        "rho = 1.225", "rho = 1.225\nmodal_damping = [0.02, 0.01]", 1)
    path = tmp_path / "w.toml"
    path.write_text(text)
    np.testing.assert_array_equal(np.asarray(aj.load_wing(path).modal_damping), [0.02, 0.01])
