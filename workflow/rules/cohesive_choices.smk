# The cohesive runs' open choices, measured (config/cohesive_choices.yaml, or
# --config cohesive_choices_config=FILE; docs/cohesive_choices.md): each choice
# one setting changed against the atlas' cohesive runs at a few points, its
# runs done by the sweep's rules (sample, scene_run, summarize_run) under the
# ids choice_<name>_*, each paired by seed with the atlas' run of the same point
# (its committed record: the default). Each finished run recorded under
# data/cohesive_choices/runs/ (committed); the table built from the records only.
#   snakemake --cores 2 cohesive_choices           (make cohesive-choices)
#   snakemake --cores 2 cohesive_choices_batch --config 'cohesive_choices_select={"choices": ["tangential_k1"]}'
# A run whose committed record has the current key is not run again.
from pipeline import atlas_study as _catlas_study
from pipeline import choice_study as _cstudy

_CSCHEMAS = os.path.join(workflow.basedir, "workflow", "schemas")
# the atlas' runs are the choices' defaults: the same study the atlas' rules read (cached)
_CATLAS = _catlas_study.load(config["atlas_config"], _CSCHEMAS)
CHOICES = _cstudy.load(config["cohesive_choices_config"], _CATLAS, _CSCHEMAS)
CCONFIG_FILE = CHOICES.config_file
CPUB = CHOICES.publish_dir
CREC = CHOICES.records_dir
CPAIRS = [list(p) for p in CHOICES.pairs]
CHOICE_IDS = CHOICES.ids
SAMPLES.update(CHOICES.samples)
RUNS.update(CHOICES.runs)
_CATLAS_REC = _CATLAS.records_dir


def _cchecked(paths):
    """``paths``, or the choices' config error when there is one (raised when a choices target is asked)."""
    if CHOICES.error:
        raise ValueError(CHOICES.error)
    return paths

CKEYS, CTODO, CTODO_RE = runs_to_record(CHOICE_IDS, CREC, "cohesive_choices_force")


def _cselected():
    """The runs of the batch ``cohesive_choices_select`` names (all when it names none)."""
    sel = config.get("cohesive_choices_select") or {}
    names, alphas = sel.get("choices") or [], [float(a) for a in sel.get("alpha_c") or []]
    methods = sel.get("methods") or []
    known = CHOICES.known_choices()
    unknown = sorted(set(names) - set(known))
    if unknown:
        raise ValueError(f"cohesive_choices_select.choices: {unknown} not in {CCONFIG_FILE} "
                         f"(choices: {', '.join(known)})")
    return [rid for rid in CHOICE_IDS
            if (not names or RUNS[rid]["choice"] in names)
            and (not methods or RUNS[rid]["scene"] in methods)
            and (not alphas or any(abs(RUNS[rid]["alpha_c"] - a) < 1e-12 for a in alphas))]



localrules: choice_record, cohesive_choices_build, cohesive_choices, cohesive_choices_batch


rule choice_record:
    input:
        summary=f"{RESULTS}/runs/{{run}}/summary.json",
        stale=stale_key,        # a committed record with another key is made again
    output:
        f"{CREC}/{{run}}.json",
    wildcard_constraints:
        run=CTODO_RE,
    params:
        spec=record_spec,
        key=lambda w: CKEYS[w.run],
        sample_prov=lambda w: f"{RESULTS}/samples/{RUNS[w.run]['sample']}/provenance.json",
    # a finished run's reduction and record first: a session that stops loses no finished run
    priority: 10
    log:
        f"{RESULTS}/logs/choice_record_{{run}}.log",
    shell:
        "{PY:q} workflow/scripts/atlas.py record {input.summary:q} {output:q} --spec {params.spec:q} "
        "--key {params.key:q} --sample-provenance {params.sample_prov:q} > {log:q} 2>&1"


rule cohesive_choices_build:
    input:
        choices=lambda w: _cchecked([f"{CREC}/{r}.json" for r in CHOICE_IDS]),
        # the atlas' committed records of the defaults (how well they reproduce)
        atlas=lambda w: _cchecked(sorted({f"{_CATLAS_REC}/{d}.json" for _, d, _ in CPAIRS if d.startswith("atlas_")})),
    output:
        table=f"{CPUB}/cohesive_choices.csv",
        summary=f"{CPUB}/cohesive_choices/summary.md",
        manifest=f"{CPUB}/cohesive_choices/manifest.json",   # written beside the summary
    params:
        pairs=as_json(CPAIRS),
    log:
        f"{RESULTS}/logs/cohesive_choices_build.log",
    shell:
        "{PY:q} workflow/scripts/cohesive_choices.py build {output.table:q} {output.summary:q} "
        "{input.choices:q} {input.atlas:q} --pairs {params.pairs:q} --config {CCONFIG_FILE:q} > {log:q} 2>&1"


rule cohesive_choices:
    input:
        rules.cohesive_choices_build.output,


# a batch: only the records of the selected runs (the table waits for all)
rule cohesive_choices_batch:
    input:
        lambda w: _cchecked([f"{CREC}/{r}.json" for r in _cselected()]),
