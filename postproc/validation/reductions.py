"""Reductions of a validation run's folder beyond postproc.reduce_run: the
stability checks of an instrumented cannon (energy ledger, overlaps, lost
and leaked grains, largest speed), the cannon's kinematic plateau, the full
flume's reservoir discharge, and the loop statistics of its LIGGGHTS log.
The checks on small data are postproc.compare's; these walk the dumps, each
in one pass of the shared snapshot loop (postproc.snapshots): the stability
checks' overlaps, largest speed and kept columns (for the losses and leaks)
ride the same pass."""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from postproc import compare
from postproc.snapshots import Analysis, FrameRows, SnapshotSeries, dump_series, run_analyses
from postproc.forces import first_time_at_or_below

__all__ = ["read_csv_columns", "leaks_from_dumps", "stability_checks", "physical_plateau",
           "reservoir_discharge", "loop_stats", "kept_columns", "MaxWallOverlaps", "MaxSpeed"]

def read_csv_columns(path: Path) -> dict:
    with open(path) as fh:
        header = fh.readline().strip().lstrip("#").split(",")
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h.strip(): a[:, k] for k, h in enumerate(header)}


#: the per-grain columns the stability checks keep from every snapshot
STABILITY_COLUMNS = ("id", "radius", "x", "y", "z", "vx", "vy", "vz")


def kept_columns(columns) -> FrameRows:
    """An analysis keeping ``columns`` of every snapshot, as ``{name: array}``."""
    return FrameRows(lambda t_s, s: {k: np.asarray(s[k]) for k in columns}, required=columns)


def leaks_from_dumps(run_dir: Path, width: float) -> dict:
    """Grains seen through the base or a side wall in the particle dumps."""
    (rows,) = run_analyses(SnapshotSeries(dump_series(run_dir), timed=False),
                           [kept_columns(("id", "y", "z"))])
    snaps = [row for _, row in rows]
    out = compare.wall_leaks(snaps, width)
    out["n_snapshots"] = len(snaps)
    return out


class MaxWallOverlaps(Analysis):
    """Largest overlap / radius of a grain with the base, the side walls and
    the obstacle over the snapshots (compare.wall_overlaps)."""
    required = ("radius", "x", "y", "z")

    def __init__(self, width_m: float, obstacle: dict):
        self.width_m, self.obstacle = width_m, obstacle

    def prepare(self) -> None:
        self.wall = {"base": 0.0, "side_walls": 0.0, "obstacle": 0.0}

    def frame(self, t_s, s) -> None:
        w = compare.wall_overlaps(np.asarray(s["x"]), np.asarray(s["y"]), np.asarray(s["z"]),
                                  np.asarray(s["radius"]), self.width_m, self.obstacle)
        self.wall = {k: max(self.wall[k], w[k]) for k in self.wall}

    def conclude(self) -> dict:
        return self.wall


class MaxSpeed(Analysis):
    """Largest grain speed (m/s) over the snapshots (0 with no grain)."""
    required = ("vx", "vy", "vz")

    def prepare(self) -> None:
        self.vmax_m_s = 0.0

    def frame(self, t_s, s) -> None:
        vx, vy, vz = (np.asarray(s[k]) for k in ("vx", "vy", "vz"))
        if len(vx):
            self.vmax_m_s = max(self.vmax_m_s, float(np.sqrt(vx ** 2 + vy ** 2 + vz ** 2).max()))

    def conclude(self) -> float:
        return self.vmax_m_s


def stability_checks(run_dir: Path, p: dict) -> dict:
    """Energy ledger, largest overlaps, lost atoms, largest speed."""
    out: dict = {}
    led = read_csv_columns(run_dir / "ledger.csv")
    n0 = int(p["derived"]["n_grains"])
    out["energy"] = compare.energy_ledger(led["time_s"], led["ke_J"], led["erot_J"], led["pe_J"],
                                          led["w_feed_J"], led["atoms"], n0=n0)
    R = float(p["grain"]["mean_radius"])
    # reduce max over no contact gives -1e20: no overlap
    out["max_overlap_grain_grain_over_R"] = float(np.nanmax(np.clip(led["max_overlap_m"], 0, None)) / R)
    rows, wall, vmax = run_analyses(
        SnapshotSeries(dump_series(run_dir), timed=False),
        [kept_columns(STABILITY_COLUMNS), MaxWallOverlaps(float(p["flume"]["width"]), p["obstacle"]),
         MaxSpeed()])
    snaps = [row for _, row in rows]
    out["max_overlap_walls_over_R"] = wall
    # grain-grain and obstacle (stiff pairs); the soft PVC base/side walls
    # (k1 about 1700 N/m) are reported apart: a grain pressed into them keeps
    # its plastic overlap delta_c (walton) while it slides along them
    out["max_overlap_over_R"] = max(out["max_overlap_grain_grain_over_R"], wall["obstacle"])
    out["max_overlap_soft_walls_over_R"] = max(wall["base"], wall["side_walls"])
    dd = float(p["output"]["dump_every_s"])
    out["atoms"] = compare.unexplained_losses(snaps, p["derived"]["box"], dd, g=float(p["gravity"]))
    out["leaks"] = compare.wall_leaks(snaps, float(p["flume"]["width"]))
    if out["leaks"]["first_time_index"] is not None:
        out["leaks"]["first_time_s"] = float(out["leaks"]["first_time_index"] * dd)
    out["n_grains_initial"] = n0
    out["n_grains_final"] = int(led["atoms"][-1])
    out["max_speed_m_s"] = vmax
    # free fall bound on a grain's speed: V_i^2 + 2 g (path to the box end)
    box = p["derived"]["box"]
    out["speed_bound_m_s"] = math.sqrt(float(p["cannon"]["V_i"]) ** 2
                                       + 2 * float(p["gravity"]) * (box[0][1] - box[0][0]))
    return out


def physical_plateau(p: dict, formation_s: float = 0.04, end_margin_s: float = 0.01) -> list[float]:
    """The cannon's steady window from its kinematics, the same rule for every
    knob value: from the front's arrival (D_tir / V_i) plus the dead-zone
    formation time (about 0.05 s in the study; 0.04 s here) to the arrival of
    the last fed grain (feed_length / V_i + D_tir / V_i) minus a margin."""
    c = p["cannon"]
    V, D, L = float(c["V_i"]), float(c["D_tir"]), float(c["feed_length"])
    t0 = D / V + formation_s
    t1 = (L + D) / V - end_margin_s
    if t1 <= t0 + 0.02:
        t1 = t0 + 0.02
    return [t0, t1]


def reservoir_discharge(outdir: Path, p: dict, D_o_section: float = 0.15,
                        section_half_depth: float = 0.01) -> dict:
    """Mass (kg) still upstream of the gate, and in the whole flume, at each
    particle snapshot of a full-flume run (t = 0 at the opening), the times the
    reservoir is half and 90 % empty, and the mass flux (kg/s) across the
    section D_o_section (m) upstream of the obstacle (a slab of
    2 section_half_depth): how fast it discharges, and what reaches the obstacle."""
    x_gate = float(p["reservoir"]["x_gate"])
    x_section = float(p["obstacle"]["x_face"]) - D_o_section
    rho = float(p["grain"]["density"])
    dt = float(p["time_step"])

    def masses(t_s, snap):
        x, r = snap["x"], snap["radius"]
        m = rho * 4.0 / 3.0 * math.pi * r ** 3
        return (float(m[x < x_gate].sum()), float(m.sum()),
                compare.section_mass_flux(x, snap["vx"], r, x_section, section_half_depth, rho))

    (rows,) = run_analyses(SnapshotSeries(dump_series(outdir), timestep_s=dt),
                           [FrameRows(masses, required=("x", "vx", "radius"))])
    t = [t_s for t_s, _ in rows]
    m_res, m_all, q_sec = ([row[i] for _, row in rows] for i in range(3))
    out = {"time_s": t, "mass_upstream_of_gate_kg": m_res, "mass_in_flume_kg": m_all,
           "section_D_o_m": D_o_section, "mass_flux_at_section_kg_s": q_sec,
           "peak_mass_flux_at_section_kg_s": max(q_sec) if q_sec else None}
    if m_res and m_res[0] > 0:
        frac = np.asarray(m_res) / m_res[0]
        for name, level in (("t_half_empty_s", 0.5), ("t_90pc_empty_s", 0.1)):
            out[name] = first_time_at_or_below(t, frac, level)
    return out


def loop_stats(log: str) -> dict:
    """The LIGGGHTS log's "Loop time" lines: loop time (s) and steps summed
    over the run's segments, and the ranks it used (one number, or the list
    when segments differ; absent when the log has no loop line)."""
    loops = re.findall(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", log, re.M)
    out = {"loop_time_s": sum(float(x[0]) for x in loops), "steps": sum(int(x[2]) for x in loops)}
    procs = sorted({int(x[1]) for x in loops})
    if procs:
        out["ranks"] = procs[0] if len(procs) == 1 else procs
    return out
