"""The layers' import contract (pyproject.toml [tool.importlinter], issue 29): the
workflow (pipeline) above the analysis (postproc) above the DEM layer (decks)
above the meshes, imports one way only and no circle across them; the analysis
never importing what starts LIGGGHTS, and the look-up nothing of the workflow."""
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_the_import_contracts_are_kept():
    exe = Path(sys.executable).parent / "lint-imports"
    p = subprocess.run([str(exe), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-2000:]
    assert "3 kept, 0 broken" in p.stdout


def test_the_contract_covers_every_package_with_no_exception():
    """Every installed package is in the layers, in this order, and no import is
    exempted: a new package or an ignored import is a decision made here."""
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())
    packages = {p.split(".")[0] for p in cfg["tool"]["setuptools"]["packages"]}
    contracts = cfg["tool"]["importlinter"]["contracts"]
    layers = [c for c in contracts if c["type"] == "layers"]
    assert len(layers) == 1 and layers[0]["layers"] == ["pipeline", "postproc", "decks", "meshes"]
    assert packages == set(layers[0]["layers"]) == set(cfg["tool"]["importlinter"]["root_packages"])
    assert not any(c.get("ignored_imports") for c in contracts)
