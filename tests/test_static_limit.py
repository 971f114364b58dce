"""The static limit of a loaded wing (docs/theory.md §13.2): the lowest speed without a
stable equilibrium — divergence at zero load, a fold of the equilibrium branch under a
root angle, none at all where the weight alone is too much for the second-order model."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj

WING = aj.paper_wing(1)
MODES = (4, 2, 2)
TWO_DEGREES = aj.StaticLoads(root_angle=np.radians(2.0))


@pytest.mark.slow  # moved out of the 5-minute default tier (~10 s there)
def test_zero_loads_give_the_divergence_speed():
    dv = aj.divergence(WING, MODES)
    limit = aj.static_limit(WING, MODES, u_max=1.37 * float(dv.speed))
    assert limit.status == aj.Status.FOUND
    assert float(limit.speed) == pytest.approx(float(dv.speed), rel=1e-9)  # the bisection's
    stable = aj.static_limit(WING, MODES, u_max=0.9 * float(dv.speed))
    assert stable.status == aj.Status.NOT_FOUND and float(stable.speed) == np.inf


@pytest.mark.slow  # moved out of the 5-minute default tier (~55 s there)
def test_a_root_angle_folds_the_equilibrium_below_any_flutter_speed():
    """Case 1 at 2°: the equilibrium followed in speed is lost at a fold near 93 m/s
    (docs/theory.md §13.3) — converged just below, none just above — which is why the
    deformed flutter search there is not_converged."""
    limit = aj.static_limit(WING, MODES, TWO_DEGREES)
    assert limit.status == aj.Status.FOUND
    u = float(limit.speed)
    assert 90.0 < u < 96.0
    e = aj.equilibrium(WING, jnp.array([0.5 * u, u * (1 - 1e-6), u * (1 + 1e-6)]), MODES,
                       TWO_DEGREES)
    assert e.status.tolist()[:2] == [aj.EquilibriumStatus.CONVERGED] * 2
    assert e.status.tolist()[2] in (aj.EquilibriumStatus.NO_EQUILIBRIUM,
                                    aj.EquilibriumStatus.NOT_CONVERGED)
    # the last stable tip, just below the fold (where q varies as the root of the distance)
    np.testing.assert_allclose(np.asarray(limit.tip), np.asarray(e.tip[1]), rtol=1e-2)
    assert float(limit.tip_deflection) > 0  # the lift bends it up
    assert aj.flutter(WING, MODES, loads=TWO_DEGREES).status == aj.Status.NOT_CONVERGED


@pytest.mark.slow  # moved out of the 5-minute default tier (~27 s there)
def test_no_stable_equilibrium_at_rest_and_bad_input():
    """The HALE wing under its full weight has no stable equilibrium even at rest
    (docs/theory.md §13.5); bad arguments are refused, bad traced loads get a status."""
    hale = aj.static_limit(aj.hale_wing(), (8, 4, 4), aj.StaticLoads(gravity=9.807))
    assert hale.status == aj.Status.UNSTABLE_AT_START and float(hale.speed) == 0.0
    with pytest.raises(aj.AerojaxInputError, match="u_max = -1.0 is not allowed"):
        aj.static_limit(WING, MODES, u_max=-1.0)
    with pytest.raises(aj.AerojaxInputError, match="n_grid = 1 is not allowed"):
        aj.static_limit(WING, MODES, n_grid=1)
    with pytest.raises(aj.AerojaxInputError, match="loads = 3 is not allowed"):
        aj.static_limit(WING, MODES, 3)
    batch = jax.vmap(lambda a: aj.static_limit(WING, MODES, aj.StaticLoads(root_angle=a)))(
        jnp.array([np.radians(2.0), jnp.nan]))
    assert batch.status.tolist() == [aj.Status.FOUND, aj.Status.INVALID_INPUT]
    assert np.isnan(float(batch.speed[1]))


@pytest.mark.slow  # moved out of the 5-minute default tier (~11 s there)
def test_a_linear_section_under_incidence_keeps_its_equilibrium_to_divergence():
    """The typical section has no structural nonlinearity: under a root angle its
    equilibrium K(U)⁻¹F exists (converged, however ill-conditioned K(U) gets) up to the
    divergence speed, which is therefore its static limit."""
    section, loads = aj.hodges_pierce_section(), aj.StaticLoads(root_angle=np.radians(1.0))
    u_d = float(aj.divergence(section).speed)
    near = u_d * (1 - jnp.array([1e-1, 1e-2, 1e-3, 1e-4]))
    e = aj.equilibrium(section, near, loads=loads)
    assert e.status.tolist() == [aj.EquilibriumStatus.CONVERGED] * 4
    twist = np.asarray(e.tip_twist)  # θ* = α₀ (U/U_D)² / (1 − (U/U_D)²)
    ratio = (np.asarray(near) / u_d) ** 2
    np.testing.assert_allclose(twist, np.radians(1.0) * ratio / (1 - ratio), rtol=1e-8)
    limit = aj.static_limit(section, loads=loads)
    assert limit.status == aj.Status.FOUND
    assert float(limit.speed) == pytest.approx(u_d, rel=1e-9)
