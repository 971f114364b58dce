"""Validation on published benchmarks (docs/theory.md §9.6, §11.4): every row of
``aerojax validate`` within its stated tolerance — the known deviations within their outer
bound —, the frequency equations of the tip-body rows, plus the presets and TOML examples."""

import dataclasses
import math
import re
from pathlib import Path

import beam_reference as ref
import numpy as np
import pytest

import aerojax
import aerojax.studies.validation as validation
from aerojax.model.benchmark_wings import (
    BENCHMARK_WINGS,
    benchmark_wing,
    goland_wing,
    hale_wing,
    hodges_pierce_section,
    lee_price_wong_section,
)
from aerojax.model.closed_forms import tip_inertia_torsion_betas, tip_mass_flap_betas
from aerojax.model.typical_section import TypicalSection
from aerojax.model.wing_file import load_wing
from aerojax.studies.validation import (
    ValidationRow,
    all_passed,
    benchmark_rows,
    deformed_wing_rows,
    format_table,
    pazy_modal_published,
    pazy_rows,
    pazy_strip_published,
    tang_dowell_rows,
    tip_body_rows,
    validation_table,
)

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def table():
    """The typical-section, Goland and HALE rows (docs/theory.md §9.6)."""
    return benchmark_rows()


@pytest.fixture(scope="module")
def tip_rows():
    return tip_body_rows()


@pytest.fixture(scope="module")
def td_rows():
    return tang_dowell_rows()


@pytest.fixture(scope="module")
def pazy():
    return pazy_rows()


@pytest.fixture(scope="module")
def deformed():
    return deformed_wing_rows()


#: Rows of ``aerojax validate`` per group, in the order of validation_table.
GROUP_ROWS = {"benchmark_rows": 12, "tip_body_rows": 4, "pazy_rows": 11,
              "tang_dowell_rows": 3, "deformed_wing_rows": 6}
EXPECTED_ROWS = 36
OUTSIDE = "outside (docs/theory.md §11.4)"


def test_every_published_value_is_reproduced(table):
    assert len(table) == GROUP_ROWS["benchmark_rows"]
    failed = [r for r in table if not r.passed]
    assert not failed, format_table(failed)


def test_validation_table_joins_the_groups_in_order(monkeypatch):
    assert sum(GROUP_ROWS.values()) == EXPECTED_ROWS
    for name, n in GROUP_ROWS.items():
        stub = [ValidationRow(name, str(k), 1.0, 1.0, 0.01) for k in range(n)]
        monkeypatch.setattr(validation, name, lambda stub=stub, **_: stub)
    rows = validation_table()
    assert len(rows) == EXPECTED_ROWS
    assert [r.case for r in rows] == [name for name, n in GROUP_ROWS.items()
                                      for _ in range(n)]


@pytest.mark.parametrize("quantity, published, tolerance", [
    ("flutter U* (Wagner, Jones 2-lag)", 6.2851, 1e-3),
    ("divergence U/(b w_theta) vs sqrt(mu r^2/(1+2a))", np.sqrt(8.0), 1e-9),
    ("flutter U/(b w_theta) (Theodorsen)", 2.2, 0.03),
    ("flutter speed [m/s] (Theodorsen)", 137.2, 0.02),
    ("flutter frequency [rad/s] (Theodorsen)", 70.7, 0.02),
    ("divergence [m/s]", 37.29, 0.02),
    ("flutter speed [m/s] (Theodorsen)", 32.21, 0.03),
    ("flutter frequency [rad/s] (Theodorsen)", 22.61, 0.03),
])
def test_published_value_and_tolerance(table, quantity, published, tolerance):
    """The table compares against the published numbers of docs/theory.md §9.6, not others."""
    rows = [r for r in table if r.quantity == quantity and abs(r.published - published) < 1e-9]
    assert len(rows) == 1
    assert rows[0].tolerance == tolerance
    assert abs(rows[0].value / published - 1) <= tolerance


def test_quasi_steady_far_below_unsteady_on_hodges_pierce(table):
    ratio = [r for r in table if "quasi-steady / Theodorsen" in r.quantity][0]
    assert ratio.value < 0.5


def test_hale_divergence_matches_strip_closed_form(table):
    row = [r for r in table if "strip closed form" in r.quantity][0]
    assert abs(row.relative_error) < 1e-9  # (the issue asks 1 %: strip theory is exact here)


def test_table_formatting(table):
    text = format_table(table)
    lines = text.splitlines()
    assert lines[0].split()[:2] == ["case", "quantity"]
    assert len(lines) == len(table) + 2
    assert "FAIL" not in text


def test_frequency_equations_match_the_scipy_reference():
    """The package's numpy solutions (bracketing + bisection) against tests/beam_reference.py
    (scipy brentq): 1 + cos β cosh β + r β (cos β sinh β − sin β cosh β) = 0 and
    β tan β = q."""
    for r in (0.0, 0.5, 3.0, 1e3):
        np.testing.assert_allclose(tip_mass_flap_betas(r, 6), ref.tip_mass_flap_betas(r, 6),
                                   rtol=1e-13)
    np.testing.assert_allclose(tip_mass_flap_betas(0.0, 2), [1.8751040687, 4.6940911330],
                               rtol=1e-10)
    for q in (0.2, 1.0, 50.0, math.inf):
        np.testing.assert_allclose(tip_inertia_torsion_betas(q, 6),
                                   ref.tip_inertia_torsion_betas(q, 6), rtol=1e-13)
    beta = tip_mass_flap_betas(0.5, 2)
    residual = (1 + np.cos(beta) * np.cosh(beta)
                + 0.5 * beta * (np.cos(beta) * np.sinh(beta) - np.sin(beta) * np.cosh(beta)))
    assert np.all(np.abs(residual / np.cosh(beta)) < 1e-13)


@pytest.mark.parametrize("call, match", [
    (lambda: tip_mass_flap_betas(-0.1), r"mass_ratio = -0.1 .*\[0, 1e\+06\]"),
    (lambda: tip_mass_flap_betas("0.5"), "mass_ratio = '0.5'"),
    (lambda: tip_mass_flap_betas([0.5, 1.0]), "mass_ratio = .*one number"),
    (lambda: tip_mass_flap_betas(1e7), "mass_ratio = 10000000.0"),
    (lambda: tip_mass_flap_betas(0.5, 0), r"n = 0 .*\[1, 100\]"),
    (lambda: tip_inertia_torsion_betas(0.0), r"inertia_ratio = 0.0 .*> 0"),
    (lambda: tip_inertia_torsion_betas(math.nan), "inertia_ratio = nan"),
    (lambda: tip_inertia_torsion_betas(1.0, 2.5), "n = 2.5"),
])
def test_frequency_equations_refuse_bad_input(call, match):
    with pytest.raises(aerojax.AerojaxInputError, match=match):
        call()


def test_tip_body_rows_match_the_frequency_equations(tip_rows):
    """Uniform tables with a tip mass / tip inertia on the default finite-element basis:
    within 1e-6 of the closed forms (measured 8.7e-10, 1.6e-7; 2.3e-11, 7.0e-8)."""
    assert len(tip_rows) == GROUP_ROWS["tip_body_rows"]
    exact = np.r_[ref.tip_mass_flap_betas(0.5, 2) ** 2, ref.tip_inertia_torsion_betas(0.2, 2)]
    for row, published in zip(tip_rows, exact):
        assert row.kind == "relative" and row.tolerance == 1e-6
        assert row.published == pytest.approx(published, rel=1e-13)
        assert row.passed, format_table([row])


def test_published_pazy_values_are_read_from_the_shipped_files():
    modal = pazy_modal_published()
    for label, hz in (("OOP1", 4.1906337911068), ("OOP2", 28.4932410767668),
                      ("T1", 41.8789275017143), ("OOP3", 83.0645861673193),
                      ("IP1", 105.891903791132)):
        assert modal[label] == hz
    strip = pazy_strip_published()
    assert strip["NASTRAN SOL145"] == dict(flutter=82.9041, frequency=18.1703,
                                           divergence=85.4947)
    # the table swaps UM/NAST's two speeds; the V-g curves tell them apart
    assert strip["UM/NAST beam"] == dict(flutter=83.6168, frequency=17.7247,
                                         divergence=83.6014)


@pytest.mark.slow
def test_pazy_rows(pazy):
    """In-vacuo frequencies within 2 % of UM/NAST, Theodorsen flutter within 3 % / 5 % of
    SOL145 and UM/NAST (as tests/test_spanwise.py); divergence a known deviation (+4.7 %,
    +7.0 %) that must stay within 10 %."""
    assert len(pazy) == GROUP_ROWS["pazy_rows"]
    expected = [("OOP1 [Hz]", 4.1906337911068, 0.02), ("OOP2 [Hz]", 28.4932410767668, 0.02),
                ("T1 [Hz]", 41.8789275017143, 0.02), ("OOP3 [Hz]", 83.0645861673193, 0.02),
                ("IP1 [Hz]", 105.891903791132, 0.02),
                ("flutter speed [m/s] (Theodorsen) vs NASTRAN SOL145", 82.9041, 0.03),
                ("flutter frequency [Hz] (Theodorsen) vs NASTRAN SOL145", 18.1703, 0.05),
                ("flutter speed [m/s] (Theodorsen) vs UM/NAST beam", 83.6168, 0.03),
                ("flutter frequency [Hz] (Theodorsen) vs UM/NAST beam", 17.7247, 0.05)]
    for row, (quantity, published, tolerance) in zip(pazy, expected):
        assert (row.quantity, row.published, row.tolerance) == (quantity, published, tolerance)
        assert row.kind == "relative" and row.passed, format_table([row])
    divergence = pazy[len(expected):]
    assert [r.published for r in divergence] == [85.4947, 83.6014]
    for row in divergence:
        assert row.kind == "known_deviation" and (row.tolerance, row.bound) == (0.03, 0.10)
        assert 0.03 < row.relative_error <= 0.10  # measured +4.66e-2, +7.03e-2
        assert row.passed and not row.within_tolerance and row.result == OUTSIDE


def test_tang_dowell_rows_are_known_deviations_within_their_bound(td_rows):
    """Measured 2.549 / 13.80 / 26.17 Hz against 2.277 / 15.00 / 22.66: outside the 5 %
    asked (the data set, docs/theory.md §11.4), and must stay within 15 %."""
    assert [(r.quantity, r.published) for r in td_rows] == [
        ("flap OOP1 [Hz] vs measured", 2.549), ("chord IP1 [Hz] vs measured", 13.80),
        ("torsion T1 [Hz] vs measured", 26.17)]
    for row, (lo, hi) in zip(td_rows, ((-0.12, -0.10), (0.08, 0.10), (-0.14, -0.12))):
        assert row.kind == "known_deviation" and (row.tolerance, row.bound) == (0.05, 0.15)
        assert lo < row.relative_error < hi, row  # measured -10.7 %, +8.7 %, -13.4 %
        assert row.passed and not row.within_tolerance and row.result == OUTSIDE
    text = format_table(td_rows)
    assert text.count(OUTSIDE) == 3 and "5 %" in text and "FAIL" not in text


def test_known_deviation_rows_fail_beyond_their_bound():
    row = ValidationRow("c", "q", 100.0, 107.0, 0.03, kind="known_deviation", bound=0.10,
                        explained="docs/theory.md §11.4")
    assert row.passed and not row.within_tolerance and row.result == OUTSIDE
    assert row.criterion == "3 %" and all_passed([row])
    inside = dataclasses.replace(row, value=101.0)
    assert inside.passed and inside.result == "pass"
    beyond = dataclasses.replace(row, value=111.0)
    assert not beyond.passed and beyond.result == "FAIL (beyond ±10 %)"
    assert not all_passed([row, beyond])
    assert not dataclasses.replace(row, value=math.nan).passed
    with pytest.raises(ValueError, match="bound > tolerance"):
        ValidationRow("c", "q", 1.0, 1.0, 0.03, kind="known_deviation", bound=0.03,
                      explained="x")
    with pytest.raises(ValueError, match="kind"):
        ValidationRow("c", "q", 1.0, 1.0, 0.03, kind="loose")


@pytest.mark.parametrize("name, preset", [("goland", goland_wing), ("hale", hale_wing)])
def test_toml_examples_equal_the_presets(name, preset):
    loaded = aerojax.as_wing(load_wing(EXAMPLES / f"{name}.toml"))
    wing = preset()
    for field in ("span", "chord", "a_h", "x_alpha", "mass", "inertia", "ei_flap", "ei_lag",
                  "gj", "rho", "c_flap", "c_torsion"):
        assert float(getattr(loaded, field)) == float(getattr(wing, field)), field
    assert loaded.pitch_rate_moment is False


def test_presets_by_name():
    assert set(BENCHMARK_WINGS) == {"goland", "hale", "typical-section-lpw",
                                    "typical-section-hp", "pazy", "pazy-te-mass",
                                    "tang-dowell"}
    assert isinstance(benchmark_wing("typical-section-hp"), TypicalSection)
    with pytest.raises(aerojax.AerojaxInputError, match="goland"):
        benchmark_wing("golland")


def test_typical_section_presets_in_published_parameters():
    lpw, hp = lee_price_wong_section(), hodges_pierce_section()
    assert abs(lpw.mu - 100) < 1e-12 and abs(lpw.r_alpha - 0.5) < 1e-15
    assert abs(lpw.omega_plunge / lpw.omega_torsion - 0.2) < 1e-15
    assert abs(hp.mu - 20) < 1e-12 and abs(hp.r_alpha**2 - 6 / 25) < 1e-15
    assert abs(hp.omega_plunge / hp.omega_torsion - 0.4) < 1e-15


def test_cli_validate_prints_the_table(table, td_rows, monkeypatch, capsys):
    import json

    from aerojax.cli import main

    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    rows = [*table, *td_rows]
    monkeypatch.setattr(validation, "validation_table", lambda: rows)
    assert main(["validate"]) == 0
    out = capsys.readouterr().out
    assert "Goland wing" in out and "137.2" in out and "FAIL" not in out
    assert out.count(OUTSIDE) == 3
    assert main(["validate", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["all_passed"] is True
    assert [r["kind"] for r in data["rows"]].count("known_deviation") == 3
    known = data["rows"][-1]
    assert known["result"] == OUTSIDE and known["within_tolerance"] is False
    assert known["passed"] is True and known["bound"] == 0.15 and known["tolerance"] == "5 %"
    assert data["rows"][0]["kind"] == "relative" and data["rows"][0]["bound"] is None
    broken = [dataclasses.replace(rows[0], value=7.0), *rows[1:]]
    monkeypatch.setattr(validation, "validation_table", lambda: broken)
    assert main(["validate"]) == 1
    assert "FAIL" in capsys.readouterr().out
    regressed = [*rows[:-1], dataclasses.replace(rows[-1], value=0.5 * rows[-1].published)]
    monkeypatch.setattr(validation, "validation_table", lambda: regressed)
    assert main(["validate"]) == 1
    assert "FAIL (beyond ±15 %)" in capsys.readouterr().out


def _cli_json(args, capsys):
    import json

    from aerojax.cli import main

    assert main(args) == 0
    return json.loads(capsys.readouterr().out)


def test_cli_flutter_with_presets_and_aero(monkeypatch, capsys):
    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    goland = _cli_json(["flutter", "--wing", "goland", "--aero", "theodorsen",
                        "--modes", "4", "2", "1", "--json"], capsys)
    assert goland["aero"] == "theodorsen" and goland["status"] == "found"
    assert abs(goland["flutter_speed"] / 137.2 - 1) < 0.02
    assert abs(2 * np.pi * goland["flutter_frequency_hz"] / 70.7 - 1) < 0.02
    lpw = _cli_json(["flutter", "--wing", "typical-section-lpw", "--aero", "wagner", "--json"],
                    capsys)
    assert abs(lpw["flutter_speed"] / 6.2851 - 1) < 1e-3
    assert lpw["divergence_status"] == "not_found"  # elastic axis at the quarter chord
    hale = _cli_json(["flutter", "--wing", str(EXAMPLES / "hale.toml"), "--aero", "theodorsen",
                      "--modes", "4", "2", "1", "--json"], capsys)
    assert abs(hale["flutter_speed"] / 32.21 - 1) < 0.03
    assert abs(hale["divergence_speed"] / 37.29 - 1) < 0.02


def test_cli_rejects_unknown_aero(monkeypatch, capsys):
    from aerojax.cli import main

    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    assert main(["flutter", "--wing", "goland", "--aero", "vortex"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--aero" in err


def test_tang_dowell_deformed_rows_pass_against_the_measurement(deformed):
    """Gravity sag and chordwise deflection (no flow, root angle 0–90°) within 5 %, tip
    deflection and twist at 1° in the airstream within 10 % (docs/theory.md §13.5)."""
    rows = deformed
    assert len(rows) == GROUP_ROWS["deformed_wing_rows"]
    failed = [r for r in rows if not r.passed or r.kind != "relative"]
    assert not failed, format_table(failed)
    assert {r.tolerance for r in rows} == {0.05, 0.10}


#: The site's validation page, whose table is what ``aerojax validate`` prints.
VALIDATION_PAGE = Path(__file__).resolve().parent.parent / "docs" / "validation.md"


def _page_table() -> str:
    """The plain-text table of the validation page (its block after ``$ aerojax validate``)."""
    text = VALIDATION_PAGE.read_text(encoding="utf-8")
    block = re.search(r"```text\n\$ aerojax validate\n(.*?)\n```", text, re.DOTALL)
    assert block, "docs/validation.md: no ```text block starting '$ aerojax validate'"
    return block.group(1)


def _cells(table: str) -> list[list[str]]:
    """Each body row's cells, cut where the dashes under the header start."""
    lines = table.splitlines()
    starts = [m.start() for m in re.finditer(r"-+", lines[1])] + [None]
    return [[line[a:b].strip() for a, b in zip(starts, starts[1:])] for line in lines[2:]]


def test_validation_page_rows_are_what_aerojax_validate_prints(table, tip_rows, td_rows,
                                                                deformed):
    """Every row of docs/validation.md but the Pazy ones, cell by cell, against the rows
    computed here (the Pazy rows, slow to compute, in the test below)."""
    page = _cells(_page_table())
    assert len(page) == EXPECTED_ROWS
    pazy = [None] * GROUP_ROWS["pazy_rows"]  # in the order of validation_table
    expected = [*table, *tip_rows, *pazy, *td_rows, *deformed]
    assert sum(r[0].startswith("Pazy wing") for r in page) == len(pazy)
    stale = [(got, want) for got, row in zip(page, expected) if row is not None
             for want in [_cells(format_table([row]))[0]] if got != want]
    assert not stale, ("docs/validation.md is stale: paste the output of aerojax validate "
                       f"(on the page, computed now): {stale}")


@pytest.mark.slow
def test_validation_page_is_what_aerojax_validate_prints(table, tip_rows, pazy, td_rows,
                                                          deformed):
    """The whole table, character for character (the Pazy rows take ~1 min)."""
    rows = [*table, *tip_rows, *pazy, *td_rows, *deformed]
    assert _page_table() == format_table(rows), "paste the output of aerojax validate"
