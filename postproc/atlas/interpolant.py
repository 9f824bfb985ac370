"""Cd between the computed points: an interpolant through the seed means, exact at them.

The power laws (:func:`postproc.atlas.table.fit_atlas`) stay the published
summary; the look-up's value comes from the computed points themselves
(``data/cd_atlas.csv``: one row per obstacle, method, alpha_c and Fr with the
seeds' mean ``Cd``, their sd ``Cd_sd`` and ``n_seeds``), so that at a computed
point it is that point's mean.

Value
-----
* Fr: per (obstacle, method, alpha_c), ln Cd is monotone piecewise-cubic (scipy's
  PCHIP: no overshoot, a monotone run of points stays monotone) in ln Fr through
  the seed means, over that method's computed Fr only (no extrapolation).
* alpha_c: at the asked Fr, each computed alpha_c's value as above, then ln Cd
  PCHIP in alpha_c through them (exactly a computed alpha_c: that one alone).
* The method: of those whose computed Fr hold Fr, the one starting at the higher
  Fr (the study's cannon from Fr = 1.6 on), unless asked.

Interval (a new run's, at ``level``), in ln Cd
----------------------------------------------
* seeds: ``t_dof((1 + level) / 2) s sqrt(1 + 1/n)``, s the seeds' sd of ln Cd
  (``Cd_sd / Cd``) pooled over the curve's Fr (dof = sum (n_i - 1): one relative
  scatter per method and alpha_c, with 3 seeds a point too few for its own), n
  the seeds of a point (between points the smaller of the two), plus
  ``extra_rel_sd`` in quadrature;
* the interpolation, zero at a computed point and largest halfway:
  ``z sd_loo 4 u (1 - u)`` with u in [0, 1] the position between the two
  bracketing computed values (in ln Fr, then in alpha_c) and sd_loo that
  direction's rms error left one out (:func:`loo_check`; conservative: a point
  left out is predicted across twice the spacing, and its own seed noise is in
  the error), added in quadrature;
* across alpha_c the bracketing values' half-widths are mixed linearly.

Both terms are continuous in Fr and alpha_c, so the interval is: no jump at a
computed value.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import stats
from scipy.interpolate import PchipInterpolator

from .predict import _fmt
from .table import _EPS, OutOfDomain

__all__ = ["POINT_COLUMNS", "Curve", "curves", "value_at", "loo_check", "loo_sd", "loo_summary",
           "fit_misses", "predict_points"]

#: The columns of the atlas table the interpolant reads.
POINT_COLUMNS = ("obstacle", "method", "alpha_c", "Fr", "n_seeds", "Cd", "Cd_sd")


@dataclass(frozen=True)
class Curve:
    """The computed points of one (obstacle, method, alpha_c), sorted by Fr."""
    obstacle: str
    method: str
    alpha_c: float
    Fr: np.ndarray
    ln_Cd: np.ndarray
    n_seeds: np.ndarray
    sd_ln_pooled: float          # the seeds' sd of ln Cd, pooled over Fr
    dof: int
    interp: PchipInterpolator | None = None     # through every point (None: a single Fr)

    def pchip(self, skip: int | None = None) -> PchipInterpolator:
        """ln Cd against ln Fr through the points (less point ``skip``)."""
        if skip is None and self.interp is not None:
            return self.interp
        keep = np.arange(self.Fr.size) != (-1 if skip is None else skip)
        return PchipInterpolator(np.log(self.Fr[keep]), self.ln_Cd[keep])


def curves(points: pd.DataFrame) -> dict[tuple[str, str, float], Curve]:
    """The atlas table's points as curves keyed (obstacle, method, alpha_c) (what
    :func:`predict_points` and :func:`loo_check` also take, to read a table once).
    ValueError naming a missing column or a point without a positive Cd."""
    if isinstance(points, dict):
        return points
    missing = [c for c in POINT_COLUMNS if c not in points.columns]
    if missing:
        raise ValueError(f"not an atlas table of computed points: column(s) {', '.join(missing)} missing")
    df = points.loc[:, list(POINT_COLUMNS)].copy()
    for c in ("alpha_c", "Fr", "n_seeds", "Cd", "Cd_sd"):
        df[c] = pd.to_numeric(df[c], errors="coerce")
    bad = df[~(np.isfinite(df["Cd"]) & (df["Cd"] > 0) & np.isfinite(df["Fr"]) & (df["Fr"] > 0))]
    if len(bad):
        r = bad.iloc[0]
        raise ValueError(f"atlas point {r['obstacle']} {r['method']} alpha_c {r['alpha_c']} Fr {r['Fr']}: "
                         "Cd and Fr must be > 0")
    out = {}
    for (obst, method, alpha), g in df.groupby(["obstacle", "method", "alpha_c"], sort=True):
        g = g.sort_values("Fr")
        if g["Fr"].duplicated().any():
            raise ValueError(f"atlas points {obst} {method} alpha_c {alpha}: Fr "
                             f"{_fmt(float(g['Fr'][g['Fr'].duplicated()].iloc[0]))} twice")
        n = g["n_seeds"].fillna(1).to_numpy(float)
        sd_ln = (g["Cd_sd"] / g["Cd"]).to_numpy(float)
        ok = (n > 1) & np.isfinite(sd_ln)
        dof = int(np.sum(n[ok] - 1))
        s = float(math.sqrt(np.sum((n[ok] - 1) * sd_ln[ok] ** 2) / dof)) if dof > 0 else math.nan
        fr, ln_cd = g["Fr"].to_numpy(float), np.log(g["Cd"].to_numpy(float))
        out[(str(obst), str(method), float(alpha))] = Curve(
            str(obst), str(method), float(alpha), fr, ln_cd, n, s, dof,
            PchipInterpolator(np.log(fr), ln_cd) if fr.size > 1 else None)
    return out


def _position(nodes: np.ndarray, v: float) -> tuple[int, float]:
    """(i, u): v lies between nodes[i] and nodes[i + 1] at fraction u (u = 0 on a node)."""
    i = int(np.clip(np.searchsorted(nodes, v, side="right") - 1, 0, nodes.size - 2))
    u = float((v - nodes[i]) / (nodes[i + 1] - nodes[i]))
    return i, min(max(u, 0.0), 1.0)


@functools.lru_cache(maxsize=256)
def _t(level: float, dof: int) -> float:
    """Student's t at (1 + level) / 2 (scipy's ppf is slow, and a look-up asks few)."""
    return float(stats.t.ppf(0.5 + level / 2, dof))


@functools.lru_cache(maxsize=64)
def _z(level: float) -> float:
    return float(stats.norm.ppf(0.5 + level / 2))


def _bump(u: float) -> float:
    return 4.0 * u * (1.0 - u)


def value_at(c: Curve, Fr: float, level: float, extra_rel_sd: float, sd_loo_Fr: float) -> dict:
    """ln Cd and its half-width of one curve at Fr (inside its computed Fr: the caller checks)."""
    x = math.log(Fr)
    xs = np.log(c.Fr)
    if c.Fr.size == 1:
        y, n, u, i = float(c.ln_Cd[0]), float(c.n_seeds[0]), 0.0, 0
    else:
        y = float(c.interp(x))
        i, u = _position(xs, x)
        n = float(min(c.n_seeds[i], c.n_seeds[i + 1])) if u > 0 else float(c.n_seeds[i])
        if u >= 1.0:
            n = float(c.n_seeds[i + 1])
    if not (c.dof > 0 and math.isfinite(c.sd_ln_pooled)):
        raise OutOfDomain(f"{c.obstacle} {c.method} alpha_c {_fmt(c.alpha_c)}: no seed scatter "
                          "(one seed a point): no interval")
    t, z = _t(level, c.dof), _z(level)
    seed = t * math.sqrt(c.sd_ln_pooled ** 2 * (1 + 1 / n) + extra_rel_sd ** 2)
    interp = z * sd_loo_Fr * _bump(u) if math.isfinite(sd_loo_Fr) else 0.0
    return {"y": y, "half": math.hypot(seed, interp), "u": u, "i": i, "dof": c.dof}


def _loo_rows(cs: dict) -> list[dict]:
    rows = []
    for (obst, method, alpha), c in cs.items():
        for i in range(1, c.Fr.size - 1):            # inner points: no extrapolation
            y = float(c.pchip(skip=i)(math.log(c.Fr[i])))
            rows.append({"obstacle": obst, "method": method, "direction": "Fr", "alpha_c": alpha,
                         "Fr": float(c.Fr[i]), "left_out": _fmt(float(c.Fr[i])),
                         "Cd_computed": math.exp(c.ln_Cd[i]), "Cd_pred": math.exp(y),
                         "ln_err": y - float(c.ln_Cd[i])})
    by_method: dict = {}
    for (obst, method, alpha), c in cs.items():
        by_method.setdefault((obst, method), []).append(c)
    for (obst, method), group in by_method.items():
        group = sorted(group, key=lambda c: c.alpha_c)
        alphas = np.array([c.alpha_c for c in group])
        for i in range(1, alphas.size - 1):
            others = [c for j, c in enumerate(group) if j != i]
            lo, hi = max(c.Fr.min() for c in others), min(c.Fr.max() for c in others)
            # each computed Fr of the left-out alpha_c that the others reach (the same Fr
            # for the imposed flow; the measured Fr differ from one alpha_c to the next)
            for k, fr in enumerate(group[i].Fr):
                if not lo * (1 - _EPS) <= fr <= hi * (1 + _EPS):
                    continue
                x = math.log(min(max(fr, lo), hi))
                ys = np.array([float(c.pchip()(x)) if c.Fr.size > 1 else float(c.ln_Cd[0]) for c in others])
                y = float(PchipInterpolator(alphas[np.arange(alphas.size) != i], ys)(alphas[i]))
                y0 = float(group[i].ln_Cd[k])
                rows.append({"obstacle": obst, "method": method, "direction": "alpha_c",
                             "alpha_c": float(alphas[i]), "Fr": float(fr), "left_out": _fmt(float(alphas[i])),
                             "Cd_computed": math.exp(y0), "Cd_pred": math.exp(y), "ln_err": y - y0})
    return rows


def loo_check(points: pd.DataFrame) -> pd.DataFrame:
    """Each inner computed point left out and predicted by the interpolant from the
    others: in Fr (per alpha_c, the curve's other Fr) and in alpha_c (per Fr, the
    other alpha_c). Columns obstacle, method, direction ('Fr' or 'alpha_c'),
    alpha_c, Fr, left_out, Cd_computed, Cd_pred, rel_err, ln_err."""
    rows = _loo_rows(curves(points))
    cols = ["obstacle", "method", "direction", "alpha_c", "Fr", "left_out", "Cd_computed", "Cd_pred",
            "rel_err", "ln_err"]
    df = pd.DataFrame(rows, columns=[c for c in cols if c != "rel_err"])
    df["rel_err"] = df["Cd_pred"] / df["Cd_computed"] - 1
    return df.loc[:, cols].sort_values(["obstacle", "method", "direction", "alpha_c", "Fr"], ignore_index=True)


def loo_sd(check: pd.DataFrame) -> dict[tuple[str, str, str], float]:
    """{(obstacle, method, direction): rms ln error} of :func:`loo_check`'s rows."""
    return {k: float(np.sqrt(np.mean(g["ln_err"].to_numpy(float) ** 2)))
            for k, g in check.groupby(["obstacle", "method", "direction"])}


def loo_summary(check: pd.DataFrame) -> pd.DataFrame:
    """Per (obstacle, method, direction) of :func:`loo_check`: n, rms of the ln error
    (the interval's sd_loo), max |rel_err|."""
    rows = [{"obstacle": o, "method": m, "direction": d, "n": len(g),
             "sd_loo_ln": float(np.sqrt(np.mean(g["ln_err"].to_numpy(float) ** 2))),
             "max_abs_rel_err": float(np.abs(g["rel_err"].to_numpy(float)).max())}
            for (o, m, d), g in check.groupby(["obstacle", "method", "direction"])]
    return pd.DataFrame(rows, columns=["obstacle", "method", "direction", "n", "sd_loo_ln", "max_abs_rel_err"])


def fit_misses(points: pd.DataFrame, fits: pd.DataFrame) -> pd.DataFrame:
    """How far the power laws are from the computed points they summarise: per
    (obstacle, method, range), over the range's points at every alpha_c, n, the rms
    and max of |a Fr^-b / Cd - 1| (the interpolant is exact there: 0)."""
    rows = []
    for f in fits.itertuples():
        pts = points[(points["obstacle"] == f.obstacle) & (points["method"] == f.method)
                     & np.isclose(points["alpha_c"].to_numpy(float), f.alpha_c, rtol=0, atol=_EPS)
                     & (points["Fr"] >= f.Fr_lo - _EPS) & (points["Fr"] <= f.Fr_hi + _EPS)]
        if not (np.isfinite(f.a) and np.isfinite(f.b)):
            continue
        for r in pts.itertuples():
            rows.append({"obstacle": f.obstacle, "method": f.method, "range": f.range,
                         "rel": f.a * r.Fr ** -f.b / r.Cd - 1})
    df = pd.DataFrame(rows, columns=["obstacle", "method", "range", "rel"])
    out = [{"obstacle": o, "method": m, "range": rg, "n": len(g),
            "rms_rel": float(np.sqrt(np.mean(g["rel"] ** 2))), "max_abs_rel": float(g["rel"].abs().max())}
           for (o, m, rg), g in df.groupby(["obstacle", "method", "range"], sort=False)]
    return pd.DataFrame(out, columns=["obstacle", "method", "range", "n", "rms_rel", "max_abs_rel"])


def _spans(cs: dict, obstacle: str, method: str | None) -> dict:
    spans = {}
    for (obst, m, _a), c in cs.items():
        if obst == obstacle and (method is None or m == method):
            lo, hi = spans.get(m, (math.inf, -math.inf))
            spans[m] = (min(lo, float(c.Fr.min())), max(hi, float(c.Fr.max())))
    return spans


def fr_spans(points: pd.DataFrame, obstacle: str = "r44", method: str | None = None) -> dict:
    """{method: (lowest, highest computed Fr)} of ``obstacle``'s points (``method``: that one only)."""
    return _spans(curves(points), str(obstacle), method)


def _choose_method(cs: dict, obstacle: str, Fr: float, method: str | None) -> str:
    spans = _spans(cs, obstacle, method)
    if not spans:
        raise OutOfDomain(f"obstacle = {obstacle!r}" + (f", method = {method!r}" if method else "")
                          + ": no computed points in the atlas")
    inside = {m: s for m, s in spans.items() if s[0] * (1 - _EPS) <= Fr <= s[1] * (1 + _EPS)}
    if not inside:
        dom = "; ".join(f"{m}: {_fmt(s[0])} <= Fr <= {_fmt(s[1])}" for m, s in sorted(spans.items()))
        lo, hi = min(s[0] for s in spans.values()), max(s[1] for s in spans.values())
        raise OutOfDomain(f"Fr = {_fmt(Fr)} is outside the atlas' domain (its computed points) for {obstacle}: "
                          f"{_fmt(lo)} <= Fr <= {_fmt(hi)} ({dom})")
    return max(inside, key=lambda m: inside[m][0])


def predict_points(points: pd.DataFrame, Fr: float, alpha_c: float, obstacle: str = "r44",
                   level: float = 0.95, extra_rel_sd: float = 0.0, method: str | None = None,
                   check: pd.DataFrame | None = None) -> dict:
    """Cd at (Fr, alpha_c, obstacle) from the computed points (the module docstring's
    rules), with its interval at ``level``. ``check``: :func:`loo_check` of ``points``
    (computed here when not given). Returns {Cd, lo, hi, y, half, method, alpha_nodes,
    Fr_nodes (the bracketing computed Fr), local_b (-d ln Cd / d ln Fr), sd_loo,
    interpolation (text)}. Raises :class:`OutOfDomain` outside the computed points."""
    cs = curves(points)
    check = loo_check(points) if check is None else check
    sds = loo_sd(check)
    Fr, alpha_c, obstacle = float(Fr), float(alpha_c), str(obstacle)
    m = _choose_method(cs, obstacle, Fr, method)
    group = sorted((c for (o, mm, _a), c in cs.items() if o == obstacle and mm == m), key=lambda c: c.alpha_c)
    alphas = np.array([c.alpha_c for c in group])
    if not (math.isfinite(alpha_c) and alphas[0] - _EPS <= alpha_c <= alphas[-1] + _EPS):
        raise OutOfDomain(f"alpha_c = {_fmt(alpha_c)} is outside the atlas' domain (its computed points) for {obstacle} "
                          f"({m}): {_fmt(alphas[0])} <= alpha_c <= {_fmt(alphas[-1])}")
    sd_fr = sds.get((obstacle, m, "Fr"), math.nan)
    sd_al = sds.get((obstacle, m, "alpha_c"), math.nan)
    exact = np.flatnonzero(np.abs(alphas - alpha_c) <= _EPS)
    used = [group[int(exact[0])]] if exact.size else group
    for c in used:
        if not (c.Fr.min() * (1 - _EPS) <= Fr <= c.Fr.max() * (1 + _EPS)):
            raise OutOfDomain(f"Fr = {_fmt(Fr)} is outside the atlas' domain (its computed points) for {obstacle} {m} alpha_c "
                              f"{_fmt(c.alpha_c)}: {_fmt(c.Fr.min())} <= Fr <= {_fmt(c.Fr.max())}")

    fr_lo = max(float(c.Fr.min()) for c in used)
    fr_hi = min(float(c.Fr.max()) for c in used)

    def evaluate(fr):
        fr = min(max(fr, fr_lo), fr_hi)
        vals = [value_at(c, fr, level, extra_rel_sd, sd_fr) for c in used]
        if len(used) == 1:
            return vals[0]["y"], vals[0]["half"], vals, 0.0
        ys = np.array([v["y"] for v in vals])
        y = float(PchipInterpolator(alphas, ys)(alpha_c))
        i, u = _position(alphas, alpha_c)
        mix = (1 - u) * vals[i]["half"] + u * vals[i + 1]["half"]
        interp = _z(level) * sd_al * _bump(u) if math.isfinite(sd_al) else 0.0
        return y, math.hypot(mix, interp), vals, u

    y, half, vals, u_alpha = evaluate(Fr)
    # the local power law: the interpolant's own slope in ln Fr (one-sided at the ends)
    dx = 1e-4
    x = math.log(Fr)
    x_lo, x_hi = max(x - dx, math.log(fr_lo)), min(x + dx, math.log(fr_hi))
    b = -(evaluate(math.exp(x_hi))[0] - evaluate(math.exp(x_lo))[0]) / (x_hi - x_lo) if x_hi > x_lo else 0.0
    c0 = used[0]
    xs = np.log(c0.Fr)
    i, u = _position(xs, x) if c0.Fr.size > 1 else (0, 0.0)
    at_point = u <= 1e-12 or u >= 1 - 1e-12
    fr_nodes = ([float(c0.Fr[i if u < 0.5 else i + 1])] if at_point and c0.Fr.size > 1
                else [float(c0.Fr[i]), float(c0.Fr[i + 1])] if c0.Fr.size > 1 else [float(c0.Fr[0])])
    fr_text = (f"at the computed Fr {_fmt(fr_nodes[0])}" if len(fr_nodes) == 1 else
               f"ln Cd monotone piecewise-cubic (PCHIP) in ln Fr through the seed means, between the "
               f"computed Fr {_fmt(fr_nodes[0])} and {_fmt(fr_nodes[1])} (u = {u:.3g}; "
               f"interpolation error: left-one-out sd {sd_fr:.3g} in ln Cd x 4u(1-u))")
    if exact.size:
        a_text = f"at the computed alpha_c {_fmt(alphas[int(exact[0])])}"
        a_nodes = [float(alphas[int(exact[0])])]
    else:
        ia, _ = _position(alphas, alpha_c)
        a_nodes = [float(a) for a in alphas]
        a_text = (f"ln Cd PCHIP in alpha_c through the computed {', '.join(_fmt(a) for a in alphas)}, "
                  f"between the computed {_fmt(alphas[ia])} and {_fmt(alphas[ia + 1])} (u = {u_alpha:.3g}; interpolation "
                  f"error: left-one-out sd {sd_al:.3g} in ln Cd x 4u(1-u); the two values' half-widths mixed linearly)")
    return {"Cd": math.exp(y), "lo": math.exp(y - half), "hi": math.exp(y + half), "y": y, "half": half,
            "method": m, "alpha_nodes": a_nodes, "Fr_nodes": fr_nodes, "local_b": float(b),
            "dof": min(v["dof"] for v in vals), "sd_loo": {"Fr": sd_fr, "alpha_c": sd_al},
            "interpolation": f"the computed points ({m}): {fr_text}; {a_text}"}
