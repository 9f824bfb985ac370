"""How good is the alpha_c interpolation? Each inner computed alpha_c left out and predicted.

Its rms error in ln Cd goes back into the fits table (``alpha_interp_sd_log``),
which :func:`postproc.atlas.predict.predict` adds to the interval of a look-up
between computed alpha_c.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd

from .predict import predict
from .table import _EPS, STUDY_ATLAS_RANGES, OutOfDomain, aggregate, fit_atlas

__all__ = ["interpolation_check", "with_alpha_interpolation_error"]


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

