"""Froude number, reference area and drag coefficient (scenes.md section 6, README).

* ``Fr = U / sqrt(g h)``: U the depth-averaged velocity (m/s) and h the steady
  thickness (m) at D_c; g (m/s^2) is the full gravity magnitude 9.81, not its
  component normal to the inclined base (this is what reproduces the study's
  Fr = 5.850 for U = 3.2 m/s, h = 3.05 cm).
* ``Cd = F / (0.5 rho Phi U^2 S_o)``: F the plateau force (N), rho the grain
  density (kg/m^3), Phi the mean solid fraction and U the mean velocity at D_c.
* ``S_o = l_eff * h_ref``: ``h_ref = min(h_o, h_e)`` (default; the experiments'
  projected area of the undisturbed flow on the obstacle) or ``max(h_o, h_e)``
  (the cannon chapter), h_o the obstacle height, h_e the flow thickness;
  ``l_eff = l_o`` or ``l_o + 2 R_m`` (correction when grains are not small
  compared with the obstacle). The choice is returned with the area so that
  every table records it. Wedges and arcs use their projected face (l_o x
  h_o, as flat); a disc its own area under h_ref (a circular segment: the
  experiments' S_o of c4).
"""

from __future__ import annotations

import math

__all__ = ["froude", "reference_area", "disc_area_below_m2", "drag_coefficient", "G_STANDARD"]

#: Gravity magnitude used by the study (m/s^2).
G_STANDARD = 9.81


def froude(U_m_s: float, h_m: float, g_m_s2: float = G_STANDARD) -> float:
    """Froude number Fr = U / sqrt(g h) (dimensionless)."""
    if h_m <= 0 or g_m_s2 <= 0:
        raise ValueError("h and g must be > 0")
    return U_m_s / math.sqrt(g_m_s2 * h_m)


def disc_area_below_m2(diameter_m: float, height_m: float) -> float:
    """Area (m^2) of a disc of ``diameter_m`` below a line ``height_m`` above its
    lowest point (a circular segment; the whole disc from height >= diameter)."""
    R = 0.5 * diameter_m
    h = min(max(height_m, 0.0), diameter_m)
    return R * R * math.acos((R - h) / R) - (R - h) * math.sqrt(max(2 * R * h - h * h, 0.0))


def reference_area(l_o_m: float, h_o_m: float, h_e_m: float, choice: str = "min",
                   width_correction: bool = False, R_m_m: float | None = None,
                   shape: str = "flat") -> dict:
    """Reference area S_o (m^2) of the drag coefficient, with the choice recorded.

    Parameters
    ----------
    l_o_m, h_o_m : obstacle width and height (m)
    h_e_m : flow thickness at D_c (m)
    choice : "min" (default, experiments) or "max" (cannon chapter)
    width_correction : use ``l_o + 2 R_m`` instead of ``l_o``
    R_m_m : mean grain radius (m), required with ``width_correction``

    Returns
    -------
    dict
        ``S_o_m2``, ``h_ref_m``, ``l_eff_m``, ``choice``, ``width_correction``,
        and ``formula`` (a readable record such as
        ``"S_o = l_o * min(h_o, h_e)"``).
    """
    if choice not in ("min", "max"):
        raise ValueError("choice must be 'min' or 'max'")
    h_ref = min(h_o_m, h_e_m) if choice == "min" else max(h_o_m, h_e_m)
    if width_correction:
        if R_m_m is None:
            raise ValueError("width_correction needs R_m_m")
        l_eff = l_o_m + 2.0 * R_m_m
        lw = "(l_o + 2 R_m)"
    else:
        l_eff = l_o_m
        lw = "l_o"
    if shape == "disc":
        # the disc's own projected area under h_ref (the experiments' S_o of c4,
        # 10.18 cm2 under 3.02 cm), scaled by l_eff / l_o with the width correction
        S = disc_area_below_m2(l_o_m, h_ref) * l_eff / l_o_m
        formula = f"S_o = disc area under {choice}(h_o, h_e)" + (" * (l_o + 2 R_m) / l_o" if width_correction else "")
    elif shape in ("flat", "wedge", "arc"):
        S = l_eff * h_ref          # flat, wedge and arc: the projected face is l_o x h_o
        formula = f"S_o = {lw} * {choice}(h_o, h_e)"
    else:
        raise ValueError(f"shape must be flat, disc, wedge or arc, got {shape!r}")
    return {
        "S_o_m2": S,
        "h_ref_m": h_ref,
        "l_eff_m": l_eff,
        "choice": choice,
        "width_correction": bool(width_correction),
        "shape": shape,
        "formula": formula,
    }


def drag_coefficient(F_N: float, rho_kg_m3: float, phi: float, U_m_s: float,
                     S_o_m2: float) -> float:
    """Drag coefficient Cd = F / (0.5 rho Phi U^2 S_o) (dimensionless)."""
    q = 0.5 * rho_kg_m3 * phi * U_m_s ** 2 * S_o_m2
    if q <= 0:
        raise ValueError("dynamic pressure x area must be > 0")
    return F_N / q
