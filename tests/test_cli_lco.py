"""``aerojax lco`` and ``aerojax bifurcation`` (in-process through ``main``), and the
nonlinear step of ``aerojax paper`` (slow)."""

import csv
import json

import pytest
from cli_support import no_persistent_cache, run_main  # noqa: F401 (autouse fixture)

import aerojax
from aerojax.cli import COMMANDS


def test_registered():
    assert "lco" in COMMANDS and "bifurcation" in COMMANDS


@pytest.mark.slow  # moved out of the 5-minute default tier (~18 s there)
def test_lco_json_matches_library(capsys, tmp_path):
    png = tmp_path / "lco.png"
    code, out, err = run_main(capsys, "lco", "--case", "1", "--speed-ratio", "1.05", "--json",
                              "--plot", str(png))
    assert code == 0
    report = json.loads(out)
    for key in ("status", "tip_flap_amplitude_m", "tip_twist_amplitude_deg",
                "tip_lag_amplitude_m", "tip_lag_mean_m", "frequency_hz", "speed"):
        assert key in report
    wing = aerojax.paper_wing(1)
    u_f = float(aerojax.flutter(wing).speed)
    assert report["speed"] == pytest.approx(1.05 * u_f, rel=1e-12)
    ref = aerojax.lco(wing, 1.05 * u_f)
    assert report["status"] == "lco"
    assert report["tip_flap_amplitude_m"] == pytest.approx(float(ref.tip_amplitude[0]), rel=1e-9)
    assert report["tip_lag_mean_m"] == pytest.approx(float(ref.tip_mean[2]), rel=1e-9)
    assert 4e-3 < report["tip_flap_amplitude_m"] < 6e-3 and report["tip_lag_mean_m"] < 0
    assert png.stat().st_size > 0


@pytest.mark.slow  # moved out of the 5-minute default tier (~15 s there)
def test_lco_runaway_text(capsys):
    code, out, _ = run_main(capsys, "lco", "--case", "2", "--speed-ratio", "1.2")
    assert code == 0
    assert "status             runaway" in out and "amplitude n/a" in out


@pytest.mark.slow  # moved out of the 5-minute default tier (~13 s there)
def test_bifurcation_csv_and_plot(capsys, tmp_path):
    out_dir = tmp_path / "bif"
    code, out, err = run_main(capsys, "bifurcation", "--case", "1", "--ratios", "0.9:1.2:3",
                              "--out", str(out_dir), "--batch", "2")
    assert code == 0
    rows = list(csv.DictReader(open(out_dir / "bifurcation.csv")))
    assert [r["status"] for r in rows] == ["decayed", "lco", "runaway"]
    assert float(rows[1]["speed_ratio"]) == pytest.approx(1.05)
    assert 4e-3 < float(rows[1]["tip_flap_amplitude_m"]) < 6e-3
    assert rows[2]["tip_flap_amplitude_m"] == ""
    assert (out_dir / "bifurcation.png").stat().st_size > 0
    assert "runaway from 1.2000 U_F" in out and "3/3 speeds" in err


@pytest.mark.parametrize("argv,words", [
    (["lco", "--case", "1"], "--speed-ratio"),
    (["lco", "--case", "1", "--speed-ratio", "0"], "--speed-ratio"),
    (["lco", "--case", "1", "--speed", "100", "--tip-flap", "-1"], "--tip-flap"),
    (["lco", "--case", "1", "--speed", "100", "--t-max", "0"], "--t-max = 0"),
    (["bifurcation", "--case", "1", "--ratios", "1.0:0.5:3", "--out", "x"], "--ratios"),
    (["bifurcation", "--case", "1", "--ratios", "abc", "--out", "x"], "--ratios"),
])
def test_bad_input_one_line_exit_2(capsys, argv, words):
    code, out, err = run_main(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("aerojax: error:") and words in err


@pytest.mark.slow
def test_paper_nonlinear_step(tmp_path):
    from aerojax.cli._nonlinear_paper import nonlinear_step

    lines = nonlinear_step(tmp_path)
    report = json.loads((tmp_path / "nonlinear.json").read_text())
    assert any("nodal line at 1.01 U_F" in line for line in lines)
    statuses = [r["status"] for r in report["case 1"]["rows"]]
    assert statuses[0] == "decayed" and statuses[-1] == "runaway"
    assert any(line.startswith("case 1: Hopf subcritical at U_F") and "fold U = 119.0" in line
               and "(1.1633 U_F); above it the response runs away" in line for line in lines)
    assert any(line.startswith("case 2: Hopf supercritical") and "(1.0512 U_F)" in line
               for line in lines)
    branch = report["case 1"]["branch"]
    assert branch["criticality"] == "subcritical" and branch["rows"][0]["event"] == "hopf"
    assert branch["fold_speed_ratios"][-1] == pytest.approx(1.1633, abs=2e-4)
    for name in ("bifurcation_case1", "bifurcation_case2", "spanwise_case1",
                 "cross_section_1.01", "nodal_line_case1", "wing_1.1", "time_history_case1",
                 "mode_convergence", "phase_portrait_case2"):
        assert (tmp_path / f"nonlinear_{name}.png").stat().st_size > 0
