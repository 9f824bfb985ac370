"""The SLURM profile through the real executor plugin
(snakemake-executor-plugin-slurm) against fake sbatch / sacct / squeue /
scancel / srun / sinfo / sacctmgr / scontrol on PATH (tests/fake_slurm.py):
they record their arguments and run each job script on this machine.

One sweep of config/tiny.yaml cut to one Froude number (a deposit, a cannon
run, its reduction, the table, fits and report; about a minute on 2 cores)
runs with workflow/profiles/slurm, only its `ranks` set to 2 here. Asserted:
what each job asked sbatch for (tasks = ranks, one CPU per task, one node,
the wall time and memory pipeline/cluster.py gives for the run's size, the
profile's defaults for a reduction), that LIGGGHTS ran under srun with
`ranks` tasks inside its job, that the cheap rules ran where Snakemake ran,
and that the sweep finished through them."""
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

import fake_slurm
from pipeline import cluster
from pipeline import sweep

ROOT = Path(__file__).resolve().parent.parent
PROFILE = ROOT / "workflow" / "profiles" / "slurm" / "config.yaml"
RANKS = 2


@pytest.fixture(scope="module")
def slurm_sweep(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("slurm")
    results = tmp / "results"
    cfg = yaml.safe_load((ROOT / "config" / "tiny.yaml").read_text())
    cfg["results"] = str(results)
    cfg["sweep"]["Fr"] = [6.0]          # tiny's shortest cannon run
    (tmp / "tiny1.yaml").write_text(yaml.safe_dump(cfg))
    # the profile as committed, with this machine's ranks
    prof = yaml.safe_load(PROFILE.read_text())
    prof["config"]["ranks"] = RANKS
    (tmp / "profile").mkdir()
    (tmp / "profile" / "config.yaml").write_text(yaml.safe_dump(prof))
    fake_slurm.write_shims(tmp / "bin")
    env = {**os.environ, "PATH": f"{tmp / 'bin'}:{os.environ['PATH']}", "FAKE_SLURM_DIR": str(tmp / "slurm"),
           "FAKE_SLURM_WAIT": "1"}
    env.pop("SLURM_JOB_ID", None)
    # --drop-metadata: no provenance records of these temporary files in the
    # checkout's .snakemake/; the plugin's job logs kept under tmp; status
    # checks every few seconds instead of the plugin's 40 s (a real queue's)
    p = subprocess.run([sys.executable, "-m", "snakemake", "--drop-metadata", "--profile", str(tmp / "profile"),
                        "--configfile", str(tmp / "tiny1.yaml"), "--slurm-logdir", str(tmp / "slurm_logs"),
                        "--slurm-keep-successful-logs", "--slurm-init-seconds-before-status-checks", "2",
                        "--seconds-between-status-checks", "2"],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=400)
    return {"proc": p, "tmp": tmp, "results": results, "config": cfg, "profile": prof}


def _sbatch_by_rule(state_dir):
    out = {}
    for c in fake_slurm.calls(state_dir, "sbatch"):
        rule = c["options"]["--comment"].split("_wildcards_")[0].removeprefix("rule_")
        out.setdefault(rule, []).append(c["options"])
    return out


def test_the_sweep_completes_through_the_slurm_executor(slurm_sweep):
    p = slurm_sweep["proc"]
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-4000:]
    table = pd.read_csv(slurm_sweep["results"] / "cd_table.csv")
    assert len(table) == 1 and table["Cd"].between(0.5, 6.0).all()
    assert (table["ranks"] == RANKS).all()
    assert (slurm_sweep["results"] / "report.md").exists()
    jobs = fake_slurm.jobs(slurm_sweep["tmp"] / "slurm")
    assert len(jobs) == 3 and all(j["state"] == "COMPLETED" for j in jobs), jobs


def test_each_liggghts_job_asks_for_ranks_tasks_of_one_cpu_and_its_size(slurm_sweep):
    assert slurm_sweep["proc"].returncode == 0
    by_rule = _sbatch_by_rule(slurm_sweep["tmp"] / "slurm")
    # the cheap rules run where Snakemake runs (localrules), no job of their own
    assert sorted(by_rule) == ["sample", "scene_run", "summarize_run"], sorted(by_rule)
    cfg = dict(slurm_sweep["config"], ranks=RANKS)
    from snakemake.utils import validate
    full = sweep.deep_merge(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()), cfg)
    validate(full, str(ROOT / "workflow" / "schemas" / "config.schema.yaml"))
    samples, runs = sweep.expand(full)
    (sid, s), = samples.items()
    (rid, r), = runs.items()
    sizes = {"sample": cluster.run_size("deposit", s["overrides"]),
             "scene_run": cluster.run_size(r["scene"], r["overrides"], s["overrides"])}
    for rule, size in sizes.items():
        (o,) = by_rule[rule]
        assert o["--ntasks"] == str(RANKS), (rule, o)
        assert o["--cpus-per-task"] == "1", (rule, o)
        assert o["--nodes"] == "1", (rule, o)
        assert o["-t"] == str(cluster.runtime_min(size, RANKS)), (rule, o)
        assert o["--mem"] == str(cluster.mem_mb(size, RANKS)), (rule, o)
        assert "--mem-per-cpu" not in o
        assert o["-A"] == "your_account" and o["-p"] == "your_partition"
    # the deposit's bound (rest.max_time) asks for more time than the short cannon run
    assert int(by_rule["sample"][0]["-t"]) > int(by_rule["scene_run"][0]["-t"])
    # a reduction: one task of one CPU, the profile's defaults
    (o,) = by_rule["summarize_run"]
    d = slurm_sweep["profile"]["default-resources"]
    assert o["--ntasks"] == "1" and o["--cpus-per-task"] == "1"
    assert o["-t"] == str(d["runtime"]) and o["--mem"] == str(d["mem_mb"])


def test_liggghts_ran_under_srun_inside_its_job(slurm_sweep):
    assert slurm_sweep["proc"].returncode == 0
    state = slurm_sweep["tmp"] / "slurm"
    job_ids = {j["id"]: j["options"]["--comment"] for j in fake_slurm.jobs(state)}
    mpi = [c for c in fake_slurm.calls(state, "srun") if any(w.endswith("bin/liggghts") for w in c["command"])]
    # the deposit and the cannon run, each one srun of `ranks` tasks in its own job
    assert len(mpi) == 2, mpi
    assert all(c["options"].get("-n") == str(RANKS) for c in mpi), mpi
    assert sorted(job_ids[c["job"]].split("_wildcards_")[0] for c in mpi) == ["rule_sample", "rule_scene_run"]
    # the reduction: the jobstep plugin's one-task srun around Snakemake
    one = [c for c in fake_slurm.calls(state, "srun") if c["options"].get("-n") == "1"]
    assert len(one) == 1 and "snakemake" in " ".join(one[0]["command"]), one
    assert job_ids[one[0]["job"]].startswith("rule_summarize_run")
