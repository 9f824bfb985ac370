"""The Cd(Fr, alpha_c) atlas: per-run table -> seed means, power-law fits, predictions.

Definitions (as in :mod:`postproc.dimensionless`)
-------------------------------------------------
* ``Fr = U / sqrt(g h)`` of the *imposed* flow (the sweep's value, column ``Fr``;
  the one measured at D_c is kept as ``Fr_measured``), g = 9.81 m/s^2.
* ``Cd = F / (0.5 rho Phi U^2 S_o)``, F the plateau force (N), S_o the reference
  area whose rule (``area_rule``, e.g. ``"S_o = l_o * min(h_o, h_e)"``) is kept
  with every row: a Cd is only meaningful with its S_o.

Fits
----
``ln Cd = ln a - b ln Fr`` per (obstacle, alpha_c, Fr range) by ordinary least
squares on the *per-seed* points (:func:`postproc.fits.fit_power_law`), so the
residual sd ``s`` includes the scatter between seeds. With ``x = ln Fr``,
``Sxx = sum (x_i - xbar)^2``: ``var(ln a) = s^2 (1/n + xbar^2 / Sxx)``,
``var(b) = s^2 / Sxx`` and, since ``b = -slope``, ``cov(ln a, b) = xbar s^2 / Sxx``.
CIs of a and b: t(n - 2) at 95 %.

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
  :func:`with_alpha_interpolation_error`). With only two computed values the
  rule is linear and has no such estimate (said in ``interpolation``).
"""

from __future__ import annotations

import math
from typing import Iterable, Sequence

import numpy as np
import pandas as pd
from scipy import stats

from .dimensionless import reference_area
from .fits import STUDY_FR_RANGES, fit_power_law

__all__ = [
    "OutOfDomain", "RUN_COLUMNS", "REQUIRED_RUN_COLUMNS", "ATLAS_COLUMNS", "FIT_COLUMNS",
    "STUDY_ATLAS_RANGES", "PUBLISHED_REFERENCES", "runs_frame", "aggregate", "fit_atlas",
    "predict", "lagrange_weights", "force", "parse_area_rule", "interpolation_check",
    "with_alpha_interpolation_error", "plot_atlas",
]

#: Columns of the per-run table (one row per LIGGGHTS run).
RUN_COLUMNS = (
    "run", "method", "obstacle", "alpha_c", "seed", "Fr", "Fr_measured", "Cd",
    "Cd_block_sem", "F_palier_N", "h_m", "U_m_s", "Phi", "S_o_m2", "area_rule",
    "width_correction", "obstacle_width_m", "obstacle_height_m", "rho_kg_m3",
    "deck_sha256", "liggghts_version", "plugin_version", "commit",
)
#: Those without which a row cannot be placed in the atlas.
REQUIRED_RUN_COLUMNS = ("run", "method", "obstacle", "alpha_c", "seed", "Fr", "Cd")
METHODS = ("cannon", "slow_drag")

#: Columns of :func:`aggregate` (the atlas of seed means), in order.
ATLAS_COLUMNS = (
    "obstacle", "method", "alpha_c", "Fr", "Fr_measured", "n_seeds", "Cd", "Cd_sd",
    "Cd_sem", "Cd_block_sem", "F_palier_N", "F_palier_sd_N", "h_m", "U_m_s", "Phi",
    "S_o_m2", "area_rule", "width_correction", "commit", "liggghts_version",
    "plugin_version", "deck_sha256", "runs",
)
#: Columns of :func:`fit_atlas`, in order.
FIT_COLUMNS = (
    "obstacle", "alpha_c", "range", "method", "Fr_lo", "Fr_hi", "Fr_min", "Fr_max", "n",
    "n_Fr", "a", "b", "a_lo", "a_hi", "b_lo", "b_hi", "ln_a_var", "b_var", "ln_a_b_cov",
    "resid_sd_log", "r2", "dof", "obstacle_width_m", "obstacle_height_m", "area_rule",
    "alpha_interp_sd_log",
)
_FIT_NUMERIC = ("a", "b", "ln_a_var", "b_var", "ln_a_b_cov", "resid_sd_log", "dof")

#: The study's Fr ranges (postproc.fits.STUDY_FR_RANGES): slow drag, then the cannon.
STUDY_ATLAS_RANGES = tuple(
    {"name": name, "method": method, "Fr_lo": lo, "Fr_hi": hi}
    for (lo, hi), (name, method) in zip(
        STUDY_FR_RANGES, [("slow_drag", "slow_drag"), ("cannon_1", "cannon"),
                          ("cannon_2", "cannon"), ("cannon_3", "cannon")]))

#: Published Cd values drawn on the atlas figure for comparison (data, not fits of ours).
PUBLISHED_REFERENCES = (
    {"label": "Holzinger & Hübl 2004", "kind": "power_law", "a": 9.0, "a_text": "9",
     "b": 1.2, "Fr_lo": 1.0, "Fr_hi": 15.0,
     "setting": "glass beads on model wedges"},
    {"label": "Thibert et al. 2008", "kind": "power_law", "a": 2 * 10.8,
     "a_text": "2 x 10.8", "b": 1.3, "Fr_lo": 0.7, "Fr_hi": 7.0,
     "setting": "avalanches on a 1 m^2 screen"},
    {"label": "Swiss guideline, slightly concave obstacle", "kind": "constant", "Cd": 1.0,
     "setting": "design value"},
    {"label": "Swiss guideline, flat obstacle", "kind": "constant", "Cd": 2.0,
     "setting": "design value"},
)

_EPS = 1e-9          # tolerance on Fr bounds and on alpha_c equality


class OutOfDomain(ValueError):
    """A prediction asked outside the computed (obstacle, alpha_c, Fr) domain."""


# ----------------------------------------------------------------------------- runs
def runs_frame(records: Iterable[dict]) -> pd.DataFrame:
    """Per-run table from a list of dicts; missing optional keys -> NaN.

    Raises ValueError naming a missing required column, an unknown method, a
    duplicated run id, or a non-positive / NaN Cd or Fr (naming the run).
    """
    df = pd.DataFrame(list(records))
    return _checked(df)


def _checked(runs) -> pd.DataFrame:
    """Copy of ``runs`` (DataFrame or list of dicts) with all RUN_COLUMNS, validated."""
    df = runs.copy() if isinstance(runs, pd.DataFrame) else pd.DataFrame(list(runs))
    for c in REQUIRED_RUN_COLUMNS:
        if c not in df.columns:
            raise ValueError(f"per-run table: required column {c!r} is missing "
                             f"(required: {', '.join(REQUIRED_RUN_COLUMNS)})")
    for c in RUN_COLUMNS:
        if c not in df.columns:
            df[c] = np.nan
    if df.empty:
        raise ValueError("per-run table: no rows")
    dup = df["run"][df["run"].duplicated()]
    if len(dup):
        raise ValueError(f"per-run table: run id {dup.iloc[0]!r} appears more than once")
    for c in ("alpha_c", "Fr", "Cd", "Cd_block_sem", "Fr_measured", "F_palier_N", "h_m",
              "U_m_s", "Phi", "S_o_m2", "obstacle_width_m", "obstacle_height_m", "rho_kg_m3"):
        df[c] = pd.to_numeric(df[c], errors="coerce").astype(float)
    for _, r in df.iterrows():
        if r["method"] not in METHODS:
            raise ValueError(f"run {r['run']!r}: method {r['method']!r} is not one of {METHODS}")
        if not (np.isfinite(r["Cd"]) and r["Cd"] > 0):
            raise ValueError(f"run {r['run']!r}: Cd = {r['Cd']} (NaN or <= 0) cannot enter "
                             "the atlas")
        if not (np.isfinite(r["Fr"]) and r["Fr"] > 0):
            raise ValueError(f"run {r['run']!r}: Fr = {r['Fr']} (NaN or <= 0)")
        if not (np.isfinite(r["alpha_c"]) and r["alpha_c"] >= 0):
            raise ValueError(f"run {r['run']!r}: alpha_c = {r['alpha_c']} (NaN or < 0)")
    return df[list(RUN_COLUMNS) + [c for c in df.columns if c not in RUN_COLUMNS]]


def _joined(values, prefix: int | None = None) -> str:
    """Sorted unique non-missing values as text joined by ';' ('' when none)."""
    out = set()
    for v in values:
        if v is None or (isinstance(v, float) and math.isnan(v)):
            continue
        s = str(v)
        out.add(s[:prefix] if prefix else s)
    return ";".join(sorted(out))


def _single_or_joined(values):
    """The unique value itself when there is one (a bool stays a bool), else _joined."""
    u = pd.unique(pd.Series(list(values)).dropna())
    if len(u) == 1:
        v = u[0]
        return bool(v) if isinstance(v, (bool, np.bool_)) else v
    return _joined(values) if len(u) else np.nan


# ------------------------------------------------------------------------ aggregate
def aggregate(runs) -> pd.DataFrame:
    """The atlas: one row per (obstacle, method, alpha_c, Fr), seed statistics.

    Cd = mean over seeds, Cd_sd = sample sd between seeds (ddof = 1; NaN for one
    seed), Cd_sem = Cd_sd / sqrt(n), Cd_block_sem = sqrt(sum sem_i^2) / n (the
    block-averaging error of the mean; NaN if any run lacks it). Other numbers
    are means; provenance columns are the unique values joined by ';'
    (deck_sha256 as 12-character prefixes); ``runs`` lists the run ids.
    Raises ValueError for a run with Cd NaN or <= 0, or a seed repeated in one
    group (not an independent sample).
    """
    df = _checked(runs)
    rows = []
    for (obst, meth, alpha, fr), g in df.groupby(["obstacle", "method", "alpha_c", "Fr"],
                                                sort=False):
        seeds = g["seed"]
        if seeds.duplicated().any():
            s = seeds[seeds.duplicated()].iloc[0]
            raise ValueError(f"runs {';'.join(map(str, g['run'][seeds == s]))} repeat seed {s} "
                             f"at {obst}, {meth}, alpha_c {alpha:g}, Fr {fr:g}")
        n = len(g)
        cd = g["Cd"].to_numpy()
        sd = float(np.std(cd, ddof=1)) if n > 1 else float("nan")
        bs = g["Cd_block_sem"].to_numpy(dtype=float)
        block = float(np.sqrt(np.sum(bs ** 2)) / n) if np.all(np.isfinite(bs)) else float("nan")
        fp = g["F_palier_N"].to_numpy(dtype=float)
        rows.append({
            "obstacle": obst, "method": meth, "alpha_c": float(alpha), "Fr": float(fr),
            "Fr_measured": g["Fr_measured"].mean(), "n_seeds": n, "Cd": float(cd.mean()),
            "Cd_sd": sd, "Cd_sem": sd / math.sqrt(n), "Cd_block_sem": block,
            "F_palier_N": g["F_palier_N"].mean(),
            "F_palier_sd_N": float(np.std(fp, ddof=1)) if n > 1 and np.all(np.isfinite(fp))
            else float("nan"),
            "h_m": g["h_m"].mean(), "U_m_s": g["U_m_s"].mean(), "Phi": g["Phi"].mean(),
            "S_o_m2": g["S_o_m2"].mean(), "area_rule": _joined(g["area_rule"]),
            "width_correction": _single_or_joined(g["width_correction"]),
            "commit": _joined(g["commit"]), "liggghts_version": _joined(g["liggghts_version"]),
            "plugin_version": _joined(g["plugin_version"]),
            "deck_sha256": _joined(g["deck_sha256"], prefix=12),
            "runs": ";".join(map(str, g["run"])),
        })
    out = pd.DataFrame(rows, columns=list(ATLAS_COLUMNS))
    return out.sort_values(["obstacle", "alpha_c", "Fr", "method"]).reset_index(drop=True)


# ------------------------------------------------------------------------------ fits
def _check_ranges(ranges) -> list:
    out, names = [], set()
    for r in ranges:
        for k in ("name", "method", "Fr_lo", "Fr_hi"):
            if k not in r:
                raise ValueError(f"Fr range {r!r}: key {k!r} missing")
        if r["method"] not in METHODS:
            raise ValueError(f"Fr range {r['name']!r}: method {r['method']!r} not in {METHODS}")
        if not 0 < float(r["Fr_lo"]) < float(r["Fr_hi"]):
            raise ValueError(f"Fr range {r['name']!r}: need 0 < Fr_lo < Fr_hi")
        if r["name"] in names:
            raise ValueError(f"Fr range name {r['name']!r} used twice")
        names.add(r["name"])
        out.append(dict(r, Fr_lo=float(r["Fr_lo"]), Fr_hi=float(r["Fr_hi"])))
    if not out:
        raise ValueError("no Fr range given")
    return out


def _fit_row(fr: np.ndarray, cd: np.ndarray) -> dict:
    """OLS on (ln Fr, ln Cd) with the full covariance; NaN values if n < 3 or one Fr."""
    n = int(fr.size)
    nan = float("nan")
    row = {"Fr_min": float(fr.min()) if n else nan, "Fr_max": float(fr.max()) if n else nan,
           "n": n, "n_Fr": int(np.unique(fr).size), "dof": n - 2 if n >= 3 else nan}
    keys = ("a", "b", "a_lo", "a_hi", "b_lo", "b_hi", "ln_a_var", "b_var", "ln_a_b_cov",
            "resid_sd_log", "r2")
    row.update(dict.fromkeys(keys, nan))
    if n < 3 or row["n_Fr"] < 2:
        return row
    f = fit_power_law(fr, cd, confidence=0.95)       # a, b and R^2
    # the covariance from the residuals themselves (linregress' standard errors go
    # through 1 - r^2, which loses half the digits on an almost exact fit)
    x, y = np.log(fr), np.log(cd)
    xbar = float(x.mean())
    sxx = float(np.sum((x - xbar) ** 2))
    ln_a = math.log(f.a)
    s2 = float(np.sum((y - (ln_a - f.b * x)) ** 2)) / (n - 2)
    b_var = s2 / sxx
    ln_a_var = s2 * (1.0 / n + xbar ** 2 / sxx)
    t = float(stats.t.ppf(0.975, n - 2))
    row.update(a=f.a, b=f.b, a_lo=math.exp(ln_a - t * math.sqrt(ln_a_var)),
               a_hi=math.exp(ln_a + t * math.sqrt(ln_a_var)),
               b_lo=f.b - t * math.sqrt(b_var), b_hi=f.b + t * math.sqrt(b_var),
               ln_a_var=ln_a_var, b_var=b_var,
               ln_a_b_cov=xbar * b_var,           # b = -slope: cov = +xbar s^2 / Sxx
               resid_sd_log=math.sqrt(s2), r2=f.r2)
    return row


def fit_atlas(runs, ranges: Sequence[dict] = STUDY_ATLAS_RANGES) -> pd.DataFrame:
    """Fits Cd = a Fr^-b per (obstacle, alpha_c, Fr range) on the per-seed points.

    ``ranges``: dicts ``{"name", "method", "Fr_lo", "Fr_hi"}``; a range takes the
    runs of its own method with Fr_lo <= Fr <= Fr_hi. A range with fewer than 3
    points or a single distinct Fr keeps its row (with n) and NaN fit values.
    Also records obstacle_width_m, obstacle_height_m and area_rule of the runs
    (what :func:`force` needs to turn a Cd back into a force).
    """
    df = _checked(runs)
    rng = _check_ranges(ranges)
    rows = []
    for (obst, alpha), g in df.groupby(["obstacle", "alpha_c"]):
        geom = {"obstacle_width_m": g["obstacle_width_m"].mean(),
                "obstacle_height_m": g["obstacle_height_m"].mean(),
                "area_rule": _joined(g["area_rule"])}
        for r in rng:
            m = ((g["method"] == r["method"]) & (g["Fr"] >= r["Fr_lo"] - _EPS)
                 & (g["Fr"] <= r["Fr_hi"] + _EPS))
            row = {"obstacle": obst, "alpha_c": float(alpha), "range": r["name"],
                   "method": r["method"], "Fr_lo": r["Fr_lo"], "Fr_hi": r["Fr_hi"]}
            row.update(_fit_row(g.loc[m, "Fr"].to_numpy(float), g.loc[m, "Cd"].to_numpy(float)))
            row.update(geom, alpha_interp_sd_log=float("nan"))
            rows.append(row)
    out = pd.DataFrame(rows, columns=list(FIT_COLUMNS))
    return out.sort_values(["obstacle", "alpha_c", "Fr_lo"]).reset_index(drop=True)


# ------------------------------------------------------------------------ prediction
def _fmt(v: float) -> str:
    return f"{v:g}"


def _fit_ok(row) -> bool:
    return all(np.isfinite(float(row[k])) for k in _FIT_NUMERIC) and float(row["dof"]) >= 1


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


def predict(fits: pd.DataFrame, Fr: float, alpha_c: float, obstacle: str = "r44",
            level: float = 0.95, extra_rel_sd: float = 0.0, method: str | None = None) -> dict:
    """Cd at (Fr, alpha_c, obstacle) with a prediction interval at ``level``.

    ``fits`` is :func:`fit_atlas`'s table (or its CSV read back). See the module
    docstring for the interval and the interpolation rules; ``extra_rel_sd`` adds
    a model-choice band (relative sd) in quadrature; ``method`` ("cannon" or
    "slow_drag") restricts the choice to that method's ranges (None: all, with
    the cannon from Fr = 1.6 on). Raises :class:`OutOfDomain` (naming the
    quantity, value and domain) instead of extrapolating.

    Returns a dict: ``Cd, lo, hi, Fr, alpha_c, obstacle, level, fit_range``
    (range name, or names joined by '..' across a gap), ``method``, ``a, b`` (the
    local power law Cd = a Fr^-b of the value returned: the fit itself, or its
    interpolation), ``interpolation`` (text), ``fits_used`` (each fit with its weight).
    """
    if not 0 < level < 1:
        raise ValueError(f"level must be in (0, 1), got {level}")
    if not extra_rel_sd >= 0:
        raise ValueError(f"extra_rel_sd must be >= 0, got {extra_rel_sd}")
    missing = [c for c in FIT_COLUMNS[:22] if c not in fits.columns]
    if missing:
        raise ValueError(f"not an atlas fits table: column(s) {', '.join(missing)} missing")
    Fr, alpha_c = float(Fr), float(alpha_c)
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
        "interpolation": text, "fits_used": p["used"],
    }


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
          width_correction: bool = False, R_m: float = 2.466e-3) -> dict:
    """Force F = 0.5 rho Phi U^2 S_o Cd (N) with its interval from Cd's (lo, hi).

    S_o from :func:`postproc.dimensionless.reference_area` with the atlas' rule
    (``area_rule`` "min"/"max" or its formula; a formula with ``l_o + 2 R_m``
    turns the width correction on, R_m the mean grain radius in m).
    """
    for name, v in (("h_m", h_m), ("U_m_s", U_m_s), ("width_m", width_m),
                    ("height_m", height_m), ("rho_kg_m3", rho_kg_m3)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be > 0, got {v}")
    if not 0 < Phi <= 0.74:
        raise ValueError(f"Phi must be in (0, 0.74], got {Phi}")
    choice, wc = parse_area_rule(area_rule)
    wc = bool(width_correction) or wc
    area = reference_area(width_m, height_m, h_m, choice, wc, R_m if wc else None)
    q = 0.5 * rho_kg_m3 * Phi * U_m_s ** 2 * area["S_o_m2"]
    return {"F_N": q * Cd_pred["Cd"], "F_lo_N": q * Cd_pred["lo"], "F_hi_N": q * Cd_pred["hi"],
            "S_o_m2": area["S_o_m2"], "area_formula": area["formula"],
            "dynamic_force_N": q, "h_m": h_m, "U_m_s": U_m_s, "Phi": Phi,
            "width_m": width_m, "height_m": height_m, "rho_kg_m3": rho_kg_m3}


# ----------------------------------------------------------------- interpolation check
def interpolation_check(runs, ranges: Sequence[dict] = STUDY_ATLAS_RANGES) -> pd.DataFrame:
    """Leave-one-out of each inner computed alpha_c: how good is the alpha interpolation?

    The fits are per alpha_c, so fitting without one alpha_c is the full fit
    table less its rows. Each of its (method, Fr) seed means is predicted from
    the two neighbouring alpha_c with the fits of its own method (so that the
    slow-drag point at Fr = 1.6 is compared with the slow-drag fits, not the
    cannon's); ``rel_err = Cd_pred / Cd_computed - 1``,
    ``inside`` whether the computed mean lies in [lo, hi]; a point that cannot
    be predicted (a needed fit missing) has NaN and the reason in ``note``.
    """
    atlas = aggregate(runs)
    fits = fit_atlas(runs, ranges)
    rows = []
    for obst, fo in fits.groupby("obstacle"):
        alphas = np.unique(fo["alpha_c"].to_numpy(float))
        for i in range(1, alphas.size - 1):
            a = alphas[i]
            rest = fits[~((fits["obstacle"] == obst) & np.isclose(fits["alpha_c"], a, rtol=0,
                                                                    atol=_EPS))]
            pts = atlas[(atlas["obstacle"] == obst)
                        & np.isclose(atlas["alpha_c"], a, rtol=0, atol=_EPS)]
            for _, r in pts.iterrows():
                row = {"obstacle": obst, "alpha_c": a, "alpha_below": alphas[i - 1],
                       "alpha_above": alphas[i + 1], "method": r["method"], "Fr": r["Fr"],
                       "n_seeds": r["n_seeds"], "Cd_computed": r["Cd"]}
                try:
                    p = predict(rest, r["Fr"], a, obst, method=r["method"])
                    row.update(Cd_pred=p["Cd"], lo=p["lo"], hi=p["hi"],
                               rel_err=p["Cd"] / r["Cd"] - 1,
                               inside=bool(p["lo"] <= r["Cd"] <= p["hi"]),
                               fit_range=p["fit_range"], note="")
                except OutOfDomain as e:
                    row.update(Cd_pred=np.nan, lo=np.nan, hi=np.nan, rel_err=np.nan,
                               inside=False, fit_range="", note=str(e))
                rows.append(row)
    cols = ["obstacle", "alpha_c", "alpha_below", "alpha_above", "method", "Fr", "n_seeds",
            "Cd_computed", "Cd_pred", "lo", "hi", "rel_err", "inside", "fit_range", "note"]
    return pd.DataFrame(rows, columns=cols)


def with_alpha_interpolation_error(fits: pd.DataFrame, check: pd.DataFrame) -> pd.DataFrame:
    """``fits`` with ``alpha_interp_sd_log`` set per (obstacle, method): the rms of
    ln(Cd_pred / Cd_computed) of :func:`interpolation_check`'s predicted points
    (NaN where none could be predicted). :func:`predict` adds it in quadrature
    when it interpolates in alpha_c, so a look-up between computed values carries
    the rule's measured error, not only the fits'."""
    out = fits.copy()
    out["alpha_interp_sd_log"] = float("nan")
    ok = check[np.isfinite(check["rel_err"].to_numpy(float))]
    for (obst, method), g in ok.groupby(["obstacle", "method"]):
        sd = float(np.sqrt(np.mean(np.log1p(g["rel_err"].to_numpy(float)) ** 2)))
        out.loc[(out["obstacle"] == obst) & (out["method"] == method), "alpha_interp_sd_log"] = sd
    return out


# ----------------------------------------------------------------------------- plot
_MARKERS = {"cannon": "o", "slow_drag": "s"}


def plot_atlas(atlas: pd.DataFrame, fits: pd.DataFrame, path_png, path_svg=None) -> list:
    """Cd vs Fr (log-log): seed means with the sd between seeds, one colour per
    alpha_c (marker by method), the fitted power laws over their ranges, and the
    :data:`PUBLISHED_REFERENCES` (grey, labelled as published). Returns the paths."""
    import os
    from matplotlib import rc_context
    from matplotlib.ticker import ScalarFormatter
    from .plots import _plt
    plt = _plt()
    alphas = sorted(set(atlas["alpha_c"].astype(float)) | set(fits["alpha_c"].astype(float)))
    colour = {a: f"C{i % 10}" for i, a in enumerate(alphas)}
    several = atlas["obstacle"].nunique() > 1
    with rc_context({"svg.fonttype": "none", "svg.hashsalt": "cd-atlas"}):
        fig, ax = plt.subplots(figsize=(7.5, 5.5))
        for (obst, meth, alpha), g in atlas.groupby(["obstacle", "method", "alpha_c"]):
            lab = (f"{obst}, " if several else "") + f"alpha_c = {alpha:g}, {meth}"
            ax.errorbar(g["Fr"], g["Cd"], yerr=g["Cd_sd"].fillna(0).to_numpy(),
                        fmt=_MARKERS.get(meth, "^"), color=colour[float(alpha)], ms=5,
                        mfc="none" if meth == "slow_drag" else None, capsize=2, label=lab)
        for _, f in fits.iterrows():
            if not _fit_ok(f):
                continue
            x = np.geomspace(f["Fr_lo"], f["Fr_hi"], 40)
            ax.plot(x, f["a"] * x ** -f["b"], "-", lw=1.2, color=colour[float(f["alpha_c"])])
        styles = ["--", "-.", ":", (0, (6, 2, 1, 2, 1, 2))]
        for i, ref in enumerate(PUBLISHED_REFERENCES):
            ls = styles[i % len(styles)]
            if ref["kind"] == "power_law":
                x = np.geomspace(ref["Fr_lo"], ref["Fr_hi"], 40)
                ax.plot(x, ref["a"] * x ** -ref["b"], ls=ls, color="0.35", lw=1,
                        label=f"published: {ref['label']}, Cd = {ref['a_text']} Fr^-{ref['b']:g}, "
                              f"{ref['Fr_lo']:g} < Fr < {ref['Fr_hi']:g} ({ref['setting']})")
            else:
                ax.axhline(ref["Cd"], color="0.45", lw=1, ls=ls,
                           label=f"published: {ref['label']}, Cd = {ref['Cd']:g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(ScalarFormatter())
        ax.set_xlabel("Fr = U / sqrt(g h) (imposed flow)")
        ax.set_ylabel("Cd = F / (0.5 rho Phi U^2 S_o)")
        ax.set_title("Cd(Fr, alpha_c): seed means +- sd between seeds, lines: Cd = a Fr^-b")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.savefig(path_png, dpi=130, bbox_inches="tight")
        out = [os.fspath(path_png)]
        if path_svg is not None:
            fig.savefig(path_svg, format="svg", metadata={"Date": None}, bbox_inches="tight")
            out.append(os.fspath(path_svg))
        plt.close(fig)
    return out
