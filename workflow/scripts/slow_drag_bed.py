#!/usr/bin/env python3
"""How much the slow drag's bed matters (issue 30; config/slow_drag_bed.yaml):
the bed-depth study's table and plot, from run records only.

    python workflow/scripts/slow_drag_bed.py OUT_DIR RECORD.json...

Writes ``OUT_DIR/slow_drag_bed.csv`` (one row per bed, Fr, alpha_c: the bed's
grains and depth h_e on the path, h_o / h_e, Cd under both S_o conventions with
the seeds' sd and standard error, the plateau force) and
``OUT_DIR/slow_drag/bed.{png,svg,md}``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from postproc import data_manifest
from postproc.file_writes import write_text_atomic
from pipeline.record_keys import git_commit
from postproc.tables import markdown_table

COLUMNS = ("n_grains_bed", "h_e_m", "h_o_over_h_e", "Fr", "alpha_c", "n_seeds", "Cd", "Cd_sd", "Cd_sem",
           "Cd_S_max", "Cd_S_max_sd", "F_palier_N", "F_palier_sd_N", "U_m_s", "Phi", "commit", "runs")


def bed_table(records: list[dict]) -> pd.DataFrame:
    """One row per (bed, Fr, alpha_c) of slow-drag records (the atlas' format)."""
    rows = []
    df = pd.DataFrame([{"run": r["run"], "n_grains_bed": r["n_grains_bed"], "h_e_m": r["h_m"],
                        "h_o_m": r["obstacle_height_m"], "Fr": r["Fr"], "alpha_c": r["alpha_c"], "seed": r["seed"],
                        "Cd": r["Cd"], "Cd_S_max": r["Cd_S_max"], "F_palier_N": r["F_palier_N"],
                        "U_m_s": r["U_m_s"], "Phi": r["Phi"], "commit": r["commit"]}
                       for r in records if r["method"] == "slow_drag"])
    if df.empty:
        raise ValueError("no slow-drag record")
    for (n, fr, a), g in df.groupby(["n_grains_bed", "Fr", "alpha_c"]):
        if g["seed"].duplicated().any():
            raise ValueError(f"bed of {n} grains, Fr {fr:g}, alpha_c {a:g}: a seed appears twice")
        k = len(g)
        sd = (lambda c: float(g[c].std(ddof=1)) if k > 1 else float("nan"))
        rows.append({"n_grains_bed": int(n), "h_e_m": float(g["h_e_m"].mean()),
                     "h_o_over_h_e": float((g["h_o_m"] / g["h_e_m"]).mean()), "Fr": float(fr), "alpha_c": float(a),
                     "n_seeds": k, "Cd": float(g["Cd"].mean()), "Cd_sd": sd("Cd"), "Cd_sem": sd("Cd") / np.sqrt(k),
                     "Cd_S_max": float(g["Cd_S_max"].mean()), "Cd_S_max_sd": sd("Cd_S_max"),
                     "F_palier_N": float(g["F_palier_N"].mean()), "F_palier_sd_N": sd("F_palier_N"),
                     "U_m_s": float(g["U_m_s"].mean()), "Phi": float(g["Phi"].mean()),
                     "commit": ";".join(sorted(set(g["commit"]))), "runs": ";".join(sorted(g["run"]))})
    return pd.DataFrame(rows, columns=list(COLUMNS)).sort_values(["Fr", "alpha_c", "h_o_over_h_e"]).reset_index(drop=True)


def _plot(t: pd.DataFrame, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for (fr, a), g in t.groupby(["Fr", "alpha_c"]):
        line = ax.errorbar(g["h_o_over_h_e"], g["Cd"], yerr=g["Cd_sd"], marker="o", capsize=3,
                           label=f"Fr {fr:g}, alpha_c {a:g}: S_o = l_o min(h_o, h_e)")
        ax.plot(g["h_o_over_h_e"], g["Cd_S_max"], ls="--", color=line[0].get_color(), alpha=0.6,
                label=f"Fr {fr:g}, alpha_c {a:g}: S_o = l_o max(h_o, h_e)")
    ax.set_xlabel("h_o / h_e (obstacle height over the bed's depth on its path)")
    ax.set_ylabel("Cd (mean over seeds, bars: sd)")
    ax.set_yscale("log")
    ax.set_title("slow drag, r44 in the 45 x 20 cm mould: Cd against the bed's depth")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(out / f"bed.{ext}", dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", type=Path)
    ap.add_argument("records", nargs="+", type=Path)
    a = ap.parse_args(argv)
    t = bed_table([json.loads(p.read_text()) for p in a.records])
    sub = a.out_dir / "slow_drag"
    sub.mkdir(parents=True, exist_ok=True)
    write_text_atomic(a.out_dir / "slow_drag_bed.csv", t.to_csv(index=False, float_format="%.6g"))
    (sub / "bed").mkdir(exist_ok=True)
    data_manifest.write(sub / "bed" / data_manifest.MANIFEST_NAME, [a.out_dir / "slow_drag_bed.csv"],
                        made_by="slow_drag_bed_build (make slow-drag-bed)", commit=git_commit())
    _plot(t, sub)
    text = ["# The slow drag against its bed's depth (written by `make slow-drag-bed`; do not edit)", "",
            f"{int(t['n_seeds'].sum())} runs; commits: {';'.join(sorted(set(';'.join(t['commit']).split(';'))))}.", "",
            markdown_table(t.drop(columns=["runs", "commit"]).round(4)), ""]
    write_text_atomic(sub / "bed.md", "\n".join(text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
