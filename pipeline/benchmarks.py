"""The cannon benchmark's engine variants and its Markdown table, shared by
workflow/scripts/bench_cannon.py (which runs them) and bench_report.py
(which writes results/bench.md)."""
from __future__ import annotations

from postproc.tables import fmt, markdown_rows

__all__ = ["MODELS", "table_md", "paired_speed", "paired_speed_summary"]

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


def paired_speed(base: list[dict], new: list[dict]):
    """The same runs of two sweeps (records with ``run``, ``method`` and
    ``particle_steps_per_s``, for example the committed records of two
    ``make atlas FORCE=1``): one row per run in both, with the two throughputs
    and new / base, sorted by run."""
    import pandas as pd
    b = {r["run"]: r for r in base if r.get("particle_steps_per_s")}
    rows = [{"run": r["run"], "method": r["method"], "pts_per_s_base": float(b[r["run"]]["particle_steps_per_s"]),
             "pts_per_s_new": float(r["particle_steps_per_s"])}
            for r in new if r["run"] in b and r.get("particle_steps_per_s")]
    t = pd.DataFrame(rows, columns=["run", "method", "pts_per_s_base", "pts_per_s_new"])
    t["ratio"] = t["pts_per_s_new"] / t["pts_per_s_base"]
    return t.sort_values("run", ignore_index=True)


def paired_speed_summary(pairs, level: float = 0.95):
    """Per method and over all: n, the geometric mean of new / base and its interval
    (t interval of the mean ln ratio), min and max."""
    import numpy as np
    import pandas as pd
    from scipy import stats
    out = []
    for name, g in [*pairs.groupby("method"), ("all", pairs)]:
        ln = np.log(g["ratio"].to_numpy(float))
        n = len(ln)
        half = (stats.t.ppf(0.5 + level / 2, n - 1) * ln.std(ddof=1) / np.sqrt(n)) if n > 1 else float("nan")
        out.append({"method": name, "n": n, "ratio_geomean": float(np.exp(ln.mean())),
                    "ratio_lo": float(np.exp(ln.mean() - half)), "ratio_hi": float(np.exp(ln.mean() + half)),
                    "ratio_min": float(np.exp(ln.min())), "ratio_max": float(np.exp(ln.max()))})
    return pd.DataFrame(out)
