"""Cd of another obstacle than the atlas' own: the atlas' Cd(Fr, alpha_c) of its
reference obstacle times the obstacle's shape ratio measured in the parametric
studies (data/cd_obstacles.csv).

ratio(alpha_c) = Cd_obstacle / Cd_reference, both seed means of the studies at
the same Fr (the cannon reference set, Fr 4.8) and alpha_c; between two
computed alpha_c, ln ratio is linear in alpha_c. Its sd in ln is that of the
two seed means, sqrt(sd_o^2 / (n_o Cd_o^2) + sd_r^2 / (n_r Cd_r^2)), added in
quadrature (with the t quantile of the fewer seeds) to the atlas' own
interval in ln Cd. At another Fr than the studies' the ratio is *assumed*
independent of Fr (the studies measured it at one Fr only): the answer says so.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import stats

from .predict import predict
from .table import OutOfDomain

__all__ = ["predict_obstacle", "shape_ratio"]

_EPS = 1e-9
#: |Fr / Fr_studies - 1| within this: the ratio is used where it was measured
FR_MATCH_REL = 0.02


def _fmt(v: float) -> str:
    return f"{v:g}"


def shape_ratio(table: pd.DataFrame, obstacle: str, alpha_c: float, reference: str = "r44") -> dict:
    """{ratio, sd_ln, dof, Fr, alpha_nodes, text}: the obstacle's Cd over the
    reference's at alpha_c (ln-linear between computed alpha_c); OutOfDomain
    when the table has no such obstacle or alpha_c outside its computed ones."""
    known = sorted(map(str, table["obstacle"].unique()))
    rows = table[table["obstacle"].astype(str) == obstacle]
    if rows.empty:
        raise OutOfDomain(f"obstacle = {obstacle!r} is in neither the atlas nor the parametric studies "
                          f"(computed: {', '.join(known)})")
    ref = table[table["obstacle"].astype(str) == reference]
    alphas = np.array(sorted(set(rows["alpha_c"].astype(float)) & set(ref["alpha_c"].astype(float))))
    if alphas.size == 0:
        raise OutOfDomain(f"obstacle = {obstacle!r}: no alpha_c computed for both it and {reference}")
    if not alphas[0] - _EPS <= alpha_c <= alphas[-1] + _EPS:
        raise OutOfDomain(f"alpha_c = {_fmt(alpha_c)} is outside the parametric studies' domain for "
                          f"{obstacle}: {_fmt(alphas[0])} <= alpha_c <= {_fmt(alphas[-1])} "
                          f"(computed: {', '.join(_fmt(a) for a in alphas)})")

    def node(a):
        o = rows[np.isclose(rows["alpha_c"].astype(float), a, atol=_EPS, rtol=0)].iloc[0]
        r = ref[np.isclose(ref["alpha_c"].astype(float), a, atol=_EPS, rtol=0)].iloc[0]
        if not math.isclose(float(o["Fr"]), float(r["Fr"]), rel_tol=1e-9):
            raise OutOfDomain(f"{obstacle} and {reference} were computed at different Fr "
                              f"({o['Fr']:g}, {r['Fr']:g}) at alpha_c {a:g}")
        var = 0.0
        for x in (o, r):
            n, sd, cd = int(x["n_seeds"]), float(x["Cd_sd"]), float(x["Cd"])
            var += (sd / cd) ** 2 / n if n > 1 and math.isfinite(sd) else math.nan
        return math.log(float(o["Cd"]) / float(r["Cd"])), var, min(int(o["n_seeds"]), int(r["n_seeds"])), \
            float(o["Fr"])

    exact = alphas[np.abs(alphas - alpha_c) <= _EPS]
    if exact.size:
        y, var, n, fr = node(exact[0])
        nodes, text = [float(exact[0])], f"computed at alpha_c {_fmt(exact[0])}"
    else:
        lo, hi = alphas[alphas < alpha_c].max(), alphas[alphas > alpha_c].min()
        (y0, v0, n0, fr), (y1, v1, n1, _) = node(lo), node(hi)
        w = (alpha_c - lo) / (hi - lo)
        y = (1 - w) * y0 + w * y1
        var = ((1 - w) * math.sqrt(v0) + w * math.sqrt(v1)) ** 2     # fully correlated, as the atlas' rule
        n, nodes = min(n0, n1), [float(lo), float(hi)]
        text = f"ln ratio linear in alpha_c between the computed {_fmt(lo)} and {_fmt(hi)} (weight {w:.3g})"
    return {"ratio": math.exp(y), "sd_ln": math.sqrt(var) if math.isfinite(var) else math.nan,
            "dof": max(n - 1, 1), "Fr": fr, "alpha_nodes": nodes, "text": text}


def predict_obstacle(fits: pd.DataFrame, table: pd.DataFrame, Fr: float, alpha_c: float, obstacle: str,
                     level: float = 0.95, extra_rel_sd: float = 0.0, reference: str = "r44",
                     points: pd.DataFrame | None = None) -> dict:
    """Cd at (Fr, alpha_c) for an obstacle of the parametric studies, with its
    interval (see the module docstring); the keys of :func:`predict` plus
    ``shape_ratio``, ``shape_ratio_sd_ln``, ``shape_ratio_Fr``, ``Fr_assumption``
    (None where the ratio was measured at this Fr) and ``geometry`` (the
    obstacle's row of the table: width, height, shape, S_o rule). ``points``: as
    :func:`predict`'s (the reference obstacle's computed points)."""
    sr = shape_ratio(table, obstacle, float(alpha_c), reference)
    p = predict(fits, Fr, alpha_c, reference, level=level, extra_rel_sd=extra_rel_sd, points=points)
    half = math.log(p["hi"] / p["Cd"])
    q = stats.t.ppf(0.5 + level / 2, sr["dof"]) * sr["sd_ln"] if math.isfinite(sr["sd_ln"]) else math.inf
    half_o = math.hypot(half, q)
    cd = p["Cd"] * sr["ratio"]
    assumption = None
    if abs(float(Fr) / sr["Fr"] - 1) > FR_MATCH_REL:
        assumption = (f"the shape ratio was measured at Fr {sr['Fr']:g} only and is assumed independent of "
                      f"Fr here (Fr {float(Fr):.4g}): not a measured value")
    row = table[table["obstacle"].astype(str) == obstacle].iloc[0]
    geom = {k: (None if pd.isna(row.get(k)) else row.get(k)) for k in
            ("shape", "width_m", "height_m", "apex_deg", "curvature", "friction_deg", "area_rule")}
    out = dict(p)
    out.update({"Cd": cd, "lo": cd * math.exp(-half_o), "hi": cd * math.exp(half_o), "obstacle": obstacle,
                "a": p["a"] * sr["ratio"], "shape_ratio": sr["ratio"], "shape_ratio_sd_ln": sr["sd_ln"],
                "shape_ratio_Fr": sr["Fr"], "Fr_assumption": assumption, "geometry": geom,
                "interpolation": (f"{reference}'s atlas Cd x the shape ratio {sr['ratio']:.4g} "
                                  f"(parametric studies, Fr {sr['Fr']:g}, {sr['text']}; its sd "
                                  f"{sr['sd_ln']:.3g} in ln added in quadrature); {p['interpolation']}")})
    return out
