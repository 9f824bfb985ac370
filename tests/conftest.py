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
