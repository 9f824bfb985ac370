#!/usr/bin/env python3
"""Speed against error of the fidelity knobs (config speed_vs_error).

    validate_speed.py OUT.csv --md OUT.md --plot PNG --config config/validation.yaml --runs-dir DIR

For each knob and value: F_palier, Cd (imposed flow), wall time, steps, and
the relative error against the knob's reference value (the most faithful
one), the noise of that difference (both runs' SEM), then the cheapest value
within each tolerance.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "workflow" / "scripts"))

import pandas as pd  # noqa: E402
import yaml  # noqa: E402

import validate_specs  # noqa: E402
from postproc.compare import cheapest_within, knob_errors  # noqa: E402


def collect(vc: dict, runs_dir: Path) -> list[dict]:
    _, runs = validate_specs.expand(vc)
    rows = []
    for rid, r in sorted(runs.items()):
        if r["group"] != "sve":
            continue
        src = r.get("same_as", rid)
        path = runs_dir / src / "result.json"
        res = json.loads(path.read_text()) if path.exists() else {}
        s = res.get("summary") or {}
        imp = s.get("imposed") or {}
        rows.append({"knob": r["knob"], "key": r["key"], "value": r["value"],
                     "is_reference": r["is_reference"], "run": src, "status": res.get("status", "missing"),
                     "F_palier_N": s.get("F_palier_N"), "F_palier_sem_N": s.get("F_palier_sem_N"),
                     "Cd": imp.get("Cd"), "Fr": imp.get("Fr"),
                     "plateau_s": (s.get("plateau") or {}).get("duration_s"),
                     "wall_time_s": res.get("wall_time_s"), "steps": res.get("steps"),
                     "time_step_s": res.get("time_step_s"),
                     "through_walls": (res.get("leaks") or {}).get("count")})
    return rows


def resolved(r) -> str:
    e, n = r.get("rel_error"), r.get("noise_rel")
    if e is None or n is None or pd.isna(e) or pd.isna(n) or r.get("is_reference"):
        return "–"
    if n == 0:
        return "exact" if abs(e) < 1e-12 else "yes"
    return "yes" if abs(e) > 2 * n else "no"


def plot(df: pd.DataFrame, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 5))
    for k, g in df.groupby("knob"):
        g = g.sort_values("wall_time_s")
        ax.plot(g.wall_time_s, 100 * g.abs_rel_error.clip(lower=1e-4), "o-", label=k)
        for _, r in g.iterrows():
            ax.annotate(f"{r.value:g}", (r.wall_time_s, 100 * max(r.abs_rel_error, 1e-4)), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
    for tol in (2, 5):
        ax.axhline(tol, color="grey", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set(xlabel="wall time (s, 2 ranks)", ylabel="|F_palier error| vs the knob's reference (%)",
           title="speed against error (reduced cannon)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--md", type=Path, required=True)
    ap.add_argument("--plot", type=Path)
    ap.add_argument("--config", type=Path, required=True)
    ap.add_argument("--runs-dir", type=Path, required=True)
    a = ap.parse_args(argv)
    vc = yaml.safe_load(a.config.read_text())
    rows = [r for r in collect(vc, a.runs_dir)]
    ok = [r for r in rows if r["status"] == "ok"]
    have_ref = {r["knob"] for r in ok if r["is_reference"]}
    rows_e = knob_errors([r for r in ok if r["knob"] in have_ref])
    df = pd.DataFrame(rows_e + [r for r in rows if r["status"] != "ok" or r["knob"] not in have_ref])
    a.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(a.out, index=False)
    if a.plot and len(rows_e):
        plot(pd.DataFrame(rows_e), a.plot)
    tols = vc["speed_vs_error"].get("tolerances", [0.02, 0.05])
    base = vc["speed_vs_error"]["base"]
    L = ["## Speed against error", "",
         "Reduced cannon (10 cm channel, V_i 3 m/s, h_i 4 cm, Phi_i 0.5, D_tir 15 cm, r44); each knob "
         "varied alone around the base set; error = F_palier relative to the knob's most faithful value "
         "(marked ref). 'noise' = the two runs' combined standard error of F_palier: an error below it "
         "is not resolved.", "",
         "| knob | value | F_palier (N) | Cd | error | noise | resolved (> 2 noise) | wall time (s) | cost vs ref | steps | grains through walls |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in df.sort_values(["knob", "value"]).iterrows():
        e = r.get("rel_error")
        L.append(f"| {r.knob} | {r.value:g}{' (ref)' if r.is_reference else ''} | "
                 f"{r.F_palier_N if pd.isna(r.F_palier_N) else f'{r.F_palier_N:.3f}'} | "
                 f"{'–' if pd.isna(r.Cd) else f'{r.Cd:.3f}'} | "
                 f"{'–' if e is None or pd.isna(e) else f'{e:+.1%}'} | "
                 f"{'–' if pd.isna(r.get('noise_rel')) else f'{r.noise_rel:.1%}'} | "
                 f"{resolved(r)} | "
                 f"{'–' if pd.isna(r.wall_time_s) else f'{r.wall_time_s:.1f}'} | "
                 f"{'–' if pd.isna(r.get('cost_rel')) else f'{r.cost_rel:.2f}'} | {r.steps} | "
                 f"{'–' if pd.isna(r.get('through_walls')) else int(r.through_walls)} |")
    L += ["", "Cheapest value of each knob within the tolerance (the others at the base), among the "
          "runs where no grain went through a wall:", "",
          "| knob | base value | " + " | ".join(f"within {t:.0%}" for t in tols) + " |",
          "|---|---|" + "---|" * len(tols)]
    clean = [r for r in rows_e if not r.get("through_walls")]
    best = {t: cheapest_within(clean, t) for t in tols}
    for k in sorted({r["knob"] for r in rows_e}):
        key = vc["speed_vs_error"]["knobs"][k]["key"]
        cur = base
        for part in key.split("."):
            cur = cur.get(part, {}) if isinstance(cur, dict) else {}
        bval = cur if not isinstance(cur, dict) else "(scene default)"
        cells = []
        for t in tols:
            b = best[t].get(k)
            cells.append("–" if b is None else f"{b['value']:g} ({b['wall_time_s']:.0f} s, {b['rel_error']:+.1%})")
        L.append(f"| {k} | {bval} | " + " | ".join(cells) + " |")
    L += ["", "Wall times are single runs on a shared 2-core machine (repeat runs of the same set "
          "differ by about 15 %); F_palier's standard error on this short (0.1 s) plateau is 3-5 % per "
          "run, so errors below about 2 x noise are not resolved and 'within 2 %' is a statement about "
          "the measured means only. D_tir is part of the scene's definition (the flow accelerates "
          "under gravity over D_tir before the obstacle), so its error is a change of the "
          "experiment rather than a numerical error."]
    bad = [r for r in rows if r["status"] != "ok"]
    if bad:
        L += ["", "Runs missing or failed: " + ", ".join(f"{r['run']} ({r['status']})" for r in bad)]
    if a.plot:
        L += ["", "![speed vs error](plots/speed_vs_error.png)"]
    a.md.write_text("\n".join(L) + "\n")
    print("\n".join(L))
    return 0


if __name__ == "__main__":
    from postproc.errors import install_warning_format
    install_warning_format()        # run logs name no path of this machine
    raise SystemExit(main())
