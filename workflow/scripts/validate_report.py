#!/usr/bin/env python3
"""Assemble results/validation.md from the sections that exist
(postproc.validation.report).

    validate_report.py OUT.md SECTION.md...
"""
from __future__ import annotations

import sys
from pathlib import Path

from postproc.validation.report import validation_report


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out, parts = Path(argv[0]), [Path(p) for p in argv[1:]]
    text, found = validation_report(parts)
    out.write_text(text)
    print(f"{out}: {len(found)} of {len(parts)} sections")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
