"""The validation's figures (matplotlib, Agg): the flume's thickness and wall
velocity against the experiments, speed against error of the fidelity knobs,
the full flume's flow at the stations through the run."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .history import lab_thickness_cm

__all__ = ["plot_profiles", "plot_speed_vs_error", "plot_history"]


def plot_profiles(flumes: dict, exp_flow: pd.DataFrame, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    eB = exp_flow[exp_flow.bead_type == "B"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(eB.D_o_cm, eB.h_palier_cm, "ks", label="experiment (B)")
    ax[1].plot(eB.D_o_cm, eB.wall_velocity_depth_mean_m_s, "ks", label="experiment (B)")
    for label, res in flumes.items():
        if not res or res.get("status") != "ok":
            continue
        tv = res["summary"].get("thickness_vs_D_o") or {}
        if tv:
            ax[0].plot(np.asarray(tv["D_o_m"]) * 100, np.asarray(tv["h_m"], float) * 100, "o-", ms=3,
                       label=f"ours ({label})")
        at = res.get("at_D_o") or {}
        D = sorted(float(k) for k in at)
        ax[1].plot([d * 100 for d in D], [at[f"{d:g}"].get("U_wall_m_s") or np.nan for d in D], "o-",
                   label=f"ours ({label})")
    ax[0].set(xlabel="D_o (cm)", ylabel="thickness h (cm)", title="thickness at the centre")
    ax[1].set(xlabel="D_o (cm)", ylabel="depth-mean wall velocity (m/s)", title="side-wall velocity")
    for a in ax:
        a.legend()
        a.grid(alpha=0.3)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def plot_speed_vs_error(df: pd.DataFrame, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 5))
    for k, g in df.groupby("knob"):
        g = g.sort_values("wall_time_s")
        ax.plot(g.wall_time_s, 100 * g.abs_rel_error.clip(lower=1e-4), "o-", label=k)
        for _, r in g.iterrows():
            ax.annotate(f"{r.value:g}", (r.wall_time_s, 100 * max(r.abs_rel_error, 1e-4)), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
    for tol in (2, 5):
        ax.axhline(tol, color="grey", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set(xlabel="wall time (s, 2 ranks)", ylabel="|F_palier error| vs the knob's reference (%)",
           title="speed against error (reduced cannon)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def plot_history(hist: dict, plateau: dict, lags: list[float], lab: pd.DataFrame, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = np.asarray(hist["t_s"])
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for k, d in enumerate(hist["D_o_m"]):
        col = f"C{k}"
        h = np.array([np.nan if r[k] is None else r[k] for r in hist["h_centre_m"]])
        q = np.array([np.nan if r[k] is None else r[k] for r in hist["q_m2_s"]])
        axes[0].plot(t, 100 * h, "o-", ms=3, color=col, label=f"D_o = {100 * d:g} cm")
        h_lab = lab_thickness_cm(lab, d)
        lo, hi = plateau["t_start_s"] - lags[k], plateau["t_end_s"] - lags[k]
        axes[0].hlines(h_lab, lo, hi, colors=col, linestyles="--")
        axes[1].plot(t, 1e4 * q, "o-", ms=3, color=col)
        axes[1].axvspan(lo, hi, color=col, alpha=0.06)
    for ax in axes:
        ax.axvspan(plateau["t_start_s"], plateau["t_end_s"], color="k", alpha=0.08)
    axes[0].set_ylabel("h centre (cm); dashed: lab")
    axes[1].set_ylabel("solid flux q (cm2/s)")
    axes[1].set_xlabel("t (s); grey: force plateau, tints: transit windows")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
