"""Nonlinear-response figures (the paper's Figs. 9–32).

* :func:`time_history_figure` — tip flap, twist and lag versus time (Figs. 9–13);
  several responses overlay (mode-count convergence, Figs. 9–11).
* :func:`phase_portrait_figure` — tip displacement versus velocity (Fig. 32).
* :func:`bifurcation_figure` — LCO amplitude versus U/U_F with statuses (Figs. 14–19).
* :func:`spanwise_figure` — amplitude envelopes along the span and the static lag offset
  (Figs. 20–23).
* :func:`cross_section_figure` — the chord's motion at a span station over one cycle
  (Figs. 24–29); :func:`nodal_line_figure` — the flap node position versus U (Fig. 30);
  :func:`wing_deflection_figure` — the deflected wing over one cycle (Fig. 31).

Units on the axes: flap and lag in mm, twist in degrees. Each function returns a
:class:`matplotlib.figure.Figure` (no pyplot state).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from aerojax.model.structure import as_model
from aerojax.nonlinear.lco import FIELDS, LCOResult, LCOStatus
from aerojax.nonlinear.response import TimeResponse

_SCALE = (1e3, 180 / np.pi, 1e3)  # m → mm, rad → deg, m → mm
_UNITS = ("flap [mm]", "twist [deg]", "lag [mm]")
_RATE_UNITS = ("flap rate [mm/s]", "twist rate [deg/s]", "lag rate [mm/s]")
_STATUS_STYLE = {
    LCOStatus.DECAYED: dict(marker="v", color="tab:green", label="decayed"),
    LCOStatus.LCO: dict(marker="o", color="tab:blue", label="LCO"),
    LCOStatus.NOT_CONVERGED: dict(marker="s", color="tab:orange", label="not converged"),
    LCOStatus.RUNAWAY: dict(marker="x", color="tab:red", label="runaway"),
    LCOStatus.INVALID_INPUT: dict(marker="D", color="0.5", label="invalid input"),
}


def _np(x):
    return np.asarray(x)


def _pick(result, i):
    """Member ``i`` of a vmapped result."""
    import jax

    return jax.tree_util.tree_map(lambda a: a[i], result)


def time_history_figure(responses, *, labels=None, title: str | None = None) -> Figure:
    """Tip flap, twist and lag histories (Figs. 12–13; overlaid: Figs. 9–11).

    Args:
        responses: one :class:`~aerojax.TimeResponse` or a list of them.
        labels: legend labels, one per response.
    """
    if isinstance(responses, TimeResponse):
        responses = [responses]
    fig = Figure(figsize=(8, 7), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for j, r in enumerate(responses):
        t = _np(r.ts)
        for f, ax in enumerate(axes):
            label = None if labels is None else labels[j]
            ax.plot(t, _np(r.tip[f]) * _SCALE[f], linewidth=0.7, label=label)
    for f, ax in enumerate(axes):
        ax.set_ylabel(f"tip {_UNITS[f]}")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    if labels is not None:
        axes[0].legend(fontsize="small")
    if title:
        fig.suptitle(title)
    return fig


def phase_portrait_figure(response, *, title: str | None = None) -> Figure:
    """Tip displacement versus velocity for flap, twist and lag (Fig. 32).

    ``response`` is a :class:`~aerojax.TimeResponse` (the whole trajectory, spiralling onto
    the cycle) or an :class:`~aerojax.LCOResult` (its last window: the cycle itself).
    """
    if isinstance(response, LCOResult):
        shapes_rate = _np(response.window_tip_rate())
        tip = _np(response.window_fields([float(_np(response.stations)[-1])]))[:, :, 0]
    else:
        shapes_rate, tip = _np(response.tip_rate), _np(response.tip)
    fig = Figure(figsize=(11, 3.6), layout="constrained")
    axes = fig.subplots(1, 3)
    for f, ax in enumerate(axes):
        ok = np.isfinite(tip[f]) & np.isfinite(shapes_rate[f])
        ax.plot(tip[f][ok] * _SCALE[f], shapes_rate[f][ok] * _SCALE[f], linewidth=0.5)
        ax.set_xlabel(f"tip {_UNITS[f]}")
        ax.set_ylabel(f"tip {_RATE_UNITS[f]}")
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


def lco_figure(response: TimeResponse, *, title: str | None = None) -> Figure:
    """Tip histories (left) and phase portraits (right) of one response, as drawn by
    ``aerojax lco --plot``."""
    fig = Figure(figsize=(11, 8), layout="constrained")
    axes = fig.subplots(3, 2, width_ratios=(2, 1))
    t = _np(response.ts)
    tip, rate = _np(response.tip), _np(response.tip_rate)
    for f in range(3):
        ok = np.isfinite(tip[f]) & np.isfinite(rate[f])
        axes[f, 0].plot(t[ok], tip[f][ok] * _SCALE[f], linewidth=0.6)
        axes[f, 0].set_ylabel(f"tip {_UNITS[f]}")
        axes[f, 1].plot(tip[f][ok] * _SCALE[f], rate[f][ok] * _SCALE[f], linewidth=0.4)
        axes[f, 1].set_xlabel(f"tip {_UNITS[f]}")
        axes[f, 1].set_ylabel(_RATE_UNITS[f])
        for ax in axes[f]:
            ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("t [s]")
    if title:
        fig.suptitle(title)
    return fig


def bifurcation_figure(ratios, results: LCOResult, *, title: str | None = None) -> Figure:
    """LCO amplitude (half peak-to-peak) of the tip fields versus U/U_F (Figs. 14–19).

    Args:
        ratios: U/U_F of each member of the vmapped ``results``.
        results: a vmapped :class:`~aerojax.LCOResult`. Markers show the status; runaway
            speeds are marked on the axis (their amplitude is unbounded). The lag panel
            also shows the mean (the static lag offset).
    """
    ratios = _np(ratios)
    amp, mean, status = _np(results.tip_amplitude), _np(results.tip_mean), _np(results.status)
    fig = Figure(figsize=(8, 8), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for f, ax in enumerate(axes):
        ok = np.isfinite(amp[:, f])
        ax.plot(ratios[ok], amp[ok, f] * _SCALE[f], color="0.6", linewidth=0.8)
        for code, style in _STATUS_STYLE.items():
            sel = status == code
            if not sel.any():
                continue
            y = np.where(np.isfinite(amp[sel, f]), amp[sel, f] * _SCALE[f], 0.0)
            ax.scatter(ratios[sel], y, s=22, **style)
        if f == 2:
            okm = np.isfinite(mean[:, 2])
            ax.plot(ratios[okm], mean[okm, 2] * _SCALE[2], "--", color="k", linewidth=0.8,
                    label="lag mean (static offset)")
        ax.set_ylabel(f"tip {_UNITS[f]} amplitude")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize="small")
    axes[2].legend(fontsize="small")
    axes[-1].set_xlabel("U / U_F")
    if title:
        fig.suptitle(title)
    return fig


def spanwise_figure(ratios, results: LCOResult, *, title: str | None = None) -> Figure:
    """Amplitude envelopes of flap, twist and lag along the span (Figs. 20–22) and the
    static lag offset (Fig. 23), one curve per speed with a bounded LCO."""
    ratios = _np(ratios)
    status = _np(results.status)
    x = _np(results.stations)[0]
    amp, mean = _np(results.amplitude), _np(results.mean)
    fig = Figure(figsize=(10, 7), layout="constrained")
    axes = fig.subplots(2, 2).ravel()
    for i, r in enumerate(ratios):
        if status[i] != LCOStatus.LCO:
            continue
        for f in range(3):
            axes[f].plot(x, amp[i, f] * _SCALE[f], label=f"{r:.3f} U_F")
        axes[3].plot(x, mean[i, 2] * _SCALE[2], label=f"{r:.3f} U_F")
    for f in range(3):
        axes[f].set_ylabel(f"{_UNITS[f]} amplitude")
    axes[3].set_ylabel("lag mean (static offset) [mm]")
    for ax in axes:
        ax.set_xlabel("span x [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize="x-small")
    if title:
        fig.suptitle(title)
    return fig


def _one_cycle(result: LCOResult):
    """Indices of the last window covering one period of the tip flap."""
    t = _np(result.window_t)
    f = float(_np(result.frequency))
    n = len(t)
    if not np.isfinite(f) or f <= 0:
        return np.arange(n)
    per = int(round(1.0 / f / (t[1] - t[0])))
    return np.arange(max(0, n - per - 1), n)


def cross_section_figure(result: LCOResult, wing, stations, *, n_instants: int = 16,
                         title: str | None = None) -> Figure:
    """The chord line at span ``stations`` [m] over one LCO cycle (Figs. 24–29).

    Each line is the section (leading to trailing edge) at one instant; its vertical
    position is −(w + dθ) at the distance d aft of the elastic axis (plotted up
    positive). The point where the lines cross is the section's node.
    """
    stations = np.atleast_1d(stations)
    fields = _np(result.window_fields(stations))  # (3, p, k)
    idx = _one_cycle(result)
    pick = idx[np.linspace(0, len(idx) - 1, n_instants).astype(int)]
    semichords, axes_ah = (np.asarray(v) for v in as_model(wing).section_geometry(
        stations / float(as_model(wing).reference_length)))
    fig = Figure(figsize=(4 * len(stations), 3.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(stations)))
    for k, ax in enumerate(axes):
        b = float(semichords[k])
        ea = b * (1 + float(axes_ah[k]))  # EA aft of the leading edge
        chord = np.linspace(0.0, 2 * b, 21)
        for p in pick:
            w, th = fields[0, p, k], fields[1, p, k]
            ax.plot(chord * 1e3, -(w + (chord - ea) * th) * 1e3, color="tab:blue",
                    linewidth=0.7, alpha=0.8)
        ax.axvline(ea * 1e3, color="0.5", linestyle=":", linewidth=0.8)
        ax.set_title(f"x = {stations[k]:.3f} m")
        ax.set_xlabel("chordwise position from LE [mm]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("upward displacement [mm]")
    if title:
        fig.suptitle(title)
    return fig


def nodal_line_figure(ratios, line, wing, *, title: str | None = None) -> Figure:
    """The flap nodal line versus U/U_F (Fig. 30): the span station where the section
    rotates about a fixed node and the node's chordwise position there
    (:func:`aerojax.nonlinear.lco.nodal_line` of a vmapped result), with the section's leading and
    trailing edges."""
    ratios = _np(ratios)
    station, chord_pos = _np(line.station), _np(line.chord_position)
    fig = Figure(figsize=(10, 4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    ok = np.isfinite(station)
    ax1.plot(ratios[ok], station[ok], "o-")
    ax1.axhline(float(wing.span), color="0.5", linestyle=":", label="tip")
    ax1.set_ylabel("nodal station, span x [m]")
    ax1.legend(fontsize="small")
    ax2.plot(ratios[ok], chord_pos[ok] * 1e3, "o-")
    ax2.axhline(0.0, color="0.5", linestyle=":", label="leading edge")
    ax2.axhline(float(wing.chord) * 1e3, color="0.5", linestyle="--", label="trailing edge")
    ax2.set_ylabel("node, chordwise from LE [mm]")
    ax2.legend(fontsize="small")
    for ax in (ax1, ax2):
        ax.set_xlabel("U / U_F")
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


def wing_deflection_figure(result: LCOResult, *, n_instants: int = 12,
                           title: str | None = None) -> Figure:
    """Flap, twist and lag along the span at instants of one LCO cycle (Fig. 31)."""
    x = _np(result.stations)
    fields = _np(result.window_fields(x))
    idx = _one_cycle(result)
    pick = idx[np.linspace(0, len(idx) - 1, n_instants).astype(int)]
    fig = Figure(figsize=(8, 7), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for f, ax in enumerate(axes):
        for p in pick:
            ax.plot(x, fields[f, p] * _SCALE[f], linewidth=0.7)
        ax.set_ylabel(_UNITS[f])
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("span x [m]")
    if title:
        fig.suptitle(title)
    return fig


__all__ = [
    "FIELDS", "bifurcation_figure", "cross_section_figure", "lco_figure", "nodal_line_figure",
    "phase_portrait_figure", "spanwise_figure", "time_history_figure",
    "wing_deflection_figure",
]
