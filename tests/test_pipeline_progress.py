"""make progress: the live LIGGGHTS log read back (thermo blocks, the ``cpu``
column, the loop-time lines), the simulated time against the run's end and
the wall time left, and the sweep's finished / total."""
from pathlib import Path

import pytest

from pipeline.progress import duration, log_progress, run_state, thermo_blocks
from conftest import load_script

ROOT = Path(__file__).resolve().parent.parent

# two finished runs (2 s for 1000 steps, 1 s for 1000 steps) and an open one
# (1000 steps in 1 s of its cpu column so far), a warning inside it
LOG = """LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)
Setting up run at Tue Dec 15 20:03:17 2026
    Step    Atoms         KinEng             fx            CPU 
       0      500            1.0            0.0              0 
    1000      500            0.9            0.1            2.0 
Loop time of 2 on 2 procs for 1000 steps with 500 atoms, finish time Tue Dec 15 20:03:19 2026

Pair  time (%) = 1.2 (60)
Memory usage per processor = 3.1 Mbytes
    Step    Atoms         KinEng             fx            CPU 
    1000      500            0.9            0.1              0 
    2000      490            0.8            0.2              1 
Loop time of 1 on 2 procs for 1000 steps with 490 atoms, finish time Tue Dec 15 20:03:20 2026
    Step    Atoms         KinEng             fx            CPU 
    2000      490            0.8            0.2              0 
    2500      480            0.7            0.2            0.4 
WARNING: Particle insertion: less insertions than requested (../fix_insert.cpp:790)
    3000      470            0.6            0.3            1.0 
"""


def test_thermo_blocks_and_the_open_one():
    blocks = thermo_blocks(LOG)
    assert [b["loop"] for b in blocks] == [(2.0, 1000), (1.0, 1000), None]
    assert blocks[0]["columns"] == ["step", "atoms", "kineng", "fx", "cpu"]
    assert [r[0] for r in blocks[2]["rows"]] == [2000, 2500, 3000]     # the warning is not a row


def test_speed_and_time_left_from_liggghts_own_timing():
    p = log_progress(LOG, end_step=6000)
    assert p["step"] == 3000 and p["grains"] == 470
    assert p["steps_timed"] == 3000 and p["wall_s"] == pytest.approx(4.0)
    assert p["steps_per_s"] == pytest.approx(750.0)
    assert p["eta_s"] == pytest.approx(4.0)              # 3000 steps left at 750 steps/s
    assert log_progress(LOG)["eta_s"] is None             # no end step, no time left
    assert log_progress(LOG, end_step=2000)["eta_s"] == 0.0


def test_a_log_without_the_cpu_column_gives_no_time_left():
    old = "Step Atoms KinEng\n       0  500 1.0\n    1000  480 0.9\n"
    p = log_progress(old, end_step=4000)
    assert p["step"] == 1000 and p["grains"] == 480
    assert p["steps_per_s"] is None and p["eta_s"] is None


def test_run_state_of_a_running_run(tmp_path):
    run = tmp_path / "runs" / "r1"
    run.mkdir(parents=True)
    (run / "params.yaml").write_text("scene: cannon\ntime_step: 1.0e-5\nderived: {n_steps: 6000}\n")
    (run / "log.liggghts").write_text(LOG)
    s = run_state(run)
    assert s["state"] == "running" and s["step"] == 3000 and s["steps"] == 6000
    assert s["t_s"] == pytest.approx(0.03) and s["t_end_s"] == pytest.approx(0.06)
    assert s["eta_s"] == pytest.approx(4.0) and s["end"] == "the deck's steps"
    (run / "log.liggghts").write_text(LOG + "ERROR: Lost atoms (../thermo.cpp:412)\n")
    assert run_state(run)["state"] == "failed"
    (run / "provenance.json").write_text("{}")
    assert run_state(run)["state"] == "done" and run_state(run)["eta_s"] is None


def test_a_deposit_ends_at_its_rest_bound(tmp_path):
    dep = tmp_path / "samples" / "s1"
    dep.mkdir(parents=True)
    (dep / "params.yaml").write_text("scene: deposit\ntime_step: 1.0e-5\nrest: {max_time: 0.1}\n")
    (dep / "log.liggghts").write_text(LOG)
    s = run_state(dep)
    assert s["steps"] == 10000 and s["end"].startswith("at most")
    assert s["eta_s"] == pytest.approx(7000 / 750.0)


def test_duration_for_people():
    assert [duration(x) for x in (None, 42.4, 425, 3 * 3600 + 12 * 60)] == ["-", "42 s", "7 min 05 s", "3 h 12 min"]


def test_make_progress_prints_each_running_run_and_the_sweep_total(tmp_path, capsys):
    progress = load_script("progress")
    res = tmp_path / "results"
    run = res / "runs" / "cannon_r44_a0_Fr3p6_s1"
    run.mkdir(parents=True)
    (run / "params.yaml").write_text("scene: cannon\ntime_step: 1.0e-5\nderived: {n_steps: 6000}\n")
    (run / "log.liggghts").write_text(LOG)
    done = res / "samples" / "cannon_s1_x"
    done.mkdir(parents=True)
    (done / "provenance.json").write_text("{}")
    assert progress.main([str(res)]) == 0
    out = capsys.readouterr().out
    assert "running  runs/cannon_r44_a0_Fr3p6_s1: t = 0.0300 / 0.0600 s ( 50.0 %)" in out
    assert "750 steps/s, left 4 s" in out
    assert "sweep: 1 / 2 finished (folders under" in out and "1 running, 0 failed, 0 pending" in out
    # with the sweep's config: its samples and runs, those not started pending
    assert progress.main([str(res), "--config", str(ROOT / "config" / "tiny.yaml")]) == 0
    out = capsys.readouterr().out
    assert "sweep: 0 / 4 finished (of" in out and "1 running, 0 failed, 3 pending" in out


def test_the_scene_decks_print_cpu_and_flush_each_thermo_line():
    """The time left needs LIGGGHTS' cpu column, and a live log needs each
    thermo line written when printed (LIGGGHTS buffers its log otherwise)."""
    for scene in ("deposit", "cannon", "slow_drag", "full_flume"):
        text = (ROOT / "decks" / "templates" / f"{scene}.j2").read_text()
        lines = text.splitlines()
        style = [i for i, ln in enumerate(lines) if ln.startswith("thermo_style")]
        assert style, scene
        for i in style:           # a thermo_style resets thermo_modify: each needs its own
            assert lines[i].split()[-1] == "cpu", (scene, lines[i])
            assert lines[i + 1].startswith("thermo_modify") and "flush yes" in lines[i + 1], (scene, lines[i + 1])
