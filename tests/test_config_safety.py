"""Nothing from a config is executed, every point asked for is a run, and a
results folder has one writer (issue 28): YAML read strictly, folders checked
before any job, shell lines quoted, exact run ids, the results folder's lock.
The tiny sweep runs end to end in a hostile results path (tests/test_pipeline_run.py)."""
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from pipeline import config_paths, config_yaml, results_lock, sweep
from pipeline.config_errors import ConfigError
from conftest import snakemake_dry

ROOT = Path(__file__).resolve().parent.parent
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
HOSTILE = "r e;touch PWNED;#\"\u00e9$(touch PWNED2)`touch PWNED3`&|"


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


# --- YAML read as meant --------------------------------------------------------------

def test_yaml_duplicate_key_names_the_key_and_both_lines(tmp_path):
    f = write(tmp_path / "c.yaml", "ranks: 2\nsweep:\n  alpha_c: [0.0]\nranks: 1\n")
    _, problems = config_yaml.problems_of(f)
    assert problems == [f"{f}:4: key 'ranks' given twice (also line 1); YAML keeps only the last: give it once"]
    rc, out = snakemake_dry("--configfile", str(f), "--config", f"results={tmp_path / 'r'}")
    assert rc != 0 and f"{f}:4: key 'ranks' given twice" in out


def test_yaml_1_1_booleans_and_exponents_are_refused_with_why(tmp_path):
    f = write(tmp_path / "c.yaml", "sweep:\n  obstacles:\n    - {name: off, screen: r44}\n  alpha_c: [1e-3]\n")
    _, problems = config_yaml.problems_of(f)
    assert any(f"{f}:3: 'off' is read as the boolean False" in p and "quote it ('off')" in p for p in problems)
    assert any(f"{f}:4: '1e-3' is read as text" in p and "write 0.001" in p for p in problems)
    # what a user means is read as meant: quoted names, numbers with a dot, true/false
    ok = write(tmp_path / "ok.yaml", "a: 'off'\nb: 1.0e-3\nc: true\nd: 0.001\n")
    assert config_yaml.load(ok) == {"a": "off", "b": 0.001, "c": True, "d": 0.001}


def test_yaml_syntax_error_names_file_and_line(tmp_path):
    f = write(tmp_path / "t.yaml", "sweep:\n  Fr: [2.4\n  alpha_c: [0]\n")
    with pytest.raises(ConfigError) as e:
        config_yaml.load(f)
    assert f"{f}:3:10: not valid YAML" in str(e.value)
    # a target's config is read by the workflow itself: its error names file and line too
    rc, out = snakemake_dry("--config", f"atlas_config={f}", f"results={tmp_path / 'r'}")
    assert rc != 0 and f"{f}:3:10: not valid YAML" in out


def test_every_committed_config_reads_cleanly():
    for f in sorted((ROOT / "config").rglob("*.yaml")):
        assert config_yaml.problems_of(f)[1] == [], f


# --- every point asked for is a run ------------------------------------------------------

def test_distinct_values_never_share_a_run_id():
    cfg = {"sweep": {"Fr": [2.4, 2.4000001], "alpha_c": [0.1, 0.1000001], "seeds": [1],
                     "obstacles": [{"name": "r44", "screen": "r44"}]}}
    _, runs = sweep.expand(cfg)
    assert len(runs) == 4
    assert "cannon_r44_a0p1000001_Fr2p4000001_s1" in runs and "cannon_r44_a0p1_Fr2p4_s1" in runs
    # the ids made so far stay: six significant digits where they give the value back
    assert [sweep.tag(v) for v in (0.32, 1.0, 11.2, 0.5, 2.5e-3)] == ["0p32", "1", "11p2", "0p5", "0p0025"]
    for v in (2.4000001, 1e-7, 1.23456789, -0.3, 1e300):
        assert float(sweep.tag(v).replace("p", ".").replace("m", "-")) == v


def test_a_value_given_twice_is_refused(tmp_path):
    # the schema refuses a list with a value twice (uniqueItems) where it says so
    f = write(tmp_path / "c.yaml", yaml.safe_dump({"sweep": {"Fr_by_method": {"cannon": [2.4, 3.0, 2.4]}}}))
    rc, out = snakemake_dry("--configfile", str(f), "--config", f"results={tmp_path / 'r'}")
    assert rc != 0 and "has non-unique elements" in out and "instance['sweep']['Fr_by_method']['cannon']" in out
    # and the sweep's own check everywhere, naming both places (2.0 and 2 are one value)
    from pipeline.param_check import config_problems
    problems = config_problems({"sweep": {"Fr": [2.4, 3.0, 2.4], "alpha_c": [0.0, 0.5, 0], "seeds": [1, 2, 1],
                                          "obstacles": [{"name": "r44", "screen": "r44"}]}})
    assert "sweep.Fr[2] = 2.4: the same value as sweep.Fr[0]: each point once (one run per value)" in problems
    assert any(p.startswith("sweep.alpha_c[2] = 0: the same value as sweep.alpha_c[0]") for p in problems)
    assert any(p.startswith("sweep.seeds[2] = 1: the same value as sweep.seeds[0]") for p in problems)


def test_empty_required_lists_are_refused_at_the_dry_run(tmp_path):
    f = write(tmp_path / "c.yaml", yaml.safe_dump({"reduction": {"fit_ranges": []}}))
    rc, out = snakemake_dry("--configfile", str(f), "--config", f"results={tmp_path / 'r'}")
    assert rc != 0 and "fit_ranges" in out and "should be non-empty" in out


# --- folders ---------------------------------------------------------------------------

@pytest.mark.parametrize("value,message", [
    ("", "results = '': an empty path"),
    ("res\nults", "a control character ('\\n') in a path"),
    ("/", "the filesystem's root"),
    ("it's/results", "a \"'\" in a path, which a cluster job's command line"),
    ("a\\b", "a '\\\\' in a path"),
    (" results", "leading or trailing blanks"),
])
def test_bad_results_folders_are_refused(value, message):
    problems = config_paths.path_problems("results", value)
    assert any(message in p for p in problems), problems


def test_results_under_a_file_is_refused_before_any_job(tmp_path):
    blocker = write(tmp_path / "a_file", "x")
    rc, out = snakemake_dry("--config", f"results={blocker}/results")
    assert rc != 0 and f"{blocker} is a file, not a folder" in out
    rc, out = snakemake_dry("--config", "results=")          # Snakemake reads it as null: the schema refuses it
    assert rc != 0 and "instance['results']" in out


# --- quoting ---------------------------------------------------------------------------

@pytest.mark.parametrize("python", [(sys.executable,), (sys.executable, "-O")], ids=["python", "python -O"])
def test_every_shell_line_keeps_a_hostile_path_one_word(tmp_path, python):
    """The printed job lines of a dry run (-p), read by a POSIX shell's rules
    (shlex): the results path stays inside words, no word is a command that the
    path smuggles in; with python -O too (no assert guards anything)."""
    results = tmp_path / HOSTILE / "results"
    rc, out = snakemake_dry("-p", "--config", f"results={results}", python=python)
    assert rc == 0, out[-3000:]
    lines = [ln.strip() for ln in out.splitlines() if "workflow/scripts/" in ln]
    assert len(lines) > 5
    for ln in lines:
        words = shlex.split(ln)
        assert "touch" not in words and not any(w.startswith("PWNED") for w in words), ln
        assert any(str(results) in w for w in words), ln
    assert not list(tmp_path.rglob("PWNED*")) and not list(ROOT.glob("PWNED*"))


# --- one writer per results folder ---------------------------------------------------------

HOLD = """
import sys, time
from pipeline import results_lock
results_lock.acquire(sys.argv[1], checkout="holder")
print("held", flush=True)
time.sleep(120)
"""


def test_the_results_lock_names_its_holder_and_ends_with_it(tmp_path):
    res = tmp_path / "res"
    p = subprocess.Popen([sys.executable, "-c", HOLD, str(res)], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "held"
        who = results_lock.holder(res)
        assert who and f"process {p.pid}" in who and "checkout holder" in who
        with pytest.raises(results_lock.ResultsLocked, match=f"in use by another sweep: .*process {p.pid}"):
            results_lock.acquire(res)
        p.send_signal(signal.SIGKILL)       # a crash: the kernel drops the lock
        p.wait(30)
        assert results_lock.holder(res) is None
        results_lock.acquire(res, checkout="me")
        assert "checkout me" in results_lock.holder(res)
    finally:
        results_lock.release(res)
        if p.poll() is None:
            p.kill()
    assert results_lock.holder(res) is None


def _second_checkout(tmp_path: Path) -> Path:
    """A copy of this checkout's tracked and new files (another clone), sharing
    its plugin build and the venv's packages."""
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True,
                           text=True, check=True).stdout.split("\n")
    clone = tmp_path / "clone"
    for rel in filter(None, files):
        src = ROOT / rel
        if src.is_file():
            (clone / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, clone / rel)
    (clone / "build").symlink_to(ROOT / "build")
    return clone


def test_two_checkouts_on_one_results_folder(tmp_path):
    """A sweep in one checkout holds the folder; the same sweep from another
    checkout is refused, naming it, and leaves the first running; once the first
    is stopped the folder is free (a kill -9 of the holder: the test above)."""
    clone = _second_checkout(tmp_path)
    res = tmp_path / "shared results"
    cfg = write(tmp_path / "tiny.yaml", yaml.safe_dump({**yaml.safe_load((ROOT / "config" / "tiny.yaml").read_text()),
                                                        "results": str(res)}))
    first = subprocess.Popen([*SNAKEMAKE, "--cores", "2", "--drop-metadata", "--configfile", str(cfg)],
                             cwd=clone, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             preexec_fn=os.setpgrp)   # killpg below; the session kept (tests/fake_slurm.py says why)
    try:
        t0 = time.time()
        while results_lock.holder(res) is None:
            assert first.poll() is None and time.time() - t0 < 120, "the first sweep never took the lock"
            time.sleep(0.2)
        assert f"checkout {clone}" in results_lock.holder(res)
        p = subprocess.run([*SNAKEMAKE, "--cores", "2", "--drop-metadata", "--configfile", str(cfg)], cwd=ROOT,
                           capture_output=True, text=True, timeout=300)
        assert p.returncode != 0
        assert f"results folder {res} is in use by another sweep" in p.stdout + p.stderr
        assert f"checkout {clone}" in p.stdout + p.stderr
        assert first.poll() is None, "the refused sweep stopped the first"
    finally:
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGTERM)     # Snakemake stops its jobs (and their ranks)
        try:
            first.wait(120)
        except subprocess.TimeoutExpired:
            os.killpg(first.pid, signal.SIGKILL)
            first.wait(30)
    assert results_lock.holder(res) is None
    # the second checkout may now take the folder (a dry run takes no lock and says what is left)
    rc, out = snakemake_dry("--configfile", str(cfg))
    assert rc == 0, out[-2000:]


#: placeholders a shell line may hold unquoted: an integer Snakemake gives, a command
#: prefix quoted where it is built (validation_common.smk)
UNQUOTED_OK = {"threads", "VFLOCK"}


def test_every_placeholder_of_every_shell_line_is_quoted():
    """Statically, over every rule file: each {value} of a ``shell:`` string is
    ``{value:q}`` (shlex.quote), so no rule passes a config's text to the shell
    as it is (the dry run above exercises the default target's lines only)."""
    unquoted = []
    for f in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        text = f.read_text()
        for m in re.finditer(r"^\s+shell:\s*\n((?:\s+(?:\"|').*\n)+)", text, re.M):
            strings = "".join(a or b for a, b in re.findall(r"\"([^\"]*)\"|'([^']*)'", m.group(1)))
            strings = re.sub(r"\{\{|\}\}", "", strings)            # literal braces
            unquoted += [f"{f.name}: {{{p}}}" for p in re.findall(r"\{([^{}]*)\}", strings)
                         if not p.endswith(":q") and p not in UNQUOTED_OK]
    assert not unquoted, unquoted
