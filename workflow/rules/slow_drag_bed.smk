# How much the slow drag's bed matters (config/slow_drag_bed.yaml, or --config
# slow_drag_bed_config=FILE): the atlas' slow drag at several bed depths (each bed
# a deposit of its own grain count), dry and cohesive. Runs done by the sweep's
# rules under the ids bed_<bed>_*, each finished run recorded under
# data/slow_drag/bed/runs/ (committed, the atlas' record format); the reference
# bed's runs are the atlas' own records (checked to have the same key); the
# products (data/slow_drag_bed.csv, data/slow_drag/bed.png) built from records only.
#   snakemake --cores 2 slow_drag_bed            (make slow-drag-bed)
from pipeline import bed_study as _bed_study

# read strictly, checked and expanded once (pipeline/bed_study.py)
SBSTUDY = _bed_study.load(config["slow_drag_bed_config"], os.path.join(workflow.basedir, "workflow", "schemas"))
SBCONFIG_FILE = SBSTUDY.config_file
SBPUB = SBSTUDY.publish_dir
SBREC = SBSTUDY.records_dir
SAMPLES.update(SBSTUDY.samples)
RUNS.update(SBSTUDY.runs)
SBED_IDS, SBREF, SBERROR = SBSTUDY.ids, SBSTUDY.reference, SBSTUDY.error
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
        table=f"{SBPUB}/slow_drag_bed.csv",
        png=f"{SBPUB}/slow_drag/bed.png",
        svg=f"{SBPUB}/slow_drag/bed.svg",
        summary=f"{SBPUB}/slow_drag/bed.md",
        manifest=f"{SBPUB}/slow_drag/bed/manifest.json",
    log:
        f"{RESULTS}/logs/slow_drag_bed_build.log",
    shell:
        "{PY:q} workflow/scripts/slow_drag_bed.py {SBPUB:q} {input.records:q} {input.reference:q} "
        "> {log:q} 2>&1"


rule slow_drag_bed:
    input:
        rules.slow_drag_bed_build.output,
