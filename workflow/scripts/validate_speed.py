#!/usr/bin/env python3
"""Speed against error of the fidelity knobs (postproc.validation.speed).

    validate_speed.py OUT.csv --md OUT.md --plot PNG --config config/validation.yaml --runs-dir DIR
"""
from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd
import yaml

from postproc.validation.plots import plot_speed_vs_error
from postproc.validation.speed import collect, speed_markdown, speed_table
from pipeline.validation.specs import expand


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--md", type=Path, required=True)
    ap.add_argument("--plot", type=Path)
    ap.add_argument("--config", type=Path, required=True)
    ap.add_argument("--runs-dir", type=Path, required=True)
    a = ap.parse_args(argv)
    vc = yaml.safe_load(a.config.read_text())
    _, runs = expand(vc)
    rows = collect(runs, a.runs_dir)
    df, rows_e = speed_table(rows)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(a.out, index=False)
    if a.plot and len(rows_e):
        plot_speed_vs_error(pd.DataFrame(rows_e), a.plot)
    text = speed_markdown(df, rows, rows_e, vc["speed_vs_error"], plot=bool(a.plot))
    a.md.write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    from postproc.errors import install_warning_format
    install_warning_format()        # run logs name no path of this machine
    raise SystemExit(main())
