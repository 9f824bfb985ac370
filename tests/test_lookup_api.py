"""The look-up's interfaces (issue 32 item 7): the Python function's typed answer
is the command line's, refusals are exceptions, and the installed command
answers from any directory."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from postproc.lookup import CdAnswer, Refusal, drag_coefficient

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("argv,kw", [
    (["--Fr", "2.5", "--alpha-c", "0.5"], dict(Fr=2.5, alpha_c=0.5)),
    (["--Fr", "0.6", "--alpha-c", "1", "--area", "max"], dict(Fr=0.6, alpha_c=1.0, area="max")),
    (["--U", "3.0", "--h", "0.04", "--alpha-c", "0", "--obstacle", "w2"], dict(U_m_s=3.0, h_m=0.04, obstacle="w2")),
    (["--Fr", "1.6", "--alpha-c", "1", "--method", "slow_drag", "--model-band"],
     dict(Fr=1.6, alpha_c=1.0, method="slow_drag", model_band=True)),
])
def test_the_python_answer_is_the_command_lines(argv, kw):
    p = subprocess.run([sys.executable, "-m", "postproc", "cd", *argv, "--json"], capture_output=True, text=True,
                       cwd=ROOT, timeout=120)
    assert p.returncode == 0, p.stderr
    cli = json.loads(p.stdout)
    a = drag_coefficient(**kw)
    assert isinstance(a, CdAnswer)
    assert (a.Cd, a.lo, a.hi, a.method, a.obstacle, a.data_version) == \
        (cli["Cd"], cli["lo"], cli["hi"], cli["method"], cli["obstacle"], cli["data_version"])
    assert [f.range for f in a.fits_used] == [u["range"] for u in cli["fits_used"]]
    assert a.lo < a.Cd < a.hi


def test_refusals_are_exceptions():
    with pytest.raises(Refusal, match="outside the atlas' domain"):
        drag_coefficient(Fr=50.0)
    with pytest.raises(ValueError, match="alpha_c must be in"):
        drag_coefficient(Fr=2.0, alpha_c=-1.0)
    with pytest.raises(TypeError, match="unknown option"):
        drag_coefficient(Fr=2.0, colour="red")


def test_the_installed_command_answers_from_any_directory(tmp_path):
    exe = Path(sys.executable).parent / "granular-cd"
    assert exe.is_file(), "pip install -e . installs the granular-cd command"
    p = subprocess.run([str(exe), "cd", "--Fr", "4.8", "--alpha-c", "0"], capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("Cd = ") and "data version" in p.stdout


def _shipped_files():
    import tomllib
    doc = tomllib.loads((ROOT / "pyproject.toml").read_text())
    return {f for files in doc["tool"]["setuptools"]["data-files"].values() for f in files}


def test_the_shipped_tables_are_the_manifests_and_what_they_list():
    want = set()
    for m in (ROOT / "data").rglob("manifest.json"):
        want.add(m.relative_to(ROOT).as_posix())
        for rel in json.loads(m.read_text())["files"]:
            want.add((m.parent / rel).resolve().relative_to(ROOT).as_posix())
    assert _shipped_files() == want
    doc = __import__("tomllib").loads((ROOT / "pyproject.toml").read_text())
    for target, files in doc["tool"]["setuptools"]["data-files"].items():
        assert all(f"share/granular-cd/{Path(f).parent.as_posix()}" == target for f in files), target


def test_a_plain_pip_install_answers_from_its_shipped_tables(tmp_path):
    prefix = tmp_path / "prefix"
    # --ignore-installed: pip must not uninstall the venv's own (editable) install of the project
    p = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--ignore-installed",
                        "--prefix", str(prefix), str(ROOT)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    assert (Path(sys.executable).parent / "granular-cd").is_file()      # the venv's own install kept
    site = next(prefix.glob("lib/python*/site-packages"))
    assert (prefix / "share" / "granular-cd" / "data" / "cd_atlas_fits.csv").is_file()
    env = dict(__import__("os").environ, PYTHONPATH=str(site))
    run = tmp_path / "elsewhere"
    run.mkdir()
    q = subprocess.run([sys.executable, "-c", "import postproc.cli as c, sys; print(c.__file__); "
                        "sys.exit(c.main(['cd', '--Fr', '4.8', '--alpha-c', '0', '--json']))"],
                       capture_output=True, text=True, cwd=run, env=env, timeout=120)
    assert q.returncode == 0, q.stderr
    first, rest = q.stdout.split("\n", 1)
    assert first.startswith(str(site))                      # the installed copy, not the checkout
    ans = json.loads(rest)
    assert ans["data_version"] == drag_coefficient(Fr=4.8).data_version and ans["Cd"] > 0
