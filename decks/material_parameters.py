"""The material parameters a study can vary (the reference's
``parametric_ranges``): each one's unit, allowed range, whether a deposit is
made with it, its value in a run's parameters, and the overrides that give a
run another value. The studies' runs (:mod:`pipeline.material_sweep`) and
their table (:mod:`postproc.material_study`) both read them here.

What each parameter changes (decision 0033, docs/decisions/):

- ``k_n_N_m``: the grains' and the obstacle's normal stiffness k_n = E_n R at the
  mean radius (E_n set so that, after ``materials.E_n_divided_by``, E_n R_m is the
  value); the walls keep theirs. The deposit is not remade: the cannon places the
  sample with its overlaps removed, so it does not depend on the stiffness.
- ``e_n``: the restitution of every grain contact (grain-grain, grain-wall,
  grain-obstacle). The deposit is not remade (as above: a packing at rest).
- ``friction_obstacle_deg``: the grain-obstacle friction angle (no obstacle in a deposit).
- ``density_kg_m3``: the grains' density, in the deposit too (the cannon takes
  each grain's density from the sample it places).
- ``R_m_mm``: the grains' mean radius (mm), in the deposit too: the sample is
  deposited with the run's grains (the same mould: more grains when smaller).
  The modulus E_n is kept (a material property), so k_n = E_n R scales with the
  radius, as the contact law defines it (contact_laws.md section 1).

The time step follows from each run's own stiffness, mass and restitution
(decks.timestep, the run's ``time_step_fraction``); every record keeps the
step it used (``numerics``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from .params import ParameterError, default_params, merge

__all__ = ["REFERENCE", "MaterialParameter", "PARAMETERS", "run_parameters"]

#: the study name of the base runs (every parameter at the base's value)
REFERENCE = "reference"

_PAIRS = ("grain-grain", "grain-wall", "grain-obstacle")


def run_parameters(run_overrides: dict, scene: str = "cannon") -> dict:
    """The run's parameters: the scene's defaults with its overrides merged."""
    return merge(default_params(scene), run_overrides)


def _divisor(p: dict) -> float:
    return float(p["materials"].get("E_n_divided_by", 1.0) or 1.0)


@dataclass(frozen=True)
class MaterialParameter:
    """One parameter of the material studies: its unit, allowed range (inclusive
    unless ``lo_open``), whether the deposit is made with it, its value in a run's
    parameters, and the overrides that give a run another value."""
    name: str
    unit: str
    lo: float
    hi: float
    deposit: bool
    what: str
    of: Callable[[dict], float]
    overrides: Callable[[float, dict], dict]
    lo_open: bool = False

    def check(self, value: float, where: str) -> float:
        v = float(value)
        low_ok = v > self.lo if self.lo_open else v >= self.lo
        if not (math.isfinite(v) and low_ok and v <= self.hi):
            rng = f"{self.lo:g} {'<' if self.lo_open else '<='} {self.name} <= {self.hi:g}"
            raise ParameterError(f"{where} = {value!r} {self.unit}, allowed {rng}")
        return v


def _kn_of(p: dict) -> float:
    return float(p["materials"]["grain"]["E_n"]) / _divisor(p) * float(p["grain"]["mean_radius"])


def _kn_overrides(k: float, p: dict) -> dict:
    e = k * _divisor(p) / float(p["grain"]["mean_radius"])
    return {"materials": {"grain": {"E_n": e}, "obstacle": {"E_n": e}}}


PARAMETERS: dict[str, MaterialParameter] = {m.name: m for m in (
    MaterialParameter(
        "k_n_N_m", "N/m", 0.0, 1.0e8, False,
        "normal stiffness k_n = E_n R_m of the grains and the obstacle (walls kept)",
        _kn_of, _kn_overrides, lo_open=True),
    MaterialParameter(
        "e_n", "-", 0.0, 1.0, False, "restitution of every grain contact (grain-grain, -wall, -obstacle)",
        lambda p: float(p["materials"]["pairs"]["grain-grain"]["e_n"]),
        lambda v, p: {"materials": {"pairs": {k: {"e_n": v} for k in _PAIRS}}}, lo_open=True),
    MaterialParameter(
        "friction_obstacle_deg", "deg", 0.0, 60.0, False, "grain-obstacle friction angle",
        lambda p: float(p["materials"]["pairs"]["grain-obstacle"]["friction_deg"]),
        lambda v, p: {"materials": {"pairs": {"grain-obstacle": {"friction_deg": v}}}}),
    MaterialParameter(
        "density_kg_m3", "kg/m^3", 0.0, 20000.0, True, "grain density (deposit and run)",
        lambda p: float(p["grain"]["density"]),
        lambda v, p: {"grain": {"density": v}}, lo_open=True),
    MaterialParameter(
        "R_m_mm", "mm", 0.5, 10.0, True, "grains' mean radius (deposit and run; the mould kept)",
        lambda p: float(p["grain"]["mean_radius"]) * 1e3,
        lambda v, p: {"grain": {"mean_radius": v * 1e-3}}),
)}
