"""Cd of another obstacle than the atlas' own: the atlas' Cd(Fr, alpha_c) of its
reference obstacle times the obstacle's shape ratio measured in the parametric
studies (data/cd_obstacles.csv).

ratio(Fr, alpha_c) = Cd_obstacle / Cd_reference, both seed means of the studies
at the same Fr and alpha_c. Its sd in ln is that of the two seed means,
sqrt(sd_o^2 / (n_o Cd_o^2) + sd_r^2 / (n_r Cd_r^2)), added in quadrature (with
the t quantile of the fewer seeds) to the atlas' own interval in ln Cd.

* alpha_c: between two computed alpha_c, ln ratio is linear in alpha_c. Where a
  computed alpha_c's ratio was not measured at the asked Fr (alpha_c 0.5: Fr 4.8
  only) but the computed alpha_c on either side of it were, the ratio is
  interpolated between those two (0 and 1), with, in quadrature, that rule's own
  error ``sd_alpha 4w(1 - w)`` (sd_alpha: the rms ln error of the same rule on
  the studies, each inner computed alpha_c predicted from its outer neighbours at
  every Fr all three were measured at; :func:`ratio_alpha_check`). The inner
  alpha_c's measured ratio then still counts near the Fr it was measured at: its
  offset from that rule there, delta, is added with a weight v that is 1 at that
  Fr and falls linearly in ln Fr to 0 at the outer alpha_c's next measured Fr
  (and linearly in alpha_c to 0 at the outer alpha_c); the variance is the two's,
  mixed by that weight. So the answer is continuous in Fr and alpha_c, and equal
  to the measured ratio where it was measured.
* Fr: at a measured Fr, that one; between two measured Fr, ln ratio linear in
  ln Fr (within :data:`FR_MATCH_REL` past the last measured Fr, or of the only
  one, that one), with, in quadrature, the rule's own
  error ``sd_loo 4u(1 - u)`` (sd_loo: the rms ln error of the same rule on the
  studies, each inner measured Fr of every obstacle left out and predicted from
  its neighbours; :func:`ratio_fr_check`); outside the measured Fr (the slow
  drag's among them) there is no ratio: :func:`predict_obstacle` answers with
  the nearest measured one and says the Fr is outside (``ratio_outside``), which
  the look-up refuses, or widens under --extrapolate.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import stats

from .predict import predict
from .table import OutOfDomain

__all__ = ["predict_obstacle", "shape_ratio", "ratio_fr_check", "ratio_alpha_check"]

_EPS = 1e-9
#: |Fr / Fr_studies - 1| within this: the ratio is used where it was measured
FR_MATCH_REL = 0.02


def _fmt(v: float) -> str:
    return f"{v:g}"


def _ratio_nodes(table: pd.DataFrame, obstacle: str, alpha: float, reference: str) -> list[tuple]:
    """[(Fr, ln ratio, var ln, n)] of the obstacle against the reference at one computed
    alpha_c, at every Fr both were computed at, sorted by Fr."""
    o = table[(table["obstacle"].astype(str) == obstacle)
              & np.isclose(table["alpha_c"].astype(float), alpha, atol=_EPS, rtol=0)]
    r = table[(table["obstacle"].astype(str) == reference)
              & np.isclose(table["alpha_c"].astype(float), alpha, atol=_EPS, rtol=0)]
    out = []
    for ro in o.itertuples():
        match = r[np.isclose(r["Fr"].astype(float), float(ro.Fr), rtol=1e-9, atol=0)]
        if match.empty:
            continue
        rr = match.iloc[0]
        var = 0.0
        for n, sd, cd in ((ro.n_seeds, ro.Cd_sd, ro.Cd), (rr["n_seeds"], rr["Cd_sd"], rr["Cd"])):
            n, sd, cd = int(n), float(sd), float(cd)
            var += (sd / cd) ** 2 / n if n > 1 and math.isfinite(sd) else math.nan
        out.append((float(ro.Fr), math.log(float(ro.Cd) / float(rr["Cd"])), var,
                    min(int(ro.n_seeds), int(rr["n_seeds"]))))
    return sorted(out)


def ratio_fr_check(table: pd.DataFrame, reference: str = "r44") -> pd.DataFrame:
    """Each inner measured Fr of every obstacle's ratio left out and predicted from its
    two neighbours (ln ratio linear in ln Fr), at every alpha_c: columns obstacle,
    alpha_c, Fr, ratio, ratio_pred, ln_err (empty while no ratio is measured at 3 Fr)."""
    rows = []
    for obst in sorted(set(table["obstacle"].astype(str)) - {reference}):
        for a in sorted(set(table.loc[table["obstacle"].astype(str) == obst, "alpha_c"].astype(float))):
            nodes = _ratio_nodes(table, obst, a, reference)
            for k in range(1, len(nodes) - 1):
                (f0, y0, _, _), (f, y, _, _), (f1, y1, _, _) = nodes[k - 1], nodes[k], nodes[k + 1]
                w = math.log(f / f0) / math.log(f1 / f0)
                yp = (1 - w) * y0 + w * y1
                rows.append({"obstacle": obst, "alpha_c": a, "Fr": f, "ratio": math.exp(y),
                             "ratio_pred": math.exp(yp), "ln_err": yp - y})
    return pd.DataFrame(rows, columns=["obstacle", "alpha_c", "Fr", "ratio", "ratio_pred", "ln_err"])


def ratio_alpha_check(table: pd.DataFrame, reference: str = "r44") -> pd.DataFrame:
    """Each inner computed alpha_c of every obstacle's ratio left out and predicted
    from its two neighbours (ln ratio linear in alpha_c), at every Fr the three were
    measured at: columns obstacle, Fr, alpha_c, ratio, ratio_pred, ln_err."""
    rows = []
    for obst in sorted(set(table["obstacle"].astype(str)) - {reference}):
        alphas = sorted(set(table.loc[table["obstacle"].astype(str) == obst, "alpha_c"].astype(float)))
        at = {a: {f: y for f, y, _, _ in _ratio_nodes(table, obst, a, reference)} for a in alphas}
        for k in range(1, len(alphas) - 1):
            a0, a, a1 = alphas[k - 1], alphas[k], alphas[k + 1]
            for fr in sorted(set(at[a0]) & set(at[a]) & set(at[a1])):
                w = (a - a0) / (a1 - a0)
                yp = (1 - w) * at[a0][fr] + w * at[a1][fr]
                rows.append({"obstacle": obst, "Fr": fr, "alpha_c": a, "ratio": math.exp(at[a][fr]),
                             "ratio_pred": math.exp(yp), "ln_err": yp - at[a][fr]})
    return pd.DataFrame(rows, columns=["obstacle", "Fr", "alpha_c", "ratio", "ratio_pred", "ln_err"])


def _ratio_at_Fr(nodes: list[tuple], Fr: float | None, sd_loo: float) -> dict:
    """ln ratio, var, n, the Fr it stands for and the rule's text at Fr from one
    alpha_c's nodes; ``outside`` (lo, hi) of the measured Fr when Fr is not in them;
    ``firm``: the value is a measured one at this very Fr or the Fr rule between two,
    not the nearest measured one taken within :data:`FR_MATCH_REL` (so a ratio
    answered from firm nodes is continuous in Fr)."""
    frs = [n[0] for n in nodes]
    if Fr is None:
        Fr = frs[0]
    near = min(nodes, key=lambda n: abs(math.log(Fr / n[0])))
    if abs(Fr / near[0] - 1) <= 1e-9:
        return {"y": near[1], "var": near[2], "n": near[3], "Fr": near[0], "outside": None, "firm": True,
                "text": f"measured at Fr {_fmt(near[0])}"}
    if len(nodes) >= 2 and frs[0] < Fr < frs[-1]:
        k = max(i for i, f in enumerate(frs) if f < Fr)
        (f0, y0, v0, n0), (f1, y1, v1, n1) = nodes[k], nodes[k + 1]
        u = math.log(Fr / f0) / math.log(f1 / f0)
        sd = (1 - u) * math.sqrt(v0) + u * math.sqrt(v1)
        interp = sd_loo * 4 * u * (1 - u) if math.isfinite(sd_loo) else 0.0
        return {"y": (1 - u) * y0 + u * y1, "var": sd ** 2 + interp ** 2, "n": min(n0, n1), "Fr": Fr,
                "outside": None, "firm": True,
                "text": (f"ln ratio linear in ln Fr between the measured Fr {_fmt(f0)} and {_fmt(f1)} (u {u:.3g}; "
                         f"the rule's error left one out {sd_loo:.3g} in ln x 4u(1-u))")}
    if abs(Fr / near[0] - 1) <= FR_MATCH_REL:
        return {"y": near[1], "var": near[2], "n": near[3], "Fr": near[0], "outside": None, "firm": False,
                "text": f"measured at Fr {_fmt(near[0])}"}
    return {"y": near[1], "var": near[2], "n": near[3], "Fr": near[0], "outside": (frs[0], frs[-1]),
            "firm": False,
            "text": f"measured at Fr {', '.join(_fmt(f) for f in frs)} only: the nearest, {_fmt(near[0])}"}


def _skipped_offset(table: pd.DataFrame, obstacle: str, reference: str, alpha_c: float,
                    outer: tuple, skipped: list, Fr: float, sd_loo: float) -> tuple:
    """(offset in ln, weight v, variance of the linear rule over the measured nodes,
    (alpha, Fr, delta) of the nearest skipped node) for the ratio bridged between the
    computed alpha_c ``outer`` = ((lo, ln-ratio var at Fr), (hi, var)) over ``skipped``
    computed alpha_c not measured at ``Fr`` (module docstring): each skipped alpha_c's
    measured ratio at its nearest measured Fr, less the bridge's value there, times its
    Fr taper v, linear in alpha_c between lo, the skipped and hi; the variance is that
    of the alpha_c-linear rule had the skipped been measured at Fr (their measured
    variances), to be mixed with the bridge's by v."""
    (lo, var_lo), (hi, var_hi) = outer
    lo_nodes = _ratio_nodes(table, obstacle, lo, reference)
    hi_nodes = _ratio_nodes(table, obstacle, hi, reference)
    outer_fr = sorted({n[0] for n in lo_nodes} & {n[0] for n in hi_nodes})
    d0 = math.log1p(FR_MATCH_REL)
    xs, ds, sds, info = [lo], [0.0], [math.sqrt(var_lo)], []
    for a in skipped:
        nodes = _ratio_nodes(table, obstacle, a, reference)
        if not nodes:
            continue
        m = min(nodes, key=lambda n: abs(math.log(Fr / n[0])))
        wa = (a - lo) / (hi - lo)
        y_bridge = ((1 - wa) * _ratio_at_Fr(lo_nodes, m[0], sd_loo)["y"]
                    + wa * _ratio_at_Fr(hi_nodes, m[0], sd_loo)["y"])
        delta = m[1] - y_bridge
        d = abs(math.log(Fr / m[0]))
        # the outer alpha_c's next measured Fr on the asked Fr's side: there v is 0
        D = min((abs(math.log(f / m[0])) for f in outer_fr
                 if abs(math.log(f / m[0])) > d0 and (f - m[0]) * (Fr - m[0]) > 0), default=0.0)
        v = max(0.0, 1.0 - d / D) if D > 0 else float(d <= d0)
        xs.append(a), ds.append(v * delta), sds.append(math.sqrt(m[2]))
        info.append((abs(a - alpha_c), (a, m[0], delta, v)))
    xs.append(hi), ds.append(0.0), sds.append(math.sqrt(var_hi))
    if not info:
        return 0.0, 0.0, 0.0, None
    near = min(info)[1]
    return float(np.interp(alpha_c, xs, ds)), near[3], float(np.interp(alpha_c, xs, sds)) ** 2, near[:3]


def shape_ratio(table: pd.DataFrame, obstacle: str, alpha_c: float, reference: str = "r44",
                Fr: float | None = None) -> dict:
    """{ratio, sd_ln, dof, Fr, Fr_measured, outside, alpha_nodes, text}: the obstacle's Cd
    over the reference's at (Fr, alpha_c) by the module docstring's rules (Fr None: at
    the lowest measured Fr). ``Fr`` is the Fr the ratio stands for, ``Fr_measured`` the
    Fr it was measured at, ``outside`` the measured (lo, hi) when Fr is outside them
    (the nearest measured ratio then). OutOfDomain when the table has no such obstacle
    or alpha_c is outside its computed ones."""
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
    check = ratio_fr_check(table, reference)
    sd_loo = float(np.sqrt(np.mean(check["ln_err"] ** 2))) if len(check) else math.nan

    def node(a):
        nodes = _ratio_nodes(table, obstacle, a, reference)
        if not nodes:
            raise OutOfDomain(f"{obstacle} and {reference} were computed at no common Fr at alpha_c {_fmt(a)}")
        return _ratio_at_Fr(nodes, Fr, sd_loo)

    exact = alphas[np.abs(alphas - alpha_c) <= _EPS]
    exact_a = float(exact[0]) if exact.size else None
    at = {float(a): node(a) for a in alphas}
    def around(key):
        """the computed alpha_c on either side of alpha_c whose ratio at Fr passes ``key``"""
        ok = [a for a, r in at.items() if key(r)]
        return (max((a for a in ok if a < alpha_c - _EPS), default=None),
                min((a for a in ok if a > alpha_c + _EPS), default=None))

    firm_lo, firm_hi = around(lambda r: r["firm"])                  # measured at, or between two, at Fr
    cov_lo, cov_hi = around(lambda r: r["outside"] is None)         # or within FR_MATCH_REL of one
    can_firm = firm_lo is not None and firm_hi is not None
    can_skip = cov_lo is not None and cov_hi is not None
    if exact_a is not None and (at[exact_a]["firm"] or not can_skip
                                or (at[exact_a]["outside"] is None and not can_firm)):
        r = at[exact_a]
        y, var, n = r["y"], r["var"], r["n"]
        nodes, text = [exact_a], f"computed at alpha_c {_fmt(exact_a)}; {r['text']}"
    else:
        lo = float(alphas[alphas < alpha_c - _EPS].max())
        hi = float(alphas[alphas > alpha_c + _EPS].min())
        skip, sd_alpha = "", math.nan
        # a computed alpha_c at or next to alpha_c was not measured at this Fr (or only near it,
        # while its neighbours were at or between two): bridged between those neighbours
        bridge = ((firm_lo, firm_hi) if can_firm and (exact_a is not None or not at[lo]["firm"]
                                                     or not at[hi]["firm"]) else
                  (cov_lo, cov_hi) if can_skip and (exact_a is not None or at[lo]["outside"]
                                                    or at[hi]["outside"]) else None)
        if bridge:
            skipped = [float(a) for a in alphas if bridge[0] < a < bridge[1]]
            lo, hi = bridge
            check = ratio_alpha_check(table, reference)
            sd_alpha = float(np.sqrt(np.mean(check["ln_err"] ** 2))) if len(check) else math.nan
            skip = (f"the ratio at alpha_c {', '.join(_fmt(a) for a in skipped)} was not measured at this Fr: "
                    f"between the computed {_fmt(lo)} and {_fmt(hi)}, which were, with that rule's error left "
                    f"one out {sd_alpha:.3g} in ln x 4w(1-w); ")
        r, r1 = at[lo], at[hi]
        w = (alpha_c - lo) / (hi - lo)
        y = (1 - w) * r["y"] + w * r1["y"]
        var = ((1 - w) * math.sqrt(r["var"]) + w * math.sqrt(r1["var"])) ** 2     # fully correlated, as the atlas' rule
        if skip:
            var += (sd_alpha * 4 * w * (1 - w)) ** 2 if math.isfinite(sd_alpha) else math.inf
            dy, v, var_lin, near = _skipped_offset(table, obstacle, reference, alpha_c,
                                                   ((lo, r["var"]), (hi, r1["var"])), skipped,
                                                   float(Fr if Fr is not None else r["Fr"]), sd_loo)
            if v > 0:
                y += dy
                var = (1 - v) * var + v * var_lin
                skip += (f"the measured ratio at alpha_c {_fmt(near[0])}, Fr {_fmt(near[1])} adds its offset "
                         f"{near[2]:+.3g} in ln from that rule, weight {v:.3g} at this Fr; ")
        n, nodes = min(r["n"], r1["n"]), [lo, hi]
        if r1["outside"] and not r["outside"]:
            r = r1
        text = (f"{skip}ln ratio linear in alpha_c between the computed {_fmt(lo)} and {_fmt(hi)} "
                f"(weight {w:.3g}); {r['text']}")
    fr_used = r["Fr"] if r["outside"] is None else float(Fr if Fr is not None else r["Fr"])
    return {"ratio": math.exp(y), "sd_ln": math.sqrt(var) if math.isfinite(var) else math.nan,
            "dof": max(n - 1, 1), "Fr": fr_used, "Fr_measured": r["Fr"], "outside": r["outside"],
            "alpha_nodes": nodes, "text": text}


def predict_obstacle(fits: pd.DataFrame, table: pd.DataFrame, Fr: float, alpha_c: float, obstacle: str,
                     level: float = 0.95, extra_rel_sd: float = 0.0, reference: str = "r44",
                     points: pd.DataFrame | None = None) -> dict:
    """Cd at (Fr, alpha_c) for an obstacle of the parametric studies, with its
    interval (see the module docstring); the keys of :func:`predict` plus
    ``shape_ratio``, ``shape_ratio_sd_ln``, ``shape_ratio_Fr`` (the Fr it stands for:
    measured, or between two measured), ``Fr_assumption`` and ``ratio_outside`` (None
    inside the measured Fr; outside, the nearest measured ratio is used, the note says
    so and ``ratio_outside`` is the domain number {number: "Fr_ratio", value, lo, hi,
    factor} that the look-up refuses, or widens under --extrapolate) and ``geometry``
    (the obstacle's row of the table: width, height, shape, S_o rule). ``points``: as
    :func:`predict`'s (the reference obstacle's computed points)."""
    sr = shape_ratio(table, obstacle, float(alpha_c), reference, Fr=float(Fr))
    p = predict(fits, Fr, alpha_c, reference, level=level, extra_rel_sd=extra_rel_sd, points=points)
    half = math.log(p["hi"] / p["Cd"])
    q = stats.t.ppf(0.5 + level / 2, sr["dof"]) * sr["sd_ln"] if math.isfinite(sr["sd_ln"]) else math.inf
    half_o = math.hypot(half, q)
    cd = p["Cd"] * sr["ratio"]
    assumption, outside = None, None
    if sr["outside"] is not None:
        lo, hi = sr["outside"]
        edge = lo if float(Fr) < lo else hi
        where = f"Fr {_fmt(lo)}" if lo == hi else f"{_fmt(lo)} <= Fr <= {_fmt(hi)}"
        assumption = (f"the shape ratio was measured at {where} only: the one at Fr "
                      f"{sr['Fr_measured']:g} is used at Fr {float(Fr):.4g}, not a measured value")
        # a number outside the computed domain, for the look-up's domain check (refused or widened)
        outside = {"number": "Fr_ratio", "value": float(Fr), "lo": lo, "hi": hi,
                   "factor": float(Fr) / edge}
    row = table[table["obstacle"].astype(str) == obstacle].iloc[0]
    geom = {k: (None if pd.isna(row.get(k)) else row.get(k)) for k in
            ("shape", "width_m", "height_m", "apex_deg", "curvature", "friction_deg", "area_rule")}
    out = dict(p)
    out.update({"Cd": cd, "lo": cd * math.exp(-half_o), "hi": cd * math.exp(half_o), "obstacle": obstacle,
                "a": p["a"] * sr["ratio"], "shape_ratio": sr["ratio"], "shape_ratio_sd_ln": sr["sd_ln"],
                "shape_ratio_Fr": sr["Fr_measured"], "Fr_assumption": assumption, "ratio_outside": outside,
                "geometry": geom,
                "interpolation": (f"{reference}'s atlas Cd x the shape ratio {sr['ratio']:.4g} "
                                  f"(parametric studies, {sr['text']}; its sd "
                                  f"{sr['sd_ln']:.3g} in ln added in quadrature); {p['interpolation']}")})
    return out
