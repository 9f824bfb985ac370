"""The sweep as data: config -> deposit samples and scene runs (pure functions).

A run is one LIGGGHTS scene run: the granular cannon for Fr >= fr_cannon_min
(about 1.6 in the study), slow drag below.  Fr sets the speed through
V = Fr sqrt(g h), h the injected thickness h_i (cannon); a slow drag is given
its Fr (``drag.Fr``), and its scene sets the speed from the bed's thickness
measured on the obstacle's path, once the deposit has made the bed.  Runs that can share a deposit sample (same deposit parameters
and seed) share it.  SI units.
"""
from __future__ import annotations

import hashlib
import json
import math

from decks.params import default_params as _scene_defaults
from decks.params import merge as _scene_merge


def deep_merge(base: dict, override: dict | None) -> dict:
    """``base`` updated recursively with ``override`` (a new dict): the
    scenes' own merge (decks.params.merge), so overrides behave as in the scenes."""
    return _scene_merge(base, override)


def method_for_froude(fr: float, fr_cannon_min: float) -> str:
    """cannon at and above the study's lower bound, slow drag below."""
    return "cannon" if fr >= fr_cannon_min else "slow_drag"


def sweep_points(sw: dict, fr_min: float) -> list[tuple[str, float]]:
    """(method, Fr) pairs of the sweep: ``Fr_by_method`` when given (each
    method its own list, so a Fr on the boundary of two ranges can be run by
    both: 1.6 ends the slow drag's range and starts the cannon's), otherwise
    ``Fr`` with the method chosen by ``fr_cannon_min``."""
    by_method = sw.get("Fr_by_method")
    if by_method:
        return [(m, float(fr)) for m in ("slow_drag", "cannon") for fr in by_method.get(m, []) or []]
    return [(method_for_froude(fr, fr_min), float(fr)) for fr in sw["Fr"]]


def speed_for_froude(fr: float, thickness_m: float, g_m_s2: float) -> float:
    """V = Fr sqrt(g h) in m/s."""
    return fr * math.sqrt(g_m_s2 * thickness_m)


def tag(v: float) -> str:
    """A number as a file-name-safe tag that keeps its value: 0.5 -> 0p5,
    2.4000001 -> 2p4000001. Six significant digits (``:g``) when they give the
    value back exactly (every id made so far), else the shortest text that does
    (``repr``), so two distinct values never share a run id."""
    text = f"{v:g}"
    if float(text) != float(v):
        text = repr(float(v))
    return text.replace(".", "p").replace("-", "m").replace("+", "")


def short_hash(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:8]


def scene_overrides(config: dict, scene: str) -> dict:
    """The config's overrides of ``scene`` (common ones first)."""
    sd = config.get("scene_defaults", {}) or {}
    return deep_merge(sd.get("common", {}) or {}, sd.get(scene, {}) or {})


def deposit_overrides(config: dict, method: str, seed: int) -> dict:
    """Deposit parameters for the samples of ``method`` (cannon: wall layer
    trimmed; slow drag: the 45 x 20 cm mould, walls kept)."""
    ov = scene_overrides(config, "deposit")
    ov = deep_merge(ov, (config.get("samples", {}) or {}).get(method, {}) or {})
    ov["seed"] = int(seed)
    return ov


def bed_adhesion(run_overrides: dict) -> str:
    """A slow-drag run's ``bed_adhesion`` (its overrides over decks/defaults.yaml)."""
    return (run_overrides or {}).get("bed_adhesion", _scene_defaults("slow_drag").get("bed_adhesion", "dry"))


def settled_bed_overrides(run_overrides: dict) -> dict:
    """The deposit overrides of a ``settled`` slow-drag bed: the run's grain-grain
    alpha_c and stiffness divisors (:data:`decks.scenes.slow_drag.SETTLED_BED_KEYS`, as the run has them
    over decks/defaults.yaml), so that each alpha_c (and divisor) has its own bed."""
    m = _scene_merge(_scene_defaults("slow_drag"), run_overrides)["materials"]
    wall = m.get("wall_E_n_divided_by")
    return {"materials": {"E_n_divided_by": float(m["E_n_divided_by"]),
                          "wall_E_n_divided_by": None if wall is None else float(wall),
                          "pairs": {"grain-grain": {"alpha_c": float(m["pairs"]["grain-grain"].get("alpha_c", 0.0))}}}}


def by_alpha_entries(sw: dict, method: str, alpha: float) -> list[dict]:
    """The ``sweep.by_alpha_c`` entries that apply to (method, alpha_c), in order:
    settings some alpha_c need and others do not (a cohesive slow drag's longer
    rise needs a longer bed and a later window)."""
    return [e for e in sw.get("by_alpha_c") or []
            if e.get("method") == method
            and any(math.isclose(float(a), float(alpha), rel_tol=0, abs_tol=1e-12) for a in e["alpha_c"])]


def expand(config: dict, thickness_of=None) -> tuple[dict, dict]:
    """(samples, runs) of the sweep.

    ``samples[sid] = {"overrides": ...}`` (deposit scene);
    ``runs[rid] = {"scene", "sample", "Fr", "alpha_c", "obstacle", "seed",
    "speed_m_s", "overrides"}`` and, for a run that a ``sweep.by_alpha_c``
    entry gives a ``reduction``, ``"reduction"`` (the config's
    ``reduction.postproc`` with it merged over).  ``thickness_of(scene,
    overrides)`` gives the cannon's thickness h (m) that sets V_i (the deck
    defaults otherwise); a slow drag's ``speed_m_s`` and ``thickness_m`` are
    None (set from its bed when the deck is rendered).  A ``by_alpha_c`` entry's ``samples`` and
    ``scene_defaults`` are merged over the config's for its method and alpha_c.
    A slow drag with ``bed_adhesion: settled`` has its bed deposited with its own
    adhesion and stiffness (:func:`settled_bed_overrides`): a sample per alpha_c.
    """
    sw = config["sweep"]
    g = float(config.get("gravity", 9.81))
    fr_min = float(sw.get("fr_cannon_min", 1.6))
    cohesive = sw.get("cohesive_stiffness", "auto")
    if cohesive == "auto":
        cohesive = any(a > 0 for a in sw["alpha_c"])
    samples, runs = {}, {}
    for obstacle in sw["obstacles"]:
        for alpha in sw["alpha_c"]:
            for method, fr in sweep_points(sw, fr_min):
                entries = by_alpha_entries(sw, method, alpha)
                for seed in sw.get("seeds", [1]):
                    dep = deposit_overrides(config, method, seed)
                    for e in entries:
                        dep = deep_merge(dep, e.get("samples") or {})
                    ov = scene_overrides(config, method)
                    for e in entries:
                        ov = deep_merge(ov, e.get("scene_defaults") or {})
                    ov = deep_merge(ov, {"obstacle": {k: v for k, v in obstacle.items()
                                                      if k not in ("name", "friction_deg")}})
                    if obstacle.get("friction_deg") is not None:
                        # the obstacle's surface: its grain-obstacle friction angle
                        ov = deep_merge(ov, {"materials": {"pairs": {"grain-obstacle": {
                            "friction_deg": float(obstacle["friction_deg"])}}}})
                    if method == "cannon":
                        # the study sets the cannon's Fr through V_i = Fr sqrt(g h_i)
                        h = thickness_of(method, ov) if thickness_of else ov.get("cannon", {}).get("h_i", 0.04)
                        speed = speed_for_froude(fr, h, g)
                        ov = deep_merge(ov, {"cannon": {"V_i": speed}, "seed": int(seed)})
                    else:
                        # the slow drag's speed is set from its bed as the deposit made it
                        # (decks.scenes.slow_drag: U = Fr sqrt(g h_e), h_e measured on the path)
                        h = speed = None
                        ov = deep_merge(ov, {"drag": {"Fr": float(fr), "speed": None}, "seed": int(seed)})
                    if cohesive:
                        ov = deep_merge(ov, {"materials": {
                            "E_n_divided_by": float(sw.get("cohesive_stiffness_divisor", 10.0)),
                            "pairs": {"grain-grain": {"alpha_c": float(alpha)}}}})
                    elif alpha:
                        ov = deep_merge(ov, {"materials": {"pairs": {"grain-grain": {"alpha_c": float(alpha)}}}})
                    if method == "slow_drag" and bed_adhesion(ov) == "settled":
                        # the bed settles with the run's contact law: its own sample
                        dep = deep_merge(dep, settled_bed_overrides(ov))
                    sid = f"{method}_s{seed}_{short_hash(dep)}"
                    samples[sid] = {"method": method, "seed": seed, "overrides": dep}
                    rid = f"{method}_{obstacle['name']}_a{tag(alpha)}_Fr{tag(fr)}_s{seed}"
                    if rid in runs:
                        # a point asked for twice (param_check refuses duplicated values
                        # first); never let one run stand for two points silently
                        raise ValueError(f"sweep: run id {rid} stands for two points (obstacle "
                                         f"{obstacle['name']!r}, alpha_c {alpha!r}, Fr {fr!r}, seed {seed!r}): "
                                         "each value once in sweep.alpha_c, the Fr lists, seeds and obstacle names")
                    runs[rid] = {"scene": method, "sample": sid, "Fr": float(fr), "alpha_c": float(alpha),
                                 "obstacle": obstacle["name"], "seed": int(seed), "speed_m_s": speed,
                                 "thickness_m": h, "overrides": ov}
                    if any(e.get("reduction") for e in entries):
                        red = (config.get("reduction", {}) or {}).get("postproc", {}) or {}
                        for e in entries:
                            red = deep_merge(red, e.get("reduction") or {})
                        runs[rid]["reduction"] = red
    return samples, runs


def study_members(studies: list[dict]) -> dict[str, list[str]]:
    """obstacle name -> the studies that hold it; an obstacle in two studies
    must be given the same parameters in both (it is one set of runs)."""
    seen: dict[str, dict] = {}
    out: dict[str, list[str]] = {}
    for st in studies:
        for ob in st["obstacles"]:
            name = ob["name"]
            if name in seen and seen[name] != ob:
                raise ValueError(f"parametric.studies: obstacle {name!r} is given as {seen[name]} and, in "
                                 f"study {st['name']!r}, as {ob}: one name, one obstacle")
            seen[name] = ob
            out.setdefault(name, []).append(st["name"])
    return out
