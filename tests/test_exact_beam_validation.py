"""The geometrically exact beam against published large-deflection results (slow: each
check compiles a batched program; docs/theory.md §14.5).

- Pazy wing, static tip deflection vs speed at 5° and 7° root angle, UM/NAST's exact beam
  with the same spanwise strip coefficients (up to 53 % of the semispan): within 5 %.
- Patil HALE wing, frequencies of the torsion / in-plane pair vs the static tip
  displacement under a tip force: within 5 % up to 1.4 m.
- No batched LAPACK call in the vmapped solver (it would risk the CPU thread-pool wedge).
"""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax
from aerojax.model.exact_beam import BeamLoads, exact_beam
from aerojax.model.real_wings import pazy_strip_coefficients, read_table
from aerojax.static.exact_equilibrium import beam_equilibrium, beam_vibration

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def pazy():
    return exact_beam(aerojax.pazy_wing(), elements=30,
                      strip_coefficients=pazy_strip_coefficients())


def test_pazy_static_tip_deflection_vs_speed_matches_um_nast(pazy):
    reference = read_table("pazy_static_tip_vs_speed.csv")
    solve = jax.jit(jax.vmap(lambda a, u: beam_equilibrium(pazy, BeamLoads(root_angle=a), u,
                                                           steps=10)))
    for degrees in (5, 7):
        pick = (reference["root_angle_deg"] == degrees) & (reference["speed_m_s"] >= 6)
        speeds = reference["speed_m_s"][pick][::6]
        published = reference["tip_vertical_displacement_pct_semispan"][pick][::6]
        eq = solve(jnp.full(speeds.shape, math.radians(degrees)), jnp.asarray(speeds))
        assert np.all(np.asarray(eq.status) == 0)
        ours = 100 * np.asarray(eq.tip_deflection) / float(pazy.span)
        np.testing.assert_allclose(ours, published, rtol=0.05)
        assert published[-1] > 40  # large deflection: beyond 40 % of the semispan


def test_hale_torsion_in_plane_frequencies_vs_tip_displacement():
    beam = exact_beam(aerojax.hale_wing(), elements=32)
    forces = jnp.linspace(0.0, 22.0, 12)
    eq = jax.jit(jax.vmap(lambda p: beam_equilibrium(
        beam, BeamLoads(force=jnp.stack([0.0, 0.0, -p])))))(forces)
    assert np.all(np.asarray(eq.status) == 0)
    tips = np.asarray(eq.tip_deflection)
    omega = np.stack([np.sort(np.asarray(beam_vibration(
        beam, BeamLoads(force=(0.0, 0.0, -float(p))), eq.coordinates[i], 5)[0]))
        for i, p in enumerate(forces)])
    third_flap = omega[0, 4]  # unchanged by the bending (39.6 rad/s)
    falling = omega[:, 2]
    rising = np.where(np.abs(omega[:, 3] - third_flap) < 0.5, omega[:, 4], omega[:, 3])
    reference = read_table("hale_frequencies_vs_tip_displacement.csv")
    for mode, ours in ((3, falling), (4, rising)):
        pick = (reference["mode"] == mode) & (reference["tip_displacement_m"] <= 1.4)
        published = reference["frequency_rad_s"][pick]
        at = np.interp(reference["tip_displacement_m"][pick], tips, ours)
        np.testing.assert_allclose(at, published, rtol=0.05)


def test_the_vmapped_solver_holds_no_batched_lapack_call():
    from test_no_hang import batched_lapack_calls

    beam = exact_beam(aerojax.hale_wing(), elements=4)

    def tip(p):
        return beam_equilibrium(beam, BeamLoads(force=jnp.stack([0.0, 0.0, -p]))).tip_deflection

    assert batched_lapack_calls(jax.vmap(tip), jnp.array([1.0, 2.0])) == []
    assert batched_lapack_calls(jax.vmap(jax.grad(tip)), jnp.array([1.0, 2.0])) == []


def test_tang_dowell_wing_at_2_2_degrees_follows_their_theory_past_the_second_order_limit():
    # gravity and flow (1.225 kg/m³, lift slope 2π); the second-order model has no
    # equilibrium from 34 m/s at 2.2° (docs/theory.md §13.5), the exact beam does
    reference = read_table("tang_dowell_static_vs_airspeed.csv")
    pick = ((reference["root_angle_deg"] == 2.2) & (reference["source"] == "Tang & Dowell "
            "(2001) theory") & (reference["quantity"] == "tip_flapwise_displacement_m"))
    speeds, published = reference["airspeed_m_s"][pick], reference["value"][pick]
    beam = exact_beam(aerojax.tang_dowell_wing(), elements=32)
    loads = BeamLoads(root_angle=math.radians(2.2), gravity=9.80665)
    eq = jax.jit(jax.vmap(lambda u: beam_equilibrium(beam, loads, u)))(jnp.asarray(speeds))
    assert np.all(np.asarray(eq.status) == 0)
    np.testing.assert_allclose(np.asarray(eq.tip_deflection), published, atol=0.012)
    assert speeds.max() > 35.0


def test_continuation_in_speed_finds_the_equilibria_from_rest():
    beam = exact_beam(aerojax.hale_wing(), elements=8)
    loads = BeamLoads(root_angle=math.radians(2.0), gravity=9.80665)
    speeds = jnp.array([0.0, 10.0, 20.0])
    from_rest = aerojax.beam_equilibria(beam, loads, speeds)
    along = aerojax.beam_equilibria(beam, loads, speeds, continuation=True)
    assert np.all(np.asarray(along.status) == 0) and np.all(np.asarray(from_rest.status) == 0)
    np.testing.assert_allclose(np.asarray(along.coordinates), np.asarray(from_rest.coordinates),
                               atol=1e-9)
    with pytest.raises(aerojax.AerojaxInputError, match="continuation"):
        aerojax.beam_equilibria(beam, loads, speeds, continuation="yes")


def test_quasi_steady_flutter_of_the_straight_exact_beam_equals_the_galerkin_models():
    wing = aerojax.paper_wing(1)
    beam = exact_beam(wing, elements=24)
    galerkin = aerojax.flutter(wing, (4, 2, 2))
    exact = aerojax.beam_flutter(beam, u_max=200.0)
    assert exact.status == aerojax.Status.FOUND
    assert float(exact.speed) == pytest.approx(float(galerkin.speed), rel=5e-3)
    lam = np.asarray(aerojax.beam_eigenvalues(beam, None, 60.0))
    ref = np.asarray(aerojax.eigenvalues(wing, jnp.array([60.0]), (4, 2, 2)).values)[0]
    for target in ref[(ref.imag > 0) & (ref.imag < 1000)]:  # flap 1, 2 and torsion 1
        assert np.min(np.abs(lam - target)) < 6e-3 * abs(target)  # 24 elements: O(1/N²)
