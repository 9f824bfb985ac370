"""How the post-processing reports its warnings."""


def test_warnings_in_a_script_log_name_no_path_of_this_machine():
    """A script's warning names its source inside the project, as in any checkout."""
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    code = ("import warnings; from postproc.errors import install_warning_format; "
            "install_warning_format(); import postproc.run as r; "
            "warnings.warn_explicit('few snapshots', UserWarning, r.__file__, 359)")
    p = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True,
                       timeout=60)
    assert p.stderr == "postproc/run.py:359: UserWarning: few snapshots\n"
    assert str(root) not in p.stderr
