"""decks/run_size.py and pipeline/cluster.py: a run's size from its parameters alone, and the wall
time and memory it asks a scheduler for (docs/decisions/0027)."""
import math
import re

import pytest

from conftest import snakemake_dry
from pipeline import cluster
from decks.scenes import default_params, merge, scene_time_step


def _v_grain(p):
    r, s = p["grain"]["mean_radius"], p["grain"]["radius_spread"]
    return 4 / 3 * math.pi * r ** 3 * (1 + s * s)


def test_cannon_size_is_the_fed_grains_for_its_duration():
    ov = {"cannon": {"V_i": 2.0, "feed_length": 0.4, "h_i": 0.03}, "flume": {"width": 0.1}}
    size = cluster.run_size("cannon", ov)
    p = merge(default_params("cannon"), ov)
    grains = 0.5 * 0.4 * 0.1 * 0.03 / _v_grain(p)                 # Phi_i L W h_i / V_grain
    steps = (0.4 / 2.0 + 0.05) / scene_time_step(p)["time_step"]  # (L / V_i + tail) / dt
    assert size["grains"] == math.ceil(grains) and size["steps"] == math.ceil(steps)
    assert size["particle_steps"] == size["grains"] * size["steps"]
    # a given duration is used as it is
    assert cluster.run_size("cannon", merge(ov, {"cannon": {"duration": 0.5}}))["steps"] == \
        math.ceil(0.5 / scene_time_step(p)["time_step"])


def test_slow_drag_size_is_its_deposit_bed_for_travel_over_speed():
    dep = {"sample": {"length": 0.3, "width": 0.2, "thickness": 0.05}, "trim_walls": []}
    ov = {"drag": {"speed": 0.25}, "mould": {"length": 0.3}}
    size = cluster.run_size("slow_drag", ov, dep)
    d = merge(default_params("deposit"), dep)
    assert size["grains"] == math.ceil(0.6 * 0.3 * 0.2 * 0.05 / _v_grain(d))
    p = merge(default_params("slow_drag"), ov)
    travel = 0.3 - 0.05 - 0.05 - 0.01                                # gaps and the obstacle's depth
    assert size["steps"] == math.ceil(travel / 0.25 / scene_time_step(p)["time_step"])


def test_full_flume_size_is_its_fill_lattice_for_the_fill_and_the_flow():
    ov = {"reservoir": {"length": 0.5}, "flow": {"duration": 1.0}}
    size = cluster.run_size("full_flume", ov)
    p = merge(default_params("full_flume"), ov)
    r = p["reservoir"]
    v_res = 0.5 * p["flume"]["width"] * 0.5 * (r["height_upper"] + r["height_at_gate"])
    assert size["grains"] == math.ceil(0.42 * p["fill"]["fill_factor"] * v_res / _v_grain(p))
    dt = scene_time_step(p)["time_step"]
    assert size["steps"] == math.ceil((1.0 + p["rest"]["max_time"]) / dt)
    # a reused fill: the flow only
    reused = cluster.run_size("full_flume", merge(ov, {"fill": {"from_data": "fill.data"}}))
    assert reused["steps"] == math.ceil(1.0 / dt)


def test_validation_jobs_ask_for_their_ranks_one_cpu_each_and_their_size():
    """The validation's LIGGGHTS rules carry the same resources as the sweep's
    (a SLURM profile turns them into -n, --cpus-per-task, -t and --mem)."""
    rc, out = snakemake_dry("full_flume_validation", "--config", "results=/tmp/_vres_unused")
    assert rc == 0, out
    jobs = re.findall(r"^rule (\w+):\n(?:    .*\n)*?    resources: (.*)$", out, re.M)
    liggghts = {name: res for name, res in jobs if name in ("vsample", "vrun", "vrun_flume_full")}
    assert set(liggghts) == {"vsample", "vrun", "vrun_flume_full"}
    for name, res in jobs:
        if name in liggghts:
            assert "tasks=2" in res and "cpus_per_task=1" in res and "mpi=mpirun" in res, (name, res)
            assert int(re.search(r"runtime=(\d+)", res).group(1)) >= cluster.RUNTIME_MIN_FLOOR
            assert int(re.search(r"mem_mb=(\d+)", res).group(1)) >= cluster.MEM_MB_FLOOR
    full = dict(jobs)["vrun_flume_full"]
    assert int(re.search(r"runtime=(\d+)", full).group(1)) > 60     # hours of fill and flow, not the floor


def test_deposit_size_is_bounded_by_its_rest_limit():
    size = cluster.run_size("deposit", {"rest": {"max_time": 1.0}})
    p = default_params("deposit")
    assert size["steps"] == math.ceil(1.0 / scene_time_step(p)["time_step"])


def test_runtime_scales_with_size_ranks_and_retries():
    big = {"particle_steps": 6e11, "grains": 100000}
    t8 = cluster.runtime_min(big, 8)
    loop_min = 6e11 / (cluster.PARTICLE_STEPS_PER_S_PER_RANK * 8) / 60
    assert t8 == math.ceil(loop_min * cluster.SAFETY_FACTOR + cluster.OVERHEAD_MIN)
    assert cluster.runtime_min(big, 16) < t8 < cluster.runtime_min(big, 4)
    assert cluster.runtime_min(big, 8, attempt=2) == math.ceil(2 * (loop_min * cluster.SAFETY_FACTOR
                                                                     + cluster.OVERHEAD_MIN))
    assert cluster.runtime_min({"particle_steps": 1, "grains": 1}, 2) == cluster.RUNTIME_MIN_FLOOR


def test_memory_of_the_ranks_and_the_grains():
    mb = cluster.mem_mb({"grains": 1_000_000, "particle_steps": 0}, 8)
    want = (cluster.PYTHON_MB + 8 * cluster.LIGGGHTS_RANK_MB + 1e6 * cluster.LIGGGHTS_KB_PER_GRAIN / 1000) \
        * cluster.SAFETY_FACTOR
    assert mb == math.ceil(want / 100) * 100 and mb % 100 == 0
    assert cluster.mem_mb({"grains": 10, "particle_steps": 0}, 2) == cluster.MEM_MB_FLOOR


def test_bad_input_names_the_parameter():
    size = {"grains": 1, "particle_steps": 1}
    with pytest.raises(ValueError, match="ranks = 0"):
        cluster.runtime_min(size, 0)
    with pytest.raises(ValueError, match="ranks = 2.5"):
        cluster.mem_mb(size, 2.5)
    with pytest.raises(ValueError, match="attempt = 0"):
        cluster.runtime_min(size, 2, attempt=0)
    with pytest.raises(ValueError, match="scene = 'flume'.*no size model"):
        cluster.run_size("flume", {})
