"""The slow drag's bed as the reference defines it (issue 30): the deposit's
grain count, h_e and Phi measured on the obstacle's path before it arrives,
the drag speed from the labelled Fr and that bed, Cd under both S_o
conventions, and no measured-flow numbers for a scene without an upstream flow.
No LIGGGHTS run: stand-in beds (body-centred cubic lattices)."""
import math

import numpy as np
import pytest
import yaml

from conftest import ROOT, write_bcc_sample
from decks import scenes
from pipeline import sweep
from decks.run_size import run_size
from decks.params import ParameterError
from decks.samples import bcc_lattice, bed_in_box, mean_grain_volume_m3
from decks.scenes.deposit import check_deposit
from postproc.imposed_flow import imposed_flow, imposed_values

R = 2.4e-3          # the stand-in grains' radius (m)
G = 9.81


def _reference():
    return yaml.safe_load((ROOT.parent / "shared" / "reference" / "parameters.yaml").read_text())


def test_deposit_takes_a_grain_count_and_refuses_two_sizes():
    p = check_deposit({"sample": {"length": 0.45, "width": 0.20, "thickness": None, "n_grains": 25000},
                       "trim_walls": []})
    assert p["fill"]["n_grains"] == 25000
    # the thickness that count makes at the expected solid fraction (what the lattice is sized for)
    with pytest.raises(ParameterError, match=r"sample\.n_grains and sample\.thickness: give one"):
        check_deposit({"sample": {"n_grains": 25000, "thickness": 0.03}, "trim_walls": []})
    for bad in (0, -5, 2.5, True, "many"):
        with pytest.raises(ParameterError, match=r"sample\.n_grains = .*: must be an integer >= 1"):
            check_deposit({"sample": {"n_grains": bad, "thickness": None}, "trim_walls": []})
    with pytest.raises(ParameterError, match=r"sample\.n_grains \(its thickness\) = .* smaller than two grain"):
        check_deposit({"sample": {"n_grains": 10, "thickness": None}, "trim_walls": []})


def test_atlas_bed_is_the_references():
    """config/atlas.yaml's slow-drag bed: the reference's mould (45 x 20 cm) and
    grain count (about 25 000), so a bed about 3.1 cm deep at Phi 0.565, out
    of which the 4 cm obstacle stands (checked here on the numbers; the
    committed records carry the bed as the deposit made it)."""
    ref = _reference()["slow_drag"]
    cfg = yaml.safe_load((ROOT / "config" / "atlas.yaml").read_text())
    s = cfg["samples"]["slow_drag"]["sample"]
    mould = cfg["scene_defaults"]["slow_drag"]["mould"]
    assert (s["length"], s["width"]) == (ref["mould"]["length"], ref["mould"]["width"])
    assert (mould["length"], mould["width"]) == (ref["mould"]["length"], ref["mould"]["width"])
    assert s["thickness"] is None and s["n_grains"] == pytest.approx(ref["grains"], rel=0.05)
    assert cfg["samples"]["slow_drag"]["trim_walls"] == []          # "mould walls kept"
    h = s["n_grains"] * mean_grain_volume_m3(2.466e-3, 0.02) / (0.565 * s["length"] * s["width"])
    assert h == pytest.approx(0.031, abs=0.001) and h < 0.04
    # one window rule for every alpha_c: no per-alpha_c slow-drag settings
    assert not [e for e in cfg["sweep"].get("by_alpha_c") or [] if e.get("method") == "slow_drag"]


def test_bed_in_box_measures_the_lattice():
    H = 0.03
    pos = bcc_lattice(0.30, H, 0.20, R)
    r = np.full(len(pos), R)
    b = bed_in_box(pos, r, (0.05, 0.25), (0.08, 0.12))
    top = float((pos[:, 1] + R).max())
    # every column's highest grain is in the top layer or the one half a cell below
    a = 1.01 * 4 * R / math.sqrt(3)
    assert top - a / 2 - 1e-9 <= b["h_e_m"] <= top + 1e-9
    vol = 4 / 3 * math.pi * R ** 3
    inside = ((pos[:, 0] >= 0.05) & (pos[:, 0] < 0.25) & (pos[:, 2] >= 0.08) & (pos[:, 2] < 0.12)).sum()
    assert b["n_grains"] == inside
    assert b["Phi"] == pytest.approx(inside * vol / (0.20 * 0.04 * b["h_e_m"]), rel=1e-12)
    assert 0.55 < b["Phi"] < 0.72
    with pytest.raises(ValueError, match="no grain"):
        bed_in_box(pos, r, (0.5, 0.6), (0.08, 0.12))
    with pytest.raises(ValueError, match="smaller than one column"):
        bed_in_box(pos, r, (0.05, 0.051), (0.08, 0.12))


@pytest.fixture
def bed(tmp_path):
    (tmp_path / "bed").mkdir()
    return write_bcc_sample(tmp_path / "bed" / "sample.data", 0.30, 0.20, 0.03, R, 2500.0, "stand-in bed")


def _render(bed, tmp_path, drag, name="run"):
    scenes.render_scene("slow_drag", {"sample": str(bed), "mould": {"length": 0.30, "width": 0.20},
                                      "drag": drag}, tmp_path / name)
    return yaml.safe_load((tmp_path / name / "params.yaml").read_text())


@pytest.mark.parametrize("fr", [0.32, 1.0, 1.6, 2.4])
def test_speed_from_the_labelled_fr_and_the_bed_on_the_path(bed, tmp_path, fr):
    p = _render(bed, tmp_path, {"Fr": fr, "speed": None})
    b, d = p["bed"], p["drag"]
    assert d["speed"] / math.sqrt(G * b["h_e_m"]) == pytest.approx(fr, rel=1e-12)
    assert d["duration"] == pytest.approx(d["travel"] / d["speed"], rel=1e-12)
    # the path: the face's travel, the obstacle's width at mid-channel
    o = p["obstacle"]
    assert b["x_range_m"] == pytest.approx([o["x_face_end"], o["x_face"]])
    assert b["z_range_m"] == pytest.approx([0.08, 0.12])
    assert p["derived"]["bed_on_path"] == b and p["derived"]["drag_speed_from"].startswith("drag.Fr")
    # the deck runs at that speed
    deck = (tmp_path / "run" / "in.deck").read_text()
    assert f"linear {-d['speed']:.10g} 0.0 0.0" in deck


def test_speed_or_fr_exactly_one(bed, tmp_path):
    for drag in ({"Fr": 0.6, "speed": 0.3}, {"Fr": None, "speed": None}):
        with pytest.raises(ParameterError, match=r"drag\.speed and drag\.Fr: give one of them"):
            _render(bed, tmp_path, drag)
    with pytest.raises(ParameterError, match=r"drag\.Fr = -1.*allowed > 0"):
        _render(bed, tmp_path, {"Fr": -1.0, "speed": None})
    p = _render(bed, tmp_path, {"speed": 0.5}, name="by_speed")          # the default: a speed
    assert p["drag"]["speed"] == 0.5 and p["drag"]["Fr"] is None and "bed" in p


def test_sweep_gives_the_slow_drag_its_fr_not_a_speed():
    cfg = yaml.safe_load((ROOT / "config" / "atlas.yaml").read_text())
    _, runs = sweep.expand(cfg)
    sd = [r for r in runs.values() if r["scene"] == "slow_drag"]
    assert len(sd) == 4 * 4 * 3
    for r in sd:
        assert r["overrides"]["drag"]["Fr"] == r["Fr"] and r["overrides"]["drag"]["speed"] is None
        assert r["speed_m_s"] is None and r["thickness_m"] is None
    cannon = next(r for r in runs.values() if r["scene"] == "cannon")
    assert cannon["speed_m_s"] == pytest.approx(cannon["Fr"] * math.sqrt(G * 0.04))


def test_cluster_size_of_a_slow_drag_by_fr():
    dep = {"sample": {"length": 0.45, "width": 0.20, "thickness": None, "n_grains": 25000}, "trim_walls": []}
    a = run_size("slow_drag", {"drag": {"Fr": 0.32, "speed": None}}, dep)
    b = run_size("slow_drag", {"drag": {"Fr": 1.6, "speed": None}}, dep)
    assert a["grains"] == 25000
    assert a["steps"] / b["steps"] == pytest.approx(5.0, rel=0.01)     # time ~ travel / (Fr sqrt(g h))


def test_cd_under_both_area_conventions_and_no_measured_flow(bed, tmp_path):
    p = _render(bed, tmp_path, {"Fr": 0.6, "speed": None})
    p["postproc"] = {"reference_area": "min"}
    flow = imposed_flow(p, tmp_path / "run")
    h_e = p["bed"]["h_e_m"]
    assert flow["h_m"] == h_e and flow["Phi"] == p["bed"]["Phi"] and h_e < 0.04
    v = imposed_values({"F_palier_N": 3.0}, p, flow)
    assert v["Fr"] == pytest.approx(0.6, rel=1e-12)
    assert v["Cd"] == v["Cd_S_min"]
    # the obstacle (4 cm) stands out of the bed: the two conventions differ by h_o / h_e
    assert v["Cd_S_min"] / v["Cd_S_max"] == pytest.approx(0.04 / h_e, rel=1e-12)
    assert v["Cd_S_min"] == pytest.approx(3.0 / (0.5 * 2500 * flow["Phi"] * flow["U_m_s"] ** 2 * 0.04 * h_e))


def _fits_with_beds(tmp_path):
    """An atlas fits table from made-up runs: slow drag on a 3 cm bed (0.32-1.6), the
    cannon's 4 cm flow (1.6-4.4), Cd = a Fr^-b exactly, obstacle 4 x 4 cm."""
    from postproc.atlas import fit_atlas, runs_frame
    recs = []
    for method, frs, a, b, h in (("slow_drag", [0.32, 0.6, 1.0, 1.6], 10.0, 1.5, 0.03),
                                 ("cannon", [1.6, 2.5, 3.4, 4.4], 4.0, 0.6, 0.04)):
        for fr in frs:
            for seed in (1, 2, 3):
                recs.append({"run": f"{method}-{fr:g}-{seed}", "method": method, "obstacle": "r44",
                             "alpha_c": 0.0, "seed": seed, "Fr": fr, "Cd": a * fr ** -b * (1 + 0.01 * (seed - 2)),
                             "h_m": h, "obstacle_width_m": 0.04, "obstacle_height_m": 0.04,
                             "area_rule": "S_o = l_o * min(h_o, h_e)"})
    ranges = [{"name": "slow_drag", "method": "slow_drag", "Fr_lo": 0.32, "Fr_hi": 1.6},
              {"name": "cannon_1", "method": "cannon", "Fr_lo": 1.6, "Fr_hi": 4.4}]
    fits = fit_atlas(runs_frame(recs), ranges)
    path = tmp_path / "fits.csv"
    fits.to_csv(path, index=False)
    return fits, path


def test_cd_answers_by_method_and_area_convention(tmp_path, capsys):
    import json as _json
    from postproc.cli import main
    fits, path = _fits_with_beds(tmp_path)
    assert fits.set_index("range")["h_e_m"].to_dict() == pytest.approx({"slow_drag": 0.03, "cannon_1": 0.04})

    def ask(*args):
        rc = main(["cd", "--atlas", str(path), "--alpha-c", "0", "--json", *map(str, args)])
        return rc, capsys.readouterr()
    # at Fr 1.6 both methods were computed: the default is the cannon, --method picks
    rc, out = ask("--Fr", 1.6)
    default = _json.loads(out.out)
    assert rc == 0 and default["method"] == "cannon"
    rc, out = ask("--Fr", 1.6, "--method", "slow_drag")
    sd = _json.loads(out.out)
    assert rc == 0 and sd["method"] == "slow_drag" and sd["Cd"] == pytest.approx(10 * 1.6 ** -1.5, rel=0.01)
    rc, out = ask("--Fr", 0.6, "--method", "cannon")
    assert rc == 2 and "Fr = 0.6 is outside" in out.err
    # the other S_o convention: by h_o / h_e on the 3 cm bed, unchanged for the 4 cm flow
    rc, out = ask("--Fr", 1.0, "--area", "max")
    mx = _json.loads(out.out)
    rc0, out0 = ask("--Fr", 1.0)
    mn = _json.loads(out0.out)
    assert rc == rc0 == 0 and mx["Cd"] / mn["Cd"] == pytest.approx(0.03 / 0.04, rel=1e-12)
    assert mx["lo"] / mn["lo"] == pytest.approx(0.75, rel=1e-12) and mx["area"] == "max"
    rc, out = ask("--Fr", 3.0, "--area", "max")
    rc0, out0 = ask("--Fr", 3.0)
    assert _json.loads(out.out)["Cd"] == pytest.approx(_json.loads(out0.out)["Cd"], rel=1e-12)
    # the force is the same under either convention (on the atlas' own bed)
    flow = ("--h", 0.03, "--U", 1.0 * math.sqrt(G * 0.03), "--phi", 0.56)
    rc, out = ask(*flow, "--area", "max")
    rc0, out0 = ask(*flow)
    assert _json.loads(out.out)["F_N"] == pytest.approx(_json.loads(out0.out)["F_N"], rel=1e-9)


def test_a_slow_drag_record_has_no_numbers_that_do_not_apply():
    from pipeline.atlas_runs import run_record
    summary = {"Cd": 12.0, "Cd_rel_sem": 0.01, "F_palier_N": 9.0, "h_m": 0.03, "U_m_s": 0.87, "Phi": 0.57,
               "measured": {"Fr": None, "Cd": None}, "imposed": {"Cd_S_min": 12.0, "Cd_S_max": 9.0},
               "bed": {"h_e_m": 0.03, "Phi": 0.57, "n_grains_bed": 25000},
               "dead_zone": {"V_zm_m3": 1e-5, "l_zm_m": 0.08}, "influence": {"D_c_m": 0.12}, "Z": 4.0}
    from pipeline.record_keys import code_fingerprint
    spec = {"scene": "slow_drag", "obstacle": "r44", "alpha_c": 1.0, "seed": 1, "Fr": 1.6, "sample": "s",
            "overrides": {}}
    rec = run_record(dict(summary, provenance={"code_fingerprint": code_fingerprint("slow_drag")}),
                     "atlas_slow_drag_x", spec, "k", {}, "abc")
    assert rec["Fr_measured"] is None and rec["Cd_measured"] is None
    assert all(v is None for v in rec["domain"].values())
    assert (rec["Cd_S_min"], rec["Cd_S_max"], rec["n_grains_bed"]) == (12.0, 9.0, 25000)
    cannon = run_record(dict(summary, provenance={"code_fingerprint": code_fingerprint("cannon")}),
                        "atlas_cannon_x", dict(spec, scene="cannon"), "k", {}, "abc")
    assert cannon["domain"]["V_zm_m3"] == 1e-5 and cannon["domain"]["Z"] == 4.0


def test_ahead_of_face_sees_the_heap_and_the_grains_that_move_with_the_obstacle():
    """A bed at rest (bcc, 3 cm) and, within 4 cm ahead of the face in its band, a pile
    1.5 cm higher moving with the obstacle: the heap, co-moving length and disturbed
    length are those of the pile."""
    from postproc.slow_drag_frame import FaceGeometry, ahead_of_face
    pos = bcc_lattice(0.30, 0.03, 0.20, R)
    geo = FaceGeometry(x_face0_m=0.25, speed_m_s=0.5, z_centre_m=0.10, width_m=0.04, height_m=0.04,
                       h_e_m=float(bed_in_box(pos, np.full(len(pos), R), (0.0, 0.25), (0.08, 0.12))["h_e_m"]))
    t = 0.1                                   # the face at x = 0.20
    keep = ~((pos[:, 0] > 0.20) & (np.abs(pos[:, 2] - 0.10) <= 0.03))   # the obstacle's wake is empty
    pos = pos[keep]
    pile = bcc_lattice(0.04, 0.015, 0.04, R) + [0.16, 0.03, 0.08]
    allpos = np.vstack([pos, pile])
    vel = np.zeros_like(allpos)
    vel[len(pos):, 0] = -0.5                   # moving with the obstacle
    r = np.full(len(allpos), R)
    out = ahead_of_face(t, allpos, vel, r, geo)
    assert out["travel_m"] == pytest.approx(0.05)
    assert out["heap_m"] == pytest.approx(0.015, abs=0.004)
    assert 0.03 < out["comoving_length_m"] <= 0.04 + 1e-9
    assert out["comoving_length_m"] == pytest.approx(out["disturbed_length_m"])
    assert out["comoving_volume_m3"] == pytest.approx(len(pile) * 4 / 3 * math.pi * R ** 3)
    # beyond the pile the surface is the bed's
    assert np.nanmean(out["surface_h_m"][6:]) == pytest.approx(geo.h_e_m, abs=0.002)


def test_committed_slow_drag_records_are_of_the_references_bed():
    """Every committed slow-drag record of the atlas (and its reference size): the
    reference's bed (about 25 000 grains, none lost), the obstacle standing out of
    it, its labelled Fr the bed's within 1 %, Cd under both conventions, and no
    measured-flow numbers."""
    import json as _json
    ref = _reference()["slow_drag"]
    files = sorted((ROOT / "data" / "atlas" / "runs").glob("atlas*_slow_drag_*.json"))
    assert len(files) == 48 + 12
    for f in files:
        r = _json.loads(f.read_text())
        assert r["n_grains_bed"] == pytest.approx(ref["grains"], rel=0.05), f.name
        assert r["bed"]["n_grains_lost"] == 0, f.name
        assert 0.025 < r["h_m"] == r["bed"]["h_e_m"] < r["obstacle_height_m"], f.name
        assert r["U_m_s"] / math.sqrt(G * r["h_m"]) == pytest.approx(r["Fr"], rel=0.01), f.name
        assert r["Cd"] == pytest.approx(r["Cd_S_min"], rel=1e-12)
        assert r["Cd_S_max"] / r["Cd_S_min"] == pytest.approx(r["h_m"] / r["obstacle_height_m"], rel=1e-9)
        assert r["Fr_measured"] is None and r["Cd_measured"] is None, f.name
        assert all(v is None for v in r["domain"].values()), f.name
        assert "+dirty" not in r["commit"], f.name
        assert r["plateau"]["criterion"].startswith("slow drag by travel: from 0.2 m of travel until the face is 0.12 m")


def test_inside_the_overlap_cd_gives_both_methods_and_keeps_the_studys_split(tmp_path, capsys):
    """The default method is the study's split (cannon from Fr 1.6, slow drag below),
    pinned here; with an overlap table the answer also gives the other method's Cd,
    ln Cd linear in ln Fr between its measured Fr, and what each stands for."""
    import json as _json
    from postproc.atlas.overlap import default_method, overlap_value
    from postproc.cli import main
    assert default_method(1.6) == "cannon" and default_method(1.59) == "slow_drag"
    fits, path = _fits_with_beds(tmp_path)
    ov = tmp_path / "overlap.csv"
    import pandas as pd
    pd.DataFrame([{"method": m, "Fr": fr, "alpha_c": 0.0, "Cd": cd, "Cd_sem": 0.02 * cd}
                  for m, pts in (("slow_drag", ((1.2, 8.0), (1.6, 6.0), (2.4, 4.0))),
                                 ("cannon", ((1.2, 4.0), (1.6, 3.4), (2.4, 2.5))))
                  for fr, cd in pts]).to_csv(ov, index=False)
    v = overlap_value(pd.read_csv(ov), "slow_drag", 2.0, 0.0)
    w = (math.log(2.0) - math.log(1.6)) / (math.log(2.4) - math.log(1.6))
    assert v["Cd"] == pytest.approx(math.exp((1 - w) * math.log(6.0) + w * math.log(4.0)), rel=1e-12)
    assert overlap_value(pd.read_csv(ov), "slow_drag", 1.6, 0.0)["Cd"] == 6.0
    assert overlap_value(pd.read_csv(ov), "slow_drag", 2.5, 0.0) is None      # outside its Fr
    assert overlap_value(pd.read_csv(ov), "slow_drag", 2.0, 0.5) is None      # an alpha_c not measured
    rc = main(["cd", "--atlas", str(path), "--overlap", str(ov), "--alpha-c", "0", "--Fr", "2.0"])
    out = capsys.readouterr().out
    assert rc == 0 and "computed by both methods: the answer is the cannon's" in out
    assert "slow_drag: Cd = " in out and "bed at rest" in out
    assert "the atlas' slow_drag does not reach Fr 2: the overlap study's value only" in out
    rc = main(["cd", "--atlas", str(path), "--overlap", str(ov), "--alpha-c", "0", "--Fr", "1.6"])
    assert rc == 0 and "ask it with --method slow_drag" in capsys.readouterr().out
    rc = main(["cd", "--atlas", str(path), "--overlap", str(ov), "--alpha-c", "0", "--Fr", "1.4", "--json"])
    d = _json.loads(capsys.readouterr().out)
    assert rc == 0 and d["method"] == "slow_drag" and d["other_method"]["method"] == "cannon"
    w = math.log(1.4 / 1.2) / math.log(1.6 / 1.2)
    assert d["other_method"]["Cd"] == pytest.approx(math.exp((1 - w) * math.log(4.0) + w * math.log(3.4)), rel=1e-12)
    # asked for one method: that one only
    rc = main(["cd", "--atlas", str(path), "--overlap", str(ov), "--alpha-c", "0", "--Fr", "1.6",
               "--method", "slow_drag", "--json"])
    d = _json.loads(capsys.readouterr().out)
    assert rc == 0 and "other_method" not in d


def test_bed_study_config_spans_the_asked_depths_and_its_table():
    """config/slow_drag_bed.yaml: beds from h_o / h_e about 2 to 0.75 (h_e in proportion
    to the grains, 3.0 cm for the reference's 25 000), the reference bed the atlas';
    the table's rows from made-up records."""
    from conftest import load_script
    cfg = yaml.safe_load((ROOT / "config" / "slow_drag_bed.yaml").read_text())
    beds = {b["name"]: b["n_grains"] for b in cfg["slow_drag_bed"]["beds"]}
    assert beds[cfg["slow_drag_bed"]["reference_bed"]] == _reference()["slow_drag"]["grains"]
    ratios = sorted(0.04 / (0.030 * n / 25000) for n in beds.values())
    assert ratios[0] == pytest.approx(0.75, abs=0.02) and ratios[-1] == pytest.approx(2.0, abs=0.05)
    atlas = yaml.safe_load((ROOT / "config" / "atlas.yaml").read_text())
    for key in ("scene_defaults", "reduction"):
        assert cfg[key]["slow_drag" if key == "scene_defaults" else "postproc"] == \
            atlas[key]["slow_drag" if key == "scene_defaults" else "postproc"]
    m = load_script("slow_drag_bed")
    recs = [{"run": f"r{n}_{fr}_{a}_{s}", "method": "slow_drag", "n_grains_bed": n, "h_m": 0.03 * n / 25000,
             "obstacle_height_m": 0.04, "Fr": fr, "alpha_c": a, "seed": s, "Cd": 10.0 * (1 + 0.01 * s),
             "Cd_S_max": 10.0 * (1 + 0.01 * s) * min(1.0, 0.03 * n / 25000 / 0.04), "F_palier_N": 3.0,
             "U_m_s": 0.5, "Phi": 0.58, "commit": "abc"}
            for n in (16700, 25000) for fr in (0.6, 1.6) for a in (0.0, 1.0) for s in (1, 2, 3)]
    t = m.bed_table(recs)
    assert len(t) == 8 and (t["n_seeds"] == 3).all()
    assert t["Cd"].to_numpy() == pytest.approx(10.2)
    assert sorted(set(t["h_o_over_h_e"].round(3))) == pytest.approx([1.333, 1.996], abs=1e-3)
    with pytest.raises(ValueError, match="a seed appears twice"):
        m.bed_table(recs + [dict(recs[0], run="dup")])


def test_power_law_text_keeps_b_sign():
    from postproc.cli import power_law_text
    assert power_law_text(0.64) == "Fr^-0.64"
    assert power_law_text(-0.05258) == "Fr^+0.05258"
    assert "--" not in power_law_text(-1e-3)


def test_travel_factor_of_the_committed_plateau_study():
    """The look-up's note on a slow-drag answer: the committed plateau study's
    45-70 cm plateau over the published 20-27 cm window, at the measured alpha_c
    at or above the asked one."""
    import pandas as pd
    from postproc.atlas.travel import travel_factor
    w = pd.read_csv(ROOT / "data" / "slow_drag" / "plateau_windows.csv")
    assert {"0.2-0.27", "0.45-0.7"} <= set(w["window_m"])
    for alpha, measured in ((0.0, 0.0), (0.3, 0.5), (0.5, 0.5), (0.8, 1.0), (1.0, 1.0)):
        t = travel_factor(w, alpha)
        assert t["alpha_c_measured"] == measured and set(t["by_Fr"]) == {0.32, 1.6}
        pub = w[(w["window_m"] == "0.2-0.27") & (w["alpha_c"] == measured)].set_index("Fr")["F_N"]
        lng = w[(w["window_m"] == "0.45-0.7") & (w["alpha_c"] == measured)].set_index("Fr")["F_N"]
        assert t["factor_max"] == pytest.approx(float((lng / pub).max()))
        assert 0.9 < t["factor_min"] <= t["factor_max"] < 1.3
    assert travel_factor(w[w["window_m"] != "0.45-0.7"], 0.5) is None
