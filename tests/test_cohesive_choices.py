"""The cohesive choices (config/cohesive_choices.yaml): each choice one setting
changed against the atlas' run of the same point, on the same deposit unless
the choice changes it; the batches and the skip of committed runs; the table's
paired changes."""
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import job_counts, load_script, snakemake_dry
from pipeline import choice_sweep as C
from pipeline import sweep
from decks.params import ParameterError
from pipeline import atlas_runs as R
from postproc import choice_effects as E

ROOT = Path(__file__).resolve().parent.parent


def _configs():
    base = yaml.safe_load((ROOT / "config" / "atlas.yaml").read_text())
    cc = yaml.safe_load((ROOT / "config" / "cohesive_choices.yaml").read_text())
    return base, cc


def test_each_choice_changes_its_setting_only_and_keeps_the_default_s_deposit():
    base, cc = _configs()
    samples, runs, _ = C.expand_choices(base, cc)
    _, base_runs = sweep.expand(base)
    counts = {}
    for rid, r in runs.items():
        counts[r["choice"]] = counts.get(r["choice"], 0) + 1
        point = rid.removeprefix(f"choice_{r['choice']}_")
        d = base_runs[point]
        assert (r["scene"], r["Fr"], r["alpha_c"], r["seed"]) == (d["scene"], d["Fr"], d["alpha_c"], d["seed"])
        if r["choice"] == "default":
            # the defaults rerun by this checkout, paired with the atlas' record
            assert r["default_run"] == f"atlas_{point}" and r["overrides"] == d["overrides"]
        else:
            assert r["default_run"] == f"choice_default_{point}"
        if r["choice"] != "settled_bed":
            assert r["sample"] == "atlas_" + d["sample"]            # the default's own deposit
    # 3 Fr points x 2 alpha_c x 3 seeds; cannon only: 2 Fr; slow drag only: 1; alpha_c 1 only: half
    assert counts == {"default": 18, "tangential_k1": 18, "overlap_rate": 18, "state4_bonded": 18,
                      "relaxed_start": 12, "no_feed_exclusion": 12, "feed_no_adhesion": 12, "settled_bed": 6,
                      "e_over_1": 9, "e_over_3": 9, "step_0p25": 9}
    r = runs["choice_tangential_k1_cannon_r44_a1_Fr4p8_s2"]
    d = base_runs["cannon_r44_a1_Fr4p8_s2"]
    assert r["overrides"] == sweep.deep_merge(d["overrides"], {"materials": {"choices": {
        "adhesive_tangential_stiffness": "k1"}}})
    r = runs["choice_e_over_1_slow_drag_r44_a1_Fr1_s3"]
    assert r["overrides"]["materials"]["E_n_divided_by"] == 1.0
    assert base_runs["slow_drag_r44_a1_Fr1_s3"]["overrides"]["materials"]["E_n_divided_by"] == 10.0
    # the cohesive slow drag keeps the atlas' bed and window (one rule for every alpha_c)
    assert r["overrides"]["mould"] == base_runs["slow_drag_r44_a1_Fr1_s3"]["overrides"]["mould"]
    assert r["sample"] == "atlas_" + base_runs["slow_drag_r44_a1_Fr1_s3"]["sample"]
    assert r.get("reduction", base["reduction"]["postproc"])["slow_drag_plateau"] == \
        base["reduction"]["postproc"]["slow_drag_plateau"]
    # a settled bed: its own deposit, with the run's adhesion
    s = runs["choice_settled_bed_slow_drag_r44_a0p5_Fr1_s1"]
    assert s["sample"].startswith("choice_")
    assert samples[s["sample"]]["overrides"]["materials"]["pairs"]["grain-grain"]["alpha_c"] == 0.5


def test_a_point_outside_the_atlas_and_a_bad_alpha_subset_are_refused():
    base, cc = _configs()
    bad = dict(cc, points=dict(cc["points"], Fr_by_method={"cannon": [3.0]}))
    with pytest.raises(ParameterError, match="not a run of the base config"):
        C.expand_choices(base, bad)
    bad = dict(cc, choices=[dict(cc["choices"][0], alpha_c=[0.2])])
    with pytest.raises(ParameterError, match=r"alpha_c: \[0.2\] not in points.alpha_c"):
        C.expand_choices(base, bad)
    bad = dict(cc, choices=[cc["choices"][0], cc["choices"][0]])
    with pytest.raises(ParameterError, match="given twice"):
        C.expand_choices(base, bad)
    bad = dict(cc, choices=[dict(cc["choices"][0], name="default")])
    with pytest.raises(ParameterError, match="the defaults' own"):
        C.expand_choices(base, bad)


def test_the_target_shares_the_atlas_deposits_and_skips_committed_records(tmp_path):
    base, cc = _configs()
    cc["publish"] = str(tmp_path / "pub")
    cc["choices"] = [c for c in cc["choices"] if c["name"] in ("tangential_k1", "settled_bed")]
    path = tmp_path / "cc.yaml"
    path.write_text(yaml.safe_dump(cc))
    samples, runs, _ = C.expand_choices(base, cc)
    rid = "choice_tangential_k1_cannon_r44_a0p5_Fr2p5_s3"
    r = dict(runs[rid])
    red = r.get("reduction", base["reduction"]["postproc"])
    key = R.record_key(r, sweep.expand(base)[0][r["sample"].removeprefix("atlas_")], red)
    rec = tmp_path / "pub" / "cohesive_choices" / "runs"
    rec.mkdir(parents=True)
    (rec / f"{rid}.json").write_text(json.dumps({"run": rid, "key": key}))
    args = ("cohesive_choices", "--config", f"cohesive_choices_config={path}", f"results={tmp_path / 'res'}")
    rc, out = snakemake_dry(*args)
    assert rc == 0, out
    c = job_counts(out)
    # + the 18 defaults rerun, + the atlas' own runs of those points whose committed record
    # is not of the current key (made by other code: pipeline.record_keys.code_fingerprint)
    bsamples, bruns = sweep.expand(base)
    bred = base["reduction"]["postproc"]
    atlas_stale = 0
    for d in sorted({r["default_run"] for r in runs.values() if r["choice"] == "default"}):
        br = bruns[d.removeprefix("atlas_")]
        key = R.record_key(br, bsamples[br["sample"]], br.get("reduction", bred))
        atlas_stale += R.committed_key(ROOT / "data" / "atlas" / "runs" / f"{d}.json") != key
    assert c["scene_run"] == 18 + 6 + 18 - 1 + atlas_stale
    # a fresh results folder: the atlas' 6 deposits (shared with the defaults) and the 6 settled beds
    assert c["sample"] == 6 + 6
    assert sum(f"samples/choice_slow_drag_s{s}_" in out for s in (1, 2, 3))
    assert f"runs/{rid}/provenance.json" not in out
    rc, out = snakemake_dry("cohesive_choices_batch", "--config", f"cohesive_choices_config={path}",
                            f"results={tmp_path / 'res'}",
                            'cohesive_choices_select={"choices": ["settled_bed"], "alpha_c": [1.0]}')
    assert rc == 0, out
    assert job_counts(out)["scene_run"] == 3
    assert "choice_default_" not in out                      # a batch of one choice: its runs only
    rc, out = snakemake_dry("cohesive_choices_batch", "--config", f"cohesive_choices_config={path}",
                            f"results={tmp_path / 'res'}", 'cohesive_choices_select={"choices": ["tangentail_k1"]}')
    assert rc != 0 and "cohesive_choices_select.choices: ['tangentail_k1'] not in" in out


def _rec(run, method, fr, alpha, seed, cd, wall, steps=None):
    r = {"run": run, "method": method, "Fr": fr, "alpha_c": alpha, "seed": seed, "Cd": cd, "wall_time_s": wall}
    return r if steps is None else {**r, "steps": steps}


def test_the_table_pairs_by_seed_and_the_largest_open_change_is_the_band():
    recs, pairs = [], []
    cds = {1: 4.0, 2: 4.4, 3: 4.2}                  # the seeds' own scatter (5 %)
    for s, cd in cds.items():
        d = f"atlas_cannon_a1_s{s}"
        recs.append(_rec(d, "cannon", 2.5, 1.0, s, cd, 10.0, steps=1000))
        for name, factor in (("a", 1.10), ("b", 0.97), ("c", 0.50)):
            c = f"choice_{name}_cannon_a1_s{s}"
            # twice the wall time, on a slower machine: 1.5 times the steps
            recs.append(_rec(c, "cannon", 2.5, 1.0, s, cd * factor * (1 + 0.001 * s), 20.0, steps=1500))
            pairs.append((name, d, c))
    choices = [{"name": "a", "open": True, "what": "A"}, {"name": "b", "open": True, "what": "B"},
               {"name": "c", "open": False, "what": "C"}]
    t = E.choice_table(recs, pairs, choices)
    assert list(t.columns) == E.COLUMNS
    a = t[t["choice"] == "a"].iloc[0]
    rel = np.array([1.10 * (1 + 0.001 * s) - 1 for s in (1, 2, 3)])
    assert a["rel_change"] == pytest.approx(rel.mean(), rel=1e-12)
    assert a["rel_change_sem"] == pytest.approx(np.std(rel, ddof=1) / math.sqrt(3), rel=1e-9)
    assert a["rel_change_sem"] < 0.001                 # paired: the seeds' 5 % scatter cancels
    assert a["Cd_default_sd"] == pytest.approx(0.2)
    assert a["cost_ratio"] == pytest.approx(2.0) and a["steps_ratio"] == pytest.approx(1.5)
    assert a["plugin_default"] == a["plugin_choice"] == "unknown"          # the records name none
    big = E.largest_changes(t)
    assert len(big) == 1 and big.iloc[0]["choice"] == "a"          # c is larger but not open
    assert E.largest_changes(t, open_only=False).iloc[0]["choice"] == "c"
    with pytest.raises(ValueError, match="no record for choice_a_cannon_a1_s9"):
        E.choice_table(recs, pairs + [("a", "atlas_cannon_a1_s1", "choice_a_cannon_a1_s9")], choices)
    recs.append(_rec("choice_a_cannon_a1_s7", "cannon", 4.8, 1.0, 1, 3.0, 1.0))
    with pytest.raises(ValueError, match="their Fr differ"):
        E.choice_table(recs, pairs + [("a", "atlas_cannon_a1_s1", "choice_a_cannon_a1_s7")], choices)


def test_build_writes_the_table_and_summary(tmp_path):
    recs = []
    pairs = []
    for s in (1, 2, 3):
        recs.append(_rec(f"atlas_sd_s{s}", "slow_drag", 1.0, 0.5, s, 19.0 + s * 0.1, 50.0))
        recs.append(_rec(f"choice_x_sd_s{s}", "slow_drag", 1.0, 0.5, s, 20.0 + s * 0.1, 55.0))
        pairs.append(["x", f"atlas_sd_s{s}", f"choice_x_sd_s{s}"])
    paths = []
    for r in recs:
        p = tmp_path / f"{r['run']}.json"
        p.write_text(json.dumps(r))
        paths.append(str(p))
    cfg = tmp_path / "cc.yaml"
    cfg.write_text(yaml.safe_dump({"choices": [{"name": "x", "open": True, "what": "the x reading",
                                                "methods": ["slow_drag"]}]}))
    mod = load_script("cohesive_choices")
    out, md = tmp_path / "t.csv", tmp_path / "sub" / "summary.md"
    assert mod.main(["build", str(out), str(md), *paths, "--pairs", json.dumps(pairs), "--config", str(cfg)]) == 0
    import pandas as pd
    t = pd.read_csv(out)
    assert len(t) == 1 and t.iloc[0]["n_seeds"] == 3
    assert t.iloc[0]["rel_change"] == pytest.approx(np.mean([(20 + s * 0.1) / (19 + s * 0.1) - 1 for s in (1, 2, 3)]))
    text = md.read_text()
    assert "the x reading" in text and "model-choice band" in text


def test_another_atlas_config_stops_the_choices_only(tmp_path):
    base, _ = _configs()
    base["sweep"]["Fr_by_method"] = {"cannon": [7.2]}
    base["atlas"]["reference_size"]["check"]["Fr_by_method"] = {"cannon": [7.2]}
    base["atlas"]["publish"] = str(tmp_path / "pub")
    path = tmp_path / "atlas.yaml"
    path.write_text(yaml.safe_dump(base))
    args = ("--config", f"atlas_config={path}", f"results={tmp_path / 'res'}")
    rc, out = snakemake_dry("atlas", *args)
    assert rc == 0, out
    rc, out = snakemake_dry("cohesive_choices", *args)
    assert rc != 0 and "is not the atlas' config" in out


def test_a_choice_with_a_control_counts_by_its_own_effect():
    """relaxed_start needs feed_exclusion false: its own effect is against the control
    that sets only that (paired by seed), and that is what the band takes."""
    from postproc.atlas import band_table
    recs, pairs = [], []
    for s, cd in {1: 4.0, 2: 4.4, 3: 4.2}.items():
        d = f"choice_default_cannon_a1_s{s}"
        recs.append(_rec(d, "cannon", 4.8, 1.0, s, cd, 10.0))
        for name, factor in (("ctl", 1.05), ("x", 1.05 * 0.90), ("y", 1.02)):
            c = f"choice_{name}_cannon_a1_s{s}"
            recs.append(_rec(c, "cannon", 4.8, 1.0, s, cd * factor, 10.0))
            pairs.append((name, d, c))
    choices = [{"name": "ctl", "open": False, "what": "control"},
               {"name": "x", "open": True, "what": "X", "control": "ctl"},
               {"name": "y", "open": True, "what": "Y"}]
    t = E.choice_table(recs, pairs, choices).set_index("choice")
    assert t.loc["x", "rel_change"] == pytest.approx(1.05 * 0.90 - 1)       # against the default
    assert t.loc["x", "own_change"] == pytest.approx(-0.10)                 # against its control
    assert t.loc["x", "control"] == "ctl"
    assert t.loc["y", "own_change"] == pytest.approx(t.loc["y", "rel_change"]) and t.loc["y", "control"] == ""
    b = band_table(t.reset_index())
    assert b.iloc[0]["band_choice"] == "x" and b.iloc[0]["band_rel"] == pytest.approx(0.10)
    big = E.largest_changes(t.reset_index())
    assert big.iloc[0]["choice"] == "x" and big.iloc[0]["rel_change"] == pytest.approx(-0.10)
    # a control not measured at one of the choice's seeds is refused
    with pytest.raises(ValueError, match="no run of its control 'ctl' paired with choice_default_cannon_a1_s3"):
        E.choice_table(recs, [p for p in pairs if p != ("ctl", "choice_default_cannon_a1_s3",
                                                        "choice_ctl_cannon_a1_s3")], choices)


def test_a_control_must_be_another_choice_at_the_same_points():
    base, cc = _configs()
    relaxed = next(c for c in cc["choices"] if c["name"] == "relaxed_start")
    assert relaxed["control"] == "no_feed_exclusion"
    for bad, msg in (("nope", "is not another choice"), ("relaxed_start", "is not another choice"),
                     ("tangential_k1", "has methods")):
        cc2 = dict(cc, choices=[dict(c, control=bad) if c["name"] == "relaxed_start" else c
                                for c in cc["choices"]])
        with pytest.raises(ParameterError, match=r"choices\[relaxed_start\]\.control: .*" + msg):
            C.expand_choices(base, cc2)


def test_the_committed_table_measures_every_choice_and_the_atlas_carries_its_band():
    """data/cohesive_choices.csv (make cohesive-choices): every choice at every one
    of its points, 3 seeds paired on one plugin; cd_atlas.csv's band columns are
    band_at over that table's open choices."""
    import pandas as pd
    from postproc.atlas import band_table, with_model_band
    base, cc = _configs()
    t = pd.read_csv(ROOT / "data" / "cohesive_choices.csv")
    expected = set()
    for c in [C.DEFAULT_CHOICE] + cc["choices"]:
        for m in c["methods"]:
            for fr in cc["points"]["Fr_by_method"][m]:
                for a in c.get("alpha_c") or cc["points"]["alpha_c"]:
                    expected.add((c["name"], m, float(fr), float(a)))
    got = {(r.choice, r.method, float(r.Fr), float(r.alpha_c)) for r in t.itertuples()}
    assert got == expected
    assert (t["n_seeds"] == len(cc["points"]["seeds"])).all()
    mine = t[t["choice"] != "default"]                 # the defaults' rerun is against the atlas' (older) record
    assert (mine["plugin_default"] == mine["plugin_choice"]).all()
    assert np.isfinite(t["rel_change"]).all() and (t["rel_change_sem"] >= 0).all()
    atlas = pd.read_csv(ROOT / "data" / "cd_atlas.csv")
    want = with_model_band(atlas.drop(columns=["model_band_rel", "model_band_choice", "model_band_rule"]),
                           band_table(t))
    assert np.allclose(atlas["model_band_rel"], want["model_band_rel"], rtol=1e-9, atol=1e-12)
    assert (atlas["model_band_choice"].fillna("") == want["model_band_choice"].fillna("")).all()
    assert (atlas.loc[atlas["alpha_c"] == 0, "model_band_rel"] == 0).all()
    assert (atlas.loc[atlas["alpha_c"] > 0, "model_band_rel"] > 0).all()
