#!/usr/bin/env python3
"""Assemble results/validation.md from the sections that exist.

    validate_report.py OUT.md SECTION.md...
"""
from __future__ import annotations

import sys
from pathlib import Path


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out, parts = Path(argv[0]), [Path(p) for p in argv[1:]]
    text = ["# Validation, speed against error, stability", "",
            "Regenerate: `snakemake --cores 2 validation`, `snakemake --cores 2 speed_vs_error`, "
            "`snakemake --cores 2 stability` (config/validation.yaml); the full-size flume: "
            "`snakemake --cores 2 full_flume_validation`, its flow through the run "
            "`snakemake --cores 2 flume_history`, its variants "
            "`snakemake --cores 2 full_flume_sensitivity`.", ""]
    found = [p for p in parts if p.exists()]        # in the order given
    text += [p.read_text() for p in found]
    out.write_text("\n".join(text))
    print(f"{out}: {len(found)} of {len(parts)} sections")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
