#!/usr/bin/env python3
"""One validation run (a run of workflow/scripts/validate_specs.py) into a
run folder, and its result.json.

    validate_run.py RUN_JSON OUTDIR [--sample PATH] [--np N] [--lock /tmp/cpu.lock]
                    [--postproc JSON] [--instrument] [--ledger-every 50]

- ``expect: ok``: render the scene (decks.scenes), optionally add the
  validation ledger to the deck (--instrument; cannon only: energy terms and
  the largest grain-grain overlap every --ledger-every steps, ledger.csv),
  run LIGGGHTS holding the CPU lock (the wall time counts from when it is
  held), reduce with postproc.reduce_run (+ the imposed Fr, Cd of the cannon)
  and, when instrumented, the stability checks (postproc.compare).
  A plain run of a restartable scene (cannon, full flume) that was killed
  continues from its restart files (decks.scenes.run_scene) when asked
  again; ``wall_segments.json`` (written before each run starts) keeps the
  wall time of every segment, a killed one ending at its last file write.
- ``expect: python_guard``: the scene's Python validation must refuse the
  time step; result.json records its message.
- ``expect: liggghts_guard``: the deck is rendered at an accepted step, then
  its ``timestep`` line is multiplied by ``timestep_factor`` (bypassing the
  Python check); the plugin must stop LIGGGHTS with its time-step error.

result.json always has ``status`` (ok / guard_stopped / failed) and
``message``; the exit code is 0 when the outcome is the expected one.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "workflow" / "scripts"))

import numpy as np  # noqa: E402
import yaml  # noqa: E402

from decks import scenes  # noqa: E402
from decks.materials import ParameterError  # noqa: E402
from decks.run import LiggghtsError, run_deck  # noqa: E402
from cpulock import cpu_lock  # noqa: E402
from postproc import compare  # noqa: E402
from postproc.dumpio import find_dump_files, iter_dump, iter_dump_series, read_force_series  # noqa: E402
from postproc.forces import first_time_at_or_below, hydrograph  # noqa: E402
from postproc.run import reduce_run  # noqa: E402

LEDGER_COLUMNS = "time_s,atoms,ke_J,erot_J,pe_J,w_feed_J,max_overlap_m"


def ledger_lines(params: dict, every: int) -> str:
    """Deck lines of the energy ledger and overlap monitor (cannon decks:
    needs the ``feed`` setforce fix and ``variable t``)."""
    a = math.radians(float(params["flume"]["inclination_deg"]))
    g = float(params["gravity"])
    V = float(params["cannon"]["V_i"])
    return "\n".join([
        "# --- validation ledger (workflow/scripts/validate_run.py) ---",
        "compute vl_erot all erotate/sphere",
        f"variable vl_pe equal -mass(all)*{g:.10g}*({math.sin(a):.12g}*xcm(all,x)-({math.cos(a):.12g})*xcm(all,y))",
        "variable vl_ke equal ke",
        "variable vl_er equal c_vl_erot",
        "variable vl_n equal atoms",
        # the feeding zone's constraint: power -V_i x (X force it cancels)
        f"variable vl_pc equal -{V:.10g}*f_feed[1]",
        "fix vl_wc all ave/time 1 1 1 v_vl_pc ave running",
        "variable vl_w equal f_vl_wc*step*dt",
        "compute vl_pgl all pair/gran/local id delta",
        "compute vl_dmax all reduce max c_vl_pgl[4]",
        "variable vl_d equal c_vl_dmax",
        f'fix vl_print all print {int(every)} "${{t}},${{vl_n}},${{vl_ke}},${{vl_er}},${{vl_pe}},${{vl_w}},${{vl_d}}" '
        f'file ledger.csv screen no title "{LEDGER_COLUMNS}"',
        "",
    ])


def insert_before_last_run(deck: str, lines: str) -> str:
    """``lines`` before the flow run: the cannon's '# flow run' marker (its run
    may be a loop of chunks), else the last 'run N' line."""
    idx = [m.start() for m in re.finditer(r"^# flow run$", deck, re.M)] or \
        [m.start() for m in re.finditer(r"^run \d+", deck, re.M)]
    if not idx:
        raise ValueError("deck: no run command")
    return deck[:idx[-1]] + lines + deck[idx[-1]:]


def gravity_on_all(deck: str) -> str:
    """The energy ledger counts the potential energy of every grain and the
    feeding zone's constraint work; with the feed exclusion, idle grains feel
    no gravity, so the ledger's deck gives it back to all (setforce cancels it
    there, as before the exclusion: the same motion)."""
    return re.sub(r"^fix grav active gravity", "fix grav all gravity", deck, flags=re.M)


def scale_timestep(deck: str, factor: float) -> tuple[str, float, float]:
    """The deck with its ``timestep`` line multiplied by ``factor``."""
    m = re.search(r"^timestep\s+(\S+)", deck, re.M)
    if not m:
        raise ValueError("deck: no timestep line")
    old = float(m.group(1))
    new = old * factor
    return deck[:m.start()] + f"timestep        {new:.10g}" + deck[m.end():], old, new


def read_csv_columns(path: Path) -> dict:
    with open(path) as fh:
        header = fh.readline().strip().lstrip("#").split(",")
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h.strip(): a[:, k] for k, h in enumerate(header)}


def recheck(run_dir: Path) -> dict:
    """Recompute the stability checks of a finished run (result.json updated)."""
    res = json.loads((run_dir / "result.json").read_text())
    if res.get("status") == "ok" and (run_dir / "ledger.csv").exists():
        res["stability"] = stability_checks(run_dir, yaml.safe_load((run_dir / "params.yaml").read_text()))
        (run_dir / "result.json").write_text(json.dumps(res, indent=1, default=float))
    return res


def leaks_from_dumps(run_dir: Path, width: float) -> dict:
    """Grains seen through the base or a side wall in the particle dumps."""
    snaps = []
    for f in find_dump_files(run_dir / "dump", "particles"):
        for s in iter_dump(f, required=("id", "y", "z")):
            snaps.append({"id": np.asarray(s["id"]), "y": np.asarray(s["y"]), "z": np.asarray(s["z"])})
    out = compare.wall_leaks(snaps, width)
    out["n_snapshots"] = len(snaps)
    return out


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
    snaps = []
    wall = {"base": 0.0, "side_walls": 0.0, "obstacle": 0.0}
    vmax = 0.0
    for f in find_dump_files(run_dir / "dump", "particles"):
        for s in iter_dump(f, required=("id", "radius", "x", "y", "z", "vx", "vy", "vz")):
            d = {k: np.asarray(s[k]) for k in ("id", "radius", "x", "y", "z", "vx", "vy", "vz")}
            snaps.append(d)
            w = compare.wall_overlaps(d["x"], d["y"], d["z"], d["radius"], float(p["flume"]["width"]),
                                      p["obstacle"])
            wall = {k: max(wall[k], w[k]) for k in wall}
            if len(d["vx"]):
                vmax = max(vmax, float(np.sqrt(d["vx"] ** 2 + d["vy"] ** 2 + d["vz"] ** 2).max()))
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_json")
    ap.add_argument("outdir", type=Path)
    ap.add_argument("--sample", type=Path)
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--lock", default="/tmp/cpu.lock")
    ap.add_argument("--postproc", default="{}")
    ap.add_argument("--instrument", action="store_true")
    ap.add_argument("--ledger-every", type=int, default=50)
    ap.add_argument("--timeout-s", type=float)
    ap.add_argument("--reduce-only", action="store_true", help="redo the reduction of a finished run")
    a = ap.parse_args(argv)
    spec = json.loads(a.run_json)
    scene = spec["scene"]
    params = scenes.merge(scenes.default_params(scene), spec.get("overrides", {}))
    if a.sample:
        params["sample"] = str(a.sample.resolve())
    a.outdir.mkdir(parents=True, exist_ok=True)
    res = {"run": a.outdir.name, "spec": spec, "ranks": a.np, "status": "failed", "message": ""}
    expect = spec.get("expect", "ok")

    def finish(code: int) -> int:
        (a.outdir / "result.json").write_text(json.dumps(res, indent=1, default=float))
        print(f"{a.outdir.name}: {res['status']}: {res['message'][:300]}")
        return code

    if expect == "python_guard":
        try:
            scenes._VALIDATE[scene](params)
        except ParameterError as exc:
            res.update(status="guard_stopped", message=str(exc), stopped_by="python")
            return finish(0)
        res["message"] = "the Python check accepted the step (expected a refusal)"
        return finish(1)

    if a.reduce_only:
        # the run's times: from its result.json, or (Snakemake removes a failed job's
        # output) from the wall-time ledger
        rpath, spath = a.outdir / "result.json", a.outdir / SEGMENTS_FILE
        old_res = json.loads(rpath.read_text()) if rpath.exists() else {}
        for k in ("wall_time_s", "lock_wait_s", "wall_time_segments", "wall_time_total_s", "resumed_from"):
            res[k] = old_res.get(k)
        if res["wall_time_s"] is None and spath.exists():
            segs = json.loads(spath.read_text())
            res.update(wall_time_segments=segs, wall_time_s=segs[-1].get("wall_s"),
                       wall_time_total_s=sum(float(x.get("wall_s") or 0.0) for x in segs))
            rf = a.outdir / "resumed_from.txt"
            res["resumed_from"] = rf.read_text().strip() if rf.exists() else None
        p = yaml.safe_load((a.outdir / "params.yaml").read_text())
        log = (a.outdir / "stdout.txt").read_text()
        return _reduce(a, spec, scene, p, res, log, finish)
    resumable = not a.instrument and expect == "ok" and scene in scenes.RESTARTABLE
    # a killed run's segment ends at its last write: close it before the deck is rendered again
    was_cut = resumable and close_killed_segment(a.outdir)
    old_hash = None
    if (a.outdir / "params.yaml").exists():
        old_hash = (yaml.safe_load((a.outdir / "params.yaml").read_text()) or {}).get("deck_sha256")
    try:
        deck = scenes.render_scene(scene, params, a.outdir)
    except ParameterError as exc:
        res["message"] = f"parameters refused: {exc}"
        return finish(1)
    text = deck.read_text()
    p = yaml.safe_load((a.outdir / "params.yaml").read_text())
    if a.instrument:
        text = insert_before_last_run(gravity_on_all(text), ledger_lines(p, a.ledger_every))
    factor = float(spec.get("timestep_factor", 1.0))
    if expect == "liggghts_guard":
        text, old, new = scale_timestep(text, factor)
        res["timestep"] = {"accepted_s": old, "run_s": new, "factor": factor,
                           "safe_step_s": p["time_step_info"]["safe_step"]}
    # a plain (not instrumented) run of a scene with restart files continues an
    # interrupted run of the same deck (scenes.run_scene); its wall time is kept per segment
    if resumable and (old_hash != p.get("deck_sha256") or not was_cut):
        # another deck's restart files, or a run that finished asked again: start afresh
        for f in list((a.outdir / "restart").glob("flow.*.restart")) + [a.outdir / SEGMENTS_FILE]:
            f.unlink(missing_ok=True)
    t_wait = time.time()
    with cpu_lock(a.lock):
        t0 = time.time()
        segments = open_segment(a.outdir, t0) if resumable else None
        (a.outdir / "resumed_from.txt").unlink(missing_ok=True)    # run_scene writes it anew
        try:
            if resumable:
                run = scenes.run_scene(scene, params, a.outdir, np=a.np, timeout_s=a.timeout_s)
            else:
                run = run_deck(text, a.outdir, np=a.np, timeout_s=a.timeout_s)
            err = None
        except LiggghtsError as exc:
            err = str(exc)
        res["wall_time_s"] = time.time() - t0
    res["lock_wait_s"] = t0 - t_wait
    if segments is not None:
        segments = close_segment(a.outdir, segments, time.time(),
                                 "finished" if err is None else f"failed: {err[:200]}")
        res["wall_time_segments"] = segments
        res["wall_time_total_s"] = sum(s["wall_s"] for s in segments)
        rf = a.outdir / "resumed_from.txt"
        res["resumed_from"] = rf.read_text().strip() if rf.exists() else None
    if expect == "liggghts_guard":
        if err and "exceeds the safe step" in err:
            res.update(status="guard_stopped", message=err.split(": ", 1)[-1], stopped_by="liggghts")
            return finish(0)
        res["message"] = err or "LIGGGHTS ran the unsafe step (expected the plugin to stop it)"
        return finish(1)
    if err:
        res["message"] = err
        return finish(1)
    return _reduce(a, spec, scene, p, res, run.log, finish)


SEGMENTS_FILE = "wall_segments.json"


def _last_alive(outdir: Path) -> float:
    """Time of the newest file write in ``outdir`` (and one level below): where a
    killed run last did something."""
    files = [f for f in list(outdir.iterdir()) + [g for d in outdir.iterdir() if d.is_dir()
                                                   for g in d.iterdir()]
             if f.is_file() and f.name != SEGMENTS_FILE]
    return max((f.stat().st_mtime for f in files), default=0.0)


def close_killed_segment(outdir: Path) -> bool:
    """Close the ledger's open segment (its run was killed) at the last file
    write in ``outdir``; call it before anything is written there again.
    Returns whether the last run was cut short: killed, or failed (a timeout)."""
    path = outdir / SEGMENTS_FILE
    segs = json.loads(path.read_text()) if path.exists() else []
    if not segs:
        return False
    if segs[-1].get("end") is not None:
        return segs[-1].get("ended") != "finished"
    s = segs[-1]
    s["end"] = max(s["start"], _last_alive(outdir))
    s.update(wall_s=s["end"] - s["start"], ended="killed (end = last file write)")
    path.write_text(json.dumps(segs, indent=1))
    return True


def open_segment(outdir: Path, t_start: float) -> list[dict]:
    """Append a segment starting at ``t_start`` (unix s) to ``outdir``'s wall-time
    ledger (a killed segment before it: closed by close_killed_segment).  The
    ledger is written before the run, so it outlives a kill."""
    path = outdir / SEGMENTS_FILE
    segs = json.loads(path.read_text()) if path.exists() else []
    segs.append({"start": t_start, "end": None, "wall_s": None})
    path.write_text(json.dumps(segs, indent=1))
    return segs


def close_segment(outdir: Path, segs: list[dict], t_end: float, ended: str = "finished") -> list[dict]:
    """Close the last (this run's) segment at ``t_end`` and write the ledger."""
    segs[-1].update(end=t_end, wall_s=t_end - segs[-1]["start"], ended=ended)
    (outdir / SEGMENTS_FILE).write_text(json.dumps(segs, indent=1))
    return segs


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
    t, m_res, m_all, q_sec = [], [], [], []
    for snap in iter_dump_series(find_dump_files(outdir / "dump", "particles"),
                                 required=("x", "vx", "radius")):
        x, r = snap["x"], snap["radius"]
        m = rho * 4.0 / 3.0 * math.pi * r ** 3
        t.append(snap.time_s(dt))
        m_res.append(float(m[x < x_gate].sum()))
        m_all.append(float(m.sum()))
        q_sec.append(compare.section_mass_flux(x, snap["vx"], r, x_section, section_half_depth, rho))
    out = {"time_s": t, "mass_upstream_of_gate_kg": m_res, "mass_in_flume_kg": m_all,
           "section_D_o_m": D_o_section, "mass_flux_at_section_kg_s": q_sec,
           "peak_mass_flux_at_section_kg_s": max(q_sec) if q_sec else None}
    if m_res and m_res[0] > 0:
        frac = np.asarray(m_res) / m_res[0]
        for name, level in (("t_half_empty_s", 0.5), ("t_90pc_empty_s", 0.1)):
            out[name] = first_time_at_or_below(t, frac, level)
    return out


def _reduce(a, spec, scene, p, res, log, finish) -> int:
    loops = re.findall(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", log, re.M)
    res["loop_time_s"] = sum(float(x[0]) for x in loops)
    procs = sorted({int(x[1]) for x in loops})
    if procs:       # the ranks the run used (a --reduce-only call's --np is not that)
        res["ranks"] = procs[0] if len(procs) == 1 else procs
    res["steps"] = sum(int(x[2]) for x in loops)
    res["time_step_s"] = p["time_step"]
    pp = scenes.merge(p.get("postproc") or {}, json.loads(a.postproc))
    if scene == "cannon":
        pp.setdefault("D_c", float(p["cannon"]["D_tir"]))
    if spec.get("plateau") == "physical" and scene == "cannon":
        pp["plateau"] = physical_plateau(p)
    p["postproc"] = pp
    try:
        summ = reduce_run(a.outdir, p)
    except Exception as exc:          # a run whose force never plateaus: say so
        res["summary_error"] = f"reduction failed: {type(exc).__name__}: {exc}"
        if not a.instrument:          # stability runs are judged on their checks
            res.update(status="failed", message=res["summary_error"])
            return finish(1)
        summ = {}
    if scene == "cannon" and summ:
        from summarize_run import imposed_flow, imposed_values
        summ["imposed"] = imposed_values(summ, p, imposed_flow(p, a.outdir))
    keep = ("F_palier_N", "F_palier_sem_N", "sigma_mg_N", "plateau", "D_c_m", "h_m", "h_sem_m", "U_m_s", "Phi",
            "U_wall_m_s", "Fr", "Fr_wall", "Cd", "Cd_wall", "reference_area", "imposed",
            "thickness_vs_D_o", "basal_velocity", "profiles_at_D_c", "n_particle_snapshots", "influence",
            "station_window")
    res["summary"] = {k: summ.get(k) for k in keep}
    if spec.get("D_o_list"):
        # the study's measurements at the experiments' distances (centre and wall volumes)
        at = {}
        for D in spec["D_o_list"]:
            q = scenes.merge(p, {"postproc": {"D_c": float(D)}})
            try:
                s2 = reduce_run(a.outdir, q)
            except Exception as exc:
                at[f"{float(D):g}"] = {"error": f"{type(exc).__name__}: {exc}"}
                continue
            at[f"{float(D):g}"] = {k: s2.get(k) for k in ("h_m", "h_sem_m", "h_n_snapshots", "U_m_s",
                                                            "U_wall_m_s", "h_wall_m", "U_wall_own_depth_m_s",
                                                            "Phi", "Fr", "Fr_wall")}
        res["at_D_o"] = at
    if scene == "full_flume":
        # the surge's shape: a reservoir that empties faster gives a higher, shorter force
        fs = read_force_series(a.outdir / p["output"]["force_file"])
        res["hydrograph"] = hydrograph(fs["time_s"].to_numpy(), fs["fx_N"].to_numpy(),
                                       float(pp.get("dt_s", 0.1)))
        res["fill"] = yaml.safe_load((a.outdir / "fill.yaml").read_text()) \
            if (a.outdir / "fill.yaml").exists() else None
        res["reservoir_discharge"] = reservoir_discharge(a.outdir, p)
    if a.instrument:
        try:
            res["stability"] = stability_checks(a.outdir, p)
        except Exception as exc:
            res.update(status="failed", message=f"stability checks failed: {type(exc).__name__}: {exc}")
            return finish(1)
    if scene == "cannon":   # the stability checks have already read every dump for them
        res["leaks"] = res["stability"]["leaks"] if a.instrument else \
            leaks_from_dumps(a.outdir, float(p["flume"]["width"]))
    res.update(status="ok", message="ran to the end")
    return finish(0)


if __name__ == "__main__":
    from postproc.errors import install_warning_format
    install_warning_format()        # run logs name no path of this machine
    raise SystemExit(main())
