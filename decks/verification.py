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
               trace_every: int = 10, trace_spin: bool = False,
               contacts_every: int | None = None) -> dict:
    """Head-on collision; returns velocities before/after and the restitution.

    ``target``: grain (two equal grains, relative speed ``v_impact_m_s``),
    plane (primitive wall) or mesh (STL face).  The run lasts
    ``duration_factor`` times the non-adhesive collision time after contact.
    ``drift_m_s`` (along y) makes the impact oblique; ``trace_spin`` adds
    grain 1's vy, omega_z and force (fx, fy) to the trace's columns.
    ``contacts_every`` (target grain): the contact dumped every that many
    steps (17 digits), returned as ``out["contacts"]`` (:func:`read_contact_dump`).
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
    # a drifting pair is placed so that it crosses y = 0 mid-contact
    y0 = -drift_m_s * (approach + 0.5 * collision_time_s(m_eff, k1, k2))
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    params = dict(target=target, y0_m=y0, radius_m=radius_m, density=density, v_impact_m_s=v_impact_m_s,
                  dt_s=dt, nsteps=nsteps, gap_m=gap, drift_m_s=drift_m_s, box_m=box_m,
                  skin_m=0.2 * radius_m, ntypes=len(m.types), materials=material_lines(m),
                  trace_every=trace_every)
    if trace_spin:
        params["trace_spin"] = True
    if contacts_every:
        params.update(contacts_every=int(contacts_every), n_history=m.history_values)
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
    extra = {"contacts": read_contact_dump(workdir / "contacts.txt")} if contacts_every and target == "grain" else {}
    return {**extra, "restitution": v_after / v_impact_m_s, "v_after_m_s": v_after, "gap_end_m": gap_end,
            "dt_s": dt, "dt_crit_s": dt_crit, "nsteps": nsteps, "k1": k1, "k2": k2,
            "m_eff": m_eff, "max_overlap_m": float(max(0.0, -trace[:, 1].min())),
            "trace": trace, "loop_time_s": res.loop_time_s}


def read_contact_dump(path: str | Path) -> dict:
    """Parse contacts.txt of verification_path: per snapshot one contact.

    Returns arrays step, delta_m, Fn_N (on the line of centres, positive
    repulsive), Ft_N (magnitude of the tangential force),
    delta_c_m, state.  Steps without a contact are absent.  The overlap is
    the last column (the history has one more value, the previous overlap,
    with materials.choices.state_classification overlap_rate).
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
    x1, x2, ids, force = a[:, 0:3], a[:, 3:6], a[:, 6], a[:, 9:12]
    # the force columns act on the first atom of the pair; n points from
    # the other atom to it, so F.n > 0 is repulsion
    n = (x1 - x2) / np.linalg.norm(x1 - x2, axis=1)[:, None]
    fn = np.einsum("ij,ij->i", force, n)
    ft = np.linalg.norm(force - fn[:, None] * n, axis=1)
    return {"step": np.array(steps), "delta_m": a[:, -1], "Fn_N": fn, "Ft_N": ft,
            "delta_c_m": a[:, 12], "state": a[:, 13].astype(int), "first_id": ids}


def run_path(workdir: str | Path, segments: list[tuple[float, int]], materials: Materials | None = None,
             radius_m: float = R_MEAN, density: float = GLASS_DENSITY, dt_s: float = 1.0e-6,
             gap_m: float = 0.0, orbit_period_s: float | None = None, orbit_steps: int = 0,
             dump_every: int = 1, exact: bool = False) -> dict:
    """Drive grain 2 by ``segments`` [(vx m/s, steps)] against held grain 1.

    ``exact``: every value of contacts.txt with 17 digits (doubles exactly,
    to compare two runs bit for bit); the dump's text is ``out["dump_text"]``."""
    m = materials or two_type_materials()
    nh = m.history_values
    if exact:
        fmt = " ".join(["%.17g"] * (13 + nh))
    else:
        fmt = " ".join(["%.15g"] * 6 + ["%g"] * 3 + ["%.12g"] * 4 + ["%g"] + ["%.12g"] * (nh - 1))
    params = dict(radius_m=radius_m, density=density, dt_s=dt_s, gap_m=gap_m,
                  segments=segments, ntypes=len(m.types), materials=material_lines(m),
                  skin_m=0.2 * radius_m, dump_every=dump_every, n_history=nh, dump_format=fmt)
    if orbit_period_s is not None:
        params.update(orbit_period_s=orbit_period_s, orbit_steps=orbit_steps)
    workdir = Path(workdir)
    run_deck(render_deck("verification_path.in.j2", params), workdir)
    out = read_contact_dump(workdir / "contacts.txt")
    out["k"] = contact_stiffnesses(m, "grain", "grain", radius_m, radius_m)
    if exact:
        out["dump_text"] = (workdir / "contacts.txt").read_text()
    return out


_block = re.compile(r"^RESULT ke (\S+) rke (\S+) vx (\S+) contacts (\S+)", re.M)


def block_params(n_per_side: int = 10, radius_m: float = R_MEAN, v_m_s: float = 1.0,
                 dt_s: float = 1.0e-5, nsteps: int = 1000, processors: str = "* * *",
                 materials: Materials | None = None, normal_model: str = "walton",
                 tangential_model: str = "walton_coulomb", density: float = GLASS_DENSITY,
                 spacing_factor: float = 1.0, chunks: int = 1) -> dict:
    """Parameters of verification_block: n^3 grains touching (sc lattice),
    ``nsteps`` run as ``chunks`` runs of nsteps / chunks steps."""
    if chunks < 1 or nsteps % chunks:
        raise ValueError(f"chunks = {chunks}: must be >= 1 and divide nsteps = {nsteps}")
    m = materials or two_type_materials(E_wall=3.5714e5)
    a = 2 * radius_m * spacing_factor
    side = n_per_side * a
    x0 = radius_m * 1.2
    return dict(processors=processors, lx_m=x0 + side + v_m_s * nsteps * dt_s + 0.01,
                half_m=side / 2 + 0.01, ntypes=len(m.types), skin_m=0.4 * radius_m,
                materials=material_lines(m), normal_model=normal_model,
                tangential_model=tangential_model, dt_s=dt_s, spacing_m=a,
                x0_m=x0, x1_m=x0 + side - 1e-9, bh_m=side / 2 - 1e-9, radius_m=radius_m,
                density=density, v_m_s=v_m_s, nsteps=nsteps, chunks=chunks)


def run_block(workdir: str | Path, np_ranks: int = 1, **kw) -> dict:
    """Run verification_block; returns ke, rke (J), vx (m/s), contacts, loop time."""
    p = block_params(**kw)
    res = run_deck(render_deck("verification_block.in.j2", p), workdir, np=np_ranks)
    found = _block.findall(res.log)
    if not found:
        raise RuntimeError(f"{workdir}: no RESULT line in the LIGGGHTS output")
    ke, rke, vx, nc = (float(v) for v in found[-1])
    natoms = int(re.search(r"Created (\d+) atoms", res.log).group(1))
    return {"ke": ke, "rke": rke, "vx": vx, "contacts": nc, "loop_time_s": res.loop_time_s,
            "natoms": natoms, "nsteps": p["nsteps"], "log": res.log}
