"""The static aeroelastic equilibrium under loads (docs/theory.md §13.1–13.2): closed
forms of the linear beam, the residual and its tangent, derivatives against finite
differences, the statuses, and the Tang–Dowell gravity tests (published data shipped in
aerojax/model/data/)."""

import csv
import pathlib

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax.static.equilibrium import (
    EquilibriumStatus,
    applied_loads,
    static_residual,
    tangent_stiffness,
)

DATA = pathlib.Path(aj.__file__).parent / "model" / "data"
WING = aj.paper_wing(1)
MODES = (4, 2, 2)


def _equilibrium(model, speed, modes, **loads):
    return aj.equilibrium(model, speed, modes, aj.StaticLoads(**loads))


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_no_loads_is_the_straight_wing():
    e = aj.equilibrium(WING, 50.0, MODES)
    assert e.status_label == "converged"
    np.testing.assert_array_equal(np.asarray(e.coordinates), 0.0)


@pytest.mark.parametrize("load, closed_form", [
    (dict(tip_force=100.0), lambda w: -100.0 * w.span**3 / (3 * w.ei_flap)),  # w down
    (dict(gravity=9.81), lambda w: w.mass * 9.81 * w.span**4 / (8 * w.ei_flap)),
])
def test_flap_deflection_at_rest_is_the_cantilever_closed_form(load, closed_form):
    """Euler–Bernoulli cantilever: P L³/3EI under a tip force, q L⁴/8EI under its weight
    (8 flap modes: the modal series converges to 1e-4)."""
    e = _equilibrium(WING, 0.0, (8, 4, 2), **load)
    assert float(e.tip[0]) == pytest.approx(float(closed_form(WING)), rel=1e-4)


@pytest.mark.slow  # moved out of the 5-minute default tier (~11 s there)
def test_twist_under_weight_and_tip_moment_are_the_closed_forms():
    """θ_tip = S g L²/2GJ under the weight's moment, M L/GJ under a tip moment (the sine
    series of the torsion modes converges as 1/n for a tip moment: 8 modes, 3 %)."""
    e = _equilibrium(WING, 0.0, (8, 8, 2), gravity=9.81)
    s = WING.static_moment * 9.81
    assert float(e.tip_twist) == pytest.approx(float(s * WING.span**2 / (2 * WING.gj)),
                                               rel=1e-3)
    e = _equilibrium(WING, 0.0, (8, 8, 2), tip_moment=100.0)
    assert float(e.tip_twist) == pytest.approx(float(100.0 * WING.span / WING.gj), rel=0.03)


def test_root_angle_lift_matches_the_strip_closed_form():
    """The incidence load alone on a rigid-in-torsion strip: the generalized flap force of
    a uniform lift 2πρU²bα₀ per unit span is that lift times ∫ψ (mode integrals)."""
    speed, alpha = 40.0, np.radians(1.0)
    model = WING.prepared(MODES)
    layout = model.layout(MODES)
    force = applied_loads(model, speed, layout, aj.StaticLoads(root_angle=alpha))
    lift = 2 * np.pi * float(WING.rho) * speed**2 * float(WING.semichord) * alpha
    xi, wq = np.polynomial.legendre.leggauss(200)
    xi, wq = 0.5 * (xi + 1), 0.5 * wq
    psi = np.asarray(aj.Modes(*MODES).field_shapes(xi))[0][:, :4]
    np.testing.assert_allclose(np.asarray(force[:4]), -lift * float(WING.span) * (wq @ psi),
                               rtol=1e-12)


def test_equilibrium_solves_the_residual_and_its_tangent_is_the_jacobian():
    loads = aj.StaticLoads(root_angle=np.radians(2.0), gravity=9.81, tip_force=10.0)
    e = aj.equilibrium(WING, 60.0, MODES, loads)
    assert e.status_label == "converged"
    assert float(e.residual) < 1e-10
    model = WING.prepared(MODES)
    layout = model.layout(MODES)
    q = e.coordinates
    r = static_residual(model, 60.0, layout, loads, q)
    force = applied_loads(model, 60.0, layout, loads)
    assert float(jnp.linalg.norm(r) / jnp.linalg.norm(force)) < 1e-10
    tangent = np.asarray(tangent_stiffness(model, 60.0, layout, q))
    h = 1e-6 * float(jnp.max(jnp.abs(q)))
    fd = np.stack([(np.asarray(static_residual(model, 60.0, layout, loads, q + h * e_))
                    - np.asarray(static_residual(model, 60.0, layout, loads, q - h * e_)))
                   / (2 * h) for e_ in np.eye(q.shape[0])], axis=1)
    np.testing.assert_allclose(tangent, fd, rtol=1e-6, atol=1e-6 * np.abs(tangent).max())
    assert float(jnp.abs(q[layout.linear:]).max()) > 0  # the deformed wing moves in lag


@pytest.mark.slow  # moved out of the 5-minute default tier (~12 s there)
def test_equilibrium_derivatives_match_finite_differences():
    """d(tip twist)/d(root angle, gravity, GJ) through optimistix's implicit adjoint."""

    def twist(p):
        wing = WING.replace(gj=p[2])
        return aj.equilibrium(wing, 70.0, MODES, aj.StaticLoads(
            root_angle=p[0], gravity=p[1])).tip[1]

    p = jnp.array([np.radians(1.5), 9.81, float(WING.gj)])
    exact = np.asarray(jax.grad(twist)(p))
    for i, h in enumerate(1e-6 * np.abs(np.asarray(p))):
        step = np.zeros(3)
        step[i] = h
        fd = (float(twist(p + step)) - float(twist(p - step))) / (2 * h)
        assert exact[i] == pytest.approx(fd, rel=1e-6), i


@pytest.mark.slow  # moved out of the 5-minute default tier (~12 s there)
def test_speeds_are_continued_and_a_fold_is_no_equilibrium():
    """At 2° the paper's wing 1 loses its static equilibrium near 93 m/s (the tangent
    stiffness margin falls to zero: a limit point of the second-order model), far below
    the linear divergence speed (205 m/s)."""
    e = aj.equilibrium(WING, jnp.linspace(5.0, 140.0, 28), MODES,
                       aj.StaticLoads(root_angle=np.radians(2.0)))
    labels = [aj.EquilibriumStatus(int(s)).label for s in e.status]
    assert labels[:18] == ["converged"] * 18  # up to 90 m/s
    assert labels[18] == "no_equilibrium"  # 95 m/s
    assert "converged" not in labels[18:]
    assert np.all(np.diff(np.asarray(e.tip_deflection[:18])) > 0)  # the lift bends it up
    past = aj.equilibrium(WING, 1.05 * float(aj.divergence(WING, MODES).speed), MODES,
                          aj.StaticLoads(gravity=9.81))
    assert past.status_label == "no_equilibrium"


def test_loads_are_checked():
    with pytest.raises(aj.AerojaxInputError, match=r"root_angle = 2\.0 .*is not allowed"):
        aj.StaticLoads(root_angle=2.0)
    with pytest.raises(aj.AerojaxInputError, match=r"gravity = -1\.0 .*is not allowed"):
        aj.StaticLoads(gravity=-1.0)
    with pytest.raises(aj.AerojaxInputError, match=r"tip_force = nan"):
        aj.StaticLoads(tip_force=float("nan"))
    with pytest.raises(aj.AerojaxInputError, match=r"load_station = 1\.5"):
        aj.StaticLoads(load_station=1.5)
    with pytest.raises(aj.AerojaxInputError, match=r"loads = .* is not allowed"):
        aj.equilibrium(WING, 10.0, MODES, {"root_angle": 0.1})
    with pytest.raises(aj.AerojaxInputError, match=r"speed = -1\.0 .*is not allowed"):
        aj.equilibrium(WING, -1.0, MODES, aj.StaticLoads(gravity=9.81))


@pytest.mark.slow  # moved out of the 5-minute default tier (~15 s there)
def test_invalid_traced_loads_give_a_status():
    angles = jnp.array([0.01, jnp.nan])
    e = jax.vmap(lambda a: aj.equilibrium(WING, 30.0, MODES, aj.StaticLoads(root_angle=a)))(
        angles)
    assert [aj.EquilibriumStatus(int(s)).label for s in e.status] == [
        "converged", "invalid_input"]
    assert np.isnan(np.asarray(e.tip[1])).all()


def _published(name, **where):
    with open(DATA / name) as f:
        rows = [r for r in csv.DictReader(f)
                if all(r[k] == v for k, v in where.items())]
    return rows


@pytest.mark.slow  # moved out of the 5-minute default tier (~29 s there)
def test_tang_dowell_gravity_deflection_against_the_experiment():
    """Tang & Dowell (2001), no flow, the wing turned on its root: tip flap deflection at
    0° and 45°, chordwise at 45° and 90°, within 5 % of the measurement (aerojax:
    +3.4 %, +1.7 %, −1.0 %, −2.2 %; a linear-in-bending second-order beam)."""
    wing = aj.tang_dowell_wing()
    exp = {(r["quantity"], float(r["root_angle_deg"])): float(r["value"])
           for r in _published("tang_dowell_static_vs_root_angle.csv",
                               source="Tang & Dowell (2001) experiment")}
    angles = jnp.radians(jnp.array([0.0, 45.0, 90.0]))
    e = jax.vmap(lambda a: aj.equilibrium(wing, 0.0, (8, 4, 4), aj.StaticLoads(
        root_angle=a, gravity=9.807)))(angles)
    assert (np.asarray(e.status) == EquilibriumStatus.CONVERGED).all()
    sag = np.asarray(e.tip[:, 0])  # down
    lag = np.asarray(e.tip[:, 2])
    assert sag[0] == pytest.approx(exp[("tip_flapwise_displacement_m", 0.0)], rel=0.05)
    assert sag[1] == pytest.approx(exp[("tip_flapwise_displacement_m", 45.0)], rel=0.05)
    assert abs(sag[2]) < 1e-9
    assert lag[1] == pytest.approx(exp[("tip_chordwise_displacement_m", 45.0)], rel=0.05)
    assert lag[2] == pytest.approx(exp[("tip_chordwise_displacement_m", 90.0)], rel=0.05)
