#!/usr/bin/env python3
"""The stability table of the hard cases (postproc.validation.stability).

    validate_stability.py OUT.csv --md OUT.md --config config/validation.yaml --results RESULT.json...

A case that is not accepted is a row that says why, not a failed rule.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd
import yaml

from postproc.validation.stability import stability_markdown, stability_row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--md", type=Path, required=True)
    ap.add_argument("--config", type=Path, required=True)
    ap.add_argument("--results", nargs="+", required=True)
    a = ap.parse_args(argv)
    vc = yaml.safe_load(a.config.read_text())
    limits = vc["stability"].get("limits", {})
    df = pd.DataFrame([stability_row(json.loads(Path(p).read_text()), limits) for p in a.results])
    a.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(a.out, index=False)
    text = stability_markdown(df)
    a.md.write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
