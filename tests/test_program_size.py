"""Program-size budgets: the main programs' jaxpr equation counts (sub-jaxprs counted) must
not creep past their budgets, and the derivative of the flutter speed must not differentiate
the search (implicit function theorem): its tangent program holds no ``while`` loop (the
searches' loops) and is a small fraction of the value program. ``benchmarks/latency.py``
prints the sizes (docs/architecture.md, "Program size")."""

import jax
import pytest

import aerojax as aj
from aerojax.core.program_size import equation_count, while_count

MODES = (4, 2, 2)

#: Budgets (equations), about 5 % above the sizes measured (docs/architecture.md).
BUDGETS = {"flutter": 4550, "flutter+grad": 7050, "divergence": 990, "tangent": 400}


@pytest.fixture(scope="module")
def programs():
    nd = aj.paper_wing_parameters(1)
    wing = nd.to_wing()

    def speed(w):
        return aj.flutter(w, MODES).speed

    return {
        "flutter": jax.make_jaxpr(speed)(wing),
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
    assert equation_count(program) <= 17200  # 16 357 measured


def test_gradient_does_not_differentiate_the_search(programs):
    assert while_count(programs["flutter"]) >= 3  # the search's loops
    assert while_count(programs["tangent"]) == 0
    assert equation_count(programs["tangent"]) < 0.1 * equation_count(programs["flutter"])
