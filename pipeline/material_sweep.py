"""The material studies' runs as data: the cannon's reference set with one
material parameter changed at a time (config/materials.yaml; pure functions).

A study names a parameter of :data:`PARAMETERS` (the reference's
``parametric_ranges``: normal stiffness, restitution, grain-obstacle friction,
grain density, mean radius) and its values; each value's runs are the base
sweep's (its Fr, alpha_c and seeds) with that parameter's overrides merged over
the run's (and, for a parameter the deposit is made with, over its deposit).
A value equal to the base's own is the base run itself (``mat_reference_*``,
shared by every study at that point), never a second identical run.

What each parameter changes, and its range: :mod:`decks.material_parameters`
(decision 0033, docs/decisions/).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass

from pipeline import sweep
from decks.material_parameters import PARAMETERS, REFERENCE, run_parameters  # noqa: F401  (the studies' names)
from decks.params import ParameterError

#: prefix of the material studies' run and sample ids
MATERIAL_PREFIX = "mat_"


@dataclass(frozen=True)
class MaterialRun:
    """What a material run stands for: its study (or :data:`REFERENCE`), the
    parameter, its value (in the parameter's unit) and the base run it varies."""
    study: str
    parameter: str
    value: float
    base_run: str


def _same(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=0.0)


def study_config(base: dict, study: dict) -> dict:
    """The base config restricted to the study's points (its Fr and alpha_c; the
    base's seeds)."""
    cfg = copy.deepcopy(base)
    sw = dict(cfg["sweep"])
    sw.pop("Fr", None)
    sw["Fr_by_method"] = {"cannon": [float(f) for f in study["Fr"]]}
    sw["alpha_c"] = [float(a) for a in study["alpha_c"]]
    cfg["sweep"] = sw
    return cfg


def check_studies(studies: list, where: str = "materials.studies") -> None:
    """Names unique, parameters known, values in range and each given once."""
    if not studies:
        raise ParameterError(f"{where}: no study (give at least one)")
    seen = set()
    for i, st in enumerate(studies):
        name = st["name"]
        if name == REFERENCE:
            raise ParameterError(f"{where}[{i}].name: {REFERENCE!r} is the base runs' own name")
        if name in seen:
            raise ParameterError(f"{where}[{i}].name: {name!r} given twice")
        seen.add(name)
        par = PARAMETERS.get(st["parameter"])
        if par is None:
            raise ParameterError(f"{where}[{name}].parameter: {st['parameter']!r}, allowed "
                                 f"{', '.join(PARAMETERS)}")
        vals = [par.check(v, f"{where}[{name}].values[{j}]") for j, v in enumerate(st["values"])]
        for j, v in enumerate(vals):
            if any(_same(v, w) for w in vals[:j]):
                raise ParameterError(f"{where}[{name}].values: {v:g} given twice")
        for key in ("Fr", "alpha_c"):
            if not st.get(key):
                raise ParameterError(f"{where}[{name}].{key}: empty (give at least one value)")


def expand_materials(base: dict, studies: list) -> tuple[dict, dict, dict]:
    """(samples, runs, members) of the studies.

    ``runs[mat_<study>_<value tag>_<base run id>]`` is the base sweep's run with
    the parameter's overrides; ``runs[mat_reference_<base run id>]`` the base
    run, for a value equal to the base's own and for every study's point (the
    tables' reference row). ``members[run_id]`` is its :class:`MaterialRun` list
    (a reference run: one per study at its point). Sample ids are prefixed
    :data:`MATERIAL_PREFIX`; a run whose deposit is not remade shares the base's
    sample.
    """
    check_studies(studies)
    samples, runs, members = {}, {}, {}
    for st in studies:
        par = PARAMETERS[st["parameter"]]
        bsamples, bruns = sweep.expand(study_config(base, st))
        for rid, r in sorted(bruns.items()):
            p = run_parameters(r["overrides"])
            ref_value = par.of(p)
            ref_id = f"{MATERIAL_PREFIX}{REFERENCE}_{rid}"
            sid = MATERIAL_PREFIX + r["sample"]
            samples.setdefault(sid, bsamples[r["sample"]])
            runs.setdefault(ref_id, dict(r, sample=sid))
            members.setdefault(ref_id, []).append(MaterialRun(st["name"], par.name, ref_value, rid))
            for v in st["values"]:
                v = float(v)
                if _same(v, ref_value):
                    continue                          # the base run: its reference row
                ov = par.overrides(v, p)
                run = dict(r, overrides=sweep.deep_merge(r["overrides"], ov))
                if par.deposit:
                    dep = sweep.deep_merge(bsamples[r["sample"]]["overrides"], ov)
                    dsid = f"{MATERIAL_PREFIX}cannon_s{r['seed']}_{sweep.short_hash(dep)}"
                    samples[dsid] = dict(bsamples[r["sample"]], overrides=dep)
                    run["sample"] = dsid
                else:
                    run["sample"] = sid
                mid = f"{MATERIAL_PREFIX}{st['name']}_{sweep.tag(v)}_{rid}"
                runs[mid] = run
                members[mid] = [MaterialRun(st["name"], par.name, v, rid)]
    return samples, runs, members


def selected(runs: dict, members: dict, studies=None, alpha_c=None) -> list:
    """The run ids of a batch: those of the named studies (a reference run when one
    of its studies is named) and alpha_c (each empty or None: all)."""
    names = set(studies or [])
    alphas = [float(a) for a in alpha_c or []]
    out = []
    for rid in sorted(runs):
        if names and not {m.study for m in members[rid]} & names:
            continue
        if alphas and not any(math.isclose(runs[rid]["alpha_c"], a, abs_tol=1e-12) for a in alphas):
            continue
        out.append(rid)
    return out
