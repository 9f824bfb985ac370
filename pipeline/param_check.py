"""A config's keys and values checked before the first job starts.

The pipeline's configs hold scene parameters (``scene_defaults``, ``samples``,
the sweep's obstacles; the validation config's overrides) that the JSON
schemas (workflow/schemas/) leave free: here every key must be a parameter of
the scene it goes to (decks/defaults.yaml, :func:`decks.params.default_params`)
and every value of a sweep's runs passes the scenes' own checks, those that
need no deposit made yet (:func:`decks.scenes.check_params`): the deposit's
for each sample, the cannon's and the slow drag's for each run (given a
stand-in sample of one grain, so their checks of the deposit itself pass; the
deposit is made later), and the materials, time step and output intervals of
every deck (:func:`decks.scenes.common.common_deck_vars`).  Each problem is
named by its dotted key in the config, with its value, e.g.::

    scene_defaults.cannon.cannon.feed_lenght = 0.45: unknown key (did you mean feed_length?)
    scene_defaults.cannon.materials.pairs.grain-grain.e_n = 1.5, allowed <= 1

The Snakefile calls :func:`check_keys` (the schema's own keys, with the
nearest known ones; :mod:`pipeline.schema_keys`) before Snakemake's schema validation, and
workflow/rules/common.smk :func:`check_config` before the sweep is expanded
and :func:`check_sweep` after; workflow/rules/validation.smk calls
:func:`check_validation`.  Each raises :class:`ConfigError` listing every
problem found, so that a bad config stops the dry run and no job starts.
"""
from __future__ import annotations

import copy
import json
import re
import tempfile
from functools import lru_cache
from pathlib import Path

import yaml

import meshes
from decks import scenes
# the problems' wording, and the schema-key check: modules of their own,
# importable from here as before (the Snakefile calls param_check.check_keys)
from pipeline.config_errors import ConfigError, _hint, _raise, _short, _unique
from decks.datafile import write_atoms_data
from decks.params import DEFAULTS_FILE, ParameterError, default_params, lookup, merge
from pipeline.schema_keys import check_keys
from decks.scenes.common import common_deck_vars
from decks.scenes.slow_drag import SETTLED_BED_KEYS

__all__ = ["ConfigError", "unknown_keys", "check_keys", "config_problems", "check_config",
           "sweep_problems", "check_sweep", "validation_problems", "check_validation", "known_params"]

#: the type pairs a scene's ``materials.pairs`` takes, and each pair's keys
PAIRS = ("grain-grain", "grain-wall", "grain-obstacle")
PAIR_KEYS = ("e_n", "friction_deg", "alpha_c")
METHODS = ("cannon", "slow_drag")
#: what a given screen sets (meshes.SCREENS: shape, width, height)
SCREEN_KEYS = ("shape", "width", "height")


# ---------------------------------------------------------------------------
# the scenes' parameter sets
# ---------------------------------------------------------------------------

@lru_cache(maxsize=None)
def _known(scene: str) -> dict:
    if scene == "common":
        p = yaml.safe_load(Path(DEFAULTS_FILE).read_text())["common"]
    else:
        p = default_params(scene)
    pairs = p.get("materials", {}).get("pairs")
    if pairs is not None:
        # every pair takes e_n, friction_deg and alpha_c (0 but grain-grain: scene_materials)
        p["materials"]["pairs"] = {k: {**{q: None for q in PAIR_KEYS}, **pairs.get(k, {})} for k in PAIRS}
    return p


def known_params(scene: str) -> dict:
    """The parameter tree of ``scene`` (``common``: the keys every scene has):
    decks/defaults.yaml, each ``materials.pairs`` entry with all of
    :data:`PAIR_KEYS` (a fresh dict)."""
    return copy.deepcopy(_known(scene))


def unknown_keys(params: dict, defaults: dict, prefix: str = "") -> list[str]:
    """Messages for the keys of ``params`` that ``defaults`` (a scene's
    parameter tree, :func:`known_params`) does not have, at any level, each
    named by ``prefix`` + its dotted path, with its value and the nearest known
    keys; also for a mapping given where the scene has a value, and a value
    where it has a mapping (a section).  Keys whose default is null or a list
    take any value here (the scenes check them)."""
    out: list[str] = []
    if not isinstance(params, dict):
        return [f"{prefix.rstrip('.')} = {_short(params)}: must be a mapping"
                f" (of {', '.join(sorted(defaults))})"]
    for k, v in params.items():
        path = f"{prefix}{k}"
        if k not in defaults:
            out.append(f"{path} = {_short(v)}: unknown key{_hint(k, defaults)}")
            continue
        d = defaults[k]
        if isinstance(d, dict):
            if isinstance(v, dict):
                out += unknown_keys(v, d, path + ".")
            else:
                out.append(f"{path} = {_short(v)}: must be a mapping (the scene's section of "
                           f"{', '.join(sorted(d))})")
        elif isinstance(v, dict):
            out.append(f"{path} = {_short(v)}: must be a value, not a mapping "
                       f"(the scene's default: {_short(d)})")
    return out


def _has(d, parts) -> bool:
    for p in parts:
        if not isinstance(d, dict) or p not in d:
            return False
        d = d[p]
    return True


# ---------------------------------------------------------------------------
# a sweep config: keys
# ---------------------------------------------------------------------------

def _section(config: dict, *keys) -> dict:
    d = config
    for k in keys:
        d = (d or {}).get(k) if isinstance(d, dict) else None
    return d if isinstance(d, dict) else {}


def _set_by_sweep(cohesive: bool) -> dict:
    """Scene keys the sweep sets in every run (a config's own value would be
    overwritten, or worse, kept in some runs only): dotted key -> by what."""
    keys = {
        "scene": "the pipeline (each rule's scene)",
        "sample": "the pipeline (the deposit's sample.data; a deposit's size is samples.<method>.sample)",
        "seed": "sweep.seeds",
        "cannon.V_i": "sweep.Fr (V_i = Fr sqrt(g h_i))",
        "drag.speed": "sweep.Fr (speed = Fr sqrt(g h), h the bed's thickness)",
        "materials.pairs.grain-grain.alpha_c": "sweep.alpha_c",
    }
    if cohesive:
        keys["materials.E_n_divided_by"] = "sweep.cohesive_stiffness_divisor (cohesive_stiffness is on)"
    return keys


def _cohesive(sw: dict) -> bool:
    c = sw.get("cohesive_stiffness", "auto")
    if c == "auto":
        return any(float(a) > 0 for a in sw.get("alpha_c") or [])
    return bool(c)


def _fr_points(sw: dict):
    """(config key, method, Fr) of the sweep's points, as pipeline.sweep.sweep_points."""
    fr_min = float(sw.get("fr_cannon_min", 1.6))
    by = sw.get("Fr_by_method")
    if by:
        return [(f"sweep.Fr_by_method.{m}[{i}]", m, float(fr))
                for m in ("slow_drag", "cannon") for i, fr in enumerate(by.get(m) or [])]
    return [(f"sweep.Fr[{i}]", "cannon" if float(fr) >= fr_min else "slow_drag", float(fr))
            for i, fr in enumerate(sw.get("Fr") or [])]


def config_problems(config: dict) -> list[str]:
    """The problems of a sweep config found without expanding it: unknown or
    misplaced scene keys (``scene_defaults``, ``samples``, the sweep's
    obstacles), keys the sweep itself sets, duplicate obstacle names, Fr
    outside its method's range, fit ranges upside down, an empty sweep."""
    out: list[str] = []
    sw = _section(config, "sweep")
    sd = _section(config, "scene_defaults")
    smp = _section(config, "samples")
    points = _fr_points(sw)
    methods = sorted({m for _, m, _ in points}) or list(METHODS)
    cohesive = _cohesive(sw)
    set_by = _set_by_sweep(cohesive)
    # scene_defaults.<scene> and samples.<method>: the scene's own keys
    for name, scene in (("common", "common"), ("deposit", "deposit"), ("cannon", "cannon"),
                        ("slow_drag", "slow_drag")):
        if name in sd:
            out += unknown_keys(sd[name], known_params(scene), f"scene_defaults.{name}.")
    for m in METHODS:
        if m in smp:
            out += unknown_keys(smp[m], known_params("deposit"), f"samples.{m}.")
    # sweep.by_alpha_c: the same keys as samples.<method> and scene_defaults.<method>
    for i, e in enumerate(sw.get("by_alpha_c") or []):
        if not isinstance(e, dict) or e.get("method") not in METHODS:
            continue
        at = f"sweep.by_alpha_c[{i}]."
        out += unknown_keys(e.get("samples") or {}, known_params("deposit"), at + "samples.")
        out += unknown_keys(e.get("scene_defaults") or {}, known_params(e["method"]), at + "scene_defaults.")
        for key, by in set_by.items():
            parts = key.split(".")
            if _has(e.get("scene_defaults") or {}, parts):
                out.append(f"{at}scene_defaults.{key} = {_short(lookup(e['scene_defaults'], parts))}: "
                           f"set by {by}, not here")
        computed = {float(a) for a in sw.get("alpha_c") or []}
        for j, a in enumerate(e.get("alpha_c") or []):
            if not any(abs(float(a) - c) <= 1e-12 for c in computed):
                out.append(f"{at}alpha_c[{j}] = {a:g}: not one of sweep.alpha_c "
                           f"({', '.join(f'{c:g}' for c in sorted(computed))}): the entry would set no run")
    # keys the sweep sets itself: a config's value would be overwritten
    for name in ("common", "cannon", "slow_drag"):
        d = sd.get(name)
        if isinstance(d, dict):
            for key, by in set_by.items():
                parts = key.split(".")
                if _has(d, parts) and _has(known_params(name), parts):
                    out.append(f"scene_defaults.{name}.{key} = {_short(lookup(d, parts))}: set by {by}, not here")
    for prefix, d in [("scene_defaults.deposit.", sd.get("deposit"))] + \
                     [(f"samples.{m}.", smp.get(m)) for m in METHODS]:
        if isinstance(d, dict):
            for key in ("seed", "scene"):
                if key in d:
                    out.append(f"{prefix}{key} = {_short(d[key])}: set by "
                               f"{'sweep.seeds' if key == 'seed' else 'the pipeline'}, not here")
    # a settled slow-drag bed takes its run's adhesion and stiffness (pipeline.sweep.settled_bed_overrides):
    # the same keys given to its deposit would be overwritten
    settled = [("scene_defaults.slow_drag.", sd.get("slow_drag"))] + \
        [(f"sweep.by_alpha_c[{i}].scene_defaults.", e.get("scene_defaults"))
         for i, e in enumerate(sw.get("by_alpha_c") or [])
         if isinstance(e, dict) and e.get("method") == "slow_drag"]
    settled = [at for at, d in settled if isinstance(d, dict) and d.get("bed_adhesion") == "settled"]
    if settled:
        deposit_sections = [("samples.slow_drag.", smp.get("slow_drag"))] + \
            [(f"sweep.by_alpha_c[{i}].samples.", e.get("samples"))
             for i, e in enumerate(sw.get("by_alpha_c") or [])
             if isinstance(e, dict) and e.get("method") == "slow_drag"]
        for prefix, d in deposit_sections:
            for key in SETTLED_BED_KEYS:
                parts = key.split(".")
                if isinstance(d, dict) and _has(d, parts):
                    out.append(f"{prefix}{key} = {_short(lookup(d, parts))}: set from each run's own value "
                               f"in a settled bed ({settled[0]}bed_adhesion = 'settled'), not here")
    # the sweep's obstacles: the scenes' obstacle keys, unique names
    obstacle_keys = {}
    for m in methods:
        obstacle_keys.update(known_params(m)["obstacle"])
    names: dict = {}
    for i, ob in enumerate(sw.get("obstacles") or []):
        if not isinstance(ob, dict):
            continue
        params = {k: v for k, v in ob.items() if k not in ("name", "friction_deg")}
        out += unknown_keys(params, obstacle_keys, f"sweep.obstacles[{i}].")
        name = ob.get("name")
        if name in names:
            out.append(f"sweep.obstacles[{i}].name = {_short(name)}: also the name of "
                       f"sweep.obstacles[{names[name]}] (names must be unique: they are part of the run ids)")
        names.setdefault(name, i)
        # a name that is a screen's means that screen: the table's label must not lie
        scr = meshes.SCREENS.get(name)
        if scr is not None and ob.get("screen") != name:
            given = {k: ob.get(k) for k in ("screen", "shape", "width", "height") if ob.get(k) is not None}
            if given and given != {"screen": name}:
                geom = dict(zip(("shape", "width", "height"), scr))
                if ob.get("screen") or any(k in given and given[k] != v for k, v in geom.items()):
                    out.append(f"sweep.obstacles[{i}].name = {_short(name)} is the screen {name} "
                               f"({geom['shape']} {geom['width']:g} x {geom['height']:g} m), but the obstacle "
                               f"given is {_short(given)}: rename it, or give screen: {name}")
    # each method's Fr range (Fr_by_method: the cannon from fr_cannon_min up, the slow drag below)
    fr_min = float(sw.get("fr_cannon_min", 1.6))
    if sw.get("Fr_by_method") and not sw.get("methods_outside_range", False):
        for key, m, fr in points:
            if m == "cannon" and fr < fr_min:
                out.append(f"{key} = {fr:g}: below sweep.fr_cannon_min = {fr_min:g}, the cannon's range "
                           "starts there (a slower flow is the slow drag's; sweep.methods_outside_range: true runs it on purpose)")
            if m == "slow_drag" and fr > fr_min:
                out.append(f"{key} = {fr:g}: above sweep.fr_cannon_min = {fr_min:g}, the slow drag's range "
                           "ends there (a faster flow is the cannon's; sweep.methods_outside_range: true runs it on purpose)")
    # every point asked for is a run: a value given twice would be one run silently
    lists = [(key, v) for key, _, v in points] + \
        [(f"sweep.{k}[{i}]", v) for k in ("alpha_c", "seeds") for i, v in enumerate(sw.get(k) or [])]
    seen: dict = {}
    for key, v in lists:
        group = key.rsplit("[", 1)[0]
        try:
            fv = float(v)
        except (TypeError, ValueError):
            continue  # the schema names a value that is not a number
        if (group, fv) in seen:
            out.append(f"{key} = {_short(v)}: the same value as {seen[group, fv]}: each point once "
                       "(one run per value)")
        seen.setdefault((group, fv), key)
    if not points and sw:
        out.append(f"sweep: no run ({'Fr_by_method gives no Fr' if sw.get('Fr_by_method') else 'no Fr'})")
    for key in ("alpha_c", "obstacles", "seeds"):
        if key in sw and not sw[key]:
            out.append(f"sweep.{key} = []: no run")
    for i, r in enumerate(_section(config, "reduction").get("fit_ranges") or []):
        if isinstance(r, list) and len(r) == 2 and all(isinstance(x, (int, float)) for x in r) and r[0] >= r[1]:
            out.append(f"reduction.fit_ranges[{i}] = {_short(r)}: the lower bound must be below the upper")
    return _unique(out)


def check_config(config: dict, where: str = "config") -> None:
    """:func:`config_problems`, raised as a :class:`ConfigError`."""
    _raise(where, config_problems(config))


# ---------------------------------------------------------------------------
# a sweep config: values, with the scenes' own checks
# ---------------------------------------------------------------------------

_LEADING_KEY = re.compile(r"^([A-Za-z_][\w-]*(?:\.[A-Za-z_][\w-]*)*)")


def _locate(msg: str, sources) -> str | None:
    """``msg`` (a ParameterError's, which starts with the scene key) renamed to
    the config key that set it: ``sources`` are ``(config prefix, scene path,
    dict)``, the highest priority first; None if no source sets the key."""
    m = _LEADING_KEY.match(msg)
    if not m:
        return None
    parts = m.group(1).split(".")
    rest = msg[m.end():]
    for prefix, under, d in sources:
        n = len(under)
        if parts[:n] == list(under) and len(parts) > n and _has(d, parts[n:]):
            return prefix + ".".join(parts[n:]) + rest
    return None


class _StandIn:
    """A one-grain sample file for the scenes' run checks (their checks of the
    deposit itself then pass: the deposit is made and checked by its run)."""

    def __enter__(self):
        self._dir = tempfile.TemporaryDirectory(prefix="param_check_")
        r = 1e-4
        self.path = write_atoms_data(Path(self._dir.name) / "sample.data", [r], 2500.0,
                                     [[r, r, r]], [[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]],
                                     title="param_check stand-in")
        return self

    def __exit__(self, *exc):
        self._dir.cleanup()


def _scene_checks(scene: str, params: dict, stand_in: Path | None) -> dict:
    """The scene's checks of ``params`` (ParameterError); the checked set."""
    if scene == "deposit":
        p = scenes.check_params(scene, params)
    elif scene in ("cannon", "slow_drag"):
        p = scenes.check_params(scene, merge(params, {"sample": str(stand_in)}))
    else:
        raise ParameterError(f"scene = {scene!r}: not a scene of the sweep")
    common_deck_vars(p)           # materials, time step, skin, output intervals, gravity
    return p


def _obstacle_index(sw: dict, name) -> int | None:
    for i, ob in enumerate(sw.get("obstacles") or []):
        if isinstance(ob, dict) and ob.get("name") == name:
            return i
    return None


def _run_sources(config: dict, run: dict) -> list:
    sw = config.get("sweep") or {}
    sd = _section(config, "scene_defaults")
    i = _obstacle_index(sw, run.get("obstacle"))
    src = []
    if i is not None:
        ob = {k: v for k, v in sw["obstacles"][i].items() if k != "name"}
        src.append((f"sweep.obstacles[{i}].", ("obstacle",), ob))
    src += [(f"scene_defaults.{run['scene']}.", (), sd.get(run["scene"]) or {}),
            ("scene_defaults.common.", (), sd.get("common") or {})]
    return src


def _sample_sources(config: dict, sample: dict) -> list:
    sd = _section(config, "scene_defaults")
    m = sample.get("method")
    return [(f"samples.{m}.", (), _section(config, "samples", m)),
            ("scene_defaults.deposit.", (), sd.get("deposit") or {}),
            ("scene_defaults.common.", (), sd.get("common") or {})]


def _representatives(runs: dict, samples: dict) -> list[str]:
    """The runs to check: of those that differ only in their seed and speed
    (V_i, drag.speed: Fr), the slowest and the fastest (the scenes' checks of a
    speed are its sign and the duration it gives), so that a sweep of hundreds
    of runs is checked in a fraction of a second."""
    groups: dict = {}
    for rid, r in runs.items():
        ov = copy.deepcopy(r["overrides"])
        ov.pop("seed", None)
        speed = (ov.get("cannon") or {}).pop("V_i", None) if r["scene"] == "cannon" else \
            (ov.get("drag") or {}).pop("speed", None)
        dep = dict((samples.get(r.get("sample")) or {}).get("overrides") or {})
        dep.pop("seed", None)
        key = json.dumps([r["scene"], dep, ov], sort_keys=True, default=str)
        groups.setdefault(key, []).append((float(speed or 0.0), rid))
    out = []
    for members in groups.values():
        members.sort()
        out += _unique([members[0][1], members[-1][1]])
    return out


def sweep_problems(config: dict, samples: dict, runs: dict) -> list[str]:
    """The problems of the expanded sweep (:func:`pipeline.sweep.expand`): the
    scenes' own checks of every sample and run, each error named by the config
    key that set the value (else by the sample or run; a screen with a
    conflicting shape or size among them); a slow-drag bed longer or wider
    than its mould."""
    out: list[str] = []
    if not runs:
        out.append("sweep: no run")
    unplaced: dict = {}
    deposits: dict = {}

    def checked(scene, overrides, sample, src, label, what):
        """The scene's checks; a problem named by its config key, else kept by label."""
        try:
            return _scene_checks(scene, overrides, sample)
        except (ParameterError, KeyError, TypeError, ValueError) as e:
            msg = str(e)
            at = _locate(msg, src)
            if at:
                out.append(at)
            else:
                unplaced.setdefault(f"{label}: {msg}", []).append(what)
            return None

    with _StandIn() as stand_in:
        for sid, s in samples.items():
            dep = checked("deposit", s["overrides"], None, _sample_sources(config, s), "deposit", f"sample {sid}")
            if dep is not None:
                deposits[sid] = dep
        for rid in _representatives(runs, samples):
            r = runs[rid]
            p = checked(r["scene"], r["overrides"], stand_in.path, _run_sources(config, r), r["scene"], f"run {rid}")
            dep = deposits.get(r.get("sample"))
            if p is not None and r["scene"] == "slow_drag" and dep is not None:
                out += _bed_in_mould(config, r, p, dep)
    for msg, ids in unplaced.items():
        more = f" (and {len(ids) - 1} more)" if len(ids) > 1 else ""
        out.append(f"{ids[0]}{more}: {msg}")
    # a run's own reduction (a sweep.by_alpha_c entry's): the reductions' checks
    from postproc.run import check_postproc      # here: postproc needs decks at import
    seen = set()
    for rid, r in runs.items():
        red = r.get("reduction")
        key = json.dumps(red, sort_keys=True, default=str)
        if red is None or key in seen:
            continue
        seen.add(key)
        try:
            check_postproc(red)
        except ValueError as e:
            out.append(f"run {rid} (sweep.by_alpha_c ... reduction): {e}")
    return _unique(out)


def _bed_in_mould(config: dict, run: dict, p: dict, dep: dict) -> list[str]:
    """The slow drag's bed is its deposit sample in its mould: a sample longer
    or wider than the slow drag's mould cannot fit it (check_slow_drag
    refuses it when the run starts, once the deposit is made)."""
    out = []
    rmax = float(dep["grain"]["mean_radius"]) * (1 + float(dep["grain"]["radius_spread"]))
    for axis in ("length", "width"):
        size, mould = float(dep["sample"][axis]), float(p["mould"][axis])
        if size > mould + 2 * rmax:
            msg = (f"sample.{axis} = {size:g} m: the slow drag's bed does not fit its mould "
                   f"(mould.{axis} = {mould:g} m)")
            out.append(_locate(msg, _sample_sources(config, {"method": "slow_drag"}))
                       or f"run {run.get('scene')} sample {run.get('sample')}: {msg}")
    return out


def check_sweep(config: dict, samples: dict, runs: dict, where: str = "config") -> None:
    """Refuse a sweep config (:class:`ConfigError`, every problem listed) whose
    keys are not the scenes' (:func:`config_problems`) or whose samples and
    runs (``pipeline.sweep.expand(config)``) fail the scenes' own checks
    (:func:`sweep_problems`)."""
    problems = config_problems(config)
    _raise(where, problems)
    _raise(where, sweep_problems(config, samples, runs))


# ---------------------------------------------------------------------------
# the validation config (workflow/scripts/validate_specs.py)
# ---------------------------------------------------------------------------

def _dotted_key_problem(key, tree: dict, where: str) -> str | None:
    parts = str(key).split(".")
    node = tree
    for i, part in enumerate(parts):
        if not isinstance(node, dict) or part not in node:
            known = node if isinstance(node, dict) else {}
            done = ".".join(parts[:i])
            hint = _hint(part, known)
            return f"{where} = {_short(key)}: {part!r} is not a key of the cannon scene" \
                   f"{' section ' + done if done else ''}{hint}"
        node = node[part]
    if isinstance(node, dict):
        return f"{where} = {_short(key)}: a section of the cannon scene, not a value"
    return None


def validation_problems(vc: dict) -> list[str]:
    """Unknown scene keys of a validation config (config/validation.yaml), as
    workflow/scripts/validate_specs.expand uses them: deposit samples,
    cannon overrides (cannon_validation, speed_vs_error, stability, and each
    knob's key), full-flume overrides (full_flume.reduced, full, sensitivity)."""
    out: list[str] = []
    for name, ov in _section(vc, "samples").items():
        out += unknown_keys(ov or {}, known_params("deposit"), f"samples.{name}.")
    cv = _section(vc, "cannon_validation")
    if "overrides" in cv:
        out += unknown_keys(cv["overrides"] or {}, known_params("cannon"), "cannon_validation.overrides.")
    ff = _section(vc, "full_flume")
    flume = known_params("full_flume")
    for variant in ("reduced", "full"):
        if variant in ff:
            out += unknown_keys(ff[variant] or {}, flume, f"full_flume.{variant}.")
    for name, ov in (ff.get("sensitivity") or {}).items():
        out += unknown_keys(ov or {}, flume, f"full_flume.sensitivity.{name}.")
    cannon = known_params("cannon")
    sv = _section(vc, "speed_vs_error")
    if "base" in sv:
        out += unknown_keys(sv["base"] or {}, cannon, "speed_vs_error.base.")
    for kname, knob in (sv.get("knobs") or {}).items():
        if isinstance(knob, dict) and "key" in knob:
            p = _dotted_key_problem(knob["key"], cannon, f"speed_vs_error.knobs.{kname}.key")
            if p:
                out.append(p)
    st = _section(vc, "stability")
    if "base" in st:
        out += unknown_keys(st["base"] or {}, cannon, "stability.base.")
    for cname, case in (st.get("cases") or {}).items():
        if isinstance(case, dict) and "overrides" in case:
            out += unknown_keys(case["overrides"] or {}, cannon, f"stability.cases.{cname}.overrides.")
    return _unique(out)


def check_validation(vc: dict, where: str = "config/validation.yaml") -> None:
    """:func:`validation_problems`, raised as a :class:`ConfigError`."""
    _raise(where, validation_problems(vc))
