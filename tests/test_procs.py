"""A run's process tree (decks.procs): killed whole, and a run folder that
still has a run's processes in it is not resumed over."""
import subprocess
import sys
import time

import pytest

from decks import procs
from decks.run import run_deck
from decks.scenes.runner import RunFolderBusyError, check_folder_free

SLEEP = [sys.executable, "-c", "import time; time.sleep(60)"]


def test_kill_tree_kills_children_in_their_own_groups():
    """A shell whose child starts a session of its own (as mpirun's ranks do):
    all of them die, and nothing outside the tree is touched."""
    code = ("import subprocess, sys, time; "
            "subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'], start_new_session=True); "
            "time.sleep(60)")
    proc = subprocess.Popen([sys.executable, "-c", code], start_new_session=True)
    t0 = time.time()
    while not procs.descendants(proc.pid) and time.time() - t0 < 10:
        time.sleep(0.05)
    tree = [proc.pid] + procs.descendants(proc.pid)
    assert len(tree) == 2
    bystander = subprocess.Popen(SLEEP)
    try:
        killed = procs.kill_tree(proc.pid)
        proc.wait(timeout=10)
        assert sorted(killed) == sorted(tree)
        assert procs.wait_gone(tree, 10) == []               # dead (a zombie at most)
        assert procs.alive(bystander.pid)
    finally:
        bystander.kill()
        bystander.wait()


def test_running_in_finds_the_processes_working_in_a_folder(tmp_path):
    (tmp_path / "run").mkdir()
    elsewhere = subprocess.Popen(SLEEP, cwd=tmp_path)
    inside = subprocess.Popen(SLEEP, cwd=tmp_path / "run")
    try:
        assert procs.running_in(tmp_path / "run") == [inside.pid]
    finally:
        for p in (elsewhere, inside):
            p.kill()
            p.wait()
    assert procs.running_in(tmp_path / "run") == []


def test_a_folder_is_waited_for_until_its_processes_end_and_else_refused(tmp_path):
    """Ranks that outlive a killed mpirun end by themselves within about a
    second (measured on a cannon run): the next run waits for them; one that
    stays is refused, the error naming it and what to do."""
    short = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(1.0)"], cwd=tmp_path)
    t0 = time.time()
    check_folder_free(tmp_path, wait_s=20)
    assert time.time() - t0 > 0.5 and short.poll() is not None
    stays = subprocess.Popen(SLEEP, cwd=tmp_path)
    try:
        with pytest.raises(RunFolderBusyError, match=rf"processes {stays.pid} still run there.*kill PID"):
            check_folder_free(tmp_path, wait_s=0.5)
    finally:
        stays.kill()
        stays.wait()
    check_folder_free(tmp_path, wait_s=0.5)


def test_a_run_out_of_time_leaves_no_rank_behind(tmp_path):
    """run_deck's timeout kills mpirun's ranks too (their own process groups):
    none still runs in the folder once it raises."""
    deck = "label forever\nprint 'looping' screen no\njump SELF forever\n"
    with pytest.raises(subprocess.TimeoutExpired):
        run_deck(deck, tmp_path, np=2, timeout_s=3)
    assert procs.running_in(tmp_path) == []


def test_a_failed_launcher_leaves_no_rank_behind_and_spares_other_processes(tmp_path, monkeypatch):
    """A launcher that exits 1 while a rank it started runs on in a session of its own
    (a rank crashed: mpirun ends, a survivor lingers): run_tree returns once that
    rank is gone (killed after the grace time); a shell in the same folder that is
    not a LIGGGHTS rank is left alone."""
    from decks.run import run_tree
    monkeypatch.setattr(procs, "RANK_GRACE_S", 0.5)
    shell = subprocess.Popen(SLEEP, cwd=tmp_path)
    try:
        # the rank's output elsewhere, as Open MPI's ranks write through mpirun, not its pipes
        launcher = ["bash", "-c", "setsid bash -c 'exec -a liggghts sleep 60' >/dev/null 2>&1 & sleep 0.3; exit 1"]
        t0 = time.time()
        res = run_tree(launcher, tmp_path, timeout_s=60)
        assert res.returncode == 1 and time.time() - t0 < 10
        assert procs.ranks_in(tmp_path) == [] and procs.running_in(tmp_path) == [shell.pid]
    finally:
        shell.kill()
        shell.wait()
