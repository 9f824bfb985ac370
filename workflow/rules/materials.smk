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
from snakemake.utils import validate as _mvalidate
from pipeline import material_sweep as _msweep  # noqa: E402
from decks.params import ParameterError as _MParameterError  # noqa: E402

MCONFIG_FILE = config["materials_config"]
MCONF = config_yaml.load(MCONFIG_FILE, "target config")  # strict: file and line of a YAML mistake
param_check.check_keys(MCONF, os.path.join(workflow.basedir, CONFIG_SCHEMA), MCONFIG_FILE)
_mvalidate(MCONF, "../schemas/config.schema.yaml")
_mvalidate(MCONF["materials"], "../schemas/materials.schema.yaml")
check_postproc(MCONF.get("reduction", {}).get("postproc", {}))
MPUB = MCONF["materials"]["publish"]
config_paths.check_output_dirs({"materials.publish": MPUB}, MCONFIG_FILE, writable=False)  # a name; written only by its target
MREC = f"{MPUB}/materials/runs"
MREDUCTION = MCONF.get("reduction", {}).get("postproc", {})
MSTUDIES = MCONF["materials"]["studies"]
param_check.check_config(MCONF, MCONFIG_FILE)
try:
    _msamples, _mruns, MMEMBERS = _msweep.expand_materials(MCONF, MSTUDIES)
except _MParameterError as _e:
    raise ValueError(f"{MCONFIG_FILE}: {_e}") from None
# every run through the scenes' own checks (a radius the obstacle or flume cannot take, ...)
param_check.check_sweep(MCONF, _msamples, _mruns, MCONFIG_FILE)
_mranks = int(MCONF["ranks"])
for _sid, _s in _msamples.items():
    SAMPLES[_sid] = dict(_s, ranks=_mranks)
for _rid, _r in _mruns.items():
    RUNS[_rid] = dict(_r, reduction=_r.get("reduction", MREDUCTION), ranks=_mranks)
MAT_IDS = sorted(_mruns)

MKEYS, MTODO, MTODO_RE = runs_to_record(MAT_IDS, MREC, "materials_force")


def _mselected():
    """The runs of the batch ``materials_select`` names (all when it names none)."""
    sel = config.get("materials_select") or {}
    studies = sel.get("studies") or []
    unknown = sorted(set(studies) - {st["name"] for st in MSTUDIES})
    if unknown:
        raise ValueError(f"materials_select.studies: {unknown} not in {MCONFIG_FILE} "
                         f"(studies: {', '.join(st['name'] for st in MSTUDIES)})")
    return _msweep.selected(_mruns, MMEMBERS, studies, sel.get("alpha_c"))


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
