"""How much the slow drag's bed matters, as one study record
(config/slow_drag_bed.yaml): the atlas' slow drag at several bed depths, each
bed a deposit of its own grain count (ids ``bed_<bed>_*``), and the reference
bed's runs taken from the atlas' own committed records, each checked to have
this sweep's key.

``workflow/rules/slow_drag_bed.smk`` calls :func:`load` (once per config file).
A reference bed that is not the atlas' is no error here: the record carries
the message, raised only when the study's table is asked for.
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass

from pipeline import param_check, sweep
from pipeline.record_keys import committed_key, record_key
from pipeline.target_config import load_target_config

__all__ = ["BedStudy", "expand", "load"]


@dataclass(frozen=True, eq=False)
class BedStudy:
    """The beds' runs (``runs`` / ``samples`` by prefixed id, each with its
    reduction); ``reference[run]`` the atlas record standing for the reference
    bed's run; ``error`` why those records are not the reference bed's, or None."""
    config_file: str
    conf: dict
    publish_dir: str
    samples: dict
    runs: dict
    reference: dict
    error: str | None

    @property
    def records_dir(self) -> str:
        """Where each finished run's record is committed."""
        return f"{self.publish_dir}/slow_drag/bed/runs"

    @property
    def ids(self) -> list:
        return sorted(self.runs)


def expand(conf: dict, config_file: str) -> BedStudy:
    """Every bed's runs (the reference bed's checked against the atlas' records)."""
    sb = conf["slow_drag_bed"]
    reduction = conf.get("reduction", {}).get("postproc", {})
    names = [b["name"] for b in sb["beds"]]
    base = dict(config_file=config_file, conf=conf, publish_dir=sb["publish"])
    if len(set(names)) != len(names) or sb["reference_bed"] not in names:
        return BedStudy(**base, samples={}, runs={}, reference={},
                        error=(f"{config_file}: slow_drag_bed.beds: names must be unique and include "
                               f"reference_bed {sb['reference_bed']!r} (names: {', '.join(names)})"))
    all_samples, all_runs, ref, problems = {}, {}, {}, []
    for bed in sb["beds"]:
        cfg = sweep.deep_merge(conf, {"samples": {"slow_drag": {"sample": {"n_grains": int(bed["n_grains"])}}}})
        samples, runs = sweep.expand(cfg)
        param_check.check_sweep(cfg, samples, runs, f"{config_file} bed {bed['name']}")
        if bed["name"] == sb["reference_bed"]:
            for rid, r in runs.items():
                path = f"{sb['atlas_records']}/atlas_{rid}.json"
                if committed_key(path) != record_key(r, samples[r["sample"]], r.get("reduction", reduction)):
                    problems.append(f"atlas_{rid}")
                ref[rid] = path
            continue
        pre = f"bed_{bed['name']}_"
        for sid, s in samples.items():
            all_samples[pre + sid] = s
        for rid, r in runs.items():
            all_runs[pre + rid] = dict(r, sample=pre + r["sample"], reduction=r.get("reduction", reduction))
    error = None
    if problems:
        error = (f"{config_file}: the reference bed's runs must be the atlas' (its records under "
                 f"{sb['atlas_records']} with this sweep's key): {', '.join(problems)} missing or of "
                 "another setting (make atlas, or give the bed study the atlas' settings)")
    return BedStudy(**base, samples=all_samples, runs=all_runs, reference=ref, error=error)


@functools.lru_cache(maxsize=None)
def _load(config_file: str, schema_dir: str) -> BedStudy:
    conf = load_target_config(config_file, schema_dir, "slow_drag_bed")
    param_check.check_config(conf, config_file)
    return expand(conf, config_file)


def load(config_file: str, schema_dir: str) -> BedStudy:
    """The bed study of ``config_file``, read strictly, checked and expanded; once per file."""
    return _load(str(config_file), os.path.abspath(schema_dir))
