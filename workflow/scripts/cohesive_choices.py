#!/usr/bin/env python3
"""The cohesive choices' table from the committed run records
(workflow/rules/cohesive_choices.smk), over postproc.choice_effects.

    cohesive_choices.py build OUT.csv SUMMARY.md RECORD.json ... --pairs JSON --config FILE

Writes OUT.csv (one row per choice x method x Fr x alpha_c: the paired change
of Cd with its noise, the seed scatter, the cost) and SUMMARY.md (the table,
and per point the largest change of the open choices).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml

from pipeline.choice_sweep import DEFAULT_CHOICE
from pipeline import atlas_runs as R
from postproc import data_manifest
from postproc import choice_effects as E
from postproc.file_writes import replacing
from postproc.tables import markdown_table


def cmd_build(a) -> int:
    pairs = [tuple(p) for p in json.loads(a.pairs)]
    choices = [DEFAULT_CHOICE] + yaml.safe_load(Path(a.config).read_text())["choices"]
    table = E.choice_table(R.load_records(a.records), pairs, choices)
    a.table.parent.mkdir(parents=True, exist_ok=True)
    with replacing(a.table) as tmp:
        table.to_csv(tmp, index=False)
    a.summary.parent.mkdir(parents=True, exist_ok=True)
    data_manifest.write(a.summary.parent / data_manifest.MANIFEST_NAME, [a.table],
                        made_by="cohesive_choices_build (make cohesive-choices)", commit=R.git_commit())
    shown = table.assign(rel_change_pct=100 * table["rel_change"], noise_pct=100 * table["rel_change_sem"],
                         own_change_pct=100 * table["own_change"], own_noise_pct=100 * table["own_change_sem"],
                         default_sd_pct=100 * table["Cd_default_sd"] / table["Cd_default"])
    largest = E.largest_changes(table)
    largest = largest.assign(change_pct=100 * largest["rel_change"], noise_pct=100 * largest["rel_change_sem"],
                             seed_scatter_pct=100 * largest["seed_scatter_rel"])
    runs = sum(int(n) for n in table["n_seeds"])
    lines = ["# The cohesive runs' open choices (cohesive_choices.csv)", "",
             f"Built from {runs} runs by `snakemake cohesive_choices` (config {a.config}). Each choice's run is "
             "paired by seed with the default rerun by this checkout (the same deposit, plugin and code); the "
             "row `default` is that rerun against the atlas' committed record (an older plugin possibly: how well "
             "the atlas reproduces). Change = mean over the seeds of Cd_choice / Cd_default - 1; noise = its "
             "standard error; own change = against the choice's control where it has one (the control changes "
             "only what the choice also needs changed), else the change; default sd = the default's "
             "between-seed sd over its mean; steps ratio = the "
             "choice's time steps over the default's (the cost whatever the machine, at one grain count); cost "
             "ratio = their wall times' (the defaults may have run on another machine or under another load). `open`: a choice the "
             "reference leaves open (counted in the atlas' model-choice band); the others are the defaults' "
             "rerun, a control, the study's own stiffness divisor and the time step.", "",
             "## Each choice", "",
             markdown_table(shown, ["choice", "open", "method", "Fr", "alpha_c", "n_seeds", "Cd_default",
                                    "Cd_choice", "rel_change_pct", "noise_pct", "control", "own_change_pct",
                                    "own_noise_pct", "default_sd_pct", "steps_ratio", "cost_ratio"],
                            floatfmt=".3g"), "",
             "## The largest open choice per point (the model-choice band)", "",
             markdown_table(largest, ["method", "Fr", "alpha_c", "choice", "change_pct", "noise_pct",
                                      "seed_scatter_pct", "n_choices"], floatfmt=".3g"), "",
             "## The choices", ""]
    lines += [f"- `{c['name']}` ({'open' if c['open'] else 'reported'}; {', '.join(c['methods'])}): {c['what']}"
              for c in choices]
    a.summary.parent.mkdir(parents=True, exist_ok=True)
    with replacing(a.summary) as tmp:
        Path(tmp).write_text("\n".join(lines) + "\n")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="the table and its summary")
    b.add_argument("table", type=Path)
    b.add_argument("summary", type=Path)
    b.add_argument("records", nargs="+", type=Path)
    b.add_argument("--pairs", required=True, help="JSON [[choice, default run, choice run], ...]")
    b.add_argument("--config", required=True, help="config/cohesive_choices.yaml (its choices: name, open, what, methods)")
    a = p.parse_args(argv)
    return cmd_build(a)


if __name__ == "__main__":
    raise SystemExit(main())
