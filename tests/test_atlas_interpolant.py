"""The look-up between computed points (issue 32 item 3): the interpolant through the
seed means is exact at them, monotone where they are, continuous in Fr and alpha_c
(value and interval), refuses outside them, and its left-one-out check is what
the interval uses."""
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from postproc import cli
from postproc import data_manifest as M
from postproc.atlas import OutOfDomain, fit_misses, loo_check, loo_summary, predict, predict_points
from postproc.atlas.interpolant import curves

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data"

SLOW = [0.32, 0.6, 1.0, 1.6]
CANNON = [1.6, 2.5, 3.4, 4.4, 4.8, 6.0, 7.2]
ALPHAS = [0.0, 0.2, 0.5, 1.0]


def _law(method, fr, alpha):
    """A smooth, convex-in-alpha truth (not a power law: the fits would miss it)."""
    base = 13.0 * fr ** -1.7 * (1 + 0.1 * math.log(fr) ** 2) if method == "slow_drag" else \
        4.4 * fr ** -0.6 * (1 + 0.05 * math.log(fr) ** 2)
    return base * math.exp(0.3 * alpha + 0.5 * alpha ** 2)


def _points(noise_sd=0.02, n=3):
    rows = []
    for method, frs in (("slow_drag", SLOW), ("cannon", CANNON)):
        for a in ALPHAS:
            for fr in frs:
                cd = _law(method, fr, a)
                rows.append({"obstacle": "r44", "method": method, "alpha_c": a, "Fr": fr, "n_seeds": n,
                             "Cd": cd, "Cd_sd": noise_sd * cd})
    return pd.DataFrame(rows)


def test_exact_at_every_computed_point_with_the_seed_interval():
    pts = _points()
    for r in pts.itertuples():
        p = predict_points(pts, r.Fr, r.alpha_c, method=r.method)
        assert p["Cd"] == pytest.approx(r.Cd, rel=1e-12)
        # pooled sd of ln Cd (0.02 everywhere) over the curve's Fr: dof = sum (n - 1)
        dof = 2 * (len(SLOW) if r.method == "slow_drag" else len(CANNON))
        half = stats.t.ppf(0.975, dof) * 0.02 * math.sqrt(1 + 1 / 3)
        assert math.log(p["hi"] / p["Cd"]) == pytest.approx(half, rel=1e-9)
        assert math.log(p["Cd"] / p["lo"]) == pytest.approx(half, rel=1e-9)


def test_the_published_look_up_is_exact_at_the_published_points():
    atlas = cli.read_published(DATA / "cd_atlas.csv", "points")
    fits = cli.read_published(DATA / "cd_atlas_fits.csv", "fits")
    for r in atlas.itertuples():
        p = predict(fits, r.Fr, r.alpha_c, r.obstacle, method=r.method, points=atlas)
        assert p["Cd"] == pytest.approx(r.Cd, rel=1e-12), (r.method, r.Fr, r.alpha_c)
        assert p["between"] == "points" and p["lo"] < r.Cd < p["hi"]


def test_continuous_in_Fr_and_alpha_c():
    pts = _points()
    cs = curves(pts)
    ck = loo_check(cs)
    # across a computed alpha_c and a computed Fr: no jump in the value or the bounds
    for fr, a in ((1.0, 0.5), (3.4, 0.2), (0.6, 0.0), (4.4, 1.0)):
        at = predict_points(cs, fr, a, check=ck)
        for dfr, da in ((0, 1e-7), (1e-7, 0), (-1e-7, 0)):
            if not 0 <= a + da <= 1:
                continue
            near = predict_points(cs, fr * (1 + dfr), a + da, check=ck)
            for k in ("Cd", "lo", "hi"):
                assert near[k] == pytest.approx(at[k], rel=1e-5), (fr, a, dfr, da, k)
    # a fine scan: neighbouring answers differ by little (no step anywhere inside a method)
    for alpha in (0.0, 0.1, 0.35, 0.5, 0.8):
        frs = np.exp(np.linspace(np.log(1.6), np.log(7.2), 201))
        vals = np.array([[predict_points(cs, f, alpha, check=ck)[k] for k in ("Cd", "lo", "hi")] for f in frs])
        assert np.abs(np.diff(np.log(vals), axis=0)).max() < 0.01
    alphas = np.linspace(0, 1, 201)
    vals = np.array([[predict_points(cs, 2.0, a, check=ck)[k] for k in ("Cd", "lo", "hi")] for a in alphas])
    assert np.abs(np.diff(np.log(vals), axis=0)).max() < 0.01


def test_interval_widens_between_points_by_the_left_one_out_term():
    pts = _points()
    ck = loo_check(pts)
    sd = loo_summary(ck).set_index(["method", "direction"])["sd_loo_ln"]
    x0, x1 = math.log(2.5), math.log(3.4)
    mid = math.exp(0.5 * (x0 + x1))                                  # u = 1/2: the bump is 1
    p = predict_points(pts, mid, 0.0, check=ck)
    seed = stats.t.ppf(0.975, 2 * len(CANNON)) * 0.02 * math.sqrt(1 + 1 / 3)
    interp = stats.norm.ppf(0.975) * sd[("cannon", "Fr")]
    assert math.log(p["hi"] / p["Cd"]) == pytest.approx(math.hypot(seed, interp), rel=1e-9)
    # halfway between two computed alpha_c at a computed Fr: the alpha_c term instead
    q = predict_points(pts, 2.5, 0.35, check=ck)
    interp_a = stats.norm.ppf(0.975) * sd[("cannon", "alpha_c")]
    assert math.log(q["hi"] / q["Cd"]) == pytest.approx(math.hypot(seed, interp_a), rel=1e-9)


def test_monotone_where_the_points_are_and_no_overshoot():
    pts = _points(noise_sd=0.01)
    cs = curves(pts)
    ck = loo_check(cs)
    frs = np.exp(np.linspace(np.log(0.32), np.log(1.6), 150))
    for alpha in ALPHAS:
        ps = [predict_points(cs, f, alpha, method="slow_drag", check=ck) for f in frs]
        assert np.all(np.diff([p["Cd"] for p in ps]) < 0)            # decreasing points: decreasing Cd
        assert min(p["local_b"] for p in ps) > 0


def test_left_one_out_is_zero_on_a_power_law_and_small_on_the_smooth_truth():
    rows = [{"obstacle": "r44", "method": "cannon", "alpha_c": a, "Fr": f, "n_seeds": 3,
             "Cd": 4.0 * f ** -0.6 * (1 + a), "Cd_sd": 0.01} for a in ALPHAS for f in CANNON]
    ck = loo_check(pd.DataFrame(rows))
    assert np.abs(ck.loc[ck["direction"] == "Fr", "rel_err"]).max() < 1e-12     # PCHIP keeps a line
    ck = loo_check(_points())
    assert set(ck["direction"]) == {"Fr", "alpha_c"}
    assert len(ck[(ck["direction"] == "Fr") & (ck["method"] == "cannon")]) == 4 * (len(CANNON) - 2)
    assert len(ck[(ck["direction"] == "alpha_c") & (ck["method"] == "slow_drag")]) == len(SLOW) * 2
    assert np.abs(ck["rel_err"]).max() < 0.06


def test_refusals_outside_the_computed_points():
    pts = _points()
    with pytest.raises(OutOfDomain, match=r"Fr = 12 is outside the atlas' domain"):
        predict_points(pts, 12.0, 0.0)
    with pytest.raises(OutOfDomain, match=r"Fr = 0.3 is outside the atlas' domain"):
        predict_points(pts, 0.3, 0.0)
    with pytest.raises(OutOfDomain, match=r"alpha_c = 1.5 is outside"):
        predict_points(pts, 2.0, 1.5)
    with pytest.raises(OutOfDomain, match="no computed points"):
        predict_points(pts, 2.0, 0.0, obstacle="w2")
    with pytest.raises(OutOfDomain, match=r"Fr = 2 is outside the atlas' domain"):
        predict_points(pts, 2.0, 0.0, method="slow_drag")


def test_method_choice_on_the_shared_Fr():
    pts = _points()
    assert predict_points(pts, 1.6, 0.0)["method"] == "cannon"            # the study's cannon from 1.6 on
    assert predict_points(pts, 1.6, 0.0, method="slow_drag")["method"] == "slow_drag"
    assert predict_points(pts, 1.59, 0.0)["method"] == "slow_drag"


def test_damaged_points_are_refused():
    pts = _points()
    bad = pts.copy()
    bad.loc[3, "Cd"] = -1.0
    with pytest.raises(ValueError, match="Cd and Fr must be > 0"):
        curves(bad)
    with pytest.raises(ValueError, match="column"):
        curves(pts.drop(columns=["Cd_sd"]))
    dup = pd.concat([pts, pts.iloc[[0]]], ignore_index=True)
    with pytest.raises(ValueError, match="twice"):
        curves(dup)


def test_fit_misses_against_the_points():
    pts = _points(noise_sd=0.0)
    fits = pd.DataFrame([{"obstacle": "r44", "method": "cannon", "alpha_c": 0.0, "range": "c",
                          "Fr_lo": 1.6, "Fr_hi": 7.2, "a": 4.4, "b": 0.6}])
    t = fit_misses(pts, fits).iloc[0]
    rel = [4.4 * f ** -0.6 / _law("cannon", f, 0.0) - 1 for f in CANNON]
    assert t["n"] == len(CANNON) and t["max_abs_rel"] == pytest.approx(max(map(abs, rel)))


def _cd(capsys, *argv):
    rc = cli.main(["cd", *argv, "--json"])
    out = capsys.readouterr()
    return rc, (json.loads(out.out) if rc == 0 else out.err)


def test_cli_answers_from_the_points_beside_the_fits_or_says_it_cannot(capsys, tmp_path):
    rc, p = _cd(capsys, "--Fr", "1.0", "--alpha-c", "0.5")
    table = pd.read_csv(DATA / "cd_atlas.csv")
    row = table[(table["method"] == "slow_drag") & (table["Fr"] == 1.0) & (table["alpha_c"] == 0.5)].iloc[0]
    assert rc == 0 and p["between"] == "points" and p["Cd"] == pytest.approx(row["Cd"], rel=1e-12)
    rc, q = _cd(capsys, "--Fr", "1.0", "--alpha-c", "0.5", "--between", "fits")
    f = pd.read_csv(DATA / "cd_atlas_fits.csv")
    fit = f[(f["range"] == "slow_drag") & (f["alpha_c"] == 0.5)].iloc[0]
    assert rc == 0 and q["between"] == "fits" and q["Cd"] == pytest.approx(fit["a"], rel=1e-9)
    # fits without their points beside them: the power laws, said
    alone = tmp_path / "cd_atlas_fits.csv"
    shutil.copy(DATA / "cd_atlas_fits.csv", alone)
    rc, r = _cd(capsys, "--Fr", "1.0", "--alpha-c", "0.5", "--atlas", str(alone))
    assert rc == 0 and r["between"] == "fits" and "no table of the computed points" in r["between_note"]
    # a damaged points table: refused, naming it
    d = tmp_path / "data"
    (d / "atlas").mkdir(parents=True)
    for name in ("cd_atlas_fits.csv", "cd_atlas.csv"):
        shutil.copy(DATA / name, d / name)
    M.write(d / "atlas" / M.MANIFEST_NAME, [d / "cd_atlas_fits.csv", d / "cd_atlas.csv"], made_by="test")
    text = (d / "cd_atlas.csv").read_text().splitlines()
    (d / "cd_atlas.csv").write_text("\n".join(text[:-3]) + "\n")
    rc, err = _cd(capsys, "--Fr", "1.0", "--alpha-c", "0.5", "--atlas", str(d / "cd_atlas_fits.csv"))
    assert rc == 2 and str(d / "cd_atlas.csv") in err and "bytes where the manifest lists" in err


# ------------------------------------------------------------ both flows (item 4)
def _runs_both_flows():
    """Per-seed runs whose measured flow is 10 % faster than the imposed one, with Cd
    scaled as 1 / U^2 (the same force): Cd_measured = Cd / 1.21."""
    rows = []
    for method, frs in (("slow_drag", SLOW), ("cannon", CANNON)):
        for a in (0.0, 1.0):
            for fr in frs:
                for seed in (1, 2, 3):
                    cd = _law(method, fr, a) * (1 + 0.01 * (seed - 2))
                    meas = method == "cannon"
                    rows.append({"run": f"{method}_{a}_{fr}_{seed}", "method": method, "obstacle": "r44",
                                 "alpha_c": a, "seed": seed, "Fr": fr, "Cd": cd, "Cd_block_sem": 0.01 * cd,
                                 "Fr_measured": 1.1 * fr * (1 + 0.002 * seed) if meas else np.nan,
                                 "Cd_measured": cd / 1.21 if meas else np.nan, "F_palier_N": 1.0,
                                 "h_m": 0.04, "U_m_s": 1.0, "Phi": 0.5, "S_o_m2": 0.0016,
                                 "area_rule": "S_o = l_o * min(h_o, h_e)", "obstacle_width_m": 0.04,
                                 "obstacle_height_m": 0.04, "commit": "abc"})
    return pd.DataFrame(rows)


def test_the_atlas_and_its_fits_of_the_measured_flow():
    from postproc.atlas import aggregate, fit_atlas
    runs = _runs_both_flows()
    atlas = aggregate(runs)
    can = atlas[atlas["method"] == "cannon"]
    assert np.allclose(can["Cd_measured"], can["Cd"] / 1.21) and can["Cd_measured_sd"].notna().all()
    assert np.allclose(can["Fr_measured"], 1.1 * can["Fr"] * 1.004)
    assert atlas.loc[atlas["method"] == "slow_drag", "Cd_measured"].isna().all()
    imp, mea = fit_atlas(runs, flow="imposed"), fit_atlas(runs, flow="measured")
    sd = mea[mea["method"] == "slow_drag"]
    assert (sd["n"] == 0).all() and sd["a"].isna().all()              # no measured flow in a slow drag
    c1 = mea[(mea["range"] == "cannon_1") & (mea["alpha_c"] == 0.0)].iloc[0]
    assert c1["n"] == 3 * 4 and c1["Fr_lo"] == pytest.approx(1.1 * 1.6 * 1.002)   # the range as measured
    i1 = imp[(imp["range"] == "cannon_1") & (imp["alpha_c"] == 0.0)].iloc[0]
    assert abs(c1["b"] - i1["b"]) < 0.02                                # the same law, shifted in Fr and Cd
    with pytest.raises(ValueError, match="flow = 'both'"):
        fit_atlas(runs, flow="both")


def test_cli_flow_measured(capsys, tmp_path):
    from postproc.atlas import aggregate, fit_atlas
    runs = _runs_both_flows()
    d = tmp_path / "pub"
    d.mkdir()
    atlas = aggregate(runs)
    atlas.to_csv(d / "cd_atlas.csv", index=False)
    fit_atlas(runs).to_csv(d / "cd_atlas_fits.csv", index=False)
    fits = d / "cd_atlas_fits.csv"
    rc, err = _cd(capsys, "--Fr", "3", "--alpha-c", "0", "--flow", "measured", "--atlas", str(fits))
    assert rc == 2 and "cd_atlas_fits_measured.csv" in err                # not built: said
    fit_atlas(runs, flow="measured").to_csv(d / "cd_atlas_fits_measured.csv", index=False)
    row = atlas[(atlas["method"] == "cannon") & (atlas["Fr"] == 3.4) & (atlas["alpha_c"] == 1.0)].iloc[0]
    rc, p = _cd(capsys, "--Fr", repr(float(row["Fr_measured"])), "--alpha-c", "1", "--flow", "measured",
                "--atlas", str(fits))
    assert rc == 0 and p["flow"] == "measured" and p["method"] == "cannon"
    assert p["Cd"] == pytest.approx(row["Cd_measured"], rel=1e-12)       # exact at a computed point
    rc, q = _cd(capsys, "--Fr", "3.4", "--alpha-c", "1", "--atlas", str(fits))
    assert rc == 0 and q["flow"] == "imposed" and q["Cd"] == pytest.approx(row["Cd"], rel=1e-12)
    # below the cannon's measured Fr: refused (the slow drag has no measured flow)
    rc, err = _cd(capsys, "--Fr", "1.0", "--alpha-c", "0", "--flow", "measured", "--atlas", str(fits))
    assert rc == 2 and "outside the atlas' domain" in err
    rc, err = _cd(capsys, "--Fr", "1.0", "--alpha-c", "0", "--flow", "measured", "--method", "slow_drag",
                  "--atlas", str(fits))
    assert rc == 2 and "the slow drag has no upstream flow" in err
    rc, err = _cd(capsys, "--Fr", "3", "--alpha-c", "0", "--flow", "measured", "--obstacle", "w2",
                  "--atlas", str(fits))
    assert rc == 2 and "shape ratios are of the imposed flow" in err


# ------------------------------------------------------- short plateaus (item 5)
def test_a_plateau_of_few_smoothing_windows_is_flagged_and_the_answer_says_so(capsys, tmp_path):
    from postproc.atlas import aggregate, fit_atlas, flag_short_plateaus
    runs = _runs_both_flows()
    # the cannon's plateau shortens with Fr: 0.5 s / Fr, the shortest seed 10 % shorter
    runs["plateau_duration_s"] = [0.5 / r.Fr * (0.9 if r.seed == 1 else 1.0) for r in runs.itertuples()]
    atlas = flag_short_plateaus(aggregate(runs), 0.025)
    row = atlas[(atlas["method"] == "cannon") & (atlas["Fr"] == 7.2) & (atlas["alpha_c"] == 0.0)].iloc[0]
    assert row["plateau_windows"] == pytest.approx(0.45 / 7.2 / 0.025)        # 2.5: flagged
    assert "plateau 2.5 smoothing windows of 0.025 s (< 3)" in row["flag"]
    low = atlas[(atlas["method"] == "cannon") & (atlas["Fr"] == 1.6)].iloc[0]
    assert low["flag"] == "" and low["plateau_windows"] > 3
    with pytest.raises(ValueError, match="dt_s must be > 0"):
        flag_short_plateaus(aggregate(runs), 0.0)
    d = tmp_path / "pub"
    d.mkdir()
    atlas.to_csv(d / "cd_atlas.csv", index=False)
    fit_atlas(runs).to_csv(d / "cd_atlas_fits.csv", index=False)
    rc, p = _cd(capsys, "--Fr", "7.2", "--alpha-c", "0", "--atlas", str(d / "cd_atlas_fits.csv"))
    assert rc == 0 and "Fr 7.2, alpha_c 0: plateau 2.5 smoothing windows" in p["plateau_note"]
    rc, q = _cd(capsys, "--Fr", "2.0", "--alpha-c", "0", "--atlas", str(d / "cd_atlas_fits.csv"))
    assert rc == 0 and "plateau_note" not in q


def test_the_interval_covers_a_new_run_at_its_level():
    """Monte Carlo: seed means of a smooth truth with 3 seeds of 3 % scatter a point; a new run
    at a computed point and halfway between two falls in the 95 % interval about 95 % of the time."""
    rng = np.random.default_rng(7)
    frs = np.array(CANNON)
    hits = {"at": 0, "between": 0}
    n_trials, sd = 300, 0.03
    mid = math.sqrt(2.5 * 3.4)
    for _ in range(n_trials):
        rows = []
        for fr in frs:
            seeds = _law("cannon", fr, 0.0) * np.exp(rng.normal(0, sd, 3))
            rows.append({"obstacle": "r44", "method": "cannon", "alpha_c": 0.0, "Fr": fr, "n_seeds": 3,
                         "Cd": float(np.exp(np.mean(np.log(seeds)))), "Cd_sd": float(np.std(seeds, ddof=1))})
        pts = pd.DataFrame(rows)
        cs = curves(pts)
        ck = loo_check(cs)
        for key, fr in (("at", 3.4), ("between", mid)):
            p = predict_points(cs, fr, 0.0, check=ck)
            new = _law("cannon", fr, 0.0) * math.exp(rng.normal(0, sd))
            hits[key] += p["lo"] <= new <= p["hi"]
    assert 0.90 <= hits["at"] / n_trials <= 0.99
    assert 0.90 <= hits["between"] / n_trials <= 1.0          # the left-one-out term is conservative
