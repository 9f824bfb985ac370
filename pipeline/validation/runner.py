"""One validation run (a run of :mod:`pipeline.validation.specs`) into its run
folder, and its result (``result.json``: workflow/scripts/validate_run.py).

- ``expect: ok``: render the scene (decks.scenes), optionally instrumented
  (cannon only: the energy ledger and the largest grain-grain overlap every
  ``ledger_every`` steps, ledger.csv; with the spec's ``dump_contacts`` the
  contacts dumped at the ledger lines too, for the ledger with their stored
  energy; the scene's ``instrument`` options, :mod:`.instrument`), run LIGGGHTS
  holding the CPU lock (the wall time counts from when it is held), reduce
  with postproc.reduce_run (+ the imposed Fr, Cd of the cannon) and, when
  instrumented, the stability checks (:mod:`.reductions`).
  A plain run of a restartable scene (cannon, full flume) that was killed
  continues from its restart files (decks.scenes.run_scene) when asked
  again; ``wall_segments.json`` (:mod:`.segments`) keeps the wall time of
  every segment.
- ``expect: python_guard``: the scene's Python check must refuse the time
  step; the result records its message.
- ``expect: liggghts_guard``: the deck is rendered at an accepted step, its
  ``timestep`` line multiplied by ``timestep_factor`` (cannon only: the
  scene's ``instrument.timestep_factor``, applied after the Python check);
  the plugin must stop LIGGGHTS with its time-step error.

The result always has ``status`` (ok / guard_stopped / failed) and
``message``; the code returned is 0 when the outcome is the expected one.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import yaml

from decks import scenes
from decks.materials import ParameterError
from decks.run import LiggghtsError, run_deck
from pipeline.cpulock import cpu_lock
from postproc.dumpio import read_force_series
from postproc.forces import hydrograph
from postproc.imposed_flow import imposed_flow, imposed_values
from postproc.run import reduce_run

from pipeline.validation.instrument import instrument_options
from postproc.validation.reductions import leaks_from_dumps, loop_stats, physical_plateau, reservoir_discharge, stability_checks
from pipeline.validation.segments import SEGMENTS_FILE, close_killed_segment, close_segment, open_segment

__all__ = ["run_validation", "SUMMARY_KEYS", "STATION_KEYS"]

#: the entries of reduce_run's summary a validation result keeps
SUMMARY_KEYS = ("F_palier_N", "F_palier_sem_N", "sigma_mg_N", "plateau", "D_c_m", "h_m", "h_sem_m", "U_m_s",
                "Phi", "U_wall_m_s", "Fr", "Fr_wall", "Cd", "Cd_wall", "reference_area", "imposed",
                "thickness_vs_D_o", "basal_velocity", "profiles_at_D_c", "n_particle_snapshots", "influence",
                "station_window")
#: and at each of the experiments' distances D_o (centre and wall volumes)
STATION_KEYS = ("h_m", "h_sem_m", "h_n_snapshots", "U_m_s", "U_wall_m_s", "h_wall_m", "U_wall_own_depth_m_s",
                "Phi", "Fr", "Fr_wall")


def run_validation(spec: dict, outdir: Path, sample: Path | None = None, np: int = 2, lock: str = "",
                   postproc: dict | None = None, instrument: bool = False, ledger_every: int = 50,
                   timeout_s: float | None = None, reduce_only: bool = False) -> tuple[int, dict]:
    """Run (or, ``reduce_only``, reduce again) the validation run ``spec`` in
    ``outdir``: returns (exit code, result).  ``postproc``: reduction options
    over the scene's; ``lock``: the CPU lock file ("" for none)."""
    outdir = Path(outdir)
    scene = spec["scene"]
    params = scenes.merge(scenes.default_params(scene), spec.get("overrides", {}))
    if sample:
        params["sample"] = str(Path(sample).resolve())
    outdir.mkdir(parents=True, exist_ok=True)
    res = {"run": outdir.name, "spec": spec, "ranks": np, "status": "failed", "message": ""}
    expect = spec.get("expect", "ok")
    postproc = postproc or {}

    if expect == "python_guard":
        try:
            scenes.check_params(scene, params)
        except ParameterError as exc:
            res.update(status="guard_stopped", message=str(exc), stopped_by="python")
            return 0, res
        res["message"] = "the Python check accepted the step (expected a refusal)"
        return 1, res

    if reduce_only:
        res.update(_earlier_times(outdir))
        p = yaml.safe_load((outdir / "params.yaml").read_text())
        log = (outdir / "stdout.txt").read_text()
        return reduce_into(res, outdir, spec, p, log, postproc, instrument), res
    factor = float(spec.get("timestep_factor", 1.0))
    if instrument or expect == "liggghts_guard":
        if scene != "cannon":
            res["message"] = f"instrumented or liggghts_guard run of a {scene}: cannon only"
            return 1, res
        params = scenes.merge(params, instrument_options(ledger_every if instrument else None,
                                                         factor if expect == "liggghts_guard" else 1.0,
                                                         contacts_at_ledger=bool(spec.get("dump_contacts"))))
    resumable = not instrument and expect == "ok" and scene in scenes.RESTARTABLE
    # a killed run's segment ends at its last write: close it before the deck is rendered again
    was_cut = resumable and close_killed_segment(outdir)
    old_hash = None
    if (outdir / "params.yaml").exists():
        old_hash = (yaml.safe_load((outdir / "params.yaml").read_text()) or {}).get("deck_sha256")
    try:
        deck = scenes.render_scene(scene, params, outdir)
    except ParameterError as exc:
        res["message"] = f"parameters refused: {exc}"
        return 1, res
    text = deck.read_text()
    p = yaml.safe_load((outdir / "params.yaml").read_text())
    if expect == "liggghts_guard":
        # the accepted step as the deck would write it (10 digits), and the deck's
        old = float(f"{float(p['time_step']):.10g}")
        new = float(p["derived"].get("time_step_in_deck", old))
        res["timestep"] = {"accepted_s": old, "run_s": new, "factor": factor,
                           "safe_step_s": p["time_step_info"]["safe_step"]}
    # a plain (not instrumented) run of a scene with restart files continues an
    # interrupted run of the same deck (scenes.run_scene); its wall time is kept per segment
    if resumable and (old_hash != p.get("deck_sha256") or not was_cut):
        # another deck's restart files, or a run that finished asked again: start afresh
        for f in list((outdir / "restart").glob("flow.*.restart")) + [outdir / SEGMENTS_FILE]:
            f.unlink(missing_ok=True)
    t_wait = time.time()
    with cpu_lock(lock):
        t0 = time.time()
        segments = open_segment(outdir, t0) if resumable else None
        (outdir / "resumed_from.txt").unlink(missing_ok=True)    # run_scene writes it anew
        try:
            if resumable:
                run = scenes.run_scene(scene, params, outdir, np=np, timeout_s=timeout_s)
            else:
                run = run_deck(text, outdir, np=np, timeout_s=timeout_s)
            err = None
        except LiggghtsError as exc:
            err = str(exc)
        res["wall_time_s"] = time.time() - t0
    res["lock_wait_s"] = t0 - t_wait
    if segments is not None:
        segments = close_segment(outdir, segments, time.time(),
                                 "finished" if err is None else f"failed: {err[:200]}")
        res["wall_time_segments"] = segments
        res["wall_time_total_s"] = sum(s["wall_s"] for s in segments)
        rf = outdir / "resumed_from.txt"
        res["resumed_from"] = rf.read_text().strip() if rf.exists() else None
    if expect == "liggghts_guard":
        if err and "exceeds the safe step" in err:
            res.update(status="guard_stopped", message=err.split(": ", 1)[-1], stopped_by="liggghts")
            return 0, res
        res["message"] = err or "LIGGGHTS ran the unsafe step (expected the plugin to stop it)"
        return 1, res
    if err:
        res["message"] = err
        return 1, res
    return reduce_into(res, outdir, spec, p, run.log, postproc, instrument), res


def _earlier_times(outdir: Path) -> dict:
    """A finished run's times, for its reduction alone: from its result.json,
    or (Snakemake removes a failed job's output) from the wall-time ledger."""
    rpath, spath = outdir / "result.json", outdir / SEGMENTS_FILE
    old_res = json.loads(rpath.read_text()) if rpath.exists() else {}
    out = {k: old_res.get(k) for k in ("wall_time_s", "lock_wait_s", "wall_time_segments",
                                       "wall_time_total_s", "resumed_from")}
    if out["wall_time_s"] is None and spath.exists():
        segs = json.loads(spath.read_text())
        out.update(wall_time_segments=segs, wall_time_s=segs[-1].get("wall_s"),
                   wall_time_total_s=sum(float(x.get("wall_s") or 0.0) for x in segs))
        rf = outdir / "resumed_from.txt"
        out["resumed_from"] = rf.read_text().strip() if rf.exists() else None
    return out


def reduce_into(res: dict, outdir: Path, spec: dict, p: dict, log: str, postproc: dict,
                instrument: bool) -> int:
    """Reduce the finished run in ``outdir`` (its params.yaml ``p`` and
    LIGGGHTS ``log``) into ``res``; returns the exit code."""
    scene = spec["scene"]
    # the ranks the run used, from its log (a reduce-only call's np is not that)
    res.update(loop_stats(log))
    res["time_step_s"] = p["time_step"]
    pp = scenes.merge(p.get("postproc") or {}, postproc)
    if scene == "cannon":
        pp.setdefault("D_c", float(p["cannon"]["D_tir"]))
    if spec.get("plateau") == "physical" and scene == "cannon":
        pp["plateau"] = physical_plateau(p)
    p["postproc"] = pp
    try:
        summ = reduce_run(outdir, p)
    except Exception as exc:          # a run whose force never plateaus: say so
        res["summary_error"] = f"reduction failed: {type(exc).__name__}: {exc}"
        if not instrument:            # stability runs are judged on their checks
            res.update(status="failed", message=res["summary_error"])
            return 1
        summ = {}
    if scene == "cannon" and summ:
        summ["imposed"] = imposed_values(summ, p, imposed_flow(p, outdir))
    res["summary"] = {k: summ.get(k) for k in SUMMARY_KEYS}
    if spec.get("D_o_list"):
        res["at_D_o"] = at_stations(outdir, p, spec["D_o_list"])
    if scene == "full_flume":
        # the surge's shape: a reservoir that empties faster gives a higher, shorter force
        fs = read_force_series(outdir / p["output"]["force_file"])
        res["hydrograph"] = hydrograph(fs["time_s"].to_numpy(), fs["fx_N"].to_numpy(),
                                       float(pp.get("dt_s", 0.1)))
        res["fill"] = yaml.safe_load((outdir / "fill.yaml").read_text()) \
            if (outdir / "fill.yaml").exists() else None
        res["reservoir_discharge"] = reservoir_discharge(outdir, p)
    if instrument:
        try:
            res["stability"] = stability_checks(outdir, p)
        except Exception as exc:
            res.update(status="failed", message=f"stability checks failed: {type(exc).__name__}: {exc}")
            return 1
    if scene == "cannon":   # the stability checks have already read every dump for them
        res["leaks"] = res["stability"]["leaks"] if instrument else \
            leaks_from_dumps(outdir, float(p["flume"]["width"]))
    res.update(status="ok", message="ran to the end")
    return 0


def at_stations(outdir: Path, p: dict, D_o_list) -> dict:
    """The study's measurements at the experiments' distances D_o (m): the
    reduction again with D_c = D_o, keyed by ``f"{D_o:g}"``."""
    at = {}
    for D in D_o_list:
        q = scenes.merge(p, {"postproc": {"D_c": float(D)}})
        try:
            s2 = reduce_run(outdir, q)
        except Exception as exc:
            at[f"{float(D):g}"] = {"error": f"{type(exc).__name__}: {exc}"}
            continue
        at[f"{float(D):g}"] = {k: s2.get(k) for k in STATION_KEYS}
    return at
