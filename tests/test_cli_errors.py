"""Bad input to every ``aerojax`` command: exit status 2, one line on stderr naming the
option, its value and what is allowed, no traceback, and nothing written."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from aerojax.cli import build_parser, main

ROOT = Path(__file__).resolve().parent.parent
MALFORMED = "[nondimensional\nspan = 1\n"


@pytest.fixture(autouse=True)
def no_persistent_cache(monkeypatch):
    """In-process runs must not switch on the compilation cache for the whole session."""
    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")


@pytest.fixture
def tmp(tmp_path):
    """A folder holding a plain file ``file`` and a malformed wing file ``bad.toml``."""
    (tmp_path / "file").write_text("")
    (tmp_path / "bad.toml").write_text(MALFORMED)
    return tmp_path


def tree(folder: Path) -> set:
    return {(p.relative_to(folder), p.stat().st_size) for p in folder.rglob("*")}


def refused(capsys, tmp, *argv) -> str:
    """Run ``aerojax ARGV`` in-process ({tmp} = ``tmp``); check the refusal, return stderr."""
    argv = [a.replace("{tmp}", str(tmp)) for a in argv]
    before = tree(tmp)
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, err
    assert out == ""
    assert err.count("\n") == 1 and err.endswith("\n") and err.strip(), err
    assert err.startswith("aerojax: error: ") and "Traceback" not in err
    assert tree(tmp) == before, "bad input must write nothing"
    return err.replace(str(tmp), "{tmp}")


TUNE = ["tune", "--case", "1", "--vary", "x_alpha"]
LCO = ["lco", "--case", "1", "--speed", "100"]
BIF = ["bifurcation", "--case", "1", "--out", "{tmp}/out"]
SWEEP = ["sweep", "--case", "1", "--out", "{tmp}/out"]
STAB = ["stability", "--case", "1"]
NAMES = "span, chord, a_h, x_alpha, mu, r_alpha, omega_flap"  # NondimensionalWing fields


@pytest.mark.parametrize("argv, words", [
    # the bad inputs a tester reported
    (TUNE + ["--steps", "-1"], ["--steps = -1 is not allowed: it must be an integer >= 1"]),
    (STAB + ["--plot", "{tmp}/out.txt"], ["--plot = {tmp}/out.txt", ".png", ".pdf", ".svg"]),
    (BIF + ["--ratios", "1:inf:3"], ["--ratios = 1:inf:3", "finite"]),
    (TUNE + ["--learning-rate", "-1"], ["--learning-rate = -1", "finite number > 0"]),
    (TUNE + ["--learning-rate", "nan"], ["--learning-rate = nan", "finite number > 0"]),
    (LCO + ["--rtol", "2"], ["--rtol = 2", "in (0, 1)"]),
    (BIF + ["--rtol", "0"], ["--rtol = 0", "in (0, 1)"]),
    (TUNE + ["--bound", "foo=1:2"],
     ["--bound = foo=1:2", "foo: it must be a parameter", NAMES]),
    (SWEEP + ["--param", "mu=30:50:2", "--param", "mu=20:30:2"],
     ["--param = mu=20:30:2", "already given (--param mu=30:50:2)"]),
    (BIF + ["--t-max", "-1"], ["--t-max = -1", "> 0"]),
    (STAB + ["--plot", "{tmp}/figure"], ["--plot = {tmp}/figure", ".png"]),
    (LCO + ["--plot", "{tmp}/figure"], ["--plot = {tmp}/figure", ".png"]),
    (BIF + ["--out", "{tmp}/file/x"], ["--out = {tmp}/file/x is not allowed: {tmp}/file is "
                                       "a file, not a folder"]),
    (["sweep", "--case", "1", "--param", "mu=30:50:2", "--out", "{tmp}/file/x"],
     ["--out = {tmp}/file/x", "{tmp}/file is a file, not a folder"]),
    (["paper", "--out", "{tmp}/file/x"], ["--out = {tmp}/file/x", "{tmp}/file is a file"]),
    (["paper", "--out", "{tmp}/file"], ["--out = {tmp}/file", "is a file, not a folder"]),
    (STAB + ["--plot", "{tmp}/file/x.png"], ["--plot = {tmp}/file/x.png", "{tmp}/file is a "
                                             "file, not a folder"]),
    # wing selection and mode counts
    (["flutter", "--case", "3"], ["--case = 3", "1 or 2"]),
    (["flutter", "--case", "1", "--case", "2"], ["--case = 2", "already given (1)"]),
    (["flutter", "--case", "1", "--modes", "0", "2", "2"], ["--modes = 0 2 2", "1..20"]),
    (["lco", "--case", "1", "--speed", "1", "--modes", "4", "2", "x"],
     ["--modes = 4 2 x", "modes.lag = x"]),
    (["flutter", "--wing", "gland"], ["--wing = gland", "goland, hale", "FILE.toml"]),
    (["flutter", "--wing", ""], ["--wing = ''", "a preset"]),
    (["flutter", "--wing", "{tmp}/missing.toml"], ["--wing = {tmp}/missing.toml", "not found"]),
    (["flutter", "--wing", "{tmp}/bad.toml"], ["--wing = {tmp}/bad.toml", "malformed TOML"]),
    (["flutter", "--wing", "{tmp}"], ["--wing = {tmp}", "directory"]),
    (BIF + ["--wing", "typical-section-lpw"], ["not allowed with argument --case"]),
    (["bifurcation", "--wing", "typical-section-lpw", "--out", "{tmp}/out"],
     ["--wing = typical-section-lpw", "needs a wing", "aerojax lco"]),
    # numbers: non-numeric, nan, inf, negative, zero, out of range
    (["flutter", "--case", "1", "--u-max", "fast"], ["--u-max = fast", "finite number > 0"]),
    (["flutter", "--case", "1", "--u-max", "inf"], ["--u-max = inf"]),
    (STAB + ["--u-min", "-1"], ["--u-min = -1", ">= 0"]),
    (STAB + ["--u-min", "200", "--u-max", "100"], ["--u-max = 100", "--u-min = 200"]),
    (STAB + ["--points", "2"], ["--points = 2", "integer in 3..100000"]),
    (STAB + ["--points", "1e9"], ["--points = 1e9", "integer in 3..100000"]),
    (LCO + ["--t-max", "inf"], ["--t-max = inf"]),
    (LCO + ["--t-max", "1e300"], ["--t-max = 1e300", "> 0 and <= 1e+06"]),
    (LCO + ["--tip-flap", "0"], ["--tip-flap = 0", "> 0"]),
    (["lco", "--case", "1", "--speed", "-5"], ["--speed = -5", ">= 0"]),
    (["lco", "--case", "1", "--speed-ratio", "nan"], ["--speed-ratio = nan", "> 0"]),
    (LCO + ["--aero", "theodorsen"], ["--aero = theodorsen", "quasi_steady or wagner"]),
    (LCO + ["--pitch", "2"], ["--pitch = 2.0", "for a wing"]),
    (["lco", "--wing", "typical-section-lpw", "--speed", "5", "--cubic-pitch", "nan"],
     ["--cubic-pitch = nan", "finite"]),
    (BIF + ["--batch", "0"], ["--batch = 0", "integer >= 1"]),
    (BIF + ["--ratios", "0:1.2:3"], ["--ratios = 0:1.2:3", "> 0"]),
    (BIF + ["--ratios", "1.2:1.0:3"], ["--ratios = 1.2:1.0:3", "START must be < STOP"]),
    (BIF + ["--ratios", "1:1.2:0"], ["--ratios = 1:1.2:0", "N must be an integer in 1..10000"]),
    (BIF + ["--ratios", "1:1.2:2.5"], ["--ratios = 1:1.2:2.5", "N must be an integer"]),
    (BIF + ["--ratios", "1:1.2:1"], ["--ratios = 1:1.2:1", "STOP must equal START"]),
    (BIF + ["--ratios", "1:1.2"], ["--ratios = 1:1.2", "START:STOP:N"]),
    (TUNE + ["--steps", "ten"], ["--steps = ten", "integer >= 1"]),
    (TUNE + ["--steps", "2", "--steps", "3"], ["--steps = 3", "already given (2)"]),
    (TUNE + ["--target-flutter-speed", "-100"], ["--target-flutter-speed = -100", "> 0"]),
    # names: unknown, empty, repeated, not tuned, bounds
    (["tune", "--case", "1", "--vary", "foo"],
     ["--vary = foo", "foo: it must be a parameter", NAMES]),
    (["tune", "--case", "1", "--vary", "name"], ["--vary = name", "name: it must be a parameter"]),
    (["tune", "--case", "1", "--vary", ""], ["--vary = ''", "comma-separated field names"]),
    (["tune", "--case", "1", "--vary", "mu,mu"], ["--vary = mu,mu", "mu is named twice"]),
    (TUNE + ["--bound", "a_h=-0.5:0.5"], ["--bound = a_h=-0.5:0.5", "a_h is not tuned"]),
    (TUNE + ["--bound", "x_alpha=0.3:0.4"], ["--bound = x_alpha=0.3:0.4", "start x_alpha = "
                                             "0.22 must lie inside"]),
    (TUNE + ["--bound", "x_alpha=0.4:0.3"], ["--bound = x_alpha=0.4:0.3", "LO must be < HI"]),
    (TUNE + ["--bound", "x_alpha=-2:2"], ["--bound = x_alpha=-2:2", "r_α² must exceed x_α²"]),
    (TUNE + ["--bound", "x_alpha=-.3:.3", "--bound", "x_alpha=-.2:.3"],
     ["--bound = x_alpha=-.2:.3", "already given"]),
    (["tune", "--case", "1", "--vary", "zeta_flap", "--bound", "zeta_flap=nan:1"],
     ["--bound = zeta_flap=nan:1", "finite"]),
    (["flutter", "--case", "1", "--grad", "mu,bogus"], ["--grad = mu,bogus", "bogus is not"]),
    (["flutter", "--case", "1", "--grad", ""], ["--grad = ''"]),
    (["flutter", "--wing", "typical-section-lpw", "--grad", "mu"],
     ["--grad = mu", "not a typical section"]),
    (SWEEP + ["--param", "foo=1:2:2"],
     ["--param = foo=1:2:2", "foo: it must be a parameter", NAMES]),
    (SWEEP + ["--param", "mu=-30:50:3"], ["--param = mu=-30:50:3", "mu = -30.0", "> 0"]),
    (SWEEP + ["--param", "mu=30:50"], ["--param = mu=30:50", "FIELD=START:STOP:N"]),
    (SWEEP + ["--param", "=30:50:2"], ["--param = =30:50:2", "FIELD=START:STOP:N"]),
    (SWEEP + ["--param", "mu=30:nan:2"], ["--param = mu=30:nan:2", "finite"]),
    (SWEEP + ["--param", "mu=30:50:2000000"], ["--param = mu=30:50:2000000", "1..1000000"]),
    (SWEEP + ["--param", "mu=30:50:1000", "--param", "a_h=-.5:.5:1000", "--param",
              "rho=1:1.2:1000"], ["--param = mu=30:50:1000 --param a_h", "at most 10000000"]),
    (SWEEP + ["--param", "mu=30:50:2", "--sensitivities", "mu,foo"],
     ["--sensitivities = mu,foo", "foo: it must be a parameter"]),
    (SWEEP + ["--param", "mu=30:50:2", "--aero", "vortex"],
     ["--aero = vortex", "quasi_steady, theodorsen or wagner"]),
    # output paths
    (["sweep", "--case", "1", "--param", "mu=30:50:2", "--out", ""], ["--out = ''", "folder"]),
    (STAB + ["--plot", "{tmp}"], ["--plot = {tmp} is not allowed: it must end in"]),
    (STAB + ["--plot", "{tmp}/dir.png"], ["--plot = {tmp}/dir.png", "is a folder, not a file"]),
])
def test_refused(capsys, tmp, argv, words):
    (tmp / "dir.png").mkdir()
    err = refused(capsys, tmp, *argv)
    for word in words:
        assert word in err, err


def test_unwritable_output_is_refused(capsys, tmp, monkeypatch):
    monkeypatch.setattr(os, "access", lambda *args, **kwargs: False)
    err = refused(capsys, tmp, *BIF)
    assert "--out = {tmp}/out is not allowed: {tmp} is not writable" in err
    err = refused(capsys, tmp, *STAB, "--plot", "{tmp}/file.png")
    assert "--plot = {tmp}/file.png is not allowed: {tmp} is not writable" in err


def test_valid_options_are_converted():
    args = build_parser().parse_args([
        "tune", "--case", "2", "--vary", "x_alpha, a_h", "--steps", "5", "--learning-rate",
        ".2", "--bound", "a_h=-0.5:0.5", "--bound", "x_alpha=-.1:.1", "--modes", "3", "2",
        "1"])
    assert (args.case, args.vary, args.steps, args.learning_rate) == (2, ("x_alpha", "a_h"),
                                                                      5, 0.2)
    assert args.bound == [("a_h", (-0.5, 0.5)), ("x_alpha", (-0.1, 0.1))]
    assert tuple(args.modes) == (3, 2, 1)
    args = build_parser().parse_args(["bifurcation", "--case", "1", "--out", "x", "--ratios",
                                      "1.05:1.05:1", "--t-max", "1e1", "--rtol", "1e-6"])
    assert (args.ratios, args.t_max, args.rtol, args.out) == ((1.05, 1.05, 1), 10.0, 1e-6,
                                                              Path("x"))
    assert build_parser().parse_args(["bifurcation", "--case", "1", "--out", "x"]).ratios == (
        1.0, 1.15, 16)
    args = build_parser().parse_args(["stability", "--wing", "goland", "--plot", "f.PDF",
                                      "--u-min", "0", "--aero", "wagner"])
    assert (args.wing, args.plot, args.u_min, args.aero) == ("goland", Path("f.PDF"), 0.0,
                                                             "wagner")


def _run(*args):
    env = {**os.environ, "AEROJAX_CACHE_DIR": "off"}
    return subprocess.run([sys.executable, "-m", "aerojax.cli", *args], capture_output=True,
                          text=True, env=env, timeout=300, cwd=ROOT)


def test_console_refusals(tmp_path):
    """The real entry point: exit status 2, one line, no traceback, no folder."""
    proc = _run("bifurcation", "--case", "1", "--t-max", "-1", "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("aerojax: error: --t-max = -1 is not allowed: it must be a "
                                  "finite number > 0")
    assert not (tmp_path / "o").exists()
