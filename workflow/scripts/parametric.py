#!/usr/bin/env python3
"""The obstacle studies' products from their committed run records
(workflow/rules/parametric.smk), over postproc.obstacle_study.

    parametric.py build OUT_DIR RECORD.json ... --config FILE --experiments CSV

Writes OUT_DIR/cd_obstacles.csv, and under OUT_DIR/obstacles/: cd_<study>.png
(and .svg), domain_vs_width.png, screens_vs_experiments.csv,
width_scaling.csv, summary.md. A study whose obstacles have no record yet is
left out of the plots and said so in the summary (a batch computed so far).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from decks.params import default_params
from pipeline import atlas_runs as R
from postproc import data_manifest
from postproc import obstacle_plots as P
from postproc import obstacle_study as S
from pipeline.sweep import study_members
from postproc.file_writes import replacing
from postproc.tables import markdown_table


def _grain_radius_m() -> float:
    return float(default_params("cannon")["grain"]["mean_radius"])


def cmd_build(a) -> int:
    conf = yaml.safe_load(Path(a.config).read_text())
    par = conf["parametric"]
    studies = par["studies"]
    members = study_members(studies)
    R_m = _grain_radius_m()
    runs = S.runs_frame(R.load_records(a.records), float(par.get("flow_thickness_m", 0.04)), R_m)
    table = S.obstacle_table(runs, members)
    out = Path(a.out_dir)
    sub = out / "obstacles"
    sub.mkdir(parents=True, exist_ok=True)
    with replacing(out / "cd_obstacles.csv") as tmp:
        table.to_csv(tmp, index=False)
    ratios = S.ratio_table(table)
    with replacing(sub / "ratio_vs_Fr.csv") as tmp:
        ratios.to_csv(tmp, index=False)
    data_manifest.write(sub / data_manifest.MANIFEST_NAME, [out / "cd_obstacles.csv", sub / "ratio_vs_Fr.csv"],
                        made_by="parametric_build (make parametric)", commit=R.git_commit())
    # the studies' sections and plots: at their own Fr (the cannon reference set); the other Fr
    # (parametric.across_Fr) in the ratio section below
    study_fr = float(conf["sweep"]["Fr_by_method"]["cannon"][0])
    all_fr = table
    table = table[np.isclose(table["Fr"].astype(float), study_fr, rtol=1e-9, atol=0)]
    runs_all, runs = runs, runs[np.isclose(runs["Fr"].astype(float), study_fr, rtol=1e-9, atol=0)]
    lines = ["# The obstacle's parametric studies (cd_obstacles.csv)", "",
             f"Built from {len(runs)} run records by `snakemake parametric` (config {a.config}); "
             f"cannon reference set, Fr {', '.join(f'{v:g}' for v in sorted(runs['Fr'].unique()))}, "
             f"grain radius R_m {R_m * 1e3:.3f} mm. Cd of the imposed flow, S_o = l_o min(h_o, h_e), "
             "Cd_wc with l_o + 2 R_m; +- is the sd of the seeds.", ""]
    for st in studies:
        names = [o["name"] for o in st["obstacles"]]
        have = table[table["obstacle"].isin(names)]
        missing = sorted(set(names) - set(have["obstacle"]))
        lines += [f"## {st['name']}: {st.get('note', st['parameter'])}", ""]
        if missing:
            lines += [f"Not yet computed: {', '.join(missing)}.", ""]
        if len(have):
            P.plot_study(table, st, sub / f"cd_{st['name']}.png", sub / f"cd_{st['name']}.svg")
            cols = ["obstacle", "alpha_c", "n_seeds", "shape", "width_m", "height_m", "apex_deg", "curvature",
                    "friction_deg", "h_o_over_h_e", "Cd", "Cd_sd", "Cd_wc", "F_palier_N", "F_face_normal_N",
                    "F_face_rest_N", "l_zm_m", "D_c_influence_m"]
            order = {n: i for i, n in enumerate(names)}
            show = have.assign(_o=have["obstacle"].map(order)).sort_values(["alpha_c", "_o"])
            lines += [markdown_table(show, cols), "", f"![{st['name']}](cd_{st['name']}.png)", ""]
    if a.experiments:
        exp = pd.read_csv(a.experiments)
        cmp = S.screens_vs_experiments(table, exp)
        cmp.to_csv(sub / "screens_vs_experiments.csv", index=False)
        if len(cmp):
            lines += ["## The screens against the experiments (bead type B, Fr_wall about 5)", "",
                      "Cd relative to r44's, here (cannon, Fr 4.8) and in the lab (experiments_force.csv); "
                      "the lab beads are dry: alpha_c 0 is the comparison.", "",
                      markdown_table(cmp, ["screen", "alpha_c", "Cd", "Cd_sd", "Cd_over_r44", "lab_Cd_over_r44",
                                           "ratio_diff", "Cd_lab_phi040", "Cd_lab_phi059"]), ""]
    width = next((st for st in studies if st["parameter"] == "obstacle_width_m"), None)
    if width is not None:
        h0 = 0.04
        names = [o["name"] for o in width["obstacles"]]
        same_h = sorted(set(runs[(runs["obstacle"].isin(names)) & (abs(runs["height_m"] - h0) < 1e-9)]["obstacle"]))
        ws = S.width_scaling(runs, same_h)
        ws.to_csv(sub / "width_scaling.csv", index=False)
        if len(same_h):
            P.plot_domain_vs_width(runs, same_h, sub / "domain_vs_width.png")
            lines += [f"## The mobilized domain against the width (h_o {h0 * 100:g} cm: {', '.join(same_h)})", "",
                      "Exponent p of y = c l_o^p (least squares on the per-seed points, 95 % interval).", "",
                      markdown_table(ws, ["alpha_c", "quantity", "p", "p_lo", "p_hi", "r2", "n"]), "",
                      "![domain](domain_vs_width.png)", ""]
    other = sorted(set(all_fr["Fr"].astype(float)) - {study_fr})
    if other:
        from postproc.atlas.obstacles import ratio_fr_check
        wide = ratios.pivot_table(index=["obstacle", "alpha_c"], columns="Fr", values="ratio").reset_index()
        wide.columns = [c if isinstance(c, str) else f"ratio_Fr{c:g}" for c in wide.columns]
        loo = ratio_fr_check(all_fr)
        lines += [f"## The shape ratios across Fr (Fr {', '.join(f'{v:g}' for v in sorted([study_fr, *other]))})", "",
                  "Cd / Cd(r44) at each Fr both were computed at (ratio_vs_Fr.csv); `cd --obstacle` interpolates "
                  "ln ratio in ln Fr between them and refuses outside.", "",
                  markdown_table(wide, list(wide.columns)), ""]
        if len(loo):
            sd = float(np.sqrt(np.mean(loo["ln_err"] ** 2)))
            lines += [f"Each inner Fr left out and predicted from its neighbours: rms ln error {sd:.3g}, "
                      f"max |error| {float(np.abs(np.expm1(loo['ln_err'])).max()):.3g} over {len(loo)} ratios "
                      "(the look-up's interpolation term).", ""]
    cost = runs_all["wall_time_s"].sum()
    lines += ["## Cost", "", f"{len(runs_all)} runs, {cost:.0f} s of run wall time in all "
              f"({cost / 3600:.2f} h; mean {runs_all['wall_time_s'].mean():.0f} s a run; deposits not included).", ""]
    with replacing(sub / "summary.md") as tmp:
        Path(tmp).write_text("\n".join(lines))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sp = ap.add_subparsers(dest="cmd", required=True)
    b = sp.add_parser("build")
    b.add_argument("out_dir", type=Path)
    b.add_argument("records", nargs="+", type=Path)
    b.add_argument("--config", required=True)
    b.add_argument("--experiments", type=Path)
    b.set_defaults(fn=cmd_build)
    a = ap.parse_args(argv)
    return a.fn(a)


if __name__ == "__main__":
    raise SystemExit(main())
