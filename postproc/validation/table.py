"""The validation table: our cannon and full-flume runs against the study
(numerical_results.yaml) and the laboratory (experiments_*.csv).

Rows: quantity, unit, reference, ours, rel_diff = (ours - ref)/|ref|,
tolerance (the issue's target, or the study's own agreement), pass,
reference_source, note (postproc.validation.checks.compare_row).  A missing full-size
run is reported as such.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from postproc.validation.checks import centre_mass_flux, compare_row, profile_vs_experiment, rel_diff
from postproc.granular import profile_layers
from postproc.tables import fmt, fmt_pass, fmt_value, markdown_rows

from .variants import changed_keys

__all__ = ["load", "read_reference", "cannon_rows", "flume_rows", "layer_rows", "deviation_rows",
           "departure_label", "wall_time_text", "validation_table", "table_markdown"]


def load(path):
    p = Path(path)
    return json.loads(p.read_text()) if p and p.exists() else None


def cannon_rows(results: list[dict], ref: dict) -> list[dict]:
    cv = ref["cannon_validation"]
    ff = ref["full_flume_simulation"]["force_plateau"]["value"]
    by = {r["spec"]["obstacle"]: r for r in results if r and r.get("status") == "ok"}
    rows = []
    r44 = by.get("r44", {}).get("summary", {})
    F44 = r44.get("F_palier_N")
    rows.append(compare_row("cannon r44: F_palier", cv["force_plateau_r44"]["value"], F44, 0.10,
                            "numerical_results cannon_validation.force_plateau_r44",
                            "target: within 10 % of the study's cannon", "N"))
    rows.append(compare_row("cannon r44: F_palier vs the study's full flume", ff, F44, None,
                            "numerical_results full_flume_simulation.force_plateau",
                            f"study's cannon: {cv['force_plateau_r44']['vs_full_flume']:+.3f}", "N"))
    imp44 = r44.get("imposed") or {}
    rows.append(compare_row("cannon r44: Cd (injected U, Phi, h) vs the study's full-flume centre Cd",
                            ref["full_flume_simulation"]["Fr_and_Cd"]["centre_numerical"]["Cd"], imp44.get("Cd"),
                            None, "full_flume_simulation.Fr_and_Cd.centre_numerical",
                            f"same U, Phi, h (Fr {imp44.get('Fr', float('nan')):.3f} vs 5.850)", "-"))
    tall = by.get("tall", {}).get("summary", {})
    # Not a pass/fail row: the digest gives only the tall cannon's +6.1 % over
    # the study's full flume with the same (tall, not overtopped) obstacle, whose
    # force it does not give; the r44 flume force is a stand-in, not a reference.
    rows.append(compare_row("cannon tall 4w x 12h: F_palier vs a stand-in (r44 flume force x 1.061)",
                            ff * (1 + cv["tall_obstacle_4w_12h"]["vs_full_flume"]),
                            tall.get("F_palier_N"), None,
                            "full_flume force_plateau x (1 + tall vs_full_flume)",
                            "stand-in: the digest has no full-flume force on the tall obstacle, which is "
                            "not overtopped and takes more than r44", "N"))
    if tall.get("F_palier_N") and F44:
        rows.append(compare_row("cannon tall / r44 force ratio", None, tall["F_palier_N"] / F44, None, "",
                                "the tall obstacle holds back the overflow that passes over r44", "-"))
    wide = by.get("wide", {}).get("summary", {})
    Fw = wide.get("F_palier_N")
    rows.append(compare_row("cannon wide 10w x 4h: F_palier", None, Fw, None, "",
                            "no absolute reference (the study: +10 % over its full flume with the same "
                            "obstacle, not in the digest)", "N"))
    if Fw and F44:
        rows.append(compare_row("cannon wide / r44 force ratio", None, Fw / F44, None, "",
                                "width ratio 2.5; a ratio below 2.5 = less force per unit width", "-"))
    for name, s in (("r44", r44), ("tall", tall), ("wide", wide)):
        if s.get("F_palier_N"):
            rows.append(compare_row(f"cannon {name}: F_palier SEM / F_palier", None,
                                    s["F_palier_sem_N"] / s["F_palier_N"], None, "",
                                    "block-average standard error of the plateau mean", "-"))
        imp = s.get("imposed") or {}
        if imp.get("Cd"):
            rows.append(compare_row(f"cannon {name}: Cd (injection U, Phi, h; S_o = l_o min(h_o, h))",
                                    None, imp["Cd"], None, "", f"Fr = {imp['Fr']:.3g}", "-"))
    return rows


def flume_rows(res: dict, ref: dict, exp_flow: pd.DataFrame, exp_force: pd.DataFrame, label: str,
               params: dict) -> list[dict]:
    """Rows of one flume run; ``params``: the reference parameters.yaml."""
    rows = []
    if not res or res.get("status") != "ok":
        msg = "not run" if not res else f"{res.get('status')}: {res.get('message', '')[:200]}"
        rows.append(compare_row(f"full flume ({label})", None, None, None, "", msg))
        return rows
    s = res["summary"]
    ffs = ref["full_flume_simulation"]
    lab = exp_force[(exp_force.bead_type == "B") & (exp_force.screen == "r44")].iloc[0]
    lab_F = ref["experiments"]["force_plateau_r44_B"]["value"]
    F = s.get("F_palier_N")
    rows.append(compare_row(f"full flume ({label}): F_palier vs laboratory", lab_F, F, 0.05,
                            "numerical_results experiments.force_plateau_r44_B",
                            f"experiments_force.csv r44: {lab['F_palier_N']} N", "N"))
    rows.append(compare_row(f"full flume ({label}): F_palier vs the study", ffs["force_plateau"]["value"], F, None,
                            "numerical_results full_flume_simulation.force_plateau", "", "N"))
    at = ffs["at_D_c"]
    rows.append(compare_row(f"full flume ({label}): D_c", ffs["influence_length_D_c"]["value"], s.get("D_c_m"),
                            0.10, "full_flume_simulation.influence_length_D_c",
                            "ours: " + (s.get("influence") or {}).get("source", "?"), "m"))
    D_vertex = (s.get("influence") or {}).get("D_peak_subgrid_m")
    if D_vertex is not None:
        rows.append(compare_row(f"full flume ({label}): basal-velocity maximum vs the study's D_c",
                                ffs["influence_length_D_c"]["value"], D_vertex, None,
                                "full_flume_simulation.influence_length_D_c",
                                "information: the vertex of a parabola through the grid maximum and "
                                "its neighbours (D_c is chosen by eye in the study)", "m"))
    # values at the study's D_c = 15 cm (so that they compare like for like)
    a15 = (res.get("at_D_o") or {}).get("0.15") or {}
    src = a15 if a15 else s
    where = "at D_o = 15 cm" if a15 else "at our D_c"
    # and at our own D_c (the target reads "h, U, Phi at D_c"), when it is not 15 cm
    stations = [(where, src, "")]
    if a15 and s.get("D_c_m") is not None and abs(float(s["D_c_m"]) - 0.15) > 1e-9:
        stations.append(("at our D_c", s, f"D_c = {100 * float(s['D_c_m']):.3g} cm"))
    for at_where, values, note in stations:
        for q, key, k, unit in (("h", "h_c", "h_m", "m"), ("U", "U_c", "U_m_s", "m/s"),
                                ("Phi", "Phi_c", "Phi", "-")):
            rows.append(compare_row(f"full flume ({label}): {q} {at_where}", at[key], values.get(k), 0.10,
                                    f"full_flume_simulation.at_D_c.{key}", note, unit))
    # mass flux through the centre section at D_c (rho_s Phi h U w): the reservoir's discharge
    rho, w = float(params["grains"]["density"]), float(params["flume"]["width"])
    q_ref = centre_mass_flux({"Phi": at["Phi_c"], "h_m": at["h_c"], "U_m_s": at["U_c"]}, rho, w)
    q = centre_mass_flux(src, rho, w)
    rows.append(compare_row(f"full flume ({label}): mass flux {where} (rho_s Phi h U w)", q_ref, q, None,
                            "from full_flume_simulation.at_D_c", "centre values over the channel width", "kg/s"))
    rd = res.get("reservoir_discharge") or {}
    if rd.get("peak_mass_flux_at_section_kg_s") is not None:
        rows.append(compare_row(f"full flume ({label}): peak mass flux across D_o = "
                                f"{100 * rd['section_D_o_m']:.3g} cm (whole width)", q_ref,
                                rd["peak_mass_flux_at_section_kg_s"], None, "from full_flume_simulation.at_D_c",
                                "sum of m vx in a 2 cm slab / 2 cm, particle snapshots", "kg/s"))
    hg = res.get("hydrograph") or {}
    if hg:
        rows.append(compare_row(f"full flume ({label}): force duration (smoothed F >= 10 % of its peak)", None,
                                hg["duration_s"], None, "",
                                f"peak {hg['peak_N']:.3g} N at {hg['t_peak_s']:.3g} s; the study's run: "
                                "a steady plateau, 1.5-2 s in all (scenes.md)", "s"))
    if rd.get("t_half_empty_s") is not None:
        rows.append(compare_row(f"full flume ({label}): reservoir half empty at", None, rd["t_half_empty_s"], None,
                                "", f"90 % empty at {fmt_value(rd.get('t_90pc_empty_s'), 3)} s (mass upstream of the "
                                "gate, particle snapshots)", "s"))
    cw = ffs["Fr_and_Cd"]
    rows.append(compare_row(f"full flume ({label}): Fr centre", cw["centre_numerical"]["Fr"], s.get("Fr"), None,
                            "Fr_and_Cd.centre_numerical", "at our D_c", "-"))
    rows.append(compare_row(f"full flume ({label}): Cd centre", cw["centre_numerical"]["Cd"], s.get("Cd"), None,
                            "Fr_and_Cd.centre_numerical", "at our D_c, S_o = l_o min(h_o, h)", "-"))
    rows.append(compare_row(f"full flume ({label}): Fr wall", cw["wall_numerical_and_experimental"]["Fr"],
                            s.get("Fr_wall"), None, "Fr_and_Cd.wall_numerical_and_experimental", "", "-"))
    rows.append(compare_row(f"full flume ({label}): Cd wall", cw["wall_numerical_and_experimental"]["Cd"],
                            s.get("Cd_wall"), None, "Fr_and_Cd.wall_numerical_and_experimental", "", "-"))
    rows += layer_rows(s, ref, label, params)
    eB = exp_flow[exp_flow.bead_type == "B"].sort_values("D_o_cm")
    tv = s.get("thickness_vs_D_o") or {}
    h_ours = profile_vs_experiment(tv.get("D_o_m", []), tv.get("h_m", []), eB.D_o_cm / 100) \
        if tv else np.full(len(eB), np.nan)
    def station(D_o_cm):
        return (res.get("at_D_o") or {}).get(f"{D_o_cm / 100:g}") or {}
    for (_, e), h in zip(eB.iterrows(), h_ours):
        tol = 0.05 if e.D_o_cm <= 20 else 0.15
        st = station(e.D_o_cm)
        sem = st.get("h_sem_m")
        err = (f"; ours +- {sem / (e.h_palier_cm / 100):.1%} of the lab's (standard error over "
               f"{st.get('h_n_snapshots')} snapshots)" if sem is not None and math.isfinite(sem) else "")
        rows.append(compare_row(f"full flume ({label}): thickness at D_o = {e.D_o_cm:g} cm", e.h_palier_cm / 100,
                                h, tol, "experiments_flow.csv B",
                                "tolerance: the study's agreement (5 % near, 15 % upstream)" + err, "m"))
    for _, e in eB.iterrows():
        tol = 0.05 if e.D_o_cm <= 20 else 0.15
        st = station(e.D_o_cm)
        v, own, hw = st.get("U_wall_m_s"), st.get("U_wall_own_depth_m_s"), st.get("h_wall_m")
        diag = (f"; over the wall column's own depth ({100 * hw:.2f} cm), a diagnostic: {own:.4g} m/s "
                f"({rel_diff(own, e.wall_velocity_depth_mean_m_s):+.1%})"
                if own is not None and hw is not None and math.isfinite(own) else "")
        rows.append(compare_row(f"full flume ({label}): wall velocity (depth mean) at D_o = {e.D_o_cm:g} cm",
                                e.wall_velocity_depth_mean_m_s, v, tol, "experiments_flow.csv B",
                                "tolerance: the study's agreement (5 % near, 15 % upstream); over the "
                                "centre's h" + diag, "m/s"))
    return rows


def about_values(text: str) -> list[float]:
    """The numbers of a digest's "about X ..." sentence, in order."""
    return [float(v) for v in re.findall(r"about (\d+(?:\.\d+)?)", text)]


def layer_rows(s: dict, ref: dict, label: str, params: dict) -> list[dict]:
    """The flow's layers at our D_c (profiles_at_D_c; layers one mean grain
    diameter thick, from the reference ``params``) against the digest's qualitative figures: the lab's side-wall
    profile and basal velocities (bead B), the study's Phi layering."""
    prof = s.get("profiles_at_D_c")
    if not prof or s.get("h_m") is None:
        return []
    d_m = 2.0 * float(params["grains"]["mean_radius"])
    L = profile_layers(prof["y_m"], prof["u_centre_m_s"], prof["u_wall_m_s"], prof["y_phi_m"],
                       prof["phi"], float(s["h_m"]), d_m)
    ex, ffs = ref.get("experiments") or {}, ref.get("full_flume_simulation") or {}
    layers = f"layers one diameter thick: basal 0-{100 * d_m:.2g} cm, top h - {100 * d_m:.2g} cm to h"
    rows = []
    for key, q, ours, note in (
            ("velocity_base_vs_surface_B", "wall profile at our D_c: top-layer minus basal-layer velocity",
             L["u_wall_top_minus_base_m_s"],
             f"lab side-wall profile, about; ours {L['u_wall_base_m_s']:.3g} -> {L['u_wall_top_m_s']:.3g} m/s"),
            ("velocity_wall_vs_centre_base_B", "basal-layer velocity at our D_c: centre minus side wall",
             L["u_centre_minus_wall_base_m_s"],
             f"lab, about; ours {L['u_centre_base_m_s']:.3g} - {L['u_wall_base_m_s']:.3g} m/s")):
        if key in ex:
            rows.append(compare_row(f"full flume ({label}): {q}", about_values(ex[key])[0], ours, None,
                                    f"numerical_results experiments.{key}", f"{note}; {layers}", "m/s"))
    if "solid_fraction_layers_near_obstacle" in ffs:
        basal, middle = about_values(ffs["solid_fraction_layers_near_obstacle"])[:2]
        for q, r_, ours in (("basal layer", basal, L["phi_basal"]), ("middle layers", middle, L["phi_middle"])):
            rows.append(compare_row(f"full flume ({label}): Phi of the {q} at our D_c", r_, ours, None,
                                    "full_flume_simulation.solid_fraction_layers_near_obstacle",
                                    f"the study's, about; middle: d to h - d; {layers}", "-"))
    return rows


def deviation_rows(red: dict, full: dict) -> list[dict]:
    if not (red and full and red.get("status") == "ok" and full.get("status") == "ok"):
        return [compare_row("reduced vs full-size flume", None, None, None, "",
                            "full-size run not available (snakemake full_flume_validation)")]
    rows = []
    for k, unit in (("F_palier_N", "N"), ("D_c_m", "m"), ("h_m", "m"), ("U_m_s", "m/s"), ("Phi", "-"),
                    ("Fr", "-"), ("Cd", "-")):
        rows.append(compare_row(f"reduced vs full-size flume: {k}", full["summary"].get(k),
                                red["summary"].get(k), None, "our full-size run", "", unit))
    if red.get("hydrograph") and full.get("hydrograph"):
        rows.append(compare_row("reduced vs full-size flume: force duration", full["hydrograph"]["duration_s"],
                                red["hydrograph"]["duration_s"], None, "our full-size run",
                                "smoothed F >= 10 % of its peak", "s"))
    return rows


def wall_time_text(res: dict) -> str:
    """A run's wall time (s); a run resumed from restarts gives its total over
    segments, counting the time a killed segment spent past its last restart."""
    segs = res.get("wall_time_segments") or []
    if len(segs) > 1:
        total = sum(float(s["wall_s"]) for s in segs)
        return (f"{fmt_value(total, 4)} s wall in {len(segs)} segments ({total / 3600:.2f} h; "
                f"this segment {fmt_value(res.get('wall_time_s'), 4)} s, resumed from {res.get('resumed_from')})")
    return f"{fmt_value(res.get('wall_time_s'), 3)} s wall"


def departure_label(res: dict, base: dict | None) -> str:
    """The row label of a full-size variant: its name and what it changes
    from the untuned full-size run ``base`` (its result, if there)."""
    def over(r):
        return (r.get("spec") or {}).get("overrides") or {}
    name = str(res.get("run", "variant")).removeprefix("flume_full_")
    what = ", ".join(f"{k} {v}" for k, v in sorted(changed_keys(over(res), over(base or {})).items()))
    return f"full size, {name}, departure{': ' + what if what else ''}"


def table_markdown(df: pd.DataFrame, runs: dict) -> str:
    """The table's Markdown section, with the runs' wall times."""
    lines = ["## Validation against the reference study and the experiments", "",
             "Untuned: the study's parameters (parameters.yaml), nothing adjusted to a target, "
             "except the rows labelled *departure*: a documented change of one parameter, to "
             "reach one of the study's inputs, listed after the untuned figure. "
             "rel. diff = (ours - reference) / reference; tolerance = the issue's target or the "
             "study's own experiment-vs-simulation agreement; '–' = none given.", ""]
    lines += markdown_rows(
        ["quantity", "reference", "ours", "rel. diff", "tolerance", "pass", "note"],
        [[f"{r.quantity} [{r.unit}]", fmt_value(r.reference), fmt_value(r.ours), fmt(r.rel_diff, "+.1%"),
          fmt(r.tolerance, ".0%"), fmt_pass(r["pass"]), r.note] for _, r in df.iterrows()])
    lines += ["", "Runs (wall time on this machine, 2 cores shared):", ""]
    for name, res in runs.items():
        if res:
            lines.append(f"- `{name}`: {res.get('status')}, {wall_time_text(res)}, "
                         f"{res.get('ranks')} ranks, {res.get('steps')} steps")
        else:
            lines.append(f"- `{name}`: not run")
    return "\n".join(lines) + "\n"


def read_reference(ref_dir: Path) -> dict:
    """The reference study's digest in ``ref_dir``: numerical_results.yaml
    (``ref``), parameters.yaml (``params``), experiments_flow.csv and
    experiments_force.csv (``exp_flow``, ``exp_force``)."""
    ref_dir = Path(ref_dir)
    return {"ref": yaml.safe_load((ref_dir / "numerical_results.yaml").read_text()),
            "params": yaml.safe_load((ref_dir / "parameters.yaml").read_text()),
            "exp_flow": pd.read_csv(ref_dir / "experiments_flow.csv"),
            "exp_force": pd.read_csv(ref_dir / "experiments_force.csv")}


def validation_table(reference: dict, cannons: list[dict], red: dict | None, full: dict | None = None,
                     departures: dict | None = None) -> tuple[pd.DataFrame, dict]:
    """(the table, its runs by name) from the results of the cannons, the
    reduced flume ``red`` and, when given, the full-size flume and the
    full-size variants that depart from the study's parameters to reach one
    of its inputs (config full_flume.departures, results by run name: rows
    after the untuned ones)."""
    ref, params = reference["ref"], reference["params"]
    exp_flow, exp_force = reference["exp_flow"], reference["exp_force"]
    rows = cannon_rows(cannons, ref)
    if full:
        rows += flume_rows(full, ref, exp_flow, exp_force, "full size", params)
    rows += flume_rows(red, ref, exp_flow, exp_force, "reduced", params)
    rows += deviation_rows(red, full)
    departures = departures or {}
    for dep in departures.values():
        rows += flume_rows(dep, ref, exp_flow, exp_force, departure_label(dep, full), params)
    F_ours_flume = (full or red or {}).get("summary", {}).get("F_palier_N") if (full or red) else None
    by = {r["spec"]["obstacle"]: r for r in cannons if r and r.get("status") == "ok"}
    if F_ours_flume and "r44" in by:
        rows.append(compare_row("cannon r44 vs our own full flume", F_ours_flume,
                                by["r44"]["summary"]["F_palier_N"], None, "our flume run",
                                f"study: {ref['cannon_validation']['force_plateau_r44']['vs_full_flume']:+.3f}", "N"))
    runs = {**{f"cannon_{k}": v for k, v in by.items()}, "flume_reduced": red, "flume_full": full, **departures}
    return pd.DataFrame(rows), runs
