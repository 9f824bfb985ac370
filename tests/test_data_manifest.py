"""Published tables prove they are whole (issue 32 item 6): manifests written by
the builders, the look-up refusing a damaged, truncated or duplicated table by
name and line, no traceback for any file content, and the data version."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from postproc import data_manifest as M

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def data(tmp_path):
    """A copy of the published fits in a data/ folder with its manifest."""
    d = tmp_path / "data"
    (d / "atlas").mkdir(parents=True)
    shutil.copy(ROOT / "data" / "cd_atlas_fits.csv", d / "cd_atlas_fits.csv")
    M.write(d / "atlas" / M.MANIFEST_NAME, [d / "cd_atlas_fits.csv"], made_by="test")
    return d


def cd(*args):
    p = subprocess.run([sys.executable, "-m", "postproc", "cd", *args], capture_output=True, text=True,
                       cwd=ROOT, timeout=120)
    return p.returncode, p.stdout, p.stderr


def test_manifest_lists_checksums_rows_and_a_version(data):
    doc = json.loads((data / "atlas" / M.MANIFEST_NAME).read_text())
    entry = doc["files"]["../cd_atlas_fits.csv"]
    assert entry["sha256"] == M.sha256_of(data / "cd_atlas_fits.csv")
    assert entry["rows"] == len((data / "cd_atlas_fits.csv").read_text().splitlines()) - 1
    assert M.verify(data / "cd_atlas_fits.csv") == str(data / "atlas" / M.MANIFEST_NAME)
    v = M.data_version(data)
    assert len(v) == 12 and len(doc["version"]) == 12   # the data version: over every manifest


def test_the_data_version_changes_with_a_published_number(data):
    v0 = M.data_version(data)
    f = data / "cd_atlas_fits.csv"
    f.write_text(f.read_text().replace(",", ", ", 1))
    M.write(data / "atlas" / M.MANIFEST_NAME, [f], made_by="test")
    assert M.data_version(data) != v0


@pytest.mark.parametrize("damage,message", [
    (lambda t: t[: len(t) // 2], "bytes where the manifest lists"),                 # truncated
    (lambda t: t.replace("1.", "2.", 1), "its sha256 differs from the manifest's"),  # edited, same size
    (lambda t: "", "bytes where the manifest lists"),                               # emptied
])
def test_a_damaged_published_table_is_refused_by_name(data, damage, message):
    f = data / "cd_atlas_fits.csv"
    f.write_text(damage(f.read_text()))
    rc, out, err = cd("--Fr", "3", "--alpha-c", "0", "--atlas", str(f))
    assert rc == 2 and out == ""
    assert str(f) in err and message in err and "Traceback" not in err


def test_a_duplicated_row_is_refused_naming_its_lines(tmp_path):
    lines = (ROOT / "data" / "cd_atlas_fits.csv").read_text().splitlines()
    f = tmp_path / "fits.csv"                     # a table no manifest lists: still checked for duplicates
    other_a = lines[1].split(",")
    other_a[10] = "3.989"
    f.write_text("\n".join([lines[0], lines[1], ",".join(other_a), *lines[2:]]) + "\n")
    rc, out, err = cd("--Fr", "3", "--alpha-c", "0", "--atlas", str(f))
    assert rc == 2 and "lines 2, 3 give the same obstacle, alpha_c, range" in err and "Traceback" not in err


@pytest.mark.parametrize("content", [b"", b"\x00\xff\xfe garbage \x89PNG\r\n", b"a,b\n1,2\n", b"obstacle\n\"unclosed\n"],
                         ids=["empty", "binary", "other columns", "bad quoting"])
def test_no_file_content_gives_a_traceback(tmp_path, content):
    f = tmp_path / "fits.csv"
    f.write_bytes(content)
    rc, out, err = cd("--Fr", "3", "--alpha-c", "0", "--atlas", str(f))
    assert rc == 2 and "Traceback" not in err and str(f) in err, err


def test_every_published_table_is_listed_and_whole():
    """The committed data/ as built: every table the look-up reads is in a manifest
    and matches it, and data/README.md names the current data version."""
    listed = M.listed(ROOT / "data")
    for rel in ("cd_atlas_fits.csv", "cd_atlas.csv", "cd_obstacles.csv", "cohesive_choices.csv",
                "method_overlap/overlap.csv", "slow_drag/plateau_windows.csv", "slow_drag_bed.csv"):
        path = (ROOT / "data" / rel).resolve()
        assert path in listed, f"{rel} is in no manifest"
        assert M.verify(path)
    version = M.data_version(ROOT / "data")
    assert f"Data version: `{version}`" in (ROOT / "data" / "README.md").read_text()
    rc, out, err = cd("--Fr", "3", "--alpha-c", "0")
    assert rc == 0 and f"data version {version}" in out
