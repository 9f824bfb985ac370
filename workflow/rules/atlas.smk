# The Cd(Fr, alpha_c) atlas: its own config (config/atlas.yaml, or
# --config atlas_config=FILE), its runs done by the sweep's rules (sample,
# scene_run, summarize_run) under the ids atlas_* (atlas setting) and
# atlasref_* (reference size, the trims' check), each finished run recorded
# under data/atlas/runs/ (committed), the products built from the records only.
#   snakemake --cores 2 atlas          (make atlas)
#   snakemake --cores 2 atlas --config atlas_force=true --forcerun sample scene_run   (rerun all)
# A run whose committed record has the current key (pipeline.atlas_runs.record_key:
# scene, overrides, deposit, reduction) is not run again: no rule can make its
# record (atlas_record's wildcard is limited to the runs still to do).
from snakemake.utils import validate as _avalidate

ACONFIG_FILE = config["atlas_config"]
ACONF = config_yaml.load(ACONFIG_FILE, "target config")  # strict: file and line of a YAML mistake
# checked as any sweep config (Snakefile, common.smk), before anything is expanded
param_check.check_keys(ACONF, os.path.join(workflow.basedir, CONFIG_SCHEMA), ACONFIG_FILE)
_avalidate(ACONF, "../schemas/config.schema.yaml")
_avalidate(ACONF["atlas"], "../schemas/atlas.schema.yaml")  # the atlas' own section
param_check.check_config(ACONF, ACONFIG_FILE)
check_postproc(ACONF.get("reduction", {}).get("postproc", {}))
APUB = ACONF["atlas"]["publish"]
config_paths.check_output_dirs({"atlas.publish": APUB}, ACONFIG_FILE, writable=False)  # a name; written only by its target
AREC = f"{APUB}/atlas/runs"
AREDUCTION = ACONF.get("reduction", {}).get("postproc", {})


def _aregister(cfg, prefix, shared_prefix=None):
    """The runs of ``cfg`` added to the sweep's RUNS / SAMPLES as prefix + id. A sample
    whose deposit is the one already registered as shared_prefix + id (same overrides:
    the slow drag's bed is not trimmed) is that deposit, not a second identical one."""
    samples, runs = sweep.expand(cfg)
    sample_ids = {}
    for sid, s in samples.items():
        if shared_prefix is not None and SAMPLES.get(shared_prefix + sid) == s:
            sample_ids[sid] = shared_prefix + sid
        else:
            sample_ids[sid] = prefix + sid
            SAMPLES[prefix + sid] = s
    ids = []
    for rid, r in runs.items():
        # the atlas' reduction, or a sweep.by_alpha_c entry's merged over it
        RUNS[prefix + rid] = dict(r, sample=sample_ids[r["sample"]], reduction=r.get("reduction", AREDUCTION))
        ids.append(prefix + rid)
    return sorted(ids), runs


ATLAS_IDS, _ARUNS = _aregister(ACONF, "atlas_")
_aref = ACONF["atlas"]["reference_size"]
_aref_cfg = sweep.deep_merge(ACONF, _aref.get("overrides", {}))
_aref_cfg["sweep"] = dict(ACONF["sweep"], **_aref["check"])
_aref_cfg["sweep"].pop("Fr", None)
# the atlas' by_alpha_c entries, for the alpha_c that the check runs
_aref_cfg["sweep"]["by_alpha_c"] = [
    dict(e, alpha_c=[a for a in e["alpha_c"] if a in _aref_cfg["sweep"]["alpha_c"]])
    for e in ACONF["sweep"].get("by_alpha_c", [])
    if any(a in _aref_cfg["sweep"]["alpha_c"] for a in e["alpha_c"])]
AREF_IDS, _AREF_RUNS = _aregister(_aref_cfg, "atlasref_", shared_prefix="atlas_")
_missing = sorted(set(_AREF_RUNS) - set(_ARUNS))
if _missing:
    raise ValueError(f"{ACONFIG_FILE}: atlas.reference_size.check points not in the atlas sweep: {_missing}")
param_check.check_sweep(ACONF, *sweep.expand(ACONF), ACONFIG_FILE)
param_check.check_sweep(_aref_cfg, *sweep.expand(_aref_cfg), f"{ACONFIG_FILE} with atlas.reference_size.overrides")
ATRIM_PAIRS = [["atlas_" + rid, "atlasref_" + rid] for rid in sorted(_AREF_RUNS)]

AKEYS, ATODO, ATODO_RE = runs_to_record(ATLAS_IDS + AREF_IDS, AREC, "atlas_force")



# cheap bookkeeping: on a cluster (the SLURM profile) these run where Snakemake does
localrules: atlas_record, atlas_build, atlas_trims, atlas_summary, atlas


rule atlas_record:
    input:
        summary=f"{RESULTS}/runs/{{run}}/summary.json",
        stale=stale_key,        # a committed record with another key is made again
    output:
        f"{AREC}/{{run}}.json",
    wildcard_constraints:
        run=ATODO_RE,
    params:
        spec=record_spec,
        key=lambda w: AKEYS[w.run],
        sample_prov=lambda w: f"{RESULTS}/samples/{RUNS[w.run]['sample']}/provenance.json",
    # a finished run's reduction and record first: a session that stops loses no finished run
    priority: 10
    log:
        f"{RESULTS}/logs/atlas_record_{{run}}.log",
    shell:
        "{PY:q} workflow/scripts/atlas.py record {input.summary:q} {output:q} --spec {params.spec:q} "
        "--key {params.key:q} --sample-provenance {params.sample_prov:q} > {log:q} 2>&1"


def _achoices(w=None):
    """The cohesive choices' table (the model-choice band's source) when it has been built
    and its choices were measured against this atlas (CERROR: cohesive_choices.smk): the
    atlas is complete without it (its band columns then absent). Read as published, not
    as an input: the atlas' build never reruns the choices' study (its records have their
    own target, make cohesive-choices); a changed table reruns the build (its sha256 is a
    parameter of the rule)."""
    path = f"{CCONF['publish']}/cohesive_choices.csv"
    return [path] if os.path.isfile(path) and not CERROR else []


def _achoices_sha(w=None):
    import hashlib
    return [hashlib.sha256(open(p, "rb").read()).hexdigest()[:16] for p in _achoices()]


rule atlas_build:
    input:
        records=[f"{AREC}/{r}.json" for r in ATLAS_IDS],
    output:
        table=f"{APUB}/cd_atlas.csv",
        fits=f"{APUB}/cd_atlas_fits.csv",
        fits_measured=f"{APUB}/cd_atlas_fits_measured.csv",
        png=f"{APUB}/cd_atlas.png",
        svg=f"{APUB}/cd_atlas.svg",
        interpolation=f"{APUB}/atlas/interpolation_check.csv",
        interpolant=f"{APUB}/atlas/interpolant_check.csv",
        withheld=f"{APUB}/atlas/withheld.csv",
        domain=f"{APUB}/atlas/domain.csv",
        manifest=f"{APUB}/atlas/manifest.json",
    params:
        ranges=as_json(ACONF["atlas"]["fit_ranges"]),
        withhold=as_json(ACONF["atlas"].get("withhold", [])),
        dt_s=float(AREDUCTION.get("dt_s", 0.025)),
        choices=lambda w: [t for p in _achoices() for t in ("--choices", p)],  # each token quoted
        choices_sha=_achoices_sha,      # the published choices table it read (a new one reruns the build)
    log:
        f"{RESULTS}/logs/atlas_build.log",
    shell:
        "{PY:q} workflow/scripts/atlas.py build {APUB:q} {input.records:q} --ranges {params.ranges:q} "
        "--withhold {params.withhold:q} --dt-s {params.dt_s:q} {params.choices:q} > {log:q} 2>&1"


rule atlas_trims:
    input:
        [f"{AREC}/{r}.json" for pair in ATRIM_PAIRS for r in pair],
    output:
        f"{APUB}/atlas/trims.csv",
    params:
        pairs=as_json(ATRIM_PAIRS),
        tol=ACONF["atlas"]["tolerance_rel"],
    log:
        f"{RESULTS}/logs/atlas_trims.log",
    shell:
        "{PY:q} workflow/scripts/atlas.py trims {output:q} {input:q} --pairs {params.pairs:q} "
        "--tolerance {params.tol:q} > {log:q} 2>&1"


rule atlas_summary:
    input:
        records=[f"{AREC}/{r}.json" for r in ATLAS_IDS + AREF_IDS],
        table=f"{APUB}/cd_atlas.csv",
        fits=f"{APUB}/cd_atlas_fits.csv",
        interpolation=f"{APUB}/atlas/interpolation_check.csv",
        interpolant=f"{APUB}/atlas/interpolant_check.csv",
        trims=f"{APUB}/atlas/trims.csv",
    output:
        f"{APUB}/atlas/summary.md",
    log:
        f"{RESULTS}/logs/atlas_summary.log",
    shell:
        "{PY:q} workflow/scripts/atlas.py summary {output:q} --atlas-dir {APUB:q} --records {input.records:q} "
        "--trims {input.trims:q} --config {ACONFIG_FILE:q} > {log:q} 2>&1"


rule atlas:
    input:
        rules.atlas_build.output,
        rules.atlas_summary.output,
