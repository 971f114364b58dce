"""``aerojax branch`` in-process through ``main``: JSON rows, files, refusals."""

import csv
import json

import pytest
from cli_support import no_persistent_cache, run_main  # noqa: F401 (autouse fixture)

from aerojax.cli import COMMANDS

ROW_KEYS = {"speed", "speed_ratio", "tip_flap_amplitude_m", "tip_twist_amplitude_deg",
            "tip_lag_amplitude_m", "tip_lag_mean_m", "frequency_hz", "max_multiplier",
            "stable", "event", "status"}
EVENTS = {None, "hopf", "fold", "period_doubling", "neimark_sacker"}


def test_registered():
    assert "branch" in COMMANDS


@pytest.mark.slow  # ≈ 30 s: the continuation step and its certificate compile (≈ 20 s CPU)
def test_json_rows_and_files(capsys, tmp_path):
    out_dir = tmp_path / "b"
    code, out, err = run_main(capsys, "branch", "--case", "1", "--max-points", "4",
                              "--no-march", "--json", "--out", str(out_dir))
    assert code == 0
    report = json.loads(out)
    for key in ("hopf_speed", "hopf_frequency_hz", "criticality", "fold_speeds", "stop",
                "points", "rows"):
        assert key in report
    assert report["points"] == len(report["rows"]) == 4
    assert report["hopf_speed"] == pytest.approx(102.299, abs=1e-3)
    assert report["criticality"] == "subcritical" and report["marching"] is None
    assert report["stop"] == "max_points = 4 reached"
    for row in report["rows"]:
        assert set(row) == ROW_KEYS
        assert isinstance(row["stable"], bool) and isinstance(row["status"], str)
        assert row["event"] in EVENTS
        for key in ROW_KEYS - {"stable", "event", "status"}:
            assert isinstance(row[key], float)
    first = report["rows"][0]
    assert first["event"] == "hopf"
    assert first["speed_ratio"] == pytest.approx(1.0, abs=1e-8)
    # subcritical: the small orbits lie below U_F
    assert all(r["speed_ratio"] < 1 for r in report["rows"][1:])
    rows = list(csv.DictReader(open(out_dir / "branch.csv")))
    assert len(rows) == 4 and set(rows[0]) == ROW_KEYS and rows[0]["event"] == "hopf"
    assert json.loads((out_dir / "branch.json").read_text()) == report
    assert (out_dir / "branch.png").stat().st_size > 0
    assert "point 4:" in err and "hopf" in err


@pytest.mark.slow  # ≈ 5 s after test_json_rows_and_files, ≈ 30 s alone
def test_text_summary(capsys, tmp_path):
    code, out, err = run_main(capsys, "branch", "--case", "1", "--max-points", "4",
                              "--no-march", "--out", str(tmp_path / "t"))
    assert code == 0
    assert "U_F = 102.299 m/s" in out and "subcritical" in out
    assert "stopped            max_points = 4 reached" in out and "branch.png" in out


@pytest.mark.slow
def test_case1_folds_and_marching(capsys, tmp_path):
    """The whole case-1 branch with the default time-marching overlay (≈ 1–2 min)."""
    code, out, err = run_main(capsys, "branch", "--case", "1", "--json", "--out",
                              str(tmp_path))
    assert code == 0
    report = json.loads(out)
    assert report["fold_speed_ratios"][:2] == pytest.approx([0.9983, 1.1633], abs=2e-4)
    statuses = [r["status"] for r in report["marching"]]
    assert statuses[0] == "decayed" and "lco" in statuses and statuses[-1] == "runaway"
    assert "8/8 speeds" in err


def no_flutter_wing(tmp_path):
    """Case 1 with the centre of mass well forward of the axis: no flutter."""
    text = open("examples/case1_nondimensional.toml").read()
    assert "x_alpha = 0.22" in text
    path = tmp_path / "stable.toml"
    path.write_text(text.replace("x_alpha = 0.22", "x_alpha = -0.4"))
    return path


@pytest.mark.parametrize("extra,words", [
    (["--aero", "theodorsen"], "--aero = theodorsen"),
    (["--harmonics", "1"], "--harmonics = 1"),
    (["--speed-range", "2:1"], "--speed-range = 2:1"),
    (["--speed-range", "1.1:2"], "LO < 1 < HI"),
    (["--max-points", "1"], "--max-points"),
    (["--march-ratios", "1.2:1:3"], "--march-ratios"),
    (["--no-march", "--march-ratios", "1:1.2:3"], "not allowed with"),
    (["NO_FLUTTER"], "no flutter speed"),
])
def test_bad_input_one_line_exit_2(capsys, tmp_path, extra, words):
    out_dir = tmp_path / "out"
    argv = ["branch", "--out", str(out_dir), "--no-march" if not any(
        "march" in e for e in extra) else "--max-points=2"]
    if extra == ["NO_FLUTTER"]:
        argv += ["--wing", str(no_flutter_wing(tmp_path))]
    else:
        argv += ["--case", "1", *extra]
    code, out, err = run_main(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("aerojax: error:") and words in err
    assert not out_dir.exists()
