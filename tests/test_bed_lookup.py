"""The slow drag's Cd on another bed depth (postproc.atlas.bed): the atlas' Cd
times the bed study's ratio, with its interval; the look-up's use of it
(``cd --h`` on a bed the atlas did not run). Stand-in tables for the rules,
the committed data/slow_drag_bed.csv for the look-up."""
import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from conftest import ROOT
from postproc.atlas import OutOfDomain
from postproc.atlas import bed as B

REF_X = 4 / 3


def _table(ratio, sd_rel=0.02, xs=(0.75, 1.0, REF_X, 2.0), frs=(0.6, 1.6), alphas=(0.0, 1.0), n=3):
    """A bed study: Cd = 10 (1 + alpha_c) Fr^-1.5 ratio(x, Fr, alpha_c) with a relative sd
    sd_rel; the reference bed's rows named as the atlas' runs."""
    rows = []
    for x in xs:
        for fr in frs:
            for a in alphas:
                cd = 10 * (1 + a) * fr ** -1.5 * ratio(x, fr, a)
                runs = ";".join(("atlas_" if x == REF_X else "bed_") + f"r{s}" for s in range(n))
                rows.append({"h_o_over_h_e": x, "Fr": fr, "alpha_c": a, "n_seeds": n, "Cd": cd,
                             "Cd_sd": sd_rel * cd, "Cd_S_max": cd / x, "Cd_S_max_sd": sd_rel * cd / x,
                             "runs": runs})
    return pd.DataFrame(rows)


def test_at_a_computed_depth_the_ratio_is_the_studys_with_the_seeds_sd():
    t = _table(lambda x, fr, a: x ** 0.5 * (1 + 0.1 * a))
    for x in (0.75, 1.0, 2.0):
        r = B.bed_ratio(t, x, 0.6, 1.0)
        assert r["ratio"] == pytest.approx(math.sqrt(x / REF_X), rel=1e-12)
        # the two seed means' sd in ln, sqrt(2 sd_rel^2 / n), and no rule's error at a computed point
        assert r["sd_ln"] == pytest.approx(math.sqrt(2 * 0.02 ** 2 / 3), rel=1e-12)
        assert r["outside"] is None and r["dof"] == 2
    ref = B.bed_ratio(t, REF_X, 1.6, 0.0)
    assert ref["ratio"] == 1.0 and ref["sd_ln"] == 0.0          # the atlas' own bed: nothing added
    assert B.bed_ratio(t, 1.005, 0.6, 0.0)["ratio"] == pytest.approx(math.sqrt(1 / REF_X), rel=1e-12)


def test_between_depths_ln_ratio_is_linear_in_ln_x_with_the_left_out_error():
    t = _table(lambda x, fr, a: x ** 0.5)                 # a power law: the rule is exact on it
    loo = B.bed_depth_check(t)
    assert len(loo) == 2 * 2 * 2 and np.allclose(loo["ln_err"], 0, atol=1e-12)
    x = 1.6
    r = B.bed_ratio(t, x, 0.6, 0.0)
    assert r["ratio"] == pytest.approx(math.sqrt(x / REF_X), rel=1e-12) and r["sd_loo"] == pytest.approx(0, abs=1e-12)
    # a bed with a minimum at x = 1 (as the study's): the rule's error from the left-out depths
    t = _table(lambda x, fr, a: 1 + 0.5 * math.log(x) ** 2)
    loo = B.bed_depth_check(t)
    sd_loo = math.sqrt(np.mean(loo["ln_err"] ** 2))
    w = math.log(1.2 / 1.0) / math.log(REF_X / 1.0)
    r = B.bed_ratio(t, 1.2, 1.6, 1.0)
    y = (1 - w) * math.log(1 / (1 + 0.5 * math.log(REF_X) ** 2))
    assert math.log(r["ratio"]) == pytest.approx(y, rel=1e-12) and r["sd_loo"] == pytest.approx(sd_loo)
    seeds = (1 - w) * 2 * 0.02 ** 2 / 3                   # the reference's own node adds none
    assert r["sd_ln"] ** 2 == pytest.approx(seeds + (sd_loo * 4 * w * (1 - w)) ** 2, rel=1e-9)
    # continuous at the computed depths
    for x in (1.0, REF_X):
        assert B.bed_ratio(t, x * 1.0101, 0.6, 0.0)["ratio"] == pytest.approx(B.bed_ratio(t, x, 0.6, 0.0)["ratio"],
                                                                              rel=0.01)


def test_between_fr_and_alpha_c_bilinear_with_the_stated_rule_error():
    t = _table(lambda x, fr, a: x ** (0.2 + 0.1 * a) * fr ** (0.05 * (x - REF_X)))
    x, fr, a = 2.0, 1.0, 0.5
    u, v = math.log(fr / 0.6) / math.log(1.6 / 0.6), a
    node = {(f, al): math.log(B.bed_ratio(t, x, f, al)["ratio"]) for f in (0.6, 1.6) for al in (0.0, 1.0)}
    want = ((1 - u) * (1 - v) * node[0.6, 0.0] + u * (1 - v) * node[1.6, 0.0]
            + (1 - u) * v * node[0.6, 1.0] + u * v * node[1.6, 1.0])
    r = B.bed_ratio(t, x, fr, a)
    assert math.log(r["ratio"]) == pytest.approx(want, rel=1e-12)
    d_fr = (1 - v) * abs(node[1.6, 0.0] - node[0.6, 0.0]) + v * abs(node[1.6, 1.0] - node[0.6, 1.0])
    d_al = (1 - u) * abs(node[0.6, 1.0] - node[0.6, 0.0]) + u * abs(node[1.6, 1.0] - node[1.6, 0.0])
    seeds = 2 * 0.02 ** 2 / 3
    assert r["sd_ln"] ** 2 == pytest.approx(seeds + (2 * u * (1 - u) * d_fr) ** 2 + (2 * v * (1 - v) * d_al) ** 2,
                                            rel=1e-9)
    assert "an assumption" in r["text"]


def test_outside_the_studys_fr_it_is_carried_and_named_alpha_c_never():
    t = _table(lambda x, fr, a: x ** 0.5)
    r = B.bed_ratio(t, 2.0, 0.4, 0.0)
    assert r["ratio"] == pytest.approx(B.bed_ratio(t, 2.0, 0.6, 0.0)["ratio"], rel=1e-12)
    assert r["outside"] == {"number": "Fr_bed", "value": 0.4, "lo": 0.6, "hi": 1.6, "factor": pytest.approx(0.4 / 0.6)}
    assert B.bed_ratio(t, 2.0, 0.595, 0.0)["outside"] is None         # within FR_MATCH_REL: that Fr's
    with pytest.raises(OutOfDomain, match=r"alpha_c = 1.5 is outside the bed study's 0 .. 1"):
        B.bed_ratio(t, 2.0, 1.0, 1.5)
    with pytest.raises(OutOfDomain, match="no row of the reference's bed"):
        B.bed_depths(t.assign(runs="bed_r0"))


def test_apply_adds_the_intervals_in_quadrature():
    t = _table(lambda x, fr, a: x ** 0.5)
    p = {"Cd": 20.0, "lo": 18.0, "hi": 22.0, "a": 10.0, "Fr": 1.0, "alpha_c": 0.0, "interpolation": "atlas"}
    out = B.apply_bed_ratio(p, t, 2.0, level=0.95)
    br = B.bed_ratio(t, 2.0, 1.0, 0.0)
    q = stats.t.ppf(0.975, 2) * br["sd_ln"]
    assert out["Cd"] == pytest.approx(20 * br["ratio"]) and out["a"] == pytest.approx(10 * br["ratio"])
    assert math.log(out["hi"] / out["Cd"]) == pytest.approx(math.hypot(math.log(22 / 20), q))
    assert math.log(out["Cd"] / out["lo"]) == pytest.approx(math.hypot(math.log(20 / 18), q))
    assert out["h_o_over_h_e"] == 2.0 and out["bed_outside"] is None and out["interpolation"].endswith("; atlas")


# ---------------------------------------------------------------- the look-up on the committed tables
def _cd(*args):
    from postproc.cli import main
    import contextlib
    import io
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(["cd", *map(str, args)])
    return rc, out.getvalue(), err.getvalue()


def _bed():
    return pd.read_csv(ROOT / "data" / "slow_drag_bed.csv")


def test_cd_on_a_computed_bed_gives_the_bed_studys_cd():
    """At a bed the study computed, at its Fr and alpha_c, the answer is the atlas' Cd
    on its own bed times that bed's measured ratio to the reference's."""
    bed = _bed()
    ref = bed[B._reference_rows(bed)].set_index(["Fr", "alpha_c"])["Cd"]
    for row in bed[~B._reference_rows(bed)].itertuples():
        rc, out, err = _cd("--Fr", row.Fr, "--alpha-c", row.alpha_c, "--h", 0.03, "--method", "slow_drag", "--json")
        own = json.loads(out)
        h = 0.04 / row.h_o_over_h_e
        rc, out, err = _cd("--Fr", row.Fr, "--alpha-c", row.alpha_c, "--h", h, "--method", "slow_drag", "--json")
        assert rc == 0, err
        p = json.loads(out)
        assert p["Cd"] == pytest.approx(own["Cd"] * row.Cd / ref[row.Fr, row.alpha_c], rel=1e-9), row
        assert p["lo"] < p["Cd"] < p["hi"] and p["h_o_over_h_e"] == pytest.approx(row.h_o_over_h_e)
        assert "bed ratio" in p["interpolation"]


def test_cd_keeps_the_atlas_bed_and_refuses_past_the_studys_depths_and_fr():
    rc, out, err = _cd("--Fr", 0.6, "--alpha-c", 0, "--h", 0.03, "--json")      # the atlas' own bed
    assert rc == 0, err
    own = json.loads(out)
    assert "bed_ratio" not in own
    xs, _ = B.bed_depths(_bed())
    rc, out, err = _cd("--Fr", 0.6, "--alpha-c", 0, "--h", 0.01)
    assert rc == 2 and "h_o_over_h_e = 4" in err and f"{xs.min():.3g} .. {xs.max():.3g}" in err
    rc, out, err = _cd("--Fr", 0.4, "--alpha-c", 0, "--h", 0.04)
    assert rc == 2 and "Fr_bed = 0.4" in err and "--extrapolate" in err
    rc, out, err = _cd("--Fr", 0.4, "--alpha-c", 0, "--h", 0.04, "--extrapolate", "--json")
    assert rc == 0 and json.loads(out)["extrapolated"].startswith("EXTRAPOLATED")
    # without the bed study's table: refused as before, saying where the table comes from
    rc, out, err = _cd("--Fr", 0.6, "--alpha-c", 0, "--h", 0.04, "--bed", "no/such.csv")
    assert rc == 2 and "h_o_over_h_e = 1" in err and "make slow-drag-bed" in err


def test_cd_force_and_area_on_another_bed_take_the_asked_depth():
    h = 0.045                                               # the obstacle under the bed's top
    U = 0.6 * math.sqrt(9.81 * h)
    rc, out, err = _cd("--alpha-c", 0, "--h", h, "--U", U, "--phi", 0.59, "--json")
    assert rc == 0, err
    p = json.loads(out)
    assert p["S_o_m2"] == pytest.approx(0.04 * 0.04)        # l_o min(h_o, h_e)
    assert p["F_N"] == pytest.approx(0.5 * 2500 * 0.59 * U ** 2 * 0.04 * 0.04 * p["Cd"], rel=1e-9)
    rc, out, err = _cd("--alpha-c", 0, "--h", h, "--U", U, "--phi", 0.59, "--area", "max", "--json")
    mx = json.loads(out)
    assert rc == 0 and mx["Cd"] / p["Cd"] == pytest.approx(0.04 / h, rel=1e-12)
    assert mx["F_N"] == pytest.approx(p["F_N"], rel=1e-9)    # one force, two conventions
