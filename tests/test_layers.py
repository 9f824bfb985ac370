"""The layers' import contract (pyproject.toml [tool.importlinter], issue 29): the
analysis above the DEM layer above the meshes, imports one way only (one
documented exception), and the look-up never importing what starts LIGGGHTS."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_the_import_contracts_are_kept():
    exe = Path(sys.executable).parent / "lint-imports"
    p = subprocess.run([str(exe), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-2000:]
    assert "2 kept, 0 broken" in p.stdout
