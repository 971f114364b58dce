"""Batched sweeps (Fig. 33): trends stated by the paper, agreement with single solves,
chunking, marking of no-flutter/divergence-first points, multi-device sharding."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import aerojax as aj
from aerojax import Status
from aerojax.studies.sweep import sweep

MODES = (4, 2, 2)


@pytest.fixture(scope="module")
def base():
    return aj.paper_wing_parameters(1).replace(name="sweep")


@pytest.fixture(scope="module")
def fig33a(base):
    return sweep(base, {"mu": np.linspace(20, 60, 5), "a_h": np.linspace(-0.5, 0.5, 5)},
                 MODES, sensitivities=("mu", "a_h"))


@pytest.mark.slow  # moved out of the 5-minute default tier (~39 s there)
def test_fig33a_trends(fig33a):
    """U_F rises with μ and falls as the elastic axis moves aft (a_h rises)."""
    assert np.all(fig33a.status == Status.FOUND)
    u = np.asarray(fig33a.speed)
    assert np.all(np.diff(u, axis=0) > 0)
    assert np.all(np.diff(u, axis=1) < 0)


@pytest.mark.slow  # moved out of the 5-minute default tier (~28 s there)
def test_sweep_matches_single_solves(base, fig33a):
    grid = fig33a.grid()
    for i, j in [(0, 0), (2, 1), (4, 3)]:
        wing = base.replace(mu=float(grid["mu"][i, j]), a_h=float(grid["a_h"][i, j]))
        one = aj.flutter(wing, MODES)
        assert float(fig33a.speed[i, j]) == pytest.approx(float(one.speed), rel=1e-12)
        assert float(fig33a.frequency[i, j]) == pytest.approx(float(one.frequency), rel=1e-12)
        div = aj.divergence(wing, MODES)
        if int(div.status) == Status.FOUND:
            assert float(fig33a.divergence_speed[i, j]) == pytest.approx(float(div.speed),
                                                                         rel=1e-12)


def test_sweep_sensitivities_match_fd(base, fig33a):
    i, j = 2, 3
    grid = fig33a.grid()
    mu, a_h = float(grid["mu"][i, j]), float(grid["a_h"][i, j])

    def u(**kw):
        return float(aj.flutter(base.replace(**{"mu": mu, "a_h": a_h, **kw}), MODES).speed)

    fd_mu = (u(mu=mu + 1e-4) - u(mu=mu - 1e-4)) / 2e-4
    fd_ah = (u(a_h=a_h + 1e-6) - u(a_h=a_h - 1e-6)) / 2e-6
    assert float(fig33a.sensitivities["mu"][i, j]) == pytest.approx(fd_mu, rel=1e-5)
    assert float(fig33a.sensitivities["a_h"][i, j]) == pytest.approx(fd_ah, rel=1e-5)


@pytest.mark.slow  # moved out of the 5-minute default tier (~14 s there)
def test_fig33b_cg_forward_raises_flutter_speed(base):
    """Fig. 33(b): moving the CG forward (x_α decreasing in aerojax's sign) raises U_F
    (monotone for the CG aft of the axis; further aft, beyond x_α ≈ 0.35, it levels off)."""
    res = sweep(base, {"x_alpha": np.linspace(0.0, 0.3, 4)}, MODES)
    found = np.asarray(res.status) == Status.FOUND
    assert found.all()
    assert np.all(np.diff(np.asarray(res.speed)) < 0)


@pytest.mark.slow  # moved out of the 5-minute default tier (~29 s there)
def test_fig33c_grid_and_chunking(base):
    grid = {"x_alpha": np.linspace(0.0, 0.3, 3), "a_h": np.linspace(-0.4, 0.4, 3)}
    whole = sweep(base, grid, MODES)
    chunked = sweep(base, grid, MODES, chunk_size=4, progress=True)
    np.testing.assert_array_equal(whole.speed, chunked.speed)
    np.testing.assert_array_equal(whole.status, chunked.status)
    u = np.asarray(whole.speed)
    assert np.all(np.diff(u, axis=1) < 0)  # falls as a_h rises, at every x_α
    assert np.all(np.diff(u, axis=0) < 0)  # falls as the CG moves aft


@pytest.mark.slow  # moved out of the 5-minute default tier (~31 s there)
def test_no_flutter_and_divergence_first_are_marked(base, fig33a):
    # CG well forward of the axis: no flutter below u_max at a_h = −0.3, and flutter
    # above the divergence speed at a_h = 0.3 — both points diverge first
    res = sweep(base.replace(x_alpha=-0.4), {"a_h": np.array([-0.3, 0.3])}, MODES)
    st, u = np.asarray(res.status), np.asarray(res.speed)
    assert st[0] == Status.NOT_FOUND and np.isinf(u[0]) and np.isnan(res.frequency[0])
    assert st[1] == Status.FOUND and u[1] > float(res.divergence_speed[1])
    assert np.all(np.asarray(res.divergence_status) == Status.FOUND)
    assert np.all(np.asarray(res.divergence_first))
    assert not np.any(np.asarray(fig33a.divergence_first))  # paper case 1: flutter first
    assert np.isnan(res.sensitivities.get("mu", np.nan))  # none requested here


@pytest.mark.parametrize("aero", ["wagner", "theodorsen"])
@pytest.mark.slow  # moved out of the 5-minute default tier (~174 s there)
def test_sweep_with_unsteady_aerodynamics_matches_single_solves(base, aero):
    """``aero`` selects the aerodynamic model (docs/theory.md §5) for every point (2-1-1
    modes: small)."""
    res = sweep(base, {"mu": [30.0, 50.0]}, (2, 1, 1), sensitivities=("mu",), aero=aero,
                progress=False)
    for i, mu in enumerate([30.0, 50.0]):
        one = aj.flutter(base.replace(mu=mu), (2, 1, 1), aero=aero)
        assert int(res.status[i]) == int(one.status) == Status.FOUND
        assert float(res.speed[i]) == pytest.approx(float(one.speed), rel=1e-10)
    quasi = sweep(base, {"mu": [30.0, 50.0]}, (2, 1, 1), progress=False)
    assert not np.allclose(np.asarray(res.speed), np.asarray(quasi.speed), rtol=1e-3)
    # divergence is static: the same for every model
    np.testing.assert_allclose(np.asarray(res.divergence_speed),
                               np.asarray(quasi.divergence_speed), rtol=1e-12)
    with pytest.raises(aj.AerojaxInputError, match="aero = 'bogus'"):
        sweep(base, {"mu": [30.0]}, (2, 1, 1), aero="bogus")


@pytest.mark.slow  # moved out of the 5-minute default tier (~21 s there)
def test_sweep_over_a_typical_section():
    section = aj.hodges_pierce_section()
    res = sweep(section, {"x_alpha": [0.1, 0.2]}, aero="theodorsen", progress=False)
    for i, x in enumerate([0.1, 0.2]):
        one = aj.flutter(section.replace(x_alpha=x), aero="theodorsen")
        assert float(res.speed[i]) == pytest.approx(float(one.speed), rel=1e-10)


def test_bad_sweep_input_names_the_parameter(base):
    with pytest.raises(aj.AerojaxInputError, match="grid field = 'nope'"):
        sweep(base, {"nope": [1.0]})
    with pytest.raises(aj.AerojaxInputError, match="mu"):
        sweep(base, {"mu": [-1.0, 10.0]})
    with pytest.raises(aj.AerojaxInputError, match="r_alpha"):
        sweep(base, {"x_alpha": [0.0, 0.9]})
    with pytest.raises(aj.AerojaxInputError, match="sensitivity"):
        sweep(base, {"mu": [30.0]}, sensitivities=("bad",))


_MULTI = textwrap.dedent("""
    import json, sys
    import numpy as np
    import aerojax as aj, jax
    from aerojax.studies.sweep import sweep
    base = aj.paper_wing_parameters(1).replace(name="sweep")
    grid = {"mu": np.linspace(20, 60, 3), "a_h": np.linspace(-0.4, 0.4, 3)}
    devices = jax.devices()[: int(sys.argv[1])]
    r = sweep(base, grid, (4, 2, 2), sensitivities=("mu",), devices=devices, chunk_size=4)
    print(json.dumps({"n": len(jax.devices()), "used": len(devices),
                      "speed": np.asarray(r.speed).tolist(),
                      "status": np.asarray(r.status).tolist(),
                      "div": np.asarray(r.divergence_speed).tolist(),
                      "dmu": np.asarray(r.sensitivities["mu"]).tolist()}))
""")


@pytest.mark.slow
def test_multi_device_sharding_identical_to_one_device():
    import json

    env = dict(os.environ, XLA_FLAGS="--xla_force_host_platform_device_count=4",
               JAX_PLATFORMS="cpu")
    runs = {}
    for n in (4, 1):
        out = subprocess.run([sys.executable, "-c", _MULTI, str(n)], env=env,
                             capture_output=True, text=True, timeout=180, check=True)
        runs[n] = json.loads(out.stdout.strip().splitlines()[-1])
    assert runs[4]["n"] == 4 and runs[4]["used"] == 4 and runs[1]["used"] == 1
    assert runs[4]["status"] == runs[1]["status"]
    # the same points, the same searches: equal to the search tolerance (rtol 1e-12) —
    # not bit for bit, since XLA vectorizes a 1-point and a 4-point batch differently
    for key in ("speed", "div", "dmu"):
        np.testing.assert_allclose(runs[4][key], runs[1][key], rtol=1e-10, err_msg=key)


@pytest.mark.slow  # moved out of the 5-minute default tier (~21 s there)
def test_fig33_plots(fig33a, base, tmp_path):
    from matplotlib.figure import Figure

    from aerojax.plots.sweep import sensitivity_figure, sweep_figure

    fig = sweep_figure(fig33a, path=tmp_path / "a.png")
    assert isinstance(fig, Figure) and (tmp_path / "a.png").stat().st_size > 0
    assert fig.axes[0].get_xlabel() == "μ" and fig.axes[0].get_ylabel() == "a_h"
    sens = sensitivity_figure(fig33a)
    assert len([a for a in sens.axes if a.get_title()]) == 2
    line = sweep(base.replace(x_alpha=-0.4), {"a_h": np.array([-0.3, 0.0, 0.3])}, MODES)
    fig_b = sweep_figure(line)
    labels = fig_b.axes[0].get_legend_handles_labels()[1]
    assert "no flutter below u_max" in labels and "divergence first (U_D)" in labels


@pytest.mark.slow  # moved out of the 5-minute default tier (~28 s there)
def test_devices_are_this_processes(base):
    """``devices``: a subset of this process's devices (tests/test_distributed.py: across
    processes)."""
    import jax

    one = sweep(base, {"mu": [30.0]}, (2, 1, 1), devices=jax.local_devices()[:1])
    assert int(one.status[0]) == Status.FOUND
    with pytest.raises(aj.AerojaxInputError, match="devices = \\['cpu'\\] is not allowed: "
                       "it must be a non-empty list of this process's devices"):
        sweep(base, {"mu": [30.0]}, (2, 1, 1), devices=["cpu"])
