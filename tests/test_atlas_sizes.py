"""A user's --width / --height maps onto the computed obstacles (issue 32 item 1):
a computed size is that obstacle, a size inside the width or height study an
obstacle made between its two neighbours (with the rule's own error), anything
else refused, never r44's Cd on another area."""
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from postproc import cli
from postproc.atlas import OutOfDomain
from postproc.atlas.sizes import obstacle_for_size, series, series_loo

ROOT = Path(__file__).resolve().parent.parent
TABLE = cli.read_published(ROOT / "data" / "cd_obstacles.csv", "obstacles")


@pytest.mark.parametrize("w,h,name", [(0.10, 0.04, "wide"), (0.04, 0.04, "r44"), (0.08, 0.03, "r38"),
                                      (0.02, 0.04, "w2"), (0.04, 0.12, "tall"), (0.0404, 0.0398, "r44")])
def test_a_computed_size_is_that_obstacle(w, h, name):
    m = obstacle_for_size(TABLE, w, h)
    assert m["computed"] and m["obstacle"] == name and m["table"] is TABLE


def _at(table, obstacle, alpha_c, Fr=4.8):
    """The one row of ``obstacle`` at (alpha_c, Fr)."""
    rows = table[(table["obstacle"] == obstacle) & (table["alpha_c"] == alpha_c) & (table["Fr"] == Fr)]
    assert len(rows) == 1, (obstacle, alpha_c, Fr)
    return rows.iloc[0]


def test_a_size_between_two_computed_ones_of_a_study():
    m = obstacle_for_size(TABLE, 0.05, 0.04)
    assert not m["computed"] and "r44" in m["text"] and "w6" in m["text"]
    row = m["table"][m["table"]["obstacle"] == m["obstacle"]].set_index("alpha_c")
    # w6 ran at Fr 4.8 only: the made obstacle is of Fr 4.8 only, though r44 ran at 2.5 and 7.2 too
    assert set(row["Fr"]) == {4.8}
    w = math.log(0.05 / 0.04) / math.log(0.06 / 0.04)
    for a in (0.0, 0.5, 1.0):
        cd = {n: float(_at(TABLE, n, a)["Cd"]) for n in ("r44", "w6")}
        assert row.loc[a, "Cd"] == pytest.approx(math.exp((1 - w) * math.log(cd["r44"]) + w * math.log(cd["w6"])))
        assert row.loc[a, "width_m"] == 0.05 and row.loc[a, "height_m"] == 0.04
    # the height study likewise: 7 cm between h6 and h8
    m = obstacle_for_size(TABLE, 0.04, 0.07)
    assert not m["computed"] and "h6" in m["text"] and "h8" in m["text"]


def test_the_rule_error_enters_the_seed_sd_and_vanishes_at_a_computed_size():
    s = series(TABLE, "width")
    loo = series_loo(s)
    sd_loo = float(np.sqrt(np.mean(loo["ln_err"] ** 2)))
    assert set(loo["obstacle"]) == {"r44", "w6", "r48"}                     # the inner sizes
    mid = math.sqrt(0.04 * 0.06)                                           # w = 1/2 in ln l_o
    m = obstacle_for_size(TABLE, mid, 0.04)
    row = _at(m["table"], m["obstacle"], 0.0)
    r44, w6 = (_at(TABLE, n, 0.0) for n in ("r44", "w6"))
    rel = 0.5 * r44["Cd_sd"] / r44["Cd"] + 0.5 * w6["Cd_sd"] / w6["Cd"]
    n = min(r44["n_seeds"], w6["n_seeds"])
    assert (row["Cd_sd"] / row["Cd"]) ** 2 / n == pytest.approx(rel ** 2 / n + sd_loo ** 2, rel=1e-9)


def test_series_loo_is_zero_on_a_power_law_of_size():
    rows = [{"obstacle": f"o{i}", "studies": "width", "shape": "flat", "width_m": w, "height_m": 0.04,
             "alpha_c": 0.0, "Cd": 2.0 * (w / 0.04) ** -0.4, "Cd_sd": 0.01, "n_seeds": 3, "Fr": 4.8}
            for i, w in enumerate([0.02, 0.03, 0.05, 0.08])]
    rows.append({**rows[0], "obstacle": "r44", "width_m": 0.04, "Cd": 2.0})
    loo = series_loo(series(pd.DataFrame(rows), "width"))
    assert len(loo) == 3 and np.abs(loo["ln_err"]).max() < 1e-12


def test_a_size_is_mixed_at_each_Fr_both_neighbours_ran_and_the_loo_keeps_Fr_apart():
    """Sizes computed at two Fr (a power law in l_o whose prefactor differs by Fr): the
    made obstacle has a row at each, each mixed from its own Fr, and the left-out
    check compares like with like (zero error on the exact power law)."""
    rows = []
    for fr, a in ((2.5, 3.0), (4.8, 2.0)):
        for i, w in enumerate([0.02, 0.04, 0.08]):
            rows.append({"obstacle": "r44" if w == 0.04 else f"o{i}", "studies": "width", "shape": "flat",
                         "width_m": w, "height_m": 0.04, "alpha_c": 0.0, "Cd": a * (w / 0.04) ** -0.4,
                         "Cd_sd": 0.01, "n_seeds": 3, "Fr": fr, "h_o_over_h_e": 1.0})
    table = pd.DataFrame(rows)
    loo = series_loo(series(table, "width"))
    assert sorted(loo["Fr"]) == [2.5, 4.8] and np.abs(loo["ln_err"]).max() < 1e-12
    m = obstacle_for_size(table, 0.03, 0.04)
    made = m["table"][m["table"]["obstacle"] == m["obstacle"]].set_index("Fr")
    for fr, a in ((2.5, 3.0), (4.8, 2.0)):
        assert made.loc[fr, "Cd"] == pytest.approx(a * 0.75 ** -0.4, rel=1e-12)


@pytest.mark.parametrize("w,h,words", [
    (0.2, 0.04, "l_o = 0.2 m is outside the width study: 0.02 <= l_o <= 0.1"),
    (0.01, 0.04, "outside the width study"),
    (0.04, 0.2, "h_o = 0.2 m is outside the height study"),
    (0.06, 0.07, "vary one size at a time"),
])
def test_sizes_no_study_holds_are_refused(w, h, words):
    with pytest.raises(OutOfDomain, match=words):
        obstacle_for_size(TABLE, w, h)


def _cd(capsys, *argv):
    rc = cli.main(["cd", *argv, "--json"])
    out = capsys.readouterr()
    return rc, (json.loads(out.out) if rc == 0 else out.err)


def test_cli_width_is_the_computed_obstacle_not_r44_on_another_area(capsys):
    flow = ("--h", "0.04", "--U", "3.0", "--phi", "0.5")
    rc, p = _cd(capsys, "--alpha-c", "0", "--width", "0.1", *flow)
    rc2, q = _cd(capsys, "--alpha-c", "0", "--obstacle", "wide", *flow)
    assert rc == rc2 == 0 and p["obstacle"] == "wide" and "computed obstacle wide" in p["size_note"]
    assert (p["Cd"], p["F_N"]) == pytest.approx((q["Cd"], q["F_N"]), rel=1e-12)
    rc, r = _cd(capsys, "--alpha-c", "0", *flow)                          # r44 on a 10 cm area: not the answer
    assert rc == 0 and abs(p["Cd"] / r["Cd"] - 1) > 0.1
    rc, b = _cd(capsys, "--alpha-c", "0.5", "--width", "0.05", "--Fr", "4.8")   # no force asked: still mapped
    assert rc == 0 and b["obstacle"] == "width_0.05m" and b["geometry"]["width_m"] == 0.05
    rc, err = _cd(capsys, "--alpha-c", "0", "--width", "0.2", *flow)
    assert rc == 2 and "outside the width study" in err
    rc, x = _cd(capsys, "--alpha-c", "0", "--width", "0.2", "--extrapolate", *flow)
    assert rc == 0 and x["obstacle"] == "r44" and x["extrapolated"]       # warned and widened
    rc, err = _cd(capsys, "--alpha-c", "0", "--width", "0.06", "--height", "0.07", "--Fr", "4.8")
    assert rc == 2 and "vary one size at a time" in err
