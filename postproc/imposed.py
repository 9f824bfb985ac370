"""Fr and Cd of the flow a scene imposes (the cannon's injection, the slow
drag's speed through its bed), beside the ones measured at D_c: the sweep's
table and the validation runs report both (docs/decisions/0024)."""
from __future__ import annotations

from pathlib import Path

import yaml

from decks.scenes import sample_path

from .dimensionless import drag_coefficient, froude, reference_area

__all__ = ["imposed_flow", "imposed_values"]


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

