"""Program-size budgets: the main programs' jaxpr equation counts (sub-jaxprs counted) must
not creep past their budgets — the quasi-steady and the Theodorsen flutter programs, the
latter's certificate by the root count (its own program) — and the derivative of the
flutter speed must not differentiate the search (implicit function theorem): its tangent
program holds no ``while`` loop (the searches' loops) and is a small fraction of the value
program. ``benchmarks/latency.py`` prints the sizes (docs/architecture.md, "Program
size")."""

import jax
import pytest

import aerojax as aj
import aerojax.linear.pk as pk
from aerojax.aero.models import as_aero
from aerojax.core.program_size import equation_count, while_count
from aerojax.model.structure import model_and_layout

MODES = (4, 2, 2)

#: Budgets (equations), about 5 % above the sizes measured (docs/architecture.md).
BUDGETS = {"flutter": 4550, "flutter+grad": 7050, "divergence": 990, "tangent": 400,
           "theodorsen": 12080, "theodorsen certificate": 4070, "wagner": 2640}
#: The Theodorsen flutter speed's tangent program (slow: linearizing runs the search).
THEODORSEN_TANGENT_BUDGET = 840


def _theodorsen_speed(w):
    return aj.flutter(w, MODES, aero="theodorsen").speed


@pytest.fixture(scope="module")
def programs():
    nd = aj.paper_wing_parameters(1)
    wing = nd.to_wing()

    def speed(w):
        return aj.flutter(w, MODES).speed

    model, layout = model_and_layout(wing, MODES)
    return {
        "theodorsen": jax.make_jaxpr(_theodorsen_speed)(wing),
        "theodorsen certificate": jax.make_jaxpr(
            lambda w, s, f: pk._certificate(w, layout, as_aero("theodorsen"), None, s, f))(
            model, 100.0, 60.0),
        "flutter": jax.make_jaxpr(speed)(wing),
        "wagner": jax.make_jaxpr(lambda w: aj.flutter(w, MODES, aero="wagner").speed)(wing),
        "flutter+grad": jax.make_jaxpr(jax.value_and_grad(speed))(nd),
        "divergence": jax.make_jaxpr(lambda w: aj.divergence(w, MODES).speed)(wing),
        "tangent": jax.make_jaxpr(jax.linearize(speed, nd)[1])(nd),
    }


@pytest.mark.parametrize("name", sorted(BUDGETS))
def test_program_within_its_budget(programs, name):
    assert equation_count(programs[name]) <= BUDGETS[name]


@pytest.mark.slow  # ~10 s of tracing
def test_the_deformed_wing_flutter_program_within_its_budget():
    import math

    wing = aj.paper_wing_parameters(1).to_wing()

    def speed(angle):
        return aj.flutter(wing, MODES, loads=aj.StaticLoads(root_angle=angle)).speed

    program = jax.make_jaxpr(speed)(jax.numpy.asarray(math.radians(0.2)))
    assert equation_count(program) <= 10550  # 10 047 measured


def _no_search_in(tangent, value, loops):
    assert while_count(value) >= loops  # the search's loops
    assert while_count(tangent) == 0
    assert equation_count(tangent) < 0.1 * equation_count(value)


def test_gradient_does_not_differentiate_the_search(programs):
    _no_search_in(programs["tangent"], programs["flutter"], 3)


@pytest.mark.slow  # ~28 s: linearizing runs the Theodorsen search and its certificate
def test_theodorsen_gradient_does_not_differentiate_the_search(programs):
    nd = aj.paper_wing_parameters(1)
    tangent = jax.make_jaxpr(jax.linearize(_theodorsen_speed, nd)[1])(nd)
    assert equation_count(tangent) <= THEODORSEN_TANGENT_BUDGET
    _no_search_in(tangent, programs["theodorsen"], 2)  # the Wagner start's and the count's
