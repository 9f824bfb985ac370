#!/usr/bin/env python3
"""Fault injection on a small sweep (issue 20, "faults survived, nothing lost"):
SIGKILL of the whole sweep during a deposit, a cannon's flow and the
reductions, then the same command again; a dump and a sample cut in half; a
results folder on a disk that fills; a second sweep started beside the
first. Each on config/tiny.yaml (restart files in the cannon's flow) in its
own results folder under WORKDIR, from a copy of the checkout there
(pipeline/faultcases.py says why). Writes the figures to REPORT.

    python workflow/scripts/faults.py [--workdir /tmp/faults] [--report results/faults.md]

Exit status 0 when every case passes. Minutes: about seven tiny sweeps.
Runs `mount -t tmpfs` (root) for the full disk.
"""
from __future__ import annotations

import argparse
import datetime
import platform
import sys
from pathlib import Path

from pipeline import faultcases, faults, record_keys
from postproc.file_writes import write_text_atomic

ROOT = Path(__file__).resolve().parents[2]

INTRO = ("Each case runs `config/tiny.yaml` (three cannon runs and a deposit, 2 MPI ranks; the cannon "
         "writes restart files every 10 ms of flow) in a results folder of its own, with the "
         "command of `make run`: `{cmd}`. Tables are compared cell by cell as written, "
         "the cost columns (wall_time_s, particle_steps_per_s) excepted.")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/faults"),
                    help="scratch folder (made afresh: the checkout's copy, the cases' results, the logs)")
    ap.add_argument("--report", type=Path, default=ROOT / "results" / "faults.md")
    ap.add_argument("--np", type=int, default=2, help="MPI ranks per run, and Snakemake's --cores")
    ap.add_argument("--timeout", type=float, default=1200.0, help="s: the longest one sweep may take")
    ap.add_argument("--only", nargs="*", choices=faultcases.ALL_CASES,
                    help="these cases only (the reference and the lock case always run)")
    a = ap.parse_args(argv)
    if a.workdir.resolve() in (ROOT, ROOT / "results") or ROOT in a.workdir.resolve().parents:
        ap.error(f"--workdir {a.workdir}: must be outside the checkout (its sweeps must not touch results/)")
    commit = record_keys.git_commit(ROOT)        # before the run: the code the cases ran
    meta, cases = faultcases.run_all(ROOT, a.workdir, sys.executable, a.np, a.timeout, a.only)
    meta.update(commit=commit, date=datetime.datetime.now().strftime("%Y-%m-%d %H:%M"),
                machine=f"{platform.node()}, {platform.machine()}",
                command=f"python workflow/scripts/faults.py --workdir {a.workdir}",
                paths={str(a.workdir.resolve()): "$FAULTS_DIR", str(a.workdir): "$FAULTS_DIR", str(ROOT): "."},
                intro=INTRO.format(cmd=meta["command"]) + f" All cases: {meta['total_s'] / 60:.1f} min.")
    a.report.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(a.report, faults.markdown_report(meta, cases))
    for c in cases:
        print(f"{'pass' if c['ok'] else 'FAIL'}  {c['title']}")
    print(f"report: {a.report}")
    return 0 if all(c["ok"] for c in cases) else 1


if __name__ == "__main__":
    raise SystemExit(main())
