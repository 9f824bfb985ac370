# The obstacle's parametric studies (config/parametric.yaml, or --config
# parametric_config=FILE): width, h_o / h_e, wedge apex with two obstacle
# frictions, arc curvature and the experiments' screens, dry and cohesive, around
# the study's cannon reference set. Runs done by the sweep's rules (sample,
# scene_run, summarize_run) under the ids param_*; each finished run recorded
# under data/obstacles/runs/ (committed, the atlas' record format); the products
# (data/cd_obstacles.csv, data/obstacles/) built from the records only.
#   snakemake --cores 2 parametric                  (make parametric)
#   snakemake --cores 2 parametric_batch --config 'parametric_select={"alpha_c": [0.0]}'
#   snakemake --cores 2 parametric_batch --config 'parametric_select={"Fr": [2.5, 7.2]}'   (the ratios across Fr)
# A run whose committed record has the current key is not run again.
from pipeline import obstacle_studies as _obstacle_studies

# read strictly, checked and expanded once (pipeline/obstacle_studies.py)
PSTUDY = _obstacle_studies.load(config["parametric_config"], os.path.join(workflow.basedir, "workflow", "schemas"))
PCONFIG_FILE = PSTUDY.config_file
PCONF = PSTUDY.conf
PPUB = PSTUDY.publish_dir
PREC = PSTUDY.records_dir
PSTUDIES = list(PSTUDY.studies)
SAMPLES.update(PSTUDY.samples)
RUNS.update(PSTUDY.runs)
PARAM_IDS = list(PSTUDY.ids)

PKEYS, PTODO, PTODO_RE = runs_to_record(PARAM_IDS, PREC, "parametric_force")


def _pselected():
    """The runs of the batch ``parametric_select`` names (all when it names none)."""
    return PSTUDY.selected(config.get("parametric_select"))



localrules: parametric_record, parametric_build, parametric, parametric_batch


rule parametric_record:
    input:
        summary=f"{RESULTS}/runs/{{run}}/summary.json",
        stale=stale_key,        # a committed record with another key is made again
    output:
        f"{PREC}/{{run}}.json",
    wildcard_constraints:
        run=PTODO_RE,
    params:
        spec=record_spec,
        key=lambda w: PKEYS[w.run],
        sample_prov=lambda w: f"{RESULTS}/samples/{RUNS[w.run]['sample']}/provenance.json",
    # a finished run's reduction and record first: a session that stops loses no finished run
    priority: 10
    log:
        f"{RESULTS}/logs/parametric_record_{{run}}.log",
    shell:
        "{PY:q} workflow/scripts/atlas.py record {input.summary:q} {output:q} --spec {params.spec:q} "
        "--key {params.key:q} --sample-provenance {params.sample_prov:q} > {log:q} 2>&1"


rule parametric_build:
    input:
        [f"{PREC}/{r}.json" for r in PARAM_IDS],
    output:
        table=f"{PPUB}/cd_obstacles.csv",
        summary=f"{PPUB}/obstacles/summary.md",
        screens=f"{PPUB}/obstacles/screens_vs_experiments.csv",
        width=f"{PPUB}/obstacles/width_scaling.csv",
        ratios=f"{PPUB}/obstacles/ratio_vs_Fr.csv",
        manifest=f"{PPUB}/obstacles/manifest.json",
        plots=[f"{PPUB}/obstacles/cd_{st['name']}.png" for st in PSTUDIES],
    params:
        # the lab's screens, when the reference digest is there (a clone without it: no comparison)
        experiments=lambda w: (["--experiments", _pexp] if os.path.isfile(_pexp := os.path.join(
            PCONF["parametric"]["reference"], "experiments_force.csv")) else []),
    log:
        f"{RESULTS}/logs/parametric_build.log",
    shell:
        "{PY:q} workflow/scripts/parametric.py build {PPUB:q} {input:q} --config {PCONFIG_FILE:q} "
        "{params.experiments:q} > {log:q} 2>&1"


rule parametric:
    input:
        rules.parametric_build.output,


# a batch: only the records of the selected runs (the products wait for all)
rule parametric_batch:
    input:
        [f"{PREC}/{r}.json" for r in _pselected()],
