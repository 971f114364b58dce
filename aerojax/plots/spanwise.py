"""Figures of spanwise-varying wings (docs/theory.md §11.5): where the flutter speed is
sensitive to stiffness and mass along the span."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from aerojax.studies.spanwise_sensitivity import SpanwiseSensitivity

_PANELS = (("gj", "dU_F/dGJ(x)\n[m/s per N·m² per m]"),
           ("ei_flap", "dU_F/dEI_flap(x)\n[m/s per N·m² per m]"),
           ("mass", "dU_F/dm(x)\n[m/s per kg/m per m]"))


def sensitivity_figure(sens: SpanwiseSensitivity, *, title: str | None = None,
                       path=None) -> Figure:
    """dU_F/dGJ(x), dU_F/dEI_flap(x) and dU_F/dm(x) along the span (per unit length: the
    derivative densities), with the concentrated masses' dU_F/dM as markers on the mass
    panel (right axis). Returns the Figure (saved to ``path`` if given)."""
    x = np.asarray(sens.stations)
    fig = Figure(figsize=(7.0, 7.5), layout="constrained")
    axes = fig.subplots(len(_PANELS), 1, sharex=True)
    for ax, (field, label) in zip(axes, _PANELS):
        y = np.asarray(sens.density(field))
        ax.stairs(y, x, color="C0", lw=1.6, baseline=None)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    stations = np.asarray(sens.mass_stations)
    if stations.size:
        twin = axes[-1].twinx()
        twin.plot(stations, np.asarray(sens.masses["mass"]), "o", color="C3", ms=4,
                  label="concentrated masses: dU_F/dM [m/s per kg]")
        twin.set_ylabel("dU_F/dM [m/s per kg]", color="C3")
        twin.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("span position x [m]")
    speed = float(sens.speed)
    head = f"U_F = {speed:.4g} m/s at {float(sens.frequency_hz):.4g} Hz" if np.isfinite(
        speed) else "flutter not found: no sensitivities"
    fig.suptitle(f"{title}\n{head}" if title else head)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
