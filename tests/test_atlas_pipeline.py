"""The atlas pipeline: run records and their keys, the skip of a committed run,
the trim and cost tables, the build from records, and the committed atlas."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import job_counts, snakemake_dry
from pipeline import sweep
from postproc import atlas as A
from pipeline import atlas_runs as R

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data"




def _small_atlas_config(tmp_path):
    """config/atlas.yaml cut to 2 Fr per method, 2 alpha_c, 2 seeds, published in tmp_path."""
    cfg = yaml.safe_load((ROOT / "config" / "atlas.yaml").read_text())
    cfg["sweep"]["Fr_by_method"] = {"slow_drag": [0.6, 1.6], "cannon": [2.5, 7.2]}
    cfg["sweep"]["alpha_c"] = [0.0, 1.0]
    cfg["sweep"]["seeds"] = [1, 2]
    for e in cfg["sweep"].get("by_alpha_c", []):          # the cohesive slow drag's own bed
        e["alpha_c"] = [a for a in e["alpha_c"] if a in cfg["sweep"]["alpha_c"]]
    cfg["atlas"]["publish"] = str(tmp_path / "pub")
    cfg["atlas"]["reference_size"]["check"]["seeds"] = [1, 2]
    path = tmp_path / "atlas.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return cfg, path


def _record(run, method, alpha, fr, seed, cd, wall=10.0, sample="s"):
    return {"run": run, "key": "k", "method": method, "obstacle": "r44", "alpha_c": alpha, "seed": seed,
            "Fr": fr, "Cd": cd, "Cd_block_sem": 0.01 * cd, "wall_time_s": wall, "sample": sample,
            "sample_wall_time_s": 30.0, "commit": "abc"}


# ---------------------------------------------------------------- records, keys


def test_record_key_changes_with_what_the_result_depends_on():
    cfg = yaml.safe_load((ROOT / "config" / "atlas.yaml").read_text())
    samples, runs = sweep.expand(cfg)
    rid = "slow_drag_r44_a0_Fr0p6_s1"
    run, sample = runs[rid], samples[runs[rid]["sample"]]
    red = cfg["reduction"]["postproc"]
    k = R.record_key(run, sample, red)
    assert k == R.record_key(json.loads(json.dumps(run)), sample, dict(red))      # stable
    assert len(k) == 16
    other = dict(run, overrides=sweep.deep_merge(run["overrides"], {"time_step_fraction": 0.3}))
    assert R.record_key(other, sample, red) != k
    assert R.record_key(run, {"overrides": {**sample["overrides"], "seed": 9}}, red) != k
    assert R.record_key(run, sample, {**red, "dt_s": 0.05}) != k
    assert R.record_key(run, sample, red, code=R.code_fingerprint("slow_drag")) == k
    assert R.record_key(run, sample, red, code="0" * 16) != k


def test_the_code_fingerprint_changes_with_the_plugin_templates_defaults_and_reduction(tmp_path, monkeypatch):
    """A record made by other code (the plugin's source, its scene's or the deposit's
    template, the shared template, the scenes' defaults, the reduction's version) has
    another key: it is rerun. Another scene's template or defaults file, or a new one, leaves it."""
    from pipeline import record_keys as K
    code = ("contact_models/normal_model_walton.h", "contact_models/walton_plugin.cpp", "contact_models/VERSION",
            "decks/templates/cannon.j2", "decks/templates/deposit.j2", "decks/templates/scene_common.j2",
            "decks/defaults.yaml")
    for rel in code + ("decks/templates/slow_drag.j2",):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_bytes((ROOT / rel).read_bytes())
    (tmp_path / "contact_models" / "notes.txt").write_text("not code")

    def fp(scene="cannon"):
        K._FINGERPRINTS.clear()
        return K.code_fingerprint(scene, tmp_path)
    k0 = fp()
    assert len(k0) == 16 and k0 != K.code_fingerprint("cannon")      # fewer files than the checkout's
    assert fp("slow_drag") != k0
    seen = {k0}
    for rel in code:
        f = tmp_path / rel
        f.write_bytes(f.read_bytes() + b"\n")
        seen.add(fp())
    assert len(seen) == len(code) + 1                                 # each edit a new fingerprint
    before, before_sd = fp(), fp("slow_drag")
    (tmp_path / "contact_models" / "notes.txt").write_text("still not code")
    (tmp_path / "decks" / "templates" / "shear_box.j2").write_text("a new scene")
    (tmp_path / "decks" / "templates" / "slow_drag.j2").write_text("another scene's template")
    (tmp_path / "decks" / "scene_defaults").mkdir()
    (tmp_path / "decks" / "scene_defaults" / "shear_box.yaml").write_text("shear_box: {}\n")
    assert fp() == before                                             # not the cannon's code: no change
    assert fp("slow_drag") != before_sd
    sb = fp("shear_box")
    (tmp_path / "decks" / "scene_defaults" / "shear_box.yaml").write_text("shear_box: {a: 1}\n")
    assert fp("shear_box") != sb and fp() == before                   # a scene's own defaults file is its code
    monkeypatch.setattr(K, "REDUCTION_VERSION", K.REDUCTION_VERSION + 1)
    assert fp() != before
    K._FINGERPRINTS.clear()
    with pytest.raises(FileNotFoundError, match="not a checkout"):
        K.code_fingerprint("cannon", tmp_path / "nothing")
    with pytest.raises(ValueError, match="not a scene name"):
        K.code_fingerprint("../x", tmp_path)


def test_a_record_is_never_made_over_a_run_of_other_code():
    """A run folder kept across a change of the plugin, a template or the scenes'
    defaults: its record would name today's key over older numbers; refused, naming
    the run (and its deposit), unless the run says it was made by today's code."""
    summary = {"Cd": 2.0, "provenance": {"code_fingerprint": "0" * 16}}
    spec = {"run": "atlas_x", "scene": "cannon", "obstacle": "r44", "alpha_c": 0.0, "seed": 1, "Fr": 4.8,
            "sample": "atlas_s", "overrides": {}}
    from pipeline.record_keys import StaleRunError
    with pytest.raises(StaleRunError, match=r"run atlas_x was made by other code \(fingerprint 0{16}"):
        R.run_record(summary, "atlas_x", spec, "k", {}, "c")
    summary["provenance"] = {}
    with pytest.raises(ValueError, match="run atlas_x keeps no code fingerprint.*--forcerun scene_run"):
        R.run_record(summary, "atlas_x", spec, "k", {}, "c")
    summary["provenance"] = {"code_fingerprint": R.code_fingerprint("cannon")}
    assert R.run_record(summary, "atlas_x", spec, "k", {}, "c")["code_fingerprint"] == R.code_fingerprint("cannon")
    with pytest.raises(ValueError, match="the deposit atlas_s of run atlas_x was made by other code"):
        R.run_record(summary, "atlas_x", spec, "k", {"code_fingerprint": R.code_fingerprint("cannon")}, "c")


def test_run_record_from_a_summary(tmp_path):
    summary = {"Cd": 2.0, "Cd_rel_sem": 0.02, "F_palier_N": 10.0, "F_palier_sem_N": 0.2, "h_m": 0.04,
               "U_m_s": 3.0, "Phi": 0.5, "measured": {"Fr": 4.7, "Cd": 2.1},
               "reference_area": {"S_o_m2": 0.0016, "formula": "S_o = l_o * min(h_o, h_e)",
                                  "width_correction": False},
               "config": {"l_o": 0.04, "h_o": 0.04, "rho": 2500.0}, "plateau": {"t_start_s": 0.1},
               "provenance": {"deck_sha256": "ab" * 32, "liggghts_version": "3.8.0", "plugin_version": "0.1.0",
                              "ranks": 2, "wall_time_s": 12.5, "steps": 1000,
                              "code_fingerprint": R.code_fingerprint("cannon")}}
    spec = {"run": "atlas_x", "scene": "cannon", "obstacle": "r44", "alpha_c": 0.5, "seed": 2, "Fr": 4.8,
            "sample": "atlas_s", "overrides": {"a": 1}}
    sprov = {"wall_time_s": 40.0, "code_fingerprint": R.code_fingerprint("deposit")}
    rec = R.run_record(summary, "atlas_x", spec, "0123456789abcdef", sprov, "deadbeef")
    assert rec["Cd_block_sem"] == pytest.approx(0.04)
    assert (rec["method"], rec["Fr"], rec["Fr_measured"], rec["seed"]) == ("cannon", 4.8, 4.7, 2)
    assert rec["obstacle_width_m"] == 0.04 and rec["rho_kg_m3"] == 2500.0
    assert rec["sample_wall_time_s"] == 40.0 and rec["commit"] == "deadbeef"
    # the record is what the atlas reads
    frame = A.runs_frame([rec])
    assert frame.loc[0, "Cd"] == 2.0 and frame.loc[0, "area_rule"] == "S_o = l_o * min(h_o, h_e)"
    p = tmp_path / "r.json"
    p.write_text(json.dumps(rec))
    assert R.committed_key(p) == "0123456789abcdef"
    p.write_text('{"key": "trunc')
    assert R.committed_key(p) is None                  # a truncated record is redone
    assert R.committed_key(tmp_path / "none.json") is None
    with pytest.raises(ValueError, match="r.json: not a readable run record"):
        R.load_records([p])


# ---------------------------------------------------------------- trims, cost


def test_trim_table_compares_seed_means_and_judges_the_tolerance():
    recs, pairs = [], []
    for seed, (ca, cr) in enumerate([(10.0, 10.4), (10.2, 10.6), (9.8, 10.2)], start=1):
        a, r = f"atlas_p{seed}", f"atlasref_p{seed}"
        recs += [_record(a, "slow_drag", 0.0, 0.6, seed, ca, wall=10.0),
                 _record(r, "slow_drag", 0.0, 0.6, seed, cr, wall=50.0)]
        pairs.append((a, r))
    recs += [_record("atlas_q1", "cannon", 1.0, 2.5, 1, 3.0), _record("atlasref_q1", "cannon", 1.0, 2.5, 1, 3.3),
             _record("atlas_q2", "cannon", 1.0, 2.5, 2, 3.1), _record("atlasref_q2", "cannon", 1.0, 2.5, 2, 3.3)]
    pairs += [("atlas_q1", "atlasref_q1"), ("atlas_q2", "atlasref_q2")]
    t = R.trim_table(recs, pairs, 0.05).set_index("method")
    sd = t.loc["slow_drag"]
    assert sd["n_seeds"] == 3
    assert sd["rel_diff"] == pytest.approx(10.0 / 10.4 - 1)
    assert sd["Cd_atlas_sd"] == pytest.approx(0.2) and sd["speedup"] == pytest.approx(5.0)
    assert sd["rel_noise"] == pytest.approx(math.hypot(0.2 / math.sqrt(3), 0.2 / math.sqrt(3)) / 10.4)
    assert bool(sd["within"])                            # -3.8 %
    assert not bool(t.loc["cannon", "within"])           # -7.6 %
    with pytest.raises(ValueError, match="no record for atlasref_zz"):
        R.trim_table(recs, [("atlas_q1", "atlasref_zz")], 0.05)


def test_cost_table_counts_each_deposit_once():
    recs = [_record(f"atlas_{i}", "cannon", 0.0, fr, 1, 2.0, wall=10.0, sample="c1")
            for i, fr in enumerate([2.5, 4.8])]
    recs += [_record("atlas_s", "slow_drag", 0.0, 0.6, 1, 9.0, wall=30.0, sample="s1")]
    t = R.cost_table(recs).set_index("method")
    assert t.loc["cannon", "run_wall_s"] == 20.0 and t.loc["cannon", "deposits"] == 1
    assert t.loc["all", "run_wall_s"] == 50.0 and t.loc["all", "deposit_wall_s"] == 60.0
    assert t.loc["all", "wall_s_per_point"] == pytest.approx(110.0 / 3)
    # the check's runs on the atlas' own deposit: that deposit counted in the atlas' table only
    ref = R.cost_table([_record("atlasref_s", "slow_drag", 0.0, 0.6, 1, 9.1, wall=50.0, sample="s1")],
                       counted_samples=frozenset({"s1", "c1"})).set_index("method")
    assert ref.loc["slow_drag", "deposits"] == 0 and ref.loc["all", "deposit_wall_s"] == 0.0
    assert ref.loc["all", "run_wall_s"] == 50.0


# ---------------------------------------------------------------- the DAG


def test_atlas_dag_runs_every_point_and_the_reference_check(tmp_path):
    cfg, path = _small_atlas_config(tmp_path)
    rc, out = snakemake_dry("atlas", "--config", f"atlas_config={path}", f"results={tmp_path / 'res'}")
    assert rc == 0, out
    c = job_counts(out)
    n_atlas = 4 * 2 * 2              # (2 slow drag + 2 cannon) x 2 alpha_c x 2 seeds
    n_ref = 4 * 2 * 2                # every point is a check point here
    assert c["scene_run"] == c["atlas_record"] == n_atlas + n_ref
    # 2 seeds of: the atlas' cannon and slow drag deposits, the reference size's cannon
    # (a longer sample); the slow drag's bed is not trimmed, so its check runs on the
    # atlas' own deposits (no second identical deposit)
    assert c["sample"] == 2 * 2 + 2
    assert "samples/atlasref_slow_drag" not in out and "samples/atlasref_cannon" in out
    assert c["atlas_build"] == c["atlas_trims"] == c["atlas_summary"] == 1


def test_a_committed_record_of_the_current_key_is_not_run_again(tmp_path):
    cfg, path = _small_atlas_config(tmp_path)
    samples, runs = sweep.expand(cfg)
    rid = "cannon_r44_a1_Fr7p2_s2"
    key = R.record_key(runs[rid], samples[runs[rid]["sample"]], cfg["reduction"]["postproc"])
    rec_dir = tmp_path / "pub" / "atlas" / "runs"
    rec_dir.mkdir(parents=True)
    (rec_dir / f"atlas_{rid}.json").write_text(json.dumps({"run": f"atlas_{rid}", "key": key}))
    args = ("atlas", "--config", f"atlas_config={path}", f"results={tmp_path / 'res'}")
    rc, out = snakemake_dry(*args)
    assert rc == 0, out
    assert job_counts(out)["scene_run"] == 31
    assert f"runs/atlas_{rid}/provenance.json" not in out
    # forced: run again
    rc, out = snakemake_dry(*args, "atlas_force=true")
    assert rc == 0, out
    assert job_counts(out)["scene_run"] == 32
    # a record of another key (the run's parameters changed since) is stale
    (rec_dir / f"atlas_{rid}.json").write_text(json.dumps({"run": f"atlas_{rid}", "key": "0" * 16}))
    rc, out = snakemake_dry(*args)
    assert job_counts(out)["scene_run"] == 32


def test_a_check_point_outside_the_atlas_sweep_is_refused(tmp_path):
    cfg, path = _small_atlas_config(tmp_path)
    cfg["atlas"]["reference_size"]["check"]["Fr_by_method"]["cannon"] = [3.0]
    path.write_text(yaml.safe_dump(cfg))
    rc, out = snakemake_dry("atlas", "--config", f"atlas_config={path}")
    assert rc != 0
    assert "atlas.reference_size.check points not in the atlas sweep" in out and "cannon_r44_a0_Fr3_s1" in out


# ---------------------------------------------------------------- build


def test_build_from_records_writes_the_products(tmp_path):
    rng = np.random.default_rng(3)
    paths = []
    for alpha, a in ((0.0, 9.0), (1.0, 14.0)):
        for fr in (1.6, 2.5, 3.4, 4.4):
            for seed in (1, 2, 3):
                rid = f"atlas_cannon_a{alpha}_Fr{fr}_s{seed}"
                rec = _record(rid, "cannon", alpha, fr, seed, a * fr ** -1.2 * (1 + 0.02 * rng.standard_normal()))
                rec.update(F_palier_N=10.0, h_m=0.04, U_m_s=2.0, Phi=0.5, S_o_m2=0.0016,
                           area_rule="S_o = l_o * min(h_o, h_e)", obstacle_width_m=0.04, obstacle_height_m=0.04)
                p = tmp_path / "rec" / f"{rid}.json"
                p.parent.mkdir(exist_ok=True)
                p.write_text(json.dumps(rec))
                paths.append(str(p))
    ranges = [{"name": "cannon_1", "method": "cannon", "Fr_lo": 1.6, "Fr_hi": 4.4}]
    out = tmp_path / "pub"
    subprocess.run([sys.executable, str(ROOT / "workflow" / "scripts" / "atlas.py"), "build", str(out), *paths,
                    "--ranges", json.dumps(ranges)], check=True, cwd=ROOT)
    atlas = pd.read_csv(out / "cd_atlas.csv")
    assert len(atlas) == 8 and (atlas["n_seeds"] == 3).all()
    fits = pd.read_csv(out / "cd_atlas_fits.csv").set_index("alpha_c")
    assert fits.loc[0.0, "b"] == pytest.approx(1.2, abs=0.1) and fits.loc[1.0, "a"] == pytest.approx(14.0, rel=0.1)
    assert (out / "cd_atlas.png").stat().st_size > 1000 and (out / "cd_atlas.svg").stat().st_size > 1000
    assert (out / "atlas" / "interpolation_check.csv").exists()


# ---------------------------------------------------------------- the committed atlas


def _committed():
    if not (DATA / "cd_atlas.csv").exists():
        pytest.fail("data/cd_atlas.csv is not committed (make atlas)")
    return pd.read_csv(DATA / "cd_atlas.csv"), pd.read_csv(DATA / "cd_atlas_fits.csv")


def test_committed_atlas_has_its_columns_and_no_nan():
    atlas, fits = _committed()
    # the model-choice band's columns when built with the cohesive choices table
    # and the plateau flags (postproc.atlas.flag_short_plateaus)
    own = list(A.ATLAS_COLUMNS) + list(A.PLATEAU_FLAG_COLUMNS)
    assert list(atlas.columns) in (own, own + list(A.ATLAS_BAND_COLUMNS))
    assert list(fits.columns) == list(A.FIT_COLUMNS)
    for c in ("Cd", "Cd_sd", "Cd_sem", "Fr", "alpha_c", "n_seeds", "F_palier_N", "S_o_m2", "h_m", "U_m_s", "Phi"):
        assert atlas[c].notna().all(), c
    assert (atlas["n_seeds"] >= 3).all()
    assert set(atlas["alpha_c"]) == {0.0, 0.2, 0.5, 1.0}
    cfg = yaml.safe_load((ROOT / "config" / "atlas.yaml").read_text())
    withheld = {(r["method"], float(a)) for r in cfg["atlas"].get("withhold", []) for a in r["alpha_c"]}
    for m, frs in cfg["sweep"]["Fr_by_method"].items():
        for alpha in cfg["sweep"]["alpha_c"]:
            got = set(atlas[(atlas["method"] == m) & (atlas["alpha_c"] == alpha)]["Fr"])
            assert got == (set() if (m, alpha) in withheld else set(frs)), (m, alpha)
    # every fit of a published (method, alpha_c) exists, the withheld ones are empty
    for row in fits.itertuples():
        assert np.isfinite(row.a) == ((row.method, row.alpha_c) not in withheld), row
    listed = pd.read_csv(DATA / "atlas" / "withheld.csv")
    assert {(m, a) for m, a in zip(listed["method"], listed["alpha_c"])} == withheld
    assert listed["reason"].str.len().gt(10).all()


def test_committed_records_rebuild_the_committed_atlas():
    atlas, _ = _committed()
    recs = R.load_records(sorted((DATA / "atlas" / "runs").glob("atlas_*.json")))
    cfg = yaml.safe_load((ROOT / "config" / "atlas.yaml").read_text())
    kept, _ = R.withhold(R.atlas_frame(recs), cfg["atlas"].get("withhold", []))
    again = A.aggregate(kept)
    pd.testing.assert_frame_equal(again.reset_index(drop=True), atlas[list(A.ATLAS_COLUMNS)], check_dtype=False, rtol=1e-9)


def test_committed_atlas_dry_cannon_near_the_validation_fr():
    """The dry r44 point nearest the study's validation Fr (5.85), moved to 5.85
    along its fit, against the study's cannon validation Cd (F_palier 15.52 N
    with h 3.05 cm, U 3.2 m/s, Phi 0.5: Cd 1.988). The allowance set before the
    comparison was 15 %; the atlas gives -16.6 %. The two flows differ: the
    validation cannon injects 3.05 cm (h_o / h_e = 1.31, S_o = l_o h_e) with the
    dry stiffness, the atlas 4 cm (h_o / h_e = 1) with E_n / 10 (data/README.md,
    "Against the validation cannon"). This pins the documented difference: a
    change of the atlas beyond its seed scatter fails here."""
    atlas, fits = _committed()
    dry = atlas[(atlas["alpha_c"] == 0) & (atlas["method"] == "cannon")]
    row = dry.iloc[(dry["Fr"] - 5.85).abs().argmin()]
    cd_study = 15.52 / (0.5 * 2500 * 0.5 * 3.2 ** 2 * 0.04 * 0.0305)
    f = fits[(fits["alpha_c"] == 0) & (fits["Fr_lo"] <= row["Fr"]) & (fits["Fr_hi"] >= row["Fr"])].iloc[0]
    cd_at = row["Cd"] * (5.85 / row["Fr"]) ** (-f["b"])
    documented = -0.166
    assert cd_at / cd_study - 1 == pytest.approx(documented, abs=max(2 * row["Cd_sem"] / cd_study, 0.005))


# ---------------------------------------------------------------- the slow drag's plateau by travel


def test_slow_drag_plateau_by_travel():
    from postproc.errors import ReductionParameterError
    from postproc.run import slow_drag_plateau_option, slow_drag_plateau_window
    opt = slow_drag_plateau_option({"slow_drag_plateau": {"start_travel_m": 0.06, "end_wall_gap_m": 0.09}})
    # the 30 cm mould: face from 0.24 m to 0.09 m at 0.5 m/s; the 45 cm one: to 0.05 m
    short = {"drag": {"speed": 0.5}, "obstacle": {"x_face": 0.24, "x_face_end": 0.09}}
    long_ = {"drag": {"speed": 0.5}, "obstacle": {"x_face": 0.39, "x_face_end": 0.05}}
    assert slow_drag_plateau_window(short, opt) == pytest.approx([0.12, 0.30])
    assert slow_drag_plateau_window(long_, opt) == pytest.approx([0.12, 0.60])   # cut 9 cm from the wall
    assert slow_drag_plateau_option({}) is None
    with pytest.raises(ReductionParameterError, match="end_wall_gap_m = -1"):
        slow_drag_plateau_option({"slow_drag_plateau": {"start_travel_m": 0.06, "end_wall_gap_m": -1}})
    with pytest.raises(ReductionParameterError, match="must be {start_travel_m"):
        slow_drag_plateau_option({"slow_drag_plateau": {"start": 0.06}})
    with pytest.raises(ReductionParameterError, match="before it starts"):
        slow_drag_plateau_window({"drag": {"speed": 0.5}, "obstacle": {"x_face": 0.12, "x_face_end": 0.09}}, opt)
    # a fixed travel window: the same in both moulds
    fixed = slow_drag_plateau_option({"slow_drag_plateau": {"start_travel_m": 0.06, "end_travel_m": 0.15,
                                                            "end_wall_gap_m": 0.09}})
    assert slow_drag_plateau_window(short, fixed) == pytest.approx([0.12, 0.30])
    assert slow_drag_plateau_window(long_, fixed) == pytest.approx([0.12, 0.30])
    with pytest.raises(ReductionParameterError, match="end_travel_m = 0.2 m: the run reaches 0.09 m from the far wall after 0.15"):
        slow_drag_plateau_window(short, dict(fixed, end_travel_m=0.2))
    with pytest.raises(ReductionParameterError, match="end_travel_m = 0.05: must be above start_travel_m"):
        slow_drag_plateau_option({"slow_drag_plateau": {"start_travel_m": 0.06, "end_travel_m": 0.05,
                                                        "end_wall_gap_m": 0.09}})


def test_cd_look_up_on_the_committed_atlas(capsys):
    """The issue's example through the command line, and a refusal outside the domain."""
    from postproc.cli import main
    _committed()
    assert main(["cd", "--Fr", "3.2", "--alpha-c", "0.35", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["lo"] < out["Cd"] < out["hi"] and out["fit_range"] == "cannon_1"
    assert "between the computed 0.2 and 0.5" in out["interpolation"]
    assert main(["cd", "--Fr", "12", "--alpha-c", "0"]) == 2
    assert "0.32 <= Fr <= 11.2" in capsys.readouterr().err
    # the force of a flow, from its U, h and Phi: Fr from them
    assert main(["cd", "--alpha-c", "0", "--U", "2.5", "--h", "0.04", "--phi", "0.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["Fr"] == pytest.approx(2.5 / math.sqrt(9.81 * 0.04))
    assert out["F_N"] == pytest.approx(out["Cd"] * 0.5 * 2500 * 0.5 * 2.5 ** 2 * 0.04 * 0.04)
    # a 3 cm flow on the 4 cm obstacle: h_o / h_e 1.33, which the atlas' cannon never ran (1 only)
    assert main(["cd", "--alpha-c", "0", "--U", "2.5", "--h", "0.03", "--phi", "0.5"]) == 2
    assert "h_o_over_h_e = 1.33" in capsys.readouterr().err


def test_withhold_keeps_the_rest_and_says_why():
    frame = A.runs_frame([_record(f"r{i}", m, a, 1.0 if m == "slow_drag" else 3.0, 1, 2.0)
                          for i, (m, a) in enumerate([("slow_drag", 0.0), ("slow_drag", 1.0), ("cannon", 1.0)])])
    kept, out = R.withhold(frame, [{"method": "slow_drag", "alpha_c": [1.0], "reason": "failed check"}])
    assert list(kept["run"]) == ["r0", "r2"] and list(out["run"]) == ["r1"]
    assert list(out["reason"]) == ["failed check"]
    kept, out = R.withhold(frame, [])
    assert len(kept) == 3 and out.empty


def test_end_to_end_wall_time_is_from_time_stamps_not_a_sum():
    """Two runs that overlapped in time (2 cores): the end-to-end time is first start
    (a deposit) to last finish, not the sum of the run times; records without time
    stamps are counted apart."""
    recs = [_record("a", "cannon", 0.0, 2.5, 1, 2.0, wall=600.0),
            _record("b", "cannon", 0.0, 4.8, 1, 1.8, wall=600.0),
            _record("c", "cannon", 0.0, 7.2, 1, 1.6, wall=50.0)]
    recs[0].update(started_at="2026-12-24T03:00:00Z", finished_at="2026-12-24T03:10:00Z",
                   sample_started_at="2026-12-24T02:58:00Z")
    recs[1].update(started_at="2026-12-24T03:05:00Z", finished_at="2026-12-24T03:15:00Z")
    e = R.end_to_end(recs)
    assert e["wall_s"] == 17 * 60 and (e["n_timed"], e["n"]) == (2, 3)
    assert e["first_start"] == "2026-12-24T02:58:00Z" and e["last_finish"] == "2026-12-24T03:15:00Z"
    # of it: the runs' own time, the deposit once, the rest (negative here: the runs overlapped)
    recs[0]["sample_wall_time_s"] = 90.0
    e = R.end_to_end(recs)
    assert (e["runs_wall_s"], e["deposits_wall_s"]) == (1200.0, 90.0) and e["other_s"] == 17 * 60 - 1290.0
    assert R.end_to_end(recs[2:])["wall_s"] is None
    assert e["pauses"] == [] and e["running_s"] == e["wall_s"]


def test_end_to_end_names_the_pauses_of_a_sweep_stopped_and_resumed():
    """A sweep stopped after its first run and resumed an hour later: the pause
    (nothing running for longer than PAUSE_S) is named and left out of the running
    time; the short gaps between jobs (reductions, Snakemake) stay in it."""
    recs = [_record(n, "cannon", 0.0, fr, 1, 2.0, wall=60.0) for n, fr in (("a", 2.5), ("b", 4.8), ("c", 7.2))]
    recs[0].update(started_at="2026-12-24T03:00:00Z", finished_at="2026-12-24T03:01:00Z",
                   sample_started_at="2026-12-24T02:58:00Z", sample_finished_at="2026-12-24T02:59:30Z",
                   sample_wall_time_s=90.0)
    recs[1].update(started_at="2026-12-24T03:01:20Z", finished_at="2026-12-24T03:02:20Z")
    recs[2].update(started_at="2026-12-24T04:02:20Z", finished_at="2026-12-24T04:03:20Z")
    e = R.end_to_end(recs)
    assert e["wall_s"] == 65 * 60 + 20
    assert e["pauses"] == [("2026-12-24T03:02:20Z", "2026-12-24T04:02:20Z", 3600.0)]
    assert e["running_s"] == 5 * 60 + 20
    # of the running time: three runs, one deposit, and the 30 s + 20 s between them
    assert e["other_s"] == 5 * 60 + 20 - 180.0 - 90.0 == 50.0
    # a gap of exactly PAUSE_S is not a pause; a shorter threshold makes the 30 s one a pause
    recs[2].update(started_at="2026-12-24T03:07:20Z", finished_at="2026-12-24T03:08:20Z")
    assert R.end_to_end(recs)["pauses"] == []
    assert [p[2] for p in R.end_to_end(recs, pause_s=25.0)["pauses"]] == [30.0, 300.0]


def test_a_record_names_its_commit_clean_while_the_pipeline_writes_data(tmp_path):
    """The records and products a sweep writes under data/ as it goes do not make the
    next record's commit '+dirty'; a changed code file does."""
    import subprocess
    run = lambda *a: subprocess.run(["git", *a], cwd=tmp_path, check=True, capture_output=True)  # noqa: E731
    run("init", "-q")
    run("config", "user.email", "t@t")
    run("config", "user.name", "t")
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "rec.json").write_text("{}")
    (tmp_path / "code.py").write_text("x = 1\n")
    run("add", ".")
    run("commit", "-qm", "c")
    (tmp_path / "data" / "rec.json").write_text('{"new": 1}')
    c = R.git_commit(cwd=tmp_path)
    assert len(c) == 12 and not c.endswith("+dirty")
    (tmp_path / "code.py").write_text("x = 2\n")
    assert R.git_commit(cwd=tmp_path).endswith("+dirty")
