"""Mode shapes (docs/theory.md §3): roots, boundary conditions, orthogonality to 12+ modes."""

import numpy as np
import pytest

from aerojax.model.modes import MAX_MODES, beam_roots, bending_modes, mode_integrals, torsion_modes


def test_beam_roots_solve_frequency_equation():
    beta = beam_roots(MAX_MODES)
    np.testing.assert_allclose(beta[:4], [1.8751040687119611, 4.6940911329741745,
                                          7.8547574382376126, 10.995540734875467], rtol=1e-14)
    # cos β cosh β = −1  ⇔  cos β + 1/cosh β = 0, residual at machine precision
    assert np.max(np.abs(np.cos(beta) + 1 / np.cosh(beta))) < 1e-14
    np.testing.assert_allclose(beta[-1], (2 * MAX_MODES - 1) * np.pi / 2, rtol=1e-14)


def test_stable_form_matches_textbook_form_for_low_modes():
    xi = np.linspace(0, 1, 41)
    beta = beam_roots(5)
    alpha = (np.cos(beta) + np.cosh(beta)) / (np.sin(beta) - np.sinh(beta))
    bx = beta * xi[:, None]
    textbook = np.sin(bx) - np.sinh(bx) + alpha * (np.cos(bx) - np.cosh(bx))
    # aerojax scales by σ = −1/α (unit norm); the shape is the paper's
    np.testing.assert_allclose(bending_modes(xi, 5), -textbook / alpha, atol=1e-9)


@pytest.mark.parametrize("n", [12, MAX_MODES])
def test_bending_and_torsion_modes_orthonormal(n):
    ints = mode_integrals(n, n, n)
    beta = beam_roots(n)
    assert np.max(np.abs(ints.psi_psi - np.eye(n))) < 1e-10
    assert np.max(np.abs(ints.psi2_psi2 / np.outer(beta**2, beta**2) - np.eye(n))) < 1e-10
    assert np.max(np.abs(ints.phi_phi - 0.5 * np.eye(n))) < 1e-12
    gamma = (2 * np.arange(1, n + 1) - 1) * np.pi / 2
    assert np.max(np.abs(ints.phi1_phi1 - np.diag(gamma**2 / 2))) < 1e-10 * gamma[-1] ** 2


def test_clamped_free_boundary_conditions():
    n = MAX_MODES
    beta = beam_roots(n)
    root, tip = np.array([0.0]), np.array([1.0])
    assert np.max(np.abs(bending_modes(root, n, 0))) < 1e-12
    assert np.max(np.abs(bending_modes(root, n, 1) / beta)) < 1e-12
    assert np.max(np.abs(bending_modes(tip, n, 2) / beta**2)) < 1e-11
    assert np.max(np.abs(bending_modes(tip, n, 3) / beta**3)) < 1e-11
    np.testing.assert_allclose(np.abs(bending_modes(tip, n)), 2.0, rtol=1e-12)
    assert np.max(np.abs(torsion_modes(root, n))) == 0.0
    assert np.max(np.abs(torsion_modes(tip, n, 1))) < 1e-12 * n


def test_bending_modes_satisfy_beam_equation():
    """ψ'''' = β⁴ψ pointwise."""
    xi = np.linspace(0, 1, 57)
    beta = beam_roots(12)
    np.testing.assert_allclose(bending_modes(xi, 12, 4) / beta**4, bending_modes(xi, 12),
                               atol=1e-10)
