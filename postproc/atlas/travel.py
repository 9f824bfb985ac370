"""The slow drag's Cd is a defined quantity: the mean force over a window of
travel (20-27 cm in the reference's 45 cm mould, decision 0032). On a longer
travel a cohesive bed's force still rises; the plateau study
(data/slow_drag/plateau_windows.csv, make slow-drag-plateau) measures by how
much. :func:`travel_factor` reads it for the look-up's note.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["PUBLISHED_WINDOW", "LONG_WINDOW", "travel_factor"]

#: the atlas' window and the long bed's plateau, as plateau_windows.csv names them
PUBLISHED_WINDOW = "0.2-0.27"
LONG_WINDOW = "0.45-0.7"


def travel_factor(windows: pd.DataFrame, alpha_c: float) -> dict | None:
    """The long bed's plateau over the published window's mean, at the measured
    alpha_c nearest ``alpha_c`` (the larger one when between two), over the
    measured Fr: {alpha_c_measured, factor_min, factor_max, by_Fr}; None when the
    table lacks either window."""
    need = {"Fr", "alpha_c", "window_m", "F_N"}
    if not need <= set(windows.columns):
        return None
    pub = windows[windows["window_m"] == PUBLISHED_WINDOW].set_index(["Fr", "alpha_c"])["F_N"]
    lng = windows[windows["window_m"] == LONG_WINDOW].set_index(["Fr", "alpha_c"])["F_N"]
    both = pd.concat([pub.rename("pub"), lng.rename("long")], axis=1).dropna()
    if both.empty:
        return None
    alphas = np.unique(both.index.get_level_values("alpha_c").to_numpy(float))
    above = alphas[alphas >= alpha_c - 1e-12]
    a = float(above.min()) if above.size else float(alphas.max())
    sel = both[np.isclose(both.index.get_level_values("alpha_c").to_numpy(float), a)]
    f = (sel["long"] / sel["pub"])
    return {"alpha_c_measured": a, "factor_min": float(f.min()), "factor_max": float(f.max()),
            "by_Fr": {float(k[0]): float(v) for k, v in f.items()}}
