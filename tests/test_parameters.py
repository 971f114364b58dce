"""Parameters by name (aerojax.studies.parameters): fields and station-table entries,
swept and tuned like any field."""

from pathlib import Path

import numpy as np
import pytest

import aerojax as aj
from aerojax.studies import parameters

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
MODES = (3, 2, 1)


@pytest.fixture(scope="module")
def wing():
    return aj.load_wing(EXAMPLES / "stepped_wing.toml")


def test_entries_read_and_write_one_element_or_one_mass(wing):
    assert float(parameters.get(wing, "gj[1]")) == float(wing.gj[1])
    # a column given once for all elements still has one entry per element
    assert float(parameters.get(wing, "cg_offset[2]")) == float(wing.cg_offset[0])
    changed = parameters.with_values(wing, {"gj[1]": 50.0, "cg_offset[2]": 0.0,
                                            "masses.chordwise[0]": -0.01, "rho": 1.0})
    np.testing.assert_array_equal(changed.gj, [wing.gj[0], 50.0, wing.gj[2]])
    np.testing.assert_array_equal(changed.cg_offset, [wing.cg_offset[0]] * 2 + [0.0])
    assert float(changed.masses.chordwise[0]) == -0.01 and float(changed.rho) == 1.0
    assert float(parameters.get(aj.paper_wing(1), "a_h")) == float(aj.paper_wing(1).a_h)


@pytest.mark.parametrize("name, match", [
    ("gj[3]", r"gj\[3\].*3 entries"),
    ("stiffness", r"must be a parameter of SpanwiseWing \(stations, .*gj.*table entry"),
    ("masses.weight[0]", "masses.weight"),
    ("divisions", "divisions"),
    ("name", "'name'"),
])
def test_unknown_names_are_refused(wing, name, match):
    with pytest.raises(aj.AerojaxInputError, match=match):
        parameters.check_name(wing, name, "grid field")


def test_a_written_entry_is_validated(wing):
    with pytest.raises(aj.AerojaxInputError, match=r"elements.gj\[1\] = -1.0 \(element 1\)"):
        parameters.with_values(wing, {"gj[1]": -1.0})


@pytest.mark.slow  # moved out of the 5-minute default tier (~59 s there)
def test_sweep_over_table_entries_equals_direct_calls_with_exact_sensitivities(wing):
    grid = {"gj[1]": [40.0, 50.0], "masses.chordwise[0]": [-0.02, 0.0]}
    res = aj.sweep(wing, grid, MODES, sensitivities=("gj[1]",))
    assert res.speed.shape == (2, 2)
    for i, gj in enumerate(grid["gj[1]"]):
        for j, dx in enumerate(grid["masses.chordwise[0]"]):
            one = parameters.with_values(wing, {"gj[1]": gj, "masses.chordwise[0]": dx})
            direct = aj.flutter(one, MODES)
            np.testing.assert_allclose(float(res.speed[i, j]), float(direct.speed), rtol=1e-10)
    h = 1e-3
    up, down = (float(aj.flutter(parameters.with_values(
        wing, {"gj[1]": 40.0 + s, "masses.chordwise[0]": -0.02}), MODES).speed)
        for s in (h, -h))
    np.testing.assert_allclose(float(res.sensitivities["gj[1]"][0, 0]), (up - down) / (2 * h),
                               rtol=1e-5)


@pytest.mark.slow  # moved out of the 5-minute default tier (~11 s there)
def test_tune_moves_table_entries_and_raises_the_flutter_speed(wing):
    start = float(aj.flutter(wing, MODES).speed)
    res = aj.tune(wing, ["gj[2]", "masses.chordwise[0]"],
                  {"gj[2]": (20.0, 60.0), "masses.chordwise[0]": (-0.05, 0.05)}, MODES,
                  steps=4, verbose=False)
    assert float(res.speed) > start
    assert float(res.wing.gj[2]) != float(wing.gj[2])
    with pytest.raises(aj.AerojaxInputError, match=r"gj has shape \(3,\).*single number.*gj\[0\]"):
        aj.tune(wing, ["gj"], {"gj": (20.0, 60.0)}, MODES, steps=1, verbose=False)
