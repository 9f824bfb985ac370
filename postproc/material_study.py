"""The material studies: committed run records -> cd_materials.csv and its plots.

One row of :func:`material_table` per (study, value, alpha_c, Fr): the seed
mean of Cd with its between-seed sd, the plateau force and pressure
F / S_o, every material parameter as the run had it (decks.material_parameters:
k_n, e_n, grain-obstacle friction, density, R_m, read from the run's own
overrides, so the base's row shows the base's values), the grain-scale numbers
h/d and l_o/d (d = 2 R_m, h the injected thickness), the numerics the run used
(time step, steps, mean grain count) and its cost, also relative to the
reference run of the same point (:data:`decks.material_parameters.REFERENCE`).

Definitions as the atlas': Cd = F / (0.5 rho Phi U^2 S_o) of the imposed flow
(the cannon's V_i, h_i, Phi_i with the run's grain density), S_o from the rule
each record carries.
"""
from __future__ import annotations

import math
from typing import Iterable

import pandas as pd

from decks.material_parameters import PARAMETERS, REFERENCE, run_parameters

from .obstacle_study import _joined, _sd  # the studies' seed sd and provenance join, one definition

__all__ = ["TABLE_COLUMNS", "MATERIAL_COLUMNS", "runs_frame", "material_table", "plot_study", "cost_lines"]

#: the material parameters every row carries, as the run had them (column -> PARAMETERS key)
MATERIAL_COLUMNS = {"k_n_N_m": "k_n_N_m", "e_n": "e_n", "friction_obstacle_deg": "friction_obstacle_deg",
                    "density_kg_m3": "density_kg_m3", "R_m_mm": "R_m_mm"}

#: Columns of cd_materials.csv, in order.
TABLE_COLUMNS = (
    "study", "parameter", "value", "is_reference", "alpha_c", "Fr", "n_seeds",
    "Cd", "Cd_sd", "Cd_sem", "Cd_measured", "F_palier_N", "F_palier_sd_N", "pressure_Pa", "pressure_sd_Pa",
    *MATERIAL_COLUMNS, "h_over_d", "l_o_over_d", "S_o_m2", "area_rule",
    "time_step_s", "steps", "grains_mean", "plateau_duration_min_s",
    "wall_time_s", "cost_vs_reference", "commit", "plugin_version", "liggghts_version", "deck_sha256", "runs",
)


def _num(v):
    return math.nan if v is None else float(v)


def runs_frame(records: Iterable[dict], members: dict[str, list], flow_thickness_m: float,
               obstacle_width_m: float = 0.04) -> pd.DataFrame:
    """One row per (record, study it belongs to): a reference run is one row per study.
    ``members[run]``: what the run stands for (its study, parameter, value and base
    run: the workflow's ``MaterialRun``s)."""
    rows = []
    for r in records:
        if r["run"] not in members:
            raise ValueError(f"record {r['run']}: not a run of the material studies' config "
                             "(the config changed since: rebuild with its records)")
        p = run_parameters(r.get("overrides") or {})
        mats = {col: PARAMETERS[key].of(p) for col, key in MATERIAL_COLUMNS.items()}
        d_m = 2e-3 * mats["R_m_mm"]
        pl = r.get("plateau") or {}
        dur = (pl["t_end_s"] - pl["t_start_s"]) if pl.get("t_end_s") is not None and \
            pl.get("t_start_s") is not None else math.nan
        steps, wall, pts = _num(r.get("steps")), _num(r.get("wall_time_s")), _num(r.get("particle_steps_per_s"))
        num = r.get("numerics") or {}
        S = _num(r.get("S_o_m2"))
        for m in members[r["run"]]:
            rows.append({
                "run": r["run"], "study": m.study, "parameter": m.parameter, "value": m.value,
                "is_reference": r["run"].startswith(f"mat_{REFERENCE}_"),
                "alpha_c": float(r["alpha_c"]), "Fr": float(r["Fr"]), "seed": int(r["seed"]),
                "Cd": _num(r.get("Cd")), "Cd_measured": _num(r.get("Cd_measured")),
                "F_palier_N": _num(r.get("F_palier_N")),
                "pressure_Pa": _num(r.get("F_palier_N")) / S if S > 0 else math.nan,
                **mats, "h_over_d": flow_thickness_m / d_m, "l_o_over_d": obstacle_width_m / d_m,
                "S_o_m2": S, "area_rule": r.get("area_rule"),
                "time_step_s": _num(num.get("time_step_s")), "steps": steps,
                "grains_mean": pts * wall / steps if steps > 0 else math.nan,
                "plateau_duration_s": dur, "wall_time_s": wall,
                "commit": r.get("commit"), "plugin_version": r.get("plugin_version"),
                "liggghts_version": r.get("liggghts_version"), "deck_sha256": r.get("deck_sha256"),
            })
    return pd.DataFrame(rows)


def material_table(runs: pd.DataFrame) -> pd.DataFrame:
    """The seed means per (study, value, alpha_c, Fr): :data:`TABLE_COLUMNS`, each
    study's rows by value; ``cost_vs_reference`` the wall time over the reference
    row's of the same (study, alpha_c, Fr)."""
    out = []
    if not len(runs):
        return pd.DataFrame(columns=list(TABLE_COLUMNS))
    for (study, value, alpha, fr), g in runs.groupby(["study", "value", "alpha_c", "Fr"], sort=True):
        n = int(g["Cd"].notna().sum())
        row = {"study": study, "parameter": g["parameter"].iloc[0], "value": value,
               "is_reference": bool(g["is_reference"].all()), "alpha_c": alpha, "Fr": fr, "n_seeds": n,
               "Cd": g["Cd"].mean(), "Cd_sd": _sd(g["Cd"]),
               "Cd_sem": _sd(g["Cd"]) / math.sqrt(n) if n > 1 else math.nan,
               "Cd_measured": g["Cd_measured"].mean(),
               "F_palier_N": g["F_palier_N"].mean(), "F_palier_sd_N": _sd(g["F_palier_N"]),
               "pressure_Pa": g["pressure_Pa"].mean(), "pressure_sd_Pa": _sd(g["pressure_Pa"]),
               "S_o_m2": g["S_o_m2"].iloc[0], "area_rule": g["area_rule"].iloc[0],
               "time_step_s": g["time_step_s"].mean(), "steps": g["steps"].mean(),
               "grains_mean": g["grains_mean"].mean(),
               "plateau_duration_min_s": g["plateau_duration_s"].min(),
               "wall_time_s": g["wall_time_s"].sum()}
        for col in (*MATERIAL_COLUMNS, "h_over_d", "l_o_over_d"):
            row[col] = g[col].iloc[0]
        for k in ("commit", "plugin_version", "liggghts_version", "deck_sha256"):
            row[k] = _joined(g[k])
        row["runs"] = ";".join(sorted(g["run"]))
        out.append(row)
    table = pd.DataFrame(out)
    ref = table[table["is_reference"]].set_index(["study", "alpha_c", "Fr"])["wall_time_s"]
    table["cost_vs_reference"] = [
        w / ref.get((s, a, f), math.nan) if (s, a, f) in ref.index else math.nan
        for s, a, f, w in zip(table["study"], table["alpha_c"], table["Fr"], table["wall_time_s"])]
    return table[list(TABLE_COLUMNS)].sort_values(["study", "alpha_c", "Fr", "value"]).reset_index(drop=True)


def plot_study(table: pd.DataFrame, study: dict, out_png, out_svg=None) -> None:
    """Cd and the plateau pressure of one study against its parameter, a line per (alpha_c, Fr)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sub = table[table["study"] == study["name"]]
    par = PARAMETERS[study["parameter"]]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    for (alpha, fr), g in sub.groupby(["alpha_c", "Fr"]):
        g = g.sort_values("value")
        label = f"alpha_c {alpha:g}, Fr {fr:g}"
        a1.errorbar(g["value"], g["Cd"], yerr=g["Cd_sd"], fmt="-o", capsize=3, label=label)
        a2.errorbar(g["value"], g["pressure_Pa"], yerr=g["pressure_sd_Pa"], fmt="-o", capsize=3, label=label)
        ref = g[g["is_reference"]]
        a1.plot(ref["value"], ref["Cd"], "k*", ms=10)
    for ax, ylab in ((a1, "Cd (S_o = l_o min(h_o, h_e))"), (a2, "plateau pressure F / S_o (Pa)")):
        ax.set_xlabel(f"{par.name} ({par.unit})")
        ax.set_ylabel(ylab)
        if par.name == "k_n_N_m":
            ax.set_xscale("log")
        ax.grid(alpha=0.3)
    a1.legend(fontsize=7)
    fig.suptitle(f"{study['name']}: {par.what}; cannon, r44 (error bars: sd of the seeds; *: the base)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(out_png, dpi=130)
    if out_svg:
        fig.savefig(out_svg)
    plt.close(fig)


def cost_lines(runs: pd.DataFrame) -> list[str]:
    """The studies' cost: run wall time per study, and the most expensive value against its base."""
    lines = []
    for study, g in runs.groupby("study", sort=False):
        wall = g["wall_time_s"].sum()
        worst = g.loc[g["wall_time_s"].idxmax()] if g["wall_time_s"].notna().any() else None
        text = f"- {study}: {len(g)} runs, {wall / 60:.1f} min of run wall time"
        if worst is not None:
            text += (f"; the longest: {worst['parameter']} {worst['value']:g} ({worst['wall_time_s']:.0f} s, "
                     f"{worst['grains_mean']:.0f} grains on average, step {worst['time_step_s']:.3g} s)")
        lines.append(text)
    return lines
