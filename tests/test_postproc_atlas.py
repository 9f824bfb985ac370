"""The Cd(Fr, alpha_c) atlas on synthetic runs with a known law.

Truth: Cd = A_r exp(K alpha) Fr^-(B_r + KB alpha) per Fr range r, so ln Cd is
linear in alpha_c (the atlas' alpha interpolation is then exact), times a
per-seed factor exp(eps_seed).
"""

import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from conftest import choice_row
from postproc.atlas import (ATLAS_COLUMNS, FIT_COLUMNS, PUBLISHED_REFERENCES, RUN_COLUMNS,
                            STUDY_ATLAS_RANGES, OutOfDomain, aggregate, fit_atlas, force,
                            interpolation_check, lagrange_weights, plot_atlas, predict,
                            runs_frame, with_alpha_interpolation_error)
from postproc.cli import find_atlas, main

A = {"slow_drag": 3.6, "cannon_1": 2.5, "cannon_2": 2.2, "cannon_3": 2.0}
B = {"slow_drag": 1.0, "cannon_1": 0.6, "cannon_2": 0.5, "cannon_3": 0.45}
K, KB = 0.5, 0.1
FRS = {"slow_drag": [0.32, 0.64, 0.96, 1.28, 1.6], "cannon_1": [1.6, 2.4, 3.2, 4.0, 4.4],
       "cannon_2": [4.8, 5.6, 6.4, 7.2], "cannon_3": [7.6, 8.8, 10.0, 11.2]}
ALPHAS = (0.0, 0.2, 0.4)
SYM = (-0.05, 0.0, 0.05)            # per-seed ln factors: seed means are exactly the truth
RULE = "S_o = l_o * min(h_o, h_e)"


def truth(rng_name, alpha, Fr):
    return A[rng_name] * math.exp(K * alpha) * Fr ** -(B[rng_name] + KB * alpha)


def records(eps=SYM, alphas=ALPHAS, ranges=STUDY_ATLAS_RANGES, noise_sd=0.0, rng=None,
            scale=None):
    """One record per (alpha, range, Fr, seed); scale: {alpha: factor} on Cd."""
    out = []
    for alpha in alphas:
        for r in ranges:
            for fr in FRS[r["name"]]:
                for seed, e in enumerate(eps, start=1):
                    if noise_sd:
                        e = e + rng.normal(0, noise_sd)
                    cd = truth(r["name"], alpha, fr) * math.exp(e) * (scale or {}).get(alpha, 1)
                    out.append({"run": f"{r['name']}-a{alpha:g}-Fr{fr:g}-s{seed}",
                                "method": r["method"], "obstacle": "r44", "alpha_c": alpha,
                                "seed": seed, "Fr": fr, "Cd": cd, "obstacle_width_m": 0.04,
                                "obstacle_height_m": 0.04, "area_rule": RULE})
    return out


@pytest.fixture(scope="module")
def sym_fits():
    return fit_atlas(runs_frame(records()), STUDY_ATLAS_RANGES)


@pytest.fixture(scope="module")
def noisy_fits():
    rng = np.random.default_rng(7)
    return fit_atlas(runs_frame(records(noise_sd=0.08, rng=rng)), STUDY_ATLAS_RANGES)


@pytest.fixture
def fits_csv(tmp_path, noisy_fits):
    p = tmp_path / "fits.csv"
    noisy_fits.to_csv(p, index=False)
    return p


# --------------------------------------------------------------------------- table
def test_runs_frame_required_and_optional_columns():
    rec = {"run": "x", "method": "cannon", "obstacle": "r44", "alpha_c": 0.0, "seed": 1,
           "Fr": 2.0, "Cd": 1.1}
    df = runs_frame([rec])
    assert list(df.columns) == list(RUN_COLUMNS)
    assert np.isnan(df["Fr_measured"].iloc[0]) and np.isnan(df["Cd_block_sem"].iloc[0])
    with pytest.raises(ValueError, match="'Cd'"):
        runs_frame([{k: v for k, v in rec.items() if k != "Cd"}])
    with pytest.raises(ValueError, match="method 'foo'"):
        runs_frame([dict(rec, method="foo")])
    with pytest.raises(ValueError, match="'x' appears more than once"):
        runs_frame([rec, rec])


def _agg_records():
    base = {"method": "cannon", "obstacle": "r44", "alpha_c": 0.1, "Fr": 3.2, "h_m": 0.03,
            "U_m_s": 1.7, "Phi": 0.5, "S_o_m2": 0.0012, "area_rule": RULE,
            "width_correction": False, "liggghts_version": "3.8.0", "plugin_version": "0.1",
            "deck_sha256": "0123456789abcdef0123"}
    rows = [dict(base, run="a", seed=1, Cd=1.0, Cd_block_sem=0.01, F_palier_N=2.0, commit="abc"),
            dict(base, run="b", seed=2, Cd=1.2, Cd_block_sem=0.02, F_palier_N=2.4, commit="abc"),
            dict(base, run="c", seed=3, Cd=1.4, Cd_block_sem=0.02, F_palier_N=2.8, commit="def"),
            # one seed, lower Fr: sorted first
            dict(base, run="d", seed=1, Fr=1.6, Cd=2.0, Cd_block_sem=0.05, F_palier_N=1.0,
                 commit="abc"),
            # same Fr, slow drag: after the cannon row (sorted by method last)
            dict(base, run="e", seed=1, Fr=1.6, method="slow_drag", Cd=2.2, commit="abc")]
    return rows


def test_aggregate_hand_values():
    at = aggregate(runs_frame(_agg_records()))
    assert list(at.columns) == list(ATLAS_COLUMNS)
    assert list(at["runs"]) == ["d", "e", "a;b;c"]
    assert list(at["method"]) == ["cannon", "slow_drag", "cannon"]
    r = at.iloc[2]
    assert r["n_seeds"] == 3
    assert r["Cd"] == pytest.approx(1.2, rel=1e-12)
    assert r["Cd_sd"] == pytest.approx(0.2, rel=1e-12)
    assert r["Cd_sem"] == pytest.approx(0.2 / math.sqrt(3), rel=1e-12)
    assert r["Cd_block_sem"] == pytest.approx(math.sqrt(0.01 ** 2 + 2 * 0.02 ** 2) / 3, rel=1e-12)
    assert r["F_palier_N"] == pytest.approx(2.4) and r["F_palier_sd_N"] == pytest.approx(0.4)
    assert r["commit"] == "abc;def" and r["deck_sha256"] == "0123456789ab"
    assert r["area_rule"] == RULE and at["width_correction"].dtype == bool
    assert not at["width_correction"].any()
    assert r["h_m"] == pytest.approx(0.03) and r["liggghts_version"] == "3.8.0"
    one = at.iloc[0]
    assert np.isnan(one["Cd_sd"]) and np.isnan(one["Cd_sem"])
    assert one["Cd_block_sem"] == pytest.approx(0.05)
    assert np.isnan(at.iloc[1]["Cd_block_sem"])        # run e has no block error


def test_aggregate_refuses_bad_rows():
    rows = _agg_records()
    rows[1]["Cd"] = float("nan")
    with pytest.raises(ValueError, match="run 'b'"):
        aggregate(rows)
    rows[1]["Cd"] = -0.3
    with pytest.raises(ValueError, match="run 'b'.*<= 0"):
        aggregate(rows)
    rows[1]["Cd"] = 0.0
    with pytest.raises(ValueError, match="run 'b'"):
        aggregate(rows)
    rows = _agg_records()
    rows[1]["seed"] = 1
    with pytest.raises(ValueError, match="repeat seed 1"):
        aggregate(rows)


# ---------------------------------------------------------------------------- fits
def test_fit_recovers_exact_law_noise_free():
    fits = fit_atlas(runs_frame(records(eps=(0.0,))), STUDY_ATLAS_RANGES)
    assert list(fits.columns) == list(FIT_COLUMNS)
    assert len(fits) == len(ALPHAS) * 4
    for _, f in fits.iterrows():
        alpha, name = f["alpha_c"], f["range"]
        assert f["a"] == pytest.approx(A[name] * math.exp(K * alpha), rel=1e-10)
        assert f["b"] == pytest.approx(B[name] + KB * alpha, rel=1e-10)
        assert f["resid_sd_log"] < 1e-10 and f["r2"] == pytest.approx(1.0)
        assert f["n"] == len(FRS[name]) == f["n_Fr"] and f["dof"] == f["n"] - 2
        assert f["Fr_min"] == min(FRS[name]) and f["Fr_max"] == max(FRS[name])
        assert f["obstacle_width_m"] == pytest.approx(0.04) and f["area_rule"] == RULE


def test_fit_seed_scatter_enters_the_residual(sym_fits):
    # symmetric seed factors: the means are exact, so a and b are, and s is known
    for _, f in sym_fits.iterrows():
        nfr = len(FRS[f["range"]])
        assert f["a"] == pytest.approx(A[f["range"]] * math.exp(K * f["alpha_c"]), rel=1e-10)
        assert f["b"] == pytest.approx(B[f["range"]] + KB * f["alpha_c"], rel=1e-10)
        assert f["n"] == 3 * nfr and f["n_Fr"] == nfr
        assert f["resid_sd_log"] == pytest.approx(math.sqrt(nfr * 0.005 / (3 * nfr - 2)),
                                                  rel=1e-9)


def test_fit_covariance_matches_polyfit():
    rng = np.random.default_rng(1)
    rec = records(alphas=(0.0,), ranges=STUDY_ATLAS_RANGES[1:2], noise_sd=0.1, rng=rng)
    f = fit_atlas(rec, STUDY_ATLAS_RANGES[1:2]).iloc[0]
    x = np.log([r["Fr"] for r in rec])
    y = np.log([r["Cd"] for r in rec])
    p, C = np.polyfit(x, y, 1, cov="unscaled")
    n = x.size
    s2 = np.sum((y - np.polyval(p, x)) ** 2) / (n - 2)
    assert f["b"] == pytest.approx(-p[0], rel=1e-10)
    assert f["a"] == pytest.approx(math.exp(p[1]), rel=1e-10)
    assert f["resid_sd_log"] == pytest.approx(math.sqrt(s2), rel=1e-10)
    assert f["b_var"] == pytest.approx(C[0, 0] * s2, rel=1e-10)
    assert f["ln_a_var"] == pytest.approx(C[1, 1] * s2, rel=1e-10)
    assert f["ln_a_b_cov"] == pytest.approx(-C[0, 1] * s2, rel=1e-10)   # b = -slope
    assert f["ln_a_b_cov"] > 0                    # ln Fr > 0 in this range: xbar > 0
    t = stats.t.ppf(0.975, n - 2)
    assert f["b_lo"] == pytest.approx(-p[0] - t * math.sqrt(C[0, 0] * s2), rel=1e-10)
    assert f["a_hi"] == pytest.approx(math.exp(p[1] + t * math.sqrt(C[1, 1] * s2)), rel=1e-10)
    assert f["dof"] == n - 2


def test_fit_takes_only_its_method_and_keeps_sparse_ranges():
    rec = records(eps=(0.0,), alphas=(0.0,))
    # a cannon point inside the slow-drag range, far off the law: must not enter it
    rec.append({"run": "intruder", "method": "cannon", "obstacle": "r44", "alpha_c": 0.0,
                "seed": 1, "Fr": 1.28, "Cd": 50.0})
    ranges = list(STUDY_ATLAS_RANGES) + [
        {"name": "two_points", "method": "slow_drag", "Fr_lo": 0.3, "Fr_hi": 0.7},
        {"name": "one_Fr", "method": "cannon", "Fr_lo": 12.0, "Fr_hi": 13.0}]
    rec += [{"run": f"f12-{s}", "method": "cannon", "obstacle": "r44", "alpha_c": 0.0,
             "seed": s, "Fr": 12.5, "Cd": 1.0 + 0.01 * s} for s in range(3)]
    fits = fit_atlas(rec, ranges).set_index("range")
    assert fits.loc["slow_drag", "n"] == 5
    assert fits.loc["slow_drag", "a"] == pytest.approx(A["slow_drag"], rel=1e-10)
    assert fits.loc["two_points", "n"] == 2 and np.isnan(fits.loc["two_points", "a"])
    assert fits.loc["one_Fr", "n"] == 3 and fits.loc["one_Fr", "n_Fr"] == 1
    assert np.isnan(fits.loc["one_Fr", "b"]) and np.isnan(fits.loc["one_Fr", "ln_a_var"])


# ----------------------------------------------------------------------- prediction
def _hand_interval(f, Fr, level=0.95, extra=0.0):
    x = math.log(Fr)
    y = math.log(f["a"]) - f["b"] * x
    var = (f["ln_a_var"] + x * x * f["b_var"] - 2 * x * f["ln_a_b_cov"]
           + f["resid_sd_log"] ** 2 + extra ** 2)
    h = stats.t.ppf(0.5 + level / 2, f["dof"]) * math.sqrt(var)
    return math.exp(y), math.exp(y - h), math.exp(y + h)


def _row(fits, alpha, name):
    return fits[(fits["alpha_c"] == alpha) & (fits["range"] == name)].iloc[0]


def test_prediction_interval_formula_and_width(noisy_fits):
    f = _row(noisy_fits, 0.2, "cannon_1")
    p = predict(noisy_fits, 3.2, 0.2)
    assert (p["Cd"], p["lo"], p["hi"]) == pytest.approx(_hand_interval(f, 3.2), rel=1e-12)
    assert p["lo"] < p["Cd"] < p["hi"] and p["fit_range"] == "cannon_1"
    assert p["method"] == "cannon" and p["level"] == 0.95
    assert p["a"] == pytest.approx(f["a"]) and p["b"] == pytest.approx(f["b"])

    def width(**kw):
        q = predict(noisy_fits, kw.pop("Fr", 3.2), 0.2, **kw)
        return math.log(q["hi"] / q["lo"])
    assert width(level=0.68) < width() < width(level=0.99)
    pe = predict(noisy_fits, 3.2, 0.2, extra_rel_sd=0.2)
    assert (pe["Cd"], pe["lo"], pe["hi"]) == pytest.approx(_hand_interval(f, 3.2, extra=0.2),
                                                           rel=1e-12)
    assert width(extra_rel_sd=0.2) > width()
    # narrowest at the centre of the data in ln Fr, wider at both ends
    centre = math.exp(np.mean(np.log(FRS["cannon_1"])))
    assert width(Fr=centre) < width(Fr=1.6) and width(Fr=centre) < width(Fr=4.4)


def test_interval_shrinks_with_more_seeds():
    three = fit_atlas(records(eps=SYM), STUDY_ATLAS_RANGES)
    six = fit_atlas(records(eps=SYM + SYM), STUDY_ATLAS_RANGES)
    for fr in (0.5, 3.2, 6.0, 10.0):
        p3, p6 = predict(three, fr, 0.0), predict(six, fr, 0.0)
        assert p3["Cd"] == pytest.approx(p6["Cd"], rel=1e-10)
        assert p6["hi"] / p6["lo"] < p3["hi"] / p3["lo"]


def test_prediction_interval_coverage_monte_carlo():
    rng = np.random.default_rng(20240611)
    rng_def = STUDY_ATLAS_RANGES[1:2]
    sd, trials = 0.08, 400
    hit95 = hit68 = 0
    for _ in range(trials):
        fits = fit_atlas(records(eps=(0.0, 0.0, 0.0), alphas=(0.0,), ranges=rng_def,
                                 noise_sd=sd, rng=rng), rng_def)
        fr = rng.uniform(1.6, 4.4)
        new = truth("cannon_1", 0.0, fr) * math.exp(rng.normal(0, sd))   # a new run
        p = predict(fits, fr, 0.0)
        hit95 += p["lo"] <= new <= p["hi"]
        q = predict(fits, fr, 0.0, level=0.68)
        hit68 += q["lo"] <= new <= q["hi"]
    assert 0.92 <= hit95 / trials <= 0.98
    assert 0.61 <= hit68 / trials <= 0.75


def test_range_choice_on_the_shared_bound(sym_fits):
    p = predict(sym_fits, 1.6, 0.0)
    assert p["fit_range"] == "cannon_1" and p["method"] == "cannon"
    assert p["Cd"] == pytest.approx(truth("cannon_1", 0.0, 1.6), rel=1e-10)
    assert abs(p["Cd"] / truth("slow_drag", 0.0, 1.6) - 1) > 0.1     # the two differ
    q = predict(sym_fits, 1.59, 0.0)
    assert q["fit_range"] == "slow_drag"
    assert q["Cd"] == pytest.approx(truth("slow_drag", 0.0, 1.59), rel=1e-10)
    assert predict(sym_fits, 4.4, 0.0)["fit_range"] == "cannon_1"
    assert predict(sym_fits, 4.8, 0.0)["fit_range"] == "cannon_2"
    assert predict(sym_fits, 0.32, 0.0)["fit_range"] == "slow_drag"
    assert predict(sym_fits, 11.2, 0.0)["fit_range"] == "cannon_3"


def test_gap_interpolation_in_ln_fr(noisy_fits):
    left, right = predict(noisy_fits, 4.4, 0.2), predict(noisy_fits, 4.8, 0.2)
    p = predict(noisy_fits, 4.6, 0.2)
    w = math.log(4.6 / 4.4) / math.log(4.8 / 4.4)
    for k in ("Cd", "lo", "hi"):
        expect = math.exp((1 - w) * math.log(left[k]) + w * math.log(right[k]))
        assert p[k] == pytest.approx(expect, rel=1e-12)
    assert min(left["Cd"], right["Cd"]) < p["Cd"] < max(left["Cd"], right["Cd"])
    assert p["fit_range"] == "cannon_1..cannon_2" and "gap 4.4 < Fr < 4.8" in p["interpolation"]
    assert p["a"] * 4.6 ** -p["b"] == pytest.approx(p["Cd"], rel=1e-12)
    # continuous at the gap's ends
    assert predict(noisy_fits, 4.4 + 1e-7, 0.2)["Cd"] == pytest.approx(left["Cd"], rel=1e-6)
    assert predict(noisy_fits, 4.8 - 1e-7, 0.2)["hi"] == pytest.approx(right["hi"], rel=1e-6)
    assert predict(noisy_fits, 7.4, 0.0)["fit_range"] == "cannon_2..cannon_3"


def test_alpha_interpolation(noisy_fits, sym_fits):
    """Between computed alpha_c: ln Cd quadratic through 0, 0.2, 0.4 (Lagrange
    weights), the half-width sum |w_i| h_i of the three nodes'."""
    for fr in (0.8, 3.2, 4.6, 9.0):
        nodes = [predict(noisy_fits, fr, a) for a in (0.0, 0.2, 0.4)]
        assert "none in alpha_c" in nodes[1]["interpolation"]
        assert len(nodes[1]["fits_used"]) in (1, 2) and nodes[1]["fits_used"][0]["alpha_c"] == 0.2
        for alpha in (0.05, 0.25, 0.3, 0.39):
            w = lagrange_weights(np.array([0.0, 0.2, 0.4]), alpha)
            # by hand: w_0 = (x - .2)(x - .4) / ((0 - .2)(0 - .4)), ...
            assert w[0] == pytest.approx((alpha - 0.2) * (alpha - 0.4) / 0.08, rel=1e-12)
            p = predict(noisy_fits, fr, alpha)
            y = sum(wi * math.log(q["Cd"]) for wi, q in zip(w, nodes))
            half = sum(abs(wi) * math.log(q["hi"] / q["lo"]) / 2 for wi, q in zip(w, nodes))
            assert p["Cd"] == pytest.approx(math.exp(y), rel=1e-12)
            assert p["lo"] == pytest.approx(math.exp(y - half), rel=1e-12)
            assert p["hi"] == pytest.approx(math.exp(y + half), rel=1e-12)
            assert "quadratic in alpha_c through 0, 0.2, 0.4" in p["interpolation"]
            assert "no left-one-out estimate" in p["interpolation"]
            assert p["a"] * fr ** -p["b"] == pytest.approx(p["Cd"], rel=1e-12)
            assert sum(u["weight"] for u in p["fits_used"]) == pytest.approx(1.0)
    # at a computed alpha_c: that fit alone, exactly
    f = _row(noisy_fits, 0.2, "cannon_1")
    assert predict(noisy_fits, 3.2, 0.2)["Cd"] == pytest.approx(f["a"] * 3.2 ** -f["b"], rel=1e-12)
    # ln Cd linear in alpha_c in the truth: the interpolation is exact there
    assert predict(sym_fits, 3.2, 0.3)["Cd"] == pytest.approx(truth("cannon_1", 0.3, 3.2),
                                                              rel=1e-10)


def test_alpha_nodes_and_two_value_fallback(sym_fits):
    from postproc.atlas.predict import _alpha_nodes
    al = np.array([0.0, 0.2, 0.5, 1.0])
    assert list(_alpha_nodes(al, 0.1)) == [0.0, 0.2, 0.5]
    assert list(_alpha_nodes(al, 0.35)) == [0.0, 0.2, 0.5]      # 0 nearer than 1
    assert list(_alpha_nodes(al, 0.7)) == [0.2, 0.5, 1.0]
    assert list(_alpha_nodes(np.array([0.0, 1.0]), 0.3)) == [0.0, 1.0]
    two = sym_fits[sym_fits["alpha_c"] != 0.2]
    p = predict(two, 3.2, 0.1)
    assert "linear in alpha_c (only two computed values" in p["interpolation"]
    assert p["Cd"] == pytest.approx(truth("cannon_1", 0.1, 3.2), rel=1e-10)


def test_quadratic_rule_exact_on_a_convex_law():
    """ln Cd quadratic in alpha_c (convex, as the atlas'): the rule recovers it
    where the linear one would overestimate."""
    conv = {0.0: 1.0, 0.2: math.exp(0.04 * 2.0), 0.4: math.exp(0.16 * 2.0)}  # exp(2 alpha^2)
    fits = fit_atlas(runs_frame(records(scale=conv)), STUDY_ATLAS_RANGES)
    for fr, name in ((3.2, "cannon_1"), (9.0, "cannon_3")):
        p = predict(fits, fr, 0.3)
        assert p["Cd"] == pytest.approx(truth(name, 0.3, fr) * math.exp(2 * 0.09), rel=1e-9)
        lin = math.sqrt(predict(fits, fr, 0.2)["Cd"] * predict(fits, fr, 0.4)["Cd"])
        assert lin / p["Cd"] - 1 > 0.015                      # the linear rule's error here


def test_alpha_interpolation_error_widens_only_between_values(noisy_fits):
    chk = pd.DataFrame({"obstacle": ["r44"] * 2, "method": ["cannon"] * 2,
                        "rel_err": [0.05, -0.03]})
    fits = with_alpha_interpolation_error(noisy_fits, chk)
    sd = math.sqrt((math.log(1.05) ** 2 + math.log(0.97) ** 2) / 2)
    assert fits.loc[fits["method"] == "cannon", "alpha_interp_sd_log"].tolist() == pytest.approx([sd] * 9)
    assert fits.loc[fits["method"] == "slow_drag", "alpha_interp_sd_log"].isna().all()
    for alpha in (0.2, 0.3):
        p0, p1 = predict(noisy_fits, 3.2, alpha), predict(fits, 3.2, alpha)
        assert p1["Cd"] == pytest.approx(p0["Cd"], rel=1e-12)
        h0, h1 = math.log(p0["hi"] / p0["Cd"]), math.log(p1["hi"] / p1["Cd"])
        if alpha == 0.2:                                      # a computed value: no term
            assert h1 == pytest.approx(h0, rel=1e-12)
        else:
            assert h1 == pytest.approx(math.hypot(h0, 1.959963984540054 * sd), rel=1e-9)
            assert "left-one-out sd" in p1["interpolation"]


@pytest.mark.parametrize("kw, words", [
    ({"Fr": 12, "alpha_c": 0.0}, ["Fr = 12", "r44, alpha_c 0", "0.32 <= Fr <= 11.2"]),
    ({"Fr": 0.3, "alpha_c": 0.2}, ["Fr = 0.3", "0.32 <= Fr <= 11.2"]),
    ({"Fr": 12, "alpha_c": 0.3}, ["Fr = 12", "0.32 <= Fr <= 11.2", "alpha_c 0.3"]),
    ({"Fr": 3.2, "alpha_c": 0.5}, ["alpha_c = 0.5", "0 <= alpha_c <= 0.4"]),
    ({"Fr": 3.2, "alpha_c": -0.1}, ["alpha_c = -0.1", "0 <= alpha_c <= 0.4"]),
    ({"Fr": 3.2, "alpha_c": 0.2, "obstacle": "r50"}, ["'r50'", "computed: r44"]),
])
def test_out_of_domain_refusals(noisy_fits, kw, words):
    with pytest.raises(OutOfDomain) as ei:
        predict(noisy_fits, **kw)
    assert isinstance(ei.value, ValueError)
    for w in words:
        assert w in str(ei.value)


def test_missing_fit_is_out_of_domain(noisy_fits):
    fits = noisy_fits.copy()
    m = (fits["alpha_c"] == 0.0) & (fits["range"] == "cannon_3")
    fits.loc[m, ["a", "b", "ln_a_var"]] = np.nan
    with pytest.raises(OutOfDomain, match="'cannon_3'.*missing for r44, alpha_c 0"):
        predict(fits, 10.0, 0.0)
    with pytest.raises(OutOfDomain, match="cannon_3"):
        predict(fits, 10.0, 0.1)                     # needed by the alpha interpolation
    with pytest.raises(OutOfDomain, match="cannon_3"):
        predict(fits, 7.4, 0.0)                      # needed by the gap interpolation
    assert predict(fits, 10.0, 0.2)["fit_range"] == "cannon_3"   # other alpha_c unaffected


# ---------------------------------------------------------------------------- force
def test_force_against_hand_computation(noisy_fits):
    p = predict(noisy_fits, 3.2, 0.3)
    q = 0.5 * 2500 * 0.55 * 1.7 ** 2
    f = force(p, h_m=0.03, U_m_s=1.7, Phi=0.55, width_m=0.04, height_m=0.04)
    assert f["S_o_m2"] == pytest.approx(0.04 * 0.03)
    assert f["F_N"] == pytest.approx(q * 0.04 * 0.03 * p["Cd"], rel=1e-12)
    assert f["F_lo_N"] == pytest.approx(q * 0.04 * 0.03 * p["lo"], rel=1e-12)
    assert f["F_hi_N"] == pytest.approx(q * 0.04 * 0.03 * p["hi"], rel=1e-12)
    assert f["area_formula"] == RULE
    g = force(p, 0.03, 1.7, 0.55, 0.04, 0.04, area_rule="max")
    assert g["S_o_m2"] == pytest.approx(0.04 * 0.04)
    w = force(p, 0.03, 1.7, 0.55, 0.04, 0.04, rho_kg_m3=2000,
              area_rule="S_o = (l_o + 2 R_m) * min(h_o, h_e)")
    assert w["S_o_m2"] == pytest.approx((0.04 + 2 * 2.466e-3) * 0.03)
    assert w["F_N"] == pytest.approx(0.5 * 2000 * 0.55 * 1.7 ** 2 * w["S_o_m2"] * p["Cd"])
    with pytest.raises(ValueError, match="Phi"):
        force(p, 0.03, 1.7, 0.8, 0.04, 0.04)
    with pytest.raises(ValueError, match="h_m"):
        force(p, -0.03, 1.7, 0.5, 0.04, 0.04)


# ------------------------------------------------------------------- interpolation check
def test_interpolation_check_leave_one_out():
    chk = interpolation_check(records(), STUDY_ATLAS_RANGES)
    assert set(chk["alpha_c"]) == {0.2}                      # the only inner alpha_c
    assert len(chk) == sum(len(v) for v in FRS.values())     # every (method, Fr) of 0.2
    assert (chk["alpha_below"] == 0.0).all() and (chk["alpha_above"] == 0.4).all()
    # ln-linear truth: the prediction is exact; the computed mean of the seeds is the
    # truth times mean(exp(eps)) (arithmetic mean of lognormal factors)
    bias = np.mean(np.exp(SYM))
    assert np.allclose(chk["rel_err"], 1 / bias - 1, rtol=0, atol=1e-9)
    assert chk["inside"].all() and (chk["note"] == "").all()
    assert set(chk.loc[chk["method"] == "slow_drag", "fit_range"]) == {"slow_drag"}
    bad = interpolation_check(records(scale={0.2: 1.5}), STUDY_ATLAS_RANGES)
    assert np.allclose(bad["rel_err"], 1 / (1.5 * bias) - 1, rtol=0, atol=1e-9)
    assert not bad["inside"].any()


# ------------------------------------------------------------------------------ plot
def test_plot_atlas_writes_png_and_svg(tmp_path, noisy_fits):
    rng = np.random.default_rng(3)
    atlas = aggregate(records(noise_sd=0.05, rng=rng))
    png, svg = tmp_path / "atlas.png", tmp_path / "atlas.svg"
    out = plot_atlas(atlas, noisy_fits, png, svg)
    assert out == [str(png), str(svg)]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    text = svg.read_text()
    for label in ("Holzinger", "Thibert", "Swiss guideline", "published", "alpha_c = 0.2"):
        assert label in text
    refs = {r["label"]: r for r in PUBLISHED_REFERENCES}
    assert refs["Thibert et al. 2008"]["a"] == pytest.approx(21.6)
    assert refs["Holzinger & Hübl 2004"]["b"] == 1.2


# ------------------------------------------------------------------------------ CLI
def _run(capsys, *args):
    rc = main(["cd", *map(str, args)])
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cli_text_and_json(capsys, fits_csv, noisy_fits):
    p = predict(noisy_fits, 3.2, 0.3)
    rc, out, _ = _run(capsys, "--Fr", 3.2, "--alpha-c", 0.3, "--atlas", fits_csv)
    assert rc == 0
    assert f"Cd = {p['Cd']:.4g}" in out and f"{p['lo']:.4g} .. {p['hi']:.4g}" in out
    assert "range cannon_1" in out and "between the computed 0.2 and 0.4" in out
    rc, out, _ = _run(capsys, "--Fr", 3.2, "--alpha-c", 0.3, "--atlas", fits_csv, "--json")
    d = json.loads(out)
    assert rc == 0 and {"Cd", "lo", "hi", "Fr", "alpha_c", "fit_range"} <= set(d)
    assert d["Cd"] == pytest.approx(p["Cd"], rel=1e-9) and d["fit_range"] == "cannon_1"
    assert "F_N" not in d


def test_cli_out_of_domain(capsys, fits_csv):
    rc, out, err = _run(capsys, "--Fr", 12, "--alpha-c", 0.0, "--atlas", fits_csv)
    assert rc == 2 and out == ""
    assert "0.32 <= Fr <= 11.2" in err and "Fr = 12" in err
    rc, _, err = _run(capsys, "--Fr", 3, "--alpha-c", 0.9, "--atlas", fits_csv)
    assert rc == 2 and "0 <= alpha_c <= 0.4" in err


def test_cli_force_from_U_and_h(capsys, fits_csv, noisy_fits):
    h, U, phi = 0.03, 1.7, 0.55
    rc, out, _ = _run(capsys, "--alpha-c", 0.2, "--h", h, "--U", U, "--phi", phi,
                      "--atlas", fits_csv, "--json")
    d = json.loads(out)
    fr = U / math.sqrt(9.81 * h)
    assert rc == 0 and d["Fr"] == pytest.approx(fr, rel=1e-12)
    p = predict(noisy_fits, fr, 0.2)
    hand = 0.5 * 2500 * phi * U ** 2 * (0.04 * min(0.04, h))
    assert d["F_N"] == pytest.approx(hand * p["Cd"], rel=1e-9)
    assert d["F_lo_N"] == pytest.approx(hand * p["lo"], rel=1e-9)
    assert d["F_hi_N"] == pytest.approx(hand * p["hi"], rel=1e-9)
    assert d["S_o_m2"] == pytest.approx(0.0012)
    # --Fr agreeing within 1 %, explicit width and density, text output
    # another width is the width study's obstacle of that width (w6, 6 x 4 cm), whose shape
    # ratio was measured at Fr 4.8 only: refused at this Fr, or answered under --extrapolate
    flow = ["--Fr", round(fr, 3), "--alpha-c", 0.2, "--h", h, "--U", U, "--phi", phi, "--rho", 2000,
            "--atlas", fits_csv]
    args = [*flow, "--width", 0.06]
    rc, out, err = _run(capsys, *args)
    assert rc == 2 and "Fr_ratio = 3.13" in err and "outside the computed 4.8 .. 4.8" in err
    rc, out, _ = _run(capsys, *args, "--extrapolate")
    assert rc == 0 and "the computed obstacle w6" in out and "WARNING: EXTRAPOLATED" in out
    assert "S_o = l_o * min(h_o, h_e)" in out
    rc, out, _ = _run(capsys, *args, "--extrapolate", "--json")
    d = json.loads(out)
    assert rc == 0 and d["obstacle"] == "w6"
    assert d["F_N"] == pytest.approx(0.5 * 2000 * phi * U ** 2 * 0.06 * h * d["Cd"], rel=1e-12)
    # r48 (8 x 4 cm) was measured at Fr 2.5-7.2 too: answered at this Fr, no warning
    rc, out, err = _run(capsys, *flow, "--width", 0.08)
    assert rc == 0 and "the computed obstacle r48" in out and "EXTRAPOLATED" not in out, err


@pytest.mark.parametrize("args, words", [
    (["--Fr", "3.2", "--U", "1.7", "--h", "0.03"], ["--Fr 3.2", "disagrees", "--U 1.7"]),
    (["--Fr", "3", "--h", "-0.01"], ["--h", "h must be in (0, infinity) m"]),
    (["--Fr", "3", "--h", "0.03", "--U", "1.6", "--phi", "0.8"], ["--phi", "(0, 0.74]"]),
    (["--Fr", "3", "--alpha-c", "-0.1"], ["--alpha-c", "[0, infinity)"]),
    (["--U", "1.7"], ["--Fr, or both --U and --h"]),
    (["--Fr", "3", "--phi", "0.5"], ["--h, --U and --phi"]),
])
def test_cli_bad_arguments(capsys, fits_csv, args, words):
    if "--alpha-c" not in args:
        args = args + ["--alpha-c", "0.2"]
    with pytest.raises(SystemExit) as ei:
        main(["cd", "--atlas", str(fits_csv), *args])
    assert ei.value.code == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err


def test_cli_atlas_file_lookup(capsys, tmp_path, monkeypatch, noisy_fits):
    rc, _, err = _run(capsys, "--Fr", 3, "--alpha-c", 0, "--atlas", tmp_path / "none.csv")
    assert rc == 2 and "not found" in err
    (tmp_path / "data").mkdir()
    noisy_fits.to_csv(tmp_path / "data" / "cd_atlas_fits.csv", index=False)
    monkeypatch.chdir(tmp_path)
    rc, out, _ = _run(capsys, "--Fr", 3, "--alpha-c", 0)       # the default, here
    assert rc == 0 and out.startswith("Cd = ")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert find_atlas("data/cd_atlas_fits.csv", root=tmp_path) == \
        tmp_path / "data" / "cd_atlas_fits.csv"                # falls back to the root
    assert find_atlas("data/cd_atlas_fits.csv", root=elsewhere) is None


@pytest.fixture
def choices_csv(tmp_path):
    """A cohesive choices table at the synthetic atlas' Fr: cannon 2.5 and 4.8 at
    alpha_c 0.2 and 0.4 (band 0.1 at Fr 2.5, alpha 0.2 and 0.4), slow drag 1.0."""
    rows = []
    for method, fr, alpha, rel in (("cannon", 2.5, 0.2, -0.10), ("cannon", 2.5, 0.4, 0.07),
                                   ("cannon", 4.8, 0.2, 0.03), ("cannon", 4.8, 0.4, 0.05),
                                   ("slow_drag", 1.0, 0.2, 0.04), ("slow_drag", 1.0, 0.4, 0.06)):
        for choice, is_open, r in (("tangential_k1", True, rel), ("rolling", True, rel / 2),
                                   ("timestep", False, 0.5)):
            rows.append(choice_row(choice, method, fr, alpha, r, is_open=is_open))
    p = tmp_path / "cohesive_choices.csv"
    pd.DataFrame(rows).to_csv(p, index=False)
    return p


def test_cli_model_band_widens_by_the_formula(capsys, fits_csv, choices_csv, noisy_fits):
    p = predict(noisy_fits, 3.2, 0.3)
    base = ["--Fr", 3.2, "--alpha-c", 0.3, "--atlas", fits_csv, "--choices", choices_csv]
    rc, out, _ = _run(capsys, *base, "--model-band", "--json")
    d = json.loads(out)
    # Fr 3.2 nearest 2.5 in ln Fr; alpha 0.3 between 0.2 and 0.4: the larger band, 0.10
    assert rc == 0 and d["model_band_rel"] == pytest.approx(0.10)
    assert d["model_band_choice"] == "tangential_k1"
    assert d["model_band_Fr_measured_at"] == 2.5 and d["model_band_alpha_c_measured_at"] == 0.2
    assert d["Cd"] == pytest.approx(p["Cd"], rel=1e-12)
    assert math.log(d["hi"] / d["Cd"]) == pytest.approx(math.log(p["hi"] / p["Cd"]) + math.log(1.1),
                                                        rel=1e-12)
    assert math.log(d["Cd"] / d["lo"]) == pytest.approx(math.log(p["Cd"] / p["lo"]) + math.log(1.1),
                                                        rel=1e-12)
    assert (d["lo_seed_fit"], d["hi_seed_fit"]) == pytest.approx((p["lo"], p["hi"]), rel=1e-12)
    # the text
    rc, out, _ = _run(capsys, *base, "--model-band")
    assert rc == 0 and f"{d['lo']:.4g} .. {d['hi']:.4g}" in out
    assert "model-choice band included: ±10 %" in out and "tangential_k1" in out
    # the force's interval follows
    rc, out, _ = _run(capsys, *base, "--model-band", "--json", "--h", 0.03, "--U", 1.7,
                      "--phi", 0.55, "--Fr", 1.7 / math.sqrt(9.81 * 0.03))
    d = json.loads(out)
    assert d["F_hi_N"] / d["F_N"] == pytest.approx(d["hi"] / d["Cd"], rel=1e-12)


def test_cli_model_band_left_out_says_so(capsys, fits_csv, choices_csv, noisy_fits):
    p = predict(noisy_fits, 3.2, 0.3)
    base = ["--Fr", 3.2, "--alpha-c", 0.3, "--atlas", fits_csv, "--choices", choices_csv]
    rc, out, _ = _run(capsys, *base)
    assert rc == 0 and f"{p['lo']:.4g} .. {p['hi']:.4g}" in out
    assert "model-choice band not included (--model-band): ±10 %" in out
    rc, out, _ = _run(capsys, *base, "--json")
    d = json.loads(out)
    assert not any(k.startswith("model_band") for k in d) and d["hi"] == pytest.approx(p["hi"])
    # dry: no line
    rc, out, _ = _run(capsys, "--Fr", 3.2, "--alpha-c", 0, "--atlas", fits_csv,
                      "--choices", choices_csv)
    assert rc == 0 and "model-choice band" not in out


def test_cli_model_band_dry_unchanged(capsys, fits_csv, choices_csv, noisy_fits):
    p = predict(noisy_fits, 3.2, 0.0)
    rc, out, _ = _run(capsys, "--Fr", 3.2, "--alpha-c", 0, "--atlas", fits_csv,
                      "--choices", choices_csv, "--model-band", "--json")
    d = json.loads(out)
    assert rc == 0 and d["model_band_rel"] == 0.0 and d["model_band_choice"] == ""
    assert (d["lo"], d["hi"]) == pytest.approx((p["lo"], p["hi"]), rel=1e-12)
    assert "cohesive runs only" in d["model_band_rule"]


def test_cli_model_band_missing_table(capsys, fits_csv, tmp_path):
    missing = tmp_path / "no_choices.csv"
    rc, out, err = _run(capsys, "--Fr", 3.2, "--alpha-c", 0.3, "--atlas", fits_csv,
                        "--choices", missing, "--model-band")
    assert rc == 2 and out == ""
    assert str(missing) in err and "snakemake cohesive_choices" in err
    assert "make cohesive-choices" in err
    # without the flag a missing table is no error, and no line
    rc, out, _ = _run(capsys, "--Fr", 3.2, "--alpha-c", 0.3, "--atlas", fits_csv,
                      "--choices", missing)
    assert rc == 0 and "model-choice band" not in out


def test_cli_model_band_method_not_in_table(capsys, fits_csv, choices_csv):
    t = pd.read_csv(choices_csv)
    t[t["method"] == "cannon"].to_csv(choices_csv, index=False)
    rc, _, err = _run(capsys, "--Fr", 0.64, "--alpha-c", 0.2, "--atlas", fits_csv,
                      "--choices", choices_csv, "--model-band")
    assert rc == 2 and "'slow_drag'" in err and "no band rows" in err


def test_fits_csv_round_trip(fits_csv, noisy_fits):
    back = pd.read_csv(fits_csv)
    for fr, alpha in ((0.5, 0.0), (1.6, 0.1), (4.6, 0.3), (10.0, 0.4)):
        p, q = predict(noisy_fits, fr, alpha), predict(back, fr, alpha)
        assert (p["Cd"], p["lo"], p["hi"]) == pytest.approx((q["Cd"], q["lo"], q["hi"]),
                                                            rel=1e-12)
