#!/usr/bin/env python3
"""The material studies' products from their committed run records
(workflow/rules/materials.smk), over postproc.material_study.

    materials.py build OUT_DIR RECORD.json ... --config FILE

Writes OUT_DIR/cd_materials.csv, and under OUT_DIR/materials/: cd_<study>.png
(and .svg), summary.md, manifest.json.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from decks.material_parameters import PARAMETERS
from pipeline.material_sweep import expand_materials
from pipeline import atlas_runs as R
from postproc import data_manifest
from postproc import material_study as M
from postproc.file_writes import replacing
from postproc.tables import markdown_table


def cmd_build(a) -> int:
    conf = yaml.safe_load(Path(a.config).read_text())
    studies = conf["materials"]["studies"]
    _, _, members = expand_materials(conf, studies)
    records = R.load_records(a.records)
    runs = M.runs_frame(records, members, float(conf["materials"].get("flow_thickness_m", 0.04)))
    table = M.material_table(runs)
    out = Path(a.out_dir)
    sub = out / "materials"
    sub.mkdir(parents=True, exist_ok=True)
    with replacing(out / "cd_materials.csv") as tmp:
        table.to_csv(tmp, index=False)
    data_manifest.write(sub / data_manifest.MANIFEST_NAME, [out / "cd_materials.csv"],
                        made_by="materials_build (make materials)", commit=R.git_commit())
    lines = ["# The material studies (cd_materials.csv)", "",
             f"Built from {len(records)} run records by `snakemake materials` (config {a.config}); "
             "the cannon's reference set (r44), one material parameter at a time; Cd of the imposed flow, "
             "S_o = l_o min(h_o, h_e); +- is the sd of the seeds; the base's row is marked. "
             "What each parameter changes: pipeline/material_sweep.py, docs/decisions/0033-material-studies.md.", ""]
    cols = ["value", "alpha_c", "Fr", "n_seeds", "Cd", "Cd_sd", "pressure_Pa", "h_over_d", "l_o_over_d",
            "time_step_s", "grains_mean", "wall_time_s", "cost_vs_reference"]
    for st in studies:
        par = PARAMETERS[st["parameter"]]
        have = table[table["study"] == st["name"]]
        lines += [f"## {st['name']}: {st.get('note', par.what)}", "",
                  f"{par.name} ({par.unit}): {', '.join(f'{v:g}' for v in st['values'])}; Fr "
                  f"{', '.join(f'{v:g}' for v in st['Fr'])}, alpha_c {', '.join(f'{v:g}' for v in st['alpha_c'])}.",
                  ""]
        wanted = {rid for rid, ms in members.items() if any(m.study == st["name"] for m in ms)}
        done = wanted & set(runs["run"]) if len(runs) else set()
        if len(done) < len(wanted):
            lines += [f"Computed so far: {len(done)} of {len(wanted)} runs.", ""]
        # every study's plot is a declared output: empty until its runs are recorded
        M.plot_study(table, st, sub / f"cd_{st['name']}.png", sub / f"cd_{st['name']}.svg")
        if len(have):
            show = have.assign(value=[f"{v:g}" + (" (base)" if b else "") for v, b in
                                      zip(have["value"], have["is_reference"])])
            lines += [markdown_table(show, cols), "", f"![{st['name']}](cd_{st['name']}.png)", ""]
    lines += ["## Cost", ""] + (M.cost_lines(runs) if len(runs) else ["no run yet"]) + [""]
    with replacing(sub / "summary.md") as tmp:
        Path(tmp).write_text("\n".join(lines))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sp = ap.add_subparsers(dest="cmd", required=True)
    b = sp.add_parser("build")
    b.add_argument("out_dir", type=Path)
    b.add_argument("records", nargs="*", type=Path)
    b.add_argument("--config", required=True)
    b.set_defaults(fn=cmd_build)
    a = ap.parse_args(argv)
    return a.fn(a)


if __name__ == "__main__":
    raise SystemExit(main())
