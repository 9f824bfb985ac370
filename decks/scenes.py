"""The study's scenes as LIGGGHTS decks: parameter sets, validation, rendering.

Scenes (../shared/reference/scenes.md) and their templates in decks/templates:

- ``deposit``    (deposit.j2)    gravity deposit of a polydisperse sample in a
  rectangular mould until at rest, then removal of the wall layer; writes
  ``sample.data`` (LAMMPS data file, 16 digits) and ``sample.yaml``.
- ``cannon``     (cannon.j2)     granular cannon on an inclined flume.
- ``slow_drag``  (slow_drag.j2)  flat obstacle pushed through a static bed.
- ``full_flume`` (full_flume.j2) the 2 m flume with reservoir and gate.

Each has ``render_<scene>(params, outdir) -> Path``, ``validate_<scene>(params)``;
``default_params(scene)`` gives the study's values (decks/defaults.yaml) and
``run_scene(scene, params, outdir, np)`` renders and runs.

Frame (all scenes): X along the flow (the flow goes toward +X, toward the
obstacle), Y normal to the base (base y = 0), Z across (walls z = 0 and
z = W, obstacle centred at W/2).  The inclined scenes (cannon, full flume) use
gravity g (sin a, -cos a, 0); the horizontal ones (deposit, slow drag) use
(0, -g, 0).  Atom types: 1 grain, 2 wall (PVC base/side walls, mould walls,
gate), 3 obstacle.  Flat walls are LIGGGHTS primitive planes (exact and
cheaper than meshes); the obstacle and the gate are ASCII STL meshes written
in ``outdir/meshes``.

Choices where the reference is silent (also in each template's header):

- Time step: ``time_step_fraction * dt_crit`` (dt_crit of
  :func:`decks.timestep.critical_time_step`, the plugin's own rule), checked
  against ``critical_time_step_factor * dt_crit`` before LIGGGHTS starts.
- Deposit: grains start on a loose cubic lattice (spacing 2 R_max (1+gap),
  small random offsets) above the mould floor, moving down at 1 m/s; radii
  uniform in R_m (1 +- spread).  Rest: kinetic energy per unit mass (of the
  translation, ``ke``) below ``rest.ke_per_mass``.  The wall layer: grains whose
  centre is closer than ``trim`` to a trimmed mould wall.
- Cannon sample: the deposit sample is cut at ``h_i`` (grains whose centre is
  above a cut height are dropped, the cut height chosen so that the cut
  sample's thickness, as :func:`describe_sample` measures it, is h_i), stretched along X (flow direction only, so its
  thickness and lateral structure are kept) to the solid fraction ``Phi_i``
  (which must not exceed the sample's), tiled along X to ``feed_length`` and
  placed with its front at ``D_tir`` upstream of the obstacle's most upstream
  point (``x_face``: the face of a flat obstacle, the apex of a wedge, the
  vertex of an arc).  The feeding zone is ``x < x_face - D_tir`` (grain
  centres): there ``fix setforce 0 0 0 region feed`` (defined after gravity
  and walls) cancels gravity and contact forces, so those grains keep V_i
  exactly; a grain leaves the zone once and for all (the zone is fixed, the
  grains move downstream).
- Deletion (cannon, full flume): the simulation box is the region of interest;
  grains leaving it (behind the obstacle's rear + ``pass_margin``, above
  ``roi_height``, back upstream past the sample, or out of the flume's lower
  end) are removed by LIGGGHTS at the next re-neighbouring
  (``thermo_modify lost ignore``); ``thermo`` prints the atom count.
- Obstacle force: one ``fix mesh/surface/stress`` per planar face for wedge
  and arc shapes (their X force is split into the face-normal part
  fn = sum_f (F_f . n_f) n_f,x and the tangential rest ft = fx - fn; a contact
  on an edge is counted with the face that holds the triangle); flat and disc
  obstacles are one mesh.  Columns of force.csv: ``time_s,fx_N,fy_N,fz_N`` and
  ``fn_N,ft_N`` for non-flat shapes; the slow drag adds ``x_face_m``.
- Samples read back (cannon, slow drag) have their resting overlaps removed
  by :func:`remove_overlaps` (moves of ~1e-5 m): the data file does not carry
  the walton contact history, and a plastic overlap read back as a fresh
  contact would release a spurious k1 delta^2 / 2 per contact.
- Slow drag: the obstacle moves toward -X (so that, in its frame, grains come
  from -X as in the cannon, and the drag force is +X).  Grains overlapping its
  start position are removed.  Gravity (0, -g, 0).
- Full flume: the reservoir is the upper ``reservoir.length`` of the flume,
  ending at the gate at x = flume.length - flow_zone_length; the fill is
  deposited (lattice up to fill_factor x the reservoir height, 1 m/s toward the
  base, flume gravity) until at rest, then the grains not wholly under the
  plane through (x_upper, height_upper) and (x_gate, height_at_gate) are
  removed (centres above the plane moved r_max down; ``reservoir.cut``), with
  ``reservoir.lid`` a PVC lid is put on that plane (kept during the flow),
  the gate fix is deleted and the clock reset (t = 0 at the gate opening).
- Output files: ``force.csv``, ``dump/particles.<step>.txt`` (one file per
  snapshot, columns id type radius x y z vx vy vz omegax omegay omegaz
  c_ncontact, 10 digits), ``dump/contacts.<step>.txt`` when asked (dump local,
  columns in params.yaml ``output.contact_columns``), ``thermo`` in
  log.liggghts, ``in.deck``, ``params.yaml``.
- Processor grid: ``processors 1 1 *`` (split across the channel, Z) for the
  cannon, slow drag and full flume; ``* 1 1`` (along the mould) for the deposit.
"""
from __future__ import annotations

import copy
import hashlib
import math
import os
from pathlib import Path

import numpy as np
import yaml

import meshes
from .materials import Materials, ParameterError, friction_line, material_lines
from .render import render_deck, deck_hash
from .run import LiggghtsError, run_deck
from .timestep import critical_time_step

DEFAULTS_FILE = Path(__file__).resolve().parent / "defaults.yaml"
SCENES = ("deposit", "cannon", "slow_drag", "full_flume")
#: reservoir.cut of the full flume: which grains of the fill the reservoir's top plane keeps
RESERVOIR_CUTS = ("grain_top", "grain_centre")
TYPES = ("grain", "wall", "obstacle")
#: Columns of ``dump/contacts.*.txt`` (compute pair/gran/local id force history delta).
CONTACT_COLUMNS = ["id1", "id2", "periodic", "fx", "fy", "fz", "delta_c", "state",
                   "fsx", "fsy", "fsz", "delta"]
PARTICLE_COLUMNS = ["id", "type", "radius", "x", "y", "z", "vx", "vy", "vz",
                    "omegax", "omegay", "omegaz", "c_ncontact"]

__all__ = [
    "SCENES", "ParameterError", "default_params", "merge", "cohesive_variant",
    "validate_deposit", "validate_cannon", "validate_slow_drag", "validate_full_flume",
    "sample_path", "sample_file",
    "render_deposit", "render_cannon", "render_slow_drag", "render_full_flume",
    "render_scene", "run_scene", "read_sample", "write_atoms_data", "describe_sample",
    "place_cannon_sample", "remove_overlaps", "scene_materials", "scene_time_step",
]


# ---------------------------------------------------------------------------
# parameter sets
# ---------------------------------------------------------------------------

def merge(base: dict, override: dict | None) -> dict:
    """Deep merge: ``override`` values replace those of ``base`` (dicts merged)."""
    out = copy.deepcopy(base)
    for k, v in (override or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def default_params(scene: str) -> dict:
    """The study's parameter set of ``scene`` (a fresh dict)."""
    if scene not in SCENES:
        raise ParameterError(f"scene = {scene!r}, allowed {', '.join(SCENES)}")
    d = yaml.safe_load(DEFAULTS_FILE.read_text())
    return merge(d["common"], d[scene])


def cohesive_variant(params: dict, alpha_c: float) -> dict:
    """The cohesive-run version of ``params`` (parameters.yaml cohesive_runs):
    stiffness moduli divided by 10, adhesion ratio ``alpha_c`` grain-grain only."""
    return merge(params, {"materials": {"E_n_divided_by": 10.0,
                                        "pairs": {"grain-grain": {"alpha_c": float(alpha_c)}}}})


def _get(p: dict, key: str):
    cur = p
    for part in key.split("."):
        if not isinstance(cur, dict) or part not in cur or cur[part] is None:
            raise ParameterError(f"{key}: missing value")
        cur = cur[part]
    return cur


def _num(p: dict, key: str, lo=None, hi=None, lo_open=False, hi_open=False) -> float:
    v = _get(p, key)
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ParameterError(f"{key} = {v!r}: not a number") from None
    if not math.isfinite(x):
        raise ParameterError(f"{key} = {v!r}: not finite")
    if lo is not None and (x < lo or (lo_open and x == lo)):
        raise ParameterError(f"{key} = {x:g}, allowed {'>' if lo_open else '>='} {lo:g}")
    if hi is not None and (x > hi or (hi_open and x == hi)):
        raise ParameterError(f"{key} = {x:g}, allowed {'<' if hi_open else '<='} {hi:g}")
    return x


def _pos(p, key):
    return _num(p, key, 0.0, lo_open=True)


def scene_materials(p: dict) -> Materials:
    """Materials (types grain, wall, obstacle) of a parameter set."""
    mp = _get(p, "materials")
    div = _num(p, "materials.E_n_divided_by", 0.0, lo_open=True)
    # the study lowers every stiffness (walls included) in its cohesive runs;
    # wall_E_n_divided_by keeps the PVC walls stiffer (a documented departure:
    # at E_n/10 grains under a cohesive dead zone sink up to 2 R into the base)
    wall_div = div if mp.get("wall_E_n_divided_by") is None else \
        _num(p, "materials.wall_E_n_divided_by", 0.0, lo_open=True)
    per_type = {}
    for t in TYPES:
        _pos(p, f"materials.{t}.E_n")
        _num(p, f"materials.{t}.nu", 0.0)
        per_type[t] = {"E_n": float(mp[t]["E_n"]) / (wall_div if t == "wall" else div),
                       "nu": float(mp[t]["nu"])}
    pairs = {}
    for key, v in _get(p, "materials.pairs").items():
        pairs[key] = dict(v)
    for key in ("grain-grain", "grain-wall", "grain-obstacle"):
        if key not in pairs:
            raise ParameterError(f"materials.pairs.{key}: missing value")
        _num(p, f"materials.pairs.{key}.e_n", 0.0, 1.0, lo_open=True)
        _num(p, f"materials.pairs.{key}.friction_deg", 0.0, 90.0, hi_open=True)
        if key != "grain-grain" and float(pairs[key].get("alpha_c", 0.0)) != 0.0:
            raise ParameterError(f"materials.pairs.{key}.alpha_c = {pairs[key]['alpha_c']}: "
                                 "only grain-grain contacts are adhesive in the study")
    _num({"a": pairs["grain-grain"].get("alpha_c", 0.0)}, "a", 0.0)
    # wall/obstacle pairs never touch each other: any valid value
    for a, b in (("wall", "wall"), ("wall", "obstacle"), ("obstacle", "obstacle")):
        pairs.setdefault(f"{a}-{b}", {"e_n": 0.5, "friction_deg": 0.0})
    m = Materials(list(TYPES), per_type, pairs)
    m.validate()
    return m


def _radii(p: dict) -> tuple[float, float, float, float]:
    r = _pos(p, "grain.mean_radius")
    s = _num(p, "grain.radius_spread", 0.0, 0.5, hi_open=True)
    rho = _pos(p, "grain.density")
    return r, r * (1 - s), r * (1 + s), rho


def scene_time_step(p: dict) -> dict:
    """{time_step, dt_crit, safe_step, limiting_pair} in s; checks the step."""
    m = scene_materials(p)
    r, rmin, rmax, rho = _radii(p)
    dt_crit, pair = critical_time_step(m, {"grain": (rmin, rmax, rho)})
    factor = _num(p, "materials.critical_time_step_factor", 0.0, 1.0, lo_open=True)
    safe = factor * dt_crit
    if p.get("time_step") is not None:
        dt = _pos(p, "time_step")
        key = "time_step"
    else:
        dt = _num(p, "time_step_fraction", 0.0, lo_open=True) * dt_crit
        key = "time_step_fraction"
    if dt > safe * (1 + 1e-12):
        raise ParameterError(
            f"{key}: time step {dt:.4g} s is above the safe step {safe:.4g} s "
            f"(= {factor:g} x dt_crit {dt_crit:.4g} s, pair {pair})")
    return {"time_step": dt, "dt_crit": dt_crit, "safe_step": safe, "limiting_pair": pair}


def _grain_volume_mean(r: float, s: float) -> float:
    """Mean sphere volume for radii uniform in r (1 +- s): E[(1+u)^3] = 1 + s^2."""
    return 4.0 / 3.0 * math.pi * r ** 3 * (1.0 + s * s)


def _steps(seconds: float, dt: float) -> int:
    return max(1, int(round(seconds / dt)))


def _output(p: dict, dt: float) -> dict:
    o = {
        "force_every": int(_num(p, "output.force_every", 1)),
        "thermo_every": int(_num(p, "output.thermo_every", 1)),
        "dump_every": 0, "contacts_every": 0,
    }
    de = _num(p, "output.dump_every_s", 0.0)
    ce = _num(p, "output.contacts_every_s", 0.0)
    re_ = float(p.get("output", {}).get("restart_every_s") or 0.0)
    if re_ < 0:
        raise ParameterError(f"output.restart_every_s = {re_}, allowed >= 0")
    o["dump_every"] = _steps(de, dt) if de > 0 else 0
    o["contacts_every"] = _steps(ce, dt) if ce > 0 else 0
    o["restart_every"] = _steps(re_, dt) if re_ > 0 else 0
    return o


# ---------------------------------------------------------------------------
# samples (LAMMPS data files of atom_style granular)
# ---------------------------------------------------------------------------

def write_atoms_data(path, radius, density, pos, box, vel=None, omega=None,
                     ntypes: int = 3, title: str = "sample") -> Path:
    """A LAMMPS data file (atom_style granular: id type diameter density x y z)."""
    path = Path(path)
    n = len(radius)
    lines = [f"LIGGGHTS data file: {title}", "", f"{n} atoms", f"{ntypes} atom types", ""]
    for (lo, hi), ax in zip(box, "xyz"):
        lines.append(f"{lo:.16e} {hi:.16e} {ax}lo {ax}hi")
    lines += ["", "Atoms", ""]
    body = np.column_stack([np.arange(1, n + 1), np.ones(n), 2 * np.asarray(radius),
                            np.broadcast_to(density, (n,)), np.asarray(pos)])
    out = ["\n".join(lines), "\n"]
    out.append("\n".join(f"{int(a)} {int(b)} {c:.16e} {d:.16e} {x:.16e} {y:.16e} {z:.16e}"
                         for a, b, c, d, x, y, z in body))
    out.append("\n")
    if vel is not None:
        vel = np.broadcast_to(np.asarray(vel, dtype=float), (n, 3))
        om = np.zeros((n, 3)) if omega is None else np.asarray(omega, dtype=float)
        out.append("\nVelocities\n\n")
        out.append("\n".join(f"{i + 1} {v[0]:.16e} {v[1]:.16e} {v[2]:.16e} {w[0]:.16e} "
                             f"{w[1]:.16e} {w[2]:.16e}" for i, (v, w) in enumerate(zip(vel, om))))
        out.append("\n")
    path.write_text("".join(out))
    return path


def read_sample(path) -> dict:
    """Atoms of a data file (written by LIGGGHTS write_data or
    :func:`write_atoms_data`): ``{id, type, radius, density, pos (n,3), box}``."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"sample = {str(path)!r}: no such file")
    text = path.read_text().splitlines()
    box = [[0.0, 0.0] for _ in range(3)]
    n = None
    start = None
    for i, line in enumerate(text):
        s = line.split("#")[0].strip()
        if s.endswith(" atoms") and n is None:
            n = int(s.split()[0])
        for k, ax in enumerate("xyz"):
            if s.endswith(f"{ax}lo {ax}hi"):
                lo, hi = s.split()[:2]
                box[k] = [float(lo), float(hi)]
        if s == "Atoms" or s.startswith("Atoms "):
            start = i + 1
            break
    if n is None or start is None:
        raise ParameterError(f"sample = {str(path)!r}: not a LAMMPS data file with Atoms")
    rows = []
    for line in text[start:]:
        s = line.strip()
        if not s:
            if rows:
                break
            continue
        rows.append(s.split()[:7])
        if len(rows) == n:
            break
    a = np.array(rows, dtype=float).reshape(-1, 7)
    order = np.argsort(a[:, 0])
    a = a[order]
    return {"id": a[:, 0].astype(int), "type": a[:, 1].astype(int), "radius": a[:, 2] / 2,
            "density": a[:, 3], "pos": a[:, 4:7].copy(), "box": box}


def describe_sample(sample: dict, cell: float | None = None) -> dict:
    """Size, thickness and bulk solid fraction of a sample on a floor y = 0.

    Thickness: mean over square columns (side ``cell``, default one mean
    diameter) of the highest grain top (y + r) in the column.  Footprint:
    centre extents + 2 R_max in X and Z.  ``solid_fraction``: grain volume /
    (footprint area x thickness), wall and surface layers included;
    ``solid_fraction_core``: grain volume (by centres) in the core, more than
    one diameter from the floor and the edges and two below the surface.
    """
    r = sample["radius"]
    x, y, z = sample["pos"].T
    rmax = float(r.max())
    cell = cell or 2 * float(r.mean())
    ix = np.floor((x - x.min()) / cell).astype(int)
    iz = np.floor((z - z.min()) / cell).astype(int)
    key = ix * (iz.max() + 1) + iz
    top = np.full(key.max() + 1, -np.inf)
    np.maximum.at(top, key, y + r)
    thickness = float(top[np.isfinite(top)].mean())
    length = float(x.max() - x.min() + 2 * rmax)
    width = float(z.max() - z.min() + 2 * rmax)
    v = 4.0 / 3.0 * np.pi * r ** 3
    vol = float(v.sum())
    # core: centres more than one diameter from the floor and the edges, and two
    # diameters below the surface (no wall or surface layer)
    dd = 2 * float(r.mean())
    core = [(x.min() + dd, x.max() - dd), (dd, thickness - 2 * dd), (z.min() + dd, z.max() - dd)]
    m = np.ones(len(r), bool)
    cvol = 1.0
    for k, (lo, hi) in enumerate(core):
        m &= (sample["pos"][:, k] >= lo) & (sample["pos"][:, k] < hi)
        cvol *= max(hi - lo, 0.0)
    return {"n_grains": int(len(r)), "length": length, "width": width, "thickness": thickness,
            "solid_fraction": vol / (length * width * thickness),
            "solid_fraction_core": float(v[m].sum() / cvol) if cvol > 0 else float("nan"),
            "mass": float((4.0 / 3.0 * np.pi * r ** 3 * sample["density"]).sum()),
            "x_range": [float(x.min()), float(x.max())], "z_range": [float(z.min()), float(z.max())],
            "y_max": float((y + r).max()), "r_min": float(r.min()), "r_max": rmax}


def remove_overlaps(pos, radius, lo, hi, iterations: int = 5000, tol: float = 1e-9) -> np.ndarray:
    """Positions moved apart so that no two grains overlap and every grain is
    inside the box lo..hi (surfaces).  A data file does not carry the walton
    contact history: a resting overlap (the plastic overlap delta_c, of order
    v sqrt(m/k1) ~ 1e-4 m after the deposit) read back would start a new contact
    loading on k1 from zero and release ~ k1 delta^2 / 2 per contact.  The moves
    are of the order of the overlaps (typically 1e-5 m, at most a few 1e-4 m
    where a column of contacts is pushed up), below a tenth of a diameter."""
    from scipy.spatial import cKDTree
    pos = np.array(pos, dtype=float)
    r = np.asarray(radius, dtype=float)
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    # A Verlet list: the pairs within 2 r_max + skin, searched again only
    # once a grain has moved by skin / 2 (the moves are ~1e-5 m, so a few
    # searches instead of one per iteration: 37 s -> 15 s for a 43 000-grain bed)
    skin = 0.1 * float(r.max())
    pairs, ref = None, None
    moved = np.ones(len(r), dtype=bool)   # only a pair with a moved grain can newly overlap
    for _ in range(iterations):
        clipped = np.clip(pos, lo + r[:, None] + tol, hi - r[:, None] - tol)
        moved |= (clipped != pos).any(axis=1)
        pos = clipped
        if pairs is None or np.abs(pos - ref).max() > 0.5 * skin:
            pairs = cKDTree(pos).query_pairs(2 * r.max() + skin, output_type="ndarray")
            ref = pos.copy()
        if len(pairs) == 0:
            break
        cand = pairs[moved[pairs[:, 0]] | moved[pairs[:, 1]]]
        dvec = pos[cand[:, 1]] - pos[cand[:, 0]]
        dist = np.linalg.norm(dvec, axis=1)
        gap = dist - r[cand].sum(axis=1)
        bad = gap < tol
        if not bad.any():
            break
        bp, dvec, dist, gap = cand[bad], dvec[bad], dist[bad], gap[bad]
        u = dvec / dist[:, None]
        push = (0.6 * (-gap) + tol)[:, None] * u
        np.add.at(pos, bp[:, 0], -push)
        np.add.at(pos, bp[:, 1], push)
        moved[:] = False
        moved[bp.ravel()] = True
    else:
        raise RuntimeError("remove_overlaps: overlaps left after the iterations")
    return pos


def _lattice(lo, hi, a, rng, jitter) -> np.ndarray:
    """Cubic lattice of spacing ``a`` filling the box lo..hi (centres), with
    uniform random offsets of +- jitter."""
    axes = [np.arange(lo[k], hi[k] + 1e-12, a) for k in range(3)]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    return pts + rng.uniform(-jitter, jitter, pts.shape)


def _draw_radii(p: dict, n: int, rng) -> np.ndarray:
    r, rmin, rmax, _ = _radii(p)
    return rng.uniform(rmin, rmax, n)


# ---------------------------------------------------------------------------
# obstacles
# ---------------------------------------------------------------------------

#: the obstacle of a scene given neither a screen nor a shape: the study's r44
DEFAULT_SCREEN = "r44"
_SCREEN_FIELDS = ("shape", "width", "height")


def _resolve_obstacle(p: dict, prefix: str = "obstacle") -> dict:
    """The obstacle as written: ``shape`` / ``width`` / ``height`` (and
    ``apex_deg``, ``curvature``, ``elevation``, ...) run as given; ``screen``
    is a shorthand that fills in the shape and sizes not given, and a screen
    with a conflicting value is an error naming both. Without a screen, what
    is not given is the study's reference obstacle's (flat, 4 x 4 cm: r44)."""
    o = dict(_get(p, prefix))
    given = {k: o[k] for k in _SCREEN_FIELDS if o.get(k) is not None}
    scr = o.get("screen")
    if not scr and not given:
        scr = o["screen"] = DEFAULT_SCREEN
    if scr:
        if scr not in meshes.SCREENS:
            raise ParameterError(f"{prefix}.screen = {scr!r}, allowed {', '.join(meshes.SCREENS)}")
        for k, v in zip(_SCREEN_FIELDS, meshes.SCREENS[scr]):
            g = given.get(k)
            if g is not None and (g != v if isinstance(v, str) else
                                  not (isinstance(g, (int, float)) and math.isclose(float(g), v))):
                raise ParameterError(f"{prefix}.{k} = {g!r} conflicts with {prefix}.screen = {scr!r} "
                                     f"(which sets {k} = {v!r}): give one or the other")
            o[k] = v
    else:
        # without a screen, what is not given is the study's reference obstacle's:
        # a flat face of 4 x 4 cm (its wedges and arcs have that projected face too)
        for k, v in zip(_SCREEN_FIELDS, meshes.SCREENS[DEFAULT_SCREEN]):
            if o.get(k) is None:
                o[k] = v
    q = {prefix: o}
    shape = _get(q, f"{prefix}.shape")
    if shape not in ("flat", "disc", "wedge", "arc"):
        raise ParameterError(f"{prefix}.shape = {shape!r}, allowed flat, disc, wedge, arc")
    _pos(q, f"{prefix}.width")
    _pos(q, f"{prefix}.height")
    _pos(q, f"{prefix}.depth")
    _num(q, f"{prefix}.elevation", 0.0)
    if shape == "disc" and abs(float(o["width"]) - float(o["height"])) > 1e-12:
        raise ParameterError(f"{prefix}.height = {o['height']}: a disc has height = width (diameter)")
    if shape == "wedge":
        _num(q, f"{prefix}.apex_deg", 0.0, 180.0, lo_open=True, hi_open=True)
    if shape == "arc":
        _num(q, f"{prefix}.curvature", 0.0, 1.0)
        o["n_facets"] = int(_num(q, f"{prefix}.n_facets", 1))
    for k in ("width", "height", "depth", "elevation", "apex_deg", "curvature"):
        if o.get(k) is not None:
            o[k] = float(o[k])
    return o


def _check_obstacle_in_flume(o: dict, flume_width: float, prefix: str = "obstacle"):
    if o["width"] > flume_width:
        raise ParameterError(f"{prefix}.width = {o['width']:g} m: wider than the flume "
                             f"(width {flume_width:g} m)")
    zc = flume_width / 2 if o.get("z_centre") is None else float(o["z_centre"])
    if zc - o["width"] / 2 < 0 or zc + o["width"] / 2 > flume_width:
        raise ParameterError(f"{prefix}.z_centre = {zc:g} m: the obstacle does not fit "
                             f"between the walls z = 0 and {flume_width:g} m")
    o["z_centre"] = zc
    return o


def _obstacle_meshes(o: dict, outdir: Path, x_front: float) -> dict:
    """Write the obstacle's STL files; return the mesh list and force variables."""
    faces = meshes.obstacle_faces(o["shape"], o["width"], o["height"], x_front, o["z_centre"],
                                  depth=o["depth"], elevation=o["elevation"],
                                  apex_deg=o.get("apex_deg") or 90.0,
                                  curvature=o.get("curvature") or 0.0,
                                  n_facets=int(o.get("n_facets") or 8))
    split = o["shape"] in ("wedge", "arc")
    written = meshes.write_faces(outdir / "meshes", faces, prefix="obst", merge=not split)
    ms = []
    for w in written:
        ms.append({"id": w["name"], "file": str(Path("meshes") / Path(w["file"]).name),
                   "normal": w["normal"]})
    ids = [m["id"] for m in ms]
    fx = "+".join(f"f_{i}[1]" for i in ids)
    fy = "+".join(f"f_{i}[2]" for i in ids)
    fz = "+".join(f"f_{i}[3]" for i in ids)
    fn = None
    if split:
        terms = []
        for m in ms:
            n = m["normal"]
            if abs(n[0]) < 1e-12:
                continue
            dot = "+".join(f"({n[k]:.12g})*f_{m['id']}[{k + 1}]" for k in range(3) if abs(n[k]) > 1e-15)
            terms.append(f"({dot})*({n[0]:.12g})")
        fn = "+".join(terms) if terms else "0"
    extent = meshes.obstacle_extent(o["shape"], o["width"], o["depth"],
                                    o.get("apex_deg") or 90.0, o.get("curvature") or 0.0)
    return {"meshes": ms, "fx": fx, "fy": fy, "fz": fz, "fn": fn, "extent": extent,
            "projected_area": meshes.projected_area(faces)}


# ---------------------------------------------------------------------------
# common rendering
# ---------------------------------------------------------------------------

def _common(p: dict) -> dict:
    ts = scene_time_step(p)
    m = scene_materials(p)
    r, rmin, rmax, rho = _radii(p)
    d = dict(ts)
    d["materials"] = material_lines(m, time_step_factor=float(p["materials"]["critical_time_step_factor"]))
    d["r_mean"], d["r_min"], d["r_max"], d["density"] = r, rmin, rmax, rho
    d["skin"] = _pos(p, "neighbor_skin")
    d["out"] = _output(p, ts["time_step"])
    d["gravity"] = _pos(p, "gravity")
    d["particle_columns"] = " ".join(PARTICLE_COLUMNS[:-1]) + " c_ncontact"
    d["contact_columns"] = CONTACT_COLUMNS
    d["resume_from"] = p.get("resume_from")      # restart file: continue the flow phase
    return d


def _gravity_vector(p: dict) -> list[float]:
    a = math.radians(_num(p, "flume.inclination_deg", 0.0, 90.0, hi_open=True))
    return [math.sin(a), -math.cos(a), 0.0]


def _finish(scene: str, template: str, p: dict, d: dict, outdir: Path) -> Path:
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
    record["derived"] = _plain(d.get("record", {}))
    record["time_step"] = float(d["time_step"])
    record["time_step_info"] = {k: _plain(d[k]) for k in ("dt_crit", "safe_step", "limiting_pair")}
    record["output"] = merge(record.get("output", {}), {
        "force_file": "force.csv", "particles": "dump/particles.<step>.txt",
        "particle_columns": PARTICLE_COLUMNS, "contact_columns": CONTACT_COLUMNS,
        "contacts": "dump/contacts.<step>.txt" if d["out"]["contacts_every"] else None,
        "dump_every_steps": d["out"]["dump_every"], "contacts_every_steps": d["out"]["contacts_every"]})
    record["deck_sha256"] = deck_hash(text)
    (outdir / "params.yaml").write_text(yaml.safe_dump(_plain(record), sort_keys=False))
    return deck


def _plain(v):
    """numpy scalars / arrays / paths -> plain YAML types."""
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return [_plain(x) for x in v.tolist()]
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, Path):
        return str(v)
    return v


def _with_defaults(scene: str, params: dict | None) -> dict:
    p = merge(default_params(scene), params or {})
    p["scene"] = scene
    return p


# ---------------------------------------------------------------------------
# 1. deposit / mould
# ---------------------------------------------------------------------------

def validate_deposit(params: dict) -> dict:
    """Checked parameter set of the deposit, with the derived mould size."""
    p = _with_defaults("deposit", params)
    scene_time_step(p)
    r, rmin, rmax, rho = _radii(p)
    L = _pos(p, "sample.length")
    W = _pos(p, "sample.width")
    h = _pos(p, "sample.thickness")
    trim = _num(p, "trim", 0.0)
    walls = list(p.get("trim_walls") or [])
    for w in walls:
        if w not in ("x_lo", "x_hi", "z_lo", "z_hi"):
            raise ParameterError(f"trim_walls: {w!r}, allowed x_lo x_hi z_lo z_hi")
    if walls and trim < rmax:
        raise ParameterError(f"trim = {trim:g} m: must be >= R_max = {rmax:g} m "
                             "(else the wall layer stays)")
    ext = trim - rmax if walls else 0.0
    Lm = L + ext * (("x_lo" in walls) + ("x_hi" in walls))
    Wm = W + ext * (("z_lo" in walls) + ("z_hi" in walls))
    for key, size in (("sample.length", L), ("sample.width", W), ("sample.thickness", h)):
        if size < 4 * rmax:
            raise ParameterError(f"{key} = {size:g} m: smaller than two grain diameters")
    phi = _num(p, "fill.solid_fraction_expected", 0.0, 0.74, lo_open=True)
    gap = _num(p, "fill.lattice_gap", 0.02, 1.0)
    _num(p, "fill.initial_speed", 0.0)
    _pos(p, "rest.ke_per_mass")
    _num(p, "rest.min_time", 0.0)
    _pos(p, "rest.check_every_s")
    tmax = _pos(p, "rest.max_time")
    if tmax <= float(p["rest"]["min_time"]):
        raise ParameterError(f"rest.max_time = {tmax:g} s: must exceed rest.min_time")
    p["mould"] = {"length": Lm, "width": Wm}
    n = int(round(phi * Lm * Wm * h / _grain_volume_mean(r, float(p["grain"]["radius_spread"]))))
    if n < 1:
        raise ParameterError("sample: holds no grain (sample.length/width/thickness too small)")
    a = 2 * rmax * (1 + gap)
    per_layer = (int((Lm - 2 * rmax * (1 + gap)) / a) + 1) * (int((Wm - 2 * rmax * (1 + gap)) / a) + 1)
    if per_layer < 1:
        raise ParameterError("mould: narrower than one lattice cell")
    p["fill"]["n_grains"] = n
    return p


def render_deposit(params: dict, outdir) -> Path:
    """Write in.deck, params.yaml and init.data (the initial lattice) in outdir."""
    p = validate_deposit(params)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    d = _common(p)
    rng = np.random.default_rng(int(p["seed"]))
    Lm, Wm = p["mould"]["length"], p["mould"]["width"]
    n = p["fill"]["n_grains"]
    rmax = d["r_max"]
    gap = float(p["fill"]["lattice_gap"])
    a = 2 * rmax * (1 + gap)
    lo0 = rmax * (1 + gap)
    nx = int((Lm - 2 * lo0) / a) + 1
    nz = int((Wm - 2 * lo0) / a) + 1
    layers = int(math.ceil(n / (nx * nz)))
    hi = [lo0 + (nx - 1) * a, lo0 + (layers - 1) * a, lo0 + (nz - 1) * a]
    # centre the lattice in the mould
    off_x = (Lm - (nx - 1) * a) / 2 - lo0
    off_z = (Wm - (nz - 1) * a) / 2 - lo0
    pts = _lattice([lo0 + off_x, lo0, lo0 + off_z], [hi[0] + off_x, hi[1], hi[2] + off_z],
                   a, rng, 0.45 * gap * rmax)
    pts = pts[np.lexsort((pts[:, 2], pts[:, 0], pts[:, 1]))][:n]     # lowest layers first
    radii = _draw_radii(p, len(pts), rng)
    top = float(pts[:, 1].max() + rmax)
    box = [[-0.01, Lm + 0.01], [-0.01, top + 0.02], [-0.01, Wm + 0.01]]
    v0 = float(p["fill"]["initial_speed"])
    write_atoms_data(outdir / "init.data", radii, d["density"], pts, box, vel=[0.0, -v0, 0.0],
                     title="deposit initial lattice")
    dt = d["time_step"]
    walls = list(p.get("trim_walls") or [])
    trim = float(p["trim"])
    regions = []
    if "x_lo" in walls:
        regions.append(("trim_xlo", f"INF {trim:.10g} INF INF INF INF"))
    if "x_hi" in walls:
        regions.append(("trim_xhi", f"{Lm - trim:.10g} INF INF INF INF INF"))
    if "z_lo" in walls:
        regions.append(("trim_zlo", f"INF INF INF INF INF {trim:.10g}"))
    if "z_hi" in walls:
        regions.append(("trim_zhi", f"INF INF INF INF {Wm - trim:.10g} INF"))
    d.update({
        "box": box, "n_grains": len(pts), "mould": p["mould"],
        "check_every": _steps(float(p["rest"]["check_every_s"]), dt),
        "min_checks": int(math.ceil(float(p["rest"]["min_time"]) / float(p["rest"]["check_every_s"]))),
        "max_checks": int(math.ceil(float(p["rest"]["max_time"]) / float(p["rest"]["check_every_s"]))),
        "ke_threshold": float(p["rest"]["ke_per_mass"]),
        "trim_regions": regions,
    })
    d["record"] = {"n_grains_initial": len(pts), "mould": p["mould"], "lattice_layers": layers,
                   "column_top": top}
    return _finish("deposit", "deposit.j2", p, d, outdir)


def _after_deposit(p: dict, outdir: Path) -> dict:
    s = read_sample(outdir / "sample.data")
    moved = 0.0
    if not p.get("trim_walls"):
        # a bed kept in its mould (the slow drag's): its resting overlaps are
        # removed once here, not in every run that uses it (the same bed the
        # slow drag made from the raw sample; 15 s per run for 43 000 grains)
        L, W = float(p["mould"]["length"]), float(p["mould"]["width"])
        bed = remove_overlaps(s["pos"], s["radius"], [0.0, 0.0, 0.0], [L, np.inf, W])
        moved = float(np.abs(bed - s["pos"]).max())
        write_atoms_data(outdir / "sample.data", s["radius"], s["density"], bed, s["box"],
                         title="deposit at rest, overlaps removed in its mould")
        s["pos"] = bed
    desc = describe_sample(s)
    desc["overlap_removal_max_move_m"] = moved
    ke = np.loadtxt(outdir / "ke.csv", delimiter=",", skiprows=1, ndmin=2)
    desc.update({"mould": p["mould"], "trim": float(p["trim"]), "trim_walls": list(p["trim_walls"]),
                 "ke_per_mass_final": float(ke[-1, 1]), "rest_time": float(ke[-1, 0]),
                 "at_rest": bool(ke[-1, 1] < float(p["rest"]["ke_per_mass"])),
                 "grain": p["grain"]})
    (outdir / "sample.yaml").write_text(yaml.safe_dump(_plain(desc), sort_keys=False))
    return desc


# ---------------------------------------------------------------------------
# 2. granular cannon
# ---------------------------------------------------------------------------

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


def sample_path(p: dict, run_dir=None) -> Path:
    """The deposit sample a cannon or slow-drag parameter set names, unchecked.

    ``sample`` is absolute, or relative to the run folder ``run_dir`` (as
    params.yaml records it, so a recorded set renders again anywhere); with no
    ``run_dir``, relative to the current directory.
    """
    path = Path(p["sample"])
    return Path(run_dir) / path if not path.is_absolute() and run_dir is not None else path


def sample_file(p: dict, run_dir=None) -> Path:
    """:func:`sample_path`, checked: ParameterError if missing or not a file."""
    if not p.get("sample"):
        raise ParameterError("sample: missing value (path to a deposit's sample.data)")
    path = sample_path(p, run_dir)
    if not path.is_file():
        raise ParameterError(f"sample = {p['sample']!r}: no such file"
                             + (f" (from the run folder {Path(run_dir).name}/)" if run_dir is not None
                                and not Path(p["sample"]).is_absolute() else ""))
    return path


def validate_cannon(params: dict, run_dir=None) -> dict:
    """Checked cannon parameter set (obstacle resolved, derived values added);
    ``run_dir``: the run folder a relative ``sample`` is read from."""
    p = _with_defaults("cannon", params)
    scene_time_step(p)
    W = _pos(p, "flume.width")
    _num(p, "flume.inclination_deg", 0.0, 90.0, hi_open=True)
    o = _check_obstacle_in_flume(_resolve_obstacle(p), W)
    p["obstacle"] = o
    V = _pos(p, "cannon.V_i")
    h = _pos(p, "cannon.h_i")
    _num(p, "cannon.Phi_i", 0.0, 0.74, lo_open=True)
    _pos(p, "cannon.D_tir")
    L = _pos(p, "cannon.feed_length")
    _num(p, "cannon.tail", 0.0)
    _pos(p, "cannon.pass_margin")
    roi = _pos(p, "cannon.roi_height")
    _pos(p, "cannon.upstream_margin")
    if not isinstance(p["cannon"].get("feed_exclusion", True), bool):
        raise ParameterError(f"cannon.feed_exclusion = {p['cannon']['feed_exclusion']!r}: must be true or false")
    _num(p, "cannon.feed_exclusion_chunk", 0.0, 0.05, lo_open=True)
    if roi <= max(h, o["height"] + o["elevation"]):
        raise ParameterError(f"cannon.roi_height = {roi:g} m: must be above the flow and the obstacle")
    if p["cannon"].get("duration") is None:
        p["cannon"]["duration"] = L / V + float(p["cannon"]["tail"])
    _pos(p, "cannon.duration")
    sample_file(p, run_dir)
    return p


def _sample_seen_from_run(p: dict, outdir: Path) -> Path:
    """Put the sample's path relative to the run folder into ``p`` (the deck
    and params.yaml name it so: their hash must not depend on where the
    checkout is); return its absolute path, to read it."""
    sample = sample_file(p, outdir).resolve()
    p["sample"] = os.path.relpath(sample, outdir.resolve())
    return sample


def render_cannon(params: dict, outdir) -> Path:
    outdir = Path(outdir)
    p = validate_cannon(params, outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    sample = _sample_seen_from_run(p, outdir)
    d = _common(p)
    c = p["cannon"]
    W = float(p["flume"]["width"])
    o = p["obstacle"]
    placed = place_cannon_sample(read_sample(sample), float(c["h_i"]), float(c["Phi_i"]),
                                 float(c["feed_length"]), W, d["r_mean"])
    x_back = 0.0
    x_front = x_back + float(c["feed_length"]) + float(c["D_tir"])
    pos = placed["pos"].copy()
    x_feed = x_front - float(c["D_tir"])
    ob = _obstacle_meshes(o, outdir, x_front)
    x_rear = x_front + ob["extent"]
    o["x_face"] = x_front
    o["x_rear"] = x_rear
    box = [[x_back - float(c["upstream_margin"]), x_rear + float(c["pass_margin"])],
           [-0.005, float(c["roi_height"])], [-0.005, W + 0.005]]
    V = float(c["V_i"])
    write_atoms_data(outdir / "sample_placed.data", placed["radius"], placed["density"], pos, box,
                     vel=[V, 0.0, 0.0], title="cannon sample")
    g = _gravity_vector(p)
    dt = d["time_step"]
    d.update({"box": box, "gvec": g, "x_feed": x_feed, "obst": ob, "width": W,
              "n_steps": _steps(float(c["duration"]), dt), "V_i": V})
    d["feed_exclusion"] = feed_exclusion_plan(x_feed, V, dt, d["n_steps"], d["r_max"], d["skin"],
                                              float(c["feed_exclusion_chunk"])) \
        if c.get("feed_exclusion", True) else None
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
    return _finish("cannon", "cannon.j2", p, d, outdir)


# ---------------------------------------------------------------------------
# 3. slow drag
# ---------------------------------------------------------------------------

def validate_slow_drag(params: dict, run_dir=None) -> dict:
    p = _with_defaults("slow_drag", params)
    scene_time_step(p)
    L = _pos(p, "mould.length")
    W = _pos(p, "mould.width")
    o = _check_obstacle_in_flume(_resolve_obstacle(p), W)
    if o["shape"] != "flat":
        raise ParameterError(f"obstacle.shape = {o['shape']!r}: the slow drag uses a flat obstacle")
    p["obstacle"] = o
    V = _pos(p, "drag.speed")
    g0 = _num(p, "drag.start_gap", 0.0)
    g1 = _num(p, "drag.end_gap", 0.0)
    travel = L - g0 - g1 - o["depth"]
    if travel <= 0:
        raise ParameterError(f"drag.start_gap + drag.end_gap + obstacle.depth = {L - travel:g} m: "
                             f"no travel left in the mould (length {L:g} m)")
    p["drag"]["travel"] = travel
    p["drag"]["duration"] = travel / V
    s = read_sample(sample_file(p, run_dir))
    r, x = s["radius"], s["pos"]
    tol = 0.5 * float(r.min())     # resting overlaps with the mould walls are allowed
    for k, (ax, size, key) in enumerate((("x", L, "mould.length"), (None, None, None),
                                         ("z", W, "mould.width"))):
        if ax is None:
            continue
        lo, hi = float((x[:, k] - r).min()), float((x[:, k] + r).max())
        if lo < -tol or hi > size + tol:
            raise ParameterError(f"sample: {ax} from {lo:.4g} to {hi:.4g} m, does not fit the "
                                 f"mould ({key} = {size:g} m)")
    if float((x[:, 1] - r).min()) < -tol:
        raise ParameterError("sample: grains below the floor y = 0")
    return p


def render_slow_drag(params: dict, outdir) -> Path:
    outdir = Path(outdir)
    p = validate_slow_drag(params, outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    s = read_sample(_sample_seen_from_run(p, outdir))
    d = _common(p)
    L, W = float(p["mould"]["length"]), float(p["mould"]["width"])
    o = p["obstacle"]
    x_front0 = L - float(p["drag"]["start_gap"]) - o["depth"]
    ob = _obstacle_meshes(o, outdir, x_front0)
    o["x_face"] = x_front0
    o["x_face_end"] = x_front0 - float(p["drag"]["travel"])
    top = max(float((s["pos"][:, 1] + s["radius"]).max()), o["elevation"] + o["height"])
    box = [[-0.01, L + 0.01], [-0.01, top + 0.03], [-0.01, W + 0.01]]
    bed = remove_overlaps(s["pos"], s["radius"], [0.0, 0.0, 0.0], [L, np.inf, W])
    write_atoms_data(outdir / "bed.data", s["radius"], s["density"], bed, box,
                     vel=[0.0, 0.0, 0.0], title="slow-drag bed")
    rm = d["r_max"]
    d.update({"box": box, "obst": ob, "mould": p["mould"], "width": W,
              "n_steps": _steps(float(p["drag"]["duration"]), d["time_step"]),
              "speed": float(p["drag"]["speed"]),
              "carve": [x_front0 - rm, x_front0 + o["depth"] + rm,
                        o["elevation"] - rm, o["elevation"] + o["height"] + rm,
                        o["z_centre"] - o["width"] / 2 - rm, o["z_centre"] + o["width"] / 2 + rm],
              "ref_point": [x_front0, o["elevation"] + o["height"] / 2, o["z_centre"]]})
    d["record"] = {"n_grains_bed": int(len(s["radius"])), "box": box, "n_steps": d["n_steps"],
                   "obstacle_projected_area": ob["projected_area"]}
    return _finish("slow_drag", "slow_drag.j2", p, d, outdir)


# ---------------------------------------------------------------------------
# 4. full flume
# ---------------------------------------------------------------------------

def validate_full_flume(params: dict) -> dict:
    p = _with_defaults("full_flume", params)
    scene_time_step(p)
    _num(p, "flume.inclination_deg", 0.0, 90.0, hi_open=True)
    Lf = _pos(p, "flume.length")
    W = _pos(p, "flume.width")
    Hw = _pos(p, "flume.wall_height")
    Lflow = _pos(p, "flume.flow_zone_length")
    Lr = _pos(p, "reservoir.length")
    hu = _pos(p, "reservoir.height_upper")
    hg = _pos(p, "reservoir.height_at_gate")
    if Lr + Lflow > Lf + 1e-12:
        raise ParameterError(f"reservoir.length = {Lr:g} m: reservoir + flow zone "
                             f"({Lflow:g} m) longer than the flume ({Lf:g} m)")
    if max(hu, hg) > Hw:
        raise ParameterError(f"reservoir.height_upper = {hu:g} m: above the walls ({Hw:g} m)")
    o = _check_obstacle_in_flume(_resolve_obstacle(p), W)
    if o["shape"] not in ("flat", "disc"):
        raise ParameterError(f"obstacle.shape = {o['shape']!r}: the full flume uses a screen")
    _num(p, "obstacle.end_gap", 0.0)
    p["obstacle"] = o
    _num(p, "fill.fill_factor", 1.0, 3.0)
    _num(p, "fill.lattice_gap", 0.02, 1.0)
    _num(p, "fill.initial_speed", 0.0)
    if p["fill"].get("friction_deg") is not None:
        _num(p, "fill.friction_deg", 0.0, 90.0, hi_open=True)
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
        t_lift = _pos(p, "gate.lift_height") / _pos(p, "gate.lift_speed")
        if t_lift >= float(p["flow"]["duration"]):
            raise ParameterError(f"gate.lift_height / gate.lift_speed = {t_lift:g} s: the lift must end "
                                 f"before flow.duration ({float(p['flow']['duration']):g} s)")
    _pos(p, "rest.ke_per_mass")
    _pos(p, "rest.check_every_s")
    _num(p, "rest.min_time", 0.0)
    _pos(p, "rest.max_time")
    _pos(p, "flow.duration")
    roi = _pos(p, "flow.roi_height")
    if roi < Hw:
        raise ParameterError(f"flow.roi_height = {roi:g} m: below the wall height {Hw:g} m")
    x_gate = Lf - Lflow
    p["reservoir"]["x_gate"] = x_gate
    p["reservoir"]["x_upper"] = x_gate - Lr
    p["reservoir"]["volume"] = Lr * W * 0.5 * (hu + hg)
    return p


def render_full_flume(params: dict, outdir) -> Path:
    p = validate_full_flume(params)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    d = _common(p)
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
    pts = _lattice([xu + lo0, lo0, lo0], [xg - lo0, top, W - lo0], a, rng, 0.45 * gap * rmax)
    hx = hu + (hg - hu) * (pts[:, 0] - xu) / (xg - xu)
    pts = pts[(pts[:, 1] <= ff * hx) & (pts[:, 0] < xg - rmax) & (pts[:, 2] < W - rmax)
              & (pts[:, 0] > xu + rmax) & (pts[:, 2] > rmax)]
    radii = _draw_radii(p, len(pts), rng)
    ob = _obstacle_meshes(o, outdir, 0.0)       # placed below, once its extent is known
    x_front = Lf - float(o["end_gap"]) - ob["extent"]
    ob = _obstacle_meshes(o, outdir, x_front)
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
        "box": box, "gvec": _gravity_vector(p), "obst": ob, "width": W, "x_upper": xu,
        "fill_gvec": [0.0, -1.0, 0.0] if p["fill"].get("gravity", "normal") == "normal" else _gravity_vector(p),
        "x_gate": xg, "excess_point": (np.array([xu, hu, 0.0]) - cut_depth * nvec).tolist(),
        "excess_normal": nvec.tolist(),
        "check_every": _steps(float(p["rest"]["check_every_s"]), dt),
        "min_checks": int(math.ceil(float(p["rest"]["min_time"]) / float(p["rest"]["check_every_s"]))),
        "max_checks": int(math.ceil(float(p["rest"]["max_time"]) / float(p["rest"]["check_every_s"]))),
        "ke_threshold": float(p["rest"]["ke_per_mass"]),
        "n_steps": _steps(float(p["flow"]["duration"]), dt),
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
        d["gate_lift_steps"] = _steps(float(gate["lift_height"]) / float(gate["lift_speed"]), dt)
    d["record"] = {"n_grains_initial": int(len(pts)), "box": box, "gate_height": gate_h,
                   "n_steps_flow": d["n_steps"], "obstacle_projected_area": ob["projected_area"]}
    if fill_from:
        # no lattice here: the grains are the earlier fill's; the deck names the copy, its content is here
        d["record"].update(n_grains_initial=None, fill_from_sha256=fill_sha)
    return _finish("full_flume", "full_flume.j2", p, d, outdir)


# ---------------------------------------------------------------------------
# dispatch
# ---------------------------------------------------------------------------

_RENDER = {"deposit": render_deposit, "cannon": render_cannon, "slow_drag": render_slow_drag,
           "full_flume": render_full_flume}
_VALIDATE = {"deposit": validate_deposit, "cannon": validate_cannon,
             "slow_drag": validate_slow_drag, "full_flume": validate_full_flume}


def render_scene(scene: str, params: dict, outdir) -> Path:
    if scene not in _RENDER:
        raise ParameterError(f"scene = {scene!r}, allowed {', '.join(SCENES)}")
    return _RENDER[scene](params, outdir)


def run_scene(scene: str, params: dict, outdir, np: int = 1, timeout_s: float | None = None,
              resume: bool = True):
    """Render ``scene`` into ``outdir`` and run it there (decks.run.run_deck).

    The deposit also writes ``sample.yaml`` (thickness, solid fraction, ...);
    the full flume writes ``fill.yaml`` (grains and mass after the excess
    removal).  Returns the RunResult.

    Restarts: with ``output.restart_every_s > 0`` the flow phase of the cannon
    and the full flume writes ``restart/flow.{a,b}.restart`` alternately.  If
    ``resume`` and ``outdir`` holds such files from an interrupted run of the
    same deck (same sha256), the run continues from the newest readable one
    (``run N upto``), appending to force.csv (rows after the restart point are
    replaced); a changed deck starts afresh, and its ``dump/`` is emptied
    first (the reductions read every snapshot there).
    """
    outdir = Path(outdir)
    old_hash = None
    if (outdir / "params.yaml").exists():
        old_hash = (yaml.safe_load((outdir / "params.yaml").read_text()) or {}).get("deck_sha256")
    restarts = sorted((outdir / "restart").glob("flow.*.restart"), key=lambda f: f.stat().st_mtime,
                      reverse=True) if (outdir / "restart").is_dir() else []
    deck = render_scene(scene, params, outdir)
    new_hash = deck_hash(deck.read_text())
    res = None
    if resume and restarts and scene in RESTARTABLE and old_hash == new_hash:
        for rf in restarts:                       # the newest first; a torn file: the other
            # named from the run folder, where LIGGGHTS runs
            rdeck = render_scene(scene, merge(params, {"resume_from": os.path.relpath(rf, outdir)}),
                                 outdir)
            try:
                res = run_deck(rdeck.read_text(), outdir, np=np, timeout_s=timeout_s,
                               deck_name="in.resume.deck")
                _dedupe_force(outdir / "force.csv")
                (outdir / "resumed_from.txt").write_text(f"{rf.name}\n")
                break
            except LiggghtsError as exc:
                if "restart" not in str(exc).lower() and rf is restarts[-1]:
                    raise
                res = None
        # neither restart file readable: start again below
    if res is None:
        for f in restarts:
            f.unlink()
        # a fresh run: an earlier deck's snapshots would be read as this run's
        for f in (outdir / "dump").glob("*"):
            if f.is_file():
                f.unlink()
        res = run_deck(deck.read_text(), outdir, np=np, timeout_s=timeout_s)
    p = _VALIDATE[scene](params, outdir) if scene in ("cannon", "slow_drag") else _VALIDATE[scene](params)
    if scene == "deposit":
        _after_deposit(p, outdir)
    if scene == "full_flume":
        _after_fill(p, outdir)
    return res


#: scenes whose flow phase can continue from restart files
RESTARTABLE = ("cannon", "full_flume")


def _dedupe_force(path: Path) -> None:
    """After a resumed run appended to force.csv: keep the old rows only up to
    the first appended one (times must increase)."""
    lines = path.read_text().splitlines()
    head, rows = lines[0], [l for l in lines[1:] if l and not l.startswith("time_s")]
    times = [float(r.split(",", 1)[0]) for r in rows]
    for i in range(1, len(times)):
        if times[i] <= times[i - 1]:                  # the resumed part starts here
            t0 = times[i]
            keep = [r for r, t in zip(rows[:i], times[:i]) if t < t0] + rows[i:]
            path.write_text("\n".join([head, *keep]) + "\n")
            return


def _after_fill(p: dict, outdir: Path) -> dict:
    s = read_sample(outdir / "fill.data")
    desc = {"n_grains": int(len(s["radius"])),
            "mass": float((4.0 / 3.0 * np.pi * s["radius"] ** 3 * s["density"]).sum()),
            "reservoir_volume": float(p["reservoir"]["volume"])}
    desc["solid_fraction"] = desc["mass"] / (float(p["grain"]["density"]) * desc["reservoir_volume"])
    (outdir / "fill.yaml").write_text(yaml.safe_dump(desc, sort_keys=False))
    return desc
