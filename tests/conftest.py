"""Shared fixtures: the plugin must be built (``make setup`` does it)."""
from pathlib import Path
import sys

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


@pytest.fixture(scope="session", autouse=True)
def plugin_built():
    so = ROOT / "build" / "libwalton_contact.so"
    if not so.exists():
        pytest.exit(f"{so} is missing: run 'make setup' (or 'make test', which does it)", returncode=2)
