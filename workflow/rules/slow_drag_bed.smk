# How much the slow drag's bed matters (config/slow_drag_bed.yaml, or --config
# slow_drag_bed_config=FILE): the atlas' slow drag at several bed depths (each bed
# a deposit of its own grain count), dry and cohesive. Runs done by the sweep's
# rules under the ids bed_<bed>_*, each finished run recorded under
# data/slow_drag/bed/runs/ (committed, the atlas' record format); the reference
# bed's runs are the atlas' own records (checked to have the same key); the
# products (data/slow_drag_bed.csv, data/slow_drag/bed.png) built from records only.
#   snakemake --cores 2 slow_drag_bed            (make slow-drag-bed)
from snakemake.utils import validate as _bvalidate

SBCONFIG_FILE = config["slow_drag_bed_config"]
SBCONF = config_yaml.load(SBCONFIG_FILE, "target config")  # strict: file and line of a YAML mistake
param_check.check_keys(SBCONF, os.path.join(workflow.basedir, CONFIG_SCHEMA), SBCONFIG_FILE)
_bvalidate(SBCONF, "../schemas/config.schema.yaml")
_bvalidate(SBCONF["slow_drag_bed"], "../schemas/slow_drag_bed.schema.yaml")
param_check.check_config(SBCONF, SBCONFIG_FILE)
check_postproc(SBCONF.get("reduction", {}).get("postproc", {}))
SB = SBCONF["slow_drag_bed"]
config_paths.check_output_dirs({"slow_drag_bed.publish": SB["publish"]}, SBCONFIG_FILE, writable=False)
SBREC = f"{SB['publish']}/slow_drag/bed/runs"
SBREDUCTION = SBCONF.get("reduction", {}).get("postproc", {})


def _bexpand():
    """(run ids to record, {reference run: atlas record}, error or None): every bed's
    runs registered as bed_<bed>_<run>; the reference bed's taken from the atlas'
    records, each checked to have this sweep's key (else the error says why)."""
    from pipeline.record_keys import committed_key, record_key
    names = [b["name"] for b in SB["beds"]]
    if len(set(names)) != len(names) or SB["reference_bed"] not in names:
        return [], {}, (f"{SBCONFIG_FILE}: slow_drag_bed.beds: names must be unique and include "
                        f"reference_bed {SB['reference_bed']!r} (names: {', '.join(names)})")
    ids, ref, problems = [], {}, []
    for bed in SB["beds"]:
        cfg = sweep.deep_merge(SBCONF, {"samples": {"slow_drag": {"sample": {"n_grains": int(bed["n_grains"])}}}})
        samples, runs = sweep.expand(cfg)
        param_check.check_sweep(cfg, samples, runs, f"{SBCONFIG_FILE} bed {bed['name']}")
        if bed["name"] == SB["reference_bed"]:
            for rid, r in runs.items():
                path = f"{SB['atlas_records']}/atlas_{rid}.json"
                key = record_key(r, samples[r["sample"]], r.get("reduction", SBREDUCTION))
                if committed_key(path) != key:
                    problems.append(f"atlas_{rid}")
                ref[rid] = path
            continue
        pre = f"bed_{bed['name']}_"
        for sid, s in samples.items():
            SAMPLES[pre + sid] = s
        for rid, r in runs.items():
            RUNS[pre + rid] = dict(r, sample=pre + r["sample"], reduction=r.get("reduction", SBREDUCTION))
            ids.append(pre + rid)
    err = None
    if problems:
        err = (f"{SBCONFIG_FILE}: the reference bed's runs must be the atlas' (its records under "
               f"{SB['atlas_records']} with this sweep's key): {', '.join(problems)} missing or of "
               "another setting (make atlas, or give the bed study the atlas' settings)")
    return sorted(ids), ref, err


SBED_IDS, SBREF, SBERROR = _bexpand()
SBKEYS, SBTODO, SBTODO_RE = runs_to_record(SBED_IDS, SBREC, "slow_drag_bed_force")

localrules: slow_drag_bed_record, slow_drag_bed_build, slow_drag_bed


rule slow_drag_bed_record:
    input:
        summary=f"{RESULTS}/runs/{{run}}/summary.json",
        stale=stale_key,        # a committed record with another key is made again
    output:
        f"{SBREC}/{{run}}.json",
    wildcard_constraints:
        run=SBTODO_RE,
    params:
        spec=record_spec,
        key=lambda w: SBKEYS[w.run],
        sample_prov=lambda w: f"{RESULTS}/samples/{RUNS[w.run]['sample']}/provenance.json",
    priority: 10
    log:
        f"{RESULTS}/logs/slow_drag_bed_record_{{run}}.log",
    shell:
        "{PY:q} workflow/scripts/atlas.py record {input.summary:q} {output:q} --spec {params.spec:q} "
        "--key {params.key:q} --sample-provenance {params.sample_prov:q} > {log:q} 2>&1"


def _bref(w=None):
    if SBERROR:
        raise ValueError(SBERROR)
    return sorted(SBREF.values())


rule slow_drag_bed_build:
    input:
        records=[f"{SBREC}/{r}.json" for r in SBED_IDS],
        reference=_bref,
    output:
        table=f"{SB['publish']}/slow_drag_bed.csv",
        png=f"{SB['publish']}/slow_drag/bed.png",
        svg=f"{SB['publish']}/slow_drag/bed.svg",
        summary=f"{SB['publish']}/slow_drag/bed.md",
        manifest=f"{SB['publish']}/slow_drag/bed/manifest.json",
    log:
        f"{RESULTS}/logs/slow_drag_bed_build.log",
    shell:
        "{PY:q} workflow/scripts/slow_drag_bed.py {SB[publish]} {input.records:q} {input.reference:q} "
        "> {log:q} 2>&1"


rule slow_drag_bed:
    input:
        rules.slow_drag_bed_build.output,
