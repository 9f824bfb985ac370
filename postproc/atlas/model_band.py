"""The atlas' model-choice band: how much Cd moves under the modelling choices
the reference leaves open, from the cohesive-choices table
(data/cohesive_choices.csv, ``snakemake cohesive_choices``).

The table has one row per (choice, method, Fr, alpha_c): ``rel_change``, the
mean over seeds of Cd_choice / Cd_default - 1 (paired by seed), and
``own_change``, the same against the choice's control where it has one (else
equal to ``rel_change``), each with its sem. Only the choices with ``open``
true count in the band (the others are numerical controls), each by its
``own_change``.

* :func:`band_table`: per measured (method, Fr, alpha_c), the band
  ``band_rel`` = max |own_change| over the open choices (the change against
  the default, or against the choice's control when it has one), the choice that gives
  it, its sign and its noise (that row's sem).
* :func:`band_at`: the band at any (method, Fr, alpha_c), by the rule of its
  docstring (nearest measured Fr in ln Fr, the larger band of the bracketing
  measured alpha_c; alpha_c 0: no band).
* :func:`with_model_band`: the atlas table with the band on each row.
* :func:`band_for_prediction`: the band at a :func:`postproc.atlas.predict`
  answer (any obstacle: the reference's band).
* :func:`widen_interval`: a prediction's interval widened by the band.

The band is a bound, not a standard deviation: it is added linearly in ln Cd to
the interval's half-width, ``ln_half_total = ln_half_seed_and_fit +
ln(1 + band_rel)``, so ``lo / (1 + band_rel)`` and ``hi * (1 + band_rel)``.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..choice_effects import COLUMNS as CHOICE_TABLE_COLUMNS

__all__ = ["CHOICES_COLUMNS", "BAND_COLUMNS", "ATLAS_BAND_COLUMNS", "band_table", "band_at",
           "with_model_band", "band_for_prediction", "widen_interval"]

#: The columns of data/cohesive_choices.csv, in order (postproc.choice_effects writes it).
CHOICES_COLUMNS = tuple(CHOICE_TABLE_COLUMNS)
#: The ones :func:`band_table` reads: a choice counts by its own change (against
#: its control where it has one, else against the default).
_BAND_INPUT_COLUMNS = ("choice", "open", "method", "Fr", "alpha_c", "own_change", "own_change_sem")
#: :func:`band_table`'s columns.
BAND_COLUMNS = ("method", "Fr", "alpha_c", "band_rel", "band_choice", "band_sign",
                "band_rel_noise", "n_choices")
#: The columns :func:`with_model_band` adds to the atlas table.
ATLAS_BAND_COLUMNS = ("model_band_rel", "model_band_choice", "model_band_rule")

_EPS = 1e-9          # tolerance on alpha_c equality and on ln Fr distance ties
_DRY_RULE = ("alpha_c 0: no band (the open choices were measured for the cohesive runs only: "
             "four of the six exist only with adhesion, and the dry atlas agrees with the study)")


def _fmt(v: float) -> str:
    return f"{v:g}"


def _open_flags(col: pd.Series) -> pd.Series:
    """The ``open`` column as booleans (bool, 0/1, or 'true'/'false' text)."""
    if col.dtype == bool:
        return col
    text = col.astype(str).str.strip().str.lower()
    known = {"true": True, "1": True, "1.0": True, "false": False, "0": False, "0.0": False}
    bad = sorted(set(text) - set(known))
    if bad:
        raise ValueError(f"cohesive choices table: column 'open' must be true/false, got {bad}")
    return text.map(known).astype(bool)


def band_table(choices: pd.DataFrame) -> pd.DataFrame:
    """Per measured (method, Fr, alpha_c), over the rows with ``open`` true and a
    finite ``own_change`` (a choice with a control counts by its change against
    the control): ``band_rel`` = max |own_change|, ``band_choice`` the
    choice giving it (ties: the first choice by name), ``band_sign`` (-1, 0, +1:
    the sign of that change), ``band_rel_noise`` (that row's own_change_sem) and
    ``n_choices`` (the open choices measured there). Columns :data:`BAND_COLUMNS`,
    sorted by method, alpha_c, Fr; empty when no open choice is measured.

    Raises ValueError naming a missing column and the table's expected columns."""
    missing = [c for c in _BAND_INPUT_COLUMNS if c not in choices.columns]
    if missing:
        raise ValueError(f"cohesive choices table: column(s) {', '.join(missing)} missing "
                         f"(expected columns: {', '.join(CHOICES_COLUMNS)})")
    df = choices.loc[:, list(_BAND_INPUT_COLUMNS)].rename(
        columns={"own_change": "rel_change", "own_change_sem": "rel_change_sem"})
    df["open"] = _open_flags(df["open"])
    df["Fr"] = df["Fr"].astype(float)
    df["alpha_c"] = df["alpha_c"].astype(float)
    df["rel_change"] = df["rel_change"].astype(float)
    df = df[df["open"] & np.isfinite(df["rel_change"])]
    rows = []
    for (method, fr, alpha), g in df.groupby(["method", "Fr", "alpha_c"], sort=True):
        g = g.assign(abs_rel=g["rel_change"].abs()).sort_values(
            ["abs_rel", "choice"], ascending=[False, True])
        top = g.iloc[0]
        rows.append({"method": method, "Fr": float(fr), "alpha_c": float(alpha),
                     "band_rel": float(top["abs_rel"]), "band_choice": str(top["choice"]),
                     "band_sign": int(np.sign(top["rel_change"])),
                     "band_rel_noise": float(top["rel_change_sem"]),
                     "n_choices": int(g["choice"].nunique())})
    out = pd.DataFrame(rows, columns=list(BAND_COLUMNS))
    return out.sort_values(["method", "alpha_c", "Fr"], ignore_index=True)


def _nearest_Fr(at_alpha: pd.DataFrame, Fr: float) -> pd.Series:
    """The row of ``at_alpha`` (one alpha_c) nearest Fr in ln Fr; ties: the larger band."""
    dist = np.abs(np.log(at_alpha["Fr"].to_numpy(float)) - math.log(Fr))
    near = at_alpha[dist <= dist.min() + _EPS]
    return near.loc[near["band_rel"].idxmax()]


def band_at(bands: pd.DataFrame, method: str, Fr: float, alpha_c: float) -> dict:
    """The model-choice band at (method, Fr, alpha_c) from :func:`band_table`'s rows.

    Rule:

    * alpha_c 0: band 0. The open choices were measured for the cohesive runs only (issue 22's scope):
      four of the six exist only with adhesion (the adhesive states' stiffness
      and limit, the feed's and the bed's adhesion); the state classification
      and the relaxed start also apply dry, where the atlas agrees with the
      study (data/README.md).
    * alpha_c > 0, over the method's measured points only:
      - Fr: at each measured alpha_c, the measured Fr nearest the asked one
        in ln Fr (on a tie, the larger band). Outside the measured Fr this is
        the nearest end, with ``extrapolated_Fr`` True.
      - alpha_c: exactly at a measured alpha_c, that one. Between two
        measured values, the larger of the two bands. Between 0 and the
        smallest measured alpha_c, the smallest's band. Above the largest
        measured alpha_c, the largest's band, with ``extrapolated_alpha``
        True.

    Returns a dict with these keys:

    * ``band_rel``: the band, relative (0.1 = ±10 %).
    * ``band_choice``: the choice that gives it ('' at alpha_c 0).
    * ``Fr_measured_at``, ``alpha_c_measured_at``: where it was measured
      (None at alpha_c 0).
    * ``rule``: a short text of the rule as applied.
    * ``extrapolated_alpha``: True above the largest measured alpha_c.
    * ``extrapolated_Fr``: True outside the method's measured Fr.

    Raises ValueError when the method has no band rows, and when Fr <= 0 or
    alpha_c < 0."""
    Fr, alpha_c = float(Fr), float(alpha_c)
    if not (math.isfinite(alpha_c) and alpha_c >= 0):
        raise ValueError(f"alpha_c must be >= 0, got {alpha_c}")
    if not (math.isfinite(Fr) and Fr > 0):
        raise ValueError(f"Fr must be > 0, got {Fr}")
    if alpha_c <= _EPS:
        return {"band_rel": 0.0, "band_choice": "", "Fr_measured_at": None,
                "alpha_c_measured_at": None, "rule": _DRY_RULE, "extrapolated_alpha": False,
                "extrapolated_Fr": False}
    rows = bands[bands["method"].astype(str) == str(method)]
    if rows.empty:
        known = ", ".join(sorted(map(str, bands["method"].unique()))) or "none"
        raise ValueError(f"method {method!r}: the cohesive choices table has no band rows for it "
                         f"(methods with band rows: {known})")
    alphas = np.unique(rows["alpha_c"].to_numpy(float))
    exact = alphas[np.abs(alphas - alpha_c) <= _EPS]
    extrapolated = False
    if exact.size:
        nodes = [float(exact[0])]
        how = f"at the measured alpha_c {_fmt(nodes[0])}"
    elif alpha_c < alphas[0]:
        nodes = [float(alphas[0])]
        how = (f"alpha_c {_fmt(alpha_c)} between 0 and the smallest measured "
               f"{_fmt(nodes[0])}: its band")
    elif alpha_c > alphas[-1]:
        nodes, extrapolated = [float(alphas[-1])], True
        how = (f"alpha_c {_fmt(alpha_c)} above the largest measured {_fmt(nodes[0])}: "
               "its band, extrapolated")
    else:
        nodes = [float(alphas[alphas < alpha_c].max()), float(alphas[alphas > alpha_c].min())]
        how = (f"alpha_c {_fmt(alpha_c)} between the measured {_fmt(nodes[0])} and "
               f"{_fmt(nodes[1])}: the larger band")
    picks = [_nearest_Fr(rows[np.abs(rows["alpha_c"].to_numpy(float) - a) <= _EPS], Fr)
             for a in nodes]
    best = max(picks, key=lambda r: float(r["band_rel"]))      # first (lower alpha) on a tie
    frs = rows["Fr"].to_numpy(float)
    out_Fr = bool(Fr < frs.min() * (1 - 1e-9) or Fr > frs.max() * (1 + 1e-9))
    rule = (f"{method}: the open choices' max |change| at the measured Fr nearest "
            f"{_fmt(Fr)} in ln Fr ({_fmt(best['Fr'])}{', extrapolated' if out_Fr else ''}); {how}")
    return {"band_rel": float(best["band_rel"]), "band_choice": str(best["band_choice"]),
            "Fr_measured_at": float(best["Fr"]), "alpha_c_measured_at": float(best["alpha_c"]),
            "rule": rule, "extrapolated_alpha": extrapolated, "extrapolated_Fr": out_Fr}


def with_model_band(atlas: pd.DataFrame, bands: pd.DataFrame) -> pd.DataFrame:
    """The atlas table (one row per obstacle, method, alpha_c, Fr) with
    :data:`ATLAS_BAND_COLUMNS` (``model_band_rel``, ``model_band_choice``,
    ``model_band_rule``) from
    :func:`band_at` on each row: 0 and '' at alpha_c 0. A row whose method has
    no band rows gets NaN and '', and its rule says so."""
    out = atlas.copy()
    measured = set(bands["method"].astype(str))
    rel, choice, rule = [], [], []
    for method, fr, alpha in zip(out["method"], out["Fr"], out["alpha_c"]):
        if float(alpha) > _EPS and str(method) not in measured:
            b = {"band_rel": math.nan, "band_choice": "",
                 "rule": f"no band: the cohesive choices table has no band rows for {method}"}
        else:
            b = band_at(bands, method, fr, alpha)
        rel.append(b["band_rel"])
        choice.append(b["band_choice"])
        rule.append(b["rule"])
    for col, values in zip(ATLAS_BAND_COLUMNS, (rel, choice, rule)):
        out[col] = values
    return out


def band_for_prediction(bands: pd.DataFrame, pred: dict, reference: str = "r44") -> dict:
    """:func:`band_at` at a prediction's (method, Fr, alpha_c). A prediction that
    mixes methods ('slow_drag/cannon') gets the larger of their bands. For an
    obstacle other than ``reference``, the rule says that the band is the one
    from the reference's screen of the choices, taken to apply to any
    obstacle."""
    methods = [m for m in str(pred["method"]).split("/") if m]
    found = [band_at(bands, m, pred["Fr"], pred["alpha_c"]) for m in methods]
    band = dict(max(found, key=lambda b: b["band_rel"]))
    if str(pred.get("obstacle", reference)) != reference and pred["alpha_c"] > _EPS:
        band["rule"] += (f"; the band of {reference}'s screen of the choices, taken to apply to "
                         f"any obstacle (here {pred['obstacle']})")
    return band


def widen_interval(pred: dict, band: dict) -> dict:
    """``pred`` (a :func:`postproc.atlas.predict` answer) with its interval
    widened by the band, a bound added linearly in ln Cd to the half-width:
    ``ln(hi / Cd) + ln(1 + band_rel)`` (and the same below). The result keeps
    the seed-and-fit interval as ``lo_seed_fit``/``hi_seed_fit``. It adds
    ``model_band_rel``, ``model_band_choice``, ``model_band_Fr_measured_at``,
    ``model_band_alpha_c_measured_at``, ``model_band_rule`` and
    ``model_band_extrapolated_alpha``."""
    b = float(band["band_rel"])
    if not (math.isfinite(b) and b >= 0):
        raise ValueError(f"band_rel must be >= 0, got {b}")
    out = dict(pred)
    out.update({"lo_seed_fit": pred["lo"], "hi_seed_fit": pred["hi"],
                "lo": pred["lo"] / (1 + b), "hi": pred["hi"] * (1 + b),
                "model_band_rel": b, "model_band_choice": band["band_choice"],
                "model_band_Fr_measured_at": band["Fr_measured_at"],
                "model_band_alpha_c_measured_at": band["alpha_c_measured_at"],
                "model_band_rule": band["rule"],
                "model_band_extrapolated_alpha": bool(band["extrapolated_alpha"])})
    return out
