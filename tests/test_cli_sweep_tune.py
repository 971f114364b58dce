"""``aerojax flutter --grad``: the gradient object, against central finite differences."""

import json

import pytest

import aerojax as aj
from aerojax.cli import main


def test_flutter_grad_json(capsys):
    assert main(["flutter", "--case", "1", "--grad", "mu,a_h,x_alpha", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    grad = report["gradient"]
    assert set(grad) == {"mu", "a_h", "x_alpha"}
    base = aj.paper_wing_parameters(1)
    for name, h in (("mu", 1e-4), ("a_h", 1e-6), ("x_alpha", 1e-6)):
        x = float(getattr(base, name))
        fd = (float(aj.flutter(base.replace(**{name: x + h})).speed) -
              float(aj.flutter(base.replace(**{name: x - h})).speed)) / (2 * h)
        assert grad[name] == pytest.approx(fd, rel=1e-5)


def test_flutter_grad_bad_name_is_one_line_exit_2(capsys):
    assert main(["flutter", "--case", "1", "--grad", "bogus", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bogus" in err[0]


def test_sweep_command_writes_csv_and_plot(tmp_path, capsys):
    import csv

    out = tmp_path / "sw"
    assert main(["sweep", "--case", "1", "--param", "mu=30:50:2", "--param",
                 "a_h=-0.3:0.3:2", "--sensitivities", "mu", "--out", str(out)]) == 0
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert len(rows) == 4 and (out / "sweep.png").stat().st_size > 0
    base = aj.paper_wing_parameters(1)
    r = rows[1]  # mu = 30, a_h = 0.3
    one = aj.flutter(base.replace(mu=float(r["mu"]), a_h=float(r["a_h"])))
    assert float(r["flutter_speed"]) == pytest.approx(float(one.speed), rel=1e-10)
    assert r["status"] == "found" and float(r["dU_F/dmu"]) > 0
    assert main(["sweep", "--case", "1", "--param", "mu=20:60", "--out", str(out)]) == 2


def test_sweep_command_aero_option(tmp_path, capsys):
    import csv

    out = tmp_path / "sw_wagner"
    assert main(["sweep", "--case", "1", "--modes", "2", "1", "1", "--aero", "wagner",
                 "--param", "mu=30:50:2", "--out", str(out)]) == 0
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    one = aj.flutter(aj.paper_wing_parameters(1).replace(mu=50.0), (2, 1, 1), aero="wagner")
    assert float(rows[1]["flutter_speed"]) == pytest.approx(float(one.speed), rel=1e-10)
    capsys.readouterr()
    assert main(["sweep", "--case", "1", "--aero", "bogus", "--param", "mu=30:50:2",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bogus" in err[0]


def test_tune_command_reaches_target(capsys):
    """The issue's command: ``aerojax tune --case 1 --vary x_alpha,a_h
    --target-flutter-speed 120`` (default bounds)."""
    assert main(["tune", "--case", "1", "--vary", "x_alpha,a_h", "--target-flutter-speed",
                 "120", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["status"] == "found"
    assert abs(report["flutter_speed"] / 120 - 1) <= 1e-4
    wing = aj.paper_wing_parameters(1).replace(**{k: report["values"][k]
                                                  for k in ("x_alpha", "a_h")})
    assert float(aj.flutter(wing).speed) == pytest.approx(report["flutter_speed"], rel=1e-10)
