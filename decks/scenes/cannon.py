"""The granular cannon on an inclined flume (cannon.j2).

Choices where the reference is silent: the deposit sample is cut at ``h_i``
(grains whose centre is above a cut height are dropped, the cut height chosen
so that the cut sample's thickness, as :func:`decks.samples.describe_sample`
measures it, is h_i), stretched along X (flow direction only, so its
thickness and lateral structure are kept) to the solid fraction ``Phi_i``
(which must not exceed the sample's), tiled along X to ``feed_length`` and
placed with its front at ``D_tir`` upstream of the obstacle's most upstream
point (``x_face``: the face of a flat obstacle, the apex of a wedge, the
vertex of an arc). The feeding zone is ``x < x_face - D_tir`` (grain
centres): there ``fix setforce 0 0 0 region feed`` (defined after gravity and
walls) cancels gravity and contact forces, so those grains keep V_i exactly;
a grain leaves the zone once and for all (the zone is fixed, the grains move
downstream). Idle feed grains are left out of the neighbour lists, ghosts,
walls and gravity (:func:`feed_exclusion_plan`, ``cannon.feed_exclusion``).
Gravity g (sin a, -cos a, 0).

Cohesive-run switches (decision 0030, defaults as before them):
``cannon.cohesive_start`` ``fresh`` (the placed sample's contacts start at
the launch, t = 0) or ``relaxed`` (:func:`relax_plan`: the placed sample
first rests ``relax_time`` s with the run's adhesion, walls and obstacle on,
two end walls at its back and front and no feeding zone yet, under
``relax_gravity``; then the end walls go and every grain gets the
velocity (V_i, 0, 0) (its rotation kept) and ``reset_timestep 0``: the flow's steps, times
and outputs are those of a fresh start, its contacts those of the rest);
``cannon.feed_adhesion`` true (one grain type) or false (:func:`feed_type_plan`:
feed grains are type 4, no adhesion with type 1, and turn type 1 at the
first chunk boundary after they leave the feeding zone).

``instrument`` (the validation's stability runs, :func:`instrument_plan`):
an energy ledger and overlap monitor written to ``ledger.csv`` every
``energy_ledger_every`` steps (columns :data:`LEDGER_COLUMNS`), gravity on
every grain (``gravity_on_all``: the idle feed grains too, whose potential
energy the ledger counts; setforce cancels it in the feeding zone, so the
motion is the same), and the deck's ``timestep`` line multiplied by
``timestep_factor`` after the Python check of the step (the plugin's guard
must then stop the run; step counts and output intervals stay those of the
accepted step).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..datafile import read_sample, write_atoms_data
from ..materials import FEED_TYPE, grain_radii, material_lines, scene_materials, with_feed_type
from ..obstacles import check_obstacle_in_flume, resolve_obstacle, write_obstacle_meshes
from ..params import ParameterError, number, positive, with_defaults
from ..samples import describe_sample, remove_overlaps, sample_file, sample_seen_from_run
from ..timestep import critical_time_step, scene_time_step
from .common import common_deck_vars, gravity_vector, local_dump_format, step_count, write_deck


def place_cannon_sample(sample: dict, h_i: float, phi_i: float, feed_length: float,
                        width: float, r_mean: float) -> dict:
    """Cut, stretch, tile and centre a deposit sample for the cannon.

    Returns ``{radius, density, pos}`` with the sample's back at x = 0 (grain
    surfaces), its front at x = feed_length, centred in z on width / 2.
    Raises ParameterError when the sample cannot give h_i, Phi_i or width.
    """
    r = sample["radius"]
    pos = sample["pos"]
    desc = describe_sample(sample)
    if desc["thickness"] < h_i - 1e-9:
        raise ParameterError(f"cannon.h_i = {h_i:g} m: the sample is only "
                             f"{desc['thickness']:.4g} m thick (deposit a thicker one)")
    if desc["width"] > width + 1e-9:
        raise ParameterError(f"sample: {desc['width']:.4g} m wide (grain surfaces), does not fit "
                             f"the flume width {width:g} m")
    # cut height of the centres such that the cut sample's thickness (the
    # describe_sample estimator) is h_i
    lo, hi = h_i - 3 * r_mean, h_i + r_mean
    for _ in range(30):
        yc = 0.5 * (lo + hi)
        keep = pos[:, 1] <= yc
        sub = {"radius": r[keep], "pos": pos[keep], "density": sample["density"][keep]}
        if describe_sample(sub)["thickness"] > h_i:
            hi = yc
        else:
            lo = yc
    keep = pos[:, 1] <= lo
    r, pos, dens = r[keep], pos[keep].copy(), sample["density"][keep]
    vol = float((4.0 / 3.0 * np.pi * r ** 3).sum())
    rmax = float(r.max())
    E = float(pos[:, 0].max() - pos[:, 0].min())
    seam = 2.04 * rmax
    # N V / ((s E + seam) W h) = Phi_i
    s = (vol / (phi_i * width * h_i) - seam) / E
    phi_cut = vol / ((E + seam) * width * h_i)
    if s < 1.0:
        raise ParameterError(f"cannon.Phi_i = {phi_i:g}: above the sample's solid fraction "
                             f"{phi_cut:.4g} at h_i = {h_i:g} m")
    pos[:, 0] = (pos[:, 0] - pos[:, 0].min()) * s + rmax
    period = s * E + seam
    ntile = int(math.ceil(feed_length / period))
    P, R, D = [], [], []
    for k in range(ntile):
        q = pos.copy()
        q[:, 0] += k * period
        P.append(q), R.append(r), D.append(dens)
    P, R, D = np.concatenate(P), np.concatenate(R), np.concatenate(D)
    keep = P[:, 0] + R <= feed_length
    P, R, D = P[keep], R[keep], D[keep]
    P[:, 2] += width / 2 - 0.5 * (sample["pos"][:, 2].min() + sample["pos"][:, 2].max())
    P = remove_overlaps(P, R, [-np.inf, 0.0, 0.0], [np.inf, np.inf, width])
    return {"radius": R, "density": D, "pos": P, "stretch": s, "solid_fraction_cut": phi_cut,
            "period": period, "cut_height": float(lo)}


def feed_exclusion_plan(x_feed_m: float, V_i_m_s: float, dt_s: float, n_steps: int,
                        r_max_m: float, skin_m: float, chunk_travel_m: float) -> dict:
    """Chunks of the cannon's idle-feed exclusion.

    Feed grains move rigidly at V_i with every force cancelled; one can touch
    a free grain (x > x_feed) only within 2 R_max (+ skin, to be in the
    neighbour list) of x_feed.  A grain upstream of x_active at the start of a
    chunk of N steps cannot get there before the chunk ends:
    x_active = x_feed - 2 R_max - skin - 1.1 V_i dt N.  N is the number of
    steps for the feed to travel ``chunk_travel_m``.
    """
    n = max(1, int(chunk_travel_m / (V_i_m_s * dt_s)))
    x_active = x_feed_m - 2.0 * r_max_m - skin_m - 1.1 * V_i_m_s * dt_s * n
    return {"chunk_steps": n, "n_chunks": max(1, -(-n_steps // n)), "x_active": x_active}


#: values of ``cannon.cohesive_start`` and ``cannon.relax_gravity``
COHESIVE_STARTS = ("fresh", "relaxed")
RELAX_GRAVITIES = ("normal", "flume")
#: columns of ``relax.csv`` (the relaxed start's kinetic energy)
RELAX_COLUMNS = "time_s,ke_per_mass_J_kg,erot_per_mass_J_kg"


def cohesive_switches(p: dict) -> dict:
    """The checked cohesive-run switches of a cannon parameter set:
    ``{cohesive_start, relax_time, relax_gravity, feed_adhesion}`` (ParameterError
    naming the key and its allowed values)."""
    c = p["cannon"]
    start = c.get("cohesive_start", "fresh")
    if start not in COHESIVE_STARTS:
        raise ParameterError(f"cannon.cohesive_start = {start!r}: allowed {', '.join(map(repr, COHESIVE_STARTS))}")
    grav = c.get("relax_gravity", "normal")
    if grav not in RELAX_GRAVITIES:
        raise ParameterError(f"cannon.relax_gravity = {grav!r}: allowed {', '.join(map(repr, RELAX_GRAVITIES))}")
    relax_time = positive(p, "cannon.relax_time")
    fa = c.get("feed_adhesion", True)
    if not isinstance(fa, bool):
        raise ParameterError(f"cannon.feed_adhesion = {fa!r}: must be true or false")
    if start == "relaxed" and c.get("feed_exclusion", True):
        raise ParameterError("cannon.cohesive_start = 'relaxed' needs cannon.feed_exclusion: false "
                             "(an idle feed grain is left out of the neighbour lists, and its "
                             "contacts' history with it: the relaxed contacts would start afresh "
                             "when it rejoins the active group)")
    return {"cohesive_start": start, "relax_time": relax_time, "relax_gravity": grav,
            "feed_adhesion": fa}


def relax_plan(relax_time_s: float, dt_s: float, g: float, incl_rad: float, gravity: str,
               check_every: int) -> dict:
    """The relaxed start: ``{n_steps, every, gravity, gvec}``: steps of ``dt_s`` in
    ``relax_time_s``, relax.csv's interval (the thermo interval, at least 20 rows),
    and the relaxation's gravity (``normal``: g cos a along -y; ``flume``: the flume's)."""
    n = step_count(relax_time_s, dt_s)
    every = max(1, min(int(check_every), n // 20 or 1))
    if gravity == "normal":
        return {"n_steps": n, "every": every, "gravity": g * math.cos(incl_rad), "gvec": [0.0, -1.0, 0.0]}
    return {"n_steps": n, "every": every, "gravity": g,
            "gvec": [math.sin(incl_rad), -math.cos(incl_rad), 0.0]}


def feed_type_plan(p: dict, time_step_s: float, chunk_steps: int) -> dict:
    """``cannon.feed_adhesion: false``: the material lines with the feed type 4
    (:func:`decks.materials.with_feed_type`), its chunk (steps between two
    retypings) and the time step checked with the four types (the feed pairs are
    the grain's, but for alpha_c = 0 with type 1: the limiting pair and dt_crit
    are those of the three types; ParameterError if not)."""
    m = with_feed_type(scene_materials(p))
    r, rmin, rmax, rho = grain_radii(p)
    dt_crit, pair = critical_time_step(m, {"grain": (rmin, rmax, rho), FEED_TYPE: (rmin, rmax, rho)})
    factor = float(p["materials"]["critical_time_step_factor"])
    if time_step_s > factor * dt_crit * (1 + 1e-12):
        raise ParameterError(f"cannon.feed_adhesion = false: time step {time_step_s:.4g} s is above the "
                             f"safe step {factor * dt_crit:.4g} s of the four types (pair {pair})")
    return {"type": 4, "chunk_steps": int(chunk_steps), "dt_crit": dt_crit, "limiting_pair": pair,
            "materials": material_lines(m, time_step_factor=factor)}


#: columns of ``ledger.csv`` (``instrument.energy_ledger_every``)
LEDGER_COLUMNS = "time_s,atoms,ke_J,erot_J,pe_J,w_feed_J,max_overlap_m"
#: and with ``instrument.contacts_at_ledger``: the feed constraint's power at the line
#: (w_feed_J is its rectangle-rule integral, sum of P_k dt; the trapezoid rule, the
#: one of velocity Verlet's work, is w_feed_J - P_n dt / 2 up to a constant)
LEDGER_CONTACT_COLUMNS = LEDGER_COLUMNS + ",p_feed_W"


def instrument_plan(p: dict) -> dict:
    """The checked ``instrument`` options of a cannon parameter set:
    ``{energy_ledger_every: int | None, gravity_on_all: bool, timestep_factor: float}``."""
    ins = p.get("instrument") or {}
    every = ins.get("energy_ledger_every")
    if every is not None and (isinstance(every, bool) or not isinstance(every, int) or every < 1):
        raise ParameterError(f"instrument.energy_ledger_every = {every!r}: must be null or a positive "
                             "whole number of steps")
    on_all = ins.get("gravity_on_all", False)
    if not isinstance(on_all, bool):
        raise ParameterError(f"instrument.gravity_on_all = {on_all!r}: must be true or false")
    factor = positive({"instrument": {"timestep_factor": ins.get("timestep_factor", 1.0)}},
                      "instrument.timestep_factor")
    contacts = ins.get("contacts_at_ledger", False)
    if not isinstance(contacts, bool):
        raise ParameterError(f"instrument.contacts_at_ledger = {contacts!r}: must be true or false")
    if contacts and every is None:
        raise ParameterError("instrument.contacts_at_ledger = true: needs instrument.energy_ledger_every "
                             "(the contacts are dumped at the ledger's lines)")
    return {"energy_ledger_every": every, "gravity_on_all": on_all, "timestep_factor": factor,
            "contacts_at_ledger": contacts}


#: the plane walls of the cannon (fix, the axis of their normal, the sign of the normal, the
#: plane's position key: 0 or the flume width) whose forces the ledger's contact dumps keep
LEDGER_PLANES = (("w_base", "y", 1.0, "0"), ("w_zlo", "z", 1.0, "0"), ("w_zhi", "z", -1.0, "width"))


def ledger_contacts_plan(m, every: int, width_m: float) -> dict:
    """The contact dumps at the ledger lines (``instrument.contacts_at_ledger``),
    every ``every`` steps: grain pairs (the scene's contact dump,
    ``dump/contacts.<step>.txt``), the obstacle's mesh contacts (compute
    wall/gran/local, which lists mesh contacts only: ``dump/obstacle_contacts.<step>.txt``)
    and, for the plane walls (base, side walls), the force of each wall on the
    grains touching it (``store_force``: ``dump/plane_forces.<step>.txt``; the
    stored energy of a non-adhesive contact follows from its force and overlap,
    postproc.contact_energy.plane_energy_J)."""
    hist = ["delta_c", "state", "n0x", "n0y", "n0z"] + (["delta_prev"] if m.history_values == 6 else []) \
        + ["fsx", "fsy", "fsz"]
    obstacle = ["mesh_id", "tri_id", "id1", "fx", "fy", "fz"] + hist + ["delta"]
    # store_force keeps each wall's force in a per-atom property named force_<fix>
    planes = ["id", "radius", "y", "z"] + [f"f_force_{w}[{k}]" for w, *_ in LEDGER_PLANES for k in (1, 2, 3)]
    return {"every": int(every), "obstacle_columns": obstacle,
            "obstacle_format": local_dump_format(obstacle, ("mesh_id", "tri_id", "id1", "state")),
            "plane_columns": planes,
            "plane_format": local_dump_format(planes, ("id",)),
            "planes": [{"fix": w, "axis": ax, "normal_sign": sg, "position_m": width_m if pos == "width" else 0.0}
                       for w, ax, sg, pos in LEDGER_PLANES],
            "files": {"pairs": "dump/contacts.<step>.txt", "obstacle": "dump/obstacle_contacts.<step>.txt",
                      "planes": "dump/plane_forces.<step>.txt"}}


def check_cannon(params: dict, run_dir=None) -> dict:
    """Checked cannon parameter set (obstacle resolved, derived values added);
    ``run_dir``: the run folder a relative ``sample`` is read from."""
    p = with_defaults("cannon", params)
    scene_time_step(p)
    W = positive(p, "flume.width")
    number(p, "flume.inclination_deg", 0.0, 90.0, hi_open=True)
    o = check_obstacle_in_flume(resolve_obstacle(p), W)
    p["obstacle"] = o
    V = positive(p, "cannon.V_i")
    h = positive(p, "cannon.h_i")
    number(p, "cannon.Phi_i", 0.0, 0.74, lo_open=True)
    positive(p, "cannon.D_tir")
    L = positive(p, "cannon.feed_length")
    number(p, "cannon.tail", 0.0)
    positive(p, "cannon.pass_margin")
    roi = positive(p, "cannon.roi_height")
    positive(p, "cannon.upstream_margin")
    if not isinstance(p["cannon"].get("feed_exclusion", True), bool):
        raise ParameterError(f"cannon.feed_exclusion = {p['cannon']['feed_exclusion']!r}: must be true or false")
    number(p, "cannon.feed_exclusion_chunk", 0.0, 0.05, lo_open=True)
    cohesive_switches(p)
    if roi <= max(h, o["height"] + o["elevation"]):
        raise ParameterError(f"cannon.roi_height = {roi:g} m: must be above the flow and the obstacle")
    if p["cannon"].get("duration") is None:
        p["cannon"]["duration"] = L / V + float(p["cannon"]["tail"])
    positive(p, "cannon.duration")
    instrument_plan(p)
    sample_file(p, run_dir)
    return p


def render_cannon(params: dict, outdir) -> Path:
    """Write in.deck, params.yaml, sample_placed.data (the fed sample at V_i) and the obstacle's meshes in outdir."""
    outdir = Path(outdir)
    p = check_cannon(params, outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    sample = sample_seen_from_run(p, outdir)
    d = common_deck_vars(p)
    c = p["cannon"]
    W = float(p["flume"]["width"])
    o = p["obstacle"]
    placed = place_cannon_sample(read_sample(sample), float(c["h_i"]), float(c["Phi_i"]),
                                 float(c["feed_length"]), W, d["r_mean"])
    x_back = 0.0
    x_front = x_back + float(c["feed_length"]) + float(c["D_tir"])
    pos = placed["pos"].copy()
    x_feed = x_front - float(c["D_tir"])
    ob = write_obstacle_meshes(o, outdir, x_front)
    x_rear = x_front + ob["extent"]
    o["x_face"] = x_front
    o["x_rear"] = x_rear
    box = [[x_back - float(c["upstream_margin"]), x_rear + float(c["pass_margin"])],
           [-0.005, float(c["roi_height"])], [-0.005, W + 0.005]]
    V = float(c["V_i"])
    sw = cohesive_switches(p)
    relaxed = sw["cohesive_start"] == "relaxed"
    fa = sw["feed_adhesion"]
    # relaxed: the sample rests before the launch (velocities given in the deck);
    # feed_adhesion false: a fourth atom type in the data file (the deck sets it)
    data_kw = {} if fa else {"ntypes": 4}
    write_atoms_data(outdir / "sample_placed.data", placed["radius"], placed["density"], pos, box,
                     vel=[0.0 if relaxed else V, 0.0, 0.0], title="cannon sample", **data_kw)
    g = gravity_vector(p)
    dt = d["time_step"]
    d.update({"box": box, "gvec": g, "x_feed": x_feed, "obst": ob, "width": W,
              "n_steps": step_count(float(c["duration"]), dt), "V_i": V})
    d["feed_exclusion"] = feed_exclusion_plan(x_feed, V, dt, d["n_steps"], d["r_max"], d["skin"],
                                              float(c["feed_exclusion_chunk"])) \
        if c.get("feed_exclusion", True) else None
    a = math.radians(float(p["flume"]["inclination_deg"]))
    d["relax"] = relax_plan(sw["relax_time"], dt, d["gravity"], a, sw["relax_gravity"],
                            d["out"]["thermo_every"]) if relaxed else None
    if relaxed:
        # the end walls of the rest: the sample's back (grain surfaces at x >= 0) and front (x_feed)
        d["relax"].update({"columns": RELAX_COLUMNS, "x_back": x_back, "x_front": x_feed})
    d["feed_type"] = None
    if not fa:
        # the chunks of the retyping: the exclusion's when it is on, else the same rule
        n_chunk = d["feed_exclusion"]["chunk_steps"] if d["feed_exclusion"] else \
            feed_exclusion_plan(x_feed, V, dt, d["n_steps"], d["r_max"], d["skin"],
                                float(c["feed_exclusion_chunk"]))["chunk_steps"]
        ft = feed_type_plan(p, dt, n_chunk)
        d["materials"] = ft.pop("materials")
        ft["n_chunks"] = max(1, -(-d["n_steps"] // n_chunk))
        ft["lag_s"] = n_chunk * dt
        ft["lag_feed_travel_m"] = n_chunk * dt * V
        d["feed_type"] = ft
    # the flow's chunk loop: the exclusion's, else the retyping's (None: one run)
    d["chunks"] = d["feed_exclusion"] or (
        {"chunk_steps": d["feed_type"]["chunk_steps"], "n_chunks": d["feed_type"]["n_chunks"]}
        if d["feed_type"] else None)
    ins = instrument_plan(p)
    d["ledger"] = {"every": ins["energy_ledger_every"], "sin_a": math.sin(a), "cos_a": math.cos(a),
                   "columns": LEDGER_CONTACT_COLUMNS if ins["contacts_at_ledger"] else LEDGER_COLUMNS,
                   "contacts": None} if ins["energy_ledger_every"] else None
    if ins["contacts_at_ledger"]:
        if not fa:
            raise ParameterError("instrument.contacts_at_ledger = true: needs cannon.feed_adhesion true "
                                 "(feed grains change type in the run; the contact dumps do not say it)")
        every = ins["energy_ledger_every"]
        if d["out"]["contacts_every"] not in (0, every):
            raise ParameterError(f"instrument.contacts_at_ledger = true: the contacts are dumped every "
                                 f"{every} steps (the ledger's); output.contacts_every_s asks for "
                                 f"{d['out']['contacts_every']}")
        d["out"]["contacts_every"] = every
        d["ledger"]["contacts"] = ledger_contacts_plan(scene_materials(p), every, W)
    d["gravity_on_all"] = ins["gravity_on_all"]
    if ins["timestep_factor"] != 1.0:
        # the step as the deck writes it (10 digits), times the factor: after the Python check
        d["time_step_in_deck"] = float(f"{dt:.10g}") * ins["timestep_factor"]
    rho_bulk = float(c["Phi_i"]) * d["density"]
    area = o["width"] * min(o["height"], float(c["h_i"]))
    d["record"] = {"n_grains": int(len(pos)), "x_feed": x_feed, "box": box,
                   "sample_stretch": placed["stretch"],
                   "sample_solid_fraction_cut": placed["solid_fraction_cut"],
                   "tile_period": placed["period"], "n_steps": d["n_steps"],
                   "sample_cut_height": placed["cut_height"],
                   "obstacle_projected_area": ob["projected_area"],
                   "force_scale_N": 0.5 * rho_bulk * V * V * area,
                   "force_scale_note": "0.5 rho Phi V_i^2 l_o min(h_o, h_i)",
                   "feed_exclusion": d["feed_exclusion"]}
    if relaxed:
        d["record"]["relax"] = {"n_steps": d["relax"]["n_steps"], "gravity_m_s2": d["relax"]["gravity"],
                                "gravity_vector": d["relax"]["gvec"], "end_walls_x": [x_back, x_feed],
                                "ke_file": "relax.csv", "ke_every_steps": d["relax"]["every"]}
    if d["feed_type"]:
        d["record"]["feed_type"] = {k: d["feed_type"][k] for k in
                                    ("type", "chunk_steps", "n_chunks", "lag_s", "lag_feed_travel_m",
                                     "dt_crit", "limiting_pair")}
    if "time_step_in_deck" in d:
        d["record"]["time_step_in_deck"] = d["time_step_in_deck"]
    if d["ledger"] and d["ledger"].get("contacts"):
        lc = d["ledger"]["contacts"]
        d["record"]["ledger_contacts"] = {k: lc[k] for k in ("every", "files", "obstacle_columns",
                                                             "plane_columns", "planes")}
    return write_deck("cannon", "cannon.j2", p, d, outdir)

