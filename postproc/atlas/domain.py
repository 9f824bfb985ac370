"""The atlas' domain in the numbers that carry over to another flow: Fr, alpha_c,
h/d, l_o/d, h_o/h_e, the blockage l_o/W, per obstacle and method.

A user's flow is inside the atlas' experience only where each of these is
within what was computed; :func:`domain_table` states it from the run records
(``data/atlas/domain.csv``, written by ``make atlas``), and :func:`check_query`
names every number of a query outside it. Under ``--extrapolate`` the answer is
given anyway, its interval widened by :func:`widening` (the documented rule).

Definitions (SI): d = 2 R_m, the grains' mean diameter; h the flow's thickness
(the cannon's imposed h_i, the slow drag's bed depth h_e on the obstacle's path);
l_o, h_o the obstacle's width and height; W the channel's (the cannon's flume,
the slow drag's mould) width.
"""
from __future__ import annotations

import math

import pandas as pd

__all__ = ["NUMBERS", "GEOMETRY", "domain_table", "query_numbers", "check_query", "describe", "widening"]

#: the domain's numbers: column stem -> what it is
NUMBERS = {
    "Fr": "Froude number U / sqrt(g h)",
    "alpha_c": "adhesion ratio k3 / k1 of the contact law",
    "h_over_d": "flow thickness over grain diameter h / d",
    "l_o_over_d": "obstacle width over grain diameter l_o / d",
    "h_o_over_h_e": "obstacle height over flow thickness h_o / h_e",
    "blockage": "obstacle width over channel width l_o / W",
}

#: the obstacle's own size, checked when a query gives another (never r44's Cd on another area)
GEOMETRY = {"l_o_m": "the obstacle's width in m, not the computed obstacle's",
            "h_o_m": "the obstacle's height in m, not the computed obstacle's"}
#: the parametric studies' own number: the Fr their shape ratios were measured at
RATIO = {"Fr_ratio": "the Fr of another obstacle's shape ratio, measured by the parametric studies",
         "Fr_bed": "the Fr of the slow drag's bed ratio, measured by the bed study"}

#: a number within this relative distance of a computed bound is inside: the study's 5 mm beads
#: are d = 4.93 mm here (h/d 8.1 for h = 4 cm); how Cd moves with the grain scale is not computed yet
TOLERANCE_REL = 0.05


def _scene_of(record: dict) -> dict:
    """The run's scene parameters: the deck defaults with its overrides."""
    from decks.params import default_params, merge      # the parameter tree only: no scene, no LIGGGHTS
    return merge(default_params(record["method"]), record.get("overrides") or {})


def domain_table(records: list[dict]) -> pd.DataFrame:
    """One row per (obstacle, method): each number's computed min and max."""
    rows = []
    for r in records:
        p = _scene_of(r)
        d = 2.0 * float(p["grain"]["mean_radius"])
        W = float((p.get("flume") or {}).get("width") if r["method"] == "cannon" else (p.get("mould") or {}).get("width"))
        h, lo, ho = float(r["h_m"]), float(r["obstacle_width_m"]), float(r["obstacle_height_m"])
        rows.append({"obstacle": r["obstacle"], "method": r["method"], "Fr": float(r["Fr"]),
                     "alpha_c": float(r["alpha_c"]), "h_over_d": h / d, "l_o_over_d": lo / d,
                     "h_o_over_h_e": ho / h, "blockage": lo / W, "d_m": d, "W_m": W,
                     "l_o_m": lo, "h_o_m": ho})
    df = pd.DataFrame(rows)
    out = []
    for (ob, m), g in df.groupby(["obstacle", "method"], sort=True):
        row = {"obstacle": ob, "method": m, "n_runs": len(g)}
        for k in NUMBERS:
            row[f"{k}_min"], row[f"{k}_max"] = float(g[k].min()), float(g[k].max())
        for k in ("d_m", "W_m", "l_o_m", "h_o_m"):
            row[k] = float(g[k].median())
        out.append(row)
    return pd.DataFrame(out)


def query_numbers(h_m=None, d_m=None, width_m=None, height_m=None, channel_width_m=None) -> dict:
    """The domain's numbers a query gives (those it has what to compute them with)."""
    q = {}
    if h_m is not None and d_m is not None:
        q["h_over_d"] = h_m / d_m
    if width_m is not None and d_m is not None:
        q["l_o_over_d"] = width_m / d_m
    if height_m is not None and h_m is not None:
        q["h_o_over_h_e"] = height_m / h_m
    if width_m is not None and channel_width_m is not None:
        q["blockage"] = width_m / channel_width_m
    return q


def check_query(domain_row, numbers: dict) -> list[dict]:
    """Each of ``numbers`` outside ``domain_row``'s [min, max] (TOLERANCE_REL allowed):
    {number, value, lo, hi, factor}, factor = value over the nearer bound (> 1 or < 1)."""
    out = []
    for k, v in numbers.items():
        lo, hi = float(domain_row[f"{k}_min"]), float(domain_row[f"{k}_max"])
        if v < lo * (1 - TOLERANCE_REL) or v > hi * (1 + TOLERANCE_REL):
            edge = lo if v < lo else hi
            out.append({"number": k, "value": float(v), "lo": lo, "hi": hi, "factor": float(v) / edge})
    return out


def describe(outside: list[dict]) -> str:
    """One sentence per number outside: its name, value and the computed range."""
    names = {**NUMBERS, **GEOMETRY, **RATIO}
    return "; ".join(f"{o['number']} = {o['value']:.3g} ({names[o['number']]}) is outside the computed "
                     f"{o['lo']:.3g} .. {o['hi']:.3g}" for o in outside)


def widening(outside: list[dict]) -> float:
    """The factor on the interval's ln half-width under --extrapolate: 1 + 2 sum |ln(x / x_edge)|
    over the numbers outside (a number twice its computed bound multiplies the ln half-width
    by 2.4; a rule of thumb, not an estimate: nothing was computed there)."""
    return 1.0 + 2.0 * sum(abs(math.log(o["factor"])) for o in outside)
