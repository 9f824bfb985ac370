"""The cohesive runs' open choices as a study (config/cohesive_choices.yaml;
docs/cohesive_choices.md): its config read and checked, each choice's runs
expanded against the atlas' (whose runs are its defaults), as one typed record.

``workflow/rules/cohesive_choices.smk`` and the atlas' build (which reads the
choices' published table) both call :func:`load`; it is read once per file and
atlas (cached). A choices config that does not fit the atlas (another
``atlas_config``, say) is no error here: the record carries the message, and
only the choices' own targets raise it, not every target of the workflow.
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass

from pipeline import choice_sweep, config_paths, config_yaml, param_check
from pipeline.atlas_study import ATLAS_PREFIX, AtlasStudy

__all__ = ["ChoiceStudy", "load"]


@dataclass(frozen=True, eq=False)
class ChoiceStudy:
    """The choices' runs: ``runs`` / ``samples`` by id (``choice_<name>_*``), each run
    with its reduction; ``pairs`` [choice, its default run, the run] per run;
    ``error`` the reason the config does not fit the atlas (then no run), or None."""
    config_file: str
    conf: dict
    publish_dir: str
    samples: dict
    runs: dict
    pairs: tuple
    error: str | None

    @property
    def records_dir(self) -> str:
        """Where each finished run's record is committed."""
        return f"{self.publish_dir}/cohesive_choices/runs"

    @property
    def ids(self) -> list:
        return sorted(self.runs)

    def known_choices(self) -> list:
        """The choices' names, the default's first (what a batch may select)."""
        return [choice_sweep.DEFAULT_CHOICE["name"]] + [c["name"] for c in self.conf["choices"]]


def _expand(conf: dict, config_file: str, atlas: AtlasStudy, schema_dir: str) -> tuple[dict, dict, list]:
    """(samples, runs, pairs) of the choices, checked: the base is the atlas' config, every
    choice's runs pass the scenes' checks and every default is an atlas run."""
    if os.path.abspath(conf["base_config"]) != os.path.abspath(atlas.config_file):
        raise ValueError(f"{config_file}: base_config {conf['base_config']} is not the atlas' config "
                         f"{atlas.config_file}: the defaults are the atlas' runs (give both configs the same file)")
    # a choice's sweep keys are the sweep's own (a misspelt or renamed one is refused, never ignored)
    for c in conf["choices"]:
        param_check.check_keys({"sweep": c.get("sweep") or {}}, os.path.join(schema_dir, "config.schema.yaml"),
                               f"{config_file} choices[{c['name']}]")
    samples, runs, configs = choice_sweep.expand_choices(atlas.conf, conf, base_prefix=ATLAS_PREFIX)
    # each choice's runs through the scenes' own checks (check_sweep checks the config's keys first)
    for name, (cfg, c_samples, c_runs) in configs.items():
        param_check.check_sweep(cfg, c_samples, c_runs, f"{config_file} choice {name}")
    pairs = [[runs[r]["choice"], runs[r]["default_run"], r] for r in sorted(runs)]
    missing = sorted({d for _, d, _ in pairs if d.startswith(ATLAS_PREFIX)} - set(atlas.atlas_ids))
    if missing:
        raise ValueError(f"{config_file}: default runs not in the atlas ({atlas.config_file}): {missing}")
    return samples, runs, pairs


@functools.lru_cache(maxsize=None)
def _load(config_file: str, atlas: AtlasStudy, schema_dir: str) -> ChoiceStudy:
    from snakemake.utils import validate          # fills in the schema's defaults
    conf = config_yaml.load(config_file, "target config")     # strict: file and line of a YAML mistake
    validate(conf, os.path.join(schema_dir, "cohesive_choices.schema.yaml"))
    publish = conf["publish"]
    config_paths.check_output_dirs({"publish": publish}, config_file, writable=False)  # written only by its target
    try:
        samples, runs, pairs = _expand(conf, config_file, atlas, schema_dir)
        error = None
    except ValueError as e:
        samples, runs, pairs, error = {}, {}, [], str(e)
    runs = {rid: dict(r, reduction=r.get("reduction", atlas.reduction)) for rid, r in runs.items()}
    return ChoiceStudy(config_file=config_file, conf=conf, publish_dir=publish, samples=samples, runs=runs,
                       pairs=tuple(tuple(p) for p in pairs), error=error)


def load(config_file: str, atlas: AtlasStudy, schema_dir: str) -> ChoiceStudy:
    """The choices study of ``config_file`` against ``atlas`` (:func:`pipeline.atlas_study.load`)."""
    return _load(str(config_file), atlas, os.path.abspath(schema_dir))
