"""A user's obstacle size mapped onto the computed ones (the parametric width and
height studies), never onto the reference obstacle's Cd on another area.

The studies vary one size of the flat screen at a time, the other kept at the
reference's (r44, 4 x 4 cm): ``width`` (l_o 2-10 cm at h_o 4 cm) and ``height``
(h_o 2-12 cm at l_o 4 cm). A size (l_o, h_o) is

* a computed obstacle when both sizes match one (within :data:`SIZE_MATCH_REL`):
  that obstacle, as ``cd --obstacle NAME``;
* inside one study's series (the other size the reference's): an obstacle made
  between the two computed sizes around it, its Cd at each (alpha_c, Fr) computed at both
  ``exp((1 - w) ln Cd_a + w ln Cd_b)`` with w the position in ln size, its
  relative seed sd mixed the same way (fully correlated) and, in quadrature,
  the rule's own error ``sd_loo 4 w (1 - w)`` (sd_loo: the rms ln error of the
  same rule on the series, each inner size left out and predicted from its
  neighbours, over every alpha_c);
* anything else (both sizes off the reference's, outside a series): refused
  (OutOfDomain), naming the sizes computed.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .predict import _fmt
from .table import OutOfDomain

__all__ = ["SIZE_MATCH_REL", "STUDIES", "obstacle_for_size", "series", "series_loo"]

#: |size / computed size - 1| within this: the computed obstacle
SIZE_MATCH_REL = 0.01
#: study -> (the size it varies, the size kept at the reference's)
STUDIES = {"width": ("width_m", "height_m"), "height": ("height_m", "width_m")}


def _same(a: float, b: float) -> bool:
    return abs(a / b - 1) <= SIZE_MATCH_REL


def series(table: pd.DataFrame, study: str, reference: str = "r44") -> pd.DataFrame:
    """The flat screens of ``study`` whose other size is the reference's, with the
    reference itself: columns obstacle, size_m, alpha_c, Cd, Cd_sd, n_seeds, Fr;
    sorted by size, alpha_c."""
    vary, keep = STUDIES[study]
    ref = table[table["obstacle"].astype(str) == reference]
    if ref.empty:
        raise OutOfDomain(f"the parametric studies have no {reference} (the reference obstacle)")
    keep_m = float(ref[keep].iloc[0])
    in_study = table["studies"].astype(str).str.split(";").apply(lambda s: study in s)
    rows = table[(in_study | (table["obstacle"].astype(str) == reference))
                 & (table["shape"].astype(str) == "flat")
                 & np.isclose(table[keep].astype(float), keep_m, rtol=SIZE_MATCH_REL, atol=0)]
    out = rows.rename(columns={vary: "size_m"})[["obstacle", "size_m", "alpha_c", "Cd", "Cd_sd", "n_seeds", "Fr"]]
    return out.sort_values(["size_m", "alpha_c"], ignore_index=True)


def _between(s: pd.DataFrame, size_m: float) -> tuple[pd.Series, pd.Series, float]:
    sizes = np.unique(s["size_m"].to_numpy(float))
    lo, hi = sizes[sizes < size_m].max(), sizes[sizes > size_m].min()
    w = (math.log(size_m) - math.log(lo)) / (math.log(hi) - math.log(lo))
    return lo, hi, float(w)


#: what a size's Cd is computed at: the rule mixes two sizes computed at the same of these
_POINT = ["alpha_c", "Fr"]


def _mixed(s: pd.DataFrame, lo: float, hi: float, w: float) -> pd.DataFrame:
    """Per (alpha_c, Fr) computed at both sizes: ln Cd and the relative sd mixed at w."""
    a = s[s["size_m"] == lo].set_index(_POINT)
    b = s[s["size_m"] == hi].set_index(_POINT)
    rows = []
    for al, fr in sorted(set(a.index) & set(b.index)):
        ra, rb = a.loc[(al, fr)], b.loc[(al, fr)]
        cd = math.exp((1 - w) * math.log(ra["Cd"]) + w * math.log(rb["Cd"]))
        rel = (1 - w) * ra["Cd_sd"] / ra["Cd"] + w * rb["Cd_sd"] / rb["Cd"]
        rows.append({"alpha_c": float(al), "Fr": float(fr), "Cd": cd, "rel_sd": float(rel),
                     "n_seeds": int(min(ra["n_seeds"], rb["n_seeds"]))})
    return pd.DataFrame(rows, columns=[*_POINT, "Cd", "rel_sd", "n_seeds"])


def series_loo(s: pd.DataFrame) -> pd.DataFrame:
    """Each inner size of a series left out and predicted by the rule from its two
    neighbours, at every (alpha_c, Fr) the three were computed at: columns obstacle,
    size_m, alpha_c, Fr, Cd, Cd_pred, ln_err."""
    sizes = np.unique(s["size_m"].to_numpy(float))
    rows = []
    for i in range(1, sizes.size - 1):
        rest = s[s["size_m"] != sizes[i]]
        lo, hi, w = _between(rest, float(sizes[i]))
        pred = _mixed(rest, lo, hi, w).set_index(_POINT)
        for r in s[s["size_m"] == sizes[i]].itertuples():
            if (r.alpha_c, r.Fr) in pred.index:
                y = math.log(pred.loc[(r.alpha_c, r.Fr), "Cd"])
                rows.append({"obstacle": r.obstacle, "size_m": float(sizes[i]), "alpha_c": float(r.alpha_c),
                             "Fr": float(r.Fr), "Cd": float(r.Cd), "Cd_pred": math.exp(y),
                             "ln_err": y - math.log(r.Cd)})
    return pd.DataFrame(rows, columns=["obstacle", "size_m", "alpha_c", "Fr", "Cd", "Cd_pred", "ln_err"])


def obstacle_for_size(table: pd.DataFrame, width_m: float, height_m: float,
                      reference: str = "r44") -> dict:
    """{obstacle, table, text, computed}: the obstacle of the studies for a flat
    screen l_o = width_m, h_o = height_m (the module docstring's rule). ``table`` is
    the studies' table, with the obstacle made between two computed sizes added as
    a row (so :func:`postproc.atlas.predict_obstacle` answers for it like for any);
    ``computed`` False for such an obstacle. OutOfDomain when no rule applies."""
    for name, v in (("width_m", width_m), ("height_m", height_m)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be > 0, got {v}")
    flat = table[table["shape"].astype(str) == "flat"]
    hit = flat[np.isclose(flat["width_m"].astype(float), width_m, rtol=SIZE_MATCH_REL, atol=0)
               & np.isclose(flat["height_m"].astype(float), height_m, rtol=SIZE_MATCH_REL, atol=0)]
    names = sorted(set(hit["obstacle"].astype(str)))
    if names:
        # the plain screen first (not a wedge-study flat face of another friction)
        pick = reference if reference in names else next((n for n in names if "_mu" not in n), names[0])
        return {"obstacle": pick, "table": table, "computed": True,
                "text": f"l_o {_fmt(width_m)} m, h_o {_fmt(height_m)} m: the computed obstacle {pick}"}
    ref = table[table["obstacle"].astype(str) == reference].iloc[0]
    w_ref, h_ref = float(ref["width_m"]), float(ref["height_m"])
    if _same(height_m, h_ref):
        study, size = "width", width_m
    elif _same(width_m, w_ref):
        study, size = "height", height_m
    else:
        sizes = ", ".join(f"{r.obstacle} {_fmt(r.width_m)} x {_fmt(r.height_m)}"
                          for r in flat.drop_duplicates("obstacle").itertuples())
        raise OutOfDomain(f"l_o = {_fmt(width_m)} m and h_o = {_fmt(height_m)} m: the studies vary one size at "
                          f"a time from {reference}'s {_fmt(w_ref)} x {_fmt(h_ref)} m, and compute no flat screen "
                          f"of this size (computed l_o x h_o: {sizes})")
    s = series(table, study, reference)
    sizes = np.unique(s["size_m"].to_numpy(float))
    what = "l_o" if study == "width" else "h_o"
    if not sizes[0] < size < sizes[-1]:
        raise OutOfDomain(f"{what} = {_fmt(size)} m is outside the {study} study: {_fmt(sizes[0])} <= {what} <= "
                          f"{_fmt(sizes[-1])} m (computed: {', '.join(_fmt(x) for x in sizes)})")
    lo, hi, w = _between(s, size)
    loo = series_loo(s)
    sd_loo = float(np.sqrt(np.mean(loo["ln_err"] ** 2))) if len(loo) else math.nan
    mixed = _mixed(s, lo, hi, w)
    if mixed.empty:
        raise OutOfDomain(f"{what} = {_fmt(size)} m: no (alpha_c, Fr) computed at both {_fmt(lo)} and {_fmt(hi)} m")
    interp = sd_loo * 4 * w * (1 - w) if math.isfinite(sd_loo) else 0.0
    name = f"{study}_{_fmt(size)}m"
    near = s[s["size_m"] == (lo if w < 0.5 else hi)].iloc[0]
    base = table[table["obstacle"].astype(str) == near["obstacle"]].iloc[0]
    rows = []
    for m in mixed.itertuples():
        # the relative sd of the mean, seeds and rule, as a seed sd: sd / Cd = sqrt(n) x that
        rel_mean = math.hypot(m.rel_sd / math.sqrt(m.n_seeds), interp)
        row = base.to_dict()
        row.update({"obstacle": name, "studies": study, "alpha_c": m.alpha_c, "Fr": m.Fr, "n_seeds": m.n_seeds,
                    "width_m": width_m, "height_m": height_m, "Cd": m.Cd,
                    "Cd_sd": m.Cd * rel_mean * math.sqrt(m.n_seeds),
                    "h_o_over_h_e": float(base["h_o_over_h_e"]) * (height_m / float(base["height_m"])),
                    "runs": ""})
        rows.append(row)
    names = (s[s["size_m"] == lo]["obstacle"].iloc[0], s[s["size_m"] == hi]["obstacle"].iloc[0])
    text = (f"{what} {_fmt(size)} m between the {study} study's computed {names[0]} ({_fmt(lo)} m) and "
            f"{names[1]} ({_fmt(hi)} m): ln Cd linear in ln {what} (weight {w:.3g} on {names[1]}), its error "
            f"left one out {sd_loo:.3g} in ln x 4w(1-w) added")
    return {"obstacle": name, "table": pd.concat([table, pd.DataFrame(rows)], ignore_index=True),
            "computed": False, "text": text}
