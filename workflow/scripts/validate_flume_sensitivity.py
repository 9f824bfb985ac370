#!/usr/bin/env python3
"""Variants of the full-size flume against their base (postproc.validation.sensitivity).

    validate_flume_sensitivity.py OUT.csv --md OUT.md --base FULL.json [ARCHIVED.json...] --variants V.json...
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd
import yaml

from postproc.validation.sensitivity import base_run, pick_base, sensitivity_markdown, sensitivity_rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--md", type=Path, required=True)
    # the full-size run first; earlier ones (archived) after it: each variant is
    # compared with the first of which it is a one-change comparison
    ap.add_argument("--base", type=Path, nargs="+", required=True)
    ap.add_argument("--variants", type=Path, nargs="*", default=[])
    a = ap.parse_args(argv)
    bases = [base_run(b) for b in a.base]
    rows, used = [], {}
    for path in a.variants:
        v = json.loads(path.read_text())
        vp = path.parent / "params.yaml"
        b, mm = pick_base(bases, v, yaml.safe_load(vp.read_text()) if vp.is_file() else None)
        used[str(b["path"])] = b
        p = b["params"]
        rows += [{**r, "base": str(b["path"])} for r in sensitivity_rows(
            b["res"], [v], float(p["grain"]["density"]), float(p["flume"]["width"]), {v.get("run", "?"): mm})]
    df = pd.DataFrame(rows)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(a.out, index=False)
    label = "; ".join(f"`{k}` (deck sha256 `{b['params'].get('deck_sha256', '?')}`)" for k, b in used.items())
    a.md.write_text(sensitivity_markdown(df, label))
    print(df[["variant", "quantity", "reference", "ours", "rel_diff"]].to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
