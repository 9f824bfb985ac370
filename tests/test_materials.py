"""The material studies (config/materials.yaml; pipeline.material_sweep,
postproc.material_study, workflow/rules/materials.smk): the runs each study
asks for, what each parameter changes in the run and its deposit, the time
step that follows, the refusals, and the table built from records."""
import copy
import json
import math
from pathlib import Path

import pytest
import yaml

from conftest import job_counts, load_script, snakemake_dry
from pipeline import material_sweep as M
from decks.params import ParameterError, default_params
from decks.scenes.common import scene_time_step
from postproc import material_study as S

ROOT = Path(__file__).resolve().parent.parent
REF = ROOT.parent / "shared" / "reference"


def _config():
    return yaml.safe_load((ROOT / "config" / "materials.yaml").read_text())


def _expand(cfg=None):
    cfg = cfg or _config()
    return M.expand_materials(cfg, cfg["materials"]["studies"])


def test_every_value_of_the_reference_ranges_is_studied():
    """The values of parameters.yaml parametric_ranges, each in its study, the grain
    scale also at Fr 2.5 and 7.2, the restitution, friction and radius also at alpha_c 1."""
    ranges = yaml.safe_load((REF / "parameters.yaml").read_text())["parametric_ranges"]
    studies = {st["name"]: st for st in _config()["materials"]["studies"]}
    assert studies["k_n"]["values"] == ranges["k_n"]
    assert studies["e_n"]["values"] == ranges["e_n"]
    assert studies["friction_obstacle"]["values"] == ranges["friction_obstacle_deg"]
    assert studies["density"]["values"] == ranges["density"]
    assert studies["R_m"]["values"] == studies["R_m_Fr"]["values"] == ranges["R_m_mm"]
    for name in ("R_m", "e_n", "friction_obstacle"):
        assert studies[name]["alpha_c"] == [0.0, 1.0] and studies[name]["Fr"] == [4.8]
    assert studies["R_m_Fr"]["Fr"] == [2.5, 7.2] and studies["R_m_Fr"]["alpha_c"] == [0.0]
    assert studies["k_n"]["alpha_c"] == studies["density"]["alpha_c"] == [0.0]


def test_the_runs_asked_for_are_runs_and_a_base_value_is_the_base_run():
    samples, runs, members = _expand()
    seeds = 3
    # values other than the base's, x alpha_c x Fr x seeds (e_n 0.5, 18 deg and 2500 kg/m3 are the base's)
    n = (4 * 1 + 4 * 2 + 4 * 2 + 4 * 1 + 7 * 2 + 7 * 2) * seeds
    refs = sorted(r for r in runs if r.startswith("mat_reference_"))
    # the base at (Fr 4.8, alpha 0), (4.8, 1), (2.5, 0), (7.2, 0)
    assert len(refs) == 4 * seeds
    assert len(runs) == n + len(refs) == 168
    assert not [r for r in runs if r.startswith(("mat_e_n_0p5_", "mat_friction_obstacle_18_", "mat_density_2500_"))]
    # a reference run stands in every study at its point, at the base's value
    ms = members["mat_reference_cannon_r44_a0_Fr4p8_s1"]
    assert {m.study for m in ms} == {"k_n", "e_n", "friction_obstacle", "density", "R_m"}
    base = {m.parameter: m.value for m in ms}
    assert base["k_n_N_m"] == pytest.approx(1.0e7 / 10 * 2.466e-3)      # E_n / 10 at R_m
    assert base["e_n"] == 0.5 and base["friction_obstacle_deg"] == 18.0 and base["R_m_mm"] == pytest.approx(2.466)
    assert {m.study for m in members["mat_reference_cannon_r44_a0_Fr2p5_s2"]} == {"R_m_Fr"}
    assert {m.study for m in members["mat_reference_cannon_r44_a1_Fr4p8_s3"]} == {"e_n", "friction_obstacle", "R_m"}


@pytest.mark.parametrize("rid, parameter, value", [
    ("mat_k_n_250000_cannon_r44_a0_Fr4p8_s1", "k_n_N_m", 250000.0),
    ("mat_e_n_0p1_cannon_r44_a1_Fr4p8_s2", "e_n", 0.1),
    ("mat_friction_obstacle_40_cannon_r44_a1_Fr4p8_s3", "friction_obstacle_deg", 40.0),
    ("mat_density_500_cannon_r44_a0_Fr4p8_s1", "density_kg_m3", 500.0),
    ("mat_R_m_1p5_cannon_r44_a1_Fr4p8_s2", "R_m_mm", 1.5),
    ("mat_R_m_Fr_3_cannon_r44_a0_Fr7p2_s1", "R_m_mm", 3.0),
])
def test_a_run_has_its_value_and_the_base_elsewhere(rid, parameter, value):
    samples, runs, members = _expand()
    run = runs[rid]
    base = runs["mat_reference_" + members[rid][0].base_run]
    p, pb = M.run_parameters(run["overrides"]), M.run_parameters(base["overrides"])
    for name, par in M.PARAMETERS.items():
        want = value if name == parameter else par.of(pb)
        if parameter == "R_m_mm" and name == "k_n_N_m":
            want = par.of(pb) * value / 2.466        # E_n kept: k_n = E_n R scales with the grains
        assert par.of(p) == pytest.approx(want, rel=1e-12), name
    # the cannon's flow is the base's: same V_i, h_i, obstacle, seed, alpha_c
    assert run["overrides"]["cannon"] == base["overrides"]["cannon"]
    assert run["alpha_c"] == base["alpha_c"] and run["seed"] == base["seed"] and run["Fr"] == base["Fr"]
    # the walls keep their stiffness and the grain-grain adhesion its ratio
    assert p["materials"]["wall"] == pb["materials"]["wall"]
    assert p["materials"]["pairs"]["grain-grain"]["alpha_c"] == pb["materials"]["pairs"]["grain-grain"]["alpha_c"]
    # the deposit: remade with the grains' density or radius only
    if parameter in ("density_kg_m3", "R_m_mm"):
        assert run["sample"] != base["sample"]
        dep = samples[run["sample"]]["overrides"]
        key = "density" if parameter == "density_kg_m3" else "mean_radius"
        assert dep["grain"][key] == pytest.approx(value if key == "density" else value * 1e-3)
        assert dep["seed"] == run["seed"]
    else:
        assert run["sample"] == base["sample"]


def test_the_grain_scale_shares_its_deposits_across_Fr():
    samples, runs, _ = _expand()
    a = runs["mat_R_m_2_cannon_r44_a0_Fr4p8_s1"]["sample"]
    assert runs["mat_R_m_Fr_2_cannon_r44_a0_Fr2p5_s1"]["sample"] == a == runs["mat_R_m_2_cannon_r44_a1_Fr4p8_s1"]["sample"]
    # 3 base deposits, 4 densities and 7 radii x 3 seeds
    assert len(samples) == 3 * (1 + 4 + 7)


def test_the_time_step_follows_each_runs_stiffness_mass_and_restitution():
    """dt_crit ~ sqrt(m / k2), k2 = k1 / e_n^2: the stiffest k_n (1000 x the base's
    2466 N/m... 2.5e6) has a step sqrt(2.5e6 / 2466) smaller; e_n 0.1 five times
    smaller than e_n 0.5; density 500 sqrt(5) smaller; R_m 1.5 mm (m ~ R^3, k ~ R) 1.5/2.466."""
    _, runs, _ = _expand()

    def dt(rid):
        return scene_time_step(M.run_parameters(runs[rid]["overrides"]))["time_step"]
    base = dt("mat_reference_cannon_r44_a0_Fr4p8_s1")
    assert base / dt("mat_k_n_2p5e06_cannon_r44_a0_Fr4p8_s1") == pytest.approx(math.sqrt(2.5e6 / 2466.0), rel=2e-3)
    assert base / dt("mat_e_n_0p1_cannon_r44_a0_Fr4p8_s1") == pytest.approx(5.0, rel=1e-9)
    assert base / dt("mat_density_500_cannon_r44_a0_Fr4p8_s1") == pytest.approx(math.sqrt(5.0), rel=1e-9)
    assert dt("mat_R_m_1p5_cannon_r44_a0_Fr4p8_s1") / base == pytest.approx(1.5 / 2.466, rel=1e-9)


@pytest.mark.parametrize("change, msg", [
    ({"parameter": "youngs"}, "parameter: 'youngs', allowed k_n_N_m"),
    ({"values": [0.5, 1.5]}, r"values\[1\] = 1.5 -, allowed 0 < e_n <= 1"),
    ({"values": [0.3, 0.3]}, "values: 0.3 given twice"),
    ({"name": "reference"}, "'reference' is the base runs' own name"),
    ({"Fr": []}, "Fr: empty"),
])
def test_a_bad_study_is_refused_naming_it(change, msg):
    cfg = _config()
    st = next(s for s in cfg["materials"]["studies"] if s["name"] == "e_n")
    st.update(change)
    with pytest.raises(ParameterError, match=msg):
        _expand(cfg)


def test_two_studies_of_one_name_are_refused():
    cfg = _config()
    cfg["materials"]["studies"].append(copy.deepcopy(cfg["materials"]["studies"][0]))
    with pytest.raises(ParameterError, match="'k_n' given twice"):
        _expand(cfg)


def test_a_batch_selects_its_studies_and_alpha_c():
    _, runs, members = _expand()
    sel = M.selected(runs, members, ["density"], None)
    assert len(sel) == 4 * 3 + 3 and "mat_reference_cannon_r44_a0_Fr4p8_s1" in sel
    sel = M.selected(runs, members, ["e_n"], [1.0])
    assert len(sel) == (4 + 1) * 3 and all(runs[r]["alpha_c"] == 1.0 for r in sel)
    assert len(M.selected(runs, members)) == len(runs)


# ---------------------------------------------------------------- the table from records

def _record(rid, run, cd, wall=20.0):
    return {"run": rid, "alpha_c": run["alpha_c"], "Fr": run["Fr"], "seed": run["seed"], "Cd": cd,
            "Cd_measured": 1.1 * cd, "F_palier_N": 2.0 * cd, "S_o_m2": 0.0016, "area_rule": "S_o = l_o * min(h_o, h_e)",
            "plateau": {"t_start_s": 0.05, "t_end_s": 0.15}, "steps": 4000, "wall_time_s": wall,
            "particle_steps_per_s": 4000 * 3000 / wall, "numerics": {"time_step_s": 5e-5},
            "overrides": run["overrides"], "commit": "abc", "plugin_version": "0.2.0",
            "liggghts_version": "3.8.0", "deck_sha256": "d" + rid[-2:]}


def _records(runs, rids):
    out = []
    for rid in rids:
        cd = 2.0 + 0.01 * runs[rid]["seed"]
        if rid.startswith("mat_R_m_1p5_"):
            cd += 1.0
        out.append(_record(rid, runs[rid], cd, wall=140.0 if "R_m_1p5" in rid else 20.0))
    return out


def test_the_table_has_a_row_per_value_with_the_base_in_each_study():
    _, runs, members = _expand()
    rids = M.selected(runs, members, ["R_m", "density"], [0.0])
    t = S.material_table(S.runs_frame(_records(runs, rids), members, 0.04))
    rm = t[(t["study"] == "R_m")]
    assert list(rm["value"]) == pytest.approx([1.5, 1.75, 2.0, 2.25, 2.466, 2.5, 2.75, 3.0])
    assert list(rm["is_reference"]) == [False] * 4 + [True] + [False] * 3
    row = rm.iloc[0]
    assert row["n_seeds"] == 3 and row["Cd"] == pytest.approx(3.02) and row["Cd_sd"] == pytest.approx(0.01)
    assert row["h_over_d"] == pytest.approx(0.04 / 0.003) and row["l_o_over_d"] == pytest.approx(0.04 / 0.003)
    assert row["R_m_mm"] == pytest.approx(1.5) and row["density_kg_m3"] == 2500.0
    assert row["pressure_Pa"] == pytest.approx(2.0 * 3.02 / 0.0016)
    assert row["cost_vs_reference"] == pytest.approx(7.0)
    assert row["grains_mean"] == pytest.approx(3000.0)
    assert row["plateau_duration_min_s"] == pytest.approx(0.10)
    dens = t[t["study"] == "density"]
    assert len(dens) == 5 and dens["is_reference"].sum() == 1
    assert float(dens.loc[dens["is_reference"], "value"].iloc[0]) == 2500.0
    assert list(t.columns) == list(S.TABLE_COLUMNS)


def test_a_record_the_config_does_not_know_is_refused():
    _, runs, members = _expand()
    rid = "mat_density_500_cannon_r44_a0_Fr4p8_s1"
    rec = _record(rid, runs[rid], 2.0)
    rec["run"] = "mat_density_600_cannon_r44_a0_Fr4p8_s1"
    with pytest.raises(ValueError, match="not a run of the material studies' config"):
        S.runs_frame([rec], members, 0.04)


def test_the_build_writes_the_table_summary_plots_and_manifest(tmp_path):
    cfg = _config()
    cfg["materials"]["studies"] = [s for s in cfg["materials"]["studies"] if s["name"] in ("density", "k_n")]
    path = tmp_path / "materials.yaml"
    path.write_text(yaml.safe_dump(cfg))
    _, runs, members = M.expand_materials(cfg, cfg["materials"]["studies"])
    rids = M.selected(runs, members, ["density"])
    files = []
    for rec in _records(runs, rids):
        f = tmp_path / "runs" / f"{rec['run']}.json"
        f.parent.mkdir(exist_ok=True)
        f.write_text(json.dumps(rec))
        files.append(str(f))
    script = load_script("materials")
    assert script.main(["build", str(tmp_path / "pub"), *files, "--config", str(path)]) == 0
    t = __import__("pandas").read_csv(tmp_path / "pub" / "cd_materials.csv")
    assert set(t["study"]) == {"density", "k_n"}          # the base's row stands in k_n too
    assert len(t[t["study"] == "k_n"]) == 1
    text = (tmp_path / "pub" / "materials" / "summary.md").read_text()
    assert "## density" in text and "Computed so far: 3 of 15 runs." in text
    assert "2500 (base)" in text
    for name in ("density", "k_n"):
        assert (tmp_path / "pub" / "materials" / f"cd_{name}.png").stat().st_size > 0
    man = json.loads((tmp_path / "pub" / "materials" / "manifest.json").read_text())
    assert "../cd_materials.csv" in json.dumps(man) or "cd_materials.csv" in json.dumps(man)


# ---------------------------------------------------------------- the workflow

def test_the_target_runs_every_study_run_once_and_a_batch_its_own(tmp_path):
    cfg = _config()
    cfg["materials"]["publish"] = str(tmp_path / "pub")          # no committed record there
    path = tmp_path / "materials.yaml"
    path.write_text(yaml.safe_dump(cfg))
    args = ("--config", f"materials_config={path}", f"results={tmp_path / 'res'}")
    rc, out = snakemake_dry("materials", *args)
    assert rc == 0, out
    c = job_counts(out)
    assert c["scene_run"] == c["materials_record"] == 168 and c["sample"] == 36 and c["materials_build"] == 1
    rc, out = snakemake_dry("materials_batch", *args[:-1], f"results={tmp_path / 'res'}",
                            'materials_select={"studies": ["k_n"]}')
    assert rc == 0, out
    c = job_counts(out)
    assert c["scene_run"] == 4 * 3 + 3 and c["sample"] == 3
    rc, out = snakemake_dry("materials_batch", *args, 'materials_select={"studies": ["kn"]}')
    assert rc != 0 and "materials_select.studies: ['kn'] not in" in out


def test_a_value_out_of_range_is_refused_before_any_job(tmp_path):
    cfg = _config()
    cfg["materials"]["publish"] = str(tmp_path / "pub")
    cfg["materials"]["studies"][0]["values"] = [2500, -1]
    path = tmp_path / "materials.yaml"
    path.write_text(yaml.safe_dump(cfg))
    rc, out = snakemake_dry("materials", "--config", f"materials_config={path}", f"results={tmp_path / 'res'}")
    assert rc != 0 and "materials.studies[k_n].values[1] = -1 N/m, allowed 0 < k_n_N_m <= 1e+08" in out


def test_the_defaults_know_the_grain_scale_keys():
    # the keys the radius and density studies set are the deposit's and the cannon's own
    for scene in ("deposit", "cannon"):
        g = default_params(scene)["grain"]
        assert "mean_radius" in g and "density" in g
