"""The structural-model and aerodynamic-model interfaces (docs/architecture.md): the
solvers use only them, so a model written outside aerojax runs through every analysis,
and the aerodynamic models are objects whose parameters reach the searches."""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import aerojax as aj
from aerojax.linear.pk import matched_point_residual
from aerojax.model.typical_section import SECTION
from aerojax.static.loaded import frequency_system

LPW = aj.lee_price_wong_section()


class ScaledSection(aj.StructuralModel):
    """Lee–Price–Wong's section on the coordinates q = (h/b, α): a structural model that
    aerojax does not know, implemented only through the interface. Its physics is the
    section's, so every answer must be the section's."""

    section: aj.TypicalSection
    runaway_limit = 10.0

    # the strip data the aerodynamics read
    semichord = property(lambda self: self.section.semichord)
    a_h = property(lambda self: self.section.a_h)
    rho = property(lambda self: self.section.rho)
    pitch_rate_moment = property(lambda self: self.section.pitch_rate_moment)
    name = property(lambda self: "scaled section")

    def reference_speed(self):
        return self.section.reference_speed()

    def invalid_input(self):
        return self.section.invalid_input()

    def neutralized(self, where):
        return eqx.tree_at(lambda m: m.section, self, self.section.neutralized(where))

    def _scale(self):
        return jnp.diag(jnp.stack([self.section.semichord, jnp.ones(())]))

    def layout(self, modes):
        return SECTION

    @property
    def reference_length(self):
        return self.section.semichord

    def structural_system(self, modes, *, include_lag=True):
        t = self._scale()
        s = self.section.structural_system()
        return aj.ModalSystem(t @ s.mass @ t, t @ s.damping @ t, t @ s.stiffness @ t)

    def strip_projection(self, modes):
        t = self._scale()
        return lambda strip: t @ strip @ t

    def nonlinear_potential(self, q, modes):
        return self.section.nonlinear_potential(self._scale() @ q)

    def rest_state(self, modes):
        return self.section.rest_state()


SCALED = ScaledSection(LPW)


def test_structural_model_is_abstract():
    with pytest.raises(TypeError, match="abstract"):
        aj.StructuralModel()


@pytest.mark.parametrize("aero", ["quasi_steady", "wagner", "theodorsen"])
@pytest.mark.slow  # moved out of the 5-minute default tier (~20 s there)
def test_a_new_structural_model_runs_through_flutter(aero):
    ours, ref = aj.flutter(SCALED, aero=aero), aj.flutter(LPW, aero=aero)
    assert int(ours.status) == int(ref.status) == 0
    assert float(ours.speed) == pytest.approx(float(ref.speed), rel=1e-9)
    assert float(ours.frequency) == pytest.approx(float(ref.frequency), rel=1e-9)


@pytest.mark.slow  # moved out of the 5-minute default tier (~9 s there)
def test_a_new_structural_model_runs_through_divergence_eigenvalues_and_time():
    hp = aj.hodges_pierce_section()
    scaled_hp = ScaledSection(hp)
    assert float(aj.divergence(scaled_hp).speed) == pytest.approx(
        float(aj.divergence(hp).speed), rel=1e-9)
    speeds = jnp.linspace(0.5, 5.0, 7)
    ours = np.sort_complex(np.asarray(aj.eigenvalues(SCALED, speeds, track=False).values))
    ref = np.sort_complex(np.asarray(aj.eigenvalues(LPW, speeds, track=False).values))
    np.testing.assert_allclose(ours, ref, rtol=1e-9, atol=1e-12)
    cubic = LPW.replace(cubic_pitch=3.0)
    a = aj.simulate(ScaledSection(cubic), 6.0, t_end=20.0, n_save=201, aero="wagner")
    b = aj.simulate(cubic, 6.0, t_end=20.0, n_save=201, aero="wagner")
    assert int(a.status) == int(b.status) == 0
    np.testing.assert_allclose(np.asarray(a.tip_twist), np.asarray(b.tip_twist), atol=1e-9)
    np.testing.assert_allclose(np.asarray(a.tip_flap) * float(LPW.semichord),
                               np.asarray(b.tip_flap), atol=1e-9)


@pytest.mark.slow  # moved out of the 5-minute default tier (~33 s there)
def test_aero_names_and_objects_agree():
    wing = aj.paper_wing(1)
    for name, obj in (("quasi_steady", aj.QuasiSteady()), ("wagner", aj.Wagner()),
                      ("theodorsen", aj.Theodorsen())):
        assert aj.as_aero(name) == obj and aj.as_aero(obj) is obj
        assert float(aj.flutter(wing, aero=name).speed) == float(aj.flutter(wing, aero=obj).speed)


@pytest.mark.slow  # moved out of the 5-minute default tier (~9 s there)
def test_wagner_coefficients_reach_the_search():
    """A Wagner model with other coefficients is a different model: its flutter point is
    a matched point of *its* C(k) = 1 − Σψ_j ik/(ik + ε_j) (not of Jones'), and with
    vanishing lags it tends to quasi-steady strip theory."""
    custom = aj.Wagner(psi=(0.2, 0.3), eps=(0.1, 0.5))
    res = aj.flutter(LPW, aero=custom)
    jones = aj.flutter(LPW, aero="wagner")
    assert int(res.status) == 0
    assert abs(float(res.speed) / float(jones.speed) - 1) > 1e-3
    y = jnp.stack([res.speed, res.frequency])
    system = frequency_system(LPW, SECTION)
    scale = float(jnp.max(jnp.abs(matched_point_residual(system, custom, y * 1.01))))
    assert float(jnp.max(jnp.abs(matched_point_residual(system, custom, y)))) < 1e-8 * scale
    assert float(jnp.max(jnp.abs(matched_point_residual(system, aj.Wagner(), y)))) > \
        1e-4 * scale
    tiny = aj.Wagner(psi=(1e-12, 1e-12), eps=(0.0455, 0.3))
    assert float(aj.flutter(LPW, aero=tiny).speed) == pytest.approx(
        float(aj.flutter(LPW, aero="quasi_steady").speed), rel=1e-8)


@pytest.mark.parametrize("make, match", [
    (lambda: aj.Wagner(psi=(0.6, 0.5)), r"psi = \(0.6, 0.5\).*ψ₁ \+ ψ₂ = 1.1"),
    (lambda: aj.Wagner(eps=(0.1,)), "eps = "),
    (lambda: aj.Wagner(psi=(0.1, -0.2)), "psi = "),
    (lambda: aj.Wagner(eps=(0.1, math.inf)), "eps = "),
    (lambda: aj.as_aero("doublet_lattice"), "'doublet_lattice'"),
    (lambda: aj.as_aero(3), "aero = 3"),
    (lambda: aj.simulate(LPW, 5.0, t_end=1.0, aero=aj.Theodorsen()), "time integration"),
    (lambda: aj.flutter(LPW, aero=aj.Wagner(), method="routh"), "Routh"),
])
def test_bad_aerodynamic_models_are_refused(make, match):
    with pytest.raises(aj.AerojaxInputError, match=match):
        make()


def test_solvers_never_ask_which_structural_model_they_hold():
    """Outside the model layer (and the CLI, whose options belong to one model or the
    other) no ``isinstance`` names a structural model."""
    import ast
    import pathlib

    models = {"Wing", "TypicalSection", "NondimensionalWing", "SectionCoordinates"}
    root = pathlib.Path(aj.__file__).parent
    found = []
    for floor in ("aero", "linear", "nonlinear", "studies", "plots"):
        for path in (root / floor).glob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if (isinstance(node, ast.Call) and getattr(node.func, "id", "") == "isinstance"
                        and models & {getattr(n, "id", getattr(n, "attr", ""))
                                      for n in ast.walk(node.args[1])}):
                    found.append(f"{path.relative_to(root)}:{node.lineno}")
    assert not found, found


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
def test_aero_objects_are_accepted_by_every_analysis():
    nd = aj.paper_wing_parameters(1)
    by_name = aj.sweep(nd, {"mu": [18.0, 22.0]}, (2, 1, 1), aero="wagner")
    by_object = aj.sweep(nd, {"mu": [18.0, 22.0]}, (2, 1, 1), aero=aj.Wagner())
    assert np.all(np.asarray(by_object.status) == 0)
    np.testing.assert_array_equal(np.asarray(by_name.speed),
                                  np.asarray(by_object.speed))
    assert float(aj.divergence(LPW, aero=aj.Theodorsen()).speed) == float(
        aj.divergence(LPW).speed)
    cubic = LPW.replace(cubic_pitch=3.0)
    kw = dict(t_max=400.0, segment=40.0, sample_dt=0.2)
    a = aj.lco(cubic, 6.6, aero=aj.Wagner(), **kw)
    b = aj.lco(cubic, 6.6, aero="wagner", **kw)
    assert int(a.status) == int(b.status) == int(aj.LCOStatus.LCO)
    np.testing.assert_array_equal(np.asarray(a.tip_amplitude), np.asarray(b.tip_amplitude))


def test_a_fallback_answer_differentiates_cleanly():
    """A concrete call whose fast search could not certify returns the fallback's answer;
    under jax.grad its derivative must be the fallback's, not NaN from the discarded one
    (regression: Pazy's Theodorsen flutter gave a finite speed with NaN gradients)."""
    from aerojax.linear.boundary import replace_not_converged

    class Result(eqx.Module):
        speed: jnp.ndarray
        status: jnp.ndarray

    def speed(x):
        uncertified = Result(x + jnp.sqrt(0.0 * x), jnp.asarray(aj.Status.NOT_CONVERGED))
        fallback = Result(x**2, jnp.asarray(aj.Status.FOUND))
        return replace_not_converged(uncertified, fallback).speed

    assert float(jax.grad(speed)(3.0)) == 6.0
    batch = replace_not_converged(
        Result(jnp.array([1.0, 2.0]), jnp.array([0, 3])),
        Result(jnp.array([5.0, 6.0]), jnp.array([0, 0])))
    np.testing.assert_array_equal(np.asarray(batch.speed), [1.0, 6.0])
