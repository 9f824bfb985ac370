"""Grain-wall contacts for the coordination number (postproc.wall_contacts):
the counting on hand-made geometry, the walls read from rendered scene decks
(cannon, slow drag with its moving obstacle, full flume with its lifted gate),
and, where LIGGGHTS is installed, the same contacts as LIGGGHTS' own."""
import shutil
import subprocess

import numpy as np
import pytest
import yaml

import meshes
from conftest import write_bcc_sample
from decks import scenes
from meshes import read_stl_triangles
from postproc.dumpio import find_dump_files, iter_dump
from postproc.wall_contacts import (DeckWallError, DeckWalls, body_contact_counts, mesh_bodies,
                                    parse_deck_walls, plane_contact_counts, point_triangle_distance,
                                    run_walls, wall_contact_counts)

R = 0.0025
W = 0.20
X_FACE, Z_C, L_O, H_O, DEPTH = 0.5, 0.10, 0.04, 0.04, 0.01
PLANES = [(1, 0.0), (2, 0.0), (2, W)]          # base y = 0, side walls z = 0 and W


def flat_obstacle():
    """The flat obstacle as the decks mesh it: one closed prism (no bottom face), one mesh."""
    faces = meshes.obstacle_faces("flat", L_O, H_O, X_FACE, Z_C, depth=DEPTH)
    return np.concatenate([f["triangles"] for f in faces])


# ------------------------------------------------------------------ geometry

def test_point_triangle_distance_against_a_sampled_triangle():
    rng = np.random.default_rng(3)
    tri = rng.normal(size=(3, 3))
    n = 300                                       # barycentric grid on the triangle
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    u, v = i[keep] / n, j[keep] / n
    samples = tri[0] + u[:, None] * (tri[1] - tri[0]) + v[:, None] * (tri[2] - tri[0])
    step = max(np.linalg.norm(tri[1] - tri[0]), np.linalg.norm(tri[2] - tri[0])) / n
    pts = np.vstack([rng.normal(size=(40, 3)) * 2,           # all around it
                     tri.mean(axis=0) + 0.01 * rng.normal(size=(5, 3))])   # just off its face
    d = point_triangle_distance(pts, tri[None])[:, 0]
    brute = np.linalg.norm(pts[:, None, :] - samples[None], axis=-1).min(axis=1)
    assert np.all(d <= brute + 1e-12)             # never above a point of the triangle
    assert np.all(brute - d <= step)              # and within the sampling step of the nearest
    # the vertices and a degenerate (zero-area) triangle: its edges only
    assert point_triangle_distance(tri, tri[None])[:, 0] == pytest.approx(0.0, abs=1e-15)
    seg = np.array([[[0, 0, 0], [1, 0, 0], [2, 0, 0]]], dtype=float)
    assert point_triangle_distance(np.array([[0.5, 1.0, 0.0], [3.0, 0.0, 0.0]]), seg)[:, 0] == \
        pytest.approx([1.0, 1.0])


def test_contacts_of_hand_placed_grains():
    tris = flat_obstacle()
    x0 = X_FACE
    grains = {
        "on the base": ((0.2, 0.8 * R, Z_C), 1),
        "in the corner of the base and the side wall": ((0.2, 0.8 * R, 0.6 * R), 2),
        "on the far side wall only": ((0.2, 0.05, W - 0.9 * R), 1),
        "against the obstacle's face": ((x0 - 0.9 * R, 0.03, Z_C - 0.01), 1),
        "on the edge of its face and top": ((x0 - 0.6 * R, H_O + 0.6 * R, Z_C), 1),
        "on the edge of its face and side": ((x0 - 0.6 * R, 0.02, Z_C - L_O / 2 - 0.6 * R), 1),
        "on its face's diagonal (two triangles)": ((x0 - 0.5 * R, 0.02, Z_C), 1),
        "in the corner of its face and the base": ((x0 - 0.7 * R, 0.7 * R, Z_C), 2),
        "on its top": ((x0 + DEPTH / 2, H_O + 0.99 * R, Z_C), 1),
        "just out of reach of the face": ((x0 - 1.0001 * R, 0.03, Z_C - 0.01), 0),
        "just out of reach of the edge": ((x0 - 0.708 * R, H_O + 0.708 * R, Z_C), 0),
        "just out of reach of the base": ((0.2, 1.0001 * R, Z_C), 0),
        "in the open": ((0.3, 0.05, Z_C), 0),
    }
    pos = np.array([p for p, _ in grains.values()])
    rad = np.full(len(pos), R)
    want = np.array([n for _, n in grains.values()])
    got = wall_contact_counts(pos, rad, PLANES, [tris])
    assert dict(zip(grains, got.tolist())) == dict(zip(grains, want.tolist()))
    # the diagonal grain is within reach of both triangles of the face, counted once
    k = list(grains).index("on its face's diagonal (two triangles)")
    assert (point_triangle_distance(pos[[k]], tris)[0] < R).sum() == 2
    k = list(grains).index("on the edge of its face and top")
    assert (point_triangle_distance(pos[[k]], tris)[0] < R).sum() == 2      # one of the face, one of the top
    # the parts add up: planes alone, the obstacle alone
    assert np.array_equal(plane_contact_counts(pos, rad, PLANES) + body_contact_counts(pos, rad, [tris]),
                          got)
    # a grain's own radius decides (a larger grain reaches the face)
    far = np.array([[x0 - 1.5 * R, 0.03, Z_C]])
    assert wall_contact_counts(far, [R], (), [tris])[0] == 0
    assert wall_contact_counts(far, [1.6 * R], (), [tris])[0] == 1


def test_an_obstacle_of_several_meshes_is_one_body():
    """A wedge is meshed one file per planar face (the force split): a grain
    at its apex edge touches two of those meshes, and one obstacle."""
    faces = meshes.obstacle_faces("wedge", 0.06, 0.04, X_FACE, Z_C, depth=DEPTH, apex_deg=90)
    parts = [f["triangles"] for f in faces]
    assert len(parts) == 6 and mesh_bodies(parts) == [list(range(6))]
    apex = np.array([[X_FACE - 0.6 * R, 0.02, Z_C]])
    near = [i for i, t in enumerate(parts) if point_triangle_distance(apex, t).min() < R]
    assert len(near) == 2                                  # the two front faces
    assert wall_contact_counts(apex, [R], (), parts)[0] == 1
    # a separate body (a gate far upstream) is its own: a grain touching both counts 2
    gate = meshes.gate(X_FACE - 1.2 * R, W, 0.05)
    assert mesh_bodies(parts + [gate]) == [list(range(6)), [6]]
    between = np.array([[X_FACE - 0.6 * R, 0.02, Z_C]])
    assert wall_contact_counts(between, [R], (), parts + [gate])[0] == 2


# ------------------------------------------------------------------ decks

def _lattice_sample(path, L=0.30, W_=0.20, H=0.045, r=2.466e-3):
    return write_bcc_sample(path, L, W_, H, r, 2500.0, "test lattice")


@pytest.fixture(scope="module")
def cannon_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("cannon")
    p = scenes.merge(scenes.default_params("cannon"), {"sample": str(_lattice_sample(d / "sample.data"))})
    scenes.render_scene("cannon", p, d / "run")
    return d / "run"


def test_the_walls_of_a_rendered_cannon_deck(cannon_run):
    par = yaml.safe_load((cannon_run / "params.yaml").read_text())
    walls = DeckWalls.from_run(cannon_run)
    deck = (cannon_run / "in.deck").read_text()
    assert walls.dt_s == pytest.approx(par["time_step"], rel=1e-9)
    for step in (0, 363, 10 ** 6):                 # the walls of the whole flow
        planes, tris, ph = walls.positions(step)
        assert [(p.fix, p.spec, p.group) for p in planes] == [
            ("w_base", "yplane 0", "active"), ("w_zlo", "zplane 0", "active"),
            ("w_zhi", f"zplane {par['flume']['width']:g}", "active")]
        assert [(f, g, m.mesh, m.file) for f, g, m in ph.meshes] == [("w_obst", "active", "obst",
                                                                      "meshes/obst.stl")]
        np.testing.assert_array_equal(tris[0], read_stl_triangles(cannon_run / "meshes" / "obst.stl"))
    rec = walls.record()
    assert rec["source"] == "in.deck" and len(rec["phases"]) == 1 and rec["phases"][0]["steps"] == [0, None]
    assert any("group(s) 'active'" in n and "idle feed" in n for n in rec["notes"])
    assert "feed_chunk" in deck and "group active region active_zone" in deck
    # a grain against the obstacle's face and on the base: two contacts
    o = par["obstacle"]
    g = np.array([[o["x_face"] - 0.5 * R, 0.9 * R, o["z_centre"]]])
    assert walls.contacts(g, [R], 363)[0] == 2


def test_the_walls_of_a_rendered_wedge_cannon_deck(tmp_path):
    p = scenes.merge(scenes.default_params("cannon"), {
        "sample": str(_lattice_sample(tmp_path / "sample.data")),
        "obstacle": {"screen": None, "shape": "wedge", "apex_deg": 90, "width": 0.06, "height": 0.04}})
    scenes.render_scene("cannon", p, tmp_path / "run")
    walls = DeckWalls.from_run(tmp_path / "run")
    planes, tris, ph = walls.positions(0)
    assert len(planes) == 3 and len(tris) == 6 and {m.mesh for _, _, m in ph.meshes} == {
        "obst_front0", "obst_front1", "obst_side_lo", "obst_side_hi", "obst_rear", "obst_top"}
    assert mesh_bodies(tris) == [list(range(6))]
    (w,) = [w for w in walls.record()["phases"][0]["walls"] if w["kind"] == "mesh"]
    assert w["fix"] == "w_obst" and len(w["meshes"]) == 6 and w["moving"] == {}


def test_the_slow_drags_obstacle_is_counted_where_it_has_moved(tmp_path):
    bed = write_bcc_sample(tmp_path / "bed.data", 0.11, 0.10, 0.03, 2.466e-3, 2500.0, "bed")
    scenes.render_scene("slow_drag", {"sample": str(bed), "mould": {"length": 0.12, "width": 0.10}},
                        tmp_path / "run")
    run = tmp_path / "run"
    par = yaml.safe_load((run / "params.yaml").read_text())
    V, dt, x0 = par["drag"]["speed"], par["time_step"], par["obstacle"]["x_face"]
    walls = DeckWalls.from_run(run)
    stl = read_stl_triangles(run / "meshes" / "obst.stl")
    assert stl[..., 0].min() == pytest.approx(x0, abs=1e-7)
    n = int(par["derived"]["n_steps"])
    # at the run's end the face is where the parameters say
    assert x0 - V * n * dt == pytest.approx(par["obstacle"]["x_face_end"], abs=V * dt)
    for step in (0, n // 2, n):
        planes, tris, _ = walls.positions(step)
        assert sorted(p.spec for p in planes) == sorted(
            ["yplane 0", "xplane 0", f"xplane {par['mould']['length']:g}", "zplane 0",
             f"zplane {par['mould']['width']:g}"])
        shift = tris[0] - stl
        np.testing.assert_allclose(shift[..., 0], -V * step * dt, rtol=1e-9, atol=1e-15)
        np.testing.assert_array_equal(shift[..., 1:], 0.0)
    # a grain just in front of the face at mid-run touches it then, not at t = 0
    s = n // 2
    g = np.array([[x0 - V * s * dt - 0.5 * R, 0.01, par["obstacle"]["z_centre"]]])
    assert walls.contacts(g, [R], s)[0] == 1 and walls.contacts(g, [R], 0)[0] == 0
    notes = " ".join(walls.record()["notes"])
    assert "mesh 'obst' moves" in notes and f"linear ({-V:g}, 0, 0) m/s from step 0" in notes


def test_the_full_flumes_gate_is_counted_while_it_lifts_and_not_after(tmp_path):
    p = {"reservoir": {"length": 0.06, "height_upper": 0.053, "height_at_gate": 0.05, "lid": True},
         "gate": {"opening": "lift", "lift_speed": 0.5, "lift_height": 0.03}}
    scenes.render_scene("full_flume", p, tmp_path / "run")
    run = tmp_path / "run"
    deck = (run / "in.deck").read_text()
    par = yaml.safe_load((run / "params.yaml").read_text())
    dt = par["time_step"]
    n_lift = int(deck.split("move/mesh mesh gate linear 0.0 0.5 0.0\nrun ")[1].split()[0])
    assert n_lift * dt == pytest.approx(0.03 / 0.5, rel=1e-3)
    walls = DeckWalls.from_run(run)
    gate = read_stl_triangles(run / "meshes" / "gate.stl")
    planes = {p.spec for p in walls.positions(0)[0]}
    assert planes == {"yplane 0", "zplane 0", f"zplane {par['flume']['width']:g}",
                      f"xplane {par['reservoir']['x_upper']:g}"}
    for step in (0, n_lift // 2, n_lift):                 # the lift: gate, lid, obstacle
        _, tris, ph = walls.positions(step)
        assert [m.mesh for _, _, m in ph.meshes] == ["gate", "lid", "obst"]
        np.testing.assert_allclose(tris[0] - gate, np.broadcast_to([0.0, 0.5 * step * dt, 0.0], gate.shape),
                                   atol=1e-12)
    for step in (n_lift + 1, 10 * n_lift):                # after it: no gate
        _, tris, ph = walls.positions(step)
        assert [(f, m.mesh) for f, _, m in ph.meshes] == [("w_obst", "lid"), ("w_obst", "obst")]
    rec = walls.record()
    assert [ph["steps"] for ph in rec["phases"]] == [[0, n_lift], [n_lift, None]]
    assert any("mesh 'gate' moves" in n and f"to step {n_lift}" in n for n in rec["notes"])


DECK_HEAD = """timestep 1e-5
fix obst all mesh/surface file meshes/obst.stl type 2
fix w_base all wall/gran model hertz tangential history primitive type 2 yplane 0.0
fix w_obst all wall/gran model hertz tangential history mesh n_meshes 1 meshes obst
"""


@pytest.mark.parametrize("line, msg", [
    ("fix mv all move/mesh mesh obst rotate origin 0 0 0 axis 0 0 1 period 1", "linear only"),
    ("fix w_cyl all wall/gran model hertz primitive type 2 zcylinder 0.01 0 0", "zcylinder"),
    ("fix other all mesh/surface file meshes/obst.stl type 2 scale 0.001", "'scale'"),
    ("fix w_x all wall/gran model hertz primitive type 2 xplane ${xw}", "not a number"),
])
def test_walls_that_cannot_be_placed_are_refused(tmp_path, line, msg):
    (tmp_path / "meshes").mkdir()
    meshes.write_stl(tmp_path / "meshes" / "obst.stl", flat_obstacle())
    (tmp_path / "in.deck").write_text(DECK_HEAD + line + "\nrun 1000\n")
    with pytest.raises(DeckWallError, match=msg):
        DeckWalls.from_run(tmp_path)
    walls, rec = run_walls(tmp_path)
    assert walls is None and msg.strip("'") in rec["error"] and "not computed" in rec["note"]


def test_a_run_folder_without_a_deck_has_no_walls(tmp_path):
    walls, rec = run_walls(tmp_path)
    assert walls is None and rec["source"] is None and "no in.deck" in rec["note"]


def test_a_moving_mesh_whose_start_the_deck_does_not_give_is_refused_when_used(tmp_path):
    text = DECK_HEAD + "label again\nrun 100\nfix mv all move/mesh mesh obst linear 1 0 0\nrun 100\n"
    phases, _ = parse_deck_walls(text, lambda f: flat_obstacle())
    w = DeckWalls(phases, 1e-5)
    with pytest.raises(DeckWallError, match="does not say which walls|position is unknown"):
        w.positions(150)


# ------------------------------------------------------------------ against LIGGGHTS

LIG_DECK = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block 0 0.05 -0.001 0.05 0 0.05 units box
create_box 2 reg
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.45 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5
fix m4 all property/global coefficientFriction peratomtypepair 2 0.3 0.3 0.3 0.3
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-5
fix obst all mesh/surface file meshes/obst.stl type 2
fix w_base all wall/gran model hertz tangential history primitive type 2 yplane 0.0 store_force yes
fix w_zlo all wall/gran model hertz tangential history primitive type 2 zplane 0.0 store_force yes
fix w_xlo all wall/gran model hertz tangential history primitive type 2 xplane 0.0 store_force yes
fix w_obst all wall/gran model hertz tangential history mesh n_meshes 1 meshes obst
fix integr all nve/sphere
fix mv all move/mesh mesh obst linear -0.1 0.0 0.0
fix gravi all gravity 9.81 vector -0.3 -1.0 -0.3
lattice sc 0.0052
region ins block 0.001 0.049 0.001 0.049 0.001 0.049 units box
region obox block 0.027 0.043 -1 0.023 0.012 0.038 units box
create_atoms 1 region ins
delete_atoms region obox
set group all diameter 0.0049 density 2500
velocity all set 0 -0.3 0
compute wl all wall/gran/local id
dump d1 all custom 2000 dump/particles.*.txt id type radius x y z vx vy vz f_force_w_base[2] f_force_w_zlo[3] f_force_w_xlo[1]
dump_modify d1 format "%d %d %.10g %.10g %.10g %.10g %.10g %.10g %.10g %g %g %g"
dump d2 all local 2000 dump/walls.*.txt c_wl[1] c_wl[2] c_wl[3]
run 8000
"""


@pytest.mark.skipif(shutil.which("liggghts") is None, reason="LIGGGHTS not installed")
def test_the_contacts_are_those_liggghts_finds(tmp_path):
    """Grains thrown into a corner of three plane walls around a box obstacle
    moving at 0.1 m/s (8000 steps): per snapshot, the grains touching each
    plane are those with a wall force (store_force), and those touching the
    obstacle those in LIGGGHTS' own list of mesh contacts (wall/gran/local),
    with the mesh where move/mesh has taken it."""
    (tmp_path / "dump").mkdir()
    (tmp_path / "meshes").mkdir()
    faces = meshes.obstacle_faces("flat", 0.02, 0.02, 0.03, 0.025, depth=0.01)
    meshes.write_faces(tmp_path / "meshes", faces, prefix="obst", merge=True)
    (tmp_path / "in.deck").write_text(LIG_DECK)
    r = subprocess.run(["liggghts", "-in", "in.deck", "-log", "log.txt", "-screen", "/dev/null"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    walls = DeckWalls.from_run(tmp_path)
    stl = read_stl_triangles(tmp_path / "meshes" / "obst.stl")
    pfiles, wfiles = find_dump_files(tmp_path / "dump", "particles"), find_dump_files(tmp_path / "dump", "walls")
    assert len(pfiles) == len(wfiles) == 5
    n_plane = n_mesh = 0
    static_differs = False
    for pf, wf in zip(pfiles, wfiles):
        (p,) = list(iter_dump(pf))
        (c,) = list(iter_dump(wf))
        pos, rad, ids = p.cols("x", "y", "z"), p["radius"], p["id"].astype(int)
        planes, tris, _ = walls.positions(p.timestep)
        for pl, col in zip(planes, ("f_force_w_base[2]", "f_force_w_zlo[3]", "f_force_w_xlo[1]")):
            mine = plane_contact_counts(pos, rad, [pl]) > 0
            np.testing.assert_array_equal(mine, p[col] != 0, err_msg=f"{pl.fix} at step {p.timestep}")
            n_plane += mine.sum()
        lig = set(c["c_wl[3]"].astype(int).tolist()) if c.n else set()
        mine = set(ids[body_contact_counts(pos, rad, tris) > 0].tolist())
        assert mine == lig, p.timestep
        n_mesh += len(lig)
        static = set(ids[body_contact_counts(pos, rad, [stl]) > 0].tolist())
        static_differs |= static != lig
    assert n_plane > 300 and n_mesh > 30           # the test saw contacts of both kinds
    assert static_differs                          # and the obstacle's motion mattered
