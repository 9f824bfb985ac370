#!/usr/bin/env python3
"""Where the two methods meet (issue 30; config/method_overlap.yaml): the slow
drag and the cannon at the same Fr, each run a small committed record, then
the overlap table and what each method measures.

    python workflow/scripts/method_overlap.py record RUN_DIR OUT.json
    python workflow/scripts/method_overlap.py build OUT_DIR RECORD.json...

``record`` keeps a finished run's Cd, force and, per method, what says whether
the method still holds: the cannon's flow thickness and Froude number measured
at D_c against the injected ones (does the injected flow keep its thickness?);
the slow drag's bed ahead of the moving face over the plateau window (heap,
co-moving zone, disturbed length: postproc.slow_drag_frame) and the force's
trend over the window (postproc.slow_drag.window_trend). ``build`` writes
``overlap.csv`` (one row per method, Fr, alpha_c: seed means and their
standard errors) and ``overlap.md``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from postproc import data_manifest
from pipeline.atlas_runs import git_commit
from postproc.file_writes import write_text_atomic
from postproc.slow_drag import window_trend
from postproc.slow_drag_frame import ahead_of_face_series
from postproc.tables import markdown_table




def cmd_record(a) -> int:
    run = a.run_dir
    s = json.loads((run / "summary.json").read_text())
    p = yaml.safe_load((run / "params.yaml").read_text())
    rec = {"run": run.name, "method": s["scene"], "Fr": float(s["Fr_target"]), "alpha_c": float(s["alpha_c"]),
           "seed": int(s["seed"]), "Cd": s["Cd"], "Cd_rel_sem": s.get("Cd_rel_sem"),
           "Cd_S_min": (s.get("imposed") or {}).get("Cd_S_min"), "Cd_S_max": (s.get("imposed") or {}).get("Cd_S_max"),
           "F_palier_N": s["F_palier_N"], "F_palier_sem_N": s.get("F_palier_sem_N"),
           "U_m_s": s["U_m_s"], "h_m": s["h_m"], "Phi": s["Phi"], "plateau": s.get("plateau"),
           "provenance": {k: (s.get("provenance") or {}).get(k) for k in
                          ("deck_sha256", "liggghts_version", "plugin_version", "ranks", "wall_time_s")},
           "commit": git_commit()}
    if s["scene"] == "cannon":
        m = s.get("measured") or {}
        # does the injected flow keep its thickness? h and Fr at D_c against the injection's
        rec.update(h_measured_m=m.get("h_m"), U_measured_m_s=m.get("U_m_s"), Fr_measured=m.get("Fr"),
                   Cd_measured=m.get("Cd"), h_i_m=float(p["cannon"]["h_i"]), D_c_m=s.get("D_c_m"))
    else:
        window = (float(s["plateau"]["t_start_s"]) * float(p["drag"]["speed"]),
                  float(s["plateau"]["t_end_s"]) * float(p["drag"]["speed"]))
        ahead = ahead_of_face_series(run, window)
        force = pd.read_csv(run / "force.csv")
        trend = window_trend(force, *window)
        rec.update(h_e_m=p["bed"]["h_e_m"], window_m=list(window),
                   heap_m=ahead.get("heap_m"), comoving_length_m=ahead.get("comoving_length_m"),
                   disturbed_length_m=ahead.get("disturbed_length_m"),
                   surface_h_m=ahead.get("surface_h_m"), trend=trend)
    write_text_atomic(a.out, json.dumps(rec, indent=1, default=float))
    return 0


def _mean_sem(x):
    x = np.asarray([v for v in x if v is not None], float)
    if not len(x):
        return float("nan"), float("nan")
    return float(x.mean()), float(x.std(ddof=1) / np.sqrt(len(x))) if len(x) > 1 else float("nan")


def cmd_build(a) -> int:
    recs = [json.loads(Path(f).read_text()) for f in a.records]
    df = pd.DataFrame(recs)
    rows = []
    for (method, fr, alpha), g in df.groupby(["method", "Fr", "alpha_c"]):
        cd, cd_sem = _mean_sem(g["Cd"])
        row = {"method": method, "Fr": fr, "alpha_c": alpha, "n_seeds": len(g), "Cd": cd, "Cd_sem": cd_sem,
               "F_palier_N": float(g["F_palier_N"].mean()), "U_m_s": float(g["U_m_s"].mean()),
               "h_m": float(g["h_m"].mean())}
        if method == "cannon":
            row.update(h_measured_over_h_i=float((g["h_measured_m"] / g["h_i_m"]).mean()),
                       Fr_measured=float(g["Fr_measured"].mean()), Cd_measured=float(g["Cd_measured"].mean()))
        else:
            row.update(Cd_S_max=float(g["Cd_S_max"].mean()), heap_m=float(g["heap_m"].mean()),
                       heap_over_h_e=float((g["heap_m"] / g["h_e_m"]).mean()),
                       comoving_length_m=float(g["comoving_length_m"].mean()),
                       disturbed_length_m=float(g["disturbed_length_m"].mean()),
                       drift_rel=float(np.mean([t["drift_rel"] for t in g["trend"]])),
                       flat_95=int(sum(bool(t["flat"]) for t in g["trend"])))
        rows.append(row)
    out = pd.DataFrame(rows).sort_values(["Fr", "alpha_c", "method"]).reset_index(drop=True)
    # the two methods' ratio at each (Fr, alpha_c)
    piv = out.pivot_table(index=["Fr", "alpha_c"], columns="method", values="Cd")
    a.out_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(a.out_dir / "overlap.csv", out.to_csv(index=False, float_format="%.6g"))
    data_manifest.write(a.out_dir / data_manifest.MANIFEST_NAME, [a.out_dir / "overlap.csv"],
                        made_by="method_overlap.py build (config/method_overlap.yaml)", commit=git_commit())
    ratio = (piv["slow_drag"] / piv["cannon"]).rename("slow_drag_over_cannon").reset_index() \
        if {"slow_drag", "cannon"} <= set(piv.columns) else pd.DataFrame()
    commits = sorted({r["commit"] for r in recs})
    text = ["# Where the methods meet (written by workflow/scripts/method_overlap.py; do not edit)", "",
            f"{len(recs)} runs (config/method_overlap.yaml); commits of the records: {', '.join(commits)}.", "",
            markdown_table(out.round(4)), "", "Slow drag over cannon, Cd at the same Fr and alpha_c:", "",
            markdown_table(ratio.round(3)) if len(ratio) else "(one method only)", ""]
    write_text_atomic(a.out_dir / "overlap.md", "\n".join(text))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("run_dir", type=Path)
    r.add_argument("out", type=Path)
    b = sub.add_parser("build")
    b.add_argument("out_dir", type=Path)
    b.add_argument("records", nargs="+", type=Path)
    a = ap.parse_args(argv)
    return cmd_record(a) if a.cmd == "record" else cmd_build(a)


if __name__ == "__main__":
    sys.exit(main())
