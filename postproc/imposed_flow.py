"""Fr and Cd of the flow a scene imposes (the cannon's injection, the slow
drag's speed through its bed), beside the ones measured at D_c: the sweep's
table and the validation runs report both (docs/decisions/0024)."""
from __future__ import annotations

from pathlib import Path

import yaml

from decks.samples import sample_path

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
        bed = params.get("bed")
        if bed is not None:
            # the bed on the obstacle's path before it arrives, as the deck measured it
            # (decks.samples.bed_in_box; issue 30)
            return {"U_m_s": float(params["drag"]["speed"]), "h_m": float(bed["h_e_m"]),
                    "Phi": float(bed["Phi"]), "n_grains_path": int(bed["n_grains"]),
                    "source": "slow drag (obstacle speed; h_e and Phi of the bed on the obstacle's path)"}
        # a run rendered before the bed was measured on the path: the whole sample's
        # description (params.yaml names the sample from the run folder)
        desc = sample_path(params, run_dir).with_name("sample.yaml")
        if not desc.exists():
            return None
        whole = yaml.safe_load(desc.read_text())
        return {"U_m_s": float(params["drag"]["speed"]), "h_m": float(whole["thickness"]),
                "Phi": float(whole["solid_fraction"]),
                "source": f"slow drag (obstacle speed, bed {Path(params['sample']).with_name('sample.yaml')})"}
    return None


def imposed_values(summary: dict, params: dict, flow: dict) -> dict:
    """Fr and Cd from the imposed flow, with the same reference-area rule; and Cd
    under each of the two conventions the reference names (``Cd_S_min``: S_o =
    l_o min(h_o, h_e), the experiments'; ``Cd_S_max``: l_o max(h_o, h_e), the
    cannon chapter's), which differ where the obstacle stands out of the flow."""
    pp = params.get("postproc", {})
    o = params["obstacle"]
    g = float(params.get("gravity", 9.81))
    F = summary.get("F_palier_N")

    def area_and_cd(choice):
        a = reference_area(float(o["width"]), float(o["height"]), flow["h_m"], choice,
                           bool(pp.get("width_correction", False)),
                           float(params["grain"]["mean_radius"]), o.get("shape") or "flat")
        cd = drag_coefficient(F, float(params["grain"]["density"]), flow["Phi"], flow["U_m_s"],
                              a["S_o_m2"]) if F else None
        return a, cd

    area, cd = area_and_cd(pp.get("reference_area", "min"))
    by_rule = {f"Cd_S_{c}": area_and_cd(c)[1] for c in ("min", "max")}
    return {**flow, "Fr": froude(flow["U_m_s"], flow["h_m"], g), "Cd": cd, **by_rule,
            "reference_area": area}

