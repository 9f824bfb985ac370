"""The Snakemake pipeline's DAG and the sweep expansion (no LIGGGHTS runs)."""
import math
from pathlib import Path

import pytest
import yaml

from conftest import job_counts, snakemake_dry
from pipeline import sweep

ROOT = Path(__file__).resolve().parent.parent


def test_full_config_dag_has_every_run(tmp_path):
    rc, out = snakemake_dry("--configfile", "config/full.yaml", "--config", f"results={tmp_path}")
    assert rc == 0, out
    cfg = yaml.safe_load((ROOT / "config" / "full.yaml").read_text())
    sw = cfg["sweep"]
    n_runs = len(sw["Fr"]) * len(sw["alpha_c"]) * len(sw["obstacles"]) * len(sw["seeds"])
    counts = job_counts(out)
    assert counts["scene_run"] == n_runs == 208
    assert counts["summarize_run"] == n_runs
    # samples shared: one per method (cannon, slow drag) and seed
    assert counts["sample"] == 2 * len(sw["seeds"])
    assert counts["cd_table"] == counts["cd_fits"] == counts["report"] == 1


def test_default_config_is_a_real_sweep(tmp_path):
    rc, out = snakemake_dry("--config", f"results={tmp_path}")
    assert rc == 0, out
    counts = job_counts(out)
    assert counts["scene_run"] >= 6          # >= 3 Fr x alpha_c {0, 1}
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    assert {0.0, 1.0} <= set(cfg["sweep"]["alpha_c"]) and len(cfg["sweep"]["Fr"]) >= 3


@pytest.mark.parametrize("bad,message", [
    ({"sweep": {"Fr": [-1.0], "alpha_c": [0], "obstacles": [{"name": "r44"}]}}, "-1.0 is less than the minimum"),
    ({"sweep": {"Fr": [2.0], "alpha_c": [-0.5], "obstacles": [{"name": "r44"}]}}, "-0.5 is less than the minimum"),
    ({"sweep": {"Fr": [2.0], "alpha_c": [0], "obstacles": [{"name": "r44", "screen": "r99"}]}}, "'r99' is not one of"),
    ({"ranks": 0}, "0 is less than the minimum of 1"),
    ({"reduction": {"postproc": {"reference_area": "mean"}}}, "'mean' is not one of ['min', 'max']"),
    ({"reduction": {"postproc": {"D_c_rule": "peak"}}}, "'peak' is not one of ['stall', 'drop']"),
    ({"reduction": {"postproc": {"station_window": "lagged"}}}, "'lagged' is not one of ['transit', 'force']"),
    # within the schema's ranges, but not together: checked by postproc.run.check_postproc
    ({"reduction": {"postproc": {"stall_tol": 0.1}}}, "postproc.stall_tol = 0.1: must be in [0, drop_frac = 0.05)"),
])
def test_bad_config_is_rejected_before_anything_runs(tmp_path, bad, message):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump(bad))
    rc, out = snakemake_dry("--configfile", str(cfg))
    assert rc != 0
    assert message in out


def test_sweep_speed_and_method_from_froude():
    cfg = {"gravity": 9.81, "sweep": {"Fr": [1.0, 4.8], "alpha_c": [0.0, 0.5],
                                      "obstacles": [{"name": "r44", "screen": "r44"}], "seeds": [1]},
           "samples": {"slow_drag": {"sample": {"thickness": 0.05}}}}
    samples, runs = sweep.expand(cfg)
    assert len(runs) == 4 and len(samples) == 2
    cannon = runs["cannon_r44_a0p5_Fr4p8_s1"]
    assert cannon["scene"] == "cannon"
    assert cannon["overrides"]["cannon"]["V_i"] == pytest.approx(4.8 * math.sqrt(9.81 * 0.04))
    # both alpha values get the cohesive-run stiffness, only the adhesion differs
    assert cannon["overrides"]["materials"]["E_n_divided_by"] == 10.0
    assert runs["cannon_r44_a0_Fr4p8_s1"]["overrides"]["materials"]["E_n_divided_by"] == 10.0
    drag = runs["slow_drag_r44_a0_Fr1_s1"]
    assert drag["scene"] == "slow_drag"
    # the slow drag is given its Fr; its scene sets the speed from the bed it meets
    assert drag["overrides"]["drag"] == {"Fr": 1.0, "speed": None}
    assert drag["speed_m_s"] is None
    # runs of one method and seed share the sample
    assert {r["sample"] for r in runs.values() if r["scene"] == "cannon"} == {cannon["sample"]}


def test_bad_D_c_rule_of_the_validation_config_is_rejected_at_dag_time(tmp_path):
    vc = yaml.safe_load((ROOT / "config" / "validation.yaml").read_text())
    vc["full_flume"]["postproc"]["stall_tol"] = 0.5
    bad = tmp_path / "validation.yaml"
    bad.write_text(yaml.safe_dump(vc))
    rc, out = snakemake_dry("full_flume_validation", "--config", f"validation_config={bad}",
                      f"results={tmp_path}")
    assert rc != 0
    assert "postproc.stall_tol = 0.5: must be in [0, drop_frac = 0.05)" in out
