"""The obstacle's parametric studies: committed run records -> cd_obstacles.csv,
its plots, the screens against the experiments, and the mobilized domain's
scaling with the obstacle's width.

One row of :func:`obstacle_table` per (obstacle, alpha_c, Fr): the obstacle's
real geometry (from the run's own record: shape, width, height, apex, curvature,
elevation, the meshes' extents, the grain-obstacle friction), the seed mean of
Cd with its between-seed sd, Cd with the (l_o + 2 R_m) width correction, the
plateau force and, for wedges and arcs, its X part carried by the faces'
normal pressure and the rest (friction, and the contacts on edges, whose
normal is no face's: at a sharp apex most of it), the mobilized domain
(dead-zone volume, length, height, extent; the influence length D_c from the
basal velocity; Z at D_c), the studies that hold
the obstacle, and the provenance (commit, LIGGGHTS and plugin versions, deck
hashes, wall time).

Definitions: Cd = F / (0.5 rho Phi U^2 S_o) of the imposed flow (the cannon's
V_i, h_i, Phi_i), S_o from the rule each record carries (``area_rule``); the
width-corrected Cd_wc = Cd l_o / (l_o + 2 R_m) (reference README: the same S_o
with l_o + 2 R_m); h_o / h_e with h_e the injected thickness
(``parametric.flow_thickness_m``).
"""
from __future__ import annotations

import math
from typing import Iterable

import numpy as np
import pandas as pd


__all__ = ["TABLE_COLUMNS", "runs_frame", "obstacle_table", "screens_vs_experiments",
           "width_scaling", "power_fit"]

#: Columns of cd_obstacles.csv, in order.
TABLE_COLUMNS = (
    "obstacle", "studies", "alpha_c", "Fr", "n_seeds", "shape", "width_m", "height_m", "apex_deg",
    "curvature", "elevation_m", "friction_deg", "h_o_over_h_e", "mesh_width_m", "mesh_height_m",
    "mesh_length_m", "S_o_m2", "area_rule", "Cd", "Cd_sd", "Cd_sem", "Cd_wc", "Cd_wc_sd",
    "F_palier_N", "F_palier_sd_N", "F_face_normal_N", "F_face_rest_N", "F_y_N",
    "V_zm_m3", "V_zm_sd_m3", "l_zm_m", "dead_zone_height_m", "dead_zone_extent_m",
    "D_c_influence_m", "D_c_influence_sd_m", "D_peak_m", "Z", "pressure_Pa",
    "wall_time_s", "commit", "plugin_version", "liggghts_version", "deck_sha256", "runs",
)


def _num(v):
    return np.nan if v is None else float(v)


def runs_frame(records: Iterable[dict], flow_thickness_m: float, R_m: float) -> pd.DataFrame:
    """One row per run record, with the geometry, force split and domain flattened."""
    rows = []
    for r in records:
        g = r.get("obstacle_geometry") or {}
        dom = r.get("domain") or {}
        fc = r.get("force_components") or {}
        ext = g.get("mesh_extent_m") or {}
        pairs = ((r.get("overrides") or {}).get("materials") or {}).get("pairs") or {}
        fric = (pairs.get("grain-obstacle") or {}).get("friction_deg")
        w = _num(g.get("width", r.get("obstacle_width_m")))
        h = _num(g.get("height", r.get("obstacle_height_m")))
        cd = _num(r.get("Cd"))
        rows.append({
            "run": r["run"], "obstacle": r["obstacle"], "alpha_c": float(r["alpha_c"]), "Fr": float(r["Fr"]),
            "seed": int(r["seed"]), "shape": g.get("shape"), "width_m": w, "height_m": h,
            "apex_deg": _num(g.get("apex_deg")), "curvature": _num(g.get("curvature")),
            "elevation_m": _num(g.get("elevation")), "friction_deg": 18.0 if fric is None else float(fric),
            "h_o_over_h_e": h / flow_thickness_m,
            "mesh_width_m": _num(ext.get("z")), "mesh_height_m": _num(ext.get("y")),
            "mesh_length_m": _num(ext.get("x")),
            "S_o_m2": _num(r.get("S_o_m2")), "area_rule": r.get("area_rule"),
            "Cd": cd, "Cd_wc": cd * w / (w + 2.0 * R_m),
            "F_palier_N": _num(r.get("F_palier_N")),
            # split per planar face (wedges, arcs): the faces' normal pressure, and the rest
            # of the X force (friction, and contacts on the edges, e.g. a wedge's apex)
            "F_face_normal_N": _num(fc.get("mean_fn_N")), "F_face_rest_N": _num(fc.get("mean_ft_N")),
            "F_y_N": _num(fc.get("mean_fy_N")),
            "V_zm_m3": _num(dom.get("V_zm_m3")), "l_zm_m": _num(dom.get("l_zm_m")),
            "dead_zone_height_m": _num(dom.get("dead_zone_height_m")),
            "dead_zone_extent_m": _num(dom.get("dead_zone_extent_m")),
            "D_c_influence_m": _num(dom.get("D_c_influence_m")), "Z": _num(dom.get("Z")),
            "D_peak_m": _num(dom.get("D_peak_subgrid_m")),
            "wall_time_s": _num(r.get("wall_time_s")), "commit": r.get("commit"),
            "plugin_version": r.get("plugin_version"), "liggghts_version": r.get("liggghts_version"),
            "deck_sha256": r.get("deck_sha256"),
        })
    return pd.DataFrame(rows)


def _sd(x: pd.Series) -> float:
    x = x.dropna()
    return float(x.std(ddof=1)) if len(x) > 1 else math.nan


def _joined(x: pd.Series) -> str:
    return ";".join(sorted({str(v) for v in x if v is not None and v == v}))


def obstacle_table(runs: pd.DataFrame, members: dict[str, list[str]]) -> pd.DataFrame:
    """The seed means per (obstacle, alpha_c, Fr): :data:`TABLE_COLUMNS`."""
    out = []
    first = ("shape", "width_m", "height_m", "apex_deg", "curvature", "elevation_m", "friction_deg",
             "h_o_over_h_e", "mesh_width_m", "mesh_height_m", "mesh_length_m", "S_o_m2", "area_rule")
    mean = ("F_face_normal_N", "F_face_rest_N", "F_y_N", "l_zm_m", "dead_zone_height_m", "dead_zone_extent_m", "Z",
            "D_peak_m")
    for (obst, alpha, fr), g in runs.groupby(["obstacle", "alpha_c", "Fr"], sort=True):
        n = int(g["Cd"].notna().sum())
        row = {"obstacle": obst, "studies": ";".join(members.get(obst, [])), "alpha_c": alpha, "Fr": fr,
               "n_seeds": n}
        for k in first:
            row[k] = g[k].iloc[0]
        row.update({"Cd": g["Cd"].mean(), "Cd_sd": _sd(g["Cd"]),
                    "Cd_sem": _sd(g["Cd"]) / math.sqrt(n) if n > 1 else math.nan,
                    "Cd_wc": g["Cd_wc"].mean(), "Cd_wc_sd": _sd(g["Cd_wc"]),
                    "F_palier_N": g["F_palier_N"].mean(), "F_palier_sd_N": _sd(g["F_palier_N"]),
                    "V_zm_m3": g["V_zm_m3"].mean(), "V_zm_sd_m3": _sd(g["V_zm_m3"]),
                    "D_c_influence_m": g["D_c_influence_m"].mean(),
                    "D_c_influence_sd_m": _sd(g["D_c_influence_m"]),
                    "pressure_Pa": g["F_palier_N"].mean() / row["S_o_m2"],
                    "wall_time_s": g["wall_time_s"].sum()})
        for k in mean:
            row[k] = g[k].mean()
        for k in ("commit", "plugin_version", "liggghts_version", "deck_sha256"):
            row[k] = _joined(g[k])
        row["runs"] = ";".join(sorted(g["run"]))
        out.append(row)
    return pd.DataFrame(out, columns=list(TABLE_COLUMNS))


def screens_vs_experiments(table: pd.DataFrame, experiments: pd.DataFrame, bead_type: str = "B") -> pd.DataFrame:
    """The study's screens against the lab (experiments_force.csv, one bead
    type): each screen's Cd relative to r44's, in the lab (both Phi
    assumptions give the same ratio) and here per alpha_c (the lab beads are
    dry: the alpha_c 0 rows are the comparison, the others what cohesion
    changes). The lab flows at Fr_wall about 5, near the cannon's 4.8."""
    lab = experiments[experiments["bead_type"] == bead_type].set_index("screen")
    rows = []
    for alpha, g in table.groupby("alpha_c"):
        g = g.set_index("obstacle")
        if "r44" not in g.index:
            continue
        for scr in lab.index:
            if scr not in g.index:
                continue
            rows.append({"screen": scr, "alpha_c": alpha, "Fr": g.loc[scr, "Fr"],
                         "Cd": g.loc[scr, "Cd"], "Cd_sd": g.loc[scr, "Cd_sd"],
                         "Cd_over_r44": g.loc[scr, "Cd"] / g.loc["r44", "Cd"],
                         "Cd_lab_phi040": lab.loc[scr, "Cd_Phi_0.40"], "Cd_lab_phi059": lab.loc[scr, "Cd_Phi_0.59"],
                         "lab_Cd_over_r44": lab.loc[scr, "Cd_Phi_0.40"] / lab.loc["r44", "Cd_Phi_0.40"],
                         "F_N": g.loc[scr, "F_palier_N"], "F_lab_N": lab.loc[scr, "F_palier_N"],
                         "S_o_m2": g.loc[scr, "S_o_m2"], "S_o_lab_m2": lab.loc[scr, "S_o_m2"]})
    cols = ["screen", "alpha_c", "Fr", "Cd", "Cd_sd", "Cd_over_r44", "Cd_lab_phi040", "Cd_lab_phi059",
            "lab_Cd_over_r44", "F_N", "F_lab_N", "S_o_m2", "S_o_lab_m2"]
    df = pd.DataFrame(rows, columns=cols)          # the columns even before r44 is computed
    df["ratio_diff"] = df["Cd_over_r44"] / df["lab_Cd_over_r44"] - 1.0
    return df


def power_fit(x: np.ndarray, y: np.ndarray) -> dict:
    """y = c x^p by least squares in log space: {p, p_lo, p_hi (95 %), c, r2, n}."""
    from scipy import stats
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    x, y = x[ok], y[ok]
    n = len(x)
    if n < 3 or np.ptp(np.log(x)) == 0:
        return {"p": math.nan, "p_lo": math.nan, "p_hi": math.nan, "c": math.nan, "r2": math.nan, "n": n}
    res = stats.linregress(np.log(x), np.log(y))
    t = stats.t.ppf(0.975, n - 2)
    return {"p": float(res.slope), "p_lo": float(res.slope - t * res.stderr),
            "p_hi": float(res.slope + t * res.stderr), "c": float(math.exp(res.intercept)),
            "r2": float(res.rvalue ** 2), "n": n}


def width_scaling(runs: pd.DataFrame, obstacles: list[str]) -> pd.DataFrame:
    """The mobilized domain and the pressure against the obstacle's width l_o
    (the width study's obstacles of one height), per alpha_c: exponents p of
    y = c l_o^p over the per-seed points, for the dead zone's volume V_zm, its
    length l_zm, height and upstream extent, the influence length D_c, the
    mean pressure F / S_o and Cd. Kyburz et al. (2022) report, for cohesive
    DEM avalanches, a mobilized domain proportional to the obstacle's width
    and a pressure falling non-linearly with it: a domain whose lengths scale
    as l_o has p = 1 for its lengths (extent, D_c) and, the obstacle's height
    fixed, a volume between p = 1 (depth bounded by the height) and 2; a
    falling pressure has p < 0."""
    sub = runs[runs["obstacle"].isin(obstacles)]
    rows = []
    for alpha, g in sub.groupby("alpha_c"):
        pressure = g["F_palier_N"] / g["S_o_m2"]
        for name, y in (("V_zm_m3", g["V_zm_m3"]), ("l_zm_m", g["l_zm_m"]),
                        ("dead_zone_extent_m", g["dead_zone_extent_m"]),
                        ("dead_zone_height_m", g["dead_zone_height_m"]),
                        ("D_c_influence_m", g["D_c_influence_m"]), ("D_peak_m", g["D_peak_m"]),
                        ("pressure_Pa", pressure),
                        ("Cd", g["Cd"])):
            f = power_fit(g["width_m"].to_numpy(), np.asarray(y, float))
            rows.append({"alpha_c": alpha, "quantity": name, **f})
    return pd.DataFrame(rows)


def ratio_table(table: pd.DataFrame, reference: str = "r44") -> pd.DataFrame:
    """Each obstacle's shape ratio Cd / Cd_reference at every (alpha_c, Fr) both were
    computed at: columns obstacle, alpha_c, Fr, ratio, ratio_sd_ln (of the two seed
    means), n_seeds (the fewer), the look-up's ratios (postproc.atlas.obstacles)."""
    import math
    from .atlas.obstacles import _ratio_nodes
    rows = []
    for obst in sorted(set(table["obstacle"].astype(str)) - {reference}):
        for a in sorted(set(table.loc[table["obstacle"].astype(str) == obst, "alpha_c"].astype(float))):
            for fr, y, var, n in _ratio_nodes(table, obst, a, reference):
                rows.append({"obstacle": obst, "alpha_c": a, "Fr": fr, "ratio": math.exp(y),
                             "ratio_sd_ln": math.sqrt(var) if math.isfinite(var) else float("nan"), "n_seeds": n})
    return pd.DataFrame(rows, columns=["obstacle", "alpha_c", "Fr", "ratio", "ratio_sd_ln", "n_seeds"])
