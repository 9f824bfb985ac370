#!/usr/bin/env python3
"""Throughput of the walton / walton_coulomb plugin against LIGGGHTS' built-in
hooke/history (and hooke/hysteresis) on the same dense scene, in one run.

Scene: a block of n^3 reference grains (simple cubic, touching, R 2.466 mm,
2500 kg/m3) launched at 1 m/s onto a wall, dt 1e-5 s; throughput is
particle-timesteps per second from LIGGGHTS' own loop time, with the share of
pair / neighbour / communication time.  Ratios are to the built-in hooke of
the same rank count, measured in this same command (machines are noisy).

    python workflow/scripts/bench_contact.py [--n 27] [--steps 1000] [--repeat 2]
"""
from __future__ import annotations

import argparse
import re
import tempfile
from pathlib import Path

from postproc.tables import write_rows
from decks.materials import builtin_hooke_lines
from decks.render import render_deck
from decks.run import run_deck
from decks.verification import block_params

MODELS = {
    "walton/walton_coulomb": ("walton", "walton_coulomb"),
    "hooke/history (built-in)": ("hooke", "history"),
    "hooke/hysteresis (built-in)": ("hooke/hysteresis", "history"),
}


def breakdown(log: str) -> dict:
    out = {}
    for key in ("Pair", "Neigh", "Comm", "Outpt", "Other"):
        m = re.search(rf"^{key}\s+time \(%\) = \S+ \((\S+)\)", log, re.M)
        out[key.lower()] = float(m.group(1)) if m else float("nan")
    return out


def one_run(workdir: Path, label: str, n: int, steps: int, np_ranks: int) -> dict:
    normal, tangential = MODELS[label]
    p = block_params(n_per_side=n, nsteps=steps, processors="1 2 1" if np_ranks == 2 else "* * *",
                     normal_model=normal, tangential_model=tangential)
    if normal != "walton":
        p["materials"] = builtin_hooke_lines(2, hysteresis=normal == "hooke/hysteresis")
    res = run_deck(render_deck("verification_block.in.j2", p), workdir, np=np_ranks)
    natoms = int(re.search(r"Created (\d+) atoms", res.log).group(1))
    pts = natoms * steps / res.loop_time_s
    return {"model": label, "ranks": np_ranks, "grains": natoms, "steps": steps,
            "loop_time_s": res.loop_time_s, "particle_steps_per_s": pts, **breakdown(res.log)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=27, help="grains per block side (27 -> 19 683)")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=2, help="runs per case; the fastest is kept")
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--out", type=Path, default=Path("results/bench_contact.csv"))
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for ranks in args.ranks:
            for label in MODELS:
                best = None
                for k in range(args.repeat):
                    r = one_run(Path(tmp) / f"{len(rows)}_{k}", label, args.n, args.steps, ranks)
                    if best is None or r["particle_steps_per_s"] > best["particle_steps_per_s"]:
                        best = r
                rows.append(best)
    base = {r["ranks"]: r["particle_steps_per_s"] for r in rows if r["model"].startswith("hooke/history")}
    one_rank = {r["model"]: r["particle_steps_per_s"] for r in rows if r["ranks"] == 1}
    print(f"{'model':30s} {'ranks':>5s} {'grains':>7s} {'Mpts/s':>8s} {'/hooke':>7s} {'par.eff':>7s} "
          f"{'pair%':>6s} {'neigh%':>6s} {'comm%':>6s}")
    for r in rows:
        r["ratio_to_hooke"] = r["particle_steps_per_s"] / base[r["ranks"]]
        r["parallel_efficiency"] = (r["particle_steps_per_s"] / (r["ranks"] * one_rank[r["model"]])
                                    if r["model"] in one_rank else float("nan"))
        print(f"{r['model']:30s} {r['ranks']:5d} {r['grains']:7d} {r['particle_steps_per_s'] / 1e6:8.2f} "
              f"{r['ratio_to_hooke']:7.3f} {r['parallel_efficiency']:7.3f} {r['pair']:6.1f} "
              f"{r['neigh']:6.1f} {r['comm']:6.1f}")
    write_rows(args.out, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
