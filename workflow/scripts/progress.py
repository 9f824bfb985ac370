#!/usr/bin/env python3
"""Progress of a sweep: which runs are done, and how far the running ones are
(simulated time and step from their live LIGGGHTS log against the steps the
deck will run).  Snakemake prints its own job count; this looks inside.

    python workflow/scripts/progress.py [RESULTS]      (make progress)
"""
from __future__ import annotations

import argparse
import re
from pathlib import Path

import yaml

_row = re.compile(r"^\s*(\d+)\s+(\d+)\s", re.M)


def run_state(run_dir: Path) -> dict:
    """state (done / running / failed / pending), step, steps, simulated time (s)."""
    out = {"run": run_dir.name, "state": "pending", "step": 0, "steps": None, "t_s": 0.0, "grains": None}
    params = run_dir / "params.yaml"
    if params.exists():
        p = yaml.safe_load(params.read_text()) or {}
        out["steps"] = (p.get("derived") or {}).get("n_steps")
        dt = float(p.get("time_step") or 0.0)
    else:
        dt = 0.0
    log = run_dir / "log.liggghts"
    if log.exists():
        text = log.read_text(errors="replace")
        rows = _row.findall(text)
        if rows:
            out["step"], out["grains"] = int(rows[-1][0]), int(rows[-1][1])
            out["t_s"] = out["step"] * dt
        out["state"] = "running"
        if "ERROR" in text:
            out["state"] = "failed"
    if (run_dir / "provenance.json").exists() or (run_dir / "result.json").exists():   # sweep / validation run
        out["state"] = "done"
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", nargs="?", default="results", type=Path)
    a = ap.parse_args(argv)
    runs = sorted((a.results / "runs").glob("*/")) + sorted((a.results / "samples").glob("*/"))
    if not runs:
        print(f"{a.results}: no runs yet")
        return 0
    counts = {}
    for r in runs:
        s = run_state(r)
        counts[s["state"]] = counts.get(s["state"], 0) + 1
        frac = f"{100.0 * s['step'] / s['steps']:5.1f} %" if s["steps"] else "    -  "
        print(f"{s['state']:8s} {frac} t = {s['t_s']:7.4f} s  step {s['step']:>8d}  "
              f"grains {s['grains'] or '-':>7}  {r.parent.name}/{s['run']}")
    print(", ".join(f"{n} {k}" for k, n in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
