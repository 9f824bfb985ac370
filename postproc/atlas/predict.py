"""Cd at (Fr, alpha_c, obstacle) from the atlas' fits, with a prediction interval; the force.

Prediction interval
-------------------
For a new run at Fr (x = ln Fr), ``yhat = ln a - b x`` and
``var = var(ln a) + x^2 var(b) - 2 x cov(ln a, b) + s^2 (+ extra_rel_sd^2)``;
the interval is ``exp(yhat +- t_dof((1 + level) / 2) sqrt(var))``, dof = n - 2.

Interpolation rules (never any extrapolation: outside -> :class:`OutOfDomain`)
------------------------------------------------------------------------------
* Fr: the range whose ``[Fr_lo, Fr_hi]`` holds Fr; on a shared bound (1.6 ends
  the slow drag and starts the cannon) the range with the higher ``Fr_lo``
  (the study uses the cannon from Fr = 1.6 on). In a gap between two adjacent
  ranges (4.4 < Fr < 4.8, 7.2 < Fr < 7.6), ln Cd and both ln bounds are linear
  in ln Fr between the two fits' predictions at the gap's ends.
* alpha_c: exactly at a computed value, that fit alone. Between computed
  values, ln Cd is quadratic in alpha_c through three computed values: the two
  that bracket the asked one and the nearer next one (Lagrange weights w_i, sum
  1; ln Cd of the atlas is convex in alpha_c, so the linear rule overestimated
  Cd by up to 11 % at alpha_c 0.5; the quadratic one is within 5.4 %, left one
  out, data/atlas/interpolation_check.csv). The half-width of the interval is
  ``sum |w_i| h_i`` (the nodes' errors fully correlated: conservative), plus,
  in quadrature, ``z sd`` with ``sd`` the rms ln error of this rule left one
  out (``alpha_interp_sd_log`` of the fits table, per obstacle and method,
  :func:`postproc.atlas.check.with_alpha_interpolation_error`). With only two
  computed values the rule is linear and has no such estimate (said in
  ``interpolation``).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import stats

from ..dimensionless import reference_area
from .table import _EPS, FIT_COLUMNS, OutOfDomain, _fit_ok

__all__ = ["predict", "lagrange_weights", "force", "parse_area_rule", "area_convention_factor"]


# ------------------------------------------------------------------------ prediction
def _fmt(v: float) -> str:
    return f"{v:g}"


def _predict_fit(row, Fr: float, level: float, extra_rel_sd: float, where: str) -> dict:
    """ln Cd, ln lo, ln hi of one fit at Fr (the module docstring's formula)."""
    if not _fit_ok(row):
        raise OutOfDomain(f"the fit of range {row['range']!r} ({_fmt(row['Fr_lo'])} <= Fr <= "
                          f"{_fmt(row['Fr_hi'])}) is missing for {where} (n = {int(row['n'])} "
                          "points; a fit needs 3 and 2 distinct Fr)")
    x = math.log(Fr)
    ln_a, b = math.log(float(row["a"])), float(row["b"])
    y = ln_a - b * x
    var = (float(row["ln_a_var"]) + x * x * float(row["b_var"])
           - 2 * x * float(row["ln_a_b_cov"]) + float(row["resid_sd_log"]) ** 2
           + extra_rel_sd ** 2)
    half = float(stats.t.ppf(0.5 + level / 2, float(row["dof"]))) * math.sqrt(max(var, 0.0))
    isd = float(row["alpha_interp_sd_log"]) if "alpha_interp_sd_log" in row.index else math.nan
    return {"y": y, "ylo": y - half, "yhi": y + half, "ln_a": ln_a, "b": b, "interp_sd": isd,
            "used": [{"range": row["range"], "method": row["method"],
                      "Fr_lo": float(row["Fr_lo"]), "Fr_hi": float(row["Fr_hi"]),
                      "a": float(row["a"]), "b": b, "n": int(row["n"]),
                      "dof": int(row["dof"]), "at_Fr": Fr, "weight": 1.0}]}


def _mix(p: dict, q: dict, w: float) -> dict:
    """(1 - w) p + w q of the log quantities (the local power law mixes the same way)."""
    out = {k: (1 - w) * p[k] + w * q[k] for k in ("y", "ylo", "yhi", "ln_a", "b")}
    out["interp_sd"] = float(np.nanmax([p["interp_sd"], q["interp_sd"]])) \
        if np.isfinite([p["interp_sd"], q["interp_sd"]]).any() else math.nan
    out["used"] = ([dict(u, weight=u["weight"] * (1 - w)) for u in p["used"]]
                   + [dict(u, weight=u["weight"] * w) for u in q["used"]])
    return out


def _alpha_nodes(alphas: np.ndarray, alpha_c: float) -> np.ndarray:
    """The computed alpha_c an interpolation at ``alpha_c`` uses: the bracketing
    two and, if there is one, the nearer next one outside them."""
    a1 = alphas[alphas < alpha_c].max()
    a2 = alphas[alphas > alpha_c].min()
    below, above = alphas[alphas < a1], alphas[alphas > a2]
    extra = [c for c in (below.max() if below.size else None,
                         above.min() if above.size else None) if c is not None]
    if not extra:
        return np.array([a1, a2])
    a3 = min(extra, key=lambda c: (abs(c - alpha_c), c))
    return np.sort(np.array([a1, a2, a3]))


def lagrange_weights(nodes: np.ndarray, x: float) -> np.ndarray:
    """Weights w_i of the polynomial through ``nodes`` at x (sum 1)."""
    nodes = np.asarray(nodes, float)
    w = np.ones(nodes.size)
    for i, xi in enumerate(nodes):
        for j, xj in enumerate(nodes):
            if i != j:
                w[i] *= (x - xj) / (xi - xj)
    return w


def _combine(preds: list, w: np.ndarray, level: float) -> dict:
    """sum w_i p_i of ln Cd and the local power law; half-width sum |w_i| h_i
    (fully correlated), plus z * the rule's own sd in quadrature when known."""
    y = float(sum(wi * p["y"] for wi, p in zip(w, preds)))
    half = float(sum(abs(wi) * (p["yhi"] - p["ylo"]) / 2 for wi, p in zip(w, preds)))
    sds = [p["interp_sd"] for p in preds if np.isfinite(p["interp_sd"])]
    isd = max(sds) if sds else math.nan
    if sds and len(preds) > 2:
        z = float(stats.norm.ppf(0.5 + level / 2))
        half = math.sqrt(half ** 2 + (z * isd) ** 2)
    out = {"y": y, "ylo": y - half, "yhi": y + half, "interp_sd": isd,
           "ln_a": float(sum(wi * p["ln_a"] for wi, p in zip(w, preds))),
           "b": float(sum(wi * p["b"] for wi, p in zip(w, preds))), "used": []}
    for wi, p in zip(w, preds):
        out["used"] += [dict(u, weight=u["weight"] * float(wi)) for u in p["used"]]
    return out


def _predict_at_alpha(sub: pd.DataFrame, Fr: float, level: float, extra_rel_sd: float,
                      where: str) -> dict:
    """Prediction at one computed alpha_c: range choice, or gap interpolation in ln Fr."""
    sub = sub.sort_values(["Fr_lo", "Fr_hi"])
    lo_dom, hi_dom = float(sub["Fr_lo"].min()), float(sub["Fr_hi"].max())
    if not (lo_dom - _EPS <= Fr <= hi_dom + _EPS):
        raise OutOfDomain(f"Fr = {_fmt(Fr)} is outside the atlas' domain for {where}: "
                          f"{_fmt(lo_dom)} <= Fr <= {_fmt(hi_dom)}")
    inside = sub[(sub["Fr_lo"] - _EPS <= Fr) & (Fr <= sub["Fr_hi"] + _EPS)]
    if len(inside):
        row = inside.loc[inside["Fr_lo"].idxmax()]
        p = _predict_fit(row, Fr, level, extra_rel_sd, where)
        p["text"] = f"Fr in range {row['range']!r}"
        return p
    left = sub[sub["Fr_hi"] < Fr].sort_values("Fr_hi").iloc[-1]
    right = sub[sub["Fr_lo"] > Fr].sort_values("Fr_lo").iloc[0]
    x0, x1 = math.log(left["Fr_hi"]), math.log(right["Fr_lo"])
    p = _predict_fit(left, float(left["Fr_hi"]), level, extra_rel_sd, where)
    q = _predict_fit(right, float(right["Fr_lo"]), level, extra_rel_sd, where)
    w = float((math.log(Fr) - x0) / (x1 - x0))
    out = _mix(p, q, w)
    # the local power law through the two end predictions
    out["b"] = float(-(q["y"] - p["y"]) / (x1 - x0))
    out["ln_a"] = p["y"] + out["b"] * x0
    out["text"] = (f"Fr in the gap {_fmt(left['Fr_hi'])} < Fr < {_fmt(right['Fr_lo'])}: ln Cd "
                   f"and ln bounds linear in ln Fr between range {left['range']!r} at Fr "
                   f"{_fmt(left['Fr_hi'])} and range {right['range']!r} at Fr "
                   f"{_fmt(right['Fr_lo'])} (weight {w:.3g} on the latter)")
    return out


def _summary_fits(fits: pd.DataFrame, obstacle: str, method: str, Fr: float, alpha_weights) -> list[dict]:
    """The power laws that summarise the computed points a points answer comes from: at each
    alpha_c of ``alpha_weights`` ((alpha_c, weight) pairs), the range holding Fr (on a shared
    bound the one with the higher Fr_lo), or in a gap between two ranges both, weighted by the
    position in ln Fr. Empty when the fits have no range of this method."""
    out = []
    for a, wa in alpha_weights:
        sub = fits[(fits["obstacle"].astype(str) == obstacle) & (fits["method"] == method)
                   & np.isclose(fits["alpha_c"].to_numpy(float), a, rtol=0, atol=_EPS)]
        if sub.empty:
            continue
        inside = sub[(sub["Fr_lo"] - _EPS <= Fr) & (Fr <= sub["Fr_hi"] + _EPS)]
        if len(inside):
            picks = [(inside.loc[inside["Fr_lo"].idxmax()], 1.0)]
        else:
            left, right = sub[sub["Fr_hi"] < Fr], sub[sub["Fr_lo"] > Fr]
            if left.empty or right.empty:
                continue
            left, right = left.sort_values("Fr_hi").iloc[-1], right.sort_values("Fr_lo").iloc[0]
            w = (math.log(Fr) - math.log(left["Fr_hi"])) / (math.log(right["Fr_lo"]) - math.log(left["Fr_hi"]))
            picks = [(left, 1 - w), (right, w)]
        for row, w in picks:
            out.append({"range": row["range"], "method": row["method"], "alpha_c": float(a),
                        "Fr_lo": float(row["Fr_lo"]), "Fr_hi": float(row["Fr_hi"]), "a": float(row["a"]),
                        "b": float(row["b"]), "n": int(row["n"]), "dof": int(row["dof"]), "at_Fr": Fr,
                        "weight": float(wa * w)})
    return out


def _predict_from_points(points: pd.DataFrame, fits: pd.DataFrame, Fr: float, alpha_c: float,
                         obstacle: str, level: float, extra_rel_sd: float, method: str | None) -> dict:
    """:func:`predict`'s answer from the computed points (postproc.atlas.interpolant)."""
    from .interpolant import predict_points
    pp = predict_points(points, Fr, alpha_c, obstacle, level=level, extra_rel_sd=extra_rel_sd, method=method)
    nodes = pp["alpha_nodes"]
    if len(nodes) == 1:
        weights = [(nodes[0], 1.0)]
    else:
        arr = np.asarray(nodes)
        i = int(np.clip(np.searchsorted(arr, alpha_c, side="right") - 1, 0, arr.size - 2))
        u = (alpha_c - arr[i]) / (arr[i + 1] - arr[i])
        weights = [(float(arr[i]), 1 - u), (float(arr[i + 1]), u)]
    used = _summary_fits(fits, obstacle, pp["method"], Fr, weights)
    b = pp["local_b"]
    return {
        "Cd": pp["Cd"], "lo": pp["lo"], "hi": pp["hi"], "Fr": Fr, "alpha_c": alpha_c,
        "obstacle": obstacle, "level": level, "extra_rel_sd": extra_rel_sd,
        "fit_range": "..".join(dict.fromkeys(u["range"] for u in used)), "method": pp["method"],
        "a": pp["Cd"] * Fr ** b, "b": b, "between": "points", "Fr_nodes": pp["Fr_nodes"],
        "alpha_nodes": nodes, "sd_loo": pp["sd_loo"],
        "interpolation": pp["interpolation"], "fits_used": used,
    }


def predict(fits: pd.DataFrame, Fr: float, alpha_c: float, obstacle: str = "r44",
            level: float = 0.95, extra_rel_sd: float = 0.0, method: str | None = None,
            points: pd.DataFrame | None = None) -> dict:
    """Cd at (Fr, alpha_c, obstacle) with a prediction interval at ``level``.

    ``fits`` is :func:`fit_atlas`'s table (or its CSV read back). See the module
    docstring for the interval and the interpolation rules; ``extra_rel_sd`` adds
    a model-choice band (relative sd) in quadrature; ``method`` ("cannon" or
    "slow_drag") restricts the choice to that method's ranges (None: all, with
    the cannon from Fr = 1.6 on). Raises :class:`OutOfDomain` (naming the
    quantity, value and domain) instead of extrapolating.

    ``points``: the atlas table of computed points (data/cd_atlas.csv). Given, the
    value and interval come from them (:mod:`postproc.atlas.interpolant`: exact at a
    computed point, continuous in Fr and alpha_c) and ``fits_used`` names the power
    laws that summarise them; None: from the power laws themselves.

    Returns a dict: ``Cd, lo, hi, Fr, alpha_c, obstacle, level, fit_range``
    (range name, or names joined by '..' across a gap), ``method``, ``a, b`` (the
    local power law Cd = a Fr^-b of the value returned: the fit itself, or its
    interpolation), ``between`` ("points" or "fits"), ``interpolation`` (text),
    ``fits_used`` (each fit with its weight).
    """
    if not 0 < level < 1:
        raise ValueError(f"level must be in (0, 1), got {level}")
    if not extra_rel_sd >= 0:
        raise ValueError(f"extra_rel_sd must be >= 0, got {extra_rel_sd}")
    missing = [c for c in FIT_COLUMNS[:22] if c not in fits.columns]
    if missing:
        raise ValueError(f"not an atlas fits table: column(s) {', '.join(missing)} missing")
    Fr, alpha_c = float(Fr), float(alpha_c)
    if points is not None:
        if not (math.isfinite(Fr) and Fr > 0):
            raise OutOfDomain(f"Fr = {Fr} is outside the atlas' domain: Fr must be > 0")
        return _predict_from_points(points, fits, Fr, alpha_c, str(obstacle), level, extra_rel_sd, method)
    obst = fits[fits["obstacle"].astype(str) == str(obstacle)]
    if obst.empty:
        known = ", ".join(sorted(map(str, fits["obstacle"].unique())))
        raise OutOfDomain(f"obstacle = {obstacle!r} is not in the atlas (computed: {known})")
    if method is not None:
        obst = obst[obst["method"] == method]
        if obst.empty:
            raise OutOfDomain(f"method = {method!r} has no Fr range for {obstacle} in the atlas")
        obstacle_where = f"{obstacle} ({method})"
    else:
        obstacle_where = str(obstacle)
    if not (math.isfinite(Fr) and Fr > 0):
        raise OutOfDomain(f"Fr = {Fr} is outside the atlas' domain: Fr must be > 0")
    alphas = np.unique(obst["alpha_c"].to_numpy(float))
    alist = ", ".join(_fmt(a) for a in alphas)
    if not (math.isfinite(alpha_c) and alphas[0] - _EPS <= alpha_c <= alphas[-1] + _EPS):
        raise OutOfDomain(f"alpha_c = {_fmt(alpha_c)} is outside the atlas' domain for "
                          f"{obstacle}: {_fmt(alphas[0])} <= alpha_c <= {_fmt(alphas[-1])} "
                          f"(computed: {alist})")

    def at(a):
        where = f"{obstacle_where}, alpha_c {_fmt(a)}"
        if abs(a - alpha_c) > _EPS:
            where += f" (a neighbour of the asked alpha_c {_fmt(alpha_c)})"
        return _predict_at_alpha(obst[np.isclose(obst["alpha_c"].to_numpy(float), a,
                                                 rtol=0, atol=_EPS)],
                                 Fr, level, extra_rel_sd, where)

    exact = alphas[np.abs(alphas - alpha_c) <= _EPS]
    if exact.size:
        p = at(exact[0])
        for u in p["used"]:
            u["alpha_c"] = float(exact[0])
        text = f"none in alpha_c (computed value {_fmt(exact[0])}); {p['text']}"
    else:
        nodes = _alpha_nodes(alphas, alpha_c)
        preds = [at(a) for a in nodes]
        for a, q in zip(nodes, preds):
            for u in q["used"]:
                u["alpha_c"] = float(a)
        w = lagrange_weights(nodes, alpha_c)
        p = _combine(preds, w, level)
        each = "; ".join(f"at alpha_c {_fmt(a)}: {q['text']}" for a, q in zip(nodes, preds))
        weights = ", ".join(f"{wi:.3g} on {_fmt(a)}" for a, wi in zip(nodes, w))
        if nodes.size == 2:
            text = (f"alpha_c between the computed {_fmt(nodes[0])} and {_fmt(nodes[1])}: "
                    f"ln Cd linear in alpha_c (only two computed values, no estimate of "
                    f"the rule's error; weights {weights}; errors fully correlated); {each}")
        else:
            sd = (f"plus the rule's left-one-out sd {p['interp_sd']:.3g} in ln Cd"
                  if np.isfinite(p["interp_sd"]) else "no left-one-out estimate of the rule's error")
            text = (f"alpha_c between the computed {_fmt(alphas[alphas < alpha_c].max())} and "
                    f"{_fmt(alphas[alphas > alpha_c].min())}: ln Cd quadratic in alpha_c through "
                    f"{', '.join(_fmt(a) for a in nodes)} (weights {weights}; errors fully "
                    f"correlated, {sd}); {each}")
    names = list(dict.fromkeys(u["range"] for u in p["used"]))
    methods = list(dict.fromkeys(u["method"] for u in p["used"]))
    return {
        "Cd": math.exp(p["y"]), "lo": math.exp(p["ylo"]), "hi": math.exp(p["yhi"]),
        "Fr": Fr, "alpha_c": alpha_c, "obstacle": str(obstacle), "level": level,
        "extra_rel_sd": extra_rel_sd, "fit_range": "..".join(names),
        "method": "/".join(methods), "a": math.exp(p["ln_a"]), "b": float(p["b"]),
        "between": "fits", "interpolation": text, "fits_used": p["used"],
    }


def area_convention_factor(fits: pd.DataFrame, p: dict, area: str, h_e_m: float | None = None) -> float:
    """The factor that turns the prediction ``p`` (Cd under the fits' own S_o
    rule) into Cd under ``area`` ("min": S_o = l_o min(h_o, h_e), the
    experiments'; "max": l_o max(h_o, h_e), the cannon chapter's): S_o(rule) /
    S_o(area), with h_e the thickness of the runs of the fits used (their
    ``h_e_m``) and h_o the obstacle's. 1 where the two coincide (h_e = h_o, the
    cannon's 4 cm flow on the 4 cm obstacle). ``h_e_m``: the thickness the answer
    is for when it is not the runs' (a slow drag moved to another bed by the bed
    study's ratio, postproc.atlas.bed). ValueError when the fits lack what it needs."""
    if area not in ("min", "max"):
        raise ValueError(f"area = {area!r}: allowed 'min', 'max'")
    factors = []
    for u in p["fits_used"]:
        row = fits[(fits["obstacle"].astype(str) == p["obstacle"]) & (fits["range"] == u["range"])
                   & np.isclose(fits["alpha_c"].to_numpy(float), u["alpha_c"], rtol=0, atol=_EPS)]
        if row.empty or "h_e_m" not in row.columns or not np.isfinite(float(row["h_e_m"].iloc[0])):
            raise ValueError(f"range {u['range']!r}: no h_e_m in the fits table (rebuild it: make atlas)")
        r = row.iloc[0]
        own, _ = parse_area_rule(r["area_rule"])
        he = float(r["h_e_m"]) if h_e_m is None else float(h_e_m)
        ho = float(r["obstacle_height_m"])
        pick = {"min": min, "max": max}
        factors.append(pick[own](ho, he) / pick[area](ho, he))
    if not factors or max(factors) - min(factors) > 1e-9 * max(factors):
        raise ValueError("the fits used give different S_o conventions' factors")
    return float(factors[0])


# ---------------------------------------------------------------------------- force
def parse_area_rule(rule: str) -> tuple:
    """(choice, width_correction) from ``"min"``/``"max"`` or a formula of
    :func:`postproc.dimensionless.reference_area` (``"S_o = l_o * min(h_o, h_e)"``)."""
    rules = [r.strip() for r in str(rule).split(";") if r.strip()]
    if len(set(rules)) != 1:
        raise ValueError(f"area rule {rule!r}: need exactly one rule")
    r = rules[0]
    if r in ("min", "max"):
        return r, False
    for choice in ("min", "max"):
        if f"{choice}(h_o, h_e)" in r:
            return choice, "2 R_m" in r
    raise ValueError(f"area rule {rule!r} not understood (expected 'min', 'max' or "
                     "'S_o = l_o * min(h_o, h_e)' and the like)")


def force(Cd_pred: dict, h_m: float, U_m_s: float, Phi: float, width_m: float,
          height_m: float, rho_kg_m3: float = 2500.0, area_rule: str = "min",
          width_correction: bool = False, R_m: float = 2.466e-3, shape: str = "flat") -> dict:
    """Force F = 0.5 rho Phi U^2 S_o Cd (N) with its interval from Cd's (lo, hi).

    S_o from :func:`postproc.dimensionless.reference_area` with the atlas' rule
    (``area_rule`` "min"/"max" or its formula; a formula with ``l_o + 2 R_m``
    turns the width correction on, R_m the mean grain radius in m; ``shape``
    the obstacle's: a disc's S_o is its area under the flow).
    """
    for name, v in (("h_m", h_m), ("U_m_s", U_m_s), ("width_m", width_m),
                    ("height_m", height_m), ("rho_kg_m3", rho_kg_m3)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be > 0, got {v}")
    if not 0 < Phi <= 0.74:
        raise ValueError(f"Phi must be in (0, 0.74], got {Phi}")
    choice, wc = parse_area_rule(area_rule)
    wc = bool(width_correction) or wc
    area = reference_area(width_m, height_m, h_m, choice, wc, R_m if wc else None, shape=shape)
    q = 0.5 * rho_kg_m3 * Phi * U_m_s ** 2 * area["S_o_m2"]
    return {"F_N": q * Cd_pred["Cd"], "F_lo_N": q * Cd_pred["lo"], "F_hi_N": q * Cd_pred["hi"],
            "S_o_m2": area["S_o_m2"], "area_formula": area["formula"],
            "dynamic_force_N": q, "h_m": h_m, "U_m_s": U_m_s, "Phi": Phi,
            "width_m": width_m, "height_m": height_m, "rho_kg_m3": rho_kg_m3}

