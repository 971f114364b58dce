"""The nonlinear step of ``aerojax paper``: the paper's Figs. 9–32 (§3.3)."""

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


def nonlinear_step(out_dir: Path) -> list[str]:
    """Figs. 9-32 (LCO, cases 1 and 2, modes 4-2-2): nonlinear_*.png, nonlinear.json."""
    import numpy as np

    import aerojax
    from aerojax.cli.bifurcation import summary_lines, sweep
    from aerojax.cli.lco import result_row
    from aerojax.nonlinear.lco import nodal_line
    from aerojax.plots import nonlinear as pn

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
        report[f"case {case}"] = {"flutter_speed": u_f, "rows": rows}
        figs = "14-16" if case == 1 else "17-19"
        pn.bifurcation_figure(ratios, res, title=f"case {case}: LCO amplitude (Figs. {figs})"
                              ).savefig(out_dir / f"nonlinear_bifurcation_case{case}.png",
                                        dpi=110)
        pn.spanwise_figure(ratios, res, title=f"case {case}: spanwise LCO amplitude and "
                           "static lag offset (Figs. 20-23)").savefig(
            out_dir / f"nonlinear_spanwise_case{case}.png", dpi=110)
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
