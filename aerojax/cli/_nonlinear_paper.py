"""The nonlinear step of ``aerojax paper``: the paper's Figs. 9–32 (§3.3).

The LCO amplitude figures (Figs. 14–16, case 1; 17–19, case 2) draw the LCO branch
continued from the Hopf point (:func:`aerojax.lco_branch`, docs/theory.md §12.3) with the
time-marching points overlaid (:func:`aerojax.plots.branch.branch_figure`): where time
marching runs away, the branch has passed its fold and no bounded LCO is left.
"""

from __future__ import annotations

from pathlib import Path

from aerojax.cli import _common

#: Speed ratios U/U_F of the sweeps (16 each: two vmapped batches of 8).
CASE1_RATIOS = (0.9, 0.99, 1.01, 1.02, 1.04, 1.06, 1.08, 1.09, 1.1, 1.12, 1.14, 1.15, 1.16,
                1.17, 1.18, 1.2)
CASE2_RATIOS = (0.9, 0.95, 0.99, 1.01, 1.015, 1.02, 1.025, 1.03, 1.035, 1.04, 1.045, 1.05,
                1.055, 1.06, 1.08, 1.1)
MODES = (4, 2, 2)


def _member(results, i):
    import jax

    return jax.tree_util.tree_map(lambda a: a[i], results)


def branch_line(case: int, branch) -> str:
    """``case N: Hopf <super|sub>critical at U_F; bounded LCOs end at the fold ...``."""
    line = f"case {case}: Hopf {branch.criticality} at U_F = {branch.hopf_speed:.4f} m/s"
    above = [i for i in branch.folds if branch.speed_ratio[i] > 1.0]
    if not above:
        return line + f"; no fold above U_F on the branch ({branch.stop})"
    i = max(above, key=lambda k: branch.speed_ratio[k])
    return (line + f"; bounded LCOs end at the fold U = {float(branch.speed[i]):.2f} m/s "
            f"({float(branch.speed_ratio[i]):.4f} U_F); above it the response runs away")


def nonlinear_step(out_dir: Path) -> list[str]:
    """Figs. 9-32 (LCO, cases 1 and 2, modes 4-2-2): nonlinear_*.png, nonlinear.json."""
    import numpy as np

    import aerojax
    from aerojax.cli.bifurcation import summary_lines, sweep
    from aerojax.cli.branch import report_of
    from aerojax.cli.lco import result_row
    from aerojax.nonlinear.lco import nodal_line
    from aerojax.plots import nonlinear as pn
    from aerojax.plots.branch import branch_figure

    lines, report = [], {}
    for case, ratios in ((1, CASE1_RATIOS), (2, CASE2_RATIOS)):
        wing = aerojax.paper_wing(case)
        u_f = float(aerojax.flutter(wing, MODES).speed)
        ratios = np.asarray(ratios)
        res = sweep(wing, MODES, ratios * u_f, y0=None, t_max=20.0, rtol=1e-8, batch=8,
                    progress=False)
        rows = [result_row(_member(res, i), u_f) for i in range(ratios.size)]
        line = nodal_line(res, wing)
        for i, row in enumerate(rows):
            row["nodal_station_m"] = _common.finite_or_none(line.station[i])
            row["nodal_chord_position_m"] = _common.finite_or_none(line.chord_position[i])
        branch = aerojax.lco_branch(wing, MODES)
        report[f"case {case}"] = {
            "flutter_speed": u_f, "rows": rows,
            "branch": {k: v for k, v in report_of(
                branch, label=f"case {case}", modes=MODES, aero="quasi_steady",
                harmonics=12).items() if k != "marching"}}
        figs = "14-16" if case == 1 else "17-19"
        branch_figure(branch, (ratios, res), lag=True,
                      title=f"case {case}: LCO branch and time marching (Figs. {figs})"
                      ).savefig(out_dir / f"nonlinear_bifurcation_case{case}.png", dpi=110)
        pn.spanwise_figure(ratios, res, title=f"case {case}: spanwise LCO amplitude and "
                           "static lag offset (Figs. 20-23)").savefig(
            out_dir / f"nonlinear_spanwise_case{case}.png", dpi=110)
        lines.append(branch_line(case, branch))
        lines += [f"case {case}: " + s for s in summary_lines(ratios, rows)]
        if case == 1:
            i101 = int(np.argmin(np.abs(ratios - 1.01)))
            pn.cross_section_figure(_member(res, i101), wing, [0.5, 0.54, 0.58],
                                    title="case 1, 1.01 U_F (Figs. 24-26)").savefig(
                out_dir / "nonlinear_cross_section_1.01.png", dpi=110)
            for r in (1.06, 1.09, 1.15):
                i = int(np.argmin(np.abs(ratios - r)))
                pn.cross_section_figure(_member(res, i), wing, [0.54],
                                        title=f"case 1, {r} U_F (Figs. 27-29)").savefig(
                    out_dir / f"nonlinear_cross_section_{r}.png", dpi=110)
            pn.nodal_line_figure(ratios, line, wing, title="case 1: flap nodal line (Fig. 30)"
                                 ).savefig(out_dir / "nonlinear_nodal_line_case1.png", dpi=110)
            i110 = int(np.argmin(np.abs(ratios - 1.1)))
            pn.wing_deflection_figure(_member(res, i110), title="case 1, 1.1 U_F (Fig. 31)"
                                      ).savefig(out_dir / "nonlinear_wing_1.1.png", dpi=110)
            lines.append(f"case 1: nodal line at 1.01 U_F: x = {float(line.station[i101]):.4f}"
                         f" m (paper 0.54 m), node {1e3 * float(line.chord_position[i101]):.2f}"
                         " mm aft of the leading edge")
            histories = [aerojax.simulate(wing, r * u_f, MODES, t_end=2.0, n_save=8001)
                         for r in (0.9, 1.1)]
            pn.time_history_figure(histories, labels=["0.9 U_F", "1.1 U_F"],
                                   title="case 1 tip histories (Figs. 12-13)").savefig(
                out_dir / "nonlinear_time_history_case1.png", dpi=110)
            conv = []
            for modes in ((2, 1, 1), (3, 2, 2), (4, 2, 2), (4, 2, 3)):
                uf_m = float(aerojax.flutter(wing, modes).speed)
                conv.append(aerojax.simulate(wing, 1.05 * uf_m, modes, t_end=3.0,
                                             n_save=12001))
            pn.time_history_figure(conv, labels=["2-1-1", "3-2-2", "4-2-2", "4-2-3"],
                                   title="case 1, 1.05 U_F: mode counts (Figs. 9-11)"
                                   ).savefig(out_dir / "nonlinear_mode_convergence.png",
                                             dpi=110)
        else:
            # the paper's Fig. 32 is at 1.1 U_F, where this model runs away for case 2
            r = aerojax.simulate(wing, 1.05 * u_f, MODES, t_end=3.0, n_save=12001)
            pn.phase_portrait_figure(r, title="case 2, 1.05 U_F: tip phase portraits "
                                     "(Fig. 32; the paper's 1.1 U_F runs away here)").savefig(
                out_dir / "nonlinear_phase_portrait_case2.png", dpi=110)
    (out_dir / "nonlinear.json").write_text(_common.dump_json(report) + "\n")
    lines.append(f"-> {out_dir}/nonlinear_*.png, nonlinear.json")
    return lines
