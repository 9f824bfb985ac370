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
from snakemake.utils import validate as _cvalidate
from pipeline import choice_sweep as _csweep  # noqa: E402

CCONFIG_FILE = config["cohesive_choices_config"]
CCONF = config_yaml.load(CCONFIG_FILE, "target config")  # strict: file and line of a YAML mistake
_cvalidate(CCONF, "../schemas/cohesive_choices.schema.yaml")
CPUB = CCONF["publish"]
config_paths.check_output_dirs({"publish": CPUB}, CCONFIG_FILE, writable=False)  # a name; written only by its target
CREC = f"{CPUB}/cohesive_choices/runs"


def _cexpand():
    """(samples, runs, pairs) of the choices, checked: the base is the atlas' config, every
    choice's runs pass the scenes' checks and every default is an atlas run."""
    if os.path.abspath(CCONF["base_config"]) != os.path.abspath(ACONFIG_FILE):
        raise ValueError(f"{CCONFIG_FILE}: base_config {CCONF['base_config']} is not the atlas' config "
                         f"{ACONFIG_FILE}: the defaults are the atlas' runs (give both configs the same file)")
    # a choice's sweep keys are the sweep's own (a misspelt or renamed one is refused, never ignored)
    for _c in CCONF["choices"]:
        param_check.check_keys({"sweep": _c.get("sweep") or {}}, os.path.join(workflow.basedir, CONFIG_SCHEMA),
                               f"{CCONFIG_FILE} choices[{_c['name']}]")
    samples, runs, configs = _csweep.expand_choices(ACONF, CCONF, base_prefix="atlas_")
    # each choice's runs through the scenes' own checks (check_sweep checks the config's keys first)
    for name, (cfg, c_samples, c_runs) in configs.items():
        param_check.check_sweep(cfg, c_samples, c_runs, f"{CCONFIG_FILE} choice {name}")
    pairs = [[runs[r]["choice"], runs[r]["default_run"], r] for r in sorted(runs)]
    missing = sorted({d for _, d, _ in pairs if d.startswith("atlas_")} - set(ATLAS_IDS))
    if missing:
        raise ValueError(f"{CCONFIG_FILE}: default runs not in the atlas ({ACONFIG_FILE}): {missing}")
    return samples, runs, pairs


# A config that does not fit the atlas' (another atlas_config, say) stops only the
# choices' targets, with its message, not every other target of the workflow.
try:
    _csamples, _cruns, CPAIRS = _cexpand()
    CERROR = None
except ValueError as _e:
    _csamples, _cruns, CPAIRS, CERROR = {}, {}, [], str(_e)
for _sid, _s in _csamples.items():
    SAMPLES[_sid] = _s
CHOICE_IDS = sorted(_cruns)
for _rid, _r in _cruns.items():
    RUNS[_rid] = dict(_r, reduction=_r.get("reduction", AREDUCTION))


def _cchecked(paths):
    """``paths``, or the choices' config error when there is one (raised when a choices target is asked)."""
    if CERROR:
        raise ValueError(CERROR)
    return paths

CKEYS, CTODO, CTODO_RE = runs_to_record(CHOICE_IDS, CREC, "cohesive_choices_force")


def _cselected():
    """The runs of the batch ``cohesive_choices_select`` names (all when it names none)."""
    sel = config.get("cohesive_choices_select") or {}
    names, alphas = sel.get("choices") or [], [float(a) for a in sel.get("alpha_c") or []]
    methods = sel.get("methods") or []
    known = [_csweep.DEFAULT_CHOICE["name"]] + [c["name"] for c in CCONF["choices"]]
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
        atlas=lambda w: _cchecked(sorted({f"{AREC}/{d}.json" for _, d, _ in CPAIRS if d.startswith("atlas_")})),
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
