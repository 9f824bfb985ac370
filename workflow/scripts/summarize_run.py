#!/usr/bin/env python3
"""Reduce one run folder (postproc.reduce_run) into summary.json, with the
sweep's labels and the run's provenance, and plot its force history.

    python workflow/scripts/summarize_run.py RUN_DIR OUT_JSON --labels JSON --reduction JSON
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import yaml  # noqa: E402

from decks.scenes import sample_path  # noqa: E402
from postproc.dimensionless import drag_coefficient, froude, reference_area  # noqa: E402
from postproc.dumpio import read_force_series  # noqa: E402
from postproc.forces import moving_average_centered  # noqa: E402
from postproc.plots import plot_force_history  # noqa: E402
from postproc.run import load_params, reduce_run  # noqa: E402
from postproc.views import side_view, snapshot_near, write_vtk_points  # noqa: E402


def imposed_flow(params: dict, run_dir: Path | None = None) -> dict | None:
    """U (m/s), h (m), Phi of the flow the scene imposes: the cannon's
    injection (V_i, h_i, Phi_i: the study sets Fr through V_i) or the slow
    drag's obstacle speed through the bed (thickness and solid fraction of
    the bed)."""
    scene = params.get("scene")
    if scene == "cannon":
        c = params["cannon"]
        return {"U_m_s": float(c["V_i"]), "h_m": float(c["h_i"]), "Phi": float(c["Phi_i"]),
                "source": "cannon injection (V_i, h_i, Phi_i)"}
    if scene == "slow_drag":
        # the bed is the deposit sample: its description sits next to it
        # (params.yaml names the sample from the run folder)
        desc = sample_path(params, run_dir).with_name("sample.yaml")
        if not desc.exists():
            return None
        bed = yaml.safe_load(desc.read_text())
        return {"U_m_s": float(params["drag"]["speed"]), "h_m": float(bed["thickness"]),
                "Phi": float(bed["solid_fraction"]),
                "source": f"slow drag (obstacle speed, bed {Path(params['sample']).with_name('sample.yaml')})"}
    return None


def imposed_values(summary: dict, params: dict, flow: dict) -> dict:
    """Fr and Cd from the imposed flow, with the same reference-area rule."""
    pp = params.get("postproc", {})
    o = params["obstacle"]
    area = reference_area(float(o["width"]), float(o["height"]), flow["h_m"],
                          pp.get("reference_area", "min"), bool(pp.get("width_correction", False)),
                          float(params["grain"]["mean_radius"]), o.get("shape") or "flat")
    g = float(params.get("gravity", 9.81))
    F = summary.get("F_palier_N")
    return {**flow, "Fr": froude(flow["U_m_s"], flow["h_m"], g),
            "Cd": drag_coefficient(F, float(params["grain"]["density"]), flow["Phi"], flow["U_m_s"],
                                   area["S_o_m2"]) if F else None,
            "reference_area": area}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--labels", default="{}")
    ap.add_argument("--reduction", default="{}", help="postproc options (JSON)")
    ap.add_argument("--force-plot", type=Path)
    ap.add_argument("--side-view", type=Path, help="PNG: side view at the plateau middle, by speed")
    ap.add_argument("--vtk", type=Path, help="VTK points of the same snapshot (ParaView)")
    args = ap.parse_args(argv)
    params = load_params(args.run_dir)
    params.setdefault("postproc", {}).update(json.loads(args.reduction))
    if params.get("scene") == "cannon":
        # the cannon injects the flow at D_tir: measure there (the study's D_c)
        params["postproc"].setdefault("D_c", float(params["cannon"]["D_tir"]))
    summary = reduce_run(args.run_dir, params)
    # Fr and Cd of the table: of the imposed flow (cannon injection, slow-drag
    # speed; the study's convention) or of the flow measured at D_c
    flow = imposed_flow(params, args.run_dir)
    if flow is not None:
        summary["imposed"] = imposed_values(summary, params, flow)
    basis = params["postproc"].get("flow_values", "imposed")
    summary["measured"] = {k: summary.get(k) for k in ("Fr", "Cd", "U_m_s", "h_m", "Phi", "reference_area")}
    if basis == "imposed" and flow is not None:
        for k in ("Fr", "Cd", "U_m_s", "h_m", "Phi", "reference_area"):
            summary[k] = summary["imposed"][k]
    summary["flow_values"] = basis if flow is not None else "measured"
    prov_path = args.run_dir / "provenance.json"
    prov = json.loads(prov_path.read_text()) if prov_path.exists() else {}
    o = params.get("obstacle") or {}
    summary["obstacle_geometry"] = {k: o.get(k) for k in ("screen", "shape", "width", "height", "depth",
                                                         "elevation", "apex_deg", "curvature", "z_centre")}
    # an apex is a wedge's, a curvature an arc's (the other shapes carry the defaults)
    for k, shape in (("apex_deg", "wedge"), ("curvature", "arc")):
        if o.get("shape") != shape:
            summary["obstacle_geometry"][k] = None
    out = {**json.loads(args.labels), **summary, "provenance": prov}
    args.out.write_text(json.dumps(out, indent=1, default=float))
    if args.force_plot:
        f = read_force_series(args.run_dir / "force.csv")
        t, fx = np.asarray(f["time_s"]), np.asarray(f["fx_N"])
        sm = moving_average_centered(t, fx, params["postproc"].get("dt_s", 0.025))
        pl = summary.get("plateau") or {}
        win = (pl.get("t_start_s"), pl.get("t_end_s"))
        plot_force_history(t, fx, sm, args.force_plot, plateau=win if None not in win else None,
                           F_palier_N=summary.get("F_palier_N"), title=args.run_dir.name)
    if args.side_view or args.vtk:
        pl = summary.get("plateau") or {}
        t_mid = 0.5 * (pl["t_start_s"] + pl["t_end_s"]) if pl.get("t_end_s") else 0.0
        snap = snapshot_near(args.run_dir, t_mid, float(params["time_step"]))
        if args.side_view:
            side_view(snap, args.side_view, obstacle=params.get("obstacle"),
                      title=f"{args.run_dir.name}: t = {snap.time_s(float(params['time_step'])):.3f} s "
                            f"(plateau), obstacle's z range")
        if args.vtk:
            write_vtk_points(snap, args.vtk)
    return 0


if __name__ == "__main__":
    from postproc.errors import install_warning_format
    install_warning_format()        # run logs name no path of this machine
    raise SystemExit(main())
