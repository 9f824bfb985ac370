"""The mean force of slow-drag runs over travel windows, as a Markdown table.

    python workflow/scripts/slow_drag_windows.py RUN_DIR... \
        --window 0.20 0.30 --window 0.20 wall:0.09 [--profile]

A window is ``START END`` in metres of travel; ``wall:G`` ends it where the
face is G m from the far wall. ``--profile`` also prints the force per 2 cm of
travel. Used to check the atlas' slow-drag window on long beds
(docs/decisions/0028-cohesive-slow-drag-window.md).
"""

import argparse
import sys
from pathlib import Path

import pandas as pd

from postproc.slow_drag import force_by_travel, window_force
from postproc.tables import markdown_table


def _window(text):
    start, end = text
    if end.startswith("wall:"):
        return float(start), None, float(end[5:])
    return float(start), float(end), None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=Path, help="run folders holding force.csv")
    ap.add_argument("--window", nargs=2, action="append", required=True, metavar=("START", "END"))
    ap.add_argument("--profile", action="store_true", help="the force per 2 cm of travel too")
    a = ap.parse_args(argv)
    windows = [_window(w) for w in a.window]
    rows = []
    for run in a.runs:
        force = pd.read_csv(run / "force.csv")
        row = [run.name]
        for start, end, gap in windows:
            w = window_force(force, start, end, gap)
            row.append(f"{w['F_N']:.2f} +- {w['F_sem_N']:.2f} ({w['start_m']:.2f}-{w['end_m']:.2f} m)")
        rows.append(row)
        if a.profile:
            p = force_by_travel(force)
            print(f"{run.name}: F (N) per 2 cm of travel from 0: "
                  + " ".join(f"{f:.1f}" for f in p["F_N"]))
    heads = ["run"] + [f"F (N) over {' '.join(w)}" for w in a.window]
    print(markdown_table(pd.DataFrame(rows, columns=heads)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
