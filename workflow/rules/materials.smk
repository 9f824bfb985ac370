# The study's material studies (config/materials.yaml, or --config
# materials_config=FILE): normal stiffness, restitution, grain-obstacle friction,
# grain density and mean radius, one at a time around the cannon's reference set.
# Runs done by the sweep's rules (sample, scene_run, summarize_run) under the ids
# mat_* (pipeline/material_sweep.py); each finished run recorded under
# data/materials/runs/ (committed, the atlas' record format); the products
# (data/cd_materials.csv, data/materials/) built from the records only.
#   snakemake --cores 2 materials                   (make materials)
#   snakemake --cores 2 materials_batch --config 'materials_select={"studies": ["e_n"]}'
# A run whose committed record has the current key is not run again.
from pipeline import material_studies as _material_studies

# read strictly, checked and expanded once (pipeline/material_studies.py)
MSTUDY = _material_studies.load(config["materials_config"], os.path.join(workflow.basedir, "workflow", "schemas"))
MCONFIG_FILE = MSTUDY.config_file
MPUB = MSTUDY.publish_dir
MREC = MSTUDY.records_dir
MSTUDIES = list(MSTUDY.studies)
SAMPLES.update(MSTUDY.samples)
RUNS.update(MSTUDY.runs)
MAT_IDS = MSTUDY.ids

MKEYS, MTODO, MTODO_RE = runs_to_record(MAT_IDS, MREC, "materials_force")


def _mselected():
    """The runs of the batch ``materials_select`` names (all when it names none)."""
    return MSTUDY.selected(config.get("materials_select"))


localrules: materials_record, materials_build, materials, materials_batch


rule materials_record:
    input:
        summary=f"{RESULTS}/runs/{{run}}/summary.json",
        stale=stale_key,        # a committed record with another key is made again
    output:
        f"{MREC}/{{run}}.json",
    wildcard_constraints:
        run=MTODO_RE,
    params:
        spec=record_spec,
        key=lambda w: MKEYS[w.run],
        sample_prov=lambda w: f"{RESULTS}/samples/{RUNS[w.run]['sample']}/provenance.json",
    # a finished run's reduction and record first: a session that stops loses no finished run
    priority: 10
    log:
        f"{RESULTS}/logs/materials_record_{{run}}.log",
    shell:
        "{PY:q} workflow/scripts/atlas.py record {input.summary:q} {output:q} --spec {params.spec:q} "
        "--key {params.key:q} --sample-provenance {params.sample_prov:q} > {log:q} 2>&1"


rule materials_build:
    input:
        [f"{MREC}/{r}.json" for r in MAT_IDS],
    output:
        table=f"{MPUB}/cd_materials.csv",
        summary=f"{MPUB}/materials/summary.md",
        manifest=f"{MPUB}/materials/manifest.json",
        plots=[f"{MPUB}/materials/cd_{st['name']}.png" for st in MSTUDIES],
    log:
        f"{RESULTS}/logs/materials_build.log",
    shell:
        "{PY:q} workflow/scripts/materials.py build {MPUB:q} {input:q} --config {MCONFIG_FILE:q} > {log:q} 2>&1"


rule materials:
    input:
        rules.materials_build.output,


# a batch: only the records of the selected runs (the products wait for all)
rule materials_batch:
    input:
        [f"{MREC}/{r}.json" for r in _mselected()],
