#!/usr/bin/env python3
"""The atlas' command lines (workflow/rules/atlas.smk), over postproc.atlas
and pipeline.atlas_runs.

    atlas.py record SUMMARY.json OUT.json --spec JSON --key KEY [--sample-provenance P]
    atlas.py build OUT_DIR RECORD.json ... --ranges JSON [--choices data/cohesive_choices.csv]
    atlas.py trims OUT.csv RECORD.json ... --pairs JSON --tolerance 0.05
    atlas.py summary OUT.md --atlas-dir DIR --records RECORD.json ... --trims CSV --config FILE
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

from postproc import atlas as A
from pipeline import atlas_runs as R
from postproc import data_manifest
from postproc.file_writes import write_text_atomic
from postproc.tables import markdown_table




def cmd_record(a) -> int:
    summary = json.loads(a.summary.read_text())
    spec = json.loads(a.spec)
    sprov = json.loads(a.sample_provenance.read_text()) if a.sample_provenance and a.sample_provenance.exists() else {}
    rec = R.run_record(summary, spec["run"], spec, a.key, sprov, R.git_commit())
    if rec["Cd"] is None:
        raise SystemExit(f"{a.summary}: no Cd (no force plateau): the run is not recorded")
    a.out.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(a.out, json.dumps(rec, indent=1, sort_keys=True) + "\n")   # never half a record
    return 0


def with_choices_band(atlas: pd.DataFrame, choices: Path | None) -> pd.DataFrame:
    """The atlas with its model-choice band columns (model_band_rel,
    model_band_choice, model_band_rule) from the cohesive choices table when it
    exists; else the atlas as it is (a note on stderr when it was named)."""
    if choices is None:
        return atlas
    if not choices.is_file():
        print(f"note: {choices} not found: cd_atlas.csv has no model-choice band columns "
              "(snakemake cohesive_choices makes it)", file=sys.stderr)
        return atlas
    return A.with_model_band(atlas, A.band_table(pd.read_csv(choices)))


def cmd_build(a) -> int:
    records = R.load_records(a.records)
    runs = R.atlas_frame(records)
    ranges = json.loads(a.ranges)
    out = a.out_dir
    (out / "atlas").mkdir(parents=True, exist_ok=True)
    runs, withheld = R.withhold(runs, json.loads(a.withhold))
    withheld.to_csv(out / "atlas" / "withheld.csv", index=False)
    atlas = A.flag_short_plateaus(A.aggregate(runs), a.dt_s)
    check = A.interpolation_check(runs, ranges)
    fits = A.with_alpha_interpolation_error(A.fit_atlas(runs, ranges), check)
    with_choices_band(atlas, a.choices).to_csv(out / "cd_atlas.csv", index=False)
    fits.to_csv(out / "cd_atlas_fits.csv", index=False)
    # the study's convention: Cd and Fr of the flow measured at D_c (the cannon's; cd --flow measured)
    A.fit_atlas(runs, ranges, flow="measured").to_csv(out / "cd_atlas_fits_measured.csv", index=False)
    check.to_csv(out / "atlas" / "interpolation_check.csv", index=False)
    A.loo_check(atlas).to_csv(out / "atlas" / "interpolant_check.csv", index=False)
    published = set(runs["run"])
    A.domain_table([r for r in records if r["run"] in published]).to_csv(out / "atlas" / "domain.csv", index=False)
    A.field_law_comparison(atlas).to_csv(out / "atlas" / "field_laws.csv", index=False)
    A.plot_atlas(atlas, fits, out / "cd_atlas.png", out / "cd_atlas.svg")
    # the published tables (the look-up reads the first six), with their checksums (postproc.data_manifest)
    data_manifest.write(out / "atlas" / data_manifest.MANIFEST_NAME,
                        [out / "cd_atlas.csv", out / "cd_atlas_fits.csv", out / "cd_atlas_fits_measured.csv",
                         out / "atlas" / "interpolation_check.csv",
                         out / "atlas" / "interpolant_check.csv",
                         out / "atlas" / "withheld.csv", out / "atlas" / "domain.csv",
                         out / "atlas" / "field_laws.csv"], made_by="atlas_build (make atlas)", commit=R.git_commit())
    return 0


def cmd_trims(a) -> int:
    recs = R.load_records(a.records)
    t = R.trim_table(recs, [tuple(p) for p in json.loads(a.pairs)], a.tolerance)
    t.to_csv(a.out, index=False)
    return 0


def cohesion_ratios(atlas: pd.DataFrame, ranges: list[dict]) -> pd.DataFrame:
    """Cd(alpha_c) / Cd(0) per Fr range: mean, min and max over the range's Fr."""
    rows = []
    dry = atlas[atlas["alpha_c"] == 0].set_index(["obstacle", "method", "Fr"])["Cd"]
    for rg in ranges:
        sub = atlas[(atlas["method"] == rg["method"]) & (atlas["Fr"] >= rg["Fr_lo"] - 1e-9)
                    & (atlas["Fr"] <= rg["Fr_hi"] + 1e-9) & (atlas["alpha_c"] > 0)]
        for (obst, alpha), g in sub.groupby(["obstacle", "alpha_c"]):
            ratio = [row.Cd / dry[(obst, row.method, row.Fr)] for row in g.itertuples()
                     if (obst, row.method, row.Fr) in dry.index]
            if ratio:
                rows.append({"obstacle": obst, "range": rg["name"], "alpha_c": alpha, "n_Fr": len(ratio),
                             "ratio_mean": sum(ratio) / len(ratio), "ratio_min": min(ratio),
                             "ratio_max": max(ratio)})
    return pd.DataFrame(rows)


def cmd_summary(a) -> int:
    import yaml
    cfg = yaml.safe_load(a.config.read_text())
    recs = R.load_records(a.records)
    atlas = pd.read_csv(a.atlas_dir / "cd_atlas.csv")
    fits = pd.read_csv(a.atlas_dir / "cd_atlas_fits.csv")
    interp = pd.read_csv(a.atlas_dir / "atlas" / "interpolation_check.csv")
    trims = pd.read_csv(a.trims)
    main_recs = [r for r in recs if not r["run"].startswith("atlasref_")]
    cost = R.cost_table(main_recs)
    # the check's runs on the atlas' own deposits (the untrimmed slow-drag bed) add no deposit
    ref_cost = R.cost_table([r for r in recs if r["run"].startswith("atlasref_")],
                            counted_samples=frozenset(r["sample"] for r in main_recs))
    ratios = cohesion_ratios(atlas, cfg["atlas"]["fit_ranges"])
    commits = sorted({r["commit"] for r in recs})
    e2e = R.end_to_end(recs)
    if e2e["wall_s"] is None:
        e2e_text = ("End to end: no record carries its run's time stamps (records made before they were "
                    "kept); `make atlas FORCE=1` from nothing gives them.")
    else:
        pauses = e2e["pauses"]
        pause_text = ("" if not pauses else
                      f" It holds {len(pauses)} pause{'s' if len(pauses) > 1 else ''} in which no run or deposit "
                      f"ran for more than {R.PAUSE_S:.0f} s (the sweep stopped and resumed: "
                      + "; ".join(f"{a} to {b}, {s:.0f} s" for a, b, s in pauses)
                      + f"); without them the sweep ran {e2e['running_s']:.0f} s ({e2e['running_s'] / 60:.1f} min).")
        e2e_text = (f"End to end: {e2e['wall_s']:.0f} s ({e2e['wall_s'] / 60:.1f} min) from the first start "
                    f"({e2e['first_start']}) to the last finish ({e2e['last_finish']}) of the "
                    f"{e2e['n_timed']} of {e2e['n']} records that carry time stamps"
                    + ("" if e2e["n_timed"] == e2e["n"] else
                       "; the others ran earlier, so this is the wall time of this batch only") + "."
                    + pause_text + " "
                    f"Of the running time: the LIGGGHTS runs {e2e['runs_wall_s']:.0f} s, their {e2e['n_deposits']} "
                    f"deposits {e2e['deposits_wall_s']:.0f} s, the rest (reductions, records, Snakemake between jobs; "
                    f"exact when one job ran at a time) {e2e['other_s']:.0f} s.")
    parts = [
        "# The atlas, as computed (written by `make atlas`; do not edit)", "",
        f"Runs: {len(atlas['runs'].str.split(';').explode())} atlas runs in {len(atlas)} points, "
        f"{sum(r['run'].startswith('atlasref_') for r in recs)} reference-size runs; "
        f"commits of the runs: {', '.join(commits)}.", "",
        "## Cost (wall time of the LIGGGHTS runs and their deposits, 2 MPI ranks each)", "",
        e2e_text, "",
        markdown_table(cost, floatfmt=".1f"), "",
        "Reference-size runs of the trim check:", "",
        markdown_table(ref_cost, floatfmt=".1f"), "",
        f"## Trims: the atlas setting against the reference size (tolerance {cfg['atlas']['tolerance_rel']:.0%} in Cd)", "",
        markdown_table(trims, floatfmt=".4g"), "",
        "## Fits Cd = a Fr^-b (per-seed points; 95 % intervals of a and b)", "",
        markdown_table(fits[["obstacle", "alpha_c", "range", "n", "a", "a_lo", "a_hi", "b", "b_lo", "b_hi",
                             "r2", "resid_sd_log"]], floatfmt=".4g"), "",
        "## Cohesion: Cd(alpha_c) / Cd(0) per range", "",
        markdown_table(ratios, floatfmt=".3f"), "",
        "## The look-up between computed points: the interpolant, left one out", "",
        "Each inner computed point predicted by the interpolant (PCHIP of ln Cd in ln Fr, then in "
        "alpha_c; postproc.atlas.interpolant) from the others (atlas/interpolant_check.csv); "
        "sd_loo_ln is the interpolation term of the look-up's interval. At a computed point "
        "the interpolant is that point's seed mean.", "",
        markdown_table(A.loo_summary(pd.read_csv(a.atlas_dir / "atlas" / "interpolant_check.csv")),
                       floatfmt=".4g"), "",
        "The power laws (the published summary) at the computed points they fit, |a Fr^-b / Cd - 1| "
        "over every alpha_c:", "",
        markdown_table(A.fit_misses(atlas, fits), floatfmt=".4g"), "",
        "## The power laws' alpha_c interpolation, left out and predicted from its neighbours", "",
        markdown_table(interp[["alpha_c", "alpha_below", "alpha_above", "method", "Fr", "Cd_computed",
                               "Cd_pred", "lo", "hi", "rel_err", "inside"]], floatfmt=".4g"), "",
        "## Beside the published field laws (atlas/field_laws.csv, point by point)", "",
        "Each law's Cd at the atlas' computed Fr inside the range it was fitted on (a design "
        "value at every Fr): the geometric mean and range of Cd / Cd_law over the points, and "
        "at how many the law lies within two seed standard deviations of the atlas' mean. The "
        "laws are of other materials, flows and obstacles (docs/transfer.md).", "",
        markdown_table(A.field_law_summary(pd.read_csv(a.atlas_dir / "atlas" / "field_laws.csv")),
                       floatfmt=".4g"), "",
    ]
    a.out.write_text("\n".join(parts))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("summary", type=Path)
    r.add_argument("out", type=Path)
    r.add_argument("--spec", required=True)
    r.add_argument("--key", required=True)
    r.add_argument("--sample-provenance", type=Path)
    b = sub.add_parser("build")
    b.add_argument("out_dir", type=Path)
    b.add_argument("records", nargs="+", type=Path)
    b.add_argument("--ranges", required=True)
    b.add_argument("--withhold", default="[]", help="JSON: atlas.withhold rules")
    b.add_argument("--dt-s", dest="dt_s", type=float, default=0.025,
                   help="the reduction's smoothing window (s): plateaus shorter than 3 of them are flagged")
    b.add_argument("--choices", type=Path, default=None,
                   help="the cohesive choices table (data/cohesive_choices.csv): when it exists, "
                        "cd_atlas.csv gets the model-choice band columns")
    t = sub.add_parser("trims")
    t.add_argument("out", type=Path)
    t.add_argument("records", nargs="+", type=Path)
    t.add_argument("--pairs", required=True)
    t.add_argument("--tolerance", type=float, default=0.05)
    s = sub.add_parser("summary")
    s.add_argument("out", type=Path)
    s.add_argument("--atlas-dir", type=Path, required=True)
    s.add_argument("--records", nargs="+", type=Path, required=True)
    s.add_argument("--trims", type=Path, required=True)
    s.add_argument("--config", type=Path, required=True)
    a = ap.parse_args(argv)
    return {"record": cmd_record, "build": cmd_build, "trims": cmd_trims, "summary": cmd_summary}[a.cmd](a)


if __name__ == "__main__":
    from postproc.errors import install_warning_format
    install_warning_format()
    raise SystemExit(main())
