"""Markdown tables of data frames, for the reports (one helper, not one per script)."""
from __future__ import annotations

import pandas as pd

__all__ = ["markdown_table"]


def markdown_table(df: pd.DataFrame, cols: list[str] | None = None, floatfmt: str = ".4g") -> str:
    """``df`` (the columns ``cols`` that exist, all by default) as a Markdown
    table; floats with ``floatfmt``, NaN as an empty cell."""
    cols = list(df.columns) if cols is None else [c for c in cols if c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        cells = []
        for c in cols:
            v = r[c]
            if isinstance(v, float):
                cells.append("" if pd.isna(v) else format(v, floatfmt))
            else:
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
