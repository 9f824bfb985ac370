#!/usr/bin/env python3
"""The slow drag's plateau on long beds (issue 30; config/slow_drag_plateau.yaml):
each run's force against the obstacle's travel as a small committed record,
then the windows' means and trend tests, and the force-against-travel plot.

    python workflow/scripts/slow_drag_plateau.py record RUN_DIR OUT.json
    python workflow/scripts/slow_drag_plateau.py build OUT_DIR RECORD.json... \\
        --window 0.20 0.30 [--window ...] [--chosen 0.20 0.30]

``record`` keeps what the study reads of a finished run folder (its force per
cm of travel, the bed on the path, speed, provenance); ``build`` needs only
the records: ``plateau_profiles.csv`` (force per 2 cm of travel),
``plateau_windows.csv`` (each window's mean, block error, slope with its 95 %
interval and drift), ``plateau.png``/``.svg`` and ``plateau.md``.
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
from postproc.slow_drag import force_by_travel, wall_rise_start_m, window_force, window_trend
from postproc.slow_drag_frame import ahead_of_face_series
from postproc.snapshots import grains_lost
from postproc.tables import markdown_table

#: the resolution a record keeps the force at (m of travel)
RECORD_BIN_M = 0.01






def cmd_record(a) -> int:
    run = a.run_dir
    p = yaml.safe_load((run / "params.yaml").read_text())
    prov = json.loads((run / "provenance.json").read_text())
    force = pd.read_csv(run / "force.csv")
    prof = force_by_travel(force, RECORD_BIN_M)
    o, dr = p["obstacle"], p["drag"]
    boundary = next((ln.split(None, 1)[1].strip() for ln in (run / "in.deck").read_text().splitlines()
                     if ln.startswith("boundary")), None)
    rec = {"run": run.name, "Fr": dr.get("Fr"), "alpha_c": float(p["materials"]["pairs"]["grain-grain"].get("alpha_c", 0.0)),
           "seed": p.get("seed"), "speed_m_s": float(dr["speed"]), "bed": p.get("bed"),
           "n_grains_bed": p["derived"]["n_grains_bed"], "mould": p["mould"],
           # the box: "f f f" lost the grains thrown above it, "f m f" keeps them (86cdeaf)
           "boundary": boundary, "n_grains_lost": grains_lost(run),
           "x_face_start_m": float(o["x_face"]), "travel_m": float(dr["travel"]),
           "obstacle": {k: o[k] for k in ("width", "height", "depth")},
           "time_step_s": float(p["time_step"]), "bin_m": RECORD_BIN_M,
           "travel_lo_m": prof["travel_lo_m"].round(6).tolist(), "F_N": prof["F_N"].tolist(),
           "n": prof["n"].tolist(), "x_face_m_first": float(force["x_face_m"].iloc[0]),
           # the bed ahead of the moving face, per particle snapshot (postproc.slow_drag_frame)
           "ahead": [{k: (round(v, 7) if isinstance(v, float) else [round(x, 6) for x in v] if isinstance(v, list) else v)
                      for k, v in fr.items()} for fr in ahead_of_face_series(run)["frames"]],
           "provenance": {k: prov.get(k) for k in ("deck_sha256", "liggghts_version", "plugin_version", "ranks",
                                                   "wall_time_s", "steps", "particle_steps_per_s")},
           "commit": git_commit()}
    write_text_atomic(a.out, json.dumps(rec, indent=1))
    return 0


def _force_frame(rec: dict) -> pd.DataFrame:
    """A force series (one row per record bin, at its centre) that the travel functions read."""
    s = np.asarray(rec["travel_lo_m"]) + 0.5 * rec["bin_m"]
    return pd.DataFrame({"fx_N": rec["F_N"], "x_face_m": rec["x_face_m_first"] - s}).pipe(
        lambda d: pd.concat([pd.DataFrame({"fx_N": [rec["F_N"][0]], "x_face_m": [rec["x_face_m_first"]]}), d],
                            ignore_index=True))


def cmd_build(a) -> int:
    recs = [json.loads(Path(f).read_text()) for f in a.records]
    recs.sort(key=lambda r: (r["Fr"], r["alpha_c"]))
    out = a.out_dir
    out.mkdir(parents=True, exist_ok=True)
    windows = [tuple(map(float, w)) for w in a.window]
    profiles, rows = [], []
    for r in recs:
        f = _force_frame(r)
        prof = force_by_travel(f, 0.02)
        for row in prof.itertuples():
            profiles.append({"run": r["run"], "Fr": r["Fr"], "alpha_c": r["alpha_c"], "travel_lo_m": row.travel_lo_m,
                             "travel_hi_m": row.travel_hi_m, "F_N": row.F_N})
        gap = wall_rise_start_m(f, a.chosen[0])
        for start, end in windows:
            w = window_force(f, start, end)
            t = window_trend(f, start, end)
            ahead = [x for x in r["ahead"] if start <= x["travel_m"] <= end]
            mean = (lambda k: float(np.mean([x[k] for x in ahead])) if ahead else float("nan"))
            rows.append({"run": r["run"], "Fr": r["Fr"], "alpha_c": r["alpha_c"], "h_e_m": r["bed"]["h_e_m"],
                         "boundary": r.get("boundary"), "n_grains_lost": r.get("n_grains_lost"),
                         "window_m": f"{start:g}-{end:g}", "F_N": w["F_N"], "F_sem_N": w["F_sem_N"],
                         "heap_m": mean("heap_m"), "comoving_length_m": mean("comoving_length_m"),
                         "disturbed_length_m": mean("disturbed_length_m"), "n_snapshots": len(ahead),
                         "slope_N_per_m": t["slope_N_per_m"], "slope_lo_N_per_m": t["slope_lo_N_per_m"],
                         "slope_hi_N_per_m": t["slope_hi_N_per_m"], "flat_95": t["flat"],
                         "drift_rel": t["drift_rel"], "wall_rise_gap_m": gap})
    prof_df, win_df = pd.DataFrame(profiles), pd.DataFrame(rows)
    write_text_atomic(out / "plateau_profiles.csv", prof_df.to_csv(index=False, float_format="%.6g"))
    write_text_atomic(out / "plateau_windows.csv", win_df.to_csv(index=False, float_format="%.6g"))
    (out / "plateau").mkdir(exist_ok=True)
    data_manifest.write(out / "plateau" / data_manifest.MANIFEST_NAME,
                        [out / "plateau_windows.csv", out / "plateau_profiles.csv"],
                        made_by="make slow-drag-plateau", commit=git_commit())
    _plot(recs, prof_df, a.chosen, out)
    commits = sorted({r["commit"] for r in recs})
    text = ["# The slow drag's plateau on a 90 cm bed (written by `make slow-drag-plateau`; do not edit)", "",
            f"Runs: {len(recs)} ({', '.join(r['run'] for r in recs)}); commits of the records: {', '.join(commits)}.",
            f"Bed: the reference's depth ({np.mean([r['bed']['h_e_m'] for r in recs]) * 100:.2f} cm on the path, "
            f"{recs[0]['n_grains_bed']} grains in {recs[0]['mould']['length']:g} x {recs[0]['mould']['width']:g} m).",
            "", "Force per window of travel: mean with its block error, the slope of the block means with its 95 % "
            "interval (`flat_95`: the interval holds zero) and the drift the slope makes across the window, "
            "relative to the mean; the bed ahead of the moving face over the window's snapshots "
            "(postproc.slow_drag_frame): `heap_m`, the highest surface within 15 cm ahead over h_e; "
            "`comoving_length_m`, how far ahead the grains moving with the obstacle (v_x <= -U/2) reach; "
            "`wall_rise_gap_m`, the face's distance to the far wall where the force starts its steep rise; "
            "`n_grains_lost`, grains that left the box (a run with the box fixed in y, before 86cdeaf, lost "
            "those thrown above it).", "",
            markdown_table(win_df.assign(F=lambda d: [f"{m:.2f} ± {s:.2f}" for m, s in zip(d.F_N, d.F_sem_N)],
                                         slope=lambda d: [f"{m:.1f} [{lo:.1f}, {hi:.1f}]" for m, lo, hi in
                                                          zip(d.slope_N_per_m, d.slope_lo_N_per_m, d.slope_hi_N_per_m)],
                                         drift=lambda d: [f"{100 * x:+.1f} %" for x in d.drift_rel])
                           [["Fr", "alpha_c", "window_m", "F", "slope", "flat_95", "drift", "heap_m",
                             "comoving_length_m", "wall_rise_gap_m", "n_grains_lost"]]
                           .rename(columns={"F": "F (N)", "slope": "slope (N/m) [95 %]", "drift": "drift"})),
            ""]
    write_text_atomic(out / "plateau.md", "\n".join(text))
    return 0


def _plot(recs, prof, chosen, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    frs = sorted({r["Fr"] for r in recs})
    fig, axes = plt.subplots(1, len(frs), figsize=(5.5 * len(frs), 4), squeeze=False)
    for ax, fr in zip(axes[0], frs):
        for r in [r for r in recs if r["Fr"] == fr]:
            p = prof[prof["run"] == r["run"]]
            x = 0.5 * (p["travel_lo_m"] + p["travel_hi_m"]) * 100
            ax.plot(x, p["F_N"], marker=".", label=f"alpha_c {r['alpha_c']:g}")
        ax.axvspan(chosen[0] * 100, chosen[1] * 100, color="0.85", zorder=0,
                   label=f"atlas window ({chosen[0] * 100:g}-{chosen[1] * 100:g} cm, 45 cm mould)")
        ax.set_xlabel("obstacle travel (cm)")
        ax.set_ylabel("F_x on the obstacle (N), mean per 2 cm")
        ax.set_title(f"slow drag, Fr {fr:g}, 90 cm bed, h_e {np.mean([r['bed']['h_e_m'] for r in recs]) * 100:.1f} cm")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(out / f"plateau.{ext}", dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("run_dir", type=Path)
    r.add_argument("out", type=Path)
    b = sub.add_parser("build")
    b.add_argument("out_dir", type=Path)
    b.add_argument("records", nargs="+", type=Path)
    b.add_argument("--window", nargs=2, action="append", required=True, metavar=("START_M", "END_M"))
    b.add_argument("--chosen", nargs=2, type=float, required=True, metavar=("START_M", "END_M"),
                   help="the atlas' window (shaded; the wall rise is sought after its start)")
    a = ap.parse_args(argv)
    return cmd_record(a) if a.cmd == "record" else cmd_build(a)


if __name__ == "__main__":
    sys.exit(main())
