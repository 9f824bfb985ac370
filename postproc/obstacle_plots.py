"""Plots of the obstacle's parametric studies (cd_obstacles.csv): Cd against
the study's parameter, one line per alpha_c with the seeds' sd as error bars,
and the mobilized domain against the obstacle's width."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

__all__ = ["plot_study", "plot_domain_vs_width", "X_OF_PARAMETER"]

#: the x column and axis label of each study parameter
X_OF_PARAMETER = {
    "obstacle_width_m": ("width_m", "obstacle width l_o (m)"),
    "h_o_over_h_e": ("h_o_over_h_e", "h_o / h_e"),
    "apex_deg": ("apex_deg", "wedge apex angle (deg; flat = 180)"),
    "curvature": ("curvature", "arc curvature (l_o / 2) / R_c (flat = 0)"),
    "screen": ("obstacle", "screen"),
}
_COLOURS = {0.0: "tab:blue", 0.2: "tab:green", 0.5: "tab:orange", 1.0: "tab:red"}


def _colour(alpha: float) -> str:
    return _COLOURS.get(round(float(alpha), 6), "tab:gray")


def _x(g: pd.DataFrame, parameter: str) -> np.ndarray:
    col, _ = X_OF_PARAMETER[parameter]
    x = g[col].to_numpy(dtype=float) if col != "obstacle" else np.arange(len(g), dtype=float)
    if parameter == "apex_deg":        # the flat face is the 180 deg wedge
        x = np.where(g["shape"].to_numpy() == "flat", 180.0, x)
    if parameter == "curvature":
        x = np.where(g["shape"].to_numpy() == "flat", 0.0, x)
    return x


def plot_study(table: pd.DataFrame, study: dict, out_png: Path, out_svg: Path | None = None) -> None:
    """Cd of one study's obstacles against its parameter."""
    names = [o["name"] for o in study["obstacles"]]
    sub = table[table["obstacle"].isin(names)].copy()
    sub["order"] = sub["obstacle"].map({n: i for i, n in enumerate(names)})
    parameter = study["parameter"]
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    groups = [((a,), g) for a, g in sub.groupby("alpha_c")]
    if parameter == "apex_deg":
        groups = [((a, f), g) for (a, f), g in sub.groupby(["alpha_c", "friction_deg"])]
    elif parameter == "obstacle_width_m":
        groups = [((a, h), g) for (a, h), g in sub.groupby(["alpha_c", "height_m"])]
    for key, g in groups:
        g = g.sort_values("order" if parameter == "screen" else X_OF_PARAMETER[parameter][0])
        if parameter == "apex_deg":
            g = g.assign(_x=_x(g, parameter)).sort_values("_x")
        x = _x(g, parameter)
        label = f"alpha_c {key[0]:g}"
        style = "-o"
        if parameter == "apex_deg":
            label += f", obstacle friction {key[1]:g} deg"
            style = "-o" if key[1] > 0 else "--s"
        if parameter == "obstacle_width_m":
            label += f", h_o {100 * key[1]:g} cm"
            style = "-o" if np.isclose(key[1], 0.04) else ":^"
        ax.errorbar(x, g["Cd"], yerr=g["Cd_sd"], fmt=style, color=_colour(key[0]), capsize=3, label=label)
        if parameter == "obstacle_width_m" and np.isclose(key[1], 0.04):
            ax.plot(x, g["Cd_wc"], ":", color=_colour(key[0]), alpha=0.6,
                    label=f"alpha_c {key[0]:g}, with (l_o + 2 R_m)")
    if parameter == "screen":
        ax.set_xticks(range(len(names)), names)
    ax.set_xlabel(X_OF_PARAMETER[parameter][1])
    ax.set_ylabel("Cd (S_o = l_o min(h_o, h_e))")
    fr = ", ".join(f"{v:g}" for v in sorted(sub["Fr"].unique()))
    ax.set_title(f"{study['name']}: cannon, Fr {fr} (error bars: sd of the seeds)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out_png, dpi=130)
    if out_svg:
        fig.savefig(out_svg)
    plt.close(fig)


def plot_domain_vs_width(runs: pd.DataFrame, obstacles: list[str], out_png: Path) -> None:
    """Per-seed dead-zone volume and extent, influence length and pressure
    against l_o (log-log), one colour per alpha_c."""
    sub = runs[runs["obstacle"].isin(obstacles)]
    qs = [("V_zm_m3", "dead-zone volume V_zm (m^3)"), ("dead_zone_extent_m", "dead-zone extent (m)"),
          ("D_c_influence_m", "influence length D_c (m)"), ("pressure_Pa", "pressure F / S_o (Pa)")]
    fig, axes = plt.subplots(2, 2, figsize=(8.4, 6.4))
    sub = sub.assign(pressure_Pa=sub["F_palier_N"] / sub["S_o_m2"])
    for ax, (col, label) in zip(axes.ravel(), qs):
        for alpha, g in sub.groupby("alpha_c"):
            ax.loglog(g["width_m"], g[col], "o", color=_colour(alpha), ms=4, label=f"alpha_c {alpha:g}")
        ax.set_xlabel("l_o (m)")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3, which="both")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("mobilized domain against the obstacle's width (h_o 4 cm, per seed)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out_png, dpi=130)
    plt.close(fig)
