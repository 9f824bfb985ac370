"""The material studies as one study record (config/materials.yaml; decision
0033): its config read and checked, every study's runs expanded around the
cannon's reference set (:func:`pipeline.material_sweep.expand_materials`), and
the batch a ``materials_select`` names.

``workflow/rules/materials.smk`` calls :func:`load` (once per config file).
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass

from decks.params import ParameterError
from pipeline import material_sweep, param_check
from pipeline.target_config import load_target_config

__all__ = ["MaterialStudies", "expand", "load"]


@dataclass(frozen=True, eq=False)
class MaterialStudies:
    """The studies' runs (``runs`` / ``samples`` by id, ``mat_*``, each with its
    reduction and the studies' own ``ranks``); ``members[run]`` what each run
    stands for (:class:`pipeline.material_sweep.MaterialRun`s)."""
    config_file: str
    conf: dict
    publish_dir: str
    studies: tuple
    members: dict
    samples: dict
    runs: dict

    @property
    def records_dir(self) -> str:
        """Where each finished run's record is committed."""
        return f"{self.publish_dir}/materials/runs"

    @property
    def ids(self) -> list:
        return sorted(self.runs)

    def selected(self, select: dict | None) -> list:
        """The run ids of a batch (``materials_select``: studies, alpha_c; each empty
        or absent: all); an unknown study is refused naming the known ones."""
        sel = select or {}
        studies = sel.get("studies") or []
        names = [st["name"] for st in self.studies]
        unknown = sorted(set(studies) - set(names))
        if unknown:
            raise ValueError(f"materials_select.studies: {unknown} not in {self.config_file} "
                             f"(studies: {', '.join(names)})")
        return material_sweep.selected(self.runs, self.members, studies, sel.get("alpha_c"))


def expand(conf: dict, config_file: str, check: bool = True) -> MaterialStudies:
    """The studies' runs from their config; ``check``: through the scenes' checks
    (a radius the obstacle or flume cannot take, ...). A value out of its
    parameter's range is refused naming the config file."""
    studies = conf["materials"]["studies"]
    try:
        samples, runs, members = material_sweep.expand_materials(conf, studies)
    except ParameterError as e:
        raise ValueError(f"{config_file}: {e}") from None
    if check:
        param_check.check_sweep(conf, samples, runs, config_file)
    reduction = conf.get("reduction", {}).get("postproc", {})
    ranks = int(conf["ranks"])                    # the studies' own ranks, whatever the sweep's
    return MaterialStudies(config_file=config_file, conf=conf, publish_dir=conf["materials"]["publish"],
                           studies=tuple(studies), members=members,
                           samples={sid: dict(s, ranks=ranks) for sid, s in samples.items()},
                           runs={rid: dict(r, reduction=r.get("reduction", reduction), ranks=ranks)
                                 for rid, r in runs.items()})


@functools.lru_cache(maxsize=None)
def _load(config_file: str, schema_dir: str) -> MaterialStudies:
    conf = load_target_config(config_file, schema_dir, "materials")
    param_check.check_config(conf, config_file)
    return expand(conf, config_file)


def load(config_file: str, schema_dir: str) -> MaterialStudies:
    """The material studies of ``config_file``, read strictly, checked and expanded; once per file."""
    return _load(str(config_file), os.path.abspath(schema_dir))
