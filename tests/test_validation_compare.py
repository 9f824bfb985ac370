"""postproc.validation.checks and postproc.validation (specs, tables): pure functions on small data."""
import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import load_script
from postproc.validation import checks
from postproc.validation import reductions, report, scatter, sensitivity, table
from pipeline.validation import specs

ROOT = Path(__file__).resolve().parents[1]


def test_rel_diff_and_rows():
    assert checks.rel_diff(11.0, 10.0) == pytest.approx(0.1)
    assert checks.rel_diff(-9.0, -10.0) == pytest.approx(0.1)
    assert math.isnan(checks.rel_diff(None, 1.0)) and math.isnan(checks.rel_diff(1.0, 0.0))
    r = checks.compare_row("F", 15.1, 14.5, 0.05)
    assert r["rel_diff"] == pytest.approx(-0.6 / 15.1) and r["pass"] is True
    assert checks.compare_row("F", 15.1, 13.0, 0.05)["pass"] is False
    assert checks.compare_row("F", 15.1, 13.0, None)["pass"] is None
    assert checks.compare_row("F", None, 13.0, 0.05)["pass"] is None


def test_profile_vs_experiment_interpolates_and_masks():
    D = [0.02, 0.04, 0.10, 0.20, np.nan]
    h = [0.05, 0.04, np.nan, 0.02, 0.9]
    out = checks.profile_vs_experiment(D, h, [0.03, 0.15, 0.30])
    assert out[0] == pytest.approx(0.045)
    assert out[1] == pytest.approx(0.04 + (0.02 - 0.04) * (0.11 / 0.16))   # NaN point skipped
    assert math.isnan(out[2])


def test_knob_errors_and_cheapest():
    rows = [{"knob": "dt", "value": 0.05, "is_reference": True, "F_palier_N": 10.0, "F_palier_sem_N": 0.1,
             "wall_time_s": 100.0},
            {"knob": "dt", "value": 0.25, "is_reference": False, "F_palier_N": 10.15, "F_palier_sem_N": 0.1,
             "wall_time_s": 20.0},
            {"knob": "dt", "value": 0.5, "is_reference": False, "F_palier_N": 10.4, "F_palier_sem_N": 0.1,
             "wall_time_s": 10.0}]
    e = checks.knob_errors(rows)
    assert [round(r["rel_error"], 4) for r in e] == [0.0, 0.015, 0.04]
    assert e[1]["cost_rel"] == pytest.approx(0.2)
    assert e[1]["noise_rel"] == pytest.approx(math.hypot(0.1, 0.1) / 10)
    assert checks.cheapest_within(e, 0.02)["dt"]["value"] == 0.25
    assert checks.cheapest_within(e, 0.05)["dt"]["value"] == 0.5
    with pytest.raises(ValueError):
        checks.knob_errors([dict(rows[1], knob="other")])


def test_energy_ledger_free_fall_and_creation():
    # a block sliding down without friction: ke grows by exactly the gravity work
    t = np.linspace(0, 0.1, 11)
    m, g = 2.0, 9.81
    v = g * t
    ke = 0.5 * m * v ** 2
    pe = -m * g * 0.5 * g * t ** 2
    z = np.zeros_like(t)
    atoms = np.full_like(t, 100)
    e = checks.energy_ledger(t, ke, z, pe, z, atoms)
    assert abs(e["dissipated_frac"]) < 1e-12 and e["all_atoms_window"] and e["n_lines"] == 11
    # half the gain dissipated
    e = checks.energy_ledger(t, ke / 2 + 1.0, z, pe, z, atoms)
    assert e["dissipated_frac"] == pytest.approx((ke[-1] / 2) / (ke[-1] + 1.0))
    # energy created after a deletion is ignored (window ends at the deletion)
    ke2 = ke.copy()
    ke2[6:] *= 3
    atoms2 = atoms.copy()
    atoms2[6:] = 99
    e = checks.energy_ledger(t, ke2, z, pe, z, atoms2)
    assert e["n_lines"] == 6 and not e["all_atoms_window"] and abs(e["min_dissipated_frac"]) < 1e-12
    e = checks.energy_ledger(t, ke2, z, pe, z, atoms)
    assert e["min_dissipated_frac"] < -0.5
    # the constraint's work counts as an input
    e = checks.energy_ledger(t, z + 1.0, z, z, -0.5 * t / 0.1, atoms)
    assert e["input_J"] == pytest.approx(0.5) and e["dissipated_frac"] == pytest.approx(-1.0)


def test_energy_ledger_with_stored_energy():
    """Kinetic energy put into a contact and given back: without the stored
    term a dissipation that rises and drops (energy created on the way back),
    with it a constant one; an adhesive (negative) store counts the other way."""
    t = np.linspace(0, 0.1, 11)
    z, atoms = np.zeros_like(t), np.full_like(t, 10)
    stored = np.array([0.0, 0.1, 0.3, 0.5, 0.3, 0.1, 0.0, 0.0, -0.2, -0.2, -0.2])
    diss = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.2, 0.2])     # the law's
    ke = 1.0 - stored - diss
    adhesive = np.minimum(stored, 0.0)
    old = checks.energy_ledger(t, ke, z, z, z, atoms)
    assert checks.energy_ledger(t, ke, z, z, z, atoms, stored_J=None) == old
    e = checks.energy_ledger(t, ke, z, z, z, atoms, stored_J=stored, adhesive_J=adhesive)
    assert e["dissipated_J"] == pytest.approx(0.2) and e["max_drop_frac"] == pytest.approx(0.0, abs=1e-12)
    assert e["min_dissipated_frac"] == pytest.approx(0.0, abs=1e-12)
    assert e["dissipated_without_stored_J"] == old["dissipated_J"] == pytest.approx(0.0)
    assert e["max_drop_frac_without_stored"] == old["max_drop_frac"] == pytest.approx(0.2)   # 0.5 -> 0.3
    assert e["min_dissipated_frac_without_stored"] == old["min_dissipated_frac"]
    assert e["stored_J"] == -0.2 and e["stored_start_J"] == 0.0 and e["max_abs_stored_frac"] == pytest.approx(0.5)
    assert e["adhesive_J"] == -0.2 and e["min_adhesive_J"] == -0.2
    # energy stored at the first line counts as an input; a real drop is dated
    e = checks.energy_ledger(t, ke - 0.5, z, z, z, atoms, stored_J=stored + 0.5)
    assert e["input_J"] == pytest.approx(1.0) and e["stored_start_J"] == 0.5
    ke2 = ke.copy()
    ke2[5:] += 0.05
    e = checks.energy_ledger(t, ke2, z, z, z, atoms, stored_J=stored)
    assert e["max_drop_frac"] == pytest.approx(0.05) and e["t_max_drop_s"] == pytest.approx(0.05)
    assert checks.energy_ledger(t, 1.0 - t, z, z, z, atoms, stored_J=t / 2)["t_max_drop_s"] is None   # no drop
    with pytest.raises(ValueError, match="stored_J has 3 values for 11 lines"):
        checks.energy_ledger(t, ke, z, z, z, atoms, stored_J=stored[:3])


def test_feed_work_by_the_trapezoid_rule():
    """The deck integrates the feed constraint's power by the rectangle rule
    (running average x n dt = sum P_k dt); the trapezoid rule follows from the
    power at the line alone (the sum telescopes)."""
    rng = np.random.default_rng(1)
    P = np.concatenate([[0.0], np.cumsum(rng.normal(size=200))])       # P_0 = 0: no feed force at step 0
    dt = 3e-5
    rect = np.cumsum(P[1:]) * dt
    trap = np.cumsum(0.5 * (P[1:] + P[:-1])) * dt
    assert np.allclose(reductions.trapezoid_feed_work_J(rect, P[1:], dt), trap, rtol=0, atol=1e-15)


def _snap(ids, x, v=0.0):
    n = len(ids)
    return {"id": np.array(ids), "x": np.array(x, float), "y": np.full(n, 0.01), "z": np.full(n, 0.05),
            "vx": np.full(n, v), "vy": np.zeros(n), "vz": np.zeros(n)}


def test_unexplained_losses():
    box = [[0.0, 1.0], [0.0, 0.25], [0.0, 0.1]]
    a = _snap([1, 2, 3], [0.5, 0.999, 0.3], v=1.0)
    b = _snap([1], [0.51], v=1.0)           # 2 left at the exit, 3 vanished from the interior
    r = checks.unexplained_losses([a, b], box, 0.002)
    assert r == {"deleted": 2, "unexplained": 1, "appeared": 0, "non_finite_snapshots": 0}
    c = _snap([1, 4], [np.nan, 0.2])
    r = checks.unexplained_losses([b, c], box, 0.002)
    assert r["appeared"] == 1 and r["non_finite_snapshots"] == 1


def test_wall_overlaps():
    R = 0.0025
    x = np.array([0.1, 0.2, 0.2985, 0.5])
    y = np.array([0.0024, 0.02, 0.02, 0.02])
    z = np.array([0.05, 0.0023, 0.05, 0.05])
    w = checks.wall_overlaps(x, y, z, np.full(4, R), 0.1,
                              {"x_face": 0.3, "z_centre": 0.05, "width": 0.04, "height": 0.04})
    assert w["base"] == pytest.approx(0.04) and w["side_walls"] == pytest.approx(0.08)
    assert w["obstacle"] == pytest.approx(0.4)


def test_validation_config_expands():
    vc = yaml.safe_load((ROOT / "config" / "validation.yaml").read_text())
    samples, runs = specs.expand(vc)
    assert {"cannon_r44", "cannon_tall", "cannon_wide", "flume_reduced", "flume_full"} <= set(runs)
    c = runs["cannon_r44"]["overrides"]["cannon"]
    assert (c["V_i"], c["h_i"], c["Phi_i"], c["D_tir"]) == (3.2, 0.0305, 0.5, 0.15)
    assert runs["cannon_tall"]["overrides"]["obstacle"]["screen"] == "tall"
    sve = {k: v for k, v in runs.items() if v["group"] == "sve"}
    knobs = vc["speed_vs_error"]["knobs"]
    for name, kn in knobs.items():
        refs = [v for v in sve.values() if v["knob"] == name and v["is_reference"]]
        assert len(refs) == 1, name
    # the base set appears in several knobs: run once
    base_like = [v for v in sve.values() if v["same_as"] != [k for k, x in sve.items() if x is v][0]]
    assert base_like
    assert runs["sve_width_0p07"]["sample"] == "w07" and runs["sve_R_m_0p003"]["sample"] == "R30"
    assert runs["sve_E_n_divided_by_100"]["overrides"]["materials"]["E_n_divided_by"] == 100.0
    st = {v["case"]: v for v in runs.values() if v["group"] == "stability"}
    assert st["dt_1p05_python"]["expect"] == "python_guard"
    assert st["dt_1p05_liggghts"]["timestep_factor"] == pytest.approx(1.05)
    assert st["impact_7ms"]["overrides"]["cannon"]["V_i"] == 7.0
    # the contact dumps of the stored-energy ledger: off unless a case asks
    assert not any("dump_contacts" in v for v in st.values())
    vc2 = copy.deepcopy(vc)
    vc2["stability"]["cases"]["alpha1"]["dump_contacts"] = True
    vc2["stability"]["cases"]["reference"]["dump_contacts"] = False
    st2 = {v["case"]: v for v in specs.expand(vc2)[1].values() if v["group"] == "stability"}
    assert st2["alpha1"]["dump_contacts"] is True and "dump_contacts" not in st2["reference"]
    # every stability case keeps the base's channel
    assert all(v["overrides"]["flume"]["width"] == 0.10 for v in st.values())
    # the stiff case is k_n = 2.5e6 N/m at R_m
    E = 1.0e7 / st["stiff_kn2p5e6"]["overrides"]["materials"]["E_n_divided_by"]
    assert E * 2.466e-3 == pytest.approx(2.5e6, rel=0.02)
    # runs_of skips the duplicates
    names = specs.runs_of(runs, "sve")
    assert len(names) < len(sve) and all(runs[n]["same_as"] == n for n in names)
    # full-flume variants: the full run's overrides plus the variant's own
    gl = runs["flume_full_gate_lift_025"]
    assert gl["group"] == "flume_sensitivity" and gl["overrides"]["gate"]["opening"] == "lift"
    assert gl["overrides"]["rest"] == runs["flume_full"]["overrides"]["rest"]
    # the reduced flume's replicas: its overrides with another seed
    reps = [r for r, v in runs.items() if v["group"] == "flume_replica"]
    assert reps == ["flume_reduced_seed_1", "flume_reduced_seed_2", "flume_reduced_seed_3"]
    assert runs["flume_reduced_seed_2"]["overrides"] == {**runs["flume_reduced"]["overrides"], "seed": 2}
    # a variant that changes the deposit fills anew; the others start from the base's fill
    assert runs["flume_full_fill_22kg"]["own_fill"] is True
    assert not any(runs[f"flume_full_{v}"]["own_fill"] for v in ("gate_lift_025", "wall_friction_30",
                                                                  "open_reservoir"))


def test_wall_ks_table_variant_gives_the_study_table_stiffness():
    """The variant's grain-wall k_s at R_m = 2.5 mm is the summary table's 970 N/m;
    the default is the formula's 526 N/m (reference README)."""
    from decks import scenes, timestep
    vc = yaml.safe_load((ROOT / "config" / "validation.yaml").read_text())
    run = specs.expand(vc)[1]["flume_full_wall_ks_table"]
    assert run["own_fill"] is False          # a flow parameter: from the base's fill
    base = scenes.default_params("full_flume")
    ks = {}
    for name, params in (("formula", base), ("table", scenes.merge(base, run["overrides"]))):
        m = scenes.scene_materials(params)
        ks[name] = timestep.contact_stiffnesses(m, "grain", "wall", 2.5e-3, 2.5e-3)[3]
        # the normal stiffness is the study's 1725 N/m either way
        assert timestep.contact_stiffnesses(m, "grain", "wall", 2.5e-3, 2.5e-3)[0] == pytest.approx(1725, rel=0.002)
    assert ks["formula"] == pytest.approx(526, rel=0.002)
    assert ks["table"] == pytest.approx(970, rel=0.002)


def test_a_departure_must_be_a_sensitivity_variant():
    vc = {"full_flume": {"full": {}, "sensitivity": {"a": {"fill": {"friction_deg": 6.0}}},
                         "departures": ["a", "b"]}}
    with pytest.raises(KeyError, match=r"full_flume.departures = \['b'\]: not variants"):
        specs.expand(vc)
    vc["full_flume"]["departures"] = ["a"]
    assert specs.expand(vc)[1]["flume_full_a"]["own_fill"] is True


def test_departure_rows_are_labelled_with_what_they_change():
    full = {"run": "flume_full", "spec": {"overrides": {"rest": {"min_time": 0.4}}}}
    res = {"run": "flume_full_fill_22kg",
           "spec": {"overrides": {"fill": {"friction_deg": 6.0, "from_data": None}, "rest": {"min_time": 0.4}}}}
    assert table.departure_label(res, full) == "full size, fill_22kg, departure: fill.friction_deg 6.0"
    # any parameter, not only the fill's: what differs from the untuned run
    ks = {"run": "flume_full_wall_ks_table", "spec": {"overrides": {
        "rest": {"min_time": 0.4}, "materials": {"wall": {"nu": 0.59862}}, "fill": {"from_data": "f/fill.data"}}}}
    assert table.departure_label(ks, full) == "full size, wall_ks_table, departure: materials.wall.nu 0.59862"


def test_changes_the_fill():
    ch = specs.changes_the_fill
    base = {"rest": {"min_time": 0.4}, "output": {"dump_every_s": 0.05}}
    assert ch({"fill": {"friction_deg": 6.0}}, base)
    assert ch({"reservoir": {"height_upper": 0.12}}, base)
    assert ch({"rest": {"min_time": 0.5}}, base)
    assert not ch({"rest": {"min_time": 0.4}}, base)            # the base's own value
    assert not ch({"reservoir": {"lid": False, "cut": "grain_centre"}}, base)   # applied to any fill
    assert not ch({"fill": {"from_data": "f/fill.data"}}, base)
    assert not ch({"materials": {"pairs": {"grain-wall": {"friction_deg": 30.0}}}}, base)


def test_flume_sensitivity_rows():
    base = {"run": "flume_full", "status": "ok", "summary": {"F_palier_N": 20.0, "Cd": 2.0},
            "at_D_o": {"0.15": {"h_m": 0.06, "U_m_s": 3.0, "Phi": 0.5}},
            "hydrograph": {"peak_N": 24.0, "duration_s": 0.6}, "reservoir_discharge": {"t_half_empty_s": 0.5, "peak_mass_flux_at_section_kg_s": 50.0}}
    var = {**base, "run": "flume_full_x", "summary": {"F_palier_N": 15.0, "Cd": 2.0},
           "reservoir_discharge": {"t_half_empty_s": 0.6, "peak_mass_flux_at_section_kg_s": 25.0},
           "at_D_o": {"0.15": {"h_m": 0.03, "U_m_s": 3.0, "Phi": 0.5}},
           "spec": {"overrides": {"gate": {"opening": "lift"}, "rest": {}}}}
    m = sensitivity.flume_measures(base, 2500.0, 0.2)
    assert m[("mass flux at D_o = 15 cm", "kg/s")] == pytest.approx(2500 * 0.5 * 0.06 * 3.0 * 0.2)
    rows = {r["quantity"]: r for r in sensitivity.sensitivity_rows(base, [var, {"run": "bad", "status": "failed"}],
                                                             2500.0, 0.2)}
    assert rows["F_palier"]["rel_diff"] == pytest.approx(-0.25)
    assert rows["mass flux at D_o = 15 cm"]["rel_diff"] == pytest.approx(-0.5)
    assert rows["peak mass flux across D_o = 15 cm (whole width)"]["rel_diff"] == pytest.approx(-0.5)
    assert rows["reservoir half empty at"]["rel_diff"] == pytest.approx(0.2)
    assert '"opening": "lift"' in rows["F_palier"]["note"] and rows["run"]["ours"] is None
    assert checks.centre_mass_flux({"Phi": 0.5, "h_m": 0.03}, 2500.0, 0.2) is None
    # the profile stations of the experiments, in D_o order
    base["at_D_o"]["0.1"] = {"h_m": 0.034, "U_wall_m_s": 2.85}
    m = sensitivity.flume_measures(base, 2500.0, 0.2)
    keys = [k[0] for k in m if k[0].startswith(("thickness", "wall velocity"))]
    assert keys == ["thickness at D_o = 10 cm", "wall velocity at D_o = 10 cm"]   # 15 cm: "h at"
    assert m[("thickness at D_o = 10 cm", "m")] == 0.034


def test_flume_variant_that_differs_from_its_base_beyond_its_change_is_flagged():
    """A variant run before its base was redone: a default it took (here
    reservoir.cut, absent from its params) and the fill it started from are not
    the base's; its own change (the gate) and per-run entries are not flagged."""
    base_p = {"reservoir": {"lid": True, "cut": "grain_top"}, "gate": {"opening": "instant"},
              "rest": {"min_time": 0.4}, "derived": {"n_grains_initial": 10}, "deck_sha256": "a",
              "fill": {"from_data": None, "initial_speed": 1.0}}
    base_over = {"rest": {"min_time": 0.4}}
    var_over = {"rest": {"min_time": 0.4}, "gate": {"opening": "lift"}, "fill": {"from_data": "f/fill.data"}}
    same = {**base_p, "gate": {"opening": "lift"}, "deck_sha256": "b",
            "fill": {"from_data": "f/fill.data", "initial_speed": 1.0},
            "derived": {"n_grains_initial": None, "fill_from_sha256": "s1"}}
    assert sensitivity.differs_from_base(base_p, "s1", same, var_over, base_over) == []
    # a default added since the base ran, null (off) in the variant, is no difference
    later = {**same, "fill": {**same["fill"], "friction_deg": None}}
    assert sensitivity.differs_from_base(base_p, "s1", later, var_over, base_over) == []
    on = {**same, "fill": {**same["fill"], "friction_deg": 6.0}}
    assert sensitivity.differs_from_base(base_p, "s1", on, var_over, base_over) == [
        "fill.friction_deg: base (absent), variant 6.0"]
    old = {**same, "reservoir": {"lid": True}, "derived": {"fill_from_sha256": "s0"}}
    got = sensitivity.differs_from_base(base_p, "s1", old, var_over, base_over)
    assert got[0] == "reservoir.cut: base grain_top, variant (absent)"
    assert "another fill" in got[1] and len(got) == 2
    base = {"run": "flume_full", "status": "ok", "summary": {"F_palier_N": 20.0}}
    rows = sensitivity.sensitivity_rows(base, [{**base, "run": "v", "spec": {"overrides": var_over}}], 2500.0, 0.2,
                                {"v": got})
    assert "NOT a one-change comparison" in rows[0]["note"] and "reservoir.cut" in rows[0]["note"]
    # with the earlier base (archived) beside the current one, the old variant is compared with it
    b_new = {"path": "new", "res": {"spec": {"overrides": base_over}}, "params": base_p, "fill_sha": "s1"}
    b_old = {"path": "old", "res": {"spec": {"overrides": base_over}},
             "params": {**base_p, "reservoir": {"lid": True}}, "fill_sha": "s0"}
    v_old = {"spec": {"overrides": var_over}}
    assert sensitivity.pick_base([b_new, b_old], v_old, old) == (b_old, [])
    assert sensitivity.pick_base([b_new, b_old], v_old, same) == (b_new, [])
    b, mm = sensitivity.pick_base([b_new], v_old, old)
    assert b is b_new and mm == got


def test_section_mass_flux_of_a_uniform_slab():
    """Grains on a lattice (spacing a, Phi = (4/3 pi r^3) / a^3) moving at U:
    the flux across a plane is rho Phi U times the section, whatever the slab
    depth (a whole number of lattice layers), and grains outside it do not count."""
    a, r, U, rho = 0.005, 0.0024, 3.0, 2500.0
    g = np.arange(0.0, 0.2, a) + a / 2                    # 40 layers in x, 40 across, 6 deep
    x, z, y = np.meshgrid(g, g, np.arange(6) * a + a / 2, indexing="ij")
    x, y, z = x.ravel(), y.ravel(), z.ravel()
    vx = np.full(x.size, U)
    vx[x < 0.05] = -U                                     # far from the section: must not count
    phi = 4 / 3 * np.pi * r ** 3 / a ** 3
    section = 0.2 * 6 * a
    for half in (a, 2 * a):
        q = checks.section_mass_flux(x, vx, np.full(x.size, r), 0.1, half - 1e-9, rho)
        assert q == pytest.approx(rho * phi * U * section, rel=1e-6)   # the slab is 1e-9 m short
    with pytest.raises(ValueError, match="half_depth_m"):
        checks.section_mass_flux(x, vx, np.full(x.size, r), 0.1, 0.0, rho)


def test_value_tag_and_set_key():
    assert specs.value_tag(0.25) == "0p25"
    assert specs.value_tag(2.466e-3) == "0p002466"
    assert specs.value_tag(0.0) == "0"
    d = specs.set_key({"a": {"b": 1}}, "a.c.d", 2)
    assert d == {"a": {"b": 1, "c": {"d": 2}}}


def test_wall_leaks():
    a = _snap([1, 2], [0.1, 0.2])
    b = _snap([1, 2], [0.1, 0.2])
    b["y"][1] = -0.001
    c = _snap([1], [0.1])
    c["z"][0] = 0.11
    r = checks.wall_leaks([a, b, c], 0.1)
    assert r["count"] == 2 and r["first_time_index"] == 1 and r["ids"] == [2, 1]
    assert checks.wall_leaks([a], 0.1)["count"] == 0


def _flume_result(D_c_m: float) -> dict:
    """A full-flume result.json with the study's flow at D_o = 15 cm and at D_c."""
    at = {"h_m": 0.0305, "U_m_s": 3.2, "Phi": 0.5, "U_wall_m_s": 2.8}
    return {"status": "ok", "spec": {}, "at_D_o": {"0.15": dict(at)},
            "summary": {"F_palier_N": 15.1, "D_c_m": D_c_m, "h_m": 0.0305 * 1.2, "U_m_s": 3.2,
                        "Phi": 0.5, "influence": {"source": "auto (stall): test"}}}


def test_flume_rows_h_U_Phi_at_our_D_c_as_well_as_at_15_cm():
    import pandas as pd
    # the digest's entries flume_rows reads (values of numerical_results.yaml)
    ref = {"full_flume_simulation": {
        "force_plateau": {"value": 14.67}, "influence_length_D_c": {"value": 0.15},
        "at_D_c": {"h_c": 0.0305, "U_c": 3.2, "Phi_c": 0.5},
        "Fr_and_Cd": {"centre_numerical": {"Fr": 5.85, "Cd": 1.879},
                      "wall_numerical_and_experimental": {"Fr": 4.997, "Cd": 2.686}}},
        "experiments": {"force_plateau_r44_B": {"value": 15.1}}}
    params = {"grains": {"density": 2500.0}, "flume": {"width": 0.20}}
    exp_flow = pd.DataFrame({"bead_type": ["B"] * 2, "D_o_cm": [10, 40], "h_palier_cm": [3.02, 3.26],
                             "wall_velocity_depth_mean_m_s": [2.72, 2.21]})
    exp_force = pd.DataFrame({"bead_type": ["B"], "screen": ["r44"], "F_palier_N": [15.0]})
    rows = {r["quantity"]: r for r in table.flume_rows(
        _flume_result(0.14), ref, exp_flow, exp_force, "t", params)}
    assert rows["full flume (t): h at D_o = 15 cm"]["pass"] is True
    dc = rows["full flume (t): h at our D_c"]
    assert dc["rel_diff"] == pytest.approx(0.2) and dc["pass"] is False and "14 cm" in dc["note"]
    assert rows["full flume (t): U at our D_c"]["pass"] is True
    assert rows["full flume (t): D_c"]["note"] == "ours: auto (stall): test"
    assert not [q for q in rows if "basal-velocity maximum" in q]      # not in this result
    assert "standard error" not in rows["full flume (t): thickness at D_o = 10 cm"]["note"]
    res = _flume_result(0.12)
    res["summary"]["influence"]["D_peak_subgrid_m"] = 0.137
    res["at_D_o"]["0.1"] = {"h_m": 0.031, "h_sem_m": 0.000302, "h_n_snapshots": 14, "U_wall_m_s": 2.9,
                            "U_wall_own_depth_m_s": 2.72 * 0.98, "h_wall_m": 0.0205}
    res["summary"]["thickness_vs_D_o"] = {"D_o_m": [0.1, 0.4], "h_m": [0.031, 0.033]}
    rows = {r["quantity"]: r for r in table.flume_rows(res, ref, exp_flow, exp_force, "t", params)}
    vx = rows["full flume (t): basal-velocity maximum vs the study's D_c"]
    assert vx["rel_diff"] == pytest.approx(0.137 / 0.15 - 1) and vx["pass"] is None
    th = rows["full flume (t): thickness at D_o = 10 cm"]
    assert th["note"].endswith("ours +- 1.0% of the lab's (standard error over 14 snapshots)")
    uw = rows["full flume (t): wall velocity (depth mean) at D_o = 10 cm"]
    assert uw["ours"] == 2.9 and uw["note"].endswith(
        "over the wall column's own depth (2.05 cm), a diagnostic: 2.666 m/s (-2.0%)")
    # D_c = 15 cm: the rows at 15 cm are the rows at D_c; no duplicates
    rows15 = [r["quantity"] for r in table.flume_rows(
        _flume_result(0.15), ref, exp_flow, exp_force, "t", params)]
    assert not [q for q in rows15 if q.endswith("at our D_c")]


def test_layer_rows_read_the_digest_figures_and_the_profiles_at_D_c():
    ref = yaml.safe_load((ROOT.parent / "shared" / "reference" / "numerical_results.yaml").read_text()) \
        if (ROOT.parent / "shared" / "reference" / "numerical_results.yaml").exists() else {
            "experiments": {"velocity_base_vs_surface_B": "base about 0.7 m/s below the free surface",
                            "velocity_wall_vs_centre_base_B": "at the centre about 0.2 m/s above the wall"},
            "full_flume_simulation": {"solid_fraction_layers_near_obstacle":
                                      "about 0.45 in the basal layer, about 0.55 in the middle layers"}}
    assert table.about_values(ref["experiments"]["velocity_base_vs_surface_B"]) == [0.7]
    assert table.about_values(
        ref["full_flume_simulation"]["solid_fraction_layers_near_obstacle"]) == [0.45, 0.55]
    # a wall profile 2.5 -> 3.0 m/s over h = 3 cm, the centre 0.3 m/s faster; Phi 0.45 / 0.55
    y = [0.0005 + 0.001 * i for i in range(40)]
    uw = [2.5 + (0.5 / 0.03) * v if v <= 0.03 else None for v in y]
    uc = [None if v is None else v + 0.3 for v in uw]
    yp = [0.00005 + 0.0001 * i for i in range(400)]
    phi = [0.45 if v < 0.005 else 0.55 for v in yp]
    s = {"h_m": 0.03, "profiles_at_D_c": {"y_m": y, "u_centre_m_s": uc, "u_wall_m_s": uw,
                                          "y_phi_m": yp, "phi": phi}}
    rows = {r["quantity"]: r for r in table.layer_rows(s, ref, "t", {"grains": {"mean_radius": 0.0025}})}
    top = rows["full flume (t): wall profile at our D_c: top-layer minus basal-layer velocity"]
    assert top["reference"] == 0.7 and top["ours"] == pytest.approx(0.5 * 0.025 / 0.03) and top["pass"] is None
    cw = rows["full flume (t): basal-layer velocity at our D_c: centre minus side wall"]
    assert cw["reference"] == 0.2 and cw["ours"] == pytest.approx(0.3)
    assert rows["full flume (t): Phi of the basal layer at our D_c"]["ours"] == pytest.approx(0.45)
    assert rows["full flume (t): Phi of the middle layers at our D_c"]["rel_diff"] == pytest.approx(0.0)
    # a result without profiles: no rows
    assert table.layer_rows({"h_m": 0.03}, ref, "t", {}) == []


def test_validation_report_keeps_the_sections_order_and_skips_missing_ones(tmp_path):
    for name in ("b", "a"):
        (tmp_path / f"{name}.md").write_text(f"## section {name}\n")
    out = tmp_path / "validation.md"
    validate_report = load_script("validate_report")
    assert validate_report.main([str(out), str(tmp_path / "b.md"), str(tmp_path / "gone.md"),
                                 str(tmp_path / "a.md")]) == 0
    text = out.read_text()
    assert text == report.validation_report([tmp_path / "b.md", tmp_path / "gone.md", tmp_path / "a.md"])[0]
    assert text.startswith("# Validation, speed against error, stability")
    assert text.index("## section b") < text.index("## section a") and "gone" not in text


def test_fill_packing_runs_are_fill_only_with_the_deposit_friction(tmp_path):
    """workflow/scripts/fill_packing.py: a valid full-flume parameter set whose
    deck deposits with the given friction and stops just after the opening."""
    fill_packing = load_script("fill_packing")
    from decks import scenes
    p = fill_packing.fill_params(0.30, 0.065, 0.05, 5.0)
    v = scenes.check_full_flume(p)
    assert v["reservoir"]["volume"] == pytest.approx(0.30 * 0.20 * 0.0575)
    deck = scenes.render_scene("full_flume", p, tmp_path / "f").read_text()
    assert "label rest_loop" in deck and f"{math.tan(math.radians(5.0)):.10g}" in deck
    par = yaml.safe_load((tmp_path / "f" / "params.yaml").read_text())
    assert par["derived"]["n_steps_flow"] <= 60                    # 0.5 ms of flow


def test_flume_scatter_rows_statistics_over_the_runs_that_finished():

    def run(F, h10, D_c, vertex):
        return {"status": "ok", "summary": {"F_palier_N": F, "D_c_m": D_c,
                                             "influence": {"D_peak_subgrid_m": vertex}},
                "at_D_o": {"0.1": {"h_m": h10, "U_wall_m_s": 2.8}}}
    runs = [("seed 1", run(10.0, 0.030, 0.12, 0.137)), ("seed 2", run(12.0, 0.032, 0.14, 0.141)),
            ("seed 3", run(11.0, 0.031, 0.12, None)), ("seed 4", {"status": "failed"})]
    rows = {r["quantity"]: r for r in scatter.scatter_rows(runs, 2500.0, 0.2)}
    F = rows["F_palier"]
    assert F["n_runs"] == 3 and F["mean"] == pytest.approx(11.0) and F["sd"] == pytest.approx(1.0)
    assert F["sd_rel"] == pytest.approx(1 / 11) and F["spread_rel"] == pytest.approx(2 / 11)
    assert F["seed 2"] == 12.0 and "seed 4" not in F
    v = rows["basal-velocity maximum (sub-grid)"]
    assert v["n_runs"] == 2 and v["mean"] == pytest.approx(0.139)
    one = {r["quantity"]: r for r in scatter.scatter_rows(runs[:1], 2500.0, 0.2)}["F_palier"]
    assert one["n_runs"] == 1 and math.isnan(one["sd"])
    assert scatter.run_label({"spec": {"overrides": {"seed": 3}}}, None) == "seed 3"
    assert scatter.run_label({}, {"seed": 20090101}) == "seed 20090101"
