"""The pipeline end to end on config/tiny.yaml (three short cannon runs):
a table with finite Cd for every run, fits, plots, the Markdown report and
Snakemake's HTML report with its captions; and the
same rules through Snakemake's generic cluster executor with a local submit
script (the path a SLURM profile takes)."""
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent


def snakemake(*args, timeout=900, env=None):
    # --drop-metadata: these runs write into a temporary results folder; their
    # provenance records must not land in the checkout's .snakemake/
    p = subprocess.run([sys.executable, "-m", "snakemake", "--drop-metadata", *args], cwd=ROOT,
                       capture_output=True, text=True, timeout=timeout, env=env)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    return p.stdout + p.stderr


#: the results folder's name: a space, a double quote, unicode and what a shell would
#: run unquoted (issue 28): every rule, and Snakemake's own cluster job lines, must keep it
#: one word and execute none of it (a single quote is refused: tests/test_config_safety.py)
HOSTILE = "r e;touch PWNED;#\"\u00e9$(touch PWNED2)`touch PWNED3`&|"


@pytest.fixture(scope="module")
def tiny_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny") / HOSTILE / "results"
    cfg = yaml.safe_load((ROOT / "config" / "tiny.yaml").read_text())
    cfg["results"] = str(out)
    out.parent.mkdir(parents=True)
    path = out.parent / "tiny.yaml"
    path.write_text(yaml.safe_dump(cfg))
    snakemake("--cores", "2", "--configfile", str(path))
    return out, path


def test_tiny_sweep_gives_finite_cd(tiny_results):
    out, _ = tiny_results
    # the hostile folder name was never executed
    assert not list(out.parent.parent.rglob("PWNED*")) and not list(ROOT.glob("PWNED*"))
    table = pd.read_csv(out / "cd_table.csv")
    assert len(table) == 3
    assert table["Cd"].notna().all() and (table["Cd"] > 0).all()
    # the dense granular drag coefficient of the study is of order 1-4 at these Fr
    assert table["Cd"].between(0.5, 6.0).all(), table[["run", "Cd"]]
    assert (table["F_palier_N"] > 0).all()
    # the table says which obstacle really ran and which area its Cd uses
    assert (table["obstacle_shape"] == "flat").all()
    assert (table["obstacle_width_m"] == 0.04).all() and (table["obstacle_height_m"] == 0.04).all()
    assert table["obstacle_apex_deg"].isna().all() and table["obstacle_curvature"].isna().all()
    assert (table["area_rule"] == "S_o = l_o * min(h_o, h_e)").all() and (~table["width_correction"]).all()
    # provenance travels with every run
    assert table["liggghts_version"].str.contains("3.8.0").all()
    assert table["deck_sha256"].str.len().eq(64).all()
    fits = pd.read_csv(out / "cd_fits.csv")
    assert len(fits) == 1 and math.isfinite(fits["a"][0]) and math.isfinite(fits["b"][0])
    for png in ["cd_fr.png"] + [f"force_{r}.png" for r in table["run"]] + [f"side_{r}.png" for r in table["run"]]:
        assert (out / "plots" / png).read_bytes()[:4] == b"\x89PNG"
    report = (out / "report.md").read_text()
    assert "Cd = a Fr^-b" in report and all(r in report for r in table["run"])


def test_finished_runs_are_not_recomputed(tiny_results):
    out, cfg = tiny_results
    text = snakemake("--cores", "2", "--configfile", str(cfg), "-n")
    assert "Nothing to be done" in text


#: a phrase of each caption (workflow/report/*.rst) that the HTML report must carry
CAPTIONS = {
    "workflow.rst": "The drag coefficient Cd(Fr, alpha_c) of a granular flow on an obstacle",
    "cd_fr.rst": "Drag coefficient against Froude number, log-log axes",
    "cd_table.rst": "The Cd table: one row per run",
    "cd_fits.rst": "The power-law fits Cd = a Fr^-b, one row per",
    "force_history.rst": "Force history of run",
    "side_view.rst": "Side view of run",
}


def test_snakemake_html_report_has_the_captioned_figures(tiny_results):
    """snakemake --report on the finished tiny sweep (no job runs): one HTML
    file with the Cd(Fr) plot and tables, each run's force history and side
    view, and their captions, a run's caption naming its run."""
    out, cfg = tiny_results
    for name, phrase in CAPTIONS.items():        # the test follows the captions
        assert phrase in " ".join((ROOT / "workflow" / "report" / name).read_text().split()), name
    html = out / "report.html"
    snakemake("--configfile", str(cfg), "--report", str(html))
    text = html.read_text()
    for name, phrase in CAPTIONS.items():
        assert phrase in text, name
    for run in pd.read_csv(out / "cd_table.csv")["run"]:
        assert f"force_{run}.png" in text and f"side_{run}.png" in text
        # the caption's Jinja names the run (a literal: <tt ...>run</tt> or <code>run</code>)
        assert re.search(rf"Force history of run <[^>]*>{run}<", text), run
    assert "cd_fr.png" in text and "Force histories" in text and "Side views" in text


def test_generic_cluster_executor_runs_the_same_rules(tiny_results, tmp_path):
    """Reduce a finished run again through the cluster-generic executor: its
    summary and the table, the jobs a cluster runs besides LIGGGHTS (one run is
    enough to take every rule's path; the three would only repeat it)."""
    out, cfg = tiny_results
    summary = sorted((out / "runs").glob("*/summary.json"))[0]
    before = json.loads(summary.read_text())
    summary.unlink()
    (out / "cd_table.csv").unlink()
    # the submit script's job logs go to the temporary results, not the checkout's results/
    env = {**os.environ, "SNAKEMAKE_LOCAL_CLUSTER_LOGS": str(out / "logs" / "cluster")}
    text = snakemake("--profile", "workflow/profiles/local-cluster", "--configfile", str(cfg),
                     "--config", f"results={out}", "ranks=2", env=env)
    assert "summarize_run" in text
    assert json.loads(summary.read_text())["Cd"] == before["Cd"]      # the same reduction, run elsewhere
    assert len(pd.read_csv(out / "cd_table.csv")) == 3
    assert list((out / "logs" / "cluster").glob("snakejob.*.out"))
    # Snakemake's own job lines (--config results=... in each job script) executed nothing either
    assert not list(out.parent.parent.rglob("PWNED*")) and not list(ROOT.glob("PWNED*"))
