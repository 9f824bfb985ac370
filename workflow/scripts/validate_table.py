#!/usr/bin/env python3
"""The validation table: our cannon and flume runs against the study
(numerical_results.yaml) and the laboratory (experiments_*.csv)
(postproc.validation.table).

    validate_table.py OUT.csv --md OUT.md --plot PROFILES.png --reference DIR
        --cannon RESULT.json... --flume REDUCED.json [--flume-full FULL.json]
        [--flume-departures VARIANT.json...]
"""
from __future__ import annotations

import argparse
from pathlib import Path

from postproc.validation.plots import plot_profiles
from postproc.validation.table import load, read_reference, table_markdown, validation_table


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--md", type=Path, required=True)
    ap.add_argument("--plot", type=Path)
    ap.add_argument("--reference", type=Path, required=True)
    ap.add_argument("--cannon", nargs="*", default=[])
    ap.add_argument("--flume")
    ap.add_argument("--flume-full")
    # full-size variants that depart from the study's parameters to reach one of its
    # inputs (config full_flume.departures): their rows follow the untuned ones
    ap.add_argument("--flume-departures", nargs="*", default=[])
    a = ap.parse_args(argv)
    reference = read_reference(a.reference)
    red = load(a.flume) if a.flume else None
    full = load(a.flume_full) if a.flume_full else None
    departures = {}
    for path in a.flume_departures:
        dep = load(path)
        if dep:
            departures[dep.get("run", Path(path).parent.name)] = dep
    df, runs = validation_table(reference, [load(p) for p in a.cannon], red, full, departures)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(a.out, index=False)
    plot_name = f"plots/{a.plot.name}" if a.plot else ""
    a.md.write_text(table_markdown(df, runs) + (f"\n![profiles]({plot_name})\n" if a.plot else ""))
    if a.plot:
        plot_profiles({"full size": full, "reduced": red}, reference["exp_flow"], a.plot)
    print(df[["quantity", "reference", "ours", "rel_diff", "tolerance", "pass"]].to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
