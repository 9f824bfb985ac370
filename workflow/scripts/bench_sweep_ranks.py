#!/usr/bin/env python3
"""How to spend a machine's cores on a sweep: every run on all the cores (one run
at a time, ``ranks = cores``), or several runs at once on fewer ranks each. The
same small sweep (``--configfile``, default config/tiny.yaml with ``--seeds`` 1 2:
2 deposits, 6 cannon runs) is run end to end by Snakemake with ``--cores C`` and
each ``--ranks`` in turn (the first is the baseline), in a fresh results folder
each, alternately, ``--repeats`` times. It prints the sweep's wall time, the
LIGGGHTS particle-timesteps it computed (deposits and runs, from their
provenance.json) per second of that wall time, and each setting's speed over the
baseline's. Why: MPI on few cores scales worse over a whole run (start-up,
reading the sample, the reductions between runs) than inside LIGGGHTS' loop, and
the sweep's runs are independent.

    python workflow/scripts/bench_sweep_ranks.py [--cores 2] [--ranks 2 1] [--repeats 1]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def sweep_once(results: Path, configs: list, cores: int, ranks: int, overlay: Path) -> dict:
    """Wall time (s) and particle-timesteps of one whole sweep in ``results``."""
    argv = [sys.executable, "-m", "snakemake", "--cores", str(cores), "--nolock", "--configfile", *configs,
            str(overlay), "--config", f"ranks={ranks}", f"results={results}"]
    t0 = time.monotonic()
    p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        raise SystemExit(f"ranks {ranks}: the sweep failed (exit {p.returncode}):\n{p.stderr[-3000:]}")
    return {"wall_s": wall, **liggghts_work(results)}


def liggghts_work(results: Path) -> dict:
    """The particle-timesteps, loop seconds and count of the LIGGGHTS runs (deposits
    and scene runs) whose provenance.json lies under ``results/<kind>/<name>/``."""
    steps, loop, n = 0, 0.0, 0
    for prov in sorted(results.glob("*/*/provenance.json")):
        rec = json.loads(prov.read_text())
        if rec.get("particle_steps"):
            steps += int(rec["particle_steps"])
            loop += float(rec["loop_time_s"])
            n += 1
    return {"particle_steps": steps, "loop_s": loop, "runs": n}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--configfile", nargs="+", default=["config/tiny.yaml"],
                    help="the sweep's config files (default config/tiny.yaml)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2], help="the sweep's seeds (default 1 2)")
    ap.add_argument("--cores", type=int, default=2, help="Snakemake's --cores (default 2)")
    ap.add_argument("--ranks", type=int, nargs="+", default=None,
                    help="MPI ranks per run, the baseline first (default: the cores, then 1)")
    ap.add_argument("--repeats", type=int, default=1, help="rounds of all the settings (default 1)")
    a = ap.parse_args(argv)
    ranks_list = a.ranks or [a.cores, 1]
    if (a.cores < 1 or a.repeats < 1 or any(not 1 <= r <= a.cores for r in ranks_list)
            or len(set(ranks_list)) != len(ranks_list)):
        raise SystemExit(f"--cores: at least 1; --repeats: at least 1; --ranks: each 1 .. --cores ({a.cores}), "
                         f"each once; got --cores {a.cores} --repeats {a.repeats} --ranks {ranks_list}")
    configs = [str((ROOT / c) if not Path(c).is_absolute() else c) for c in a.configfile]
    out: dict = {r: [] for r in ranks_list}
    with tempfile.TemporaryDirectory(prefix="bench_sweep_ranks_") as tmp:
        overlay = Path(tmp) / "seeds.yaml"
        overlay.write_text(f"sweep: {{seeds: {json.dumps(a.seeds)}}}\n")
        for rep in range(a.repeats):
            for r in ranks_list:
                m = sweep_once(Path(tmp) / f"r{r}_{rep}" / "results", configs, a.cores, r, overlay)
                out[r].append(m)
                print(f"ranks {r} x {a.cores // r} at once, #{rep + 1}: wall {m['wall_s']:.1f} s, "
                      f"{m['runs']} LIGGGHTS runs, {m['particle_steps'] / m['wall_s']:.4g} particle-timesteps/s "
                      f"of wall time (loop {m['loop_s']:.1f} s in all)", flush=True)
    base = ranks_list[0]
    speed = {r: sum(m["particle_steps"] for m in v) / sum(m["wall_s"] for m in v) for r, v in out.items()}
    for r in ranks_list:
        wall = sum(m["wall_s"] for m in out[r]) / len(out[r])
        print(f"ranks {r} ({a.cores // r} runs at once on {a.cores} cores): wall {wall:.1f} s, "
              f"{speed[r]:.4g} particle-timesteps/s, {speed[r] / speed[base]:.2f}x ranks {base}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
