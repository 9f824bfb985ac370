"""What every scene's deck shares: the template variables common to all
(materials, time step, grain sizes, output intervals, gravity), and the
writing of ``in.deck`` and its record ``params.yaml``.

Output files: ``force.csv``, ``dump/particles.<step>.txt`` (one file per
snapshot, columns :data:`PARTICLE_COLUMNS`, 10 digits),
``dump/contacts.<step>.txt`` when asked (dump local, columns
:data:`CONTACT_COLUMNS`, in params.yaml ``output.contact_columns``),
``thermo`` in log.liggghts, ``in.deck``, ``params.yaml`` (every value used,
the derived ones, and the deck's sha256).
"""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import yaml

from ..materials import choice_lines, grain_radii, material_lines, scene_materials
from ..params import ParameterError, merge, number, positive
from ..render import deck_hash, render_deck
from ..timestep import scene_time_step

#: Columns of ``dump/contacts.*.txt`` (compute pair/gran/local id force history delta);
#: with ``materials.choices.state_classification: overlap_rate`` the history
#: has ``delta_prev`` after ``state`` (:func:`contact_columns`).
CONTACT_COLUMNS = ["id1", "id2", "periodic", "fx", "fy", "fz", "delta_c", "state",
                   "fsx", "fsy", "fsz", "delta"]
#: the integer-valued columns of the contact dump, written "%.0f": dump local's
#: values are doubles, which "%d" prints as garbage (the others: %.10g)
_INT_CONTACT_COLUMNS = ("id1", "id2", "periodic", "state")


def local_dump_format(columns, int_columns) -> str:
    """A dump's ``dump_modify format`` for ``columns``: "%.0f" for those in
    ``int_columns`` (integer-valued doubles, see above), "%.10g" for the others."""
    return " ".join("%.0f" if c in int_columns else "%.10g" for c in columns)


def contact_columns(m) -> list[str]:
    """The contact dump's columns for materials ``m``."""
    if m.history_values == 5:
        return list(CONTACT_COLUMNS)
    i = CONTACT_COLUMNS.index("state") + 1
    return CONTACT_COLUMNS[:i] + ["delta_prev"] + CONTACT_COLUMNS[i:]
#: Columns of ``dump/particles.<step>.txt``.
PARTICLE_COLUMNS = ["id", "type", "radius", "x", "y", "z", "vx", "vy", "vz",
                    "omegax", "omegay", "omegaz", "c_ncontact"]


def step_count(seconds: float, dt: float) -> int:
    """Steps of ``dt`` s in ``seconds`` s (at least one)."""
    return max(1, int(round(seconds / dt)))


def output_intervals(p: dict, dt: float) -> dict:
    """Steps between force rows, thermo lines, dumps, contact dumps and restart files (0: none)."""
    o = {
        "force_every": int(number(p, "output.force_every", 1)),
        "thermo_every": int(number(p, "output.thermo_every", 1)),
        "dump_every": 0, "contacts_every": 0,
    }
    de = number(p, "output.dump_every_s", 0.0)
    ce = number(p, "output.contacts_every_s", 0.0)
    re_ = float(p.get("output", {}).get("restart_every_s") or 0.0)
    if re_ < 0:
        raise ParameterError(f"output.restart_every_s = {re_}, allowed >= 0")
    o["dump_every"] = step_count(de, dt) if de > 0 else 0
    o["contacts_every"] = step_count(ce, dt) if ce > 0 else 0
    o["restart_every"] = step_count(re_, dt) if re_ > 0 else 0
    return o


def common_deck_vars(p: dict) -> dict:
    """The template variables every scene deck uses (``d`` in the templates)."""
    ts = scene_time_step(p)
    m = scene_materials(p)
    r, rmin, rmax, rho = grain_radii(p)
    d = dict(ts)
    d["materials"] = material_lines(m, time_step_factor=float(p["materials"]["critical_time_step_factor"]),
                                    choices=False)
    d["choices"] = choice_lines(m)       # before pair_style ("" with the defaults)
    d["r_mean"], d["r_min"], d["r_max"], d["density"] = r, rmin, rmax, rho
    d["skin"] = positive(p, "neighbor_skin")
    d["out"] = output_intervals(p, ts["time_step"])
    d["gravity"] = positive(p, "gravity")
    d["particle_columns"] = " ".join(PARTICLE_COLUMNS[:-1]) + " c_ncontact"
    d["contact_columns"] = contact_columns(m)
    d["contact_format"] = local_dump_format(d["contact_columns"], _INT_CONTACT_COLUMNS)
    d["resume_from"] = p.get("resume_from")      # restart file: continue the flow phase
    return d


def gravity_vector(p: dict) -> list[float]:
    """The unit gravity (sin a, -cos a, 0) of the inclined flume."""
    a = math.radians(number(p, "flume.inclination_deg", 0.0, 90.0, hi_open=True))
    return [math.sin(a), -math.cos(a), 0.0]


def write_deck(scene: str, template: str, p: dict, d: dict, outdir: Path) -> Path:
    """Render ``template`` into ``outdir/in.deck`` and record ``params.yaml``;
    a continuation deck (``resume_from``) goes to ``in.resume.deck``, params.yaml untouched."""
    outdir.mkdir(parents=True, exist_ok=True)
    (outdir / "dump").mkdir(exist_ok=True)
    if d["out"].get("restart_every"):
        (outdir / "restart").mkdir(exist_ok=True)
    text = render_deck(template, {"p": p, "d": d})
    if d.get("resume_from"):
        # the continuation deck; params.yaml keeps the record of the fresh run
        deck = outdir / "in.resume.deck"
        deck.write_text(text)
        return deck
    deck = outdir / "in.deck"
    deck.write_text(text)
    record = copy.deepcopy(p)
    record["scene"] = scene
    record["derived"] = plain(d.get("record", {}))
    record["time_step"] = float(d["time_step"])
    record["time_step_info"] = {k: plain(d[k]) for k in ("dt_crit", "safe_step", "limiting_pair")}
    record["output"] = merge(record.get("output", {}), {
        "force_file": "force.csv", "particles": "dump/particles.<step>.txt",
        "particle_columns": PARTICLE_COLUMNS, "contact_columns": d["contact_columns"],
        "contacts": "dump/contacts.<step>.txt" if d["out"]["contacts_every"] else None,
        "dump_every_steps": d["out"]["dump_every"], "contacts_every_steps": d["out"]["contacts_every"]})
    record["deck_sha256"] = deck_hash(text)
    (outdir / "params.yaml").write_text(yaml.safe_dump(plain(record), sort_keys=False))
    return deck


def plain(v):
    """numpy scalars / arrays / paths -> plain YAML types."""
    if isinstance(v, dict):
        return {str(k): plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return [plain(x) for x in v.tolist()]
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, Path):
        return str(v)
    return v

