"""An obstacle runs as the user wrote it: shape and sizes through the sweep into
the deck's meshes, a screen as a shorthand, and the reference area of each shape."""
import math

import numpy as np
import pytest
import yaml

import meshes
from decks import scenes
from pipeline import sweep
from decks.obstacles import resolve_obstacle
from decks.params import ParameterError
from meshes import read_stl_triangles
from conftest import write_bcc_sample
from postproc.dimensionless import disc_area_below_m2, reference_area

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REF = ROOT.parent / "shared" / "reference"


def _lattice_sample(path, L=0.30, W=0.20, H=0.045, r=2.466e-3):
    """A deposit-like sample file: a body-centred cubic lattice of grains (solid
    fraction about 0.64, as a deposit; no LIGGGHTS)."""
    return write_bcc_sample(path, L, W, H, r, 2500.0, "test lattice")


OBSTACLES = [
    {"name": "wedge90", "screen": None, "shape": "wedge", "width": 0.06, "height": 0.04, "apex_deg": 90},
    {"name": "arc05", "shape": "arc", "width": 0.05, "height": 0.03, "curvature": 0.5},
    {"name": "disc", "screen": "c4"},
    {"name": "wide", "width": 0.10, "height": 0.04},
]


@pytest.mark.parametrize("obstacle", OBSTACLES, ids=[o["name"] for o in OBSTACLES])
def test_the_obstacle_written_in_the_sweep_is_the_one_in_the_deck(tmp_path, obstacle):
    cfg = {"sweep": {"Fr": [4.8], "alpha_c": [0.0], "obstacles": [obstacle], "seeds": [1]}}
    _, runs = sweep.expand(cfg)
    (rid, run), = runs.items()
    assert rid == f"cannon_{obstacle['name']}_a0_Fr4p8_s1"
    params = sweep.deep_merge(scenes.default_params("cannon"), run["overrides"])
    params["sample"] = str(_lattice_sample(tmp_path / "sample.data"))
    deck = scenes.render_scene("cannon", params, tmp_path / "run")
    got = yaml.safe_load((tmp_path / "run" / "params.yaml").read_text())["obstacle"]
    want = dict(zip(("shape", "width", "height"), meshes.SCREENS[obstacle["screen"]])) \
        if obstacle.get("screen") else {"shape": obstacle.get("shape", "flat"), "width": obstacle["width"],
                                        "height": obstacle["height"]}
    for k, v in want.items():
        assert got[k] == pytest.approx(v) if not isinstance(v, str) else got[k] == v, k
    for k in ("apex_deg", "curvature"):
        if k in obstacle:
            assert got[k] == pytest.approx(obstacle[k])
    # the meshes the deck loads: their extents are the obstacle's
    files = sorted((tmp_path / "run" / "meshes").glob("obst*.stl"))
    assert files and all(f.name in deck.read_text() for f in files)
    tri = np.concatenate([read_stl_triangles(f) for f in files]).reshape(-1, 3)
    z_span = tri[:, 2].max() - tri[:, 2].min()
    y_span = tri[:, 1].max() - tri[:, 1].min()
    # a disc is a 32-gon of the disc's area (its vertices 0.3 % outside the circle)
    rel = 4e-3 if want["shape"] == "disc" else 1e-6
    assert z_span == pytest.approx(want["width"], rel=rel)
    assert y_span == pytest.approx(want["height"], rel=rel)
    assert tri[:, 1].min() == pytest.approx(0.0, abs=1e-12)         # on the base
    assert (tri[:, 2].max() + tri[:, 2].min()) / 2 == pytest.approx(0.10)   # at mid-width


def test_a_screen_fills_in_what_is_not_given_and_refuses_a_conflict():
    p = scenes.default_params("cannon")
    o = resolve_obstacle(scenes.merge(p, {"obstacle": {"screen": "r48", "height": 0.04}}))
    assert (o["shape"], o["width"], o["height"]) == ("flat", 0.08, 0.04)
    with pytest.raises(ParameterError, match=r"obstacle.width = 0.06 conflicts with obstacle.screen = 'r44' "
                                             r"\(which sets width = 0.04\)"):
        resolve_obstacle(scenes.merge(p, {"obstacle": {"screen": "r44", "width": 0.06}}))
    with pytest.raises(ParameterError, match="obstacle.shape = 'wedge' conflicts with obstacle.screen = 'c4'"):
        resolve_obstacle(scenes.merge(p, {"obstacle": {"screen": "c4", "shape": "wedge"}}))
    # neither a screen nor a shape or size: the study's r44
    o = resolve_obstacle(p)
    assert (o["screen"], o["shape"], o["width"], o["height"]) == ("r44", "flat", 0.04, 0.04)
    # sizes without a screen: a flat plate of those sizes; what is not given is
    # the reference obstacle's (4 x 4 cm)
    o = resolve_obstacle(scenes.merge(p, {"obstacle": {"width": 0.1, "height": 0.03}}))
    assert (o["shape"], o["width"], o["height"]) == ("flat", 0.1, 0.03)
    o = resolve_obstacle(scenes.merge(p, {"obstacle": {"shape": "wedge", "width": 0.06}}))
    assert (o["shape"], o["width"], o["height"], o.get("screen")) == ("wedge", 0.06, 0.04, None)


def test_disc_reference_area_is_the_disc_under_the_flow_as_in_the_experiments():
    """experiments_force.csv: r44's S_o 12.08 cm2 = 4 cm x h_e gives h_e = 3.02 cm;
    the c4 disc's S_o under the same flow is 10.179 cm2."""
    import csv
    rows = {r["screen"]: r for r in csv.DictReader(open(REF / "experiments_force.csv"))
            if r["bead_type"] == "B"}
    h_e = float(rows["r44"]["S_o_m2"]) / 0.04
    a = reference_area(0.04, 0.04, h_e, "min", shape="disc")
    assert a["S_o_m2"] == pytest.approx(float(rows["c4"]["S_o_m2"]), rel=2e-3)
    assert a["formula"] == "S_o = disc area under min(h_o, h_e)"
    # a flow over the disc: the whole disc; a wedge and an arc: the projected face
    assert reference_area(0.04, 0.04, 0.06, shape="disc")["S_o_m2"] == pytest.approx(math.pi * 0.02 ** 2)
    assert disc_area_below_m2(0.04, 0.02) == pytest.approx(0.5 * math.pi * 0.02 ** 2)
    for shape in ("wedge", "arc", "flat"):
        assert reference_area(0.06, 0.04, 0.03, shape=shape)["S_o_m2"] == pytest.approx(0.06 * 0.03)
    with pytest.raises(ValueError, match="shape must be"):
        reference_area(0.04, 0.04, 0.03, shape="cone")


@pytest.mark.parametrize("obstacle", OBSTACLES, ids=[o["name"] for o in OBSTACLES])
def test_the_summary_records_the_obstacle_as_meshed(tmp_path, obstacle):
    """summarize_run's mesh extents (what the cd_table's obstacle_mesh_* columns
    carry) are the spans of the STL files the deck loads: the label's width
    and height, the extent along the flow its depth (plus a wedge's or an
    arc's length)."""
    from conftest import load_script
    cfg = {"sweep": {"Fr": [4.8], "alpha_c": [0.0], "obstacles": [obstacle], "seeds": [1]}}
    _, runs = sweep.expand(cfg)
    (run,) = runs.values()
    params = sweep.deep_merge(scenes.default_params("cannon"), run["overrides"])
    params["sample"] = str(_lattice_sample(tmp_path / "sample.data"))
    scenes.render_scene("cannon", params, tmp_path / "run")
    ext = load_script("summarize_run").mesh_extent(tmp_path / "run")
    o = yaml.safe_load((tmp_path / "run" / "params.yaml").read_text())["obstacle"]
    # STL stores float32: about 0.1 um at the obstacle's x of 0.6 m
    rel, tol = (4e-3, 1e-6) if o["shape"] == "disc" else (1e-9, 1e-6)
    assert ext["z"] == pytest.approx(o["width"], rel=rel, abs=tol)
    assert ext["y"] == pytest.approx(o["height"], rel=rel, abs=tol)
    assert ext["x"] == pytest.approx(meshes.obstacle_extent(o["shape"], o["width"], o["depth"],
                                                            o.get("apex_deg") or 90.0, o.get("curvature") or 0.0),
                                     abs=1e-6)
    assert load_script("summarize_run").mesh_extent(tmp_path) is None      # no meshes: none
