"""``aerojax flutter --grad``: the gradient object, against central finite differences."""

import json

import pytest

import aerojax as aj
from aerojax.cli import main


@pytest.mark.slow  # moved out of the 5-minute default tier (~35 s there)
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


@pytest.mark.slow  # moved out of the 5-minute default tier (~38 s there)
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


@pytest.mark.slow  # moved out of the 5-minute default tier (~22 s there)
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


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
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


STEPPED = str(__import__("pathlib").Path(__file__).resolve().parent.parent / "examples"
              / "stepped_wing.toml")


@pytest.mark.slow  # moved out of the 5-minute default tier (~54 s there)
def test_sweep_and_tune_take_station_table_entries(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    out = tmp_path / "sweep"
    assert main(["sweep", "--wing", STEPPED, "--modes", "3", "2", "1", "--param",
                 "gj[1]=40:50:2", "--out", str(out)]) == 0
    import csv

    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert len(rows) == 2 and float(rows[1]["gj[1]"]) == 50.0
    wing = aj.load_wing(STEPPED)
    direct = float(aj.flutter(wing.replace(gj=[wing.gj[0], 50.0, wing.gj[2]]), (3, 2, 1)).speed)
    assert float(rows[1]["flutter_speed"]) == pytest.approx(direct, rel=1e-10)
    capsys.readouterr()
    assert main(["tune", "--wing", STEPPED, "--modes", "3", "2", "1", "--vary", "gj[2]",
                 "--bound", "gj[2]=20:60", "--steps", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "found"


@pytest.mark.parametrize("argv, words", [
    (["sweep", "--param", "gj[7]=40:50:3"], ["--param", "gj[7]", "3 entries"]),
    (["tune", "--vary", "masses.mass[4]"], ["--vary", "masses.mass[4]", "1 entries"]),
    (["sweep", "--param", "gj[1]=-5:50:3"], ["--param", "gj[1] = -5.0", "element 1"]),
])
def test_bad_station_table_entries_are_one_line_exit_2(tmp_path, capsys, argv, words):
    argv = argv[:1] + ["--wing", STEPPED] + argv[1:]
    if argv[0] == "sweep":
        argv += ["--out", str(tmp_path / "x")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and all(w in err for w in words), err
    assert not (tmp_path / "x").exists()
