"""The look-up knows its domain (issue 32 item 1): the atlas' domain in
dimensionless numbers (data/atlas/domain.csv from the run records), every query
number outside it refused with exit 2 naming it, its value and the domain, and
--extrapolate answering with a warning and the documented widening."""
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline import atlas_runs as R
from postproc.atlas import domain as D

ROOT = Path(__file__).resolve().parent.parent


def cd(*args):
    p = subprocess.run([sys.executable, "-m", "postproc", "cd", *map(str, args)], capture_output=True, text=True,
                       cwd=ROOT, timeout=120)
    return p.returncode, p.stdout, p.stderr


def test_the_domain_table_is_what_the_records_ran():
    recs = R.load_records(sorted((ROOT / "data" / "atlas" / "runs").glob("atlas_*.json")))
    t = D.domain_table(recs).set_index("method")
    d = 2 * 2.466e-3
    c, s = t.loc["cannon"], t.loc["slow_drag"]
    assert (c["Fr_min"], c["Fr_max"], s["Fr_min"], s["Fr_max"]) == (1.6, 11.2, 0.32, 1.6)
    assert c["h_over_d_min"] == pytest.approx(0.04 / d) and c["h_o_over_h_e_min"] == c["h_o_over_h_e_max"] == 1.0
    assert c["l_o_over_d_min"] == pytest.approx(0.04 / d) and c["blockage_min"] == pytest.approx(0.2)
    # the slow drag's bed: 3.0 cm on the obstacle's path (h_o / h_e about 1.33)
    assert 1.30 < s["h_o_over_h_e_min"] <= s["h_o_over_h_e_max"] < 1.37
    assert s["n_runs"] == 48 and c["n_runs"] == 120


def test_the_widening_rule():
    assert D.widening([]) == 1.0
    assert D.widening([{"factor": 2.0}]) == pytest.approx(1 + 2 * math.log(2))
    assert D.widening([{"factor": 0.5}, {"factor": 2.0}]) == pytest.approx(1 + 4 * math.log(2))


@pytest.mark.parametrize("args,names", [
    (["--Fr", 4.8, "--h", 0.01], ["h_o_over_h_e = 4"]),                                 # two grains deep
    (["--Fr", 3, "--h", 0.04, "--d", 0.0005], ["h_over_d = 80", "l_o_over_d = 80"]),    # fine grains
    (["--Fr", 3, "--channel-width", 2.0], ["blockage = 0.02"]),
    (["--Fr", 4.8, "--h", 0.04, "--U", 3, "--phi", 0.5, "--width", 0.2], ["l_o = 0.2 m is outside the width study"]),
    (["--Fr", 4.8, "--obstacle", "w2", "--h", 0.04, "--U", 3, "--phi", 0.5, "--width", 0.1], ["l_o_m = 0.1"]),
])
def test_a_query_outside_is_refused_naming_each_number(args, names):
    rc, out, err = cd("--alpha-c", 0, *args)
    assert rc == 2 and out == ""
    assert "out of the atlas' domain" in err and "--extrapolate" in err
    for n in names:
        assert n in err, err


def test_inside_answers_and_says_what_it_checked():
    rc, out, err = cd("--Fr", 3, "--alpha-c", 0, "--h", 0.04, "--d", 0.005, "--channel-width", 0.2)
    assert rc == 0, err
    assert "domain: checked: h_over_d = 8, l_o_over_d = 8, h_o_over_h_e = 1, blockage = 0.2" in out
    rc, out, err = cd("--Fr", 3, "--alpha-c", 0)
    assert rc == 0 and "not checked: h_over_d, l_o_over_d, h_o_over_h_e, blockage" in out


def test_extrapolate_widens_by_the_rule_and_warns():
    base = ["--Fr", 4.8, "--alpha-c", 0, "--h", 0.02, "--json"]
    rc, out, err = cd(*base)
    assert rc == 2
    inside = json.loads(cd("--Fr", 4.8, "--alpha-c", 0, "--json")[1])
    rc, out, err = cd(*base, "--extrapolate")
    assert rc == 0, err
    p = json.loads(out)
    k = 1 + 2 * math.log(2.0)                             # h_o / h_e = 2 against the computed 1
    assert p["Cd"] == pytest.approx(inside["Cd"])
    assert math.log(p["hi"] / p["Cd"]) == pytest.approx(k * math.log(inside["hi"] / inside["Cd"]), rel=1e-9)
    assert math.log(p["Cd"] / p["lo"]) == pytest.approx(k * math.log(inside["Cd"] / inside["lo"]), rel=1e-9)
    assert p["extrapolated"].startswith("EXTRAPOLATED, nothing was computed here: h_o_over_h_e = 2")


@pytest.mark.parametrize("Fr,edge,method", [(14.0, 11.2, "cannon"), (0.2, 0.32, "slow_drag")])
def test_an_fr_beyond_the_computed_points_is_refused_or_carried_along_its_local_law(Fr, edge, method):
    """Beyond the computed Fr: exit 2 naming the Fr and its domain; --extrapolate: the
    answer at the nearer computed Fr times (Fr / Fr_edge)^-b (b its local exponent),
    the interval widened by the rule, a warning; alpha_c beyond its range stays refused."""
    rc, out, err = cd("--Fr", Fr, "--alpha-c", 0.5, "--json")
    assert rc == 2 and out == ""
    assert f"Fr = {Fr:g} is outside the atlas' domain" in err and "0.32 <= Fr <= 11.2" in err
    assert "--extrapolate answers anyway" in err
    at_edge = json.loads(cd("--Fr", edge, "--alpha-c", 0.5, "--json")[1])
    rc, out, err = cd("--Fr", Fr, "--alpha-c", 0.5, "--json", "--extrapolate")
    assert rc == 0, err
    p = json.loads(out)
    assert p["method"] == method and p["Fr"] == Fr and p["b"] == pytest.approx(at_edge["b"])
    assert p["Cd"] == pytest.approx(at_edge["Cd"] * (Fr / edge) ** -at_edge["b"], rel=1e-12)
    k = 1 + 2 * abs(math.log(Fr / edge))
    assert math.log(p["hi"] / p["Cd"]) == pytest.approx(k * math.log(at_edge["hi"] / at_edge["Cd"]), rel=1e-9)
    assert p["extrapolated"].startswith(f"EXTRAPOLATED, nothing was computed here: Fr = {Fr:g}")
    assert p["domain"]["outside"] == [{"number": "Fr", "value": Fr, "lo": 0.32, "hi": 11.2, "factor": Fr / edge}]
    rc, out, err = cd("--Fr", 4.8, "--alpha-c", 1.5, "--extrapolate")
    assert rc == 2 and "alpha_c = 1.5 is outside the atlas' domain" in err and "never alpha_c" in err
