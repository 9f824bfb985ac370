"""Tables of the reports: Markdown tables, cell formatting and CSV rows (one
helper each, shared by every report, not one per script)."""
from __future__ import annotations

import csv
import math
from pathlib import Path

import pandas as pd

__all__ = ["MISSING", "is_missing", "fmt", "fmt_value", "fmt_pass", "markdown_rows", "markdown_table",
           "write_rows"]

#: what a table shows for a value that is not there
MISSING = "–"


def is_missing(v) -> bool:
    """None, NaN (float, numpy or pandas) or pandas' NA: no value to show."""
    if v is None:
        return True
    try:
        return bool(pd.isna(v))
    except (TypeError, ValueError):          # a list or an array: a value
        return False


def fmt(v, spec: str = ".4g") -> str:
    """``format(v, spec)``, or :data:`MISSING` for no value."""
    return MISSING if is_missing(v) else format(v, spec)


def fmt_value(v, digits: int = 4) -> str:
    """A validation-table cell: floats to ``digits`` significant digits
    (:data:`MISSING` when not finite), booleans as yes / **no**, the rest as text."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return MISSING
    if isinstance(v, bool):
        return "yes" if v else "**no**"
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)


def fmt_pass(v) -> str:
    """A pass / fail cell: yes, **no**, or :data:`MISSING` when not judged."""
    return MISSING if is_missing(v) else ("yes" if v else "**no**")


def markdown_rows(header: list[str], rows: list[list[str]]) -> list[str]:
    """The lines of a Markdown table of already formatted cells."""
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + \
        ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]


def markdown_table(df: pd.DataFrame, cols: list[str] | None = None, floatfmt: str = ".4g") -> str:
    """``df`` (the columns ``cols`` that exist, all by default) as a Markdown
    table; floats with ``floatfmt``, NaN as an empty cell."""
    cols = list(df.columns) if cols is None else [c for c in cols if c in df.columns]
    rows = []
    for _, r in df.iterrows():
        cells = []
        for c in cols:
            v = r[c]
            if isinstance(v, float):
                cells.append("" if pd.isna(v) else format(v, floatfmt))
            else:
                cells.append(str(v))
        rows.append(cells)
    return "\n".join(markdown_rows(cols, rows))


def write_rows(path: Path, rows: list[dict]) -> Path:
    """Write ``rows`` (same keys) to the CSV file ``path`` with a header; make its folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"written {path}")
    return path
