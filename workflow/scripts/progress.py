#!/usr/bin/env python3
"""Progress of a sweep: which runs are done, and for each running one its
simulated time against its end time and the wall time left, from LIGGGHTS'
own timing (the ``cpu`` thermo column; pipeline/progress.py); then the
sweep's finished / total.  Snakemake prints its own job count; this looks
inside the running jobs.

    python workflow/scripts/progress.py [RESULTS] [--config FILE]     (make progress [CONFIG=FILE])

Without ``--config`` the total is the run and sample folders made so far;
with it, every sample and run of that sweep config (merged over
config/config.yaml, as Snakemake merges a --configfile), those not started
counted as pending.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from pipeline import sweep
from pipeline.progress import duration, run_state

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def sweep_folders(config_file: Path) -> list[str]:
    """'samples/<id>' and 'runs/<id>' of every sample and run of a sweep config."""
    from snakemake.utils import validate
    if not config_file.exists():
        raise SystemExit(f"--config {config_file}: no such file")
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    if config_file.resolve() != (ROOT / "config" / "config.yaml").resolve():
        cfg = sweep.deep_merge(cfg, yaml.safe_load(config_file.read_text()) or {})
    validate(cfg, str(SCHEMA))            # fills in the defaults the expansion reads
    samples, runs = sweep.expand(cfg)
    return [f"samples/{s}" for s in sorted(samples)] + [f"runs/{r}" for r in sorted(runs)]


def line(folder: str, s: dict) -> str:
    if s["state"] == "running":
        end = f"{s['t_end_s']:.4f} s" if s["t_end_s"] is not None else "?"
        frac = f" ({100.0 * s['step'] / s['steps']:5.1f} %)" if s["steps"] else ""
        bound = " at most" if s["end"].startswith("at most") else ""
        speed = f"{s['steps_per_s']:.0f} steps/s" if s["steps_per_s"] else "no timing yet"
        return (f"running  {folder}: t = {s['t_s']:.4f} / {end}{frac}, step {s['step']}, "
                f"{s['grains'] or '-'} grains, {speed}, left{bound} {duration(s['eta_s'])}")
    return f"{s['state']:8s} {folder}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", nargs="?", default="results", type=Path)
    ap.add_argument("--config", type=Path, help="the sweep config, for the sweep's total")
    a = ap.parse_args(argv)
    found = [f"{d.parent.name}/{d.name}" for sub in ("samples", "runs")
             for d in sorted((a.results / sub).glob("*/"))]
    folders = sweep_folders(a.config) if a.config else found
    if not folders:
        print(f"{a.results}: no runs yet")
        return 0
    counts: dict[str, int] = {}
    for folder in folders:
        s = run_state(a.results / folder)
        counts[s["state"]] = counts.get(s["state"], 0) + 1
        if s["state"] != "pending":
            print(line(folder, s))
    rest = ", ".join(f"{counts.get(k, 0)} {k}" for k in ("running", "failed", "pending"))
    what = f"of {a.config}" if a.config else f"folders under {a.results}"
    print(f"sweep: {counts.get('done', 0)} / {len(folders)} finished ({what}; {rest})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
