"""The cannon benchmark's engine variants and its Markdown table, shared by
workflow/scripts/bench_cannon.py (which runs them) and bench_report.py
(which writes results/bench.md)."""
from __future__ import annotations

from postproc.tables import fmt, markdown_rows

__all__ = ["MODELS", "table_md"]

#: variant -> (label, LIGGGHTS pair style, its history model)
MODELS = {
    "walton": ("walton/walton_coulomb (plugin)", "walton", "walton_coulomb"),
    "hooke": ("hooke/history (built-in)", "hooke", "history"),
    "hysteresis": ("hooke/hysteresis (built-in)", "hooke/hysteresis", "history"),
    # the same deck without cannon.feed_exclusion: every feed grain in the neighbour
    # lists and walls, as before the exclusion (like-for-like with YADE's script)
    "walton_nofx": ("walton/walton_coulomb (plugin), no feed exclusion", "walton", "walton_coulomb"),
}


def table_md(rows: list[dict]) -> str:
    """The benchmark rows (bench_cannon.py's CSV) as a Markdown table."""
    header = ["variant", "grains", "model", "ranks", "M pts/s", "/hooke", "par. eff.", "peak MB/rank", "pair %",
              "neigh %", "comm %", "output %", "other (fixes) %", "neigh builds"]
    return "\n".join(markdown_rows(header, [
        [r["variant"], r["grains"], r["model"], r["ranks"], fmt(r["pts_per_s"] / 1e6, ".2f"),
         fmt(r["ratio_to_hooke"], ".3f"), fmt(r["parallel_efficiency"], ".3f"), fmt(r["peak_rss_mb_per_rank"], ".0f"),
         fmt(r["pair"], ".1f"), fmt(r["neigh"], ".1f"), fmt(r["comm"], ".1f"), fmt(r["outpt"], ".1f"),
         fmt(r["other"], ".1f"), fmt(r["neigh_builds"], "d")] for r in rows]))
