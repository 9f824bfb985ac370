"""What a LIGGGHTS run asks a batch scheduler for: its size (grains x steps)
(:func:`decks.run_size.run_size`, from its parameters alone), and the wall
time and memory that size needs (docs/decisions/0027-cluster-resources.md).

The estimates are made when Snakemake builds its jobs, before any deposit
exists: the size is the scene parameters' alone (how each scene is sized:
:mod:`decks.run_size`).

Wall time = particle-steps / (rate per rank x ranks) x safety + overhead;
memory = (Python + ranks x LIGGGHTS base + grains x bytes per grain) x safety.
The figures are measured on this project's runs (the decision record).
"""
from __future__ import annotations

import math

from decks.run_size import output_bytes, run_size  # noqa: F401  (the size a request is made from)

__all__ = ["run_size", "output_bytes", "runtime_min", "mem_mb"]

#: particle-steps per second per MPI rank, below the median of the atlas' runs
#: on 2 ranks of a shared 2-core machine (3.0 M cannon, 3.25 M slow drag):
#: their loop time / this estimate is 0.57 (cannon) and 0.76 (slow drag) at
#: the median, 0.91 and 1.01 at the 90th percentile (decision record 0027)
PARTICLE_STEPS_PER_S_PER_RANK = 2.5e6
#: covers a parallel efficiency down to 0.5 on more ranks and a slower node;
#: 7 of those 193 runs (sharing their cores with other jobs) took longer than
#: twice the estimate: the retry asks for twice as much again
SAFETY_FACTOR = 2.0
#: start-up of Python and LIGGGHTS, the deck render, the run's checks after it
OVERHEAD_MIN = 5.0
#: no request below this: a scheduler's time granularity
RUNTIME_MIN_FLOOR = 10
#: the run's Python driver (numpy, pandas, the sample)
PYTHON_MB = 300.0
#: LIGGGHTS' resident memory per rank with no grain, and per grain (fitted to
#: the benchmark's 20 000 - 140 000 grains on 1 and 2 ranks: docs/benchmarks.md)
LIGGGHTS_RANK_MB = 40.0
LIGGGHTS_KB_PER_GRAIN = 0.8
MEM_MB_FLOOR = 1000


def _positive_int(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} = {value!r}: must be an integer >= 1")
    return value


def runtime_min(size: dict, ranks: int, attempt: int = 1) -> int:
    """Wall time to ask for, in minutes (SLURM's -t): the estimate x the
    safety factor, doubled on each retry (a run killed at its limit)."""
    ranks = _positive_int(ranks, "ranks")
    attempt = _positive_int(attempt, "attempt")
    loop_s = size["particle_steps"] / (PARTICLE_STEPS_PER_S_PER_RANK * ranks)
    minutes = (loop_s * SAFETY_FACTOR / 60.0 + OVERHEAD_MIN) * 2 ** (attempt - 1)
    return max(RUNTIME_MIN_FLOOR, int(math.ceil(minutes)))


def mem_mb(size: dict, ranks: int) -> int:
    """Memory to ask for, MB, the whole job (SLURM's --mem; one node), in 100 MB steps."""
    ranks = _positive_int(ranks, "ranks")
    mb = PYTHON_MB + ranks * LIGGGHTS_RANK_MB + size["grains"] * LIGGGHTS_KB_PER_GRAIN / 1000.0
    mb *= SAFETY_FACTOR
    return max(MEM_MB_FLOOR, int(math.ceil(mb / 100.0)) * 100)
