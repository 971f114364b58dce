"""The command line with static loads (docs/theory.md §13): ``aerojax flutter`` about the
deformed wing, ``aerojax equilibrium`` and load sweeps, in-process through ``main``.

Compiled programs: the deformed-wing flutter of case 1 at (4, 2, 2) (shared by the flutter
and sweep tests), the equilibrium of the Tang–Dowell wing at one speed and of case 1 at four;
the batched (vmap) load sweep is ``slow``."""

import csv
import json
import math

import numpy as np
import pytest
from cli_support import no_persistent_cache, run_main  # noqa: F401 (autouse fixture)

import aerojax
from aerojax.cli import COMMANDS
from aerojax.model.loads import STANDARD_GRAVITY

MODES = (4, 2, 2)


@pytest.fixture(scope="module")
def straight_case1():
    return aerojax.flutter(aerojax.paper_wing(1), MODES)


def test_equilibrium_registered():
    assert "equilibrium" in COMMANDS


@pytest.mark.slow  # moved out of the 5-minute default tier (~32 s there)
def test_flutter_json_root_angle(capsys, straight_case1):
    code, out, err = run_main(capsys, "flutter", "--case", "1", "--root-angle", "0.1",
                              "--json")
    assert code == 0 and err == ""
    report = json.loads(out)
    loads = aerojax.StaticLoads(root_angle=math.radians(0.1))
    ref = aerojax.flutter(aerojax.paper_wing(1), MODES, loads=loads)
    assert report["status"] == "found"
    assert report["flutter_speed"] > float(straight_case1.speed)
    assert report["flutter_speed"] == pytest.approx(float(ref.speed), rel=1e-10, abs=0)
    assert report["static_tip_deflection_m"] == pytest.approx(
        float(ref.static_tip_deflection), rel=1e-10)
    assert report["static_tip_twist_deg"] == pytest.approx(
        math.degrees(float(ref.static_tip_twist)), rel=1e-10)
    assert report["static_tip_deflection_m"] > 0  # the lift bends the wing up
    limit = aerojax.static_limit(aerojax.paper_wing(1), MODES, loads)
    assert report["divergence_status"] == "found"  # the loaded wing's: its static limit
    assert report["divergence_speed"] == pytest.approx(float(limit.speed), rel=1e-12)
    assert report["loads"] == {"root_angle_deg": pytest.approx(0.1), "gravity_m_s2": 0.0,
                               "tip_force_n": 0.0, "tip_moment_nm": 0.0}
    assert report["paper"] is None  # Table 2 is the straight wing's
    # the text summary (same compiled program) prints the deformed wing's line
    code, out, err = run_main(capsys, "flutter", "--case", "1", "--root-angle", "0.1")
    assert code == 0 and err == ""
    line = next(x for x in out.splitlines() if "deformed wing" in x)
    assert "root angle 0.1 deg" in line and "deflection" in line and "twist" in line
    assert "paper" not in out


@pytest.mark.slow  # moved out of the 5-minute default tier (~13 s there)
def test_equilibrium_json_tang_dowell_gravity(capsys):
    code, out, err = run_main(capsys, "equilibrium", "--wing", "tang-dowell", "--speed", "0",
                              "--gravity", "--json")
    assert code == 0 and err == ""
    report = json.loads(out)
    ref = aerojax.equilibrium(aerojax.benchmark_wing("tang-dowell"), 0.0, MODES,
                              aerojax.StaticLoads(gravity=STANDARD_GRAVITY))
    assert report["status"] == "converged" and report["speed"] == 0.0
    assert report["loads"]["gravity_m_s2"] == STANDARD_GRAVITY
    # gravity sags the tip (down: negative up-positive deflection), 5.83 cm for (4, 2, 2)
    assert report["tip_deflection_m"] == pytest.approx(float(ref.tip_deflection), rel=1e-10)
    assert report["tip_deflection_m"] == pytest.approx(-0.0583, abs=5e-4)
    assert report["residual"] <= 1e-10
    for key in ("tip_twist_deg", "tip_lag_m", "newton_steps", "wing", "modes"):
        assert key in report
    code, out, err = run_main(capsys, "equilibrium", "--wing", "tang-dowell", "--speed", "0",
                              "--gravity")
    assert code == 0 and "converged" in out and "tip deflection" in out


@pytest.mark.slow  # ~16 s: kept out of the 5-minute default tier
def test_equilibrium_of_the_exact_beam(capsys):
    code, out, err = run_main(capsys, "equilibrium", "--wing", "pazy", "--speeds", "0:40:2",
                              "--root-angle", "5", "--beam", "exact", "--elements", "15",
                              "--json")
    assert code == 0 and err == ""
    report = json.loads(out)
    assert report["beam"] == "exact" and report["elements"] == 15
    rows = report["rows"]
    assert [r["status"] for r in rows] == ["converged", "converged"]
    assert rows[0]["tip_deflection_m"] == 0.0
    # 40 m/s at 5°, lift slope 2π: 28 % of the semispan up (with UM/NAST's tip loss 18.6 %)
    assert 0.1 < rows[1]["tip_deflection_m"] < 0.2 and rows[1]["tip_twist_deg"] > 0
    code, out, err = run_main(capsys, "equilibrium", "--wing", "pazy", "--speeds", "0:40:2",
                              "--root-angle", "5", "--beam", "exact", "--elements", "15")
    assert code == 0 and "geometrically exact beam, 15 elements" in out
    assert f"{rows[1]['tip_deflection_m']:+.6e}" in out


@pytest.mark.parametrize("argv, option", [
    (["flutter", "--case", "1", "--root-angle", "nan", "--json"], "--root-angle"),
    (["flutter", "--case", "1", "--root-angle", "100", "--json"], "--root-angle"),
    (["flutter", "--case", "1", "--gravity", "-1", "--json"], "--gravity"),
    (["flutter", "--case", "1", "--tip-force", "inf"], "--tip-force"),
    (["flutter", "--case", "1", "--grad", "mu", "--root-angle", "0.1"], "--grad"),
    (["equilibrium", "--case", "1", "--speed", "-1", "--gravity"], "--speed"),
    (["equilibrium", "--case", "1", "--speeds", "-10:10:3", "--gravity"], "--speeds"),
    (["equilibrium", "--case", "1", "--root-angle", "1"], "--speed"),
    (["equilibrium", "--case", "1", "--speed", "10", "--beam", "nonlinear"], "--beam"),
    (["equilibrium", "--case", "1", "--speed", "10", "--beam", "exact", "--elements", "1"],
     "--elements"),
    (["sweep", "--case", "1", "--param", "root_angle=0:100:3", "--out", "{out}"], "--param"),
    (["sweep", "--case", "1", "--param", "gravity=-1:1:3", "--out", "{out}"], "--param"),
    (["sweep", "--case", "1", "--param", "root_angle=0:1:3", "--param", "mu=20:30:2",
      "--out", "{out}"], "--param"),
    (["sweep", "--case", "1", "--param", "root_angle=0:1:3", "--sensitivities", "mu",
      "--out", "{out}"], "--sensitivities"),
])
def test_load_errors(capsys, tmp_path, argv, option):
    out_dir = tmp_path / "out"
    argv = [a.replace("{out}", str(out_dir)) for a in argv]
    code, out, err = run_main(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("aerojax: error: ")
    assert option in err and "Traceback" not in err
    assert not out_dir.exists()  # nothing written


@pytest.mark.slow  # moved out of the 5-minute default tier (~49 s there)
def test_sweep_root_angle(capsys, tmp_path, straight_case1):
    out_dir = tmp_path / "sweep"
    code, out, err = run_main(capsys, "sweep", "--case", "1", "--param",
                              "root_angle=0:0.2:3", "--out", str(out_dir))
    assert code == 0 and err == ""
    with open(out_dir / "sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["root_angle_deg"]) for r in rows] == [0.0, 0.1, 0.2]
    for key in ("flutter_speed", "flutter_frequency_hz", "status", "divergence_speed",
                "divergence_first", "static_tip_deflection_m", "static_tip_twist_deg"):
        assert key in rows[0]
    speeds = [float(r["flutter_speed"]) for r in rows]
    assert speeds[0] == pytest.approx(float(straight_case1.speed), rel=1e-10)
    assert speeds[0] < speeds[1] < speeds[2]  # 102.30, 103.04, 104.66 m/s
    ref = aerojax.flutter(aerojax.paper_wing(1), MODES,
                          loads=aerojax.StaticLoads(root_angle=math.radians(0.2)))
    assert speeds[2] == pytest.approx(float(ref.speed), rel=1e-10)
    assert float(rows[2]["static_tip_deflection_m"]) == pytest.approx(
        float(ref.static_tip_deflection), rel=1e-10)
    assert float(rows[0]["static_tip_deflection_m"]) == pytest.approx(0.0, abs=1e-12)
    # the divergence columns are each loaded wing's static limit: at 0° the divergence
    # speed, under a root angle the fold of the equilibrium (lower)
    limits = [float(r["divergence_speed"]) for r in rows]
    assert limits[0] == pytest.approx(float(aerojax.divergence(aerojax.paper_wing(1),
                                                               MODES).speed), rel=1e-9)
    assert limits[2] < limits[0]
    assert (out_dir / "sweep.png").exists()


def test_equilibrium_speeds_past_divergence(capsys):
    # case 1 diverges at 205.26 m/s: the speeds past it have no equilibrium (exit 0)
    code, out, err = run_main(capsys, "equilibrium", "--case", "1", "--speeds", "0:300:4",
                              "--root-angle", "2", "--gravity", "--json")
    assert code == 0 and err == ""
    report = json.loads(out)
    rows = report["rows"]
    assert [r["speed"] for r in rows] == [0.0, 100.0, 200.0, 300.0]
    assert rows[0]["status"] == "converged"
    assert rows[-1]["status"] == "no_equilibrium" and rows[-1]["tip_deflection_m"] is None
    for r in rows:
        assert r["status"] in ("converged", "not_converged", "no_equilibrium")
        assert (r["tip_deflection_m"] is None) == (r["status"] != "converged")
    code, out, err = run_main(capsys, "equilibrium", "--case", "1", "--speeds", "0:300:4",
                              "--root-angle", "2", "--gravity")
    assert code == 0 and "no_equilibrium" in out


@pytest.mark.slow  # moved out of the 5-minute default tier (~52 s there)
def test_flutter_loads_equilibrium_lost(capsys):
    # paper wing 1 at 2 deg folds statically (near 93 m/s) before it flutters
    code, out, err = run_main(capsys, "flutter", "--case", "1", "--root-angle", "2",
                              "--json")
    assert code == 0 and err == ""
    report = json.loads(out)
    assert report["status"] == "not_converged"
    assert report["flutter_speed"] is None and report["static_tip_deflection_m"] is None
    code, out, err = run_main(capsys, "flutter", "--case", "1", "--root-angle", "2")
    assert code == 0 and "static tip at U_F: none (not_converged)" in out


@pytest.mark.slow
def test_load_sweep_vmap_matches_loop():
    from aerojax.cli.sweep import load_sweep

    grid = {"root_angle": np.array([0.0, 0.1, 0.2])}
    wing = aerojax.paper_wing(1)
    loop, loop_static = load_sweep(wing, MODES, grid, chunk=1)
    batch, batch_static = load_sweep(wing, MODES, grid, chunk=2)  # the last chunk padded
    np.testing.assert_allclose(batch.speed, loop.speed, rtol=1e-10)
    np.testing.assert_array_equal(batch.status, loop.status)
    for key in loop_static:
        np.testing.assert_allclose(batch_static[key], loop_static[key], rtol=1e-8, atol=1e-14)
