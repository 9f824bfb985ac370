"""Verification decks of the contact laws (scenes.md section 5): binary
collisions and single slow contacts, with their analytic expectations.

SI units throughout.  Each ``run_*`` function renders a template of
``decks/templates/verification_*.in.j2``, runs it and returns measured values.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from .materials import Materials, material_lines
from .render import render_deck
from .run import run_deck
from .timestep import contact_stiffnesses, critical_time_step
from meshes import rectangle, write_stl

GLASS_DENSITY = 2500.0
R_MEAN = 2.466e-3


def two_type_materials(E_grain=1.0e7, E_wall=1.0e7, nu_grain=0.21, nu_wall=0.31, e_n=0.5,
                       friction_deg=30.0, alpha_c=0.0, e_wall=None, alpha_wall=None,
                       friction_wall_deg=None) -> Materials:
    """Grain (type 1) and wall (type 2) parameters for the verification decks."""
    pair_gw = {"e_n": e_n if e_wall is None else e_wall,
               "friction_deg": friction_deg if friction_wall_deg is None else friction_wall_deg,
               "alpha_c": alpha_c if alpha_wall is None else alpha_wall}
    return Materials(
        types=["grain", "wall"],
        per_type={"grain": {"E_n": E_grain, "nu": nu_grain}, "wall": {"E_n": E_wall, "nu": nu_wall}},
        per_pair={"grain-grain": {"e_n": e_n, "friction_deg": friction_deg, "alpha_c": alpha_c},
                  "grain-wall": pair_gw, "wall-wall": {"e_n": e_n, "friction_deg": friction_deg}},
    )


def grain_mass(radius_m: float, density: float = GLASS_DENSITY) -> float:
    return density * 4.0 / 3.0 * math.pi * radius_m ** 3


def collision_time_s(m_eff: float, k1: float, k2: float) -> float:
    """Duration of a non-adhesive Walton collision: half periods on k1 and k2."""
    return 0.5 * math.pi * (math.sqrt(m_eff / k1) + math.sqrt(m_eff / k2))


_result = re.compile(r"^RESULT vx1 (\S+) vx2 (\S+) gap (\S+)", re.M)


def run_binary(workdir: str | Path, target: str = "grain", v_impact_m_s: float = 1.0,
               materials: Materials | None = None, radius_m: float = R_MEAN,
               density: float = GLASS_DENSITY, dt_fraction: float = 0.02,
               duration_factor: float = 3.0, drift_m_s: float = 0.0, np_ranks: int = 1,
               processors: str | None = None, box_m: float = 0.05, nsteps: int | None = None,
               trace_every: int = 10) -> dict:
    """Head-on collision; returns velocities before/after and the restitution.

    ``target``: grain (two equal grains, relative speed ``v_impact_m_s``),
    plane (primitive wall) or mesh (STL face).  The run lasts
    ``duration_factor`` times the non-adhesive collision time after contact.
    """
    m = materials or two_type_materials()
    dt_crit, _ = critical_time_step(m, {"grain": (radius_m, radius_m, density)})
    dt = dt_fraction * dt_crit
    mass = grain_mass(radius_m, density)
    other = "grain" if target == "grain" else "wall"
    k1, k2, _, _ = contact_stiffnesses(m, "grain", other, radius_m, radius_m)
    m_eff = mass / 2 if target == "grain" else mass
    gap = 0.05 * radius_m
    approach = gap / v_impact_m_s if target != "grain" else 2 * gap / v_impact_m_s
    if nsteps is None:
        nsteps = int(math.ceil((approach + duration_factor * collision_time_s(m_eff, k1, k2)) / dt))
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    params = dict(target=target, radius_m=radius_m, density=density, v_impact_m_s=v_impact_m_s,
                  dt_s=dt, nsteps=nsteps, gap_m=gap, drift_m_s=drift_m_s, box_m=box_m,
                  skin_m=0.2 * radius_m, ntypes=len(m.types), materials=material_lines(m),
                  trace_every=trace_every)
    if processors:
        params["processors"] = processors
    if target == "mesh":
        # one square face, normal +X, spanning y, z in [-4R, 4R]
        s = 4 * radius_m
        write_stl(workdir / "face.stl", rectangle((0, -s, -s), (0, 2 * s, 0), (0, 0, 2 * s)))
        params["mesh_file"] = "face.stl"
    res = run_deck(render_deck("verification_binary.in.j2", params), workdir, np=np_ranks)
    found = _result.findall(res.log)
    if not found:
        raise RuntimeError(f"{workdir}: no RESULT line in the LIGGGHTS output")
    vx1, vx2, gap_end = (float(v) for v in found[-1])
    if target == "grain":
        v_after = vx2 - vx1
    else:
        v_after = vx1
    trace = np.loadtxt(workdir / "trace.txt", skiprows=1, ndmin=2)
    return {"restitution": v_after / v_impact_m_s, "v_after_m_s": v_after, "gap_end_m": gap_end,
            "dt_s": dt, "dt_crit_s": dt_crit, "nsteps": nsteps, "k1": k1, "k2": k2,
            "m_eff": m_eff, "max_overlap_m": float(max(0.0, -trace[:, 1].min())),
            "trace": trace, "loop_time_s": res.loop_time_s}


def read_contact_dump(path: str | Path) -> dict:
    """Parse contacts.txt of verification_path: per snapshot one contact.

    Returns arrays step, delta_m, Fn_N (positive repulsive, on the line of
    centres, from grain 2 onto grain 1), Ft_N (|tangential force|),
    delta_c_m, state.  Steps without a contact are absent.
    """
    steps, rows = [], []
    lines = Path(path).read_text().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            j = i + 4
            while not lines[j].startswith("ITEM: ENTRIES"):
                j += 1
            for k in range(n):
                rows.append([float(v) for v in lines[j + 1 + k].split()])
                steps.append(step)
            i = j + 1 + n
        else:
            i += 1
    if not rows:
        return {k: np.array([]) for k in ("step", "delta_m", "Fn_N", "Ft_N", "delta_c_m", "state")}
    a = np.array(rows)
    sign = np.where(a[:, 0] == 1, -1.0, 1.0)   # force columns are on the first id
    fx, fy, fz = a[:, 3] * sign, a[:, 4] * sign, a[:, 5] * sign
    return {"step": np.array(steps), "delta_m": a[:, 11], "Fn_N": fx,
            "Ft_N": np.hypot(fy, fz), "delta_c_m": a[:, 6], "state": a[:, 7].astype(int)}


def run_path(workdir: str | Path, segments: list[tuple[float, int]], materials: Materials | None = None,
             radius_m: float = R_MEAN, density: float = GLASS_DENSITY, dt_s: float = 1.0e-6,
             gap_m: float = 0.0, orbit_period_s: float | None = None, orbit_steps: int = 0,
             dump_every: int = 1) -> dict:
    """Drive grain 2 by ``segments`` [(vx m/s, steps)] against held grain 1."""
    m = materials or two_type_materials()
    params = dict(radius_m=radius_m, density=density, dt_s=dt_s, gap_m=gap_m,
                  segments=segments, ntypes=len(m.types), materials=material_lines(m),
                  skin_m=0.2 * radius_m, dump_every=dump_every)
    if orbit_period_s is not None:
        params.update(orbit_period_s=orbit_period_s, orbit_steps=orbit_steps)
    workdir = Path(workdir)
    run_deck(render_deck("verification_path.in.j2", params), workdir)
    out = read_contact_dump(workdir / "contacts.txt")
    out["k"] = contact_stiffnesses(m, "grain", "grain", radius_m, radius_m)
    return out
