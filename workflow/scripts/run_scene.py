#!/usr/bin/env python3
"""Render and run one scene (deposit, cannon, slow_drag, full_flume, shear_box) into a
run folder, then write ``provenance.json``: parameters, deck hash, LIGGGHTS
version, ranks, wall time and particle-timesteps per second.

    python workflow/scripts/run_scene.py SCENE OUTDIR --overrides JSON [--sample PATH] [--np N]

A run that fails (LIGGGHTS error, lost atoms, NaN force) exits non-zero with
the reason on stderr, so its Snakemake rule fails with it.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
from pathlib import Path

from decks import LiggghtsError, liggghts_version
from decks.run import software_versions
from decks.materials import ParameterError
from decks.render import deck_hash
from decks.scenes import default_params, run_scene
from pipeline.record_keys import code_fingerprint
from pipeline.sweep import deep_merge
from postproc.file_writes import write_text_atomic

ROOT = Path(__file__).resolve().parents[2]


def throughput(log: str) -> dict:
    """Grains, steps and particle-timesteps/s over the runs of a LIGGGHTS log.

    Particle-steps are summed from the thermo rows (atoms x steps between
    rows), since the grain count falls as passed grains are deleted; the
    time is LIGGGHTS' own loop time.
    """
    loops = re.findall(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", log, re.M)
    if not loops:
        return {}
    t = sum(float(a) for a, *_ in loops)
    pts, prev = 0, None
    for block in re.findall(r"^\s*Step\s+Atoms.*?\n(.*?)^Loop time", log, re.M | re.S):
        prev = None
        for line in block.splitlines():
            tok = line.split()
            if len(tok) >= 2 and tok[0].isdigit() and tok[1].isdigit():
                step, atoms = int(tok[0]), int(tok[1])
                if prev is not None:
                    pts += (step - prev[0]) * 0.5 * (atoms + prev[1])
                prev = (step, atoms)
    if pts == 0:  # no thermo rows: the final count
        pts = sum(int(s) * int(n) for _, _, s, n in loops)
    return {"loop_time_s": t, "steps": sum(int(s) for _, _, s, _ in loops),
            "particle_steps": int(pts), "particle_steps_per_s": pts / t if t > 0 else math.nan}


def check_force_series(path: Path) -> None:
    if not path.exists():
        return
    import numpy as np
    import pandas as pd
    f = pd.read_csv(path)
    if not np.isfinite(f.select_dtypes("number").to_numpy()).all():
        raise RuntimeError(f"{path}: NaN or infinite force (the run blew up)")


def check_last_snapshot(outdir: Path, max_speed_m_s: float) -> None:
    """A blow-up (an unstable contact, a too-large step) shows as grains far
    faster than any physical speed of these scenes (< 10 m/s); LIGGGHTS would
    then drop them at the box faces (thermo_modify lost ignore) without error."""
    import numpy as np
    from postproc.dumpio import find_dump_files, iter_dump
    files = find_dump_files(outdir / "dump", "particles")
    if not files:
        return
    for snap in iter_dump(files[-1], required=("vx", "vy", "vz")):
        v = np.sqrt(snap["vx"] ** 2 + snap["vy"] ** 2 + snap["vz"] ** 2)
        if not np.isfinite(v).all() or (len(v) and v.max() > max_speed_m_s):
            i = int(np.nanargmax(np.where(np.isfinite(v), v, np.inf)))
            raise RuntimeError(f"{files[-1]}: grain id {int(snap['id'][i])} at {v[i]:.3g} m/s "
                               f"> max_speed {max_speed_m_s:g} m/s (energy blow-up)")


def _utc(t: float) -> str:
    """A time.time() as an ISO 8601 UTC time stamp, to the second."""
    import datetime
    return datetime.datetime.fromtimestamp(t, datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("outdir", type=Path)
    ap.add_argument("--overrides", default="{}", help="JSON deep-merged over the scene defaults")
    ap.add_argument("--sample", type=Path, help="deposit sample file (cannon, slow_drag)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks")
    ap.add_argument("--max-speed", type=float, default=30.0,
                    help="m/s: a grain faster than this in the last dump fails the run (blow-up)")
    args = ap.parse_args(argv)
    params = deep_merge(default_params(args.scene), json.loads(args.overrides))
    if args.sample:
        params["sample"] = str(args.sample.resolve())
    t0 = time.time()
    try:
        res = run_scene(args.scene, params, args.outdir, np=args.np)
        for series in ("force.csv", "shear.csv"):           # the shear box writes shear.csv
            check_force_series(args.outdir / series)
        check_last_snapshot(args.outdir, args.max_speed)
    except (LiggghtsError, ParameterError, RuntimeError, KeyError, ValueError) as exc:
        print(f"run_scene {args.scene} {args.outdir}: {exc}", file=sys.stderr)
        return 1
    deck = (args.outdir / "in.deck").read_text()
    t1 = time.time()
    prov = {"scene": args.scene, "ranks": args.np, "wall_time_s": t1 - t0,
            # when it ran (UTC): a sweep's end-to-end wall time is from its first start to its last finish
            "started_at": _utc(t0), "finished_at": _utc(t1),
            "deck_sha256": deck_hash(deck), "liggghts_version": liggghts_version(),
            "plugin_version": (ROOT / "contact_models" / "VERSION").read_text().strip(),
            # the code that made these numbers: a record checks it against its key's (pipeline.record_keys)
            "code_fingerprint": code_fingerprint(args.scene, ROOT),
            **throughput(res.log), "overrides": json.loads(args.overrides),
            "software": software_versions()}
    # the run has finished: its restart files are spent. Kept, a rerun of this run
    # (its sample changed, --forcerun) would "resume" from its last one and run only
    # the tail on the old state (seen in make faults), since the deck names the sample
    # by path. Removed before the finished mark: a kill between them starts afresh.
    for f in (args.outdir / "restart").glob("flow.*.restart"):
        f.unlink()
    # the run's "finished" mark (the rule's output): whole or absent, never half written
    write_text_atomic(args.outdir / "provenance.json", json.dumps(prov, indent=1))
    print(f"{args.scene} {args.outdir}: {prov.get('steps')} steps in {prov['wall_time_s']:.1f} s, "
          f"{prov.get('particle_steps_per_s', float('nan')) / 1e6:.2f} M particle-steps/s on {args.np} ranks")
    return 0


if __name__ == "__main__":
    from postproc.errors import install_warning_format
    install_warning_format()        # run logs name no path of this machine
    raise SystemExit(main())
