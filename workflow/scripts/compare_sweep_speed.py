"""Throughput of the same runs in two sweeps, paired run by run: the LIGGGHTS
particle-timesteps per second of each record in BASE and in NEW (two folders of
run records, for example data/atlas/runs at two commits, or a copy kept before a
rerun), their ratio per run, and per method the geometric mean with its 95 %
interval. The records carry the machine's noise, so compare sweeps run on the
same machine, alone.

  python workflow/scripts/compare_sweep_speed.py BASE_DIR NEW_DIR [--csv OUT]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pipeline.benchmarks import paired_speed, paired_speed_summary
from postproc.tables import markdown_table


def _records(folder: Path) -> list[dict]:
    files = sorted(folder.glob("*.json"))
    if not files:
        raise SystemExit(f"{folder}: no run records (*.json)")
    return [json.loads(f.read_text()) for f in files]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("base", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--csv", type=Path, help="write the per-run pairs here")
    a = ap.parse_args(argv)
    pairs = paired_speed(_records(a.base), _records(a.new))
    if pairs.empty:
        print(f"no run is in both {a.base} and {a.new}", file=sys.stderr)
        return 1
    if a.csv:
        pairs.to_csv(a.csv, index=False)
    print(f"{len(pairs)} runs in both; particle-timesteps/s, new / base:")
    print(markdown_table(paired_speed_summary(pairs), floatfmt=".3f"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
