"""The atlas figure: Cd against Fr, seed means, fits and the published values.

matplotlib is imported when the figure is drawn, not when the atlas is read.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .table import PUBLISHED_REFERENCES, _fit_ok

__all__ = ["plot_atlas"]


# ----------------------------------------------------------------------------- plot
_MARKERS = {"cannon": "o", "slow_drag": "s"}


def plot_atlas(atlas: pd.DataFrame, fits: pd.DataFrame, path_png, path_svg=None) -> list:
    """Cd vs Fr (log-log): seed means with the sd between seeds, one colour per
    alpha_c (marker by method), the fitted power laws over their ranges, and the
    :data:`PUBLISHED_REFERENCES` (grey, labelled as published). Returns the paths."""
    import os
    from matplotlib import rc_context
    from matplotlib.ticker import ScalarFormatter
    from ..plots import _plt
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
