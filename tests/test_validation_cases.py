"""Validation on published benchmarks (docs/theory.md §9.6): every row of
``aerojax validate`` within its stated tolerance, plus the presets and TOML examples."""

from pathlib import Path

import numpy as np
import pytest

import aerojax
from aerojax.model.benchmark_wings import (
    BENCHMARK_WINGS,
    benchmark_wing,
    goland_wing,
    hale_wing,
    hodges_pierce_section,
    lee_price_wong_section,
)
from aerojax.model.typical_section import TypicalSection
from aerojax.model.wing_file import load_wing
from aerojax.studies.validation import format_table, validation_table

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def table():
    return validation_table()


EXPECTED_ROWS = 12


def test_every_published_value_is_reproduced(table):
    assert len(table) == EXPECTED_ROWS
    failed = [r for r in table if not r.passed]
    assert not failed, format_table(failed)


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
    assert len(lines) == EXPECTED_ROWS + 2
    assert "FAIL" not in text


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


def test_cli_validate_prints_the_table(table, monkeypatch, capsys):
    import dataclasses

    import aerojax.studies.validation
    from aerojax.cli import main

    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    monkeypatch.setattr(aerojax.studies.validation, "validation_table", lambda: table)
    assert main(["validate"]) == 0
    out = capsys.readouterr().out
    assert "Goland wing" in out and "137.2" in out and "FAIL" not in out
    assert main(["validate", "--json"]) == 0
    assert '"all_passed": true' in capsys.readouterr().out
    broken = [dataclasses.replace(table[0], value=7.0), *table[1:]]
    monkeypatch.setattr(aerojax.studies.validation, "validation_table", lambda: broken)
    assert main(["validate"]) == 1
    assert "FAIL" in capsys.readouterr().out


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
