"""The atlas' committed run records: one small JSON per finished run.

A long sweep is computed in batches on machines that may be replaced, so each
finished run's reduced figures and provenance are committed
(``data/atlas/runs/<run>.json``, a few kB, no dumps) and the atlas is built
from those records only. A record carries the *key* of the run it reduces
(a hash of the scene, its parameter overrides, the deposit sample's
parameters and the reduction's choices): the pipeline skips a run whose
committed record has the current key, and reruns it when any of these change.

This module also holds the two tables the trims are judged by:
:func:`trim_table` (each check point at the atlas setting against the
reference-size setting, over the same seeds) and :func:`cost_table` (wall
time per run and per point).
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Iterable

import numpy as np
import pandas as pd

__all__ = ["record_key", "run_record", "domain_measures", "atlas_frame", "withhold", "load_records", "committed_key", "trim_table",
           "cost_table", "end_to_end", "git_commit", "code_fingerprint", "check_run_code", "RECORD_VERSION"]

from pipeline.record_keys import (RECORD_VERSION, check_run_code, code_fingerprint, committed_key, git_commit,
                                  record_key)


def _f(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(v)


def run_record(summary: dict, run_id: str, spec: dict, key: str, sample_provenance: dict,
               commit: str) -> dict:
    """The committed record of one run from its ``summary.json`` (the
    pipeline's reduction with labels and provenance) and its sweep spec."""
    prov = summary.get("provenance") or {}
    # the run (and its deposit, where its provenance is kept) made by the checkout's code
    code = check_run_code(prov, spec["scene"], f"run {run_id}")
    if sample_provenance:
        check_run_code(sample_provenance, "deposit", f"the deposit {spec['sample']} of run {run_id}")
    area = summary.get("reference_area") or {}
    cd = _f(summary.get("Cd"))
    rel = _f(summary.get("Cd_rel_sem"))
    obst = (summary.get("config") or {})
    meas = summary.get("measured") or {}
    ow, oh = spec.get("obstacle_width_m"), spec.get("obstacle_height_m")
    return {
        "run": run_id, "key": key, "record_version": RECORD_VERSION,
        "method": spec["scene"], "obstacle": spec["obstacle"], "alpha_c": float(spec["alpha_c"]),
        "seed": int(spec["seed"]), "Fr": float(spec["Fr"]), "Fr_measured": _f(meas.get("Fr")),
        "Cd": cd, "Cd_block_sem": cd * rel if cd is not None and rel is not None else None,
        "Cd_measured": _f(meas.get("Cd")),
        # Cd under each reference-area convention (S_o = l_o min / max(h_o, h_e)); the
        # default is ``Cd`` with its ``area_rule``
        "Cd_S_min": _f((summary.get("imposed") or {}).get("Cd_S_min")),
        "Cd_S_max": _f((summary.get("imposed") or {}).get("Cd_S_max")),
        # a slow drag's bed: its grains, and h_e and Phi on the obstacle's path
        "bed": summary.get("bed"),
        "n_grains_bed": (summary.get("bed") or {}).get("n_grains_bed"),
        "F_palier_N": _f(summary.get("F_palier_N")), "F_palier_sem_N": _f(summary.get("F_palier_sem_N")),
        "h_m": _f(summary.get("h_m")), "U_m_s": _f(summary.get("U_m_s")), "Phi": _f(summary.get("Phi")),
        "S_o_m2": _f(area.get("S_o_m2")), "area_rule": area.get("formula"),
        "width_correction": bool(area.get("width_correction", False)),
        "obstacle_width_m": _f(ow if ow is not None else obst.get("l_o")),
        "obstacle_height_m": _f(oh if oh is not None else obst.get("h_o")),
        "rho_kg_m3": _f(obst.get("rho")),
        "plateau": summary.get("plateau"),
        "numerics": summary.get("numerics"),      # time step, its fraction of the critical, steps
        "deck_sha256": prov.get("deck_sha256"), "liggghts_version": prov.get("liggghts_version"),
        "plugin_version": prov.get("plugin_version"), "commit": commit,
        "code_fingerprint": code,                  # plugin, templates, defaults, reduction version: the run's
        "software": prov.get("software"),          # Python, its packages and Open MPI
        "ranks": prov.get("ranks"), "wall_time_s": _f(prov.get("wall_time_s")),
        "steps": prov.get("steps"), "particle_steps_per_s": _f(prov.get("particle_steps_per_s")),
        "sample": spec["sample"], "sample_wall_time_s": _f(sample_provenance.get("wall_time_s")),
        # when the run and its deposit ran (UTC; absent in a record made before they were kept)
        "started_at": prov.get("started_at"), "finished_at": prov.get("finished_at"),
        "sample_started_at": sample_provenance.get("started_at"),
        "sample_finished_at": sample_provenance.get("finished_at"),
        "overrides": spec["overrides"],
        # the obstacle as run (its meshes' extents too) and what the obstacle's studies read
        "obstacle_geometry": summary.get("obstacle_geometry"),
        "force_components": {k: _f(v) for k, v in (summary.get("force") or {}).items()
                             if k.startswith("mean_") and k.endswith("_N")},
        # the reduction's dead zone, influence length and D_c are those of a fixed
        # obstacle in a flow: for an obstacle moving through a bed at rest they mean
        # nothing, so a slow drag's are null
        "domain": domain_measures(summary) if spec["scene"] != "slow_drag"
        else {k: None for k in domain_measures({})},
    }


def domain_measures(summary: dict) -> dict:
    """The mobilized domain of a run's summary: the dead zone (volume V_zm,
    length l_zm = V_zm / (Phi_i l_o h_o), its height and upstream extent),
    the influence length measured from the basal velocity (D_c of the
    ``influence`` rule, not the D_c the cannon's values are taken at) and the
    coordination number at D_c."""
    dz = summary.get("dead_zone") or {}
    inf = summary.get("influence") or {}
    return {"V_zm_m3": _f(dz.get("V_zm_m3")), "l_zm_m": _f(dz.get("l_zm_m")),
            "dead_zone_height_m": _f(dz.get("height_m")), "dead_zone_extent_m": _f(dz.get("length_m")),
            "D_c_influence_m": _f(inf.get("D_c_m")), "D_c_rule": inf.get("rule"),
            # the basal-velocity peak between the grid's points (the grid is 2 cm)
            "D_peak_subgrid_m": _f(inf.get("D_peak_subgrid_m")),
            "Z": _f(summary.get("Z")), "Z_gg": _f(summary.get("Z_gg"))}


def atlas_frame(records: list[dict]) -> pd.DataFrame:
    """The per-run table of the atlas (postproc.atlas.runs_frame) from records.
    A slow drag has no measured flow to speak of (the bed is at rest away from
    the obstacle): its ``Fr_measured`` and ``Cd_measured`` are left empty, not the bed's creep."""
    from postproc.atlas import runs_frame
    records = [dict(r, plateau_duration_s=(r.get("plateau") or {}).get("duration_s")) for r in records]
    df = runs_frame(records)
    df.loc[df["method"] == "slow_drag", ["Fr_measured", "Cd_measured"]] = np.nan
    return df


def withhold(frame: pd.DataFrame, rules: list[dict]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(kept, withheld) rows of a per-run table. A rule ``{method, alpha_c:
    [...], reason}`` withholds that method's runs at those alpha_c from the
    published atlas (a setting that failed its check: the look-up then refuses
    that part of the domain instead of answering from it); the withheld rows
    keep their reason, for the record."""
    mask = pd.Series(False, index=frame.index)
    why = pd.Series("", index=frame.index, dtype=object)
    for r in rules or []:
        m = (frame["method"] == r["method"]) & frame["alpha_c"].isin([float(a) for a in r["alpha_c"]])
        why[m & ~mask] = r["reason"]
        mask |= m
    withheld = frame[mask].assign(reason=why[mask])
    return frame[~mask].reset_index(drop=True), withheld.reset_index(drop=True)


def load_records(paths: Iterable) -> list[dict]:
    """The records at ``paths``; a missing or unreadable one is an error naming it."""
    out = []
    for p in paths:
        p = Path(p)
        try:
            out.append(json.loads(p.read_text()))
        except (OSError, ValueError) as e:
            raise ValueError(f"{p}: not a readable run record ({e})") from None
    return out


def _stats(cds: np.ndarray) -> tuple:
    n = len(cds)
    m = float(np.mean(cds)) if n else math.nan
    sd = float(np.std(cds, ddof=1)) if n > 1 else math.nan
    return m, sd, sd / math.sqrt(n) if n > 1 else math.nan


def trim_table(records: list[dict], pairs: list[tuple[str, str]], tolerance_rel: float) -> pd.DataFrame:
    """Each check point at the atlas setting against the reference size.

    ``pairs``: (atlas run id, reference run id) for the same method, Fr,
    alpha_c and seed. One row per (method, Fr, alpha_c): both means over the
    seeds with their between-seed sd, the relative difference and its noise
    (the two means' standard errors combined), the mean wall time of each
    and the speed-up, and ``within`` = |difference| <= tolerance_rel.
    """
    by_id = {r["run"]: r for r in records}
    rows = {}
    for a_id, r_id in pairs:
        a, r = by_id.get(a_id), by_id.get(r_id)
        if a is None or r is None:
            raise ValueError(f"trim check: no record for {a_id if a is None else r_id}")
        k = (a["method"], a["Fr"], a["alpha_c"])
        rows.setdefault(k, []).append((a, r))
    out = []
    for (method, fr, alpha), prs in sorted(rows.items()):
        ca = np.array([a["Cd"] for a, _ in prs], dtype=float)
        cr = np.array([r["Cd"] for _, r in prs], dtype=float)
        ma, sda, sea = _stats(ca)
        mr, sdr, ser = _stats(cr)
        ta = float(np.mean([a["wall_time_s"] for a, _ in prs]))
        tr = float(np.mean([r["wall_time_s"] for _, r in prs]))
        diff = ma / mr - 1.0
        out.append({"method": method, "Fr": fr, "alpha_c": alpha, "n_seeds": len(prs),
                    "Cd_atlas": ma, "Cd_atlas_sd": sda, "Cd_reference": mr, "Cd_reference_sd": sdr,
                    "rel_diff": diff, "rel_noise": math.hypot(sea, ser) / mr,
                    "wall_time_atlas_s": ta, "wall_time_reference_s": tr, "speedup": tr / ta,
                    "within": bool(abs(diff) <= tolerance_rel)})
    return pd.DataFrame(out)


PAUSE_S = 300.0  # no job running for longer than this: the sweep was stopped and resumed
# (the longest gap between an atlas sweep's jobs, its reductions and Snakemake, is about a minute)


def end_to_end(records: list[dict], pause_s: float = PAUSE_S) -> dict:
    """The wall time from the first start (a run's or its deposit's) to the last
    finish among ``records`` that carry their time stamps: what a sweep computed
    in one go from nothing took, whatever ran in parallel (not a sum of run
    times). Returns {first_start, last_finish, wall_s, n_timed, n, runs_wall_s,
    n_deposits, deposits_wall_s, other_s, pauses, running_s}: of the wall time, the
    LIGGGHTS runs' own, their deposits' (each sample once) and the rest (reductions,
    records, Snakemake between jobs) when everything ran one job at a time; wall_s
    None when no record carries time stamps. ``pauses`` are the stretches longer than
    ``pause_s`` in which no run or deposit was running (a sweep stopped and resumed,
    for example across sessions), as (from, to, seconds); ``running_s`` is the wall
    time without them, ``other_s`` the rest of ``running_s``."""
    import datetime

    def parse(t):
        return datetime.datetime.strptime(t, "%Y-%m-%dT%H:%M:%SZ").replace(tzinfo=datetime.timezone.utc)

    def text(t):
        return t.strftime("%Y-%m-%dT%H:%M:%SZ")
    spans, timed = [], 0
    runs_s, deposits = 0.0, {}
    for r in records:
        if r.get("started_at") and r.get("finished_at"):
            timed += 1
            spans.append((parse(r["started_at"]), parse(r["finished_at"])))
            runs_s += float(r.get("wall_time_s") or 0.0)
            if r.get("sample_started_at"):
                a = parse(r["sample_started_at"])
                b = (parse(r["sample_finished_at"]) if r.get("sample_finished_at")
                     else a + datetime.timedelta(seconds=float(r.get("sample_wall_time_s") or 0.0)))
                spans.append((a, b))
                deposits[r["sample_started_at"]] = float(r.get("sample_wall_time_s") or 0.0)
    if not timed:
        return {"first_start": None, "last_finish": None, "wall_s": None, "n_timed": 0, "n": len(records),
                "runs_wall_s": None, "n_deposits": 0, "deposits_wall_s": None, "other_s": None,
                "pauses": [], "running_s": None}
    spans.sort()
    pauses, busy_until = [], spans[0][1]
    for a, b in spans[1:]:
        if (a - busy_until).total_seconds() > pause_s:
            pauses.append((text(busy_until), text(a), (a - busy_until).total_seconds()))
        busy_until = max(busy_until, b)
    first, last = spans[0][0], max(b for _, b in spans)
    wall = (last - first).total_seconds()
    running = wall - sum(p[2] for p in pauses)
    dep = sum(deposits.values())
    return {"first_start": text(first), "last_finish": text(last),
            "wall_s": wall, "n_timed": timed, "n": len(records), "runs_wall_s": runs_s,
            "n_deposits": len(deposits), "deposits_wall_s": dep, "other_s": running - runs_s - dep,
            "pauses": pauses, "running_s": running}


def cost_table(records: list[dict], counted_samples: frozenset = frozenset()) -> pd.DataFrame:
    """Wall time per method: runs, total and mean per run (s), and the
    deposits (each counted once, by sample id; none of ``counted_samples``, the
    deposits another table already counts: shared, computed once)."""
    df = pd.DataFrame(records)
    rows = []
    for method, g in df.groupby("method"):
        samples = g.drop_duplicates("sample")
        samples = samples[~samples["sample"].isin(counted_samples)]
        rows.append({"method": method, "runs": len(g), "points": g.groupby(["alpha_c", "Fr"]).ngroups,
                     "run_wall_s": float(g["wall_time_s"].sum()),
                     "mean_run_wall_s": float(g["wall_time_s"].mean()),
                     "max_run_wall_s": float(g["wall_time_s"].max()),
                     "deposits": len(samples), "deposit_wall_s": float(samples["sample_wall_time_s"].fillna(0).sum())})
    t = pd.DataFrame(rows)
    if len(t):
        tot = {"method": "all", "runs": int(t["runs"].sum()), "points": int(t["points"].sum()),
               "run_wall_s": float(t["run_wall_s"].sum()),
               "mean_run_wall_s": float(df["wall_time_s"].mean()), "max_run_wall_s": float(df["wall_time_s"].max()),
               "deposits": int(t["deposits"].sum()), "deposit_wall_s": float(t["deposit_wall_s"].sum())}
        t = pd.concat([t, pd.DataFrame([tot])], ignore_index=True)
        t["wall_s_per_point"] = (t["run_wall_s"] + t["deposit_wall_s"]) / t["points"]
    return t
