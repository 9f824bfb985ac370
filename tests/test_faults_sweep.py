"""The pieces of `make faults` that need no sweep: Snakemake's log read into
jobs, two Cd tables compared, a process tree killed (issue 20)."""
from __future__ import annotations


from pipeline import faults as F

LOG = """Select jobs to execute...
Execute 1 jobs...
[Tue Dec 15 20:41:04 2026]
rule sample:
    output: R/samples/s1/sample.data, R/samples/s1/sample.yaml
    log: R/logs/sample_s1.log
    jobid: 4
    reason: Missing output files: R/samples/s1/sample.data
    wildcards: sample=s1
    threads: 2
Finished jobid: 4 (Rule: sample)
1 of 7 steps (14%) done
rule scene_run:
    input: R/samples/s1/sample.data
    output: R/runs/a/provenance.json
    jobid: 3
    wildcards: run=a
localrule summarize_run:
    output: R/runs/b/summary.json, R/plots/force_b.png
    jobid: 9
    wildcards: run=b
"""


def test_parse_jobs():
    jobs = F.parse_jobs(LOG)
    assert sorted(jobs) == [3, 4, 9]
    assert jobs[4].rule == "sample" and jobs[4].finished and jobs[4].wildcards == "sample=s1"
    assert jobs[4].outputs == ["R/samples/s1/sample.data", "R/samples/s1/sample.yaml"]
    assert [j.rule for j in F.running_jobs(jobs)] == ["scene_run", "summarize_run"]
    assert F.finished_outputs(jobs) == ["R/samples/s1/sample.data", "R/samples/s1/sample.yaml"]
    assert F.rules_started(jobs) == {"sample": 1, "scene_run": 1, "summarize_run": 1}


def test_lock_and_thermo():
    assert F.lock_refused("LockException:\nError: Directory cannot be locked. Please make sure")
    assert not F.lock_refused(LOG)
    log = "Step Atoms KinEng\n0 10 0\n100 10 1\nLoop time of 1\nStep Atoms\n200 10 1\n"
    assert F.thermo_rows(log) == 3


def write_table(path, rows):
    cols = ["run", "Fr", "Cd", "Cd_sem", "wall_time_s", "particle_steps_per_s"]
    path.write_text(",".join(cols) + "\n" + "".join(",".join(str(r[c]) for c in cols) + "\n" for r in rows))
    return path


def test_compare_tables(tmp_path):
    rows = [{"run": "a", "Fr": 3.6, "Cd": 2.0, "Cd_sem": 0.1, "wall_time_s": 10, "particle_steps_per_s": 1e6},
            {"run": "b", "Fr": 4.8, "Cd": 1.5, "Cd_sem": 0.1, "wall_time_s": 12, "particle_steps_per_s": 1e6}]
    ref = write_table(tmp_path / "ref.csv", rows)
    other_cost = write_table(tmp_path / "cost.csv", [dict(r, wall_time_s=99) for r in rows])
    c = F.compare_tables(ref, other_cost)
    assert c["bitwise"] and c["max_dCd_in_sem"] == 0
    assert F.table_verdict(c).startswith("bitwise")
    shifted = write_table(tmp_path / "shift.csv", [rows[0], dict(rows[1], Cd=1.6)])
    c = F.compare_tables(ref, shifted)
    assert not c["bitwise"] and c["differing_columns"] == ["Cd"]
    assert abs(c["max_dCd_in_sem"] - 0.1 / (2 ** 0.5 * 0.1)) < 1e-9
    assert F.table_verdict(c).startswith("within")
    far = write_table(tmp_path / "far.csv", [rows[0], dict(rows[1], Cd=3.0)])
    assert "**outside**" in F.table_verdict(F.compare_tables(ref, far))
    fewer = write_table(tmp_path / "fewer.csv", rows[:1])
    assert F.table_verdict(F.compare_tables(ref, fewer)) == "**other runs**"


def test_states_and_changed(tmp_path):
    f = tmp_path / "provenance.json"
    f.write_text("{}")
    before = F.states([f, tmp_path / "missing"])
    assert F.changed(before, F.states([f, tmp_path / "missing"])) == []
    f.write_text("{} ")
    assert F.changed(before, F.states([f])) == [str(f)]


def test_the_report_names_its_commit_and_no_path_of_this_machine():
    from pipeline.faults import markdown_report
    meta = {"command": "faults.py --workdir /scratch/f", "date": "d", "machine": "m", "commit": "0123456789ab",
            "paths": {"/scratch/f": "$FAULTS_DIR", "/home/u/repo": "."}}
    cases = [{"title": "t", "ok": True, "rows": [("error", "/home/u/repo/.venv/bin/python /scratch/f/full/x")]}]
    text = markdown_report(meta, cases)
    assert "at commit `0123456789ab`" in text.splitlines()[2]     # the code the report describes
    assert "/scratch" not in text and "/home" not in text
    assert "./.venv/bin/python $FAULTS_DIR/full/x" in text and "--workdir $FAULTS_DIR" in text


def test_the_resumed_runs_bias_test_sees_three_percent():
    """Paired Cd ratios: no bias with a 1 % scatter over 12 seeds passes (the
    smallest bias it sees is under 3 %); a 4 % bias is caught; a 4.5 % scatter over
    12 seeds cannot see 3 %, so it does not pass either; bitwise passes."""
    import math
    from pipeline.faultcases import resume_bias_stats
    ref = {f"r{i}": 2.0 for i in range(12)}
    wiggle = [0.01, -0.01, 0.012, -0.008, 0.0, 0.005, -0.005, 0.009, -0.011, 0.003, -0.002, -0.002]
    ok = resume_bias_stats(ref, {r: 2.0 * (1 + w) for r, w in zip(ref, wiggle)})
    assert ok["ok"] and ok["n"] == 12 and ok["lo"] < 0 < ok["hi"] and ok["detectable"] < 0.03
    biased = resume_bias_stats(ref, {r: 2.0 * (1.04 + w) for r, w in zip(ref, wiggle)})
    assert not biased["ok"] and biased["lo"] > 0
    noisy = resume_bias_stats(ref, {r: 2.0 * (1 + 6 * w) for r, w in zip(ref, wiggle)})
    assert not noisy["ok"] and noisy["detectable"] > 0.03
    same = resume_bias_stats(ref, dict(ref))
    assert same["ok"] and same["bitwise"]
    few = resume_bias_stats({"a": 1.0, "b": 1.0}, {"a": 1.0, "b": 1.0})
    assert not few["ok"] and math.isnan(few["mean"])
