"""The obstacle of a scene: resolved from what is written (shape, sizes, or a
screen's shorthand), placed in the channel, and its meshes and force
variables for the deck.

An obstacle is given as written: ``shape`` (flat | disc | wedge | arc),
``width`` and ``height`` (m) run as given, with ``depth``, ``elevation``,
``apex_deg`` (wedge), ``curvature`` and ``n_facets`` (arc). A ``screen`` (the
study's obstacles, :data:`meshes.SCREENS`) fills in what is not given.

Obstacle force: one ``fix mesh/surface/stress`` per planar face for wedge and
arc shapes (their X force is split into the face-normal part
fn = sum_f (F_f . n_f) n_f,x and the tangential rest ft = fx - fn; a contact
on an edge is counted with the face that holds the triangle); flat and disc
obstacles are one mesh.
"""
from __future__ import annotations

import math
from pathlib import Path

import meshes
from .params import ParameterError, number, positive, value

#: the obstacle of a scene given neither a screen nor a shape: the study's r44
DEFAULT_SCREEN = "r44"
_SCREEN_FIELDS = ("shape", "width", "height")


def resolve_obstacle(p: dict, prefix: str = "obstacle") -> dict:
    """The obstacle as written: ``shape`` / ``width`` / ``height`` (and
    ``apex_deg``, ``curvature``, ``elevation``, ...) run as given; ``screen``
    is a shorthand that fills in the shape and sizes not given, and a screen
    with a conflicting value is an error naming both. Without a screen, what
    is not given is the study's reference obstacle's (flat, 4 x 4 cm: r44)."""
    o = dict(value(p, prefix))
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
    shape = value(q, f"{prefix}.shape")
    if shape not in ("flat", "disc", "wedge", "arc"):
        raise ParameterError(f"{prefix}.shape = {shape!r}, allowed flat, disc, wedge, arc")
    positive(q, f"{prefix}.width")
    positive(q, f"{prefix}.height")
    positive(q, f"{prefix}.depth")
    number(q, f"{prefix}.elevation", 0.0)
    if shape == "disc" and abs(float(o["width"]) - float(o["height"])) > 1e-12:
        raise ParameterError(f"{prefix}.height = {o['height']}: a disc has height = width (diameter)")
    if shape == "wedge":
        number(q, f"{prefix}.apex_deg", 0.0, 180.0, lo_open=True, hi_open=True)
    if shape == "arc":
        number(q, f"{prefix}.curvature", 0.0, 1.0)
        o["n_facets"] = int(number(q, f"{prefix}.n_facets", 1))
    for k in ("width", "height", "depth", "elevation", "apex_deg", "curvature"):
        if o.get(k) is not None:
            o[k] = float(o[k])
    return o


def check_obstacle_in_flume(o: dict, flume_width: float, prefix: str = "obstacle") -> dict:
    """``o`` with its ``z_centre`` (default: the channel's centre line), checked to fit between the walls."""
    if o["width"] > flume_width:
        raise ParameterError(f"{prefix}.width = {o['width']:g} m: wider than the flume "
                             f"(width {flume_width:g} m)")
    zc = flume_width / 2 if o.get("z_centre") is None else float(o["z_centre"])
    if zc - o["width"] / 2 < 0 or zc + o["width"] / 2 > flume_width:
        raise ParameterError(f"{prefix}.z_centre = {zc:g} m: the obstacle does not fit "
                             f"between the walls z = 0 and {flume_width:g} m")
    o["z_centre"] = zc
    return o


def write_obstacle_meshes(o: dict, outdir: Path, x_front: float) -> dict:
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

