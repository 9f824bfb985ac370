#!/usr/bin/env python3
"""How long a dry run takes (`make bench-dry-run`): `snakemake -n` of the default
config (config/config.yaml) and of a sweep of 1 000 runs (250 Fr x 4 alpha_c,
written to a temporary config), each the best of --repeat tries, beside the
baseline of the same machine in the same run: Snakemake starting and parsing
nothing (`snakemake --version`). Goals (issue 28): the default in at most 3 s,
1 000 runs in at most 15 s on 2 cores. A benchmark, never a pass/fail test.

    python workflow/scripts/bench_dry_run.py [--repeat 3] [--out results/bench_dry_run.md]
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from pipeline.record_keys import git_commit

ROOT = Path(__file__).resolve().parents[2]


def best_of(cmd: list[str], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        dt = time.perf_counter() - t0
        if p.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed:\n{(p.stdout + p.stderr)[-2000:]}")
        best = min(best, dt)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "bench_dry_run.md")
    a = ap.parse_args(argv)
    sm = [sys.executable, "-m", "snakemake"]
    with tempfile.TemporaryDirectory() as tmp:
        sweep = Path(tmp) / "sweep_1000.yaml"
        sweep.write_text(yaml.safe_dump({"sweep": {"Fr": [round(1.6 + 0.04 * i, 4) for i in range(250)],
                                                   "alpha_c": [0.0, 0.2, 0.5, 1.0], "seeds": [1]}}))
        res = f"results={tmp}/results"
        cases = [
            ("snakemake --version (baseline)", sm + ["--version"], None),
            ("snakemake -n, config/config.yaml", sm + ["-n", "--cores", "2", "--config", res], 3.0),
            ("snakemake -n, 1 000 runs", sm + ["-n", "--cores", "2", "--configfile", str(sweep),
                                               "--config", res], 15.0),
        ]
        rows = [(name, best_of(cmd, a.repeat), goal) for name, cmd, goal in cases]
    base = rows[0][1]
    lines = [f"# Dry-run time (written by `make bench-dry-run` at {git_commit(ROOT)}; best of {a.repeat})", "",
             "| case | wall_s | over baseline | goal_s | within |", "|---|---|---|---|---|"]
    for name, t, goal in rows:
        lines.append(f"| {name} | {t:.2f} | {t / base:.1f} | {'' if goal is None else f'{goal:g}'} | "
                     f"{'' if goal is None else ('yes' if t <= goal else 'no')} |")
    text = "\n".join(lines) + "\n"
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
