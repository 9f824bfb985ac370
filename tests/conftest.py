"""Shared fixtures: the plugin must be built (``make setup`` does it); the
project's packages are installed into the venv (pyproject.toml), and the
workflow's command-line scripts are loaded from their files by ``load_script``."""
import importlib.util
import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPTS = ROOT / "workflow" / "scripts"

# ----------------------------------------------------------------- test tiers
# Each test's tier, by what it starts: "unit" (no LIGGGHTS, no Snakemake subprocess),
# "liggghts" (a LIGGGHTS run), "pipeline" (a Snakemake subprocess that runs no
# LIGGGHTS: dry runs, table builds) or "liggghts+pipeline" (a Snakemake subprocess
# whose jobs run LIGGGHTS), recorded per test function in tests/tiers.json by a full
# run with GRANULAR_RECORD_TIERS=1 (make test-tiers); each kind is a marker
# (pyproject.toml): make test-fast is pytest -m unit, -m liggghts selects every test
# that starts LIGGGHTS. A test not in the file yet is "unclassified" (in make test,
# not in make test-fast). A LIGGGHTS start is seen in any child process: bin/liggghts
# runs $LIGGGHTS_EXE, here a shim that notes the start in a probe file; a Snakemake
# subprocess by its command line. Under GRANULAR_TIER=unit a test that starts
# either fails: the fast tier stays what it says.
TIERS_FILE = ROOT / "tests" / "tiers.json"
KINDS = ("liggghts", "pipeline")     # what a test can start; a tier names the ones it starts
_started: dict[str, set] = {}          # test -> what it started itself
_fixture_started: dict[str, set] = {}  # fixture -> what its setup started (a module fixture's sweep)
_fixtures_of: dict[str, set] = {}      # test -> the fixtures it uses (its tier includes theirs)
_current = {"test": None}
_active_fixtures: list[str] = []
_popen_init = subprocess.Popen.__init__


def _watching_init(self, args, *a, **kw):
    words = [os.path.basename(str(x)) for x in (args if isinstance(args, (list, tuple)) else [args])]
    if "snakemake" in " ".join(words):
        if _active_fixtures:
            _fixture_started.setdefault(_active_fixtures[-1], set()).add("pipeline")
        elif _current["test"]:
            _started[_current["test"]].add("pipeline")
    _popen_init(self, args, *a, **kw)


@pytest.hookimpl(hookwrapper=True)
def pytest_fixture_setup(fixturedef, request):
    probe = request.config._tier_probe
    before = probe.stat().st_size
    _active_fixtures.append(fixturedef.argname)
    try:
        yield
    finally:
        _active_fixtures.pop()
        if probe.stat().st_size > before:
            _fixture_started.setdefault(fixturedef.argname, set()).add("liggghts")


def _kinds(test: str) -> set:
    out = set(_started.get(test, ()))
    for f in _fixtures_of.get(test, ()):
        out |= _fixture_started.get(f, set())
    return out


def tier_of(kinds) -> str:
    """The tier that names what a test started: "unit" for nothing."""
    return "+".join(k for k in KINDS if k in kinds) or "unit"


def pytest_configure(config):
    import atexit
    import shutil
    import tempfile
    subprocess.Popen.__init__ = _watching_init
    real = os.environ.get("LIGGGHTS_EXE") or shutil.which("liggghts") or "/usr/bin/liggghts"
    d = Path(tempfile.mkdtemp(prefix="tier_probe_"))
    atexit.register(shutil.rmtree, d, ignore_errors=True)
    probe = d / "starts"
    probe.touch()
    shim = d / "liggghts"
    shim.write_text(f'#!/bin/sh\necho x >> "{probe}"\nexec "{real}" "$@"\n')
    shim.chmod(0o755)
    os.environ["LIGGGHTS_EXE"] = str(shim)
    config._tier_probe = probe


def _function_id(nodeid: str) -> str:
    return nodeid.split("[", 1)[0]


#: make test runs the suite on two pytest-xdist workers (--dist loadgroup): every test
#: that starts LIGGGHTS, itself or through Snakemake (and any not classified yet), goes
#: to this one group, so they run one after the other on one worker while the other
#: takes the rest (the unit tier and Snakemake's dry runs, one process each). Two
#: multi-rank runs side by side on 2 cores would oversubscribe them (Open MPI's ranks
#: spin while they wait) and both run slower.
HEAVY_GROUP = "liggghts"


def in_heavy_group(tier: str) -> bool:
    """Whether a test of ``tier`` runs in :data:`HEAVY_GROUP`: it starts LIGGGHTS, or
    is not classified yet."""
    return "liggghts" in tier.split("+") or tier == "unclassified"


#: the niceness of a test outside :data:`HEAVY_GROUP` on an xdist worker (root only:
#: the group's tests set it back to 0, which needs root): its process and children
#: (Snakemake's dry runs) take only the cycles the LIGGGHTS ranks leave. One busy
#: process beside a 2-rank run on 2 cores cuts the run's speed to 0.38x (the
#: descheduled rank holds back the one that spins waiting for it); at nice 19 it
#: costs the run nothing (workflow/scripts/bench_contention.py).
LIGHT_NICENESS = 19


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    if os.environ.get("PYTEST_XDIST_WORKER") and hasattr(os, "geteuid") and os.geteuid() == 0:
        group = item.get_closest_marker("xdist_group")
        heavy = group is not None and group.args == (HEAVY_GROUP,)
        os.setpriority(os.PRIO_PROCESS, 0, 0 if heavy else LIGHT_NICENESS)


def pytest_collection_modifyitems(config, items):
    tiers = json.loads(TIERS_FILE.read_text()) if TIERS_FILE.is_file() else {}
    heavy = set()
    for item in items:
        tier = tiers.get(_function_id(item.nodeid), "unclassified")
        for kind in tier.split("+"):
            item.add_marker(getattr(pytest.mark, kind))
        if in_heavy_group(tier):
            item.add_marker(pytest.mark.xdist_group(HEAVY_GROUP))
            heavy.add(item.nodeid)
    # the group first (each kept in its order): its worker starts on it at once, the
    # suite's longest path, while the other takes everything else
    items.sort(key=lambda item: item.nodeid not in heavy)


@pytest.fixture(autouse=True)
def _tier_watch(request):
    test = _current["test"] = _function_id(request.node.nodeid)
    own = _started.setdefault(test, set())
    _fixtures_of.setdefault(test, set()).update(request.node.fixturenames)
    probe = request.config._tier_probe
    before = probe.stat().st_size
    yield
    _current["test"] = None
    if probe.stat().st_size > before:
        own.add("liggghts")
    kinds = _kinds(test)
    if os.environ.get("GRANULAR_TIER") == "unit" and kinds:
        pytest.fail(f"{test} starts {', '.join(sorted(kinds))} (itself or through its fixtures) but is in the "
                    "unit tier: regenerate tests/tiers.json (make test-tiers)")


def pytest_sessionfinish(session, exitstatus):
    if not os.environ.get("GRANULAR_RECORD_TIERS") or not _started:
        return
    old = json.loads(TIERS_FILE.read_text()) if TIERS_FILE.is_file() else {}
    for test in _started:
        kinds = _kinds(test)
        old[test] = tier_of(kinds)
    TIERS_FILE.write_text(json.dumps(dict(sorted(old.items())), indent=0) + "\n")


def load_script(name: str):
    """The module of ``workflow/scripts/<name>.py`` (a command line, not a package)."""
    spec = importlib.util.spec_from_file_location(f"script_{name}", SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session", autouse=True)
def plugin_built():
    so = ROOT / "build" / "libwalton_contact.so"
    if not so.exists():
        pytest.exit(f"{so} is missing: run 'make setup' (or 'make test', which does it)", returncode=2)


def write_bcc_sample(path, L, W, H, r, density, title):
    """A deposit-like sample file without LIGGGHTS: a body-centred cubic
    lattice of radius ``r`` (solid fraction about 0.66) filling [0, L] x [0, H]
    x [0, W] (x along the flow, y up, z across)."""
    import numpy as np
    from decks.datafile import write_atoms_data
    from decks.samples import bcc_lattice
    pos = bcc_lattice(L, H, W, r)
    return write_atoms_data(path, np.full(len(pos), r), density, pos,
                            [[0.0, L], [0.0, H], [0.0, W]], title=title)


def snakemake_dry(*args, python=None, timeout=300):
    """(exit status, output) of ``snakemake -n --cores 2 ARGS`` in the checkout,
    under ``python`` (this interpreter; a list such as ``[python, "-O"]`` for
    another mode). ``--nolock`` in every test's dry run: a
    dry run takes no lock but reads the checkout's lock files, which a sweep on
    the other pytest worker may be removing at that moment."""
    import subprocess
    import sys
    p = subprocess.run([*(python or [sys.executable]), "-m", "snakemake", "-n", "--nolock", "--cores", "2", *args],
                       cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


def job_counts(text):
    """Snakemake's "Job stats" table as {rule: count}."""
    import re
    block = text.split("Job stats:")[1] if "Job stats:" in text else ""
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", block, re.M)}


def choice_row(choice, method, Fr, alpha, rel, is_open=True, sem=0.01, control="", own=None):
    """A row of the cohesive-choices table (postproc.choice_effects.COLUMNS,
    data/cohesive_choices.csv) with made-up values; ``own``: the change against ``control`` (a
    choice without a control: its change against the default, ``rel``)."""
    return {"choice": choice, "open": is_open, "method": method, "Fr": Fr, "alpha_c": alpha,
            "n_seeds": 3, "Cd_default": 2.0, "Cd_default_sd": 0.1, "Cd_choice": 2.0 * (1 + rel),
            "Cd_choice_sd": 0.1, "rel_change": rel, "rel_change_sem": sem,
            "rel_change_min": rel - sem, "rel_change_max": rel + sem, "control": control,
            "own_change": rel if own is None else own, "own_change_sem": sem,
            "wall_time_default_s": 10.0, "wall_time_choice_s": 12.0, "cost_ratio": 1.2,
            "steps_ratio": 1.0, "plugin_default": "0.2.0", "plugin_choice": "0.2.0", "what": choice}


def reduction_digest(obj) -> str:
    """sha256 (16 hex digits) of a reduction's output, floats at 9 significant
    digits: the figure tests/data/reduction_pins.json pins to the reduction's version."""
    import hashlib

    def norm(o):
        if isinstance(o, float):
            return f"{o:.9g}"
        if isinstance(o, dict):
            return {str(k): norm(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [norm(v) for v in o]
        if hasattr(o, "item"):                    # numpy scalars
            return norm(o.item())
        return o
    return hashlib.sha256(json.dumps(norm(obj), sort_keys=True).encode()).hexdigest()[:16]


def check_reduction_pin(name: str, obj) -> None:
    """A reduction's output against its pin in tests/data/reduction_pins.json, made at
    pipeline.record_keys.REDUCTION_VERSION. A changed figure fails here: a change meant
    to move the numbers bumps REDUCTION_VERSION (every record key changes, the records
    are rerun) and the pins with it (GRANULAR_UPDATE_PINS=1 pytest ... rewrites them)."""
    from pipeline.record_keys import REDUCTION_VERSION
    path = Path(__file__).parent / "data" / "reduction_pins.json"
    pins = json.loads(path.read_text()) if path.is_file() else {}
    got = reduction_digest(obj)
    if os.environ.get("GRANULAR_UPDATE_PINS") == "1":
        pins.setdefault(str(REDUCTION_VERSION), {})[name] = got
        path.write_text(json.dumps(pins, indent=1, sort_keys=True) + "\n")
        return
    want = pins.get(str(REDUCTION_VERSION), {}).get(name)
    assert want is not None, (f"no pin for {name!r} at REDUCTION_VERSION {REDUCTION_VERSION} in {path}: "
                              f"GRANULAR_UPDATE_PINS=1 writes it")
    assert got == want, (f"the reduction's {name!r} changed ({got} != {want}) at REDUCTION_VERSION "
                         f"{REDUCTION_VERSION}: bump pipeline.record_keys.REDUCTION_VERSION (its records "
                         f"are then rerun) and the pins (GRANULAR_UPDATE_PINS=1), or undo the change")
