"""Assembly (docs/theory.md §3): symmetry, in-vacuo uncoupled frequencies, jit/vmap."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax.model.modes import beam_roots


@pytest.fixture(scope="module")
def vacuum_wing():
    return aj.paper_wing(1).replace(rho=0.0, x_alpha=0.0, c_flap=0.0, c_lag=0.0,
                                    c_torsion=0.0)


def test_structural_matrices_symmetric():
    s = aj.structural_system(aj.paper_wing(1), (5, 3, 3))
    for mat in (s.mass, s.damping, s.stiffness):
        np.testing.assert_allclose(mat, mat.T, rtol=0, atol=1e-12 * np.max(np.abs(mat)))
    assert np.all(np.linalg.eigvalsh(np.asarray(s.mass)) > 0)
    assert np.all(np.linalg.eigvalsh(np.asarray(s.stiffness)) > 0)


def test_apparent_mass_symmetric_aero_damping_stiffness_not():
    wing = aj.paper_wing(1)
    total = aj.assemble(wing, 80.0, (4, 2, 2))
    struct = aj.structural_system(wing, (4, 2, 2))
    aero_m = total.mass - struct.mass
    aero_k = total.stiffness - struct.stiffness
    np.testing.assert_allclose(aero_m, aero_m.T, atol=1e-15)
    assert np.max(np.abs(aero_k - aero_k.T)) > 1e-3 * np.max(np.abs(aero_k))


@pytest.mark.parametrize("modes", [(4, 2, 2), (6, 4, 5)])
def test_in_vacuo_frequencies_are_uncoupled_beam_and_bar(vacuum_wing, modes):
    nf, nt, nl = modes
    s = aj.structural_system(vacuum_wing, modes)
    omega = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(s.mass, s.stiffness)).real))
    beta = beam_roots(max(nf, nl))
    expected = np.concatenate([
        vacuum_wing.omega_flap * (beta[:nf] / beta[0]) ** 2,
        vacuum_wing.omega_torsion * (2 * np.arange(1, nt + 1) - 1),
        vacuum_wing.omega_lag * (beta[:nl] / beta[0]) ** 2,
    ])
    np.testing.assert_allclose(omega, np.sort(expected), rtol=1e-8)
    # the paper wing's first frequencies are Table 1's
    np.testing.assert_allclose(
        [vacuum_wing.omega_flap, vacuum_wing.omega_torsion, vacuum_wing.omega_lag],
        [26 * np.pi, 210 * np.pi, 172.6 * np.pi], rtol=1e-12)


def test_in_vacuo_eigenvalues_through_public_api(vacuum_wing):
    branches = aj.eigenvalues(vacuum_wing, jnp.array([0.0, 50.0]), (4, 2, 2), track=False)
    freqs = np.sort(np.asarray(branches.values[0].imag))[-6:]
    beta = beam_roots(4)
    expected = np.sort(np.concatenate([vacuum_wing.omega_flap * (beta / beta[0]) ** 2,
                                       vacuum_wing.omega_torsion * np.array([1.0, 3.0])]))
    np.testing.assert_allclose(freqs, expected, rtol=1e-8)
    np.testing.assert_allclose(branches.values[0].real, 0.0, atol=1e-8 * expected[-1])


def test_nonlinear_force_is_gradient_of_cubic_potential():
    wing, modes = aj.paper_wing(1), (3, 2, 2)
    q = jnp.linspace(-1.0, 1.0, 7) * 1e-2
    f = aj.nonlinear_force(wing, q, modes)
    T = aj.nonlinear_tensor(modes)
    coef = (wing.ei_lag - wing.ei_flap) / wing.span**3
    w, t, v = q[:3], q[3:5], q[5:]
    np.testing.assert_allclose(f[:3], coef * jnp.einsum("ikj,k,j->i", T, t, v), rtol=1e-12)
    np.testing.assert_allclose(f[3:5], coef * jnp.einsum("ikj,i,j->k", T, w, v), rtol=1e-12)
    np.testing.assert_allclose(f[5:], coef * jnp.einsum("ikj,i,k->j", T, w, t), rtol=1e-12)


def test_assembly_jit_and_vmap_over_wings():
    params = aj.paper_wing_parameters(1)
    mus = jnp.array([30.0, 48.0, 60.0])

    @jax.jit
    def mass_trace(mu):
        return jnp.trace(aj.assemble(params.replace(mu=mu).to_wing(), 90.0, (4, 2, 2)).mass)

    batched = jax.vmap(mass_trace)(mus)
    single = jnp.array([mass_trace(m) for m in mus])
    np.testing.assert_allclose(batched, single, rtol=1e-14)
    assert batched[0] < batched[1] < batched[2]
