"""The study's full flume: 2 m at 43 degrees with a reservoir, a gate and the
obstacle at its lower end (full_flume.j2). After the run, ``fill.yaml``
(:func:`write_fill_record`).

Choices where the reference is silent: the reservoir is the upper
``reservoir.length`` of the flume, ending at the gate at
x = flume.length - flow_zone_length; the fill is deposited (lattice up to
fill_factor x the reservoir height, 1 m/s toward the base, ``fill.gravity``)
until at rest, then the grains not wholly under the plane through
(x_upper, height_upper) and (x_gate, height_at_gate) are removed (centres
above the plane moved r_max down; ``reservoir.cut``); with ``reservoir.lid`` a
PVC lid is put on that plane (kept during the flow), the gate fix is deleted
and the clock reset (t = 0 at the gate opening). Gravity g (sin a, -cos a, 0)
during the flow.
"""
from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np
import yaml

import meshes
from ..datafile import read_sample, write_atoms_data
from ..materials import friction_line, scene_materials
from ..obstacles import check_obstacle_in_flume, resolve_obstacle, write_obstacle_meshes
from ..params import ParameterError, number, positive, with_defaults
from ..samples import draw_radii, lattice
from ..timestep import scene_time_step
from .common import common_deck_vars, gravity_vector, step_count, write_deck

RESERVOIR_CUTS = ("grain_top", "grain_centre")


def check_full_flume(params: dict) -> dict:
    """Checked full-flume parameter set (obstacle resolved, the reservoir's x_gate, x_upper, volume derived)."""
    p = with_defaults("full_flume", params)
    scene_time_step(p)
    number(p, "flume.inclination_deg", 0.0, 90.0, hi_open=True)
    Lf = positive(p, "flume.length")
    W = positive(p, "flume.width")
    Hw = positive(p, "flume.wall_height")
    Lflow = positive(p, "flume.flow_zone_length")
    Lr = positive(p, "reservoir.length")
    hu = positive(p, "reservoir.height_upper")
    hg = positive(p, "reservoir.height_at_gate")
    if Lr + Lflow > Lf + 1e-12:
        raise ParameterError(f"reservoir.length = {Lr:g} m: reservoir + flow zone "
                             f"({Lflow:g} m) longer than the flume ({Lf:g} m)")
    if max(hu, hg) > Hw:
        raise ParameterError(f"reservoir.height_upper = {hu:g} m: above the walls ({Hw:g} m)")
    o = check_obstacle_in_flume(resolve_obstacle(p), W)
    if o["shape"] not in ("flat", "disc"):
        raise ParameterError(f"obstacle.shape = {o['shape']!r}: the full flume uses a screen")
    number(p, "obstacle.end_gap", 0.0)
    p["obstacle"] = o
    number(p, "fill.fill_factor", 1.0, 3.0)
    number(p, "fill.lattice_gap", 0.02, 1.0)
    number(p, "fill.initial_speed", 0.0)
    if p["fill"].get("friction_deg") is not None:
        number(p, "fill.friction_deg", 0.0, 90.0, hi_open=True)
    if p["fill"].get("gravity", "normal") not in ("normal", "inclined"):
        raise ParameterError(f"fill.gravity = {p['fill'].get('gravity')!r}: must be 'normal' or 'inclined'")
    src = p["fill"].get("from_data")
    if src is not None and p["fill"].get("friction_deg") is not None:
        raise ParameterError(f"fill.friction_deg = {p['fill']['friction_deg']:g}: a deposit's friction, "
                             f"but fill.from_data reads a fill and deposits none (set one of them to null)")
    if src is not None and not Path(src).is_file():
        raise ParameterError(f"fill.from_data = {src!r}: no such file (a fill.data of a full-flume run)")
    if not isinstance(p["reservoir"]["lid"], bool):
        raise ParameterError(f"reservoir.lid = {p['reservoir']['lid']!r}: must be true or false")
    if p["reservoir"]["cut"] not in RESERVOIR_CUTS:
        raise ParameterError(f"reservoir.cut = {p['reservoir']['cut']!r}: must be one of "
                             f"{', '.join(RESERVOIR_CUTS)}")
    gate = p.setdefault("gate", {})
    if gate.get("opening", "instant") not in ("instant", "lift"):
        raise ParameterError(f"gate.opening = {gate.get('opening')!r}: must be 'instant' or 'lift'")
    if gate.get("opening") == "lift":
        t_lift = positive(p, "gate.lift_height") / positive(p, "gate.lift_speed")
        if t_lift >= float(p["flow"]["duration"]):
            raise ParameterError(f"gate.lift_height / gate.lift_speed = {t_lift:g} s: the lift must end "
                                 f"before flow.duration ({float(p['flow']['duration']):g} s)")
    positive(p, "rest.ke_per_mass")
    positive(p, "rest.check_every_s")
    number(p, "rest.min_time", 0.0)
    positive(p, "rest.max_time")
    positive(p, "flow.duration")
    roi = positive(p, "flow.roi_height")
    if roi < Hw:
        raise ParameterError(f"flow.roi_height = {roi:g} m: below the wall height {Hw:g} m")
    x_gate = Lf - Lflow
    p["reservoir"]["x_gate"] = x_gate
    p["reservoir"]["x_upper"] = x_gate - Lr
    p["reservoir"]["volume"] = Lr * W * 0.5 * (hu + hg)
    return p


def render_full_flume(params: dict, outdir) -> Path:
    """Write in.deck, params.yaml, init.data (the reservoir's lattice; or fill.data, a copy of
    ``fill.from_data``), the obstacle's, gate's and lid's meshes in outdir."""
    p = check_full_flume(params)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    d = common_deck_vars(p)
    f, res, o = p["flume"], p["reservoir"], p["obstacle"]
    Lf, W = float(f["length"]), float(f["width"])
    xu, xg = float(res["x_upper"]), float(res["x_gate"])
    hu, hg = float(res["height_upper"]), float(res["height_at_gate"])
    ff = float(p["fill"]["fill_factor"])
    rng = np.random.default_rng(int(p["seed"]))
    rmax = d["r_max"]
    gap = float(p["fill"]["lattice_gap"])
    a = 2 * rmax * (1 + gap)
    lo0 = rmax * (1 + gap)
    top = ff * max(hu, hg)
    pts = lattice([xu + lo0, lo0, lo0], [xg - lo0, top, W - lo0], a, rng, 0.45 * gap * rmax)
    hx = hu + (hg - hu) * (pts[:, 0] - xu) / (xg - xu)
    pts = pts[(pts[:, 1] <= ff * hx) & (pts[:, 0] < xg - rmax) & (pts[:, 2] < W - rmax)
              & (pts[:, 0] > xu + rmax) & (pts[:, 2] > rmax)]
    radii = draw_radii(p, len(pts), rng)
    ob = write_obstacle_meshes(o, outdir, 0.0)       # placed below, once its extent is known
    x_front = Lf - float(o["end_gap"]) - ob["extent"]
    ob = write_obstacle_meshes(o, outdir, x_front)
    o["x_face"] = x_front
    o["x_rear"] = x_front + ob["extent"]
    gate_h = float(pts[:, 1].max() + 2 * rmax)
    meshes.write_stl(outdir / "meshes" / "gate.stl", meshes.gate(xg, W, gate_h))
    lid = res["lid"]
    # reservoir.cut: "grain_top" keeps the grains whose whole volume is under the
    # reservoir's top plane (centres r_max below it), so the box is the study's
    # 15 L and its gate 5 cm; "grain_centre" keeps centres under the plane and
    # puts the lid r_max above it (a box 2.5 mm taller: the earlier default)
    cut_depth = rmax if res["cut"] == "grain_top" else 0.0
    if lid:
        # on the plane of the grains' tops: the grains at rest under it touch it only once they move
        meshes.write_stl(outdir / "meshes" / "lid.stl",
                         meshes.reservoir_lid(xu, hu, xg, hg, W, offset=rmax - cut_depth))
    box = [[xu - 0.01, Lf + 0.01], [-0.01, max(float(p["flow"]["roi_height"]), gate_h + 0.01)],
           [-0.005, W + 0.005]]
    v0 = float(p["fill"]["initial_speed"])
    fill_from = p["fill"].get("from_data")
    if fill_from:
        # the flow starts from an earlier run's fill: its grains, not a new lattice
        data = Path(fill_from).read_bytes()
        if Path(fill_from).resolve() != (outdir / "fill.data").resolve():
            (outdir / "fill.data").write_bytes(data)
        fill_sha = hashlib.sha256(data).hexdigest()
    else:
        write_atoms_data(outdir / "init.data", radii, d["density"], pts, box, vel=[0.0, -v0, 0.0],
                         title="full flume reservoir lattice")
    dt = d["time_step"]
    # plane of the reservoir's top: through (xu, hu) and (xg, hg); normal pointing up
    nvec = meshes.reservoir_top_normal(xu, hu, xg, hg)
    d.update({
        "box": box, "gvec": gravity_vector(p), "obst": ob, "width": W, "x_upper": xu,
        "fill_gvec": [0.0, -1.0, 0.0] if p["fill"].get("gravity", "normal") == "normal" else gravity_vector(p),
        "x_gate": xg, "excess_point": (np.array([xu, hu, 0.0]) - cut_depth * nvec).tolist(),
        "excess_normal": nvec.tolist(),
        "check_every": step_count(float(p["rest"]["check_every_s"]), dt),
        "min_checks": int(math.ceil(float(p["rest"]["min_time"]) / float(p["rest"]["check_every_s"]))),
        "max_checks": int(math.ceil(float(p["rest"]["max_time"]) / float(p["rest"]["check_every_s"]))),
        "ke_threshold": float(p["rest"]["ke_per_mass"]),
        "n_steps": step_count(float(p["flow"]["duration"]), dt),
    })
    gate = p["gate"]
    d["fill_from"] = bool(fill_from)
    # fill.friction_deg: the grain-grain friction of the deposit only (a denser
    # fill), the pair's own restored before the opening
    mu_fill = p["fill"].get("friction_deg")
    d["fill_friction"] = d["flow_friction"] = None
    if mu_fill is not None and not fill_from:
        m = scene_materials(p)
        d["flow_friction"] = friction_line(m)
        m.per_pair["grain-grain"]["friction_deg"] = float(mu_fill)     # m is this deck's own copy
        d["fill_friction"] = friction_line(m)
    d["lid"] = ["lid"] if lid else []
    if gate.get("opening") == "lift":
        d["gate_lift_steps"] = step_count(float(gate["lift_height"]) / float(gate["lift_speed"]), dt)
    d["record"] = {"n_grains_initial": int(len(pts)), "box": box, "gate_height": gate_h,
                   "n_steps_flow": d["n_steps"], "obstacle_projected_area": ob["projected_area"]}
    if fill_from:
        # no lattice here: the grains are the earlier fill's; the deck names the copy, its content is here
        d["record"].update(n_grains_initial=None, fill_from_sha256=fill_sha)
    return write_deck("full_flume", "full_flume.j2", p, d, outdir)


def write_fill_record(p: dict, outdir: Path) -> dict:
    """After the run: ``fill.yaml``, the grains and mass of the fill after the excess removal."""
    s = read_sample(outdir / "fill.data")
    desc = {"n_grains": int(len(s["radius"])),
            "mass": float((4.0 / 3.0 * np.pi * s["radius"] ** 3 * s["density"]).sum()),
            "reservoir_volume": float(p["reservoir"]["volume"])}
    desc["solid_fraction"] = desc["mass"] / (float(p["grain"]["density"]) * desc["reservoir_volume"])
    (outdir / "fill.yaml").write_text(yaml.safe_dump(desc, sort_keys=False))
    return desc

