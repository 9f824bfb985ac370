#!/usr/bin/env python3
"""A multi-rank LIGGGHTS run beside another busy process, paired in one command:
a small deposit (the test suite's 12 x 10 x 3.4 cm sample) on ``--np`` ranks
alone, beside one process that spins a core, beside the same process at nice 19,
and on one rank alone, alternately, ``--repeats`` times. It prints
particle-timesteps per second of the loop (grains x steps / LIGGGHTS' loop time)
and each case's speed over the alone case's. Why: on 2 cores an Open MPI rank
spins while it waits for the other, so a third runnable process slows the whole
run far more than its own share; make test runs its other tests at nice 19
beside the LIGGGHTS tests for that reason (tests/conftest.py, LIGHT_NICENESS).

    python workflow/scripts/bench_contention.py [--np 2] [--repeats 2]
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from decks import scenes

_LOOP = re.compile(r"^Loop time of (\S+) on \d+ procs for (\d+) steps with (\d+) atoms", re.M)
SAMPLE = {"sample": {"length": 0.12, "width": 0.10, "thickness": 0.034}}
SPIN = [sys.executable, "-c", "while True: pass"]
#: case -> (the busy process beside the run or None, ranks: None for --np)
CASES = {"alone": (None, None), "beside a busy process": (SPIN, None),
         "beside it at nice 19": (["nice", "-n", "19", *SPIN], None), "1 rank alone": (None, 1)}


def bench_once(work: Path, np: int, beside: list | None) -> float:
    """Particle-timesteps per second of the deposit's loops, ``beside`` running meanwhile."""
    busy = subprocess.Popen(beside) if beside else None
    try:
        scenes.run_scene("deposit", SAMPLE, work, np=np)
    finally:
        if busy:
            busy.kill()
            busy.wait()
    loops = _LOOP.findall((work / "log.liggghts").read_text())
    return sum(int(s) * int(n) for _, s, n in loops) / sum(float(t) for t, _, _ in loops)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--np", type=int, default=2, help="MPI ranks of the run (default 2)")
    ap.add_argument("--repeats", type=int, default=2, help="rounds of the four cases (default 2)")
    a = ap.parse_args(argv)
    if a.np < 2 or a.repeats < 1:
        raise SystemExit("--np: at least 2 (a contention of ranks); --repeats: at least 1")
    speed = {c: [] for c in CASES}
    with tempfile.TemporaryDirectory(prefix="bench_contention_") as tmp:
        for rep in range(a.repeats):
            for k, (case, (beside, np)) in enumerate(CASES.items()):
                v = bench_once(Path(tmp) / f"{rep}_{k}", np or a.np, beside)
                speed[case].append(v)
                print(f"{case} #{rep + 1}: {v:.4g} particle-timesteps/s", flush=True)
    base = sum(speed["alone"]) / a.repeats
    for case, v in speed.items():
        print(f"{case}: {sum(v) / a.repeats:.4g} particle-timesteps/s, "
              f"{sum(v) / a.repeats / base:.2f}x the {a.np} ranks alone")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
