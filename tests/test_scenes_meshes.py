"""Obstacle and gate meshes (meshes/__init__.py): geometry checks, no LIGGGHTS."""
import math

import numpy as np
import pytest

import meshes


def _normals(tris):
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    return n / np.linalg.norm(n, axis=1)[:, None]


def _volume(faces):
    """Volume of the (open-bottom) prism from the divergence theorem, bottom on y = y0."""
    tris = np.concatenate([f["triangles"] for f in faces])
    # closed by the missing bottom: the y-component flux ∫ y n_y dA = V when y0 = 0
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]) / 2
    c = tris.mean(axis=1)
    return float((c[:, 1] * n[:, 1]).sum())


@pytest.mark.parametrize("shape,kw", [("flat", {}), ("wedge", {"apex_deg": 30}),
                                      ("wedge", {"apex_deg": 150}), ("arc", {"curvature": 0.3}),
                                      ("arc", {"curvature": 1.0})])
def test_projected_face_is_width_by_height(shape, kw):
    f = meshes.obstacle_faces(shape, 0.04, 0.04, 1.0, 0.1, **kw)
    assert meshes.projected_area(f) == pytest.approx(0.0016, rel=1e-9)


def test_disc_projected_area_is_pi_r2_and_sits_on_the_base():
    f = meshes.obstacle_faces("disc", 0.04, 0.04, 1.0, 0.1)
    assert meshes.projected_area(f) == pytest.approx(math.pi * 0.02 ** 2, rel=1e-9)
    tris = np.concatenate([x["triangles"] for x in f])
    assert tris[:, :, 1].min() == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("shape", ["flat", "wedge", "arc"])
def test_face_normals_are_outward_and_unit(shape):
    f = meshes.obstacle_faces(shape, 0.04, 0.04, 1.0, 0.1, apex_deg=60, curvature=0.7)
    tris = np.concatenate([x["triangles"] for x in f])
    centre = tris.reshape(-1, 3).mean(axis=0)
    for face in f:
        n = _normals(face["triangles"])
        assert np.allclose(n, face["normal"], atol=1e-9), face["name"]
        c = face["triangles"].mean(axis=1)
        assert (np.einsum("ij,ij->i", c - centre, n) > 0).all(), face["name"]


def test_wedge_apex_angle_and_length():
    f = {x["name"]: x for x in meshes.obstacle_faces("wedge", 0.04, 0.04, 1.0, 0.1, apex_deg=60)}
    n0, n1 = f["front0"]["normal"], f["front1"]["normal"]
    # angle between the faces' normals = 180 - apex
    assert math.degrees(math.acos(np.dot(n0, n1))) == pytest.approx(120.0)
    assert meshes.wedge_length(0.04, 60) == pytest.approx(0.02 / math.tan(math.radians(30)))
    xs = np.concatenate([x["triangles"] for x in f.values()])[:, :, 0]
    assert xs.min() == pytest.approx(1.0) and xs.max() == pytest.approx(1.0 + 0.02 * math.sqrt(3) + 0.01)


def test_arc_vertices_on_the_circle():
    c = 0.5
    f = meshes.obstacle_faces("arc", 0.04, 0.04, 1.0, 0.1, curvature=c, n_facets=8)
    rc = 0.02 / c
    fronts = [x for x in f if x["name"].startswith("front")]
    assert len(fronts) == 8
    pts = np.concatenate([x["triangles"] for x in fronts]).reshape(-1, 3)
    d = np.hypot(pts[:, 0] - (1.0 + rc), pts[:, 2] - 0.1)
    assert np.allclose(d, rc)
    assert meshes.arc_sagitta(0.04, c) == pytest.approx(rc - math.sqrt(rc ** 2 - 0.02 ** 2))
    assert meshes.arc_sagitta(0.04, 0.0) == 0.0


def test_volume_of_block_and_wedge():
    f = meshes.obstacle_faces("flat", 0.04, 0.03, 0.0, 0.1, depth=0.01)
    assert _volume(f) == pytest.approx(0.04 * 0.03 * 0.01)
    f = meshes.obstacle_faces("wedge", 0.04, 0.03, 0.0, 0.1, depth=0.01, apex_deg=90)
    assert _volume(f) == pytest.approx(0.03 * (0.04 * 0.01 + 0.5 * 0.04 * 0.02))


def test_screens_table():
    assert meshes.SCREENS["r44"] == ("flat", 0.04, 0.04)
    assert meshes.SCREENS["r38"] == ("flat", 0.08, 0.03)   # 3 high x 8 wide
    assert meshes.SCREENS["tall"] == ("flat", 0.04, 0.12)
    assert meshes.SCREENS["wide"] == ("flat", 0.10, 0.04)
    assert meshes.SCREENS["c4"][0] == "disc"


def test_written_stl_is_ascii_and_reads_back(tmp_path):
    f = meshes.obstacle_faces("wedge", 0.04, 0.04, 1.0, 0.1, apex_deg=90)
    out = meshes.write_faces(tmp_path, f)
    assert len(out) == len(f)
    for w, face in zip(out, f):
        assert w["file"].read_text().startswith("solid")
        assert np.allclose(meshes.read_stl_triangles(w["file"]), face["triangles"], atol=1e-6)
    g = meshes.gate(1.0, 0.2, 0.15)
    assert np.allclose(g[:, :, 0], 1.0) and g[:, :, 1].max() == 0.15 and g[:, :, 2].max() == 0.2
