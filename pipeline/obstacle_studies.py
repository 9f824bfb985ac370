"""The obstacle's parametric studies as one study record (config/parametric.yaml):
its config read and checked, every study's obstacles expanded as one sweep
(an obstacle in several studies is one set of runs, ids ``param_*``), with the
named obstacles at more cannon Fr (``parametric.across_Fr``), and the batch a
``parametric_select`` names.

``workflow/rules/parametric.smk`` calls :func:`load` (once per config file);
:func:`expand` and :meth:`ObstacleStudies.selected` are the pure parts.
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass

from pipeline import param_check, sweep
from pipeline.target_config import load_target_config

__all__ = ["PREFIX", "ObstacleStudies", "expand", "load"]

#: run and sample id prefix of the obstacle studies
PREFIX = "param_"


@dataclass(frozen=True, eq=False)
class ObstacleStudies:
    """The studies' runs (``runs`` / ``samples`` by prefixed id, each with its
    reduction and the studies' own ``ranks``); ``members[obstacle]`` the studies an
    obstacle belongs to; ``ids`` every run, sorted."""
    config_file: str
    conf: dict
    publish_dir: str
    studies: tuple
    members: dict
    samples: dict
    runs: dict
    ids: tuple

    @property
    def records_dir(self) -> str:
        """Where each finished run's record is committed."""
        return f"{self.publish_dir}/obstacles/runs"

    def selected(self, select: dict | None) -> list:
        """The run ids of a batch (``parametric_select``: studies, alpha_c, Fr; each
        empty or absent: all); an unknown study is refused naming the known ones."""
        sel = select or {}
        studies = sel.get("studies") or []
        alphas = [float(a) for a in sel.get("alpha_c") or []]
        frs = [float(f) for f in sel.get("Fr") or []]
        names = [st["name"] for st in self.studies]
        unknown = sorted(set(studies) - set(names))
        if unknown:
            raise ValueError(f"parametric_select.studies: {unknown} not in {self.config_file} "
                             f"(studies: {', '.join(names)})")
        out = []
        for rid in self.ids:
            r = self.runs[rid]
            if studies and not set(self.members[r["obstacle"]]) & set(studies):
                continue
            if alphas and not any(abs(r["alpha_c"] - a) < 1e-12 for a in alphas):
                continue
            if frs and not any(abs(r["Fr"] - f) < 1e-12 for f in frs):
                continue
            out.append(rid)
        return out


def _one_sweep(conf: dict, members: dict) -> dict:
    """The config as one sweep of every study's obstacles (its own sweep.obstacles replaced)."""
    studies = conf["parametric"]["studies"]
    return dict(conf, sweep=dict(conf["sweep"], obstacles=[
        next(o for st in studies for o in st["obstacles"] if o["name"] == n) for n in members]))


def _across_fr_sweep(cfg: dict, across: dict) -> dict:
    """The named obstacles at the across-Fr cannon Fr and alpha_c."""
    return dict(cfg, sweep=dict(cfg["sweep"], Fr_by_method={"cannon": across["Fr"]}, alpha_c=across["alpha_c"],
                                obstacles=[o for o in cfg["sweep"]["obstacles"] if o["name"] in across["obstacles"]]))


def expand(conf: dict, config_file: str, check: bool = True) -> ObstacleStudies:
    """The studies' runs from their config; ``check``: each sweep through the
    scenes' checks (:func:`pipeline.param_check.check_config`, ``check_sweep``)."""
    studies = conf["parametric"]["studies"]
    members = sweep.study_members(studies)        # one name, one obstacle, across the studies
    reduction = conf.get("reduction", {}).get("postproc", {})
    ranks = int(conf["ranks"])                    # the studies' own ranks, whatever the sweep's
    cfg = _one_sweep(conf, members)
    sweeps = [(cfg, config_file)]
    across = conf["parametric"].get("across_Fr")
    if across:
        unknown = sorted(set(across["obstacles"]) - set(members))
        if unknown:
            raise ValueError(f"{config_file}: parametric.across_Fr.obstacles {unknown} are in no study "
                             f"(obstacles: {', '.join(sorted(members))})")
        sweeps.append((_across_fr_sweep(cfg, across), config_file + " (parametric.across_Fr)"))
    samples, runs = {}, {}
    for c, where in sweeps:
        if check:
            param_check.check_config(c, config_file)
        c_samples, c_runs = sweep.expand(c)
        if check:
            param_check.check_sweep(c, c_samples, c_runs, where)
        for sid, s in c_samples.items():
            samples.setdefault(PREFIX + sid, dict(s, ranks=ranks))
        for rid, r in c_runs.items():
            # the studies' own Fr listed again across Fr: one run
            runs.setdefault(PREFIX + rid, dict(r, sample=PREFIX + r["sample"],
                                               reduction=r.get("reduction", reduction), ranks=ranks))
    return ObstacleStudies(config_file=config_file, conf=conf, publish_dir=conf["parametric"]["publish"],
                           studies=tuple(studies), members=members, samples=samples, runs=runs,
                           ids=tuple(sorted(runs)))


@functools.lru_cache(maxsize=None)
def _load(config_file: str, schema_dir: str) -> ObstacleStudies:
    conf = load_target_config(config_file, schema_dir, "parametric")
    return expand(conf, config_file)


def load(config_file: str, schema_dir: str) -> ObstacleStudies:
    """The obstacle studies of ``config_file``, read strictly, checked and expanded; once per file."""
    return _load(str(config_file), os.path.abspath(schema_dir))
