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
    (["--U", "2.0", "--h", "0.04", "--alpha-c", "0", "--obstacle", "w2"], dict(U_m_s=2.0, h_m=0.04, obstacle="w2")),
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
