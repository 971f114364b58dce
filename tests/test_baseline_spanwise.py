"""aerojax's station-table wing against the independent numpy/scipy implementation in
benchmarks/baseline_spanwise.py (the baseline of benchmarks/real_wings.py).

The baseline is written from docs/theory.md §11 (closed-form element matrices, its own
eigen-solver calls, its own flutter search) and reads the Pazy tables from the shipped CSV
files itself, so agreement checks aerojax's station-table model, its finite-element basis,
its quasi-steady flutter search and its reverse-mode spanwise gradient independently.
"""

import importlib.util
import pathlib

import jax
import numpy as np
import pytest

import aerojax

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "baseline_spanwise.py"
_spec = importlib.util.spec_from_file_location("baseline_spanwise", _PATH)
bs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bs)

MODES = (8, 4, 1)


def test_baseline_reads_the_same_pazy_tables_as_the_preset():
    mine, preset = bs.pazy_tables(), bs.tables_from_wing(aerojax.pazy_wing())
    for key in ("stations", *bs.ELEMENT_COLUMNS):
        np.testing.assert_allclose(mine[key], preset[key], rtol=1e-15, atol=0, err_msg=key)
    for key in bs.MASS_COLUMNS:
        np.testing.assert_allclose(mine["masses"][key], preset["masses"][key], rtol=1e-15,
                                   atol=0, err_msg=key)
    for key in ("chord", "a_h", "rho", "pitch_rate_moment", "divisions"):
        assert mine[key] == pytest.approx(preset[key], rel=1e-15), key


def test_baseline_in_vacuo_frequencies_are_the_documented_ones():
    # docs/theory.md §11.4, (8, 6, 4): OOP1 / OOP2 / T1 / OOP3 = 4.188 / 28.33 / 41.88 / 81.92 Hz
    hz = bs.ModalModel(bs.pazy_tables(), (8, 6, 1)).vacuum_frequencies_hz()
    np.testing.assert_allclose(hz[:4], [4.188, 28.33, 41.88, 81.92], rtol=2e-4)


@pytest.mark.slow  # moved out of the 5-minute default tier (~18 s there)
def test_pazy_flutter_and_gradient_agree_with_the_baseline():
    """Quasi-steady U_F to 1e-8 (measured 7e-14) and dU_F with respect to a few entries
    (an element's GJ, EI_flap, distributed mass and inertia — 0 on the Pazy wing —, the
    tip mass, a chordwise offset and an interior station) to the accuracy of the
    baseline's finite differences (1e-6; measured <= 1.2e-7)."""
    wing = aerojax.pazy_wing()
    speed, grad = jax.value_and_grad(lambda w: aerojax.flutter(w, MODES).speed)(wing)
    tables = bs.pazy_tables()
    nominal = bs.flutter(tables, MODES)
    assert float(speed) == pytest.approx(nominal[0], rel=1e-8)
    assert float(speed) == pytest.approx(25.7353, rel=1e-5)  # the torsion branch, 40.1 Hz
    entries = [("element", "gj", 3), ("element", "ei_flap", 0), ("element", "mass", 10),
               ("element", "inertia", 7), ("masses", "mass", 15),
               ("masses", "chordwise", 12), ("masses", "station", 8)]
    for entry in entries:
        table, column, i = entry
        exact = float(getattr(grad.masses if table == "masses" else grad, column)[i])
        fd = bs.derivative(tables, entry, MODES, nominal=nominal)
        assert exact == pytest.approx(fd, rel=1e-6), (entry, exact, fd)
