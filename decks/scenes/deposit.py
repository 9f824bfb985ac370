"""The deposit: a polydisperse sample settled by gravity in a rectangular
mould until at rest, then its wall layer removed (deposit.j2). It writes
``sample.data`` (LAMMPS data file, 16 digits) and, after the run,
``sample.yaml`` (:func:`write_sample_record`).

Choices where the reference is silent: grains start on a loose cubic lattice
(spacing 2 R_max (1+gap), small random offsets) above the mould floor, moving
down at 1 m/s; radii uniform in R_m (1 +- spread). Rest: kinetic energy per
unit mass (of the translation, ``ke``) below ``rest.ke_per_mass``. The wall
layer: grains whose centre is closer than ``trim`` to a trimmed mould wall.
Gravity (0, -g, 0); processor grid ``* 1 1`` (along the mould).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

from ..datafile import read_sample, write_atoms_data
from ..materials import grain_radii
from ..params import ParameterError, number, positive, with_defaults
from ..samples import describe_sample, draw_radii, lattice, mean_grain_volume_m3, remove_overlaps
from ..timestep import scene_time_step
from .common import common_deck_vars, plain, step_count, write_deck


def check_deposit(params: dict) -> dict:
    """Checked parameter set of the deposit, with the derived mould size."""
    p = with_defaults("deposit", params)
    scene_time_step(p)
    r, rmin, rmax, rho = grain_radii(p)
    L = positive(p, "sample.length")
    W = positive(p, "sample.width")
    n_given = p["sample"].get("n_grains")
    if n_given is None:
        h = positive(p, "sample.thickness")
    else:
        # the grain count given (the slow drag's bed: scenes.md section 4, about
        # 25 000 grains in the 45 x 20 cm mould): the thickness is what the
        # deposit gives, measured after the rest (sample.yaml)
        if p["sample"].get("thickness") is not None:
            raise ParameterError("sample.n_grains and sample.thickness: give one of them (the other null)")
        if isinstance(n_given, bool) or not isinstance(n_given, int) or n_given < 1:
            raise ParameterError(f"sample.n_grains = {n_given!r}: must be an integer >= 1")
        h = float(n_given) * mean_grain_volume_m3(r, float(p["grain"]["radius_spread"])) / (
            number(p, "fill.solid_fraction_expected", 0.0, 0.74, lo_open=True) * L * W)
    trim = number(p, "trim", 0.0)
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
    for key, size in (("sample.length", L), ("sample.width", W),
                      ("sample.thickness" if n_given is None else "sample.n_grains (its thickness)", h)):
        if size < 4 * rmax:
            raise ParameterError(f"{key} = {size:g} m: smaller than two grain diameters")
    phi = number(p, "fill.solid_fraction_expected", 0.0, 0.74, lo_open=True)
    gap = number(p, "fill.lattice_gap", 0.02, 1.0)
    number(p, "fill.initial_speed", 0.0)
    positive(p, "rest.ke_per_mass")
    number(p, "rest.min_time", 0.0)
    positive(p, "rest.check_every_s")
    tmax = positive(p, "rest.max_time")
    if tmax <= float(p["rest"]["min_time"]):
        raise ParameterError(f"rest.max_time = {tmax:g} s: must exceed rest.min_time")
    p["mould"] = {"length": Lm, "width": Wm}
    n = int(n_given) if n_given is not None else int(round(
        phi * Lm * Wm * h / mean_grain_volume_m3(r, float(p["grain"]["radius_spread"]))))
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
    p = check_deposit(params)
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    d = common_deck_vars(p)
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
    pts = lattice([lo0 + off_x, lo0, lo0 + off_z], [hi[0] + off_x, hi[1], hi[2] + off_z],
                   a, rng, 0.45 * gap * rmax)
    pts = pts[np.lexsort((pts[:, 2], pts[:, 0], pts[:, 1]))][:n]     # lowest layers first
    radii = draw_radii(p, len(pts), rng)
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
        "check_every": step_count(float(p["rest"]["check_every_s"]), dt),
        "min_checks": int(math.ceil(float(p["rest"]["min_time"]) / float(p["rest"]["check_every_s"]))),
        "max_checks": int(math.ceil(float(p["rest"]["max_time"]) / float(p["rest"]["check_every_s"]))),
        "ke_threshold": float(p["rest"]["ke_per_mass"]),
        "trim_regions": regions,
    })
    d["record"] = {"n_grains_initial": len(pts), "mould": p["mould"], "lattice_layers": layers,
                   "column_top": top}
    return write_deck("deposit", "deposit.j2", p, d, outdir)


def write_sample_record(p: dict, outdir: Path) -> dict:
    """After the run: ``sample.yaml`` (the sample described, its rest), the overlaps of a bed kept in its mould removed."""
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
    (outdir / "sample.yaml").write_text(yaml.safe_dump(plain(desc), sort_keys=False))
    return desc

