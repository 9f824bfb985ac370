"""Shared fixtures: the plugin must be built (``make setup`` does it); the
project's packages are installed into the venv (pyproject.toml), and the
workflow's command-line scripts are loaded from their files by ``load_script``."""
import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPTS = ROOT / "workflow" / "scripts"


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


def snakemake_dry(*args):
    """(exit status, output) of ``snakemake -n --cores 2 ARGS`` in the checkout."""
    import subprocess
    import sys
    p = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--cores", "2", *args], cwd=ROOT,
                       capture_output=True, text=True)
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
