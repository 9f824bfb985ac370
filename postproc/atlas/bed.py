"""The slow drag's Cd on another bed depth than the atlas' own: the atlas' Cd
times the bed ratio the bed study measured (``data/slow_drag_bed.csv``,
``make slow-drag-bed``).

The atlas' slow drag runs on the reference's bed (h_e about 3 cm on the 4 cm
obstacle: h_o / h_e about 1.33). The bed study drags the same obstacle through
beds of other depths (h_o / h_e 0.76 to 2) at two Fr and two alpha_c, 3 seeds
each, the reference's bed among them (its rows are the atlas' own runs).

ratio(x; Fr, alpha_c) = Cd(bed x) / Cd(reference bed), x = h_o / h_e, both seed
means of the study at the same Fr and alpha_c, Cd on the area the answer is
asked on (``Cd``: S_o = l_o min(h_o, h_e); ``Cd_S_max``: l_o max(h_o, h_e)). Its
sd in ln is that of the two seed means, sqrt(sd_b^2 / (n_b Cd_b^2) + sd_r^2 /
(n_r Cd_r^2)), added in quadrature (with the t quantile of the fewer seeds) to
the atlas' own interval in ln Cd, as the obstacles' shape ratios are
(:mod:`postproc.atlas.obstacles`). The reference's rows are the atlas' own runs,
so at the reference's depth the ratio is 1 with no sd of its own; elsewhere
the reference's sd is counted twice, in the atlas' interval and in the ratio's
(an interval a little wide, never narrow).

* x: at a computed depth (within :data:`BED_MATCH_REL`), its ratio; between two,
  ln ratio linear in ln x, with, in quadrature, the rule's own error
  ``sd_loo 4w(1 - w)`` (sd_loo: the rms ln error of the same rule on the
  study, each inner depth left out and predicted from its neighbours, at every
  Fr and alpha_c: :func:`bed_depth_check`). Cd is not monotonic in the depth
  (lowest near h_o / h_e = 1, where the bed's top meets the obstacle's), so
  sd_loo is large: the interval says so. Past the computed depths the edge's
  ratio is used; the look-up's domain check refuses that depth (or widens
  under --extrapolate).
* Fr and alpha_c: the study measured two of each, so neither rule can be
  checked by leaving one out. Between them ln ratio is bilinear in (ln Fr,
  alpha_c), and each rule's error is taken as half the change of ln ratio
  across its span, times 4u(1 - u) (0 at a measured value, half the change
  midway): an assumption, said with the answer. Outside the measured Fr the
  nearest measured Fr's ratio is used and the Fr is returned as outside
  (``outside``), which the look-up refuses, or widens under --extrapolate;
  alpha_c is never carried past the measured ones.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import stats

from .obstacles import FR_MATCH_REL
from .table import OutOfDomain

__all__ = ["BED_MATCH_REL", "bed_depths", "bed_depth_check", "bed_ratio", "apply_bed_ratio"]

#: |x / computed x - 1| within this: the computed depth (x = h_o / h_e)
BED_MATCH_REL = 0.01
_EPS = 1e-9
#: the Cd column of each area convention (postproc.atlas.predict.area_convention_factor)
_CD_COLUMN = {"min": ("Cd", "Cd_sd"), "max": ("Cd_S_max", "Cd_S_max_sd")}


def _reference_rows(table: pd.DataFrame) -> pd.Series:
    """The rows of the reference's bed: those made of the atlas' own runs."""
    return table["runs"].astype(str).str.split(";").apply(lambda rs: all(r.startswith("atlas_") for r in rs))


def bed_depths(table: pd.DataFrame) -> tuple[np.ndarray, float]:
    """(the computed x = h_o / h_e, sorted; the reference's x)."""
    ref = table.loc[_reference_rows(table), "h_o_over_h_e"].astype(float)
    if ref.empty:
        raise OutOfDomain("the bed study's table has no row of the reference's bed (the atlas' runs)")
    return np.unique(table["h_o_over_h_e"].astype(float).round(6)), float(ref.median())


def _nodes(table: pd.DataFrame, Fr: float, alpha: float, area: str) -> list[tuple[float, float, float, int]]:
    """[(x, ln ratio, var ln ratio, n)] at one measured (Fr, alpha_c), sorted by x."""
    cd, sd = _CD_COLUMN[area]
    at = table[np.isclose(table["Fr"].astype(float), Fr, rtol=1e-9, atol=0)
               & np.isclose(table["alpha_c"].astype(float), alpha, rtol=0, atol=_EPS)]
    ref = at[_reference_rows(at)]
    if len(ref) != 1:
        raise OutOfDomain(f"the bed study has {len(ref)} reference-bed rows at Fr {Fr:g}, alpha_c {alpha:g}")
    r = ref.iloc[0]
    out = []
    for row in at.itertuples():
        is_ref = row.Index == ref.index[0]
        n_b, n_r = int(row.n_seeds), int(r["n_seeds"])
        var = 0.0 if is_ref else sum((float(s) / float(c)) ** 2 / n for n, s, c in
                                     ((n_b, getattr(row, sd), getattr(row, cd)), (n_r, r[sd], r[cd])))
        out.append((float(row.h_o_over_h_e), math.log(float(getattr(row, cd)) / float(r[cd])), var,
                    min(n_b, n_r)))
    return sorted(out)


def _between(nodes, x: float):
    """(ln ratio, seed var, w, the two x) of the depth rule at x, or at a computed x (w 0)."""
    xs = [n[0] for n in nodes]
    x = min(max(x, xs[0]), xs[-1])       # past the computed depths: the edge's (the domain check says so)
    for n in nodes:
        if abs(x / n[0] - 1) <= BED_MATCH_REL:
            return n[1], n[2], 0.0, (n[0], n[0])
    i = int(np.searchsorted(xs, x))
    a, b = nodes[i - 1], nodes[i]
    w = math.log(x / a[0]) / math.log(b[0] / a[0])
    return (1 - w) * a[1] + w * b[1], (1 - w) * a[2] + w * b[2], w, (a[0], b[0])


def bed_depth_check(table: pd.DataFrame, area: str = "min") -> pd.DataFrame:
    """Each inner computed depth left out and predicted from its two neighbours (ln
    ratio linear in ln x), at every measured (Fr, alpha_c): columns Fr, alpha_c,
    h_o_over_h_e, ratio, ratio_pred, ln_err."""
    rows = []
    for (fr, alpha), _ in table.groupby(["Fr", "alpha_c"]):
        nodes = _nodes(table, float(fr), float(alpha), area)
        for i in range(1, len(nodes) - 1):
            a, x, b = nodes[i - 1], nodes[i], nodes[i + 1]
            w = math.log(x[0] / a[0]) / math.log(b[0] / a[0])
            pred = (1 - w) * a[1] + w * b[1]
            rows.append({"Fr": float(fr), "alpha_c": float(alpha), "h_o_over_h_e": x[0],
                         "ratio": math.exp(x[1]), "ratio_pred": math.exp(pred), "ln_err": pred - x[1]})
    return pd.DataFrame(rows, columns=["Fr", "alpha_c", "h_o_over_h_e", "ratio", "ratio_pred", "ln_err"])


def _span(values: np.ndarray, v: float, name: str, carry: bool) -> tuple[float, float, float, bool]:
    """(lower, upper, u, outside) of a measured axis at v: u the weight of the upper
    (in ln for Fr), outside when v is past the measured values (carry: the nearest one
    is used, and within FR_MATCH_REL of it v counts as that one; otherwise OutOfDomain)."""
    lo, hi = float(values.min()), float(values.max())
    if v < lo * (1 - _EPS) - _EPS or v > hi * (1 + _EPS) + _EPS:
        if not carry:
            raise OutOfDomain(f"{name} = {v:g} is outside the bed study's {lo:g} .. {hi:g}")
        edge = lo if v < lo else hi
        return edge, edge, 0.0, abs(v / edge - 1) > FR_MATCH_REL
    i = int(np.searchsorted(values, v))
    if i < len(values) and abs(values[i] - v) <= _EPS * max(1.0, v):
        return float(values[i]), float(values[i]), 0.0, False
    a, b = float(values[i - 1]), float(values[i])
    u = math.log(v / a) / math.log(b / a) if name == "Fr" else (v - a) / (b - a)
    return a, b, u, False


def bed_ratio(table: pd.DataFrame, x: float, Fr: float, alpha_c: float, area: str = "min") -> dict:
    """The bed ratio at x = h_o / h_e, Fr, alpha_c (the module docstring's rules):
    {ratio, sd_ln, dof, sd_loo, outside (None, or the Fr's domain number {number: Fr_bed,
    value, lo, hi, factor}), text}. OutOfDomain outside the computed depths or alpha_c."""
    if area not in _CD_COLUMN:
        raise ValueError(f"area = {area!r}: allowed 'min', 'max'")
    frs = np.unique(table["Fr"].astype(float))
    alphas = np.unique(table["alpha_c"].astype(float))
    f0, f1, u, fr_out = _span(frs, float(Fr), "Fr", carry=True)
    a0, a1, v, _ = _span(alphas, float(alpha_c), "alpha_c", carry=False)
    loo = bed_depth_check(table, area)
    sd_loo = float(np.sqrt(np.mean(loo["ln_err"] ** 2))) if len(loo) else math.nan
    corner = {}
    for f in {f0, f1}:
        for a in {a0, a1}:
            nodes = _nodes(table, f, a, area)
            y, var, w, pair = _between(nodes, float(x))
            corner[f, a] = (y, var + (sd_loo * 4 * w * (1 - w)) ** 2, pair, min(n[3] for n in nodes))
    wts: dict[tuple[float, float], float] = {}
    for k, wt in (((f0, a0), (1 - u) * (1 - v)), ((f1, a0), u * (1 - v)), ((f0, a1), (1 - u) * v),
                  ((f1, a1), u * v)):
        wts[k] = wts.get(k, 0.0) + wt          # a measured Fr or alpha_c: one corner takes both weights
    y = var = 0.0
    for k, wt in wts.items():
        y += wt * corner[k][0]
        var += wt * corner[k][1]
    # the Fr and alpha_c rules' own error: half the change across the span, times 4u(1 - u)
    d_fr = (1 - v) * abs(corner[f1, a0][0] - corner[f0, a0][0]) + v * abs(corner[f1, a1][0] - corner[f0, a1][0])
    d_al = (1 - u) * abs(corner[f0, a1][0] - corner[f0, a0][0]) + u * abs(corner[f1, a1][0] - corner[f1, a0][0])
    var += (2 * u * (1 - u) * d_fr) ** 2 + (2 * v * (1 - v) * d_al) ** 2
    pair = corner[f0, a0][2]
    where = (f"at the computed h_o / h_e {pair[0]:.3g}" if pair[0] == pair[1] else
             f"ln ratio linear in ln(h_o / h_e) between the computed {pair[0]:.3g} and {pair[1]:.3g}, "
             f"its rule's error sd_loo {sd_loo:.3g} x 4w(1 - w) in quadrature")
    fr_text = (f"measured at Fr {f0:g}" if f0 == f1 else
               f"ln ratio linear in ln Fr between the measured {f0:g} and {f1:g} (weight {u:.3g})")
    al_text = (f"alpha_c {a0:g}" if a0 == a1 else
               f"linear in alpha_c between the measured {a0:g} and {a1:g} (weight {v:.3g})")
    text = f"{where}; {fr_text}, {al_text}"
    if f0 != f1 or a0 != a1:
        text += ("; between two measured Fr or alpha_c the rule's error is taken as half the ratio's change "
                 "across them times 4u(1 - u) (an assumption: no third value was measured to check it)")
    outside = None
    if fr_out:
        outside = {"number": "Fr_bed", "value": float(Fr), "lo": float(frs.min()), "hi": float(frs.max()),
                   "factor": float(Fr) / f0}
        text += f"; Fr {float(Fr):.4g} is outside the bed study's Fr: its ratio at Fr {f0:g} is used"
    return {"ratio": math.exp(y), "sd_ln": math.sqrt(var), "dof": max(min(c[3] for c in corner.values()) - 1, 1),
            "sd_loo": sd_loo, "outside": outside, "text": text}


def apply_bed_ratio(p: dict, table: pd.DataFrame, x: float, area: str = "min", level: float = 0.95) -> dict:
    """The atlas' slow-drag answer ``p`` (its Cd on ``area``'s S_o at the reference's
    bed) moved to the bed x = h_o / h_e: Cd times the ratio, the two intervals' ln
    half-widths added in quadrature; keys ``bed_ratio``, ``bed_ratio_sd_ln``,
    ``h_o_over_h_e``, ``bed_outside`` (the Fr outside the study's, or None) added and
    the interpolation text extended."""
    br = bed_ratio(table, x, float(p["Fr"]), float(p["alpha_c"]), area)
    cd = float(p["Cd"])
    q = float(stats.t.ppf(0.5 + level / 2, br["dof"])) * br["sd_ln"]
    lo, hi = math.hypot(math.log(cd / p["lo"]), q), math.hypot(math.log(p["hi"] / cd), q)
    out = dict(p)
    k = br["ratio"]
    out.update(Cd=cd * k, lo=cd * k * math.exp(-lo), hi=cd * k * math.exp(hi), a=p["a"] * k,
               bed_ratio=k, bed_ratio_sd_ln=br["sd_ln"], h_o_over_h_e=float(x), bed_outside=br["outside"],
               interpolation=(f"the atlas' slow drag on its bed times the bed ratio {k:.4g} at h_o / h_e "
                              f"{float(x):.3g} (the bed study, data/slow_drag_bed.csv: {br['text']}; its sd "
                              f"{br['sd_ln']:.3g} in ln added in quadrature); {p['interpolation']}"))
    return out
