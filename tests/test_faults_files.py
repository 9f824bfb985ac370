"""Damaged files and failing writes (issue 20, faults): fast, no LIGGGHTS.

A sample, dump, force series or restart file cut short is refused with the
file named (never a table from half a file); a write that meets a full disk
or a folder it may not write leaves the file that was there intact.
The sweeps themselves (kills, a real full tmpfs, the lock) are `make faults`.
"""
from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from decks.datafile import read_sample, write_atoms_data
from decks.params import ParameterError
from decks.scenes.runner import last_output_mtime_ns, split_restarts
from postproc import file_writes
from postproc.integrity import (IncompleteRunError, check_run_files, dump_series_problems,
                                force_coverage_problem, strict_files)

ROOT = Path(__file__).resolve().parents[1]


# ---- samples ------------------------------------------------------------------

@pytest.fixture
def sample(tmp_path):
    rng = np.random.default_rng(1)
    n = 50
    return write_atoms_data(tmp_path / "sample.data", np.full(n, 0.0025), 2500.0, rng.random((n, 3)),
                            [(0, 1), (0, 1), (0, 1)])


def test_whole_sample_reads(sample):
    assert len(read_sample(sample)["id"]) == 50


def test_sample_cut_between_lines_is_refused(sample):
    lines = sample.read_text().splitlines(keepends=True)
    sample.write_text("".join(lines[:-10]))          # 40 of 50 atoms, whole lines
    with pytest.raises(ParameterError, match=r"sample\.data.*40 atoms.*says 50.*cut short"):
        read_sample(sample)


def test_sample_cut_mid_line_is_refused(sample):
    text = sample.read_text()
    cut = text.rindex("\n", 0, len(text) // 2) + 12  # a few characters into an atom's line
    sample.write_text(text[:cut])
    with pytest.raises(ParameterError, match=r"sample\.data.*line \d+: [1-6] fields"):
        read_sample(sample)


def test_sample_cut_in_its_velocities_is_refused(tmp_path):
    """LIGGGHTS' write_data puts the velocities after the atoms: a deposit's
    sample cut in half has whole atoms (seen in make faults)."""
    n = 40
    f = write_atoms_data(tmp_path / "sample.data", np.full(n, 0.0025), 2500.0, np.random.default_rng(2).random((n, 3)),
                         [(0, 1), (0, 1), (0, 1)], vel=np.zeros((n, 3)))
    assert len(read_sample(f)["id"]) == n
    text = f.read_text()
    f.write_text(text[: len(text) - len(text) // 5])
    with pytest.raises(ParameterError, match=r"sample\.data.*(rows in its Velocities section|a velocity row)"):
        read_sample(f)


def test_sample_with_a_non_number_is_refused(sample):
    lines = sample.read_text().splitlines(keepends=True)
    i = next(k for k, line in enumerate(lines) if line.strip() == "Atoms") + 3
    lines[i] = lines[i].replace("e", "x", 1)
    sample.write_text("".join(lines))
    with pytest.raises(ParameterError, match=r"sample\.data.*non-numeric"):
        read_sample(sample)


# ---- a finished run's force series and dumps ---------------------------------

def test_force_coverage():
    assert force_coverage_problem(0.1, 1000, 1e-4, 10) is None
    assert force_coverage_problem(0.099, 1000, 1e-4, 10) is None           # one interval short: the last row
    assert "ends at t = 0.05" in force_coverage_problem(0.05, 1000, 1e-4, 10)
    assert "no force rows" in force_coverage_problem(None, 1000, 1e-4, 10)


def test_dump_series_problems():
    names = [f"d/particles.{s}.txt" for s in (0, 100, 200, 400, 500)]
    p = dump_series_problems(names, 100, 500, [10, 10, 10, 10, 10])
    assert len(p) == 1 and "particles.400.txt" in p[0] and "300..300" in p[0]
    assert dump_series_problems(names[:3], 100, 200, [10, 0, 10]) == ["d/particles.100.txt: empty"]
    short = dump_series_problems(names[:3], 100, 500)
    assert len(short) == 1 and "step 200" in short[0] and "step 500" in short[0]


DUMP = ("ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
        "ITEM: ATOMS id type radius x y z vx vy vz\n"
        "1 1 0.0025 0.1 0.1 0.1 0 0 0\n2 1 0.0025 0.2 0.2 0.2 1 0 0\n")


def make_run(d: Path, n_steps=1000, dt=1e-4, force_every=10, dump_every=250) -> Path:
    (d / "dump").mkdir(parents=True)
    t = np.arange(0, n_steps + 1, force_every) * dt
    (d / "force.csv").write_text("time_s,fx_N,fy_N,fz_N\n" + "".join(f"{x:.6g},1,0,0\n" for x in t))
    for s in range(0, n_steps + 1, dump_every):
        (d / "dump" / f"particles.{s}.txt").write_text(DUMP.format(step=s))
    params = {"scene": "cannon", "time_step": dt, "derived": {"n_steps": n_steps},
              "output": {"force_every": force_every, "dump_every_steps": dump_every}}
    (d / "params.yaml").write_text(yaml.safe_dump(params))
    return d


def params_of(d: Path) -> dict:
    return yaml.safe_load((d / "params.yaml").read_text())


def test_whole_run_passes(tmp_path):
    d = make_run(tmp_path / "run")
    check_run_files(d, params_of(d))


def test_force_series_cut_at_a_line_is_refused(tmp_path):
    d = make_run(tmp_path / "run")
    lines = (d / "force.csv").read_text().splitlines(keepends=True)
    (d / "force.csv").write_text("".join(lines[: len(lines) // 2]))
    with pytest.raises(IncompleteRunError,
                       match=r"force\.csv: the force series ends at t = 0\.0\d+ s, the run at 0\.1 s"):
        check_run_files(d, params_of(d))


def test_force_series_cut_mid_line_is_refused(tmp_path):
    d = make_run(tmp_path / "run")
    text = (d / "force.csv").read_text()
    (d / "force.csv").write_text(text[:-3])
    with pytest.raises(IncompleteRunError, match=r"force\.csv.*truncated last line"):
        check_run_files(d, params_of(d))


def test_dump_missing_or_empty_is_refused(tmp_path):
    d = make_run(tmp_path / "run")
    (d / "dump" / "particles.500.txt").unlink()
    (d / "dump" / "particles.750.txt").write_text("")
    with pytest.raises(IncompleteRunError) as e:
        check_run_files(d, params_of(d))
    assert "particles.750.txt: the snapshots of steps 500..500 are missing" in str(e.value)
    assert "particles.750.txt: empty" in str(e.value)


def test_dump_cut_in_half_is_refused_when_read(tmp_path):
    from postproc.dumpio import iter_dump
    d = make_run(tmp_path / "run")
    f = d / "dump" / "particles.500.txt"
    raw = f.read_bytes()
    f.write_bytes(raw[: len(raw) - 20])
    with pytest.raises(IncompleteRunError, match=r"particles\.500\.txt.*cut short"):
        with strict_files(str(d)):
            list(iter_dump(f))


def test_summarize_run_refuses_a_cut_short_run(tmp_path):
    """The pipeline's reduction of a finished run: exit 1, the file named, no summary."""
    d = make_run(tmp_path / "run")
    lines = (d / "force.csv").read_text().splitlines(keepends=True)
    (d / "force.csv").write_text("".join(lines[:20]))
    out = tmp_path / "summary.json"
    r = subprocess.run([sys.executable, str(ROOT / "workflow/scripts/summarize_run.py"), str(d), str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stderr
    assert "force.csv" in r.stderr and "refused" in r.stderr and "rerun the run" in r.stderr
    assert not out.exists()


# ---- restart files ------------------------------------------------------------

def test_split_restarts_drops_the_one_written_after_the_last_output():
    whole, torn = split_restarts([("b", 300), ("a", 100)], 200)
    assert whole == ["a"] and torn == ["b"]
    assert split_restarts([("b", 150), ("a", 100)], 200) == (["b", "a"], [])
    assert split_restarts([("b", 150)], None) == ([], ["b"])


def test_last_output_is_the_newer_of_force_and_log(tmp_path):
    assert last_output_mtime_ns(tmp_path) is None
    (tmp_path / "force.csv").write_text("x")
    (tmp_path / "log.liggghts").write_text("x")
    os.utime(tmp_path / "force.csv", ns=(10**18, 10**18))
    os.utime(tmp_path / "log.liggghts", ns=(2 * 10**18, 2 * 10**18))
    assert last_output_mtime_ns(tmp_path) == 2 * 10**18


def test_run_scene_never_reads_a_torn_restart(tmp_path, monkeypatch):
    """A kill while flow.b.restart was written: the resumed run reads flow.a.
    (LIGGGHTS 3.8 on a restart file cut short spins, writing its log, until
    the disk is full: it must never be given one.)"""
    from decks.scenes import runner
    run = tmp_path / "run"
    (run / "restart").mkdir(parents=True)
    for name, t in (("restart/flow.a.restart", 1), ("force.csv", 2), ("log.liggghts", 2),
                    ("restart/flow.b.restart", 3)):
        f = run / name
        f.write_text("time_s,fx_N,fy_N,fz_N\n0,1,0,0\n" if name == "force.csv" else "x")
        os.utime(f, ns=(t * 10**18, t * 10**18))
    (run / "params.yaml").write_text(yaml.safe_dump({"deck_sha256": "h"}))
    rendered = []

    def render(scene, params, outdir):
        rendered.append(params.get("resume_from"))
        deck = Path(outdir) / "in.deck"
        deck.write_text("deck")
        return deck
    monkeypatch.setattr(runner, "render_scene", render)
    monkeypatch.setattr(runner, "deck_hash", lambda text: "h")
    monkeypatch.setattr(runner, "RESTARTABLE", {"cannon"})
    monkeypatch.setattr(runner, "run_deck", lambda *a, **k: "result")
    monkeypatch.setattr(runner, "scene_of", lambda s: type("S", (), {"after_run": None})())
    assert runner.run_scene("cannon", {}, run) == "result"
    assert rendered == [None, "restart/flow.a.restart"]
    assert not (run / "restart" / "flow.b.restart").exists()
    assert (run / "resumed_from.txt").read_text() == "flow.a.restart\n"


# ---- writes that fail -----------------------------------------------------------

def test_atomic_write_replaces_whole(tmp_path):
    p = tmp_path / "cd_table.csv"
    p.write_text("old\n")
    file_writes.write_text_atomic(p, "new\n")
    assert p.read_text() == "new\n" and os.listdir(tmp_path) == ["cd_table.csv"]


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EACCES])
def test_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch, code):
    """A full disk (ENOSPC) half-way through the write, or a folder made read-only
    (EACCES; root writes through chmod, so the error is patched in)."""
    p = tmp_path / "summary.json"
    p.write_text('{"old": 1}')
    real = Path.write_text

    def failing(self, text, *a, **k):
        real(self, text[: len(text) // 2])              # half written, then the disk is full
        raise OSError(code, os.strerror(code))
    monkeypatch.setattr(Path, "write_text", failing)
    with pytest.raises(file_writes.WriteError) as e:
        file_writes.write_text_atomic(p, json.dumps({"new": list(range(100))}))
    monkeypatch.undo()
    assert e.value.errno == code and "summary.json" in str(e.value) and "unchanged" in str(e.value)
    assert json.loads(p.read_text()) == {"old": 1}
    assert os.listdir(tmp_path) == ["summary.json"]     # no temporary left behind


def test_cd_table_kept_when_the_disk_fills(tmp_path, monkeypatch):
    """make_tables: a table whose write fails leaves the previous table, whole."""
    import importlib.util

    import pandas as pd
    spec = importlib.util.spec_from_file_location("make_tables", ROOT / "workflow/scripts/make_tables.py")
    mt = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mt)
    s = {"scene": "cannon", "obstacle": "r44", "alpha_c": 0.0, "seed": 1, "Fr": 3.6, "Cd": 2.0,
         "Cd_rel_sem": 0.05, "provenance": {}}
    summaries = []
    for k in range(3):
        f = tmp_path / f"run{k}" / "summary.json"
        f.parent.mkdir()
        f.write_text(json.dumps(dict(s, Fr=3.6 + k)))
        summaries.append(f)
    out = tmp_path / "cd_table.csv"
    mt.make_table(out, summaries)
    before = out.read_bytes()
    real = pd.DataFrame.to_csv

    def full(self, path, *a, **k):
        Path(path).write_text(real(self, None, *a, **k)[:40])
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(pd.DataFrame, "to_csv", full)
    with pytest.raises(OSError, match="cd_table.csv: cannot write it .No space left on device"):
        mt.make_table(out, summaries[:2])
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir() if p.is_file()) == ["cd_table.csv"]


def test_force_rows_cut_by_a_kill_or_a_full_disk_are_trimmed_before_resuming(tmp_path):
    """A resumed run appends to force.csv: a row cut without its end of line
    would be glued to the first appended one (seen on a full tmpfs)."""
    from decks.scenes.runner import trim_force_rows, whole_rows
    head = "time_s,fx_N,fy_N,fz_N\n"
    rows = "0.1,1,0,0\n0.2,2,0,0\n"
    assert whole_rows(head + rows + "0.3,3,0") == head + rows              # cut mid-row
    assert whole_rows(head + rows + "0.3,3,0,0,9\n0.4,1,0,0\n") == head + rows   # a row glued to another
    assert whole_rows(head + rows + "0.3,x,0,0\n") == head + rows
    assert whole_rows("time_s,fx") == ""
    f = tmp_path / "force.csv"
    f.write_text(head + rows + "0.3,3")
    assert trim_force_rows(f) and f.read_text() == head + rows
    f.write_text("time_s,f")
    assert not trim_force_rows(f)
    assert not trim_force_rows(tmp_path / "absent.csv")


def test_a_resumed_force_series_is_joined_at_the_restart_point_or_refused_with_a_hole(tmp_path):
    """The resumed run's ``fix print append`` writes its own header first. The
    old rows are kept up to the restart point and one header stays; old rows
    that end well before the restart point (a full disk that cost force rows
    but not the restart file, seen in make faults) leave a hole: refused, so
    the run starts afresh."""
    from decks.scenes.runner import join_resumed_force_rows
    head = "time_s,fx_N,fy_N,fz_N\n"
    old = "".join(f"{0.1 * k:.1f},{k},0,0\n" for k in range(1, 6))       # 0.1 .. 0.5
    f = tmp_path / "force.csv"
    f.write_text(head + old + head + "0.4,40,0,0\n0.5,50,0,0\n0.6,60,0,0\n")
    assert join_resumed_force_rows(f)
    assert f.read_text() == head + "0.1,1,0,0\n0.2,2,0,0\n0.3,3,0,0\n0.4,40,0,0\n0.5,50,0,0\n0.6,60,0,0\n"
    f.write_text(head + old + head + "0.6,60,0,0\n")                     # continuous: one step on
    assert join_resumed_force_rows(f) and f.read_text() == head + old + "0.6,60,0,0\n"
    holed = head + old + head + "1.2,120,0,0\n1.3,130,0,0\n"             # 0.5 -> 1.2: rows lost
    f.write_text(holed)
    assert not join_resumed_force_rows(f) and f.read_text() == holed
    f.write_text(head + old)                                            # nothing appended
    assert join_resumed_force_rows(f) and f.read_text() == head + old


def test_a_run_that_cannot_fit_on_its_disk_is_refused_before_it_starts(tmp_path, monkeypatch):
    """The pre-flight check: the run's output bound against the free space,
    with a message naming the sizes (a disk that fills mid-run loses the log)."""
    import shutil
    from decks import scenes
    from pipeline import cluster
    from decks.scenes import runner
    from conftest import write_bcc_sample
    p = scenes.default_params("cannon")
    p["sample"] = str(write_bcc_sample(tmp_path / "sample.data", 0.3, 0.2, 0.045, 2.466e-3, 2500.0, "t"))
    need = cluster.output_bytes("cannon", p)
    assert 50e6 < need < 400e6                          # 1 m of feed, dumps every 0.01 s
    Usage = type(shutil.disk_usage(tmp_path))
    monkeypatch.setattr(shutil, "disk_usage", lambda _: Usage(10**9, 10**9 - 10**6, 10**6))
    with pytest.raises(runner.DiskSpaceError, match=r"No space left on device for this run: it writes at most "
                                                    r"about \d+ MB, 1.0 MB are free"):
        runner.run_scene("cannon", p, tmp_path / "run")
    assert not (tmp_path / "run" / "log.liggghts").exists()          # LIGGGHTS never started


def test_a_run_that_filled_its_disk_fails_and_keeps_its_folder(tmp_path, monkeypatch):
    """LIGGGHTS 3.8 does not check its writes: a run that ends on a full disk exits 0
    with dumps or rows lost. run_scene fails it (naming the disk), its folder kept,
    so that the same command resumes it; the pre-flight check can be switched off
    (the fault case that fills a disk mid-run)."""
    import shutil
    from decks.scenes import runner
    run = tmp_path / "run"
    run.mkdir()
    (run / "force.csv").write_text("time_s,fx_N,fy_N,fz_N\n0,1,0,0\n")

    def render(scene, params, outdir):
        deck = Path(outdir) / "in.deck"
        deck.write_text("deck")
        return deck
    checked = []
    monkeypatch.setattr(runner, "render_scene", render)
    monkeypatch.setattr(runner, "run_deck", lambda *a, **k: "result")
    monkeypatch.setattr(runner, "scene_of", lambda s: type("S", (), {"after_run": None})())
    monkeypatch.setattr(runner, "check_free_space", lambda *a: checked.append(a))
    Usage = type(shutil.disk_usage(tmp_path))
    monkeypatch.setattr(shutil, "disk_usage", lambda _: Usage(10**9, 10**9 - 4096, 4096))
    with pytest.raises(runner.DiskSpaceError, match=r"filled while the run wrote \(4096 bytes free at its end\)"):
        runner.run_scene("cannon", {}, run)
    assert (run / "force.csv").exists() and checked
    monkeypatch.setattr(shutil, "disk_usage", lambda _: Usage(10**9, 10**8, 9 * 10**8))
    assert runner.run_scene("cannon", {}, run) == "result"


def test_the_free_space_check_is_off_only_by_its_switch(tmp_path, monkeypatch, capsys):
    import shutil
    from decks.scenes import runner
    Usage = type(shutil.disk_usage(tmp_path))
    monkeypatch.setattr(shutil, "disk_usage", lambda _: Usage(10**9, 10**9 - 10, 10))
    monkeypatch.setattr("decks.run_size.output_bytes", lambda scene, params: 10**8)
    with pytest.raises(runner.DiskSpaceError, match="for this run"):
        runner.check_free_space("cannon", {}, tmp_path)
    monkeypatch.setenv(runner.SKIP_SPACE_CHECK_ENV, "1")
    runner.check_free_space("cannon", {}, tmp_path)
    assert "the free-space check is off" in capsys.readouterr().out


def test_an_atomic_write_fsyncs_the_file_and_then_its_folder(tmp_path, monkeypatch):
    """The rename is on disk too: after os.replace, the folder itself is fsynced
    (a power loss then keeps the new file under its name, never the old one or none)."""
    import stat
    synced = []
    real = os.fsync

    def spy(fd):
        synced.append(stat.S_ISDIR(os.fstat(fd).st_mode))
        return real(fd)
    monkeypatch.setattr(os, "fsync", spy)
    out = tmp_path / "table.csv"
    file_writes.write_text_atomic(out, "a,b\n1,2\n")
    assert out.read_text() == "a,b\n1,2\n"
    assert synced == [False, True]          # the file's data first, then the folder's entry
