"""The obstacle's parametric studies: the config's studies as one sweep (an
obstacle in several studies run once, an obstacle's own friction), the
batches and the skip of committed runs, and the table, comparisons and
scaling fits built from run records."""
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import choice_row, job_counts, load_script, snakemake_dry
from pipeline import param_check, sweep
from pipeline.config_errors import ConfigError
from pipeline import atlas_runs as R
from postproc import obstacle_study as S
from pipeline.sweep import study_members

ROOT = Path(__file__).resolve().parent.parent
REF = ROOT.parent / "shared" / "reference"
R_M = 2.466e-3




def _config():
    return yaml.safe_load((ROOT / "config" / "parametric.yaml").read_text())


def test_every_study_obstacle_is_one_set_of_runs_and_the_counts_are_the_studies(tmp_path):
    cfg = _config()
    members = study_members(cfg["parametric"]["studies"])
    assert members["r44"] == ["screens", "width", "height", "arc"]
    n_obst = len(members)
    assert n_obst == 30
    across = cfg["parametric"]["across_Fr"]
    assert set(across["obstacles"]) <= set(members) and len(across["obstacles"]) == 16
    n = n_obst * 3 * 3           # x alpha_c 0, 0.5, 1 x 3 seeds
    n += 16 * len(across["Fr"]) * len(across["alpha_c"]) * 3    # the ratios across Fr
    # published elsewhere (no committed record there): every run of the studies
    cfg["parametric"]["publish"] = str(tmp_path / "pub")
    path = tmp_path / "parametric.yaml"
    path.write_text(yaml.safe_dump(cfg))
    rc, out = snakemake_dry("parametric", "--config", f"parametric_config={path}", f"results={tmp_path / 'res'}")
    assert rc == 0, out
    c = job_counts(out)
    assert c["scene_run"] == n and c.get("parametric_build") == 1
    # without force: only the runs without a committed record of the current key (a record
    # made by other code is rerun: its key names the code, pipeline.record_keys.code_fingerprint)
    rc, out = snakemake_dry("parametric", "--config", "results=/tmp/_param_dag_unused")
    assert rc == 0, out
    kept = [f for f in (ROOT / "data" / "obstacles" / "runs").glob("*.json")
            if f"runs/{f.stem}/provenance.json" not in out]
    assert job_counts(out).get("scene_run", 0) + len(kept) == n


def test_a_batch_is_the_selected_studies_alpha_c_and_Fr(tmp_path):
    cfg = _config()
    cfg["parametric"]["publish"] = str(tmp_path / "pub")          # no committed record here
    path = tmp_path / "parametric.yaml"
    path.write_text(yaml.safe_dump(cfg))
    rc, out = snakemake_dry("parametric_batch", "--config", f"parametric_config={path}", f"results={tmp_path / 'res'}",
                   'parametric_select={"studies": ["wedge"], "alpha_c": [1.0]}')
    assert rc == 0, out
    # 12 wedge-study obstacles x 3 seeds, and the 6 of them across Fr (2.5, 7.2) x 3 seeds
    assert job_counts(out)["scene_run"] == 12 * 3 + 6 * 2 * 3
    assert "param_cannon_wedge30_mu36_a1_Fr4p8_s2" in out and "param_cannon_wedge30_mu36_a1_Fr7p2_s2" in out
    assert "_a0_" not in out
    # the ratios across Fr alone: 16 obstacles x Fr 2.5, 7.2 x alpha_c 0, 1 x 3 seeds
    rc, out = snakemake_dry("parametric_batch", "--config", f"parametric_config={path}", f"results={tmp_path / 'res'}",
                   'parametric_select={"Fr": [2.5, 7.2]}')
    assert rc == 0, out
    assert job_counts(out)["scene_run"] == 16 * 2 * 2 * 3 and "_Fr4p8_" not in out
    rc, out = snakemake_dry("parametric_batch", "--config", f"parametric_config={path}", f"results={tmp_path / 'res'}",
                   'parametric_select={"studies": ["widht"]}')
    assert rc != 0 and "parametric_select.studies: ['widht'] not in" in out


def test_a_committed_record_of_the_current_key_is_not_run_again(tmp_path):
    cfg = _config()
    cfg["parametric"]["publish"] = str(tmp_path / "pub")
    cfg["parametric"]["studies"] = [st for st in cfg["parametric"]["studies"] if st["name"] == "arc"]
    cfg["parametric"].pop("across_Fr")           # the key rule alone (the across-Fr runs: above)
    path = tmp_path / "parametric.yaml"
    path.write_text(yaml.safe_dump(cfg))
    one = dict(cfg, sweep=dict(cfg["sweep"], obstacles=cfg["parametric"]["studies"][0]["obstacles"]))
    samples, runs = sweep.expand(one)
    rid = "cannon_arc05_a0p5_Fr4p8_s3"
    key = R.record_key(runs[rid], samples[runs[rid]["sample"]], cfg["reduction"]["postproc"])
    rec = tmp_path / "pub" / "obstacles" / "runs"
    rec.mkdir(parents=True)
    (rec / f"param_{rid}.json").write_text(json.dumps({"run": f"param_{rid}", "key": key}))
    args = ("parametric", "--config", f"parametric_config={path}", f"results={tmp_path / 'res'}")
    rc, out = snakemake_dry(*args)
    assert rc == 0, out
    assert job_counts(out)["scene_run"] == 5 * 9 - 1
    assert f"runs/param_{rid}/provenance.json" not in out
    rc, out = snakemake_dry(*args, "parametric_force=true")
    assert job_counts(out)["scene_run"] == 5 * 9


def test_an_across_Fr_obstacle_must_be_a_studies_one(tmp_path):
    cfg = _config()
    cfg["parametric"]["publish"] = str(tmp_path / "pub")
    cfg["parametric"]["across_Fr"]["obstacles"] = ["r44", "wedge45"]
    path = tmp_path / "parametric.yaml"
    path.write_text(yaml.safe_dump(cfg))
    rc, out = snakemake_dry("parametric", "--config", f"parametric_config={path}", f"results={tmp_path / 'res'}")
    assert rc != 0 and "parametric.across_Fr.obstacles ['wedge45'] are in no study" in out


def test_one_name_one_obstacle_across_studies():
    studies = [{"name": "a", "obstacles": [{"name": "x", "width": 0.04}]},
               {"name": "b", "obstacles": [{"name": "x", "width": 0.05}]}]
    with pytest.raises(ValueError, match="obstacle 'x' is given as .* and, in study 'b'"):
        study_members(studies)


def test_an_obstacle_s_own_friction_sets_the_grain_obstacle_pair_only():
    cfg = {"sweep": {"Fr": [4.8], "alpha_c": [0.0], "seeds": [1],
                     "obstacles": [{"name": "w", "shape": "wedge", "width": 0.04, "height": 0.04,
                                    "apex_deg": 60, "friction_deg": 36}, {"name": "r44", "screen": "r44"}]}}
    _, runs = sweep.expand(cfg)
    w, r = runs["cannon_w_a0_Fr4p8_s1"]["overrides"], runs["cannon_r44_a0_Fr4p8_s1"]["overrides"]
    assert w["materials"]["pairs"]["grain-obstacle"] == {"friction_deg": 36.0}
    assert "friction_deg" not in w["obstacle"]
    assert "materials" not in r or "grain-obstacle" not in r["materials"].get("pairs", {})
    assert param_check.config_problems(cfg) == []
    # out of range: refused by the scenes' own check, naming the pair
    bad = dict(cfg, sweep=dict(cfg["sweep"], obstacles=[dict(cfg["sweep"]["obstacles"][0], friction_deg=95)]))
    with pytest.raises(ConfigError, match="friction_deg"):
        param_check.check_sweep(bad, *sweep.expand(bad), "test")


def _record(obst, alpha, seed, cd, width=0.04, height=0.04, shape="flat", V=None, ext=None, F=None, **geom):
    S_o = width * min(height, 0.04)
    return {"run": f"param_cannon_{obst}_a{alpha:g}_Fr4p8_s{seed}", "key": "k", "method": "cannon",
            "obstacle": obst, "alpha_c": alpha, "seed": seed, "Fr": 4.8, "Cd": cd,
            "F_palier_N": F if F is not None else cd * S_o * 0.5 * 2500 * 0.5 * 9.0,
            "S_o_m2": S_o, "area_rule": "S_o = l_o * min(h_o, h_e)", "wall_time_s": 40.0, "commit": "abc",
            "plugin_version": "0.1.1", "liggghts_version": "3.8.0", "deck_sha256": f"h{obst}{seed}",
            "overrides": {}, "obstacle_geometry": {"shape": shape, "width": width, "height": height,
                                                   "mesh_extent_m": {"x": 0.01, "y": height, "z": width}, **geom},
            "force_components": {"mean_fn_N": 10.0, "mean_ft_N": 1.0}, "domain": {
                "V_zm_m3": V, "l_zm_m": 0.02, "dead_zone_height_m": 0.03, "dead_zone_extent_m": ext,
                "D_c_influence_m": 0.1, "Z": 1.0}}


def test_table_means_and_seed_sd_and_the_width_correction():
    recs = [_record("r44", 0.0, s, cd) for s, cd in ((1, 1.7), (2, 1.8), (3, 1.9))]
    runs = S.runs_frame(recs, 0.04, R_M)
    t = S.obstacle_table(runs, {"r44": ["screens", "width"]})
    assert list(t.columns) == list(S.TABLE_COLUMNS)
    (row,) = t.to_dict("records")
    assert row["Cd"] == pytest.approx(1.8) and row["Cd_sd"] == pytest.approx(0.1)
    assert row["Cd_wc"] == pytest.approx(1.8 * 0.04 / (0.04 + 2 * R_M))
    assert row["studies"] == "screens;width" and row["n_seeds"] == 3
    assert row["h_o_over_h_e"] == pytest.approx(1.0) and row["friction_deg"] == 18.0
    assert row["pressure_Pa"] == pytest.approx(row["F_palier_N"] / 0.0016)
    assert row["wall_time_s"] == 120.0 and row["runs"].count(";") == 2


def test_screens_against_the_lab_are_ratios_to_r44():
    lab = pd.read_csv(REF / "experiments_force.csv")
    recs = [_record("r44", 0.0, 1, 2.0), _record("r33", 0.0, 1, 2.2, width=0.03, height=0.03)]
    t = S.obstacle_table(S.runs_frame(recs, 0.04, R_M), {})
    cmp = S.screens_vs_experiments(t, lab).set_index("screen")
    assert cmp.loc["r44", "Cd_over_r44"] == pytest.approx(1.0)
    assert cmp.loc["r33", "Cd_over_r44"] == pytest.approx(1.1)
    assert cmp.loc["r33", "lab_Cd_over_r44"] == pytest.approx(3.395 / 3.358)
    assert cmp.loc["r33", "ratio_diff"] == pytest.approx(1.1 / (3.395 / 3.358) - 1)


def test_width_scaling_recovers_a_known_power_law():
    rng = np.random.default_rng(1)
    recs = []
    for w in (0.02, 0.04, 0.06, 0.08, 0.10):
        for s in (1, 2, 3):
            noise = math.exp(rng.normal(0, 0.01))
            recs.append(_record(f"w{w}", 0.0, s, 1.8, width=w, V=3e-3 * w ** 2 * noise, ext=0.6 * w * noise,
                                F=400.0 * w ** 0.7 * noise))
    runs = S.runs_frame(recs, 0.04, R_M)
    ws = S.width_scaling(runs, sorted(runs["obstacle"].unique())).set_index("quantity")
    assert ws.loc["V_zm_m3", "p"] == pytest.approx(2.0, abs=0.05)
    assert ws.loc["dead_zone_extent_m", "p"] == pytest.approx(1.0, abs=0.05)
    assert ws.loc["pressure_Pa", "p"] == pytest.approx(0.7 - 1.0, abs=0.05)       # F / (l_o h)
    assert ws.loc["V_zm_m3", "p_lo"] < 2.0 < ws.loc["V_zm_m3", "p_hi"]
    assert ws.loc["V_zm_m3", "n"] == 15


def test_build_writes_the_table_plots_and_summary(tmp_path):
    cfg = _config()
    recs = []
    for st in cfg["parametric"]["studies"]:
        for o in st["obstacles"]:
            for a in (0.0, 1.0):
                geom = {k: o.get(k) for k in ("apex_deg", "curvature") if o.get(k) is not None}
                w, h = (o.get("width", 0.04), o.get("height", 0.04))
                recs.append(_record(o["name"], a, 1, 1.8 + a, width=w, height=h,
                                    shape=o.get("shape", "flat"), V=1e-5, ext=0.03, **geom))
    paths = []
    for r in {r["run"]: r for r in recs}.values():
        p = tmp_path / "rec" / f"{r['run']}.json"
        p.parent.mkdir(exist_ok=True)
        p.write_text(json.dumps(r))
        paths.append(str(p))
    cfgp = tmp_path / "parametric.yaml"
    cfgp.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "pub"
    assert load_script("parametric").main(["build", str(out), *paths, "--config", str(cfgp),
                                           "--experiments", str(REF / "experiments_force.csv")]) == 0
    table = pd.read_csv(out / "cd_obstacles.csv")
    assert len(table) == 30 * 2 and table["Cd"].notna().all()
    for st in cfg["parametric"]["studies"]:
        assert (out / "obstacles" / f"cd_{st['name']}.png").stat().st_size > 10_000
    text = (out / "obstacles" / "summary.md").read_text()
    assert "Not yet computed" not in text and "## The screens against the experiments" in text
    assert (out / "obstacles" / "domain_vs_width.png").exists()


def _studies_table(tmp_path):
    recs = []
    for a, cd_r, cd_w in ((0.0, 1.8, 1.2), (0.5, 2.1, 1.5), (1.0, 3.0, 2.4)):
        for s, e in ((1, -0.02), (2, 0.0), (3, 0.02)):
            recs.append(_record("r44", a, s, cd_r * (1 + e)))
            recs.append(_record("wedge60_mu0", a, s, cd_w * (1 - e), shape="wedge", apex_deg=60.0))
            recs.append(_record("c4", a, s, cd_r * (1 + e), shape="disc"))
    t = S.obstacle_table(S.runs_frame(recs, 0.04, R_M), {})
    path = tmp_path / "cd_obstacles.csv"
    t.to_csv(path, index=False)
    return t, path


def test_another_obstacle_s_cd_is_the_atlas_times_its_shape_ratio(tmp_path):
    from postproc.atlas import OutOfDomain, predict, predict_obstacle
    fits = pd.read_csv(ROOT / "data" / "cd_atlas_fits.csv")
    table, _ = _studies_table(tmp_path)
    ref = predict(fits, 4.8, 0.0, "r44")
    p = predict_obstacle(fits, table, 4.8, 0.0, "wedge60_mu0")
    assert p["shape_ratio"] == pytest.approx(1.2 / 1.8, rel=1e-9)
    assert p["Cd"] == pytest.approx(ref["Cd"] * 1.2 / 1.8)
    assert p["lo"] < p["Cd"] * ref["lo"] / ref["Cd"] and p["hi"] > p["Cd"] * ref["hi"] / ref["Cd"]
    assert p["Fr_assumption"] is None and p["geometry"]["shape"] == "wedge"
    # between computed alpha_c: ln ratio linear
    q = predict_obstacle(fits, table, 4.8, 0.25, "wedge60_mu0")
    assert q["shape_ratio"] == pytest.approx(math.sqrt((1.2 / 1.8) * (1.5 / 2.1)), rel=1e-9)
    # another Fr than measured: the nearest measured ratio, said so, and the Fr flagged outside (cd refuses it)
    o = predict_obstacle(fits, table, 3.0, 0.0, "wedge60_mu0")
    assert "measured at Fr 4.8 only" in o["Fr_assumption"] and o["shape_ratio"] == pytest.approx(1.2 / 1.8)
    assert o["ratio_outside"] == {"number": "Fr_ratio", "value": 3.0, "lo": 4.8, "hi": 4.8, "factor": 3.0 / 4.8}
    with pytest.raises(OutOfDomain, match=r"'wedge45' is in neither .* \(computed: c4, r44, wedge60_mu0\)"):
        predict_obstacle(fits, table, 4.8, 0.0, "wedge45")
    with pytest.raises(OutOfDomain, match="alpha_c = 1.5 is outside"):
        predict_obstacle(fits, table, 4.8, 1.5, "wedge60_mu0")


def test_cd_command_takes_a_studies_obstacle_and_its_own_area(tmp_path, capsys):
    from postproc.cli import main
    _, path = _studies_table(tmp_path)
    args = ["cd", "--Fr", "4.8", "--alpha-c", "0", "--obstacles", str(path), "--json"]
    assert main([*args, "--obstacle", "c4", "--h", "0.04", "--U", "3.0", "--phi", "0.5"]) == 0
    out = json.loads(capsys.readouterr().out)
    from postproc.dimensionless import disc_area_below_m2
    assert out["S_o_m2"] == pytest.approx(disc_area_below_m2(0.04, 0.04))
    assert out["F_N"] == pytest.approx(0.5 * 2500 * 0.5 * 9.0 * out["S_o_m2"] * out["Cd"])
    assert main([*args, "--obstacle", "nope"]) == 2
    assert "neither the atlas nor the parametric studies" in capsys.readouterr().err


def test_cd_command_model_band_for_a_studies_obstacle(tmp_path, capsys):
    """--model-band on a studies' obstacle: r44's band, said to apply to any obstacle."""
    from postproc.atlas import predict_obstacle
    from postproc.cli import main
    table, path = _studies_table(tmp_path)
    choices = tmp_path / "cohesive_choices.csv"
    pd.DataFrame([choice_row(c, "cannon", 4.8, a, r)
                  for c, a, r in (("tangential_k1", 0.5, 0.06), ("rolling", 0.5, -0.09),
                                  ("tangential_k1", 1.0, 0.04))]).to_csv(choices, index=False)
    assert main(["cd", "--Fr", "4.8", "--alpha-c", "0.5", "--obstacle", "wedge60_mu0",
                 "--obstacles", str(path), "--choices", str(choices), "--model-band", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    p = predict_obstacle(pd.read_csv(ROOT / "data" / "cd_atlas_fits.csv"), table, 4.8, 0.5, "wedge60_mu0",
                         points=pd.read_csv(ROOT / "data" / "cd_atlas.csv"))
    assert out["model_band_rel"] == pytest.approx(0.09) and out["model_band_choice"] == "rolling"
    assert "any obstacle (here wedge60_mu0)" in out["model_band_rule"]
    assert out["hi"] == pytest.approx(p["hi"] * 1.09, rel=1e-12)
    assert out["lo"] == pytest.approx(p["lo"] / 1.09, rel=1e-12)


def _ratio_table(frs=(2.5, 4.8, 7.2)):
    """r44 and wedge60_mu0 at several Fr: the wedge's ratio 0.5 (Fr / 4.8)^0.3 x (1 + alpha_c)."""
    rows = []
    for fr in frs:
        for a in (0.0, 1.0):
            for name, cd in (("r44", 2.0 * (fr / 4.8) ** -0.6 * (1 + a)),
                             ("wedge60_mu0", 2.0 * (fr / 4.8) ** -0.6 * 0.5 * (fr / 4.8) ** 0.3 * (1 + a) ** 2)):
                rows.append({"obstacle": name, "studies": "wedge", "alpha_c": a, "Fr": fr, "n_seeds": 3,
                             "shape": "flat" if name == "r44" else "wedge", "width_m": 0.04, "height_m": 0.04,
                             "Cd": cd, "Cd_sd": 0.02 * cd, "area_rule": "S_o = l_o * min(h_o, h_e)"})
    return pd.DataFrame(rows)


def test_the_shape_ratio_across_Fr():
    from postproc.atlas import shape_ratio
    from postproc.atlas.obstacles import ratio_fr_check
    t = _ratio_table()
    truth = lambda fr, a: 0.5 * (fr / 4.8) ** 0.3 * (1 + a)                  # noqa: E731
    for fr in (2.5, 4.8, 7.2):                                              # measured: that one, no rule error
        r = shape_ratio(t, "wedge60_mu0", 1.0, Fr=fr)
        assert r["ratio"] == pytest.approx(truth(fr, 1.0)) and r["outside"] is None
        assert r["sd_ln"] == pytest.approx(math.sqrt(2 * 0.02 ** 2 / 3))
    # between measured Fr: ln ratio linear in ln Fr (exact on this power law), the rule's
    # left-one-out error (0 here: a power law) in quadrature
    assert ratio_fr_check(t)["ln_err"].abs().max() < 1e-12
    r = shape_ratio(t, "wedge60_mu0", 0.5, Fr=3.5)
    assert r["ratio"] == pytest.approx(math.sqrt(truth(3.5, 0.0) * truth(3.5, 1.0)), rel=1e-9)
    assert "between the measured Fr 2.5 and 4.8" in r["text"] and r["outside"] is None
    # outside: the nearest measured one, flagged
    r = shape_ratio(t, "wedge60_mu0", 0.0, Fr=1.0)
    assert r["outside"] == (2.5, 7.2) and r["Fr_measured"] == 2.5 and r["ratio"] == pytest.approx(truth(2.5, 0.0))
    # a ratio that is not a power law of Fr: its left-one-out error enters between the measured Fr
    bent = t.copy()
    m = (bent["obstacle"] == "wedge60_mu0") & (bent["Fr"] == 4.8)
    bent.loc[m, ["Cd", "Cd_sd"]] *= 1.1
    sd = float(np.sqrt(np.mean(ratio_fr_check(bent)["ln_err"] ** 2)))
    assert sd > 0.05
    u = math.log(3.5 / 2.5) / math.log(4.8 / 2.5)
    r = shape_ratio(bent, "wedge60_mu0", 0.0, Fr=3.5)
    assert r["sd_ln"] ** 2 == pytest.approx(2 * 0.02 ** 2 / 3 + (sd * 4 * u * (1 - u)) ** 2, rel=1e-9)


def test_an_alpha_c_measured_at_one_fr_only_is_bridged_by_its_neighbours_with_their_rule_error():
    """alpha_c 0.5 measured at Fr 4.8 only, 0 and 1 at 2.5, 4.8 and 7.2 (the studies' layout):
    at Fr 3.5 the ratio at alpha_c 0.25, 0.5 or 0.8 is ln-linear between alpha_c 0 and 1, with
    that rule's left-one-out error (alpha_c 0.5 from 0 and 1 at Fr 4.8) x 4w(1 - w) added,
    plus the measured 0.5's offset from that rule tapered in Fr; at Fr 4.8 alpha_c 0.5 is
    its own measured ratio, and the answer is continuous across."""
    from postproc.atlas import shape_ratio
    from postproc.atlas.obstacles import ratio_alpha_check
    t = _ratio_table()
    half = t[(t["Fr"] == 4.8) & (t["alpha_c"] == 0.0)].copy()
    half["alpha_c"] = 0.5
    bump = 1.08                                          # the 0.5 ratio off the ln-linear rule by 8 %
    half.loc[half["obstacle"] == "wedge60_mu0", "Cd"] *= 1.5 ** 2 * bump      # truth (1 + a)^2 over r44's (1 + a)
    half.loc[half["obstacle"] == "r44", "Cd"] *= 1.5
    half["Cd_sd"] = 0.02 * half["Cd"]
    t = pd.concat([t, half], ignore_index=True)
    check = ratio_alpha_check(t)
    assert len(check) == 1 and check["Fr"].iloc[0] == 4.8 and check["alpha_c"].iloc[0] == 0.5
    y0, y1 = math.log(0.5), math.log(0.5 * 2)            # ln ratio at Fr 4.8, alpha_c 0 and 1
    sd_alpha = abs(0.5 * (y0 + y1) - math.log(0.5 * 1.5 * bump))
    assert check["ln_err"].abs().iloc[0] == pytest.approx(sd_alpha, rel=1e-9)
    r = shape_ratio(t, "wedge60_mu0", 0.5, Fr=4.8)       # measured: itself
    assert r["ratio"] == pytest.approx(0.5 * 1.5 * bump) and r["alpha_nodes"] == [0.5]
    truth = lambda fr, a: 0.5 * (fr / 4.8) ** 0.3 * (1 + a)                  # noqa: E731
    # the measured 0.5's offset from the bridge (+sd_alpha in ln) still counts at Fr 3.5, by the
    # taper v: 1 at Fr 4.8, linear in ln Fr to 0 at Fr 2.5 (alpha_c 0 and 1's next measured Fr)
    v = 1 - math.log(4.8 / 3.5) / math.log(4.8 / 2.5)
    sd_m = math.sqrt(2 * 0.02 ** 2 / 3)                   # every node's sd in ln ratio
    for a in (0.25, 0.5, 0.8):
        r = shape_ratio(t, "wedge60_mu0", a, Fr=3.5)
        assert r["outside"] is None and r["alpha_nodes"] == [0.0, 1.0]
        hat = 1 - abs(a - 0.5) / 0.5
        bridge = truth(3.5, 0.0) ** (1 - a) * truth(3.5, 1.0) ** a
        assert r["ratio"] == pytest.approx(bridge * math.exp(hat * v * sd_alpha), rel=1e-9)
        assert "alpha_c 0.5 was not measured at this Fr" in r["text"] and f"weight {v:.3g} at this Fr" in r["text"]
        base = shape_ratio(t[t["alpha_c"] != 0.5], "wedge60_mu0", a, Fr=3.5)
        assert r["sd_ln"] ** 2 == pytest.approx(
            (1 - v) * (base["sd_ln"] ** 2 + (sd_alpha * 4 * a * (1 - a)) ** 2) + v * sd_m ** 2, rel=1e-9)
    # continuous in Fr about the measured 0.5, where the rule changes, and in alpha_c
    for a in (0.0, 0.3, 0.5, 0.7):
        at, near = shape_ratio(t, "wedge60_mu0", a, Fr=4.8), shape_ratio(t, "wedge60_mu0", a, Fr=4.8 * (1 + 1e-7))
        assert near["ratio"] == pytest.approx(at["ratio"], rel=1e-6)
        assert near["sd_ln"] == pytest.approx(at["sd_ln"], rel=1e-3)
    for fr in (3.5, 4.8 * (1 + 1e-7)):
        at, near = shape_ratio(t, "wedge60_mu0", 0.5, Fr=fr), shape_ratio(t, "wedge60_mu0", 0.5 + 1e-7, Fr=fr)
        assert near["ratio"] == pytest.approx(at["ratio"], rel=1e-6)
    # at Fr 2.5 the offset no longer counts: the bridge alone
    r = shape_ratio(t, "wedge60_mu0", 0.5, Fr=2.5)
    assert r["ratio"] == pytest.approx(math.sqrt(truth(2.5, 0.0) * truth(2.5, 1.0)), rel=1e-9)
    # beyond the Fr alpha_c 0 and 1 were measured at: still the nearest, flagged outside
    assert shape_ratio(t, "wedge60_mu0", 0.5, Fr=9.0)["outside"] == (4.8, 4.8)


def test_cd_refuses_a_shape_ratio_outside_its_measured_Fr(tmp_path, capsys):
    from postproc.cli import main
    path = tmp_path / "cd_obstacles.csv"
    _ratio_table().to_csv(path, index=False)
    base = ["cd", "--alpha-c", "0", "--obstacle", "wedge60_mu0", "--obstacles", str(path), "--json"]
    assert main([*base, "--Fr", "3.5"]) == 0                                # between measured Fr: answered
    assert json.loads(capsys.readouterr().out)["ratio_outside"] is None
    assert main([*base, "--Fr", "9.4"]) == 2
    err = capsys.readouterr().err
    assert "Fr_ratio = 9.4" in err and "outside the computed 2.5 .. 7.2" in err
    assert main([*base, "--Fr", "1.0"]) == 2                                # the slow drag's Fr: no ratio measured
    capsys.readouterr()
    assert main([*base, "--Fr", "9.4", "--extrapolate"]) == 0
    assert "EXTRAPOLATED" in json.loads(capsys.readouterr().out)["extrapolated"]
