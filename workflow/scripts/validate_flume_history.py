#!/usr/bin/env python3
"""The full flume's flow at the experiments' stations through the whole run.

    validate_flume_history.py RESULT.json --reference experiments_flow.csv \
        --csv OUT.csv --md OUT.md --plot OUT.png [--bead B]

RESULT.json is a full-flume result (its folder holds the dumps). For every
particle snapshot and every station D_o of experiments_flow.csv, the fields of
``postproc.history``. The Markdown table gives, per station, the thickness and
the solid flux over the force plateau and over each station's transit window
(the plateau moved earlier by the lag recorded in the result's
``summary.station_window``), with their spread and drift, beside the lab.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from csvout import write_rows  # noqa: E402
from postproc.compare import rel_diff  # noqa: E402
from postproc.history import HISTORY_FIELDS, flow_history, window_stats  # noqa: E402


def station_lags_s(summary: dict, stations_m) -> list[float]:
    """The result's station lags (s), interpolated on its D_o grid (zeros for
    a result reduced with ``station_window: force``)."""
    sw = summary.get("station_window")
    if not sw:
        raise SystemExit("the result has no summary.station_window (reduced before it existed); "
                         "re-reduce it (validate_run.py ... --reduce-only)")
    return [float(np.interp(d, sw["D_o_m"], sw["lag_s"])) for d in stations_m]


def history_rows(hist: dict) -> list[dict]:
    """Long-format rows (one per snapshot and station) of a flow_history dict."""
    rows = []
    for i, t in enumerate(hist["t_s"]):
        for k, d in enumerate(hist["D_o_m"]):
            rows.append({"t_s": t, "D_o_m": d,
                         **{f: hist[f][i][k] for f in HISTORY_FIELDS}})
    return rows


def lab_thickness_cm(lab: pd.DataFrame, D_o_m: float) -> float:
    """The lab's h_palier (cm) at the station D_o (m) of experiments_flow.csv."""
    return float(lab.loc[np.isclose(lab["D_o_cm"], 100 * D_o_m), "h_palier_cm"].iloc[0])


def summary_table(hist: dict, plateau: dict, lags: list[float], lab: pd.DataFrame) -> list[str]:
    t0, t1 = plateau["t_start_s"], plateau["t_end_s"]
    wf = window_stats(hist, t0, t1)
    wt = window_stats(hist, t0, t1, lags)
    lines = [
        f"Force plateau {t0:.3f}-{t1:.3f} s. *force*: every station averages that window; "
        "*transit*: each station averages it moved earlier by the lag (the default, "
        "`postproc.station_window`). sd: standard deviation over the window's snapshots; "
        "drift: least-squares slope through them.",
        "",
        "| D_o (cm) | lag (s) | h lab (cm) | h force (cm) | sd | diff | h transit (cm) | sd | "
        "drift (cm/s) | diff | h wall transit (cm) | Phi h transit (cm) | q force (cm2/s) | sd | "
        "q transit (cm2/s) | sd | drift (cm2/s per s) |",
        "|" + "---|" * 17,
    ]
    for k, d in enumerate(hist["D_o_m"]):
        h_lab = lab_thickness_cm(lab, d)
        hf, ht = wf["h_centre_m"], wt["h_centre_m"]
        qf, qt = wf["q_m2_s"], wt["q_m2_s"]
        lines.append(
            f"| {100 * d:g} | {lags[k]:.3f} | {h_lab:.2f} | {100 * hf['mean'][k]:.2f} | "
            f"{100 * hf['sd'][k]:.2f} | {rel_diff(100 * hf['mean'][k], h_lab):+.1%} | "
            f"{100 * ht['mean'][k]:.2f} | {100 * ht['sd'][k]:.2f} | "
            f"{100 * ht['slope_per_s'][k]:+.2f} | {rel_diff(100 * ht['mean'][k], h_lab):+.1%} | "
            f"{100 * wt['h_wall_m']['mean'][k]:.2f} | {100 * wt['h_solid_m']['mean'][k]:.2f} | "
            f"{1e4 * qf['mean'][k]:.0f} | {1e4 * qf['sd'][k]:.0f} | {1e4 * qt['mean'][k]:.0f} | "
            f"{1e4 * qt['sd'][k]:.0f} | {1e4 * qt['slope_per_s'][k]:+.0f} |")
    lines += ["", "h: the study's thickness (highest grain touching another, centre volume); "
              "h wall: the same in the wall volume (what a side-wall camera sees; a diagnostic, "
              "not the study's measure); Phi h: solid volume per unit footprint; q: solid "
              "volume flux per unit width in the centre volume."]
    return lines


def plot_history(hist: dict, plateau: dict, lags: list[float], lab: pd.DataFrame, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = np.asarray(hist["t_s"])
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for k, d in enumerate(hist["D_o_m"]):
        col = f"C{k}"
        h = np.array([np.nan if r[k] is None else r[k] for r in hist["h_centre_m"]])
        q = np.array([np.nan if r[k] is None else r[k] for r in hist["q_m2_s"]])
        axes[0].plot(t, 100 * h, "o-", ms=3, color=col, label=f"D_o = {100 * d:g} cm")
        h_lab = lab_thickness_cm(lab, d)
        lo, hi = plateau["t_start_s"] - lags[k], plateau["t_end_s"] - lags[k]
        axes[0].hlines(h_lab, lo, hi, colors=col, linestyles="--")
        axes[1].plot(t, 1e4 * q, "o-", ms=3, color=col)
        axes[1].axvspan(lo, hi, color=col, alpha=0.06)
    for ax in axes:
        ax.axvspan(plateau["t_start_s"], plateau["t_end_s"], color="k", alpha=0.08)
    axes[0].set_ylabel("h centre (cm); dashed: lab")
    axes[1].set_ylabel("solid flux q (cm2/s)")
    axes[1].set_xlabel("t (s); grey: force plateau, tints: transit windows")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("result", type=Path)
    ap.add_argument("--reference", type=Path, required=True, help="experiments_flow.csv")
    ap.add_argument("--bead", default="B", help="bead type of experiments_flow.csv [B: 5 mm]")
    ap.add_argument("--csv", type=Path, required=True)
    ap.add_argument("--md", type=Path, required=True)
    ap.add_argument("--plot", type=Path, required=True)
    a = ap.parse_args(argv)
    res = json.loads(a.result.read_text())
    summ = res.get("summary") or {}
    if not summ.get("plateau"):
        raise SystemExit(f"{a.result}: no force plateau in the result")
    lab = pd.read_csv(a.reference)
    lab = lab[lab["bead_type"] == a.bead]
    if lab.empty:
        raise SystemExit(f"--bead {a.bead!r}: not in {a.reference.name} "
                         f"(has {sorted(set(pd.read_csv(a.reference)['bead_type']))})")
    stations = sorted(lab["D_o_cm"].astype(float) / 100)
    hist = flow_history(a.result.parent, D_o_m=stations)
    lags = station_lags_s(summ, stations)
    write_rows(a.csv, history_rows(hist))
    params = yaml.safe_load((a.result.parent / "params.yaml").read_text()) or {}
    md = ["## Full flume: the flow at the experiments' stations through the run", "",
          f"Run `{res.get('run', a.result.parent.name)}` ({res.get('ranks', '?')} ranks), "
          f"deck sha256 `{params.get('deck_sha256', '?')}`; {len(hist['t_s'])} snapshots; "
          f"series in `{a.csv.name}`, plot `{a.plot.name}`.", ""]
    if summ["station_window"].get("choice") != "transit":
        md += [f"This result was reduced with `station_window: "
               f"{summ['station_window'].get('choice')}`: no lag, the two windows coincide.", ""]
    md += summary_table(hist, summ["plateau"], lags, lab)
    a.md.parent.mkdir(parents=True, exist_ok=True)
    a.md.write_text("\n".join(md) + "\n")
    print(f"written {a.md}")
    plot_history(hist, summ["plateau"], lags, lab, a.plot)
    print(f"written {a.plot}")
    return 0


if __name__ == "__main__":
    from postproc.errors import install_warning_format
    install_warning_format()
    raise SystemExit(main())
