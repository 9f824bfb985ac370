#!/usr/bin/env python3
"""A short Markdown report of a sweep: the Cd(Fr) plot with its fits, the
table, and each run's force history (with provenance).

    make_report.py OUT.md --table cd_table.csv --fits cd_fits.csv --cd-plot cd_fr.png --force-plots ...
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path

import pandas as pd

from postproc.tables import markdown_table


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--table", type=Path, required=True)
    ap.add_argument("--fits", type=Path, required=True)
    ap.add_argument("--cd-plot", type=Path, required=True)
    ap.add_argument("--force-plots", type=Path, nargs="*", default=[])
    ap.add_argument("--side-views", type=Path, nargs="*", default=[])
    a = ap.parse_args(argv)
    rel = lambda p: os.path.relpath(p, a.out.parent)
    t = pd.read_csv(a.table)
    f = pd.read_csv(a.fits)
    ref = ", ".join(sorted(set(t["reference_area"].dropna().astype(str)))) or "n/a"
    basis = ", ".join(sorted(set(t["flow_values"].dropna().astype(str)))) if "flow_values" in t else "measured"
    basis_text = {"imposed": "the imposed flow (cannon: injected V_i, h_i, Phi_i; slow drag: obstacle "
                             "speed, bed thickness and solid fraction)",
                  "measured": "the flow measured at the influence length D_c upstream of the obstacle"}
    parts = [
        "# Drag coefficient Cd(Fr, alpha_c)",
        "",
        f"{len(t)} runs; Cd = F_palier / (0.5 rho Phi U^2 S_o), reference area: {ref}; "
        f"Fr = U / sqrt(g h); U, h and Phi of {basis_text.get(basis, basis)} "
        "(the values measured at D_c are in the columns *_measured of cd_table.csv).",
        "",
        f"![Cd vs Fr]({rel(a.cd_plot)})",
        "",
        "## Power-law fits Cd = a Fr^-b",
        "",
        markdown_table(f, ["obstacle", "alpha_c", "Fr_lo", "Fr_hi", "n", "a", "a_lo", "a_hi", "b", "b_lo", "b_hi", "r2"]),
        "",
        "## Runs",
        "",
        markdown_table(t, ["run", "scene", "alpha_c", "Fr_target", "Fr", "Cd", "Cd_sem", "F_palier_N",
                     "F_palier_sem_N", "U_m_s", "h_m", "Phi", "D_c_m", "wall_time_s",
                     "particle_steps_per_s", "ranks"]),
        "",
        f"LIGGGHTS: {', '.join(sorted(set(t['liggghts_version'].dropna().astype(str))))}",
        "",
        "## Runs: force history (raw, smoothed, plateau) and side view at the plateau",
        "",
        "Side views: grains of the obstacle's z range seen from the side wall, coloured by",
        "speed; the dead zone is the slow wedge upstream of the obstacle face.",
        "",
    ]
    sides = {p.stem.removeprefix("side_"): p for p in a.side_views}
    for p in a.force_plots:
        name = p.stem.removeprefix("force_")
        parts += [f"### {name}", "", f"![force]({rel(p)})", ""]
        if name in sides:
            parts += [f"![side view]({rel(sides[name])})", ""]
    a.out.write_text("\n".join(parts))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
