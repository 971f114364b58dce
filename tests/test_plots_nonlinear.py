"""Smoke tests of aerojax.plots.nonlinear: every figure builds from small results and
draws what it was given."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from matplotlib.figure import Figure

import aerojax
from aerojax.nonlinear.lco import lco, nodal_line
from aerojax.plots import nonlinear as pn

MODES = aerojax.Modes(4, 2, 2)


@pytest.fixture(scope="module")
def data():
    wing = aerojax.paper_wing(1)
    u_f = float(aerojax.flutter(wing, MODES).speed)
    ratios = np.array([0.9, 1.05, 1.3])
    res = jax.vmap(lambda u: lco(wing, u, MODES, t_max=3.0))(jnp.asarray(ratios * u_f))
    resp = aerojax.simulate(wing, 1.05 * u_f, MODES, t_end=0.2, n_save=201)
    return wing, ratios, res, resp


@pytest.mark.slow  # moved out of the 5-minute default tier (~24 s there)
def test_figures(data, tmp_path):
    wing, ratios, res, resp = data
    one = jax.tree_util.tree_map(lambda a: a[1], res)
    figs = [
        pn.time_history_figure([resp, resp], labels=["a", "b"], title="t"),
        pn.phase_portrait_figure(resp), pn.phase_portrait_figure(one),
        pn.bifurcation_figure(ratios, res), pn.spanwise_figure(ratios, res),
        pn.cross_section_figure(one, wing, [0.5, 0.54]),
        pn.nodal_line_figure(ratios, nodal_line(res, wing), wing),
        pn.wing_deflection_figure(one),
    ]
    for k, fig in enumerate(figs):
        assert isinstance(fig, Figure)
        assert any(ax.lines or ax.collections for ax in fig.axes)
        fig.savefig(tmp_path / f"f{k}.png", dpi=40)
    # the time history draws the tip flap in mm
    y = figs[0].axes[0].lines[0].get_ydata()
    np.testing.assert_allclose(y, np.asarray(resp.tip_flap) * 1e3)


def test_every_lco_status_has_a_marker():
    # a status without a style would silently drop its points from the bifurcation figure
    assert set(pn._STATUS_STYLE) == set(aerojax.LCOStatus)
    assert len({s["label"] for s in pn._STATUS_STYLE.values()}) == len(aerojax.LCOStatus)
