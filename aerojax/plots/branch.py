"""LCO branch figure: the continued branch of limit cycles with time-marching points.

:func:`branch_figure` draws an :class:`~aerojax.LCOBranch` (docs/theory.md §12.3) as tip
twist amplitude [deg] and tip flap amplitude [mm] versus U/U_F: stable orbits solid,
unstable dashed, the Hopf point and the folds marked with their U/U_F. Optional
time-marching results (:func:`aerojax.lco`, vmapped over speeds) are overlaid: settled
LCOs as dots at their amplitude, decayed responses at zero, and runaways — unbounded, so
with no amplitude to plot — as markers on the top edge inside a shaded "runs away" band,
which the fold of the branch explains (no bounded orbit attracts the response there).
Returns a :class:`matplotlib.figure.Figure` (no pyplot state).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from aerojax.nonlinear.lco import LCOStatus

#: (field index in tip_amplitude, scale to plotted unit, axis label) of the two panels.
_PANELS = ((1, 180 / np.pi, "tip twist amplitude [deg]"),
           (0, 1e3, "tip flap amplitude [mm]"))
_LAG_PANEL = (2, 1e3, "tip lag amplitude [mm]")
_BRANCH = "tab:blue"
_EVENT_NAMES = {"fold": "fold", "period_doubling": "period doubling",
                "neimark_sacker": "Neimark-Sacker"}


def _segments(stable):
    """``(start, stop, stable)`` index ranges (stop inclusive) of runs of equal
    stability; an unstable run reaches one point into its stable neighbours (a fold, where
    stability changes, is a stable point), so the line is unbroken."""
    stable = np.asarray(stable, dtype=bool)
    out, start, last = [], 0, stable.size - 1
    for i in range(1, stable.size + 1):
        if i == stable.size or stable[i] != stable[start]:
            a, b, st = start, i - 1, bool(stable[start])
            out.append((a, b, st) if st else (max(a - 1, 0), min(b + 1, last), st))
            start = i
    return out


def _marching_arrays(marching):
    ratios, results = marching
    ratios = np.asarray(ratios, dtype=float)
    return ratios, np.asarray(results.tip_amplitude), np.asarray(results.status)


def branch_figure(branch, marching=None, title: str | None = None, *,
                  lag: bool = False) -> Figure:
    """The LCO branch versus U/U_F, two panels: tip twist [deg] and tip flap [mm]
    amplitude (half peak-to-peak); with ``lag`` a third, tip lag [mm].

    Args:
        branch: an :class:`~aerojax.LCOBranch` (:func:`aerojax.lco_branch`).
        marching: optional ``(speed_ratios, results)``, ``results`` a vmapped
            :class:`~aerojax.LCOResult` at ``speed_ratios`` × U_F: settled LCOs are dots,
            decayed points sit at zero, runaways are marked at the top edge of a shaded
            band (never at zero amplitude).
        title: figure title.
        lag: add the tip lag amplitude panel (the paper's Figs. 16 and 19).
    """
    panels = _PANELS + ((_LAG_PANEL,) if lag else ())
    ratio = np.asarray(branch.speed_ratio, dtype=float)
    amp = np.asarray(branch.tip_amplitude, dtype=float)
    stable = np.asarray(branch.stable, dtype=bool).copy()
    events = list(branch.events)
    for i, e in enumerate(events[:-1]):  # the Hopf orbit is neutral (a multiplier at 1):
        if e == "hopf":                  # draw it as the orbits next to it
            stable[i] = stable[i + 1]
    fig = Figure(figsize=(10.5, 3.5 * len(panels)), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True)
    if marching is not None:
        m_ratio, m_amp, m_status = _marching_arrays(marching)
        runaway = m_status == LCOStatus.RUNAWAY
    for ax, (f, scale, label) in zip(axes, panels):
        y = amp[:, f] * scale
        for k, (a, b, st) in enumerate(_segments(stable)):
            ax.plot(ratio[a:b + 1], y[a:b + 1], "-" if st else "--", color=_BRANCH,
                    linewidth=1.6 if st else 1.2,
                    label=None if k > 1 else ("stable LCO" if st else "unstable LCO"))
        x_lo, x_hi = min(ratio.min(), 1.0), max(ratio.max(), 1.0)
        if marching is not None and m_ratio.size:
            x_lo, x_hi = min(x_lo, m_ratio.min()), max(x_hi, m_ratio.max())
        pad = 0.03 * max(x_hi - x_lo, 1e-3)
        ax.plot([x_lo - pad, 1.0], [0, 0], "-", color="0.4", linewidth=1.0,
                label="equilibrium (stable / unstable)")
        ax.plot([1.0, x_hi + pad], [0, 0], "--", color="0.4", linewidth=1.0)
        for i, e in enumerate(events):
            if e == "hopf":
                ax.plot(ratio[i], y[i], "*", color="k", markersize=11, zorder=5,
                        label="Hopf (flutter)")
                ax.annotate(f"Hopf {ratio[i]:.4f} U_F", (ratio[i], y[i]),
                            textcoords="offset points", xytext=(8, 4), fontsize="small")
            elif e is not None:
                ax.plot(ratio[i], y[i], "D", color="tab:purple", markersize=7, zorder=5)
                # labels clear of the branch: right of a fold back to lower speeds, right
                # and below one back to higher speeds, left of other events
                near = ratio[[max(i - 1, 0), min(i + 1, ratio.size - 1)]]
                where = ("right" if ratio[i] >= near.max() else "below") if e == "fold" \
                    else "left"
                offset, ha, va = {"right": ((8, 0), "left", "center"),
                                  "below": ((8, -6), "left", "top"),
                                  "left": ((-8, 0), "right", "center")}[where]
                ax.annotate(f"{_EVENT_NAMES.get(e, e)} {ratio[i]:.4f} U_F", (ratio[i], y[i]),
                            textcoords="offset points", xytext=offset, ha=ha, va=va,
                            fontsize="small", color="tab:purple")
        if any(e not in (None, "hopf") for e in events):
            ax.plot([], [], "D", color="tab:purple", label="fold / bifurcation of the branch")
        if marching is not None:
            _overlay_marching(ax, m_ratio, m_amp[:, f] * scale, m_status, runaway,
                              np.asarray(branch.speed_ratio)[branch.folds])
        ax.set_xlim(x_lo - pad, x_hi + pad)
        top = np.nanmax(np.concatenate([y, [0.0]] + ([m_amp[~runaway, f] * scale]
                                                     if marching is not None else [])))
        top = top if np.isfinite(top) and top > 0 else 1.0
        ax.set_ylim(-0.04 * top, 1.12 * top)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside right upper",
               fontsize="small")
    axes[-1].set_xlabel("U / U_F")
    fig.supxlabel(_note(branch, marching), fontsize="small")
    if title:
        fig.suptitle(title)
    return fig


def _note(branch, marching) -> str:
    """The line under the panels: criticality, folds, where time marching runs away."""
    note = f"branch: {branch.criticality} Hopf at U_F = {branch.hopf_speed:.4g} m/s"
    if len(branch.fold_speeds):
        folds = ", ".join(f"{u / branch.hopf_speed:.4f}" for u in branch.fold_speeds)
        note += f"; folds at {folds} U_F"
    if marching is not None:
        ratios, _, status = _marching_arrays(marching)
        runaway = status == LCOStatus.RUNAWAY
        if runaway.any():
            note += (f"\ntime marching runs away from {ratios[runaway].min():.4f} U_F: "
                     "past the fold no bounded LCO attracts it")
    return note


def _overlay_marching(ax, ratio, y, status, runaway, folds) -> None:
    """Time-marching points: LCO dots, decayed at zero, runaways on the top edge over a
    shaded band (their amplitude is unbounded) that starts at the fold between the last
    settled and the first runaway speed (else halfway between them)."""
    lco = (status == LCOStatus.LCO) & np.isfinite(y)
    ax.scatter(ratio[lco], y[lco], s=26, color="tab:orange", edgecolor="k", linewidth=0.5,
               zorder=6, label="time marching: LCO")
    decayed = status == LCOStatus.DECAYED
    if decayed.any():
        ax.scatter(ratio[decayed], np.zeros(decayed.sum()), marker="v", s=30,
                   color="tab:green", zorder=6, label="time marching: decayed")
    other = ~(lco | decayed | runaway) & np.isfinite(y)
    if other.any():
        ax.scatter(ratio[other], y[other], marker="s", s=24, color="0.5", zorder=6,
                   label="time marching: not converged")
    if runaway.any():
        lo, hi = ratio[runaway].min(), ratio[runaway].max()
        settled = ratio[~runaway & (ratio < lo)]
        left = 0.5 * (settled.max() + lo) if settled.size else lo
        between = [r for r in folds if (settled.max() if settled.size else -np.inf) < r <= lo]
        left = max(between) if between else left
        ax.axvspan(left, hi, color="tab:red", alpha=0.08, linewidth=0)
        ax.scatter(ratio[runaway], np.full(runaway.sum(), 0.97), marker="^", s=40,
                   color="tab:red", transform=ax.get_xaxis_transform(), clip_on=False,
                   zorder=6, label="time marching: runs away (unbounded)")
        ax.text(0.5 * (left + hi), 0.9, "runs away", transform=ax.get_xaxis_transform(),
                ha="center", va="top", color="tab:red", fontsize="small")


__all__ = ["branch_figure"]
