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
from snakemake.utils import validate as _pvalidate
from pipeline.sweep import study_members as _pstudy_members  # noqa: E402

PCONFIG_FILE = config["parametric_config"]
PCONF = config_yaml.load(PCONFIG_FILE, "target config")  # strict: file and line of a YAML mistake
param_check.check_keys(PCONF, os.path.join(workflow.basedir, CONFIG_SCHEMA), PCONFIG_FILE)
_pvalidate(PCONF, "../schemas/config.schema.yaml")
_pvalidate(PCONF["parametric"], "../schemas/parametric.schema.yaml")
check_postproc(PCONF.get("reduction", {}).get("postproc", {}))
PPUB = PCONF["parametric"]["publish"]
config_paths.check_output_dirs({"parametric.publish": PPUB}, PCONFIG_FILE, writable=False)  # a name; written only by its target
PREC = f"{PPUB}/obstacles/runs"
PREDUCTION = PCONF.get("reduction", {}).get("postproc", {})
PSTUDIES = PCONF["parametric"]["studies"]
PMEMBERS = _pstudy_members(PSTUDIES)     # one name, one obstacle, across the studies
# every study's obstacles in one sweep: an obstacle in several studies is one set of runs;
# the config is checked as that sweep (its own sweep.obstacles is replaced)
_pcfg = dict(PCONF, sweep=dict(PCONF["sweep"], obstacles=[
    next(o for st in PSTUDIES for o in st["obstacles"] if o["name"] == n) for n in PMEMBERS]))
param_check.check_config(_pcfg, PCONFIG_FILE)
_psamples, _pruns = sweep.expand(_pcfg)
param_check.check_sweep(_pcfg, _psamples, _pruns, PCONFIG_FILE)
# the studies' own ranks (config/parametric.yaml), whatever the sweep's
_pranks = int(PCONF["ranks"])
for _sid, _s in _psamples.items():
    SAMPLES["param_" + _sid] = dict(_s, ranks=_pranks)
PARAM_IDS = []
for _rid, _r in _pruns.items():
    RUNS["param_" + _rid] = dict(_r, sample="param_" + _r["sample"], reduction=_r.get("reduction", PREDUCTION),
                                 ranks=_pranks)
    PARAM_IDS.append("param_" + _rid)
# the shape ratios across Fr (parametric.across_Fr): the named obstacles at more cannon Fr,
# registered as the studies' runs (their ids carry the Fr)
_pacross = PCONF["parametric"].get("across_Fr")
if _pacross:
    _punknown = sorted(set(_pacross["obstacles"]) - set(PMEMBERS))
    if _punknown:
        raise ValueError(f"{PCONFIG_FILE}: parametric.across_Fr.obstacles {_punknown} are in no study "
                         f"(obstacles: {', '.join(sorted(PMEMBERS))})")
    _pcfg_fr = dict(_pcfg, sweep=dict(_pcfg["sweep"], Fr_by_method={"cannon": _pacross["Fr"]},
                                      alpha_c=_pacross["alpha_c"],
                                      obstacles=[o for o in _pcfg["sweep"]["obstacles"]
                                                 if o["name"] in _pacross["obstacles"]]))
    param_check.check_config(_pcfg_fr, PCONFIG_FILE)
    _fsamples, _fruns = sweep.expand(_pcfg_fr)
    param_check.check_sweep(_pcfg_fr, _fsamples, _fruns, PCONFIG_FILE + " (parametric.across_Fr)")
    for _sid, _s in _fsamples.items():
        SAMPLES.setdefault("param_" + _sid, dict(_s, ranks=_pranks))
    for _rid, _r in _fruns.items():
        if "param_" + _rid in RUNS:
            continue                     # the studies' own Fr, listed again: one run
        RUNS["param_" + _rid] = dict(_r, sample="param_" + _r["sample"], reduction=_r.get("reduction", PREDUCTION),
                                     ranks=_pranks)
        PARAM_IDS.append("param_" + _rid)
PARAM_IDS.sort()

PKEYS, PTODO, PTODO_RE = runs_to_record(PARAM_IDS, PREC, "parametric_force")


def _pselected():
    """The runs of the batch ``parametric_select`` names (all when it names none)."""
    sel = config.get("parametric_select") or {}
    studies, alphas = sel.get("studies") or [], [float(a) for a in sel.get("alpha_c") or []]
    frs = [float(f) for f in sel.get("Fr") or []]
    unknown = sorted(set(studies) - {st["name"] for st in PSTUDIES})
    if unknown:
        raise ValueError(f"parametric_select.studies: {unknown} not in {PCONFIG_FILE} "
                         f"(studies: {', '.join(st['name'] for st in PSTUDIES)})")
    out = []
    for rid in PARAM_IDS:
        r = RUNS[rid]
        if studies and not set(PMEMBERS[r["obstacle"]]) & set(studies):
            continue
        if alphas and not any(abs(r["alpha_c"] - a) < 1e-12 for a in alphas):
            continue
        if frs and not any(abs(r["Fr"] - f) < 1e-12 for f in frs):
            continue
        out.append(rid)
    return out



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
