"""The atlas as a study: its config read and checked, its runs expanded (the
atlas setting, ids ``atlas_*``, and the trims' reference-size check, ids
``atlas_ref*``), as one typed record.

``workflow/rules/atlas.smk`` and every rule file that builds on the atlas (the
cohesive choices' defaults are its runs) call :func:`load` with the atlas'
config file; it is read and expanded once per file (cached), so no rule file
reads another's globals. :func:`expand` is the pure part (config -> runs).
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass

from pipeline import param_check, sweep
from pipeline.target_config import load_target_config

__all__ = ["ATLAS_PREFIX", "REFERENCE_PREFIX", "AtlasStudy", "expand", "load"]

#: run and sample id prefixes: the atlas setting, and the trims' reference size
ATLAS_PREFIX = "atlas_"
REFERENCE_PREFIX = "atlasref_"


@dataclass(frozen=True, eq=False)     # one per config file (cached): compared and hashed by identity
class AtlasStudy:
    """The atlas' runs and where its products go.

    ``runs[id]`` / ``samples[id]``: the sweep's runs and deposit samples, prefixed,
    each run with its sample id and its reduction; ``atlas_ids`` the atlas
    setting's runs, ``reference_ids`` the reference-size check's, ``trim_pairs``
    [atlas run, its reference-size run] per checked point."""
    config_file: str
    conf: dict
    publish_dir: str
    reduction: dict
    samples: dict
    runs: dict
    atlas_ids: tuple
    reference_ids: tuple
    trim_pairs: tuple
    reference_conf: dict

    @property
    def records_dir(self) -> str:
        """Where each finished run's record is committed."""
        return f"{self.publish_dir}/atlas/runs"


def _register(cfg: dict, prefix: str, reduction: dict, samples: dict, runs: dict,
              shared_prefix: str | None = None) -> tuple[list, dict, dict]:
    """The runs of ``cfg`` added to ``runs`` / ``samples`` as prefix + id. A sample
    whose deposit is the one already registered as shared_prefix + id (same
    overrides: the slow drag's bed is not trimmed) is that deposit, not a second
    identical one. Returns (the ids added, the sweep's own samples and runs by unprefixed id)."""
    c_samples, c_runs = sweep.expand(cfg)
    sample_ids = {}
    for sid, s in c_samples.items():
        if shared_prefix is not None and samples.get(shared_prefix + sid) == s:
            sample_ids[sid] = shared_prefix + sid
        else:
            sample_ids[sid] = prefix + sid
            samples[prefix + sid] = s
    ids = []
    for rid, r in c_runs.items():
        # the atlas' reduction, or a sweep.by_alpha_c entry's merged over it
        runs[prefix + rid] = dict(r, sample=sample_ids[r["sample"]], reduction=r.get("reduction", reduction))
        ids.append(prefix + rid)
    return sorted(ids), c_samples, c_runs


def reference_config(conf: dict) -> dict:
    """The reference-size check's sweep config: the atlas' with
    ``atlas.reference_size.overrides`` merged over it, at the check's points
    (``atlas.reference_size.check``), with the atlas' ``by_alpha_c`` entries
    for the alpha_c it runs."""
    ref = conf["atlas"]["reference_size"]
    cfg = sweep.deep_merge(conf, ref.get("overrides", {}))
    cfg["sweep"] = dict(conf["sweep"], **ref["check"])
    cfg["sweep"].pop("Fr", None)
    alphas = cfg["sweep"]["alpha_c"]
    cfg["sweep"]["by_alpha_c"] = [
        dict(e, alpha_c=[a for a in e["alpha_c"] if a in alphas])
        for e in conf["sweep"].get("by_alpha_c", [])
        if any(a in alphas for a in e["alpha_c"])]
    return cfg


def expand(conf: dict, config_file: str, check: bool = False) -> AtlasStudy:
    """The atlas' runs from its config: pure, no file read; ``check``: the atlas'
    sweep and its reference size's through the scenes' checks
    (:func:`pipeline.param_check.check_sweep`), on the expansions made here."""
    reduction = conf.get("reduction", {}).get("postproc", {})
    samples, runs = {}, {}
    atlas_ids, atlas_samples, atlas_runs = _register(conf, ATLAS_PREFIX, reduction, samples, runs)
    ref_cfg = reference_config(conf)
    ref_ids, ref_samples, ref_runs = _register(ref_cfg, REFERENCE_PREFIX, reduction, samples, runs,
                                               shared_prefix=ATLAS_PREFIX)
    missing = sorted(set(ref_runs) - set(atlas_runs))
    if missing:
        raise ValueError(f"{config_file}: atlas.reference_size.check points not in the atlas sweep: {missing}")
    if check:
        param_check.check_sweep(conf, atlas_samples, atlas_runs, config_file)
        param_check.check_sweep(ref_cfg, ref_samples, ref_runs, f"{config_file} with atlas.reference_size.overrides")
    pairs = tuple((ATLAS_PREFIX + rid, REFERENCE_PREFIX + rid) for rid in sorted(ref_runs))
    return AtlasStudy(config_file=config_file, conf=conf, publish_dir=conf["atlas"]["publish"],
                      reduction=reduction, samples=samples, runs=runs, atlas_ids=tuple(atlas_ids),
                      reference_ids=tuple(ref_ids), trim_pairs=pairs, reference_conf=ref_cfg)


@functools.lru_cache(maxsize=None)
def _load(config_file: str, schema_dir: str) -> AtlasStudy:
    conf = load_target_config(config_file, schema_dir, "atlas")
    param_check.check_config(conf, config_file)
    return expand(conf, config_file, check=True)


def load(config_file: str, schema_dir: str) -> AtlasStudy:
    """The atlas study of ``config_file``, read strictly, checked (its keys and
    values as any sweep config's, its atlas section, its reduction options, the
    reference size's sweep) and expanded; once per file and schema folder."""
    return _load(str(config_file), os.path.abspath(schema_dir))
