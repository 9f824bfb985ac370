"""Parameter validation and rendering of the scene decks (no LIGGGHTS run)."""
import math

import numpy as np
import pytest
import yaml

from decks import scenes
import meshes
from decks.materials import ParameterError


def _lattice_sample(path, L=0.12, W=0.10, h=0.045, r=2.466e-3):
    a = 2.0 * r          # simple cubic, touching: Phi = pi/6
    xs = np.arange(r, L - r + 1e-9, a)
    ys = np.arange(r, h - r + 1e-9, a)
    zs = np.arange(r, W - r + 1e-9, a)
    X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
    pos = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    n = len(pos)
    scenes.write_atoms_data(path, np.full(n, r), 2500.0, pos, [[0, L], [0, h], [0, W]])
    return path


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return str(_lattice_sample(tmp_path_factory.mktemp("s") / "sample.data"))


def _cannon(sample, **over):
    p = {"sample": sample, "flume": {"width": 0.10}, "cannon": {"feed_length": 0.2, "h_i": 0.03}}
    return scenes.merge(p, over)


def test_defaults_are_the_study_values():
    p = scenes.default_params("cannon")
    assert p["grain"]["mean_radius"] == 2.466e-3 and p["grain"]["radius_spread"] == 0.02
    assert p["materials"]["pairs"]["grain-wall"]["friction_deg"] == 19
    assert p["materials"]["pairs"]["grain-obstacle"]["friction_deg"] == 18
    assert p["materials"]["wall"]["E_n"] == 3.5714e5
    c = p["cannon"]
    assert (c["V_i"], c["h_i"], c["Phi_i"], c["D_tir"]) == (3.0, 0.04, 0.5, 0.15)
    ts = scenes.scene_time_step(p)
    assert 0.8e-5 < ts["time_step"] < 1.2e-5          # about the study's 1e-5 s
    assert ts["time_step"] == pytest.approx(0.25 * ts["dt_crit"])


@pytest.mark.parametrize("over,name", [
    ({"cannon": {"V_i": 0.0}}, "cannon.V_i"),
    ({"cannon": {"V_i": -3.0}}, "cannon.V_i"),
    ({"cannon": {"h_i": None}}, "cannon.h_i"),
    ({"obstacle": {"screen": None, "width": -0.04}}, "obstacle.width"),
    ({"obstacle": {"screen": None, "width": 0.12}}, "obstacle.width"),
    ({"obstacle": {"screen": "r99"}}, "obstacle.screen"),
    ({"obstacle": {"screen": None, "shape": "wedge", "apex_deg": 190}}, "obstacle.apex_deg"),
    ({"obstacle": {"screen": None, "shape": "arc", "curvature": 1.5}}, "obstacle.curvature"),
    ({"grain": {"mean_radius": -1e-3}}, "grain.mean_radius"),
    ({"time_step": 3e-5}, "time_step"),
    ({"time_step_fraction": 0.6}, "time_step_fraction"),
    ({"cannon": {"h_i": 0.06}}, "cannon.h_i"),            # sample only 4.5 cm thick
    ({"cannon": {"Phi_i": 0.6}}, "cannon.Phi_i"),         # sample is at pi/6 = 0.52
    ({"flume": {"width": 0.05}, "obstacle": {"screen": "r38"}}, "obstacle.width"),
    ({"materials": {"pairs": {"grain-wall": {"alpha_c": 0.5}}}}, "grain-wall.alpha_c"),
    ({"materials": {"pairs": {"grain-grain": {"e_n": 1.5}}}}, "grain-grain.e_n"),
])
def test_cannon_errors_name_the_value(sample, tmp_path, over, name):
    with pytest.raises(ParameterError, match=name.replace(".", r"\.")):
        scenes.render_cannon(_cannon(sample, **over), tmp_path)
    assert not (tmp_path / "in.deck").exists()


def test_sample_wider_than_flume(sample, tmp_path):
    p = _cannon(sample, flume={"width": 0.08}, obstacle={"screen": "r33"})
    with pytest.raises(ParameterError, match="does not fit the flume width"):
        scenes.render_cannon(p, tmp_path)


def test_missing_sample(tmp_path):
    with pytest.raises(ParameterError, match="sample"):
        scenes.render_cannon({"flume": {"width": 0.1}}, tmp_path)
    with pytest.raises(ParameterError, match="no such file"):
        scenes.render_cannon({"sample": str(tmp_path / "nope.data")}, tmp_path)


def test_time_step_above_safe_step_is_refused_everywhere(tmp_path, sample):
    for scene, extra in (("deposit", {}), ("full_flume", {}),
                         ("slow_drag", {"sample": sample, "mould": {"length": 0.12, "width": 0.10}})):
        with pytest.raises(ParameterError, match="above the safe step"):
            scenes.render_scene(scene, scenes.merge(extra, {"time_step": 1e-4}), tmp_path / scene)


def test_slow_drag_sample_must_fit_mould(sample, tmp_path):
    with pytest.raises(ParameterError, match="does not fit the mould"):
        scenes.render_slow_drag({"sample": sample, "mould": {"length": 0.10, "width": 0.10},
                                 "drag": {"start_gap": 0.01, "end_gap": 0.01}}, tmp_path)
    with pytest.raises(ParameterError, match="no travel left"):
        scenes.render_slow_drag({"sample": sample, "mould": {"length": 0.12, "width": 0.10},
                                 "drag": {"start_gap": 0.06, "end_gap": 0.06}}, tmp_path)


def test_full_flume_and_deposit_ranges(tmp_path):
    with pytest.raises(ParameterError, match="reservoir.length"):
        scenes.check_full_flume({"reservoir": {"length": 1.5}})
    with pytest.raises(ParameterError, match="reservoir.height_upper"):
        scenes.check_full_flume({"reservoir": {"height_upper": 0.2}})
    with pytest.raises(ParameterError, match="sample.thickness"):
        scenes.check_deposit({"sample": {"thickness": -0.01}})
    with pytest.raises(ParameterError, match="trim"):
        scenes.check_deposit({"trim": 0.001})
    with pytest.raises(ParameterError, match="scene"):
        scenes.default_params("avalanche")


@pytest.mark.parametrize("shape,kw,split", [("flat", {"screen": "r44"}, False),
                                           ("disc", {"screen": "c4"}, False),
                                           ("wedge", {"screen": None, "shape": "wedge", "apex_deg": 60}, True),
                                           ("arc", {"screen": None, "shape": "arc", "curvature": 0.5}, True)])
def test_cannon_render_writes_deck_params_meshes(sample, tmp_path, shape, kw, split):
    deck = scenes.render_cannon(_cannon(sample, obstacle=kw), tmp_path)
    text = deck.read_text()
    p = yaml.safe_load((tmp_path / "params.yaml").read_text())
    # keys that postproc's reduce_run relies on
    for k in ("mean_radius", "density"):
        assert k in p["grain"]
    for k in ("width", "height", "x_face", "z_centre", "shape"):
        assert k in p["obstacle"]
    assert p["obstacle"]["shape"] == shape and p["obstacle"]["z_centre"] == pytest.approx(0.05)
    assert p["flume"]["inclination_deg"] == 43 and p["gravity"] == 9.81
    assert p["time_step"] == pytest.approx(scenes.scene_time_step(p)["time_step"])
    assert "processors      1 1 *" in text
    assert "pair_style      gran model walton tangential walton_coulomb" in text
    assert f"region feed block INF {p['derived']['x_feed']:.10g}" in text
    assert ("fn_N,ft_N" in text) == split
    stl = sorted((tmp_path / "meshes").glob("*.stl"))
    assert stl and all(s.read_text().startswith("solid") for s in stl)
    assert len(stl) > 1 if split else len(stl) == 1
    assert p["derived"]["obstacle_projected_area"] == pytest.approx(
        0.0016 if shape != "disc" else np.pi * 0.02 ** 2, rel=1e-9)
    # the placed sample: all in the feeding zone, at V_i, Phi_i over h_i, front at D_tir
    s = scenes.read_sample(tmp_path / "sample_placed.data")
    x = s["pos"][:, 0]
    assert (x + s["radius"]).max() <= p["derived"]["x_feed"] + 1e-12
    assert p["obstacle"]["x_face"] - p["derived"]["x_feed"] == pytest.approx(p["cannon"]["D_tir"])
    vol = (4 / 3 * np.pi * s["radius"] ** 3).sum()
    span = p["cannon"]["feed_length"]
    assert vol / (span * 0.10 * 0.03) == pytest.approx(0.5, rel=0.03)
    assert "Velocities" in (tmp_path / "sample_placed.data").read_text()
    from scipy.spatial import cKDTree
    pairs = cKDTree(s["pos"]).query_pairs(2.1 * s["radius"].max(), output_type="ndarray")
    gap = np.linalg.norm(s["pos"][pairs[:, 0]] - s["pos"][pairs[:, 1]], axis=1) - s["radius"][pairs].sum(axis=1)
    assert gap.min() >= 0                                  # no overlap read back without history
    assert (s["pos"][:, 2] - s["radius"]).min() >= 0 and (s["pos"][:, 2] + s["radius"]).max() <= 0.10


def test_cohesive_variant():
    p = scenes.cohesive_variant(scenes.default_params("cannon"), 0.5)
    m = scenes.scene_materials(p)
    assert m.per_type["grain"]["E_n"] == pytest.approx(1e6)
    assert m.pair("grain", "grain")["alpha_c"] == 0.5
    assert m.pair("grain", "wall").get("alpha_c", 0) == 0
    # softer contacts: a longer critical step
    assert scenes.scene_time_step(p)["dt_crit"] == pytest.approx(
        np.sqrt(10) * scenes.scene_time_step(scenes.default_params("cannon"))["dt_crit"])


def test_feed_exclusion_plan_keeps_every_reachable_grain_active():
    """Idle grains (upstream of x_active at a chunk's start) move at V_i: after
    the chunk's N steps they must still be 2 R_max + skin upstream of x_feed."""
    V, dt, r_max, skin = 3.2, 9.68e-6, 2.52e-3, 1e-3
    plan = scenes.feed_exclusion_plan(0.8, V, dt, 31000, r_max, skin, 0.005)
    n = plan["chunk_steps"]
    assert n == int(0.005 / (V * dt)) and plan["n_chunks"] * n >= 31000 > (plan["n_chunks"] - 1) * n
    assert plan["x_active"] + V * dt * n < 0.8 - 2 * r_max - skin
    assert plan["x_active"] > 0.8 - 0.02          # and the active margin stays small
    assert scenes.feed_exclusion_plan(0.8, 100.0, 1e-5, 10, r_max, skin, 1e-6)["chunk_steps"] == 1


@pytest.mark.parametrize("over,name", [
    ({"cannon": {"feed_exclusion": "yes"}}, "cannon.feed_exclusion"),
    ({"cannon": {"feed_exclusion_chunk": 0.0}}, "cannon.feed_exclusion_chunk"),
    ({"cannon": {"feed_exclusion_chunk": 0.2}}, "cannon.feed_exclusion_chunk"),
])
def test_feed_exclusion_errors_name_the_value(sample, tmp_path, over, name):
    with pytest.raises(scenes.ParameterError, match=name.replace(".", r"\.")):
        scenes.render_cannon(_cannon(sample, **over), tmp_path)


def test_feed_exclusion_off_renders_the_plain_deck(sample, tmp_path):
    on = scenes.render_cannon(_cannon(sample), tmp_path / "on").read_text()
    off = scenes.render_cannon(_cannon(sample, cannon={"feed_exclusion": False}), tmp_path / "off").read_text()
    assert "group active region active_zone" in on and "jump SELF feed_chunk" in on
    assert "first active" in on and "fix grav active gravity" in on and "vel yes group active" in on
    assert "active" not in off and "fix grav all gravity" in off
    assert len([l for l in off.splitlines() if l.startswith("run ")]) == 1



# The regex edits of a rendered cannon deck that the stability runs used before
# the scene took them as options (pipeline/validation/instrument.py until issue 21):
# the options must render exactly what they produced.
def _old_ledger_lines(params, every):
    a = math.radians(float(params["flume"]["inclination_deg"]))
    g = float(params["gravity"])
    V = float(params["cannon"]["V_i"])
    return "\n".join([
        "# --- validation ledger (workflow/scripts/validate_run.py) ---",
        "compute vl_erot all erotate/sphere",
        f"variable vl_pe equal -mass(all)*{g:.10g}*({math.sin(a):.12g}*xcm(all,x)-({math.cos(a):.12g})*xcm(all,y))",
        "variable vl_ke equal ke",
        "variable vl_er equal c_vl_erot",
        "variable vl_n equal atoms",
        f"variable vl_pc equal -{V:.10g}*f_feed[1]",
        "fix vl_wc all ave/time 1 1 1 v_vl_pc ave running",
        "variable vl_w equal f_vl_wc*step*dt",
        "compute vl_pgl all pair/gran/local id delta",
        "compute vl_dmax all reduce max c_vl_pgl[4]",
        "variable vl_d equal c_vl_dmax",
        f'fix vl_print all print {int(every)} "${{t}},${{vl_n}},${{vl_ke}},${{vl_er}},${{vl_pe}},${{vl_w}},${{vl_d}}" '
        'file ledger.csv screen no title "time_s,atoms,ke_J,erot_J,pe_J,w_feed_J,max_overlap_m"',
        "",
    ])


def _old_instrument(deck, params, every, factor):
    import re
    deck = re.sub(r"^fix grav active gravity", "fix grav all gravity", deck, flags=re.M)
    idx = [m.start() for m in re.finditer(r"^# flow run$", deck, re.M)]
    deck = deck[:idx[-1]] + _old_ledger_lines(params, every) + deck[idx[-1]:]
    if factor != 1.0:
        m = re.search(r"^timestep\s+(\S+)", deck, re.M)
        deck = deck[:m.start()] + f"timestep        {float(m.group(1)) * factor:.10g}" + deck[m.end():]
    return deck


@pytest.mark.parametrize("over,every,factor", [
    ({}, 50, 1.0),
    ({"cannon": {"feed_exclusion": False}}, 20, 1.0),
    ({"flume": {"inclination_deg": 30.0}, "cannon": {"V_i": 7.0}}, 50, 1.05),
    ({"time_step_fraction": 0.5, "cannon": {"feed_exclusion": False}, "gravity": 9.80665}, 7, 1.05),
    ({"materials": {"E_n_divided_by": 10.0, "pairs": {"grain-grain": {"alpha_c": 1.0}}}}, 50, 0.5),
])
def test_instrument_options_render_the_old_deck_edits(sample, tmp_path, over, every, factor):
    """The ``instrument`` options (energy ledger, gravity on all, the deck's
    step scaled) give byte for byte the deck the stability runs' regex edits
    made of the plain deck; the plain deck's record is unchanged but for them."""
    params = _cannon(sample, **over)
    plain = scenes.render_cannon(params, tmp_path / "plain").read_text()
    p = yaml.safe_load((tmp_path / "plain" / "params.yaml").read_text())
    opts = {"energy_ledger_every": every, "gravity_on_all": True, "timestep_factor": factor}
    deck = scenes.render_cannon(scenes.merge(params, {"instrument": opts}), tmp_path / "ins").read_text()
    assert deck == _old_instrument(plain, p, every, factor)
    q = yaml.safe_load((tmp_path / "ins" / "params.yaml").read_text())
    assert q["instrument"] == opts and p["instrument"] == {"energy_ledger_every": None, "gravity_on_all": False,
                                                           "timestep_factor": 1.0}
    if factor != 1.0:
        assert q["derived"]["time_step_in_deck"] == pytest.approx(factor * q["time_step"], rel=1e-9)
    assert q["time_step"] == p["time_step"] and q["derived"]["n_steps"] == p["derived"]["n_steps"]


def test_instrument_options_one_at_a_time(sample, tmp_path):
    plain = scenes.render_cannon(_cannon(sample), tmp_path / "plain").read_text()
    on_all = scenes.render_cannon(_cannon(sample, instrument={"gravity_on_all": True}), tmp_path / "g").read_text()
    assert on_all == plain.replace("fix grav active gravity", "fix grav all gravity") != plain
    led = scenes.render_cannon(_cannon(sample, instrument={"energy_ledger_every": 5}), tmp_path / "l").read_text()
    assert "fix grav active gravity" in led and "ledger.csv" in led and "ledger" not in plain
    assert led.index("fix vl_print all print 5 ") < led.index("# flow run")


@pytest.mark.parametrize("over,name", [
    ({"energy_ledger_every": 0}, "instrument.energy_ledger_every"),
    ({"energy_ledger_every": 2.5}, "instrument.energy_ledger_every"),
    ({"energy_ledger_every": True}, "instrument.energy_ledger_every"),
    ({"gravity_on_all": "yes"}, "instrument.gravity_on_all"),
    ({"timestep_factor": 0.0}, "instrument.timestep_factor"),
    ({"timestep_factor": None}, "instrument.timestep_factor"),
])
def test_instrument_errors_name_the_value(sample, tmp_path, over, name):
    with pytest.raises(scenes.ParameterError, match=name.replace(".", r"\.")):
        scenes.render_cannon(_cannon(sample, instrument=over), tmp_path)

def test_contacts_at_ledger_render(sample, tmp_path):
    """instrument.contacts_at_ledger: the contacts at the ledger lines (pairs in
    the scene's contact dump, written "%.0f" for the integer-valued columns,
    not "%d"; the obstacle's mesh contacts; the plane walls' forces) and the
    feed's power in the ledger; without it the deck is the ledger's alone."""
    ins = {"energy_ledger_every": 20, "gravity_on_all": True}
    led = scenes.render_cannon(_cannon(sample, instrument=ins), tmp_path / "l").read_text()
    deck = scenes.render_cannon(_cannon(sample, instrument=dict(ins, contacts_at_ledger=True)),
                                tmp_path / "c").read_text()
    rec = yaml.safe_load((tmp_path / "c" / "params.yaml").read_text())
    assert "store_force" not in led and "wall/gran/local" not in led and "p_feed_W" not in led
    assert led == scenes.render_cannon(_cannon(sample, instrument=dict(ins, contacts_at_ledger=False)),
                                       tmp_path / "l2").read_text()
    assert deck.count("store_force yes") == 3
    assert "dump contacts all local 20 dump/contacts.*.txt" in deck
    assert "dump vl_obst all local 20 dump/obstacle_contacts.*.txt" in deck
    assert "dump vl_planes all custom 20 dump/plane_forces.*.txt id radius y z f_force_w_base[1]" in deck
    # one pair/gran/local compute (LIGGGHTS allows one): the ledger's overlap from the dump's
    assert sum(l.startswith("compute") and "pair/gran/local" in l for l in deck.splitlines()) == 1
    assert "reduce max c_pgl[12]" in deck
    fmt = next(l for l in deck.splitlines() if l.startswith("dump_modify contacts format"))
    assert fmt.split('"')[1].split() == ["%.0f"] * 3 + ["%.10g"] * 4 + ["%.0f"] + ["%.10g"] * 4
    assert ',${vl_pc}" file ledger.csv' in deck and 'title "time_s,atoms,ke_J,erot_J,pe_J,w_feed_J,max_overlap_m,p_feed_W"' in deck
    lc = rec["derived"]["ledger_contacts"]
    assert lc["every"] == 20 and rec["output"]["contacts_every_steps"] == 20
    assert lc["obstacle_columns"][:8] == ["mesh_id", "tri_id", "id1", "fx", "fy", "fz", "delta_c", "state"]
    assert len(lc["obstacle_columns"]) == 15 and [w["fix"] for w in lc["planes"]] == ["w_base", "w_zlo", "w_zhi"]
    assert lc["planes"][2]["position_m"] == 0.10 and lc["planes"][2]["normal_sign"] == -1.0
    # the overlap_rate reading's extra history value: in the pair and the mesh columns
    deck2 = scenes.render_cannon(_cannon(sample, instrument=dict(ins, contacts_at_ledger=True),
                                         materials={"choices": {"state_classification": "overlap_rate"}}),
                                 tmp_path / "o").read_text()
    rec2 = yaml.safe_load((tmp_path / "o" / "params.yaml").read_text())
    assert "delta_prev" in rec2["derived"]["ledger_contacts"]["obstacle_columns"] and "c_pgl[13]" in deck2


@pytest.mark.parametrize("over,match", [
    ({"instrument": {"contacts_at_ledger": True}}, "needs instrument.energy_ledger_every"),
    ({"instrument": {"energy_ledger_every": 5, "contacts_at_ledger": "yes"}}, "instrument.contacts_at_ledger"),
    ({"instrument": {"energy_ledger_every": 5, "contacts_at_ledger": True}, "cannon": {"feed_adhesion": False}},
     "needs cannon.feed_adhesion true"),
    ({"instrument": {"energy_ledger_every": 5, "contacts_at_ledger": True}, "output": {"contacts_every_s": 0.01}},
     "output.contacts_every_s"),
])
def test_contacts_at_ledger_errors(sample, tmp_path, over, match):
    with pytest.raises(scenes.ParameterError, match=match):
        scenes.render_cannon(_cannon(sample, **over), tmp_path)


def test_full_flume_fill_gravity(tmp_path):
    """The fill settles under gravity normal to the base by default, and the
    flume's inclined gravity replaces it at the gate opening; "inclined" keeps
    the flume's gravity throughout; anything else is refused."""
    small = {"reservoir": {"length": 0.06, "height_upper": 0.053, "height_at_gate": 0.05}}
    normal = scenes.render_scene("full_flume", small, tmp_path / "n").read_text()
    grav = [l for l in normal.splitlines() if l.startswith("fix grav")]
    assert grav[0].endswith("vector 0 -1 0.0") and "vector 0.6819983601 -0.7313537016" in grav[1]
    assert normal.index("unfix grav") > normal.index("delete_atoms region excess")
    assert normal.index("unfix grav") < normal.index("unfix gate")
    inclined = scenes.render_scene("full_flume", scenes.merge(small, {"fill": {"gravity": "inclined"}}),
                                   tmp_path / "i").read_text()
    assert "unfix grav" not in inclined
    assert [l for l in inclined.splitlines() if l.startswith("fix grav")] == [grav[1]]
    with pytest.raises(scenes.ParameterError, match=r"fill\.gravity"):
        scenes.render_scene("full_flume", scenes.merge(small, {"fill": {"gravity": "up"}}), tmp_path / "x")


def test_full_flume_gate_and_fill_source_errors(tmp_path):
    small = {"reservoir": {"length": 0.06, "height_upper": 0.053, "height_at_gate": 0.05}}
    with pytest.raises(ParameterError, match="gate.opening"):
        scenes.check_full_flume(scenes.merge(small, {"gate": {"opening": "swing"}}))
    with pytest.raises(ParameterError, match="gate.lift_speed"):
        scenes.check_full_flume(scenes.merge(small, {"gate": {"opening": "lift", "lift_speed": 0.0}}))
    with pytest.raises(ParameterError, match="the lift must end before flow.duration"):
        scenes.check_full_flume(scenes.merge(small, {"gate": {"opening": "lift", "lift_height": 0.2,
                                                                 "lift_speed": 0.1}}))
    with pytest.raises(ParameterError, match="fill.from_data"):
        scenes.check_full_flume(scenes.merge(small, {"fill": {"from_data": str(tmp_path / "none.data")}}))
    with pytest.raises(ParameterError, match="reservoir.lid"):
        scenes.check_full_flume(scenes.merge(small, {"reservoir": {"lid": "yes"}}))
    # the default: the gate removed at once, no lift in the deck
    deck = scenes.render_scene("full_flume", small, tmp_path / "d").read_text()
    assert "move/mesh" not in deck and "unfix gate" in deck


def _plane_distance(points, res):
    """Signed distance (m) of points above the reservoir's top plane."""
    n = np.array([-(res["height_at_gate"] - res["height_upper"]) / (res["x_gate"] - res["x_upper"]), 1.0, 0.0])
    n /= np.linalg.norm(n)
    return (np.asarray(points).reshape(-1, 3) - [res["x_upper"], res["height_upper"], 0.0]) @ n, n


def _excess_plane_point(deck):
    line = next(ln for ln in deck.splitlines() if ln.startswith("region excess plane"))
    return np.array([float(v) for v in line.split()[3:6]])


@pytest.mark.parametrize("cut, lid_above_top, cut_below_top", [
    ("grain_top", 0.0, 1.0),        # the default: the study's box, whole grains under its top
    ("grain_centre", 1.0, 0.0),     # the earlier default: centres under the top, lid r_max above
])
def test_full_flume_lid_after_the_cut_and_in_a_resumed_deck(tmp_path, cut, lid_above_top, cut_below_top):
    """reservoir.lid: a mesh joined to the walls only after the excess removal
    (a lid during the fill would press the lattice), kept after the opening
    and in a deck resumed from a restart.  reservoir.cut: with "grain_top" the
    cut keeps centres r_max under the reservoir's top and the lid lies on the
    top (the 15 L box); with "grain_centre" the cut is the top and the lid r_max
    above it.  A fill read back (fill.from_data) is cut again the same way."""
    small = {"reservoir": {"length": 0.06, "height_upper": 0.053, "height_at_gate": 0.05, "cut": cut}}
    deck = scenes.render_scene("full_flume", small, tmp_path / "l").read_text()    # lid: the default
    assert deck.index("delete_atoms region excess") < deck.index("fix lid all mesh/surface")
    assert deck.index("meshes gate lid obst") < deck.index("unfix gate\n") < deck.index("meshes lid obst")
    par = yaml.safe_load((tmp_path / "l" / "params.yaml").read_text())
    res, rmax = par["reservoir"], par["grain"]["mean_radius"] * (1 + par["grain"]["radius_spread"])
    assert res["cut"] == cut
    tris = meshes.read_stl_triangles(tmp_path / "l" / "meshes" / "lid.stl")
    dist, n = _plane_distance(tris, res)
    assert np.allclose(dist, lid_above_top * rmax, rtol=0, atol=1e-6)      # STL vertices: float32
    assert tris[:, :, 0].min() == pytest.approx(res["x_upper"] + lid_above_top * rmax * n[0], abs=1e-6)
    assert tris[:, :, 2].max() == pytest.approx(0.20, abs=1e-6)
    cut_dist, _ = _plane_distance(_excess_plane_point(deck), res)
    assert cut_dist[0] == pytest.approx(-cut_below_top * rmax, abs=1e-9)
    # the same reservoir from a fill on disk: no fill, but the same cut before the opening
    (tmp_path / "fill.data").write_text("placeholder\n")
    again = scenes.render_scene("full_flume", scenes.merge(small, {"fill": {"from_data": str(tmp_path / "fill.data")}}),
                                tmp_path / "f").read_text()
    assert "rest_loop" not in again and again.index("delete_atoms region excess") < again.index("unfix gate\n")
    assert np.allclose(_excess_plane_point(again), _excess_plane_point(deck))
    resumed = scenes.render_scene("full_flume", scenes.merge(small, {"resume_from": "restart/flow.a.restart"}),
                                  tmp_path / "r").read_text()
    assert "fix lid all mesh/surface" in resumed and "meshes lid obst" in resumed and "gate.stl" not in resumed
    assert "delete_atoms" not in resumed
    # an open reservoir: no lid mesh, no lid in any wall
    plain = scenes.render_scene("full_flume", scenes.merge(small, {"reservoir": {"lid": False}}),
                                tmp_path / "p").read_text()
    assert "lid" not in plain and not (tmp_path / "p" / "meshes" / "lid.stl").exists()


def test_full_flume_fill_friction_only_during_the_deposit(tmp_path):
    """fill.friction_deg: the grain-grain friction of the deposit (before the
    rest loop), the pair's own given back after the excess removal and before
    the gate opens; absent by default and in a deck that reads its fill."""
    small = {"reservoir": {"length": 0.06, "height_upper": 0.053, "height_at_gate": 0.05}}
    with pytest.raises(ParameterError, match="fill.friction_deg"):
        scenes.check_full_flume(scenes.merge(small, {"fill": {"friction_deg": 90.0}}))
    deck = scenes.render_scene("full_flume", scenes.merge(small, {"fill": {"friction_deg": 5.0}}),
                               tmp_path / "f").read_text()
    mu = [ln for ln in deck.splitlines() if ln.startswith("fix m_mu ")]
    assert len(mu) == 3
    gg = [float(ln.split()[7]) for ln in mu]              # the grain-grain entry (type 1-1)
    assert gg == pytest.approx([math.tan(math.radians(30.0)), math.tan(math.radians(5.0)),
                                math.tan(math.radians(30.0))])
    assert [ln.split()[8:] for ln in mu] == [mu[0].split()[8:]] * 3   # the other pairs unchanged
    i_fill, i_flow = deck.index(mu[1]), deck.rindex(mu[2])
    assert i_fill < deck.index("label rest_loop") < deck.index("delete_atoms region excess") < i_flow \
        < deck.index("unfix gate\n")
    plain = scenes.render_scene("full_flume", small, tmp_path / "p").read_text()
    assert plain.count("fix m_mu ") == 1
    # a fill read back deposits nothing: a deposit friction with it is refused, not dropped
    (tmp_path / "fill.data").write_text("placeholder\n")
    with pytest.raises(ParameterError, match=r"fill.friction_deg = 5: .* fill.from_data reads a fill"):
        scenes.check_full_flume(scenes.merge(small, {"fill": {
            "friction_deg": 5.0, "from_data": str(tmp_path / "fill.data")}}))


def test_full_flume_reservoir_cut_is_checked(tmp_path):
    with pytest.raises(ParameterError, match="reservoir.cut = 'centre': must be one of grain_top, grain_centre"):
        scenes.check_full_flume({"reservoir": {"cut": "centre"}})


@pytest.mark.parametrize("scene, over", [
    ("cannon", {"flume": {"width": 0.10}, "cannon": {"feed_length": 0.2, "h_i": 0.03}}),
    ("slow_drag", {"mould": {"length": 0.12, "width": 0.10}}),
])
def test_deck_and_its_hash_do_not_depend_on_where_the_checkout_is(tmp_path, scene, over):
    """The same parameters in two checkouts (same layout, different places)
    give the same deck and deck_sha256; params.yaml names the sample from the
    run folder, and that path, read from the run folder, is the sample."""
    decks, hashes = [], []
    for where in ("checkout_a", "deeper/checkout_b"):
        root = tmp_path / where
        sample = _lattice_sample((root / "results" / "samples" / "s").mkdir(parents=True) or
                                 root / "results" / "samples" / "s" / "sample.data")
        run = root / "results" / "runs" / "r1"
        deck = scenes.render_scene(scene, scenes.merge(over, {"sample": str(sample)}), run)
        decks.append(deck.read_text())
        par = yaml.safe_load((run / "params.yaml").read_text())
        hashes.append(par["deck_sha256"])
        assert par["sample"] == "../../samples/s/sample.data"
        assert (run / par["sample"]).resolve() == sample.resolve()
        assert str(tmp_path) not in decks[-1]
    assert decks[0] == decks[1] and hashes[0] == hashes[1]

