"""The cohesive choices' runs as data: a base sweep (the atlas') with one
setting changed at a time (config/cohesive_choices.yaml; pure functions).

Each choice's runs are the base config's runs at the chosen points with the
choice's scene settings merged over ``scene_defaults.<method>`` (and its
sweep keys over ``sweep``).  A choice's run is paired with the base run of
the same method, Fr, alpha_c and seed: its default.  A choice that leaves the
deposit unchanged runs on the default's own sample (same sample id), so the
change it makes is the choice's alone; one that changes the deposit (a bed
settled with adhesion) has its own samples.
"""
from __future__ import annotations

import copy

from pipeline import sweep
from decks.params import ParameterError

#: prefixes of the run and sample ids (the base's are the atlas')
CHOICE_PREFIX = "choice_"


def choice_config(base: dict, points: dict, choice: dict) -> dict:
    """``base`` with ``choice`` applied: its sweep restricted to the choice's
    methods, the points' Fr, alpha_c (the choice's own subset) and seeds; its
    ``settings`` merged over each method's ``scene_defaults``; its ``sweep``
    keys over the sweep."""
    cfg = copy.deepcopy(base)
    fr = points.get("Fr_by_method") or {}
    alphas = [float(a) for a in points.get("alpha_c") or []]
    if choice.get("alpha_c"):
        wanted = [float(a) for a in choice["alpha_c"]]
        missing = [a for a in wanted if a not in alphas]
        if missing:
            raise ParameterError(f"choices[{choice['name']}].alpha_c: {missing} not in points.alpha_c {alphas}")
        alphas = wanted
    sw = dict(cfg["sweep"])
    sw.pop("Fr", None)
    sw["Fr_by_method"] = {m: list(fr.get(m) or []) for m in choice["methods"]}
    sw["alpha_c"] = alphas
    sw["seeds"] = [int(s) for s in points.get("seeds") or [1]]
    # the base's by_alpha_c entries, for the methods and alpha_c the choice runs
    sw["by_alpha_c"] = [dict(e, alpha_c=[a for a in e["alpha_c"] if float(a) in alphas])
                        for e in sw.get("by_alpha_c") or []
                        if e.get("method") in choice["methods"] and any(float(a) in alphas for a in e["alpha_c"])]
    sw = sweep.deep_merge(sw, choice.get("sweep") or {})
    cfg["sweep"] = sw
    sd = dict(cfg.get("scene_defaults") or {})
    for m in choice["methods"]:
        sd[m] = sweep.deep_merge(sd.get(m) or {}, choice.get("settings") or {})
    cfg["scene_defaults"] = sd
    return cfg


#: the choice that changes nothing: the defaults, rerun with the plugin and code of today
DEFAULT_CHOICE = {"name": "default", "open": False, "methods": ["slow_drag", "cannon"],
                  "what": "the default rerun with this checkout's plugin, against the base's committed record"}


def _check_control(choice: dict, by_name: dict) -> None:
    """A choice's ``control`` names another choice measured at the same points
    (its methods and alpha_c), so that every run has its control's twin."""
    ctl = choice.get("control")
    if not ctl:
        return
    if ctl == choice["name"] or ctl not in by_name:
        raise ParameterError(f"choices[{choice['name']}].control: {ctl!r} is not another choice "
                             f"(choices: {', '.join(sorted(by_name))})")
    other = by_name[ctl]
    for key in ("methods", "alpha_c"):
        if sorted(choice.get(key) or []) != sorted(other.get(key) or []):
            raise ParameterError(f"choices[{choice['name']}].control: {ctl!r} has {key} {other.get(key)}, "
                                 f"the choice {choice.get(key)} (a control is measured at the choice's points)")


def expand_choices(base: dict, cc: dict, base_prefix: str = "atlas_") -> tuple[dict, dict, dict]:
    """(samples, runs, configs) of every choice, and of the defaults.

    ``runs["choice_<name>_<rid>"]`` is the sweep's run dict plus ``choice``
    (its name) and ``default_run``. The defaults are rerun too, as the choice
    ``default`` (:data:`DEFAULT_CHOICE`, at every point a choice has): a
    choice's run is paired with ``choice_default_<rid>``, computed with the
    same plugin and code, and ``choice_default_<rid>`` with the base's own
    ``base_prefix + rid`` (whose committed record may come from an older
    plugin: that pair says how well the base reproduces). ``samples`` holds
    only the samples the base does not (a choice that keeps the deposit names
    the base's ``base_prefix + sid``); ``configs[name]`` is the choice's config
    with its own expansion, ``(config, samples, runs)`` of :func:`pipeline.sweep.expand`
    (for the sweep's own checks, which need not expand it again). A point the base sweep does not run is an
    error naming the choice.
    """
    base_samples, base_runs = sweep.expand(base)
    samples, runs, configs = {}, {}, {}
    names = [c["name"] for c in cc["choices"]]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ParameterError(f"choices: names {dup} given twice (each choice one name)")
    if DEFAULT_CHOICE["name"] in names:
        raise ParameterError(f"choices: the name {DEFAULT_CHOICE['name']!r} is the defaults' own (rerun for every point)")
    by_name = {c["name"]: c for c in cc["choices"]}
    for choice in cc["choices"]:
        _check_control(choice, by_name)
    for choice in cc["choices"]:
        cfg = choice_config(base, cc.get("points") or {}, choice)
        c_samples, c_runs = sweep.expand(cfg)
        configs[choice["name"]] = (cfg, c_samples, c_runs)
        if not c_runs:
            raise ParameterError(f"choices[{choice['name']}]: no runs (methods {choice['methods']} have no points.Fr_by_method)")
        for rid, r in sorted(c_runs.items()):
            if rid not in base_runs:
                raise ParameterError(
                    f"choices[{choice['name']}]: point {rid} is not a run of the base config "
                    f"(points must be among its Fr_by_method, alpha_c, seeds, obstacles)")
            sid = r["sample"]
            if c_samples[sid] == base_samples.get(sid):
                sample = base_prefix + sid             # the default's own deposit
            else:
                sample = CHOICE_PREFIX + sid
                samples[sample] = c_samples[sid]
            runs[f"{CHOICE_PREFIX}{choice['name']}_{rid}"] = dict(
                r, sample=sample, choice=choice["name"], default_run=f"{CHOICE_PREFIX}{DEFAULT_CHOICE['name']}_{rid}")
            d = base_runs[rid]
            runs[f"{CHOICE_PREFIX}{DEFAULT_CHOICE['name']}_{rid}"] = dict(
                d, sample=base_prefix + d["sample"], choice=DEFAULT_CHOICE["name"], default_run=base_prefix + rid)
    return samples, runs, configs
