"""The ``aerojax`` command line: in-process through ``main([...])`` (fast) plus real
subprocesses for the console entry point and the persistent compilation cache."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from cli_support import no_persistent_cache, run_main  # noqa: F401 (autouse fixture)

import aerojax
from aerojax.cli import COMMANDS, main
from aerojax.model.paper_data import (
    CASE1_FLUTTER_FREQUENCY_HZ,
    PAPER_RTOL,
    TABLE2_DIVERGENCE,
    TABLE2_FLUTTER,
    TABLE2_MODES,
)

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
MODES = (4, 2, 2)


@pytest.fixture(scope="module")
def case1():
    # the CLI solves under the neutral name "cli wing" (a static field): the same name here
    # shares its compilations
    wing = aerojax.paper_wing(1).replace(name="cli wing")
    return aerojax.flutter(wing, MODES), aerojax.divergence(wing, MODES)


def test_commands_registered():
    assert COMMANDS[:4] == ["flutter", "table2", "stability", "paper"]


def test_flutter_json(capsys, case1):
    fl, dv = case1
    code, out, err = run_main(capsys, "flutter", "--case", "1", "--json")
    assert code == 0 and err == ""
    report = json.loads(out)  # exactly one JSON object
    assert isinstance(report, dict)
    for key in ("flutter_speed", "flutter_frequency_hz", "divergence_speed", "modes", "status"):
        assert key in report
    assert report["modes"] == [4, 2, 2] and report["status"] == "found"
    assert report["flutter_speed"] == pytest.approx(float(fl.speed), rel=1e-12)
    assert report["flutter_frequency_hz"] == pytest.approx(float(fl.frequency_hz), rel=1e-12)
    assert report["divergence_speed"] == pytest.approx(float(dv.speed), rel=1e-12)
    # the paper (docs/theory.md §9): Table 2 4-2-2 and the §3.1 frequency, to 0.1 %
    assert report["flutter_speed"] == pytest.approx(TABLE2_FLUTTER[1][MODES], rel=PAPER_RTOL)
    assert report["divergence_speed"] == pytest.approx(TABLE2_DIVERGENCE[1][MODES],
                                                       rel=PAPER_RTOL)
    assert report["flutter_frequency_hz"] == pytest.approx(CASE1_FLUTTER_FREQUENCY_HZ,
                                                           rel=PAPER_RTOL)
    assert report["paper"]["flutter_speed"] == TABLE2_FLUTTER[1][MODES]


def test_flutter_text(capsys, case1):
    fl, dv = case1
    code, out, err = run_main(capsys, "flutter", "--case", "1")
    assert code == 0 and err == ""
    assert f"U_F = {float(fl.speed):.6f} m/s" in out
    assert f"f_F = {float(fl.frequency_hz):.4f} Hz" in out
    assert f"U_D = {float(dv.speed):.6f} m/s" in out
    assert "paper Table 2: 102.271 m/s" in out and "4-2-2" in out


def test_flutter_wing_file_matches_case(capsys, case1):
    # (both example files against paper_wing(1): tests/test_wing_file.py)
    path = EXAMPLES / "case1_nondimensional.toml"
    code, out, _ = run_main(capsys, "flutter", "--wing", str(path), "--json")
    assert code == 0
    report = json.loads(out)
    assert report["flutter_speed"] == pytest.approx(float(case1[0].speed), rel=1e-10)
    assert report["paper"] is None  # a file is not a paper case
    assert report["wing"] == f"case 1 (nondimensional file) from {path}"


def test_flutter_not_found_is_null(capsys):
    code, out, _ = run_main(capsys, "flutter", "--case", "1", "--u-max", "50", "--json")
    assert code == 0
    report = json.loads(out)
    assert report["status"] == "not_found" and report["divergence_status"] == "not_found"
    assert report["flutter_speed"] is None and report["flutter_frequency_hz"] is None
    assert report["divergence_speed"] is None and report["u_max"] == 50.0
    code, out, _ = run_main(capsys, "flutter", "--case", "1", "--u-max", "50")
    assert "none below u_max = 50.000 m/s (not_found)" in out


@pytest.mark.slow  # moved out of the 5-minute default tier (~24 s there)
def test_table2(capsys):
    code, out, _ = run_main(capsys, "table2", "--json")
    assert code == 0
    rows = json.loads(out)
    assert [(r["case"], r["modes"]) for r in rows] == [
        (c, "-".join(map(str, m))) for c in (1, 2) for m in TABLE2_MODES]
    for r in rows:  # docs/theory.md §9: every entry within 0.1 % of the paper
        assert abs(r["flutter_rel_error"]) < PAPER_RTOL, r
        assert abs(r["divergence_rel_error"]) < PAPER_RTOL, r
    code, out, _ = run_main(capsys, "table2")
    assert code == 0 and "max |rel. err| flutter" in out
    assert out.count("\n") == len(rows) + 6
    assert "102.271" in out and "123.666" in out


def test_stability_plot(capsys, tmp_path, case1):
    target = tmp_path / "sub" / "out.png"
    code, out, err = run_main(capsys, "stability", "--case", "1", "--plot", str(target))
    assert code == 0 and err == ""
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"U_F = {float(case1[0].speed):.3f} m/s" in out and str(target) in out
    code, out, _ = run_main(capsys, "stability", "--case", "1", "--u-max", "150")
    assert code == 0 and "400 speeds in [0.000, 150.000] m/s" in out


@pytest.mark.slow  # moved out of the 5-minute default tier (~76 s there)
def test_paper_writes_everything(capsys, tmp_path, monkeypatch):
    from aerojax.cli import paper

    calls = []

    def extra_step(out_dir):  # later issues append steps like this one
        calls.append(out_dir)
        (out_dir / "extra.txt").write_text("x")
        return ["extra step ran"]

    monkeypatch.setattr(paper, "PAPER_STEPS", [*paper.PAPER_STEPS, extra_step])
    out_dir = tmp_path / "paper"
    code, out, err = run_main(capsys, "paper", "--out", str(out_dir))
    assert code == 0 and err == ""
    for name in ("table2.txt", "table2.json", "table2.png", "stability_case1.png",
                 "stability_case2.png", "extra.txt"):
        assert (out_dir / name).stat().st_size > 0, name
    assert calls == [out_dir]
    assert "[table2] Table 2: 12 rows" in out and "[extra] extra step ran" in out
    assert "102.271" in (out_dir / "table2.txt").read_text()


@pytest.mark.parametrize("setting", ["off", "0", "", "none"])
def test_compilation_cache_can_be_switched_off(monkeypatch, setting):
    from aerojax.cli.program_cache import enable_compilation_cache

    monkeypatch.setenv("AEROJAX_CACHE_DIR", setting)
    assert enable_compilation_cache() is None


def test_help_exits_zero(capsys):
    assert main(["--help"]) == 0
    assert "flutter" in capsys.readouterr().out
    assert main(["flutter", "--help"]) == 0


MALFORMED = "[nondimensional\nspan = 1\n"
UNKNOWN_KEY = "[nondimensional]\nspan = 1.0\nspan_m = 2.0\n"


@pytest.mark.parametrize("argv, words", [
    (["flutter", "--case", "3"], ["--case = 3", "1 or 2"]),
    (["flutter", "--case", "one"], ["--case = one", "1 or 2"]),
    (["flutter", "--case", "1", "--modes", "-1", "2", "2"], ["modes.flap = -1", "1..20"]),
    (["flutter", "--case", "1", "--modes", "4", "0", "2"], ["modes.torsion = 0"]),
    (["flutter", "--case", "1", "--modes", "4", "2", "21"], ["modes.lag = 21"]),
    (["flutter", "--case", "1", "--modes", "4", "2.5", "2"], ["--modes = 4 2.5 2",
                                                              "modes.torsion = 2.5"]),
    (["flutter", "--case", "1", "--modes", "4", "2"], ["--modes", "3 arguments"]),
    (["flutter", "--case", "1", "--u-max", "-5"], ["--u-max = -5", "> 0"]),
    (["flutter", "--wing", "{tmp}/missing.toml"], ["missing.toml", "not found"]),
    (["flutter", "--wing", "{tmp}/malformed.toml"], ["malformed.toml", "malformed TOML"]),
    (["flutter", "--wing", "{tmp}/unknown.toml"], ["'span_m'", "allowed"]),
    (["flutter", "--case", "1", "--wing", "{tmp}/unknown.toml"], ["not allowed with"]),
    (["flutter"], ["--case", "--wing", "required"]),
    (["stability", "--case", "1", "--points", "1"], ["--points = 1", "3..100000"]),
    (["stability", "--case", "1", "--u-min", "200", "--u-max", "100"],
     ["--u-max = 100", "--u-min = 200"]),
    (["paper"], ["--out", "required"]),
    (["fly"], ["invalid choice: 'fly'"]),
    ([], ["required"]),
])
def test_bad_input_one_line_exit_2(capsys, tmp_path, argv, words):
    (tmp_path / "malformed.toml").write_text(MALFORMED)
    (tmp_path / "unknown.toml").write_text(UNKNOWN_KEY)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    code, out, err = run_main(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert err.startswith("aerojax: error: ")
    assert "Traceback" not in err
    for word in words:
        assert word in err, err


def test_output_error_is_one_line(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, _, err = run_main(capsys, "stability", "--case", "1", "--points", "5",
                            "--plot", str(blocker / "out.png"))
    assert code == 2 and err.count("\n") == 1 and err.startswith("aerojax: error: ")


# Real processes --------------------------------------------------------------------

def _command():
    script = Path(sys.executable).with_name("aerojax")
    return [str(script)] if script.exists() else [sys.executable, "-m", "aerojax.cli"]


def _run(args, cache_dir):
    env = {**os.environ, "AEROJAX_CACHE_DIR": str(cache_dir)}
    return subprocess.run(_command() + args, capture_output=True, text=True, env=env,
                          timeout=300, cwd=ROOT)


@pytest.mark.slow  # moved out of the 5-minute default tier (~13 s there)
def test_console_script_flutter_json(tmp_path, case1):
    cache = tmp_path / "cache"
    proc = _run(["flutter", "--case", "1", "--json"], cache)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["flutter_speed"] == pytest.approx(float(case1[0].speed), rel=1e-12)
    assert report["status"] == "found"
    # the persistent compilation cache was filled for the next run
    assert any(cache.iterdir())


def test_console_script_bad_toml(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(MALFORMED)
    proc = _run(["flutter", "--wing", str(bad)], "off")
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("aerojax: error: ")
    assert "malformed TOML" in proc.stderr and "Traceback" not in proc.stderr
