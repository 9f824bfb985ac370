#!/usr/bin/env python3
"""The whole benchmark in one command (`make bench`, `snakemake bench`):

1. the cannon benchmark (bench_cannon.py): ~20 000 and ~100 000 grains,
   walton plugin / built-in hooke / hooke/hysteresis on 1 and 2 MPI ranks and
   YADE on 1 and 2 threads -> results/bench_cannon.csv (variant "current");
2. the peak memory of a 140 000-grain scene (the full flume's grain count, in
   the cannon deck: walton, 300 steps, 1 and 2 ranks), appended;
3. the contact-law block benchmark (bench_contact.py) -> results/bench_contact.csv;
4. results/bench.md: the recorded baseline (results/bench_cannon_before.csv,
   kept when present) and the current tables, with the targets checked.

Installs YADE (Debian package yade) when it is missing and this runs as root.
--quick: 20 000 grains only, 1 500 steps, no 140 000-grain memory run and no
block benchmark (about 3 minutes on 2 free cores).

    python workflow/scripts/bench_all.py [--quick] [--no-yade]
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "workflow" / "scripts"
RESULTS = ROOT / "results"


def ensure_yade() -> bool:
    if shutil.which("yade"):
        return True
    if hasattr(os, "geteuid") and os.geteuid() == 0 and shutil.which("apt-get"):
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        subprocess.run(["apt-get", "install", "-y", "-qq", "--no-install-recommends", "yade", "time"],
                       env=env, check=False)
    return shutil.which("yade") is not None


def py(script: str, *args: str) -> None:
    cmd = [sys.executable, str(SCRIPTS / script), *args]
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, cwd=ROOT)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-yade", action="store_true")
    ap.add_argument("--variant", default="current")
    ap.add_argument("--results", type=Path, default=ROOT / "results", help="output folder")
    args = ap.parse_args(argv)
    global RESULTS
    RESULTS = args.results.resolve()
    yade = [] if (not args.no_yade and ensure_yade()) else ["--no-yade"]
    out = RESULTS / "bench_cannon.csv"
    common = ["--variant", args.variant, "--out", str(out)]
    if args.quick:
        py("bench_cannon.py", "--quick", *yade, *common)
    else:
        py("bench_cannon.py", *yade, *common)
        py("bench_cannon.py", "--sizes", "140000", "--models", "walton", "--no-yade", "--steps", "300",
           "--variant", f"{args.variant} (memory)", "--out", str(out), "--append")
        py("bench_contact.py", "--out", str(RESULTS / "bench_contact.csv"))
    csvs = [str(p) for p in (RESULTS / "bench_cannon_before.csv", out) if p.exists()]
    commands = RESULTS / "bench_commands.yaml"
    cmd_line = "make bench   # = python workflow/scripts/bench_all.py" + (" --quick" if args.quick else "")
    text = commands.read_text() if commands.exists() else ""
    if f"{args.variant}:" not in text:
        with open(commands, "a") as fh:
            fh.write(f"{args.variant}: \"{cmd_line}\"\n")
    py("bench_report.py", *csvs, "--out", str(RESULTS / "bench.md"), "--commands", str(commands),
       "--notes", str(ROOT / "bench" / "notes.md"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
