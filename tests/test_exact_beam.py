"""The geometrically exact beam (docs/theory.md §14): closed forms (the circular arc of a
tip moment, Euler's elastica under dead and follower tip forces, small deflections),
convergence in the element count, frequencies against the Galerkin model, derivatives
against central differences, statuses and input errors.

The programs are compiled once per mesh and shared: most checks use one 16-element beam
of unit span and bending stiffness (its values change, not its shapes). The follower
elastica, the Pazy frequencies and the small-deflection comparison (a program each) are
``slow``.
"""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import solve_bvp

import aerojax
from aerojax.model import rotation
from aerojax.model.exact_beam import BeamLoads, beam_loads, exact_beam
from aerojax.static.exact_equilibrium import (
    BeamEquilibriumStatus,
    beam_equilibrium,
    beam_vibration,
)


def unit_wing(ei_flap=1.0, gj=1.0):
    """Span 1 m, EI_flap 1 N·m² (so a force P [N] is PL²/EI), lag 100× stiffer."""
    return aerojax.Wing(span=1.0, chord=0.1, a_h=0.0, x_alpha=0.0, mass=1.0, inertia=0.01,
                        ei_flap=ei_flap, ei_lag=100.0, gj=gj, rho=1.0)


def tip_of(elements, loads, **wing):
    return beam_equilibrium(exact_beam(unit_wing(**wing), elements=elements), loads)


def elastica(alpha, follower):
    """Tip (x, z)/L of Euler's elastica, a clamped inextensible cantilever under a tip
    force αEI/L² down (dead: fixed direction; follower: normal to the tip section), by
    scipy's collocation BVP solver: θ'' = −α cos(θ − θ_L·[follower]), θ(0) = 0,
    θ'(1) = 0, x' = cos θ, z' = sin θ."""

    def rhs(s, y, p):
        theta_l = p[0] if follower else 0.0
        return np.vstack([y[1], -alpha * np.cos(y[0] - theta_l), np.cos(y[0]),
                          np.sin(y[0])])

    def bc(ya, yb, p):
        return np.array([ya[0], yb[1], ya[2], ya[3], yb[0] - p[0]])

    s = np.linspace(0.0, 1.0, 201)
    guess = np.vstack([0.3 * s, 0.3 * np.ones_like(s), s, 0.1 * s**2])
    sol = solve_bvp(rhs, bc, s, guess, p=[0.3], tol=1e-10, max_nodes=100000)
    assert sol.success
    return sol.y[2, -1], sol.y[3, -1]


def test_a_tip_moment_bends_the_beam_into_a_circular_arc_converging_as_one_over_n_squared():
    # moment M about b2 (negative: tip down), curvature M/EI = 1 rad/m
    loads = BeamLoads(moment=(0.0, -1.0, 0.0))
    exact = np.array([math.sin(1.0), 0.0, 1.0 - math.cos(1.0)])
    errors = []
    for n in (8, 16):
        eq = tip_of(n, loads)
        assert eq.status_label == "converged"
        errors.append(np.max(np.abs(np.asarray(eq.positions[-1]) - exact)))
        # every element carries the exact curvature and no other strain
        beam = exact_beam(unit_wing(), elements=n)
        strains = np.asarray(beam.strains(eq.coordinates))
        np.testing.assert_allclose(strains[:, 4], -1.0, rtol=1e-9)
        assert np.max(np.abs(strains[:, [0, 1, 2, 3, 5]])) < 1e-9
    assert errors[0] < 1e-3
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.02)  # second order


@pytest.mark.parametrize("follower", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_a_tip_force_follows_euler_elastica(follower):  # (the follower's program: ~10 s)
    alpha = 2.0
    x_ref, z_ref = elastica(alpha, follower)
    force = (0.0, 0.0, alpha)  # down: in the wing frame (dead) or the tip section's
    eq = tip_of(16, BeamLoads(force=force, follower=follower))
    assert eq.status_label == "converged"
    x, _, z = np.asarray(eq.positions[-1])
    # 16 elements: within 1e-3 of the span (second-order convergence, checked above)
    assert abs(z - z_ref) < 1e-3 and abs(x - x_ref) < 1e-3
    assert z_ref > 0.45  # a large deflection: the linear theory would give 2/3


def test_small_loads_give_the_linear_cantilever():
    p, t = 1e-4, 1e-4
    eq = tip_of(16, BeamLoads(force=(0.0, 0.0, p), moment=(t, 0.0, 0.0)), gj=2.0)
    # PL³/3EI is exact for the element (linear displacement per element, midpoint strains
    # give the exact nodal values of a cantilever under a tip load to O(1/N²))
    assert float(eq.coordinates[-1, 2]) == pytest.approx(p / 3.0, rel=2e-3)
    assert float(eq.tip_rotation[0]) == pytest.approx(t / 2.0, rel=1e-6)


def test_an_axial_compression_past_euler_buckling_is_flagged_unstable():
    # a dead compressive tip force: the straight beam stays an equilibrium; beyond
    # π²EI/4L² it is unstable and the status says so
    critical = math.pi**2 / 4
    below = tip_of(16, BeamLoads(force=(-0.9 * critical, 0.0, 0.0)))
    above = tip_of(16, BeamLoads(force=(-1.1 * critical, 0.0, 0.0)))
    assert below.status_label == "converged" and float(below.stiffness_margin) > 0
    assert int(above.status) == BeamEquilibriumStatus.UNSTABLE


def test_the_tip_deflection_derivatives_equal_central_differences():
    def tip(ei, force):
        return tip_of(8, BeamLoads(force=jnp.stack([0.0, 0.0, force])),
                      ei_flap=ei).tip_deflection

    grad = jax.grad(tip, argnums=(0, 1))(1.0, -2.0)
    h = 1e-5
    fd = ((tip(1.0 + h, -2.0) - tip(1.0 - h, -2.0)) / (2 * h),
          (tip(1.0, -2.0 + h) - tip(1.0, -2.0 - h)) / (2 * h))
    np.testing.assert_allclose(np.asarray(grad), np.asarray(fd), rtol=1e-6)


@pytest.mark.slow  # ~13 s: kept out of the 5-minute default tier
def test_the_frequencies_of_the_undeformed_pazy_wing_equal_the_galerkin_models():
    wing = aerojax.pazy_wing()
    galerkin = aerojax.vacuum_modes(wing, (3, 2, 1))
    beam = exact_beam(wing, elements=30)
    omega, _ = beam_vibration(beam, BeamLoads(), beam.rest(), 5)
    exact_hz = np.sort(np.asarray(omega)) / (2 * np.pi)
    reference = np.sort(np.concatenate([np.asarray(galerkin.frequency_hz)[:4],
                                        np.asarray(galerkin.lag_frequency_hz)[:1]]))
    # point masses with offsets and inertias, the reference axis off the centre of mass
    np.testing.assert_allclose(exact_hz, reference, rtol=4e-3)  # 29 elements: O(1/N²)


def test_the_rotation_parameters_agree_with_the_rotation_vector():
    rng = np.random.default_rng(1)
    phi = rng.normal(size=(5, 3))
    angle = np.linalg.norm(phi, axis=1, keepdims=True)
    c = 4 * np.tan(angle / 4) * phi / angle
    q = rotation.quaternion(jnp.asarray(c))
    np.testing.assert_allclose(np.asarray(rotation.rotation_vector(q)), phi, atol=1e-14)
    np.testing.assert_allclose(np.asarray(rotation.parameters(q)), c, atol=1e-14)
    r = np.asarray(rotation.matrix(q))
    np.testing.assert_allclose(np.einsum("kji,kjl->kil", r, r), np.broadcast_to(np.eye(3),
                               (5, 3, 3)), atol=1e-14)
    # derivatives finite at zero rotation
    jac = jax.jacfwd(jax.jacfwd(lambda v: rotation.rotation_vector(rotation.quaternion(v))))
    assert np.all(np.isfinite(np.asarray(jac(jnp.zeros(3)))))


@pytest.mark.parametrize("bad, match", [
    (dict(force=(1.0, 2.0)), "force"),
    (dict(gravity=np.nan), "gravity"),
    (dict(gravity=-1.0), "gravity"),
    (dict(root_angle=2.0), "root_angle"),
    (dict(node=1.5), "node"),
    (dict(follower="yes"), "follower"),
])
def test_bad_loads_name_the_field(bad, match):
    with pytest.raises(aerojax.AerojaxInputError, match=match):
        BeamLoads(**bad)


def test_bad_meshes_and_stations_are_refused():
    with pytest.raises(aerojax.AerojaxInputError, match="elements"):
        exact_beam(unit_wing(), elements=0)
    with pytest.raises(aerojax.AerojaxInputError, match="wing"):
        exact_beam("goland")
    beam = exact_beam(unit_wing(), elements=4)
    with pytest.raises(aerojax.AerojaxInputError, match="load_station"):
        beam_loads(beam, aerojax.StaticLoads(tip_force=1.0, load_station=0.3))
    with pytest.raises(aerojax.AerojaxInputError, match="count"):
        beam_vibration(beam, BeamLoads(), beam.rest(), 25)


def test_static_loads_map_to_the_wing_frame():
    beam = exact_beam(unit_wing(), elements=4)
    loads = beam_loads(beam, aerojax.StaticLoads(root_angle=0.3, gravity=9.8, tip_force=2.0,
                                                 tip_moment=0.5, load_station=0.5))
    np.testing.assert_allclose(np.asarray(loads.gravity_vector),
                               [0.0, 9.8 * math.sin(0.3), 9.8 * math.cos(0.3)])
    np.testing.assert_allclose(np.asarray(loads.force), [0.0, 0.0, -2.0])
    np.testing.assert_allclose(np.asarray(loads.moment), [0.5, 0.0, 0.0])
    assert loads.node == 2


@pytest.mark.slow  # ~11 s: kept out of the 5-minute default tier
def test_at_small_deflection_the_exact_beam_equals_the_second_order_model():
    # the Pazy wing at 1° and 10 m/s: tip deflection 1.65 mm (0.3 % of the span)
    wing = aerojax.pazy_wing()
    angle = math.radians(1.0)
    exact = beam_equilibrium(exact_beam(wing, elements=30), BeamLoads(root_angle=angle), 10.0)
    galerkin = aerojax.equilibrium(wing, 10.0, (4, 2, 2), aerojax.StaticLoads(root_angle=angle))
    assert exact.status_label == "converged" and galerkin.status_label == "converged"
    assert float(exact.tip_deflection) == pytest.approx(float(galerkin.tip_deflection),
                                                        rel=1e-4)
    assert float(exact.tip_rotation[0]) == pytest.approx(float(galerkin.tip_twist), rel=5e-3)


def test_a_full_section_stiffness_matrix_replaces_the_diagonal():
    from aerojax.model.real_wings import pazy_section_stiffness

    wing = aerojax.pazy_wing()
    table = pazy_section_stiffness()
    assert table.shape == (15, 6, 6)
    np.testing.assert_array_equal(table, np.swapaxes(table, 1, 2))
    # positive definite on extension, torsion and the bendings (the shears are filled)
    keep = np.ix_(range(15), [0, 3, 4, 5], [0, 3, 4, 5])
    assert np.all(np.linalg.eigvalsh(table[keep]) > 0)
    np.testing.assert_allclose(table[:, 4, 4], np.asarray(wing.ei_flap))
    beam = exact_beam(wing, elements=15, section_stiffness=table)
    s = np.asarray(beam.stiffness)
    np.testing.assert_allclose(s[:, 1, 1], table[:, 0, 0])  # shear = extension there
    np.testing.assert_allclose(s[:, 3, 4], table[:, 3, 4])
    with pytest.raises(aerojax.AerojaxInputError, match="section_stiffness"):
        exact_beam(wing, section_stiffness=table[:3])
