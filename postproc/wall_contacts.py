"""Grain-wall contacts of a snapshot, for the coordination number
Z = (2 N_gg + N_gw) / N (scenes.md section 6).

The decks dump ``c_ncontact`` (``compute contact/atom``), which in LIGGGHTS 3.8
counts a grain's grain-grain contacts only. The grain-wall and grain-obstacle
contacts are counted here from the geometry of one snapshot (centres and
radii, m) and the scene's walls, read from the run folder's ``in.deck`` as run
(:class:`DeckWalls`), so finished run folders can be reduced again:

* a primitive plane wall (``fix ... wall/gran ... primitive type T
  xplane|yplane|zplane V``): one contact when the centre is nearer than its
  radius to the plane;
* the mesh walls (``fix ... wall/gran ... mesh n_meshes K meshes ID...``, each
  ``ID`` a ``fix ID ... mesh/surface[/stress] file F``): one contact per mesh
  *body* when the centre is nearer than its radius to the body's surface
  triangles. A body is the meshes that share vertices (a wedge's or an arc's
  obstacle is one mesh per planar face, all one body): a grain at an edge of
  the obstacle, within reach of two of its triangles or faces, makes one
  contact, as a grain against a flat obstacle does.

Meshes that move (``fix ... move/mesh mesh ID linear vx vy vz``: the slow
drag's obstacle, the full flume's lifted gate) are counted where they are at
the snapshot's step: their STL file is their position when loaded, moved by
``v (step - step_0) dt`` over each motion (``step_0`` the step at which the
``move/mesh`` fix was defined, ``dt`` the deck's ``timestep``). Walls that
come and go (the full flume's gate) are counted in the steps of the runs they
were defined in (:class:`WallPhase`). Any other motion or mesh transform is
refused (:class:`DeckWallError`), never skipped.

The count is geometric and takes every grain: a wall fix on a group (the
cannon's walls act on group ``active`` only, so the idle feed grains feel
none) is still counted for all grains. That changes nothing for the cannon:
the idle feed grains are placed at least 1 nm clear of the base and the side
walls (``decks.samples.remove_overlaps``) and move rigidly at V_i, so none of
them is within reach of a wall; the record says which walls act on a group.
"""
from __future__ import annotations

import os
import shlex
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

__all__ = ["DeckWallError", "PlaneWall", "MeshWall", "WallPhase", "DeckWalls",
           "point_triangle_distance", "plane_contact_counts", "body_contact_counts",
           "wall_contact_counts", "mesh_bodies", "parse_deck_walls", "run_walls"]

AXES = {"xplane": 0, "yplane": 1, "zplane": 2}

#: Vertices (m) nearer than this are one (STL files hold single-precision floats)
VERTEX_TOL_M = 1e-6

#: Mesh fix keywords that would move the mesh away from its STL file's coordinates
MESH_TRANSFORMS = ("move", "rotate", "scale")


class DeckWallError(ValueError):
    """The deck's walls cannot be placed (an unsupported wall, motion or loop)."""


# --------------------------------------------------------------------------- #
# geometry: pure functions of one snapshot
# --------------------------------------------------------------------------- #

def point_triangle_distance(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Distances (n, m) from ``points`` (n, 3) to the triangles (m, 3, 3), m.

    Written here because no installed library has it: scipy's spatial module
    has point-point trees and convex hulls but no point-to-triangle distance,
    numpy-stl only reads and writes meshes (trimesh, which has one, is not a
    dependency). The closest point of a triangle is either the projection of
    the point on its plane, when that falls inside it (barycentric test), or
    the closest point of one of its three edges; a degenerate triangle has
    only its edges.
    """
    p = np.asarray(points, dtype=float)[:, None, :]
    t = np.asarray(triangles, dtype=float)
    a, b, c = t[None, :, 0], t[None, :, 1], t[None, :, 2]
    ab, ac, ap = b - a, c - a, p - a
    d00, d01, d11 = (ab * ab).sum(-1), (ab * ac).sum(-1), (ac * ac).sum(-1)
    d20, d21 = (ap * ab).sum(-1), (ap * ac).sum(-1)
    den = d00 * d11 - d01 * d01
    ok = den > 1e-30 * np.maximum(d00 * d11, 1e-300)
    with np.errstate(invalid="ignore", divide="ignore"):
        v = (d11 * d20 - d01 * d21) / den
        w = (d00 * d21 - d01 * d20) / den
    inside = ok & (v >= 0) & (w >= 0) & (v + w <= 1)
    n = np.cross(ab, ac)
    nn = np.linalg.norm(n, axis=-1, keepdims=True)
    plane = np.abs((ap * np.divide(n, nn, out=np.zeros_like(n), where=nn > 0)).sum(-1))

    def seg(q, e):          # distance from p to the segment q + s e, s in [0, 1]
        qp = p - q
        ee = (e * e).sum(-1)
        s = np.clip(np.divide((qp * e).sum(-1), ee, out=np.zeros(np.broadcast_shapes(
            qp.shape[:-1], ee.shape)), where=ee > 0), 0.0, 1.0)
        return np.linalg.norm(qp - s[..., None] * e, axis=-1)

    edges = np.minimum(np.minimum(seg(a, ab), seg(b, c - b)), seg(c, a - c))
    return np.where(inside, plane, edges)


def plane_contact_counts(pos: np.ndarray, rad: np.ndarray, planes: Sequence) -> np.ndarray:
    """Per grain, how many of the ``planes`` ((axis 0/1/2, value m) pairs, or
    :class:`PlaneWall`) its centre is nearer to than its radius."""
    pos, rad = np.asarray(pos, dtype=float), np.asarray(rad, dtype=float)
    out = np.zeros(len(rad), dtype=np.int64)
    for pl in planes:
        axis, value = (pl.axis, pl.value) if isinstance(pl, PlaneWall) else pl
        out += np.abs(pos[:, int(axis)] - float(value)) < rad
    return out


def body_contact_counts(pos: np.ndarray, rad: np.ndarray, bodies: Sequence[np.ndarray],
                        block: int = 4096) -> np.ndarray:
    """Per grain, how many of the mesh ``bodies`` (each its triangles (m, 3, 3))
    its centre is nearer to than its radius: one contact per body, however
    many of its triangles are within reach. Only the grains in the body's
    bounding box widened by their radius are measured."""
    pos, rad = np.asarray(pos, dtype=float), np.asarray(rad, dtype=float)
    out = np.zeros(len(rad), dtype=np.int64)
    for tris in bodies:
        tris = np.asarray(tris, dtype=float).reshape(-1, 3, 3)
        if not len(tris) or not len(rad):
            continue
        v = tris.reshape(-1, 3)
        lo, hi = v.min(axis=0), v.max(axis=0)
        near = np.all((pos > lo - rad[:, None]) & (pos < hi + rad[:, None]), axis=1)
        idx = np.flatnonzero(near)
        for k in range(0, idx.size, block):
            i = idx[k:k + block]
            d = point_triangle_distance(pos[i], tris).min(axis=1)
            out[i] += d < rad[i]
    return out


def mesh_bodies(meshes: Sequence[np.ndarray], tol_m: float = VERTEX_TOL_M) -> list:
    """Group meshes (each its triangles (m, 3, 3)) into bodies: the meshes that
    share a vertex (within ``tol_m``), transitively. Returns the list of the
    bodies' mesh indices, in order of their first mesh."""
    if not meshes:
        return []
    verts = [np.asarray(m, dtype=float).reshape(-1, 3) for m in meshes]
    owner = np.concatenate([np.full(len(v), i) for i, v in enumerate(verts)])
    pairs = cKDTree(np.concatenate(verts)).query_pairs(tol_m, output_type="ndarray")
    n = len(meshes)
    g = coo_matrix((np.ones(len(pairs)), (owner[pairs[:, 0]], owner[pairs[:, 1]])), shape=(n, n)) \
        if len(pairs) else coo_matrix((n, n))
    _, label = connected_components(g, directed=False)
    groups: dict = {}
    for i, lab in enumerate(label):
        groups.setdefault(lab, []).append(i)
    return list(groups.values())


def wall_contact_counts(pos: np.ndarray, rad: np.ndarray, planes: Sequence = (),
                        meshes: Sequence[np.ndarray] = ()) -> np.ndarray:
    """Per grain, its contacts with the walls of one snapshot: the primitive
    ``planes`` ((axis, value) or :class:`PlaneWall`) and the mesh walls
    (``meshes``: triangles (m, 3, 3) each, where they are at the snapshot),
    one contact per body of meshes sharing vertices (:func:`mesh_bodies`).
    A contact: the centre nearer than the radius (m)."""
    bodies = [np.concatenate([np.asarray(meshes[i]).reshape(-1, 3, 3) for i in grp])
              for grp in mesh_bodies(list(meshes))]
    return plane_contact_counts(pos, rad, planes) + body_contact_counts(pos, rad, bodies)


# --------------------------------------------------------------------------- #
# the walls of a deck
# --------------------------------------------------------------------------- #

@dataclass(frozen=True)
class PlaneWall:
    """A primitive plane wall: ``fix`` its wall/gran fix, on ``group``."""
    fix: str
    group: str
    axis: int
    value: float

    @property
    def spec(self) -> str:
        return f"{'xyz'[self.axis]}plane {self.value:g}"


#: A motion's end step when the deck does not give it (an unfix after a run it cannot count)
UNKNOWN_STEP = -1


@dataclass
class MeshWall:
    """A mesh (``fix ID ... mesh/surface[/stress] file F``) as the wall/gran
    fixes use it: ``triangles`` (m, 3, 3) as in its STL file. ``motions``:
    ``[step_0, step_1, velocity (m/s), dt (s)]`` of each ``move/mesh linear``
    (``step_1`` None while it still moves; ``step_0`` None or ``step_1``
    :data:`UNKNOWN_STEP` where the deck does not give the step); ``offset``:
    its displacement (m) when the step counter was last reset (None: unknown)."""
    mesh: str
    file: str
    triangles: np.ndarray
    motions: list = field(default_factory=list)
    offset: Optional[np.ndarray] = field(default_factory=lambda: np.zeros(3))

    def displacement(self, step: int) -> np.ndarray:
        """How far (m) the mesh has moved from its STL file's position at ``step``."""
        if self.offset is None:
            raise DeckWallError(f"mesh {self.mesh!r}: moved before a reset_timestep for a number of "
                                f"steps the deck does not give; its position is unknown")
        d = np.array(self.offset, dtype=float)
        for s0, s1, v, dt in self.motions:
            if s0 is None or s1 == UNKNOWN_STEP:
                raise DeckWallError(f"mesh {self.mesh!r}: its move/mesh starts or stops at a step the "
                                    f"deck does not give (a run in a loop); its position is unknown")
            end = step if s1 is None else min(step, s1)
            if end > s0:
                d += np.asarray(v) * (end - s0) * dt
        return d

    def triangles_at(self, step: int) -> np.ndarray:
        """Its triangles where they are at ``step``."""
        return self.triangles + self.displacement(step)

    def describe_motion(self) -> Optional[str]:
        if not self.motions:
            return None
        return "; ".join(f"linear ({', '.join(f'{x:g}' for x in v)}) m/s from step {s0}"
                         + ("" if s1 is None else f" to step {s1}") for s0, s1, v, _ in self.motions)


@dataclass
class WallPhase:
    """The walls of a stretch of the run: steps ``step_lo`` .. ``step_hi``
    (inclusive; None: not given by the deck, or open-ended)."""
    step_lo: Optional[int]
    step_hi: Optional[int]
    planes: tuple
    meshes: tuple          # ((wall fix, its group, MeshWall), ...)

    def contains(self, step: int) -> bool:
        return (self.step_lo is None or self.step_lo <= step) and \
               (self.step_hi is None or step <= self.step_hi)

    def known(self) -> bool:
        return self.step_lo is not None

    def key(self) -> tuple:
        return (tuple((p.axis, p.value) for p in self.planes),
                tuple((m.mesh, id(m)) for _, _, m in self.meshes))

    def describe(self) -> dict:
        walls = [{"fix": p.fix, "kind": "plane", "plane": p.spec, "group": p.group} for p in self.planes]
        by_fix: dict = {}
        for fix, group, m in self.meshes:
            w = by_fix.setdefault(fix, {"fix": fix, "kind": "mesh", "group": group, "meshes": [],
                                        "files": [], "moving": {}})
            w["meshes"].append(m.mesh)
            w["files"].append(m.file)
            if m.motions:
                w["moving"][m.mesh] = m.describe_motion()
        return {"steps": [self.step_lo, self.step_hi], "walls": walls + list(by_fix.values())}


#: The commands the walk reads; every other one is passed over untokenised
COMMANDS = ("fix", "unfix", "run", "reset_timestep", "timestep", "label", "if", "dump", "undump",
            "include")


def _commands(text: str) -> list:
    """The deck's commands that matter here, as token lists: comments dropped
    (``#`` outside quotes), ``&`` continuations joined, quotes honoured."""
    out, cont = [], ""
    for raw in text.splitlines():
        line = cont + raw
        cont = ""
        if line.rstrip().endswith("&"):
            cont = line.rstrip()[:-1] + " "
            continue
        words = line.split(None, 1)
        if not words or words[0] not in COMMANDS:
            continue
        try:
            toks = shlex.split(line, comments=True, posix=True)
        except ValueError as exc:
            raise DeckWallError(f"deck line {line!r}: {exc}") from None
        if toks:
            out.append(toks)
    return out


def _num(tok: str, what: str) -> float:
    try:
        return float(tok)
    except ValueError:
        raise DeckWallError(f"{what}: {tok!r} is not a number (variables are not evaluated)") from None


def parse_deck_walls(text: str, load_mesh: Callable[[str], np.ndarray]) -> tuple:
    """Walk a LIGGGHTS deck and return ``(phases, dt_s)``: the
    :class:`WallPhase` of each ``run`` after the last ``reset_timestep`` (and a
    last open-ended one, the walls at the deck's end), ``dt_s`` its
    ``timestep``. ``load_mesh(file)`` gives a mesh file's triangles.

    The step counter follows ``reset_timestep``, ``run N`` and ``run N upto``;
    a run it cannot count (a variable, a run in an ``if``, a numbered run
    after a ``label``, which a ``jump`` may repeat) leaves the step unknown
    until the next ``reset_timestep`` or ``run N upto``.
    """
    fixes: dict = {}            # id -> (kind, object)
    meshes: dict = {}           # mesh fix id -> MeshWall
    step: Optional[int] = 0
    looped = False
    dt = None
    phases: list = []
    dump_before_reset = False

    def state(lo, hi):
        planes = tuple(o for k, o in fixes.values() if k == "plane")
        ms = []
        for k, o in fixes.values():
            if k == "meshwall":
                fix, group, ids = o
                for mid in ids:
                    if mid not in meshes:
                        raise DeckWallError(f"fix {fix}: mesh {mid!r} is not defined")
                    ms.append((fix, group, meshes[mid]))
        return WallPhase(lo, hi, planes, tuple(ms))

    for toks in _commands(text):
        cmd = toks[0]
        if cmd == "include":
            raise DeckWallError(f"include {toks[1] if len(toks) > 1 else ''}: the walls of an included "
                                f"file are not read")
        elif cmd == "timestep":
            dt = _num(toks[1], "timestep")
        elif cmd == "label":
            looped = True
        elif cmd == "reset_timestep":
            new = int(_num(toks[1], "reset_timestep"))
            for m in meshes.values():           # what a mesh has moved so far becomes its offset
                if not m.motions:
                    continue
                try:
                    m.offset = None if step is None else m.displacement(step)
                except DeckWallError:
                    m.offset = None
                m.motions = [[new, None, v, d] for s0, s1, v, d in m.motions if s1 is None]
            step, looped, phases = new, False, []
            dump_before_reset = dump_before_reset or any(k == "dump" for k, _ in fixes.values())
        elif cmd == "dump":
            fixes["dump:" + toks[1]] = ("dump", None)
        elif cmd == "undump":
            fixes.pop("dump:" + toks[1], None)
        elif cmd == "run":
            lo = step
            upto = "upto" in toks[2:]
            try:
                n = int(toks[1])
            except ValueError:
                n = None
            if n is None or "every" in toks[2:]:
                hi = None
            elif upto:
                hi = n
            else:
                hi = None if (step is None or looped) else step + n
            phases.append(state(lo, hi))
            step = hi
        elif cmd == "if":
            if any(t.split()[:1] == ["run"] for t in toks[1:]):
                phases.append(state(step, None))
                step = None
        elif cmd == "unfix":
            kind, obj = fixes.pop(toks[1], (None, None))
            if kind == "move":
                for seg in obj.motions:
                    if seg[1] is None:
                        seg[1] = UNKNOWN_STEP if step is None else step
            elif kind == "mesh":
                meshes.pop(toks[1], None)
        elif cmd == "fix" and len(toks) >= 4:
            fid, group, style, args = toks[1], toks[2], toks[3], toks[4:]
            if style.startswith("mesh/surface"):
                bad = [k for k in MESH_TRANSFORMS if k in args]
                if bad:
                    raise DeckWallError(f"fix {fid}: mesh keyword {bad[0]!r} (a transform of the STL "
                                        f"file) is not supported")
                if "file" not in args:
                    raise DeckWallError(f"fix {fid}: {style} without a file")
                f = args[args.index("file") + 1]
                meshes[fid] = MeshWall(fid, f, np.asarray(load_mesh(f), dtype=float).reshape(-1, 3, 3))
                fixes[fid] = ("mesh", meshes[fid])
            elif style == "wall/gran":
                if "primitive" in args:
                    i = args.index("primitive")
                    kind = args[i + 3] if len(args) > i + 3 else ""
                    if kind not in AXES:
                        raise DeckWallError(f"fix {fid}: primitive wall {kind!r} is not supported "
                                            f"(xplane, yplane, zplane)")
                    fixes[fid] = ("plane", PlaneWall(fid, group, AXES[kind],
                                                     _num(args[i + 4], f"fix {fid}")))
                elif "mesh" in args and "meshes" in args:
                    i = args.index("n_meshes")
                    k = int(_num(args[i + 1], f"fix {fid} n_meshes"))
                    j = args.index("meshes")
                    fixes[fid] = ("meshwall", (fid, group, tuple(args[j + 1:j + 1 + k])))
                else:
                    raise DeckWallError(f"fix {fid}: wall/gran neither primitive nor mesh")
            elif style == "move/mesh":
                if "mesh" not in args:
                    raise DeckWallError(f"fix {fid}: move/mesh without a mesh")
                mid = args[args.index("mesh") + 1]
                i = args.index("mesh") + 2
                if mid not in meshes:
                    raise DeckWallError(f"fix {fid}: mesh {mid!r} is not defined")
                if len(args) < i + 4 or args[i] != "linear":
                    raise DeckWallError(f"fix {fid}: move/mesh {args[i] if len(args) > i else ''!r} is "
                                        f"not supported (linear only)")
                if dt is None:
                    raise DeckWallError(f"fix {fid}: move/mesh before the deck's timestep")
                v = np.array([_num(x, f"fix {fid} velocity") for x in args[i + 1:i + 4]])
                meshes[mid].motions.append([step, None, v, dt])
                fixes[fid] = ("move", meshes[mid])
            else:
                fixes[fid] = ("other", style)
    phases.append(state(step, None))
    if dump_before_reset:
        raise DeckWallError("a dump is defined before the deck's last reset_timestep: its snapshots' "
                            "steps restart there, which walls they saw is ambiguous")
    return phases, dt


class DeckWalls:
    """The walls of a run, from its deck (:func:`parse_deck_walls`); counts a
    snapshot's grain-wall contacts at its step (:meth:`contacts`)."""

    def __init__(self, phases: list, dt_s: Optional[float], deck: str = "in.deck"):
        self.phases, self.dt_s, self.deck = phases, dt_s, deck
        #: step -> why its walls could not be placed (filled by the reduction's frames)
        self.unplaced: dict = {}

    @classmethod
    def from_text(cls, text: str, base_dir, deck: str = "in.deck") -> "DeckWalls":
        from meshes import read_stl_triangles     # numpy-stl's reader (ASCII or binary STL)
        base = os.fspath(base_dir)

        def load(f):
            p = f if os.path.isabs(f) else os.path.join(base, f)
            if not os.path.exists(p):
                raise DeckWallError(f"mesh file {f!r} of the deck is not in {base}")
            return read_stl_triangles(p)
        phases, dt = parse_deck_walls(text, load)
        return cls(phases, dt, deck)

    @classmethod
    def from_run(cls, run_dir, deck: str = "in.deck") -> "DeckWalls":
        path = os.path.join(os.fspath(run_dir), deck)
        with open(path) as fh:
            return cls.from_text(fh.read(), run_dir, deck)

    def phase_at(self, step: int) -> WallPhase:
        """The walls at ``step``: the first phase whose steps are known to hold
        it; else the phases that may hold it (steps the deck does not give),
        if they all have the same walls; else :class:`DeckWallError`."""
        cand = [p for p in self.phases if p.contains(step)]
        for p in cand:
            if p.step_lo is not None and p.step_hi is not None:
                return p
        if cand and all(p.key() == cand[0].key() for p in cand):
            return cand[0]
        raise DeckWallError(f"step {step}: the deck does not say which walls were there "
                            f"({len(cand)} stretches of the run, with different walls, may hold it)")

    def positions(self, step: int) -> tuple:
        """(planes, mesh triangles at ``step``, their fixes) of the walls at ``step``."""
        ph = self.phase_at(step)
        return ph.planes, [m.triangles_at(step) for _, _, m in ph.meshes], ph

    def contacts(self, pos: np.ndarray, rad: np.ndarray, step: int) -> np.ndarray:
        """Per grain, its contacts with the walls at ``step`` (:func:`wall_contact_counts`)."""
        planes, tris, _ = self.positions(int(step))
        return wall_contact_counts(pos, rad, planes, tris)

    def record(self) -> dict:
        """What the summary records: the walls counted, per phase of the run,
        and how."""
        phases = [p.describe() for p in self.phases]
        # the open-ended phase after the last countable run repeats that run's walls
        if len(phases) > 1 and phases[-1]["walls"] == phases[-2]["walls"]:
            phases[-2]["steps"][1] = None
            phases.pop()
        notes = ["a plane wall: one contact when the centre is nearer than its radius to the plane; "
                 "mesh walls: one contact per body (the meshes that share vertices, e.g. the faces "
                 "of an obstacle) when the centre is nearer than its radius to its triangles"]
        groups = sorted({w["group"] for p in phases for w in p["walls"]} - {"all"})
        if groups:
            notes.append(f"walls on group(s) {', '.join(map(repr, groups))} act on those grains only "
                         f"(the cannon's idle feed feels none); counted here for every grain: the "
                         f"idle feed grains are placed clear of the base and the walls and move "
                         f"rigidly, so none is within reach of one")
        for p in phases:
            for w in p["walls"]:
                for mesh, motion in (w.get("moving") or {}).items():
                    notes.append(f"mesh {mesh!r} moves (move/mesh {motion}): counted at its "
                                 f"position at each snapshot's step (the STL file's, moved by "
                                 f"v (step - step_0) dt, dt = {self.dt_s:g} s)")
        return {"source": self.deck, "phases": phases, "notes": list(dict.fromkeys(notes))}


def run_walls(run_dir, deck: str = "in.deck") -> tuple:
    """``(DeckWalls or None, record)`` of a run folder: None, with the reason in
    the record, when it has no deck or the deck's walls cannot be placed
    (:class:`DeckWallError`: an unsupported wall or motion)."""
    path = os.path.join(os.fspath(run_dir), deck)
    if not os.path.exists(path):
        return None, {"source": None, "note": f"no {deck} in the run folder: the walls are unknown, "
                                              f"Z (with wall contacts) is not computed"}
    try:
        w = DeckWalls.from_run(run_dir, deck)
    except DeckWallError as exc:
        return None, {"source": deck, "error": str(exc),
                      "note": "the walls could not be placed: Z (with wall contacts) is not computed"}
    return w, w.record()
