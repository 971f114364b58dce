"""benchmarks/periodic_orbits.py runs end to end (its ``--quick`` path: 2 speeds, 1 repeat).

Nothing is timed here; the amplitudes of the three methods must agree to 1e-4.
"""

import importlib.util
import pathlib

import numpy as np
import pytest

_PATH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "periodic_orbits.py"


def _module():
    spec = importlib.util.spec_from_file_location("bench_periodic_orbits", _PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_half_peak_to_peak_matches_lco():
    from aerojax.nonlinear.lco import half_peak_to_peak

    t = np.linspace(0.0, 0.1, 1001)
    s = np.stack([1e-3 * np.sin(2 * np.pi * 83.0 * t + 0.3), 0.05 * np.cos(2 * np.pi * 81.0 * t)
                  + 0.01], axis=1)
    np.testing.assert_allclose(_module().half_peak_to_peak(s), np.asarray(half_peak_to_peak(s)),
                               rtol=1e-14)


@pytest.mark.slow  # three fresh processes: lco_branch alone takes ~30 s on 2 cores
def test_quick_run(monkeypatch, capsys):
    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    assert _module().main(["--quick", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    for name in ("march", "scipy"):
        assert f"orbits vs {name}: max relative amplitude difference" in out
        line = next(ln for ln in out.splitlines() if ln.startswith(f"orbits vs {name}"))
        assert "over 2 speeds" in line and "(within 0.0001)" in line, line
