#!/usr/bin/env python3
"""Throughput of the granular cannon: the walton/walton_coulomb plugin against
LIGGGHTS' built-in hooke/history and hooke/hysteresis, and against YADE, on
the same dense cannon scene, 1 and 2 MPI ranks (YADE: 1 and 2 threads).

Scene: the project's own cannon deck (decks.scenes.render_cannon: PVC base and
side walls, 4 x 4 cm flat obstacle mesh, feeding zone with setforce 0, deletion
of the grains leaving the box, force.csv every 10 steps, per-grain dumps at the
scene's interval) on a dense synthetic sample: an FCC lattice "deposit" (radii
R_m +-2 %, lattice Phi 0.67) cut at h_i = 4 cm, stretched to Phi_i = 0.5 and
tiled along X by the scene's own place_cannon_sample, to ~20 000 or ~100 000
grains (feed length 0.32 / 1.58 m), all at V_i = 3 m/s.  To time the impact
and not only the free flight, the feeding zone ends ``--d-tir`` (default
5 cm) upstream of the obstacle instead of 15 cm: the front hits the obstacle
after ~1 700 steps; the timed window is steps 0..``--steps``.

Throughput = particle-timesteps per second = mean atom count (thermo) x steps /
LIGGGHTS' loop time (YADE: bodies x steps / wall time of O.run).  Shares of
pair / neighbour / communication / output / other (fixes: walls, mesh,
integration) from LIGGGHTS' timing breakdown.  Peak memory: maximum resident
set of a rank (GNU time %M over mpirun and its ranks = the largest process).
Every timed run holds an exclusive flock on /tmp/cpu.lock (shared machine).

    python workflow/scripts/bench_cannon.py                # 20k + 100k, all engines
    python workflow/scripts/bench_cannon.py --quick        # 20k, 1500 steps, no 100k
    python workflow/scripts/bench_cannon.py --sizes 20000 --models walton --ranks 1 \\
        --set neighbor_skin=2.5e-3                          # one variant (tuning)
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from pipeline.benchmarks import MODELS
from postproc.tables import fmt
from pipeline.cpulock import cpu_lock

ROOT = Path(__file__).resolve().parents[2]
LOCK = "/tmp/cpu.lock"
R_MEAN = 2.466e-3
SPREAD = 0.02
DENSITY = 2500.0
GRAINS_PER_M = 63250.0   # placed cannon sample (h_i 4 cm, W 20 cm, Phi 0.5) per metre of feed

BASELINE = "hooke"
BREAKDOWN_KEYS = ("Pair", "Neigh", "Comm", "Outpt", "Other")


# ---------------------------------------------------------------------------
# parsing (unit-tested on tiny inputs: tests/test_bench_cannon.py)
# ---------------------------------------------------------------------------

def parse_breakdown(log: str) -> dict:
    """Shares (%) of pair, neigh, comm, outpt, other over all the runs of a log
    (a chunked deck runs many): seconds summed per category over the summed
    loop time (LIGGGHTS 3.8 'Pair  time (%) = 1.23 (45.6)' lines; 'other' holds
    the fixes: walls, mesh, setforce, gravity, integration)."""
    secs = {key.lower(): sum(float(v) for v in re.findall(rf"^{key}\s+time \(%\) = (\S+) \(", log, re.M))
            for key in BREAKDOWN_KEYS}
    total = sum(secs.values())
    return {k: (100.0 * v / total if total > 0 else float("nan")) for k, v in secs.items()}


def parse_loop(log: str) -> tuple[float, int, int]:
    """(loop time s, procs, steps) summed over the 'Loop time of T on P procs
    for N steps' lines of a log (one per run; a chunked deck has many)."""
    found = re.findall(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", log, re.M)
    if not found:
        raise ValueError("no 'Loop time' line in the LIGGGHTS output")
    return sum(float(t) for t, _, _ in found), int(found[-1][1]), sum(int(n) for _, _, n in found)


def parse_thermo_atoms(log: str) -> list[int]:
    """Atom counts of the thermo rows of all runs (column 'Atoms'); the row
    that starts a run repeats the step that ended the previous one: kept once."""
    rows, seen = [], set()
    for block in re.findall(r"^\s*Step\s+Atoms[^\n]*\n(.*?)^Loop time", log, re.M | re.S):
        for line in block.splitlines():
            f = line.split()
            if len(f) >= 2 and f[0].isdigit() and f[1].isdigit() and int(f[0]) not in seen:
                seen.add(int(f[0]))
                rows.append(int(f[1]))
    return rows


def parse_nlocal(log: str) -> dict:
    """Load balance of the last run: 'Nlocal: avg ave max M min m' -> {avg, max, min}."""
    found = re.findall(r"^Nlocal:\s+(\S+) ave (\S+) max (\S+) min", log, re.M)
    if not found:
        return {"avg": float("nan"), "max": float("nan"), "min": float("nan")}
    a, mx, mn = (float(v) for v in found[-1])
    return {"avg": a, "max": mx, "min": mn}


def parse_neigh_builds(log: str) -> int | None:
    """Neighbour-list builds summed over the runs of a log."""
    found = re.findall(r"^Neighbor list builds = (\d+)", log, re.M)
    return sum(int(v) for v in found) if found else None


def parse_maxrss_kb(text: str) -> int | None:
    """GNU time '-f %M' output (kB); the last integer line."""
    nums = [l.strip() for l in text.splitlines() if l.strip().isdigit()]
    return int(nums[-1]) if nums else None


def parse_yade_result(out: str) -> dict:
    """The 'YADE_RESULT {json}' line of bench/yade_cannon.py."""
    found = re.findall(r"^YADE_RESULT (\{.*\})\s*$", out, re.M)
    if not found:
        raise ValueError("no YADE_RESULT line in the YADE output")
    return json.loads(found[-1])


def derive(rows: list[dict]) -> list[dict]:
    """Add ratio_to_hooke (same size and ranks) and parallel_efficiency
    (pts/s at N ranks / (N x pts/s at 1 rank), same engine/model/size/variant)."""
    def key(r, **kw):
        d = {k: r[k] for k in ("size", "variant", "model", "ranks")}
        d.update(kw)
        return tuple(d[k] for k in ("size", "variant", "model", "ranks"))
    by = {key(r): r for r in rows}
    for r in rows:
        b = by.get(key(r, model=MODELS[BASELINE][0]))
        r["ratio_to_hooke"] = r["pts_per_s"] / b["pts_per_s"] if b else float("nan")
        one = by.get(key(r, ranks=1))
        r["parallel_efficiency"] = (r["pts_per_s"] / (r["ranks"] * one["pts_per_s"])
                                    if one else float("nan"))
    return rows


# ---------------------------------------------------------------------------
# the scene
# ---------------------------------------------------------------------------

def fcc_sample(path: Path, length=0.10, width=0.198, thickness=0.046, seed=1) -> int:
    """A dense 'deposit' on a floor: FCC lattice of spacing 2 sqrt2 R_max (1.002)
    (no overlaps), radii uniform in R_m (1 +- 2 %); a LAMMPS data file."""
    import numpy as np
    from decks.scenes import write_atoms_data
    rng = np.random.default_rng(seed)
    rmax = R_MEAN * (1 + SPREAD)
    a = 2 * math.sqrt(2) * rmax * 1.002
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) * a
    nx, ny, nz = (int(length / a), int((thickness - 2 * rmax) / a) + 1, int((width - 2 * rmax) / a) + 1)
    g = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"), -1)
    P = (g.reshape(-1, 3)[:, None, :] * a + basis[None]).reshape(-1, 3) + rmax
    P = P[(P[:, 1] <= thickness - rmax) & (P[:, 2] <= width - rmax)]
    R = rng.uniform(R_MEAN * (1 - SPREAD), rmax, len(P))
    write_atoms_data(path, R, DENSITY, P, [[0, length + a], [0, thickness + a], [0, width]],
                     title="bench fcc sample")
    return len(P)


def scene_params(sample: Path, size: int, d_tir: float, overrides: dict) -> dict:
    from decks.scenes import merge
    p = {"sample": str(sample),
         "cannon": {"feed_length": round(size / GRAINS_PER_M, 4), "D_tir": d_tir}}
    return merge(p, overrides)


def render(outdir: Path, params: dict, steps: int) -> tuple[str, dict]:
    """The cannon deck (walton) for ``steps`` steps, and the scene record."""
    import yaml
    from decks.params import with_defaults
    from decks.scenes import merge, render_cannon, scene_time_step
    dt = scene_time_step(with_defaults("cannon", params))["time_step"]
    params = merge(params, {"cannon": {"duration": steps * dt}})    # the scene's own run lines
    deck = render_cannon(params, outdir).read_text()
    record = yaml.safe_load((outdir / "params.yaml").read_text())
    if record["derived"]["n_steps"] != steps:
        raise RuntimeError(f"cannon deck: {record['derived']['n_steps']} steps rendered, {steps} wanted")
    deck = re.sub(r"^thermo\s+\d+\s*$", f"thermo {max(1, steps // 10)}", deck, flags=re.M)
    return deck, record


def builtin_deck(deck: str, model: str, record: dict) -> str:
    """The same deck with a built-in model: pair style, wall models, and the
    built-in property lines (youngsModulus 9.6519e7 Pa, Poisson 0.25,
    characteristic velocity 3 m/s: k_n ~ 25 000 N/m for the mean grain pair;
    same e_n and grain-grain friction as the scene, one value for all types)."""
    from decks.materials import builtin_hooke_lines, material_lines, scene_materials
    _, normal, tangential = MODELS[model]
    m = scene_materials(record)
    # the switches' lines (materials.choices) stand before pair_style, apart: left as they are
    walton_lines = material_lines(m, time_step_factor=float(record["materials"]["critical_time_step_factor"]),
                                  choices=False)
    if walton_lines not in deck:
        raise RuntimeError("cannon deck: walton property lines not found")
    gg = record["materials"]["pairs"]["grain-grain"]
    deck = deck.replace(walton_lines, builtin_hooke_lines(3, e_n=float(gg["e_n"]),
                                                          friction_deg=float(gg["friction_deg"]),
                                                          hysteresis=normal == "hooke/hysteresis"))
    return deck.replace("model walton tangential walton_coulomb", f"model {normal} tangential {tangential}")


def run_liggghts(deck: str, workdir: Path, ranks: int, timeout_s: float = 1800) -> dict:
    from decks.run import command, run_tree
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "dump").mkdir(exist_ok=True)
    (workdir / "in.deck").write_text(deck)
    cmd = ["/usr/bin/time", "-f", "%M", "-o", "maxrss.txt"] + command(workdir / "in.deck", ranks)
    with cpu_lock(LOCK):
        proc = run_tree(cmd, workdir, timeout_s)     # a timeout kills the ranks too
    out = proc.stdout + proc.stderr
    (workdir / "stdout.txt").write_text(out)
    if proc.returncode != 0 or re.search(r"^ERROR", out, re.M):
        err = re.findall(r"^(ERROR.*)$", out, re.M)
        raise RuntimeError(f"{workdir}: LIGGGHTS failed: {err[0] if err else out[-500:]}")
    loop, procs, steps = parse_loop(out)
    atoms = parse_thermo_atoms(out)
    mean_atoms = sum(atoms) / len(atoms) if atoms else float("nan")
    rss = parse_maxrss_kb((workdir / "maxrss.txt").read_text()) if (workdir / "maxrss.txt").exists() else None
    nl = parse_nlocal(out)
    return {"loop_time_s": loop, "steps": steps, "grains": atoms[0] if atoms else None,
            "mean_atoms": mean_atoms, "pts_per_s": mean_atoms * steps / loop,
            "peak_rss_mb_per_rank": rss / 1024 if rss else float("nan"),
            "neigh_builds": parse_neigh_builds(out),
            "nlocal_max_over_avg": nl["max"] / nl["avg"] if nl["avg"] else float("nan"),
            **parse_breakdown(out)}


def yade_spec(workdir: Path, record: dict, steps: int) -> Path:
    """The placed sample and the scene geometry for bench/yade_cannon.py."""
    from decks.scenes import read_sample, scene_materials
    s = read_sample(workdir / "sample_placed.data")
    m = scene_materials(record)
    r = R_MEAN
    mats = {t: {"kn": m.per_type[t]["E_n"] * r, "ks": m.per_type[t]["nu"] * m.per_type[t]["E_n"] * r}
            for t in ("grain", "wall", "obstacle")}
    pairs = record["materials"]["pairs"]
    o = record["obstacle"]
    a = math.radians(float(record["flume"]["inclination_deg"]))
    spec = {
        "steps": steps, "dt": float(record["time_step"]), "V_i": float(record["cannon"]["V_i"]),
        "x_feed": float(record["derived"]["x_feed"]), "width": float(record["flume"]["width"]),
        "gravity": [9.81 * math.sin(a), -9.81 * math.cos(a), 0.0],
        "obstacle": {"x_face": float(o["x_face"]), "depth": float(o["depth"]), "width": float(o["width"]),
                     "height": float(o["height"]), "elevation": float(o["elevation"]),
                     "z_centre": float(o["z_centre"])},
        "materials": mats,
        "e_n": float(pairs["grain-grain"]["e_n"]),
        "friction_deg": {"grain": float(pairs["grain-grain"]["friction_deg"]),
                         "wall": float(pairs["grain-wall"]["friction_deg"]),
                         "obstacle": float(pairs["grain-obstacle"]["friction_deg"])},
        "density": DENSITY,
        "pos": s["pos"].round(9).tolist(), "radius": s["radius"].round(10).tolist(),
    }
    path = workdir / "yade_spec.json"
    path.write_text(json.dumps(spec))
    return path


def run_yade(spec: Path, threads: int, timeout_s: float = 1800) -> dict:
    script = ROOT / "bench" / "yade_cannon.py"
    cmd = ["/usr/bin/time", "-f", "%M", "-o", "maxrss.txt", "yade", "-n", "-x", "-j", str(threads),
           str(script), str(spec)]
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    env.pop("DISPLAY", None)
    with cpu_lock(LOCK):
        proc = subprocess.run(cmd, cwd=spec.parent, env=env, capture_output=True, text=True,
                              timeout=timeout_s, stdin=subprocess.DEVNULL)
    out = proc.stdout + proc.stderr
    (spec.parent / f"yade_{threads}.txt").write_text(out)
    res = parse_yade_result(out)
    rss = parse_maxrss_kb((spec.parent / "maxrss.txt").read_text())
    nan = float("nan")
    return {"loop_time_s": res["wall_s"], "steps": res["steps"], "grains": res["bodies"],
            "mean_atoms": res["bodies"], "pts_per_s": res["bodies"] * res["steps"] / res["wall_s"],
            "peak_rss_mb_per_rank": rss / 1024 if rss else nan, "neigh_builds": None,
            "nlocal_max_over_avg": nan, **{k.lower(): nan for k in BREAKDOWN_KEYS},
            "yade_version": res.get("version", "")}


def yade_available() -> bool:
    return shutil.which("yade") is not None


# ---------------------------------------------------------------------------
# report
# ---------------------------------------------------------------------------

COLS = ["variant", "size", "engine", "model", "ranks", "grains", "steps", "loop_time_s", "pts_per_s",
        "ratio_to_hooke", "parallel_efficiency", "peak_rss_mb_per_rank", "pair", "neigh", "comm",
        "outpt", "other", "neigh_builds", "nlocal_max_over_avg"]


def print_table(rows):
    print(f"{'variant':10s} {'grains':>7s} {'model':32s} {'rk':>2s} {'Mpts/s':>7s} {'/hooke':>6s} "
          f"{'eff':>5s} {'MB':>5s} {'pair':>5s} {'neigh':>5s} {'comm':>5s} {'outp':>5s} {'other':>5s}")
    for r in rows:
        print(f"{r['variant']:10s} {r['grains'] or 0:7d} {r['model']:32s} {r['ranks']:2d} "
              f"{r['pts_per_s'] / 1e6:7.2f} {fmt(r['ratio_to_hooke'], '6.3f')} "
              f"{fmt(r['parallel_efficiency'], '5.2f')} {fmt(r['peak_rss_mb_per_rank'], '5.0f')} "
              f"{fmt(r['pair'], '5.1f')} {fmt(r['neigh'], '5.1f')} {fmt(r['comm'], '5.1f')} "
              f"{fmt(r['outpt'], '5.1f')} {fmt(r['other'], '5.1f')}", flush=True)


def parse_set(items: list[str]) -> dict:
    """'a.b=1.5' -> {'a': {'b': 1.5}} (YAML values)."""
    import yaml
    out: dict = {}
    for it in items:
        k, _, v = it.partition("=")
        cur = out
        parts = k.split(".")
        for part in parts[:-1]:
            cur = cur.setdefault(part, {})
        cur[parts[-1]] = yaml.safe_load(v)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[20000, 100000])
    ap.add_argument("--steps", type=int, default=3000, help="timed steps (window from t = 0)")
    ap.add_argument("--yade-steps", type=int, default=None,
                    help="YADE steps (default: --steps for 20k, --steps/3 above 50k grains)")
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--models", nargs="+", default=list(MODELS), choices=list(MODELS))
    ap.add_argument("--no-yade", action="store_true")
    ap.add_argument("--d-tir", type=float, default=0.05, help="feeding zone end upstream of the obstacle (m)")
    ap.add_argument("--variant", default="current", help="label of this configuration in the table")
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                    help="cannon parameter overrides, e.g. neighbor_skin=2.5e-3 output.dump_every_s=0")
    ap.add_argument("--quick", action="store_true", help="20 000 grains, 1500 steps, 1 and 2 ranks")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "bench_cannon.csv")
    ap.add_argument("--append", action="store_true", help="append to --out instead of replacing it")
    ap.add_argument("--keep", type=Path, default=None, help="keep the run folders here")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.steps = [20000], 1500
    overrides = parse_set(args.set)
    rows = []
    previous = []
    if args.append and args.out.exists():
        with open(args.out, newline="") as fh:
            previous = list(csv.DictReader(fh))

    def save(rows):
        """(Re)write --out after every run: an interrupted benchmark keeps its rows."""
        derive(rows)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=COLS, extrasaction="ignore")
            w.writeheader()
            w.writerows(previous)
            w.writerows(rows)
    tmp = tempfile.mkdtemp(prefix="bench_cannon_") if args.keep is None else str(args.keep)
    base = Path(tmp)
    try:
        base.mkdir(parents=True, exist_ok=True)
        fcc = base / "fcc_sample.data"
        fcc_sample(fcc)
        for size in args.sizes:
            sdir = base / f"n{size}"
            params = scene_params(fcc, size, args.d_tir, overrides)
            t0 = time.time()
            deck, record = render(sdir / "scene", params, args.steps)
            print(f"# {size}: rendered {record['derived']['n_grains']} grains in {time.time() - t0:.0f} s",
                  flush=True)
            deck_nofx = None
            if "walton_nofx" in args.models:
                from decks.scenes import merge
                deck_nofx, _ = render(sdir / "scene_nofx", merge(params, {"cannon": {"feed_exclusion": False}}),
                                      args.steps)
            for ranks in args.ranks:
                for model in args.models:
                    d = {"walton": deck, "walton_nofx": deck_nofx}.get(model) or builtin_deck(deck, model, record)
                    wd = sdir / f"{model}_{ranks}"
                    shutil.copytree(sdir / "scene" / "meshes", wd / "meshes", dirs_exist_ok=True)
                    shutil.copy(sdir / "scene" / "sample_placed.data", wd / "sample_placed.data")
                    r = run_liggghts(d, wd, ranks)
                    r.update(variant=args.variant, size=size, engine="LIGGGHTS 3.8",
                             model=MODELS[model][0], ranks=ranks)
                    rows.append(r)
                    save(rows)
                    print_table([r])
                    shutil.rmtree(wd / "dump", ignore_errors=True)
            if not args.no_yade and yade_available():
                ysteps = args.yade_steps or (args.steps if size <= 50000 else max(100, args.steps // 3))
                spec = yade_spec(sdir / "scene", record, ysteps)
                for ranks in args.ranks:
                    r = run_yade(spec, ranks)
                    r.update(variant=args.variant, size=size, engine="YADE",
                             model=f"YADE {r.pop('yade_version')} ViscElMat (threads)", ranks=ranks)
                    rows.append(r)
                    save(rows)
                    print_table([r])
            elif not args.no_yade:
                print("# yade not found: apt-get install -y --no-install-recommends yade", flush=True)
    finally:
        if args.keep is None:
            shutil.rmtree(tmp, ignore_errors=True)
    derive(rows)
    print()
    print_table(rows)
    save(rows)
    print(f"written {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
