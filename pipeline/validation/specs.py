"""The validation runs as data: config/validation.yaml -> samples and runs
(pure functions, imported by workflow/rules/validation.smk, the validation
tables and the tests).

Every run is ``{"group", "scene", "sample", "overrides", ...}``:

- group ``cannon``: the cannon with the validation inputs, one per obstacle;
- group ``flume``: the full flume, ``reduced`` and ``full``; group ``flume_sensitivity``:
  variants of the full one (``full_flume.sensitivity``), started from its fill
  unless ``own_fill`` (the variant changes what the deposit reads: :func:`changes_the_fill`);
  group ``flume_replica``: the reduced one with other seeds (``full_flume.replicas``);
- group ``sve``: speed against error, ``knob`` and ``value`` (one knob varied
  around ``speed_vs_error.base``), ``is_reference`` for the knob's most
  faithful value;
- group ``stability``: the hard cases, ``expect`` one of ``ok``,
  ``python_guard`` (the Python check must refuse the step), ``liggghts_guard``
  (the deck's step is multiplied by ``timestep_factor`` after the Python
  check: the plugin must stop LIGGGHTS); ``dump_contacts`` (only when the
  case asks): the contacts dumped at the ledger lines, for the ledger with
  the energy stored in them.
"""
from __future__ import annotations

import copy
import json

from decks.scenes import merge as deep_merge  # the scenes' own merge
from postproc.validation.variants import changes_the_fill


def set_key(d: dict, dotted: str, value) -> dict:
    """A copy of ``d`` with ``d[a][b][c] = value`` for ``dotted = "a.b.c"``."""
    out = copy.deepcopy(d)
    cur = out
    parts = dotted.split(".")
    for p in parts[:-1]:
        cur = cur.setdefault(p, {})
    cur[parts[-1]] = value
    return out


def value_tag(v) -> str:
    """File-name-safe tag of a knob value: 0.25 -> 0p25, 2.466e-3 -> 0p002466."""
    s = f"{float(v):.6g}" if abs(float(v)) >= 1e-4 or float(v) == 0 else f"{float(v):.3e}"
    if float(s) != float(v):
        s = repr(float(v))  # the value exactly: two knob values never share a run id
    return s.replace(".", "p").replace("-", "m").replace("+", "")


def _sample_for(knob: dict, value, default: str) -> str:
    samples = knob.get("samples") or {}
    for k, s in samples.items():
        if abs(float(k) - float(value)) <= 1e-9 * max(1.0, abs(float(value))):
            return s
    return default


def expand(vc: dict) -> tuple[dict, dict]:
    """(samples, runs) of a validation config (dicts keyed by name)."""
    samples = {name: {"overrides": dict(ov)} for name, ov in (vc.get("samples") or {}).items()}
    runs: dict = {}
    cv = vc.get("cannon_validation")
    if cv:
        for ob in cv["obstacles"]:
            ov = deep_merge(cv.get("overrides", {}), {"obstacle": {"screen": ob}})
            runs[f"cannon_{ob}"] = {"group": "cannon", "scene": "cannon", "sample": cv["sample"],
                                    "obstacle": ob, "overrides": ov, "expect": "ok"}
    ff = vc.get("full_flume")
    if ff:
        for variant in ("reduced", "full"):
            if variant in ff:
                runs[f"flume_{variant}"] = {"group": "flume", "scene": "full_flume", "sample": None,
                                            "variant": variant, "overrides": dict(ff[variant] or {}),
                                            "D_o_list": list(ff.get("D_o_experiments", [])),
                                            "expect": "ok"}
        # the reduced flume again with other seeds (the lattice's jitter and the radii):
        # the run-to-run scatter of every figure
        for seed in (ff.get("replicas") or {}).get("seeds", []):
            if "reduced" not in ff:
                raise KeyError("full_flume.replicas: needs full_flume.reduced (the run replicated)")
            runs[f"flume_reduced_seed_{int(seed)}"] = {
                "group": "flume_replica", "scene": "full_flume", "sample": None, "variant": "reduced",
                "overrides": deep_merge(dict(ff["reduced"] or {}), {"seed": int(seed)}),
                "D_o_list": list(ff.get("D_o_experiments", [])), "expect": "ok", "seed": int(seed)}
        unknown = sorted(set(ff.get("departures") or []) - set(ff.get("sensitivity") or {}))
        if unknown:
            raise KeyError(f"full_flume.departures = {unknown}: not variants of full_flume.sensitivity "
                           f"({sorted(ff.get('sensitivity') or {})})")
        # variants of the full-size run, each started from its fill (fill.from_data, set by
        # the rule) unless it changes the fill
        for name, ov in (ff.get("sensitivity") or {}).items():
            full = dict(ff.get("full") or {})
            runs[f"flume_full_{name}"] = {"group": "flume_sensitivity", "scene": "full_flume", "sample": None,
                                          "variant": f"full_{name}",
                                          "own_fill": changes_the_fill(ov or {}, full),
                                          "overrides": deep_merge(full, ov or {}),
                                          "D_o_list": list(ff.get("D_o_experiments", [])),
                                          "expect": "ok"}
    sv = vc.get("speed_vs_error")
    if sv:
        base = sv.get("base", {})
        for kname, knob in sv["knobs"].items():
            for v in knob["values"]:
                ov = set_key(base, knob["key"], v)
                rid = f"sve_{kname}_{value_tag(v)}"
                runs[rid] = {"group": "sve", "scene": "cannon",
                             "sample": _sample_for(knob, v, sv["sample"]), "knob": kname,
                             "key": knob["key"], "value": v,
                             "is_reference": abs(float(v) - float(knob["reference"])) < 1e-12,
                             "overrides": ov, "expect": "ok", "plateau": sv.get("plateau", "auto")}
        # identical parameter sets (the base appears in several knobs) run once
        seen: dict = {}
        for rid, r in runs.items():
            if r["group"] != "sve":
                continue
            key = (r["sample"], _canon(r["overrides"]))
            r["same_as"] = seen.setdefault(key, rid)
    st = vc.get("stability")
    if st:
        for cname, case in st["cases"].items():
            ov = deep_merge(st.get("base", {}), case.get("overrides", {}))
            runs[f"stab_{cname}"] = {"group": "stability", "scene": "cannon", "sample": st["sample"],
                                     "case": cname, "overrides": ov,
                                     "expect": case.get("expect", "ok"),
                                     "timestep_factor": float(case.get("timestep_factor", 1.0))}
            if case.get("dump_contacts"):
                # the contacts at the ledger lines: the ledger with their stored energy
                runs[f"stab_{cname}"]["dump_contacts"] = True
    for r in runs.values():
        if r.get("sample") and r["sample"] not in samples:
            raise KeyError(f"run uses sample {r['sample']!r}, not in samples: {sorted(samples)}")
    return samples, runs


def _canon(d) -> str:
    return json.dumps(d, sort_keys=True, default=float)


def runs_of(runs: dict, group: str) -> list[str]:
    """Names of the runs of ``group`` that must be computed (duplicates skipped)."""
    return sorted(r for r, v in runs.items() if v["group"] == group and v.get("same_as", r) == r)
