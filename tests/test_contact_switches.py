"""The cohesive law's switches (decision 0029, docs/contact_models.md
"Switches the reference leaves open"): each an optional global scalar of the
plugin, ``materials.choices.<key>`` on the decks' side.

| key (plugin property)                                        | 0: default   | 1            |
| adhesive_tangential_stiffness (adhesiveTangentialStiffness)  | k2_over_k1   | k1           |
| state_classification (stateClassification)                   | trial_force  | overlap_rate |
| state4_tangential (state4Tangential)                         | net_normal   | bonded       |

For each: the property given at its default (0) changes nothing, bit for bit
(the contact dump written with 17 digits, against a deck without the line),
and the other reading does what it says, on one slow contact driven along a
prescribed path (decks.verification.run_path: grain 2 pressed on held grain
1, unloaded, reloaded or orbited at constant overlap to shear the contact).

Path of the adhesive contact (e_n 0.5, so k2 = 4 k1; alpha_c 0.5, k3 = k1/2):
pressed to 40 um (delta_c = 30 um), then unloaded to 35 um (state 2), 28 um
(state 3: between the k2 line's zero at 30 um and its crossing of the -k3 line
at k2 delta_c / (k2 + k3) = 26.7 um) or 25 um (state 4, on the -k3 line).
"""
import math

import numpy as np
import pytest

from decks import LiggghtsError, verification
from decks.materials import CHOICES, ParameterError, material_lines
from decks.run import run_deck
from decks.timestep import contact_stiffnesses
from decks.verification import R_MEAN, run_binary, run_block, run_path, two_type_materials
from test_contact_errors import binary_deck
from test_contact_path import check_path, walton_table

V = 0.01                  # m/s, driving speed
DT = 1.0e-6               # s: 1e-8 m of overlap per step
PEAK = 4.0e-5             # m, the first loading's overlap
ORBIT = dict(orbit_period_s=0.5, orbit_steps=2000)


def steps(d_m):
    return int(round(d_m / (V * DT)))


def mat(alpha=0.5, phi_deg=30.0, **choices):
    m = two_type_materials(e_n=0.5, alpha_c=alpha, friction_deg=phi_deg)
    m.choices = dict(choices)
    return m


def press_to(delta_m):
    """Load to PEAK, unload to ``delta_m`` (to the nearest step)."""
    return [(-V, steps(PEAK)), (V, steps(PEAK - delta_m))]


def pressed(delta_m):
    """The overlap that press_to(delta_m) drives to."""
    return PEAK - steps(PEAK - delta_m) * V * DT


def orbit(r, seg):
    """The orbit's part of a run (after the path ``seg``)."""
    return r["step"] > sum(n for _, n in seg)


def with_line(monkeypatch, line):
    """run_path's decks with ``line`` after the material lines (before pair_style)."""
    plain = verification.material_lines
    monkeypatch.setattr(verification, "material_lines", lambda m, **kw: plain(m, **kw) + "\n" + line)


# ---------------------------------------------------------------------------
# the defaults: the property at 0 is the deck without it, bit for bit
# ---------------------------------------------------------------------------

#: the jump path: unloaded to 31 um (state 2, just above delta_c), then one
#: step of 5 um (5 m/s) to 26 um, past the -k3 line (26.7 um), then reloaded
#: to 41 um and unloaded (the two classifications differ on it, below)
JUMP_05 = press_to(3.1e-5) + [(5.0, 1), (-V, steps(1.5e-5)), (V, steps(1.0e-5))]

DEFAULT_PATHS = {
    "state3_orbit": (press_to(2.8e-5), ORBIT),
    "state4_orbit": (press_to(2.5e-5), ORBIT),
    "jump": (JUMP_05, {}),
}


@pytest.mark.parametrize("path", sorted(DEFAULT_PATHS))
@pytest.mark.parametrize("prop", [p for p, _ in CHOICES.values()])
def test_property_at_its_default_changes_nothing(tmp_path, monkeypatch, prop, path):
    seg, kw = DEFAULT_PATHS[path]
    without = run_path(tmp_path / "without", seg, materials=mat(), exact=True, **kw)
    with_line(monkeypatch, f"fix m_sw all property/global {prop} scalar 0")
    given = run_path(tmp_path / "given", seg, materials=mat(), exact=True, **kw)
    assert f"{prop} scalar 0" in (tmp_path / "given" / "in.deck").read_text()
    assert len(without["step"]) > 1000
    assert given["dump_text"] == without["dump_text"]


def test_decks_write_no_line_for_a_default():
    for key, (prop, readings) in CHOICES.items():
        assert material_lines(mat(**{key: readings[0]})) == material_lines(mat())
        assert prop not in material_lines(mat(**{key: readings[0]}))
        assert f"{prop} scalar 1" in material_lines(mat(**{key: readings[1]}))


# ---------------------------------------------------------------------------
# adhesive_tangential_stiffness: k1 -> plain k_s in the adhesive states 3, 4
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("state,delta", [(2, 3.5e-5), (3, 2.8e-5), (4, 2.5e-5)])
def test_adhesive_tangential_stiffness_k1(tmp_path, state, delta):
    """Sheared at constant overlap, the tangential force first builds up
    elastically, dF_s = -k_s(state) V_s dt with the same slip in both runs: in
    the adhesive states 3 and 4 the k1 reading's force is k1/k2 = e_n^2 times
    the default's (k_s against k_s k2/k1); in state 2 both are k_s k2/k1, the
    same run bit for bit.  (State 4 needs state4_tangential bonded: with the
    default limit its tangential force is zero.)  The sliding limit does not
    depend on the stiffness."""
    seg = press_to(delta)
    extra = {"state4_tangential": "bonded"} if state == 4 else {}
    d = run_path(tmp_path / "default", seg, materials=mat(**extra), exact=True, **ORBIT)
    k = run_path(tmp_path / "k1", seg, materials=mat(adhesive_tangential_stiffness="k1", **extra),
                 exact=True, **ORBIT)
    o = orbit(d, seg)
    # at constant overlap state 4 flips to 3 on the overlap's rounding (same k_s)
    assert state in d["state"][o] and set(np.unique(d["state"][o])) <= ({3, 4} if state == 4 else {state})
    ft_d, ft_k = d["Ft_N"][o], k["Ft_N"][o]
    if state == 2:
        assert k["dump_text"] == d["dump_text"]
        return
    k1, k2 = d["k"][:2]
    limit = ft_d[-1]
    elastic = ft_d < 0.5 * limit                  # both below the limit there
    assert elastic[:20].all() and elastic.sum() >= 20
    assert ft_k[elastic] == pytest.approx(ft_d[elastic] * k1 / k2, rel=1e-9)
    assert ft_d[0] == pytest.approx(4 * ft_k[0], rel=1e-9)
    # same sliding limit, reached later with the softer spring
    assert ft_k[-200:] == pytest.approx(limit, rel=1e-9)
    assert np.argmax(ft_k > 0.99 * limit) > 2 * np.argmax(ft_d > 0.99 * limit)
    assert k["Fn_N"][o] == pytest.approx(d["Fn_N"][o], rel=1e-9)


# ---------------------------------------------------------------------------
# state4_tangential: bonded -> F_max = tan(phi) max(F_n, 0) + F_s^coh
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("alpha", [0.5, 1.0])
@pytest.mark.parametrize("phi_deg", [18.0, 30.0])
def test_state4_tangential_bonded(tmp_path, alpha, phi_deg):
    """Sheared in state 4 (on the -k3 line, delta_c through the point so that
    F_n^adh = F_n = -k3 delta): the default limit tan(phi) (F_n - F_n^adh) is
    zero, no tangential force; bonded slides at F_s^coh = tan(phi) k3 delta.
    In state 3 (F_n < 0) bonded raises the limit from tan(phi) (F_n - F_n^adh)
    to tan(phi) (-F_n^adh); in state 2 (F_n > 0) nothing changes."""
    mu = math.tan(math.radians(phi_deg))
    m0, m1 = mat(alpha, phi_deg), mat(alpha, phi_deg, state4_tangential="bonded")
    k1, k2 = contact_stiffnesses(m0, "grain", "grain", R_MEAN, R_MEAN)[:2]
    k3 = alpha * k1
    dc = PEAK * (1 - k1 / k2)                      # delta_c = delta_max (1 - k1/k2)
    d_cross = k2 * dc / (k2 + k3)                  # the k2 line meets the -k3 line
    f_adh = -k3 * d_cross                          # F_n^adh after the first loading

    # state 4, 2 um below the crossing
    seg = press_to(d_cross - 2e-6)
    d = run_path(tmp_path / "s4_default", seg, materials=m0, **ORBIT)
    b = run_path(tmp_path / "s4_bonded", seg, materials=m1, **ORBIT)
    o = orbit(d, seg)
    delta = d["delta_m"][o]
    assert delta == pytest.approx(pressed(d_cross - 2e-6), rel=1e-6)
    assert d["Fn_N"][o] == pytest.approx(-k3 * delta, rel=1e-6)
    assert d["Ft_N"][o].max() < 1e-9               # no tangential force (rounding: ~1e-13 N)
    limit = mu * k3 * delta[-1]
    ft = b["Ft_N"][o]
    assert ft[0] < 0.1 * limit                     # elastic build-up, then sliding
    assert ft[-200:] == pytest.approx(limit, rel=1e-6)
    assert ft.max() <= limit * (1 + 1e-6)
    assert b["Fn_N"][o] == pytest.approx(d["Fn_N"][o], rel=1e-9)

    # state 3, 1 um above the crossing
    seg = press_to(d_cross + 1e-6)
    d = run_path(tmp_path / "s3_default", seg, materials=m0, **ORBIT)
    b = run_path(tmp_path / "s3_bonded", seg, materials=m1, **ORBIT)
    o = orbit(d, seg)
    assert set(np.unique(d["state"][o])) == {3}
    fn = k2 * (d["delta_m"][o] - dc)
    assert d["Fn_N"][o] == pytest.approx(fn, rel=1e-6) and (fn < 0).all()
    assert d["Ft_N"][o][-200:] == pytest.approx(mu * (fn[-200:] - f_adh), rel=1e-6)
    assert b["Ft_N"][o][-200:] == pytest.approx(-mu * f_adh, rel=1e-6)
    assert (b["Ft_N"][o][-200:] > 1.1 * d["Ft_N"][o][-200:]).all()

    # state 2 (F_n > 0): the same run, bit for bit
    seg = press_to(3.5e-5)
    d = run_path(tmp_path / "s2_default", seg, materials=m0, exact=True, **ORBIT)
    b = run_path(tmp_path / "s2_bonded", seg, materials=m1, exact=True, **ORBIT)
    assert set(np.unique(d["state"][orbit(d, seg)])) == {2}
    assert b["dump_text"] == d["dump_text"]


def test_state4_tangential_bonded_leaves_state1_sliding_unchanged(tmp_path):
    """test_contact_cohesion's press and shear in state 1: bit for bit."""
    seg = [(-V, 3000)]
    d = run_path(tmp_path / "default", seg, materials=mat(1.0), exact=True, **ORBIT)
    b = run_path(tmp_path / "bonded", seg, materials=mat(1.0, state4_tangential="bonded"),
                 exact=True, **ORBIT)
    assert b["dump_text"] == d["dump_text"]


# ---------------------------------------------------------------------------
# state_classification: overlap_rate -> the state table read literally
# ---------------------------------------------------------------------------

REVERSAL_PATHS = {
    # test_contact_path's: reversals inside states 1 (40 um) and 2, into 3, reload
    "non_adhesive": [(-V, steps(4e-5)), (V, steps(0.5e-5)), (-V, steps(2.5e-5)),
                     (V, steps(4e-5)), (-V, steps(3e-5)), (V, steps(6e-5))],
    # reversals inside state 1 (40 um) and state 4 (5 um), reload, unload
    "adhesive": [(-V, steps(4e-5)), (V, steps(3.5e-5)), (-V, steps(1.5e-5)), (V, steps(3e-5))],
}


@pytest.mark.parametrize("path,alpha", [("non_adhesive", 0.0), ("adhesive", 0.5), ("adhesive", 1.0)])
def test_overlap_rate_follows_the_table_and_agrees_on_reversals(tmp_path, path, alpha):
    """overlap_rate follows the literal transcription of the table step by
    step (test_contact_path.walton_table, with the rate sign).  On paths whose
    steps cross at most one of the k1, 0 and -k3 lines, reversals inside
    states 1 and 4 included, the trial-force classification gives the same
    forces, delta_c and states, bit for bit: the readings then coincide."""
    a, seg = alpha, REVERSAL_PATHS[path]
    rate = run_path(tmp_path / "rate", seg, materials=mat(a, state_classification="overlap_rate"),
                    exact=True)
    trial = run_path(tmp_path / "trial", seg, materials=mat(a), exact=True)
    k1 = rate["k"][0]
    check_path(rate, a * k1)
    assert set(np.unique(rate["state"])) == ({1, 2, 3} if a == 0 else {1, 2, 3, 4})
    for key in ("Fn_N", "delta_c_m", "state", "delta_m"):
        assert np.array_equal(rate[key], trial[key]), key


@pytest.mark.parametrize("alpha,jump_m", [(0.5, 5e-6), (1.0, 9e-6)])
def test_overlap_rate_differs_where_a_step_crosses_two_lines(tmp_path, alpha, jump_m):
    """The path where the two readings differ: unloaded in state 2 to 31 um
    (delta_c = 30 um), then ONE step of ``jump_m`` past the -k3 line, then
    reloaded to 41 um and unloaded.  In that step the trial force is below
    -k3 delta: trial_force goes to state 4 (F_n = -k3 delta, delta_c moved to
    the point, delta_c' = delta (k2 + k3)/k2); the table allows one transition
    per step, 2 -> 3 (F_n = k2 (delta - delta_c), below the -k3 line, delta_c
    kept).  On the reload the two k2 lines stay apart by k2 (delta_c -
    delta_c'), until both are back on k1 (the table's at 40 um, the trial
    force's at delta_c'/(1 - k1/k2)); after the new peak they agree again."""
    seg = press_to(3.1e-5) + [(jump_m / DT, 1), (-V, steps(4.1e-5 - (3.1e-5 - jump_m))),
                              (V, steps(1.0e-5))]
    rate = run_path(tmp_path / "rate", seg, materials=mat(alpha, state_classification="overlap_rate"))
    trial = run_path(tmp_path / "trial", seg, materials=mat(alpha))
    k1, k2 = rate["k"][:2]
    k3 = alpha * k1
    dc = PEAK * (1 - k1 / k2)
    # overlap_rate is the table, step by step (check_path: forces, states, slopes)
    check_path(rate, k3)
    f_table, s_table = walton_table(rate["delta_m"], k1, k2, k3)
    f_trial_table = walton_table(trial["delta_m"], k1, k2, k3)[0]
    assert np.abs(trial["Fn_N"] - f_trial_table).max() > 0.05 * k3 * dc   # the default is not

    step = rate["step"]
    j = np.flatnonzero(step == sum(n for _, n in seg[:3]))[0]            # the jump step
    dj = rate["delta_m"][j]
    assert dj == pytest.approx(3.1e-5 - jump_m, rel=1e-9)
    assert (trial["state"][j], rate["state"][j]) == (4, 3)
    assert trial["Fn_N"][j] == pytest.approx(-k3 * dj, rel=1e-9)
    assert rate["Fn_N"][j] == pytest.approx(k2 * (dj - dc), rel=1e-9)
    assert rate["Fn_N"][j] < -k3 * dj * (1 + 1e-3)                      # outside the envelope
    dc_trial = dj * (k2 + k3) / k2
    assert trial["delta_c_m"][j] == pytest.approx(dc_trial, rel=1e-9)
    assert rate["delta_c_m"][j] == pytest.approx(dc, rel=1e-9)

    # the reload, both in state 2 at 34 um, on k2 lines apart by k2 (dc - dc')
    i = j + np.flatnonzero(np.isclose(rate["delta_m"][j:], 3.4e-5, rtol=0, atol=2e-9))[0]
    assert (trial["state"][i], rate["state"][i]) == (2, 2)
    assert trial["Fn_N"][i] == pytest.approx(k2 * (rate["delta_m"][i] - dc_trial), rel=1e-6)
    assert rate["Fn_N"][i] == pytest.approx(k2 * (rate["delta_m"][i] - dc), rel=1e-6)
    assert trial["Fn_N"][i] - rate["Fn_N"][i] == pytest.approx(k2 * (dc - dc_trial), rel=1e-6)
    # back on k1 at different overlaps; after the new peak (41 um) the same law
    first_k1 = lambda r: r["delta_m"][j + np.argmax(r["state"][j:] == 1)]
    assert first_k1(rate) == pytest.approx(PEAK, abs=1.5e-8)             # within a step (a tie)
    assert first_k1(trial) == pytest.approx(dc_trial / (1 - k1 / k2), abs=1.5e-8)
    after = step > sum(n for _, n in seg[:4])
    assert rate["Fn_N"][after] == pytest.approx(trial["Fn_N"][after], rel=1e-9, abs=1e-12)
    assert np.array_equal(rate["state"][after], trial["state"][after])


def test_overlap_rate_keeps_the_previous_overlap_in_the_history(tmp_path):
    """One more history value, after state (grain-grain: delta_c, state,
    delta_prev, fs): the overlap of the step, read as the previous one at the
    next step; none without the switch."""
    seg = press_to(2.8e-5)
    run_path(tmp_path / "rate", seg, materials=mat(state_classification="overlap_rate"))
    a = np.loadtxt([l for l in (tmp_path / "rate" / "contacts.txt").read_text().splitlines()
                    if l[:1] in "-0123456789" and len(l.split()) > 10])
    assert a.shape[1] == 19 and np.array_equal(a[:, 14], a[:, 18])
    run_path(tmp_path / "trial", seg, materials=mat())
    assert "c_cpl[18] \n" in (tmp_path / "trial" / "in.deck").read_text()


def test_overlap_rate_binary_collisions_equal_at_fine_steps_not_at_coarse(tmp_path):
    """A binary adhesive collision (e_n 0.5, alpha_c 0.2, 1 m/s): at the
    verification step (0.02 dt_crit) no step crosses two lines and the two
    readings give the same restitution; at the scenes' step (0.25 dt_crit) the
    separating pair passes from state 2 beyond the -k3 line in one step and
    the restitutions differ (0.384 trial force, 0.335 overlap rate, measured;
    the energy balance gives 0.378 for a vanishing step)."""
    e = {}
    for frac in (0.02, 0.25):
        for mode in ("trial_force", "overlap_rate"):
            m = two_type_materials(e_n=0.5, alpha_c=0.2)
            m.choices = {"state_classification": mode}
            e[frac, mode] = run_binary(tmp_path / f"{mode}_{frac}", v_impact_m_s=1.0, materials=m,
                                       dt_fraction=frac, duration_factor=4.0)["restitution"]
    assert e[0.02, "overlap_rate"] == pytest.approx(e[0.02, "trial_force"], rel=1e-12)
    assert e[0.02, "trial_force"] == pytest.approx(0.3780, rel=1e-3)
    assert abs(e[0.25, "overlap_rate"] - e[0.25, "trial_force"]) > 0.03


@pytest.mark.parametrize("target", ["plane", "mesh"])
def test_overlap_rate_on_walls(tmp_path, target):
    """Wall contacts carry the extra history value too (after the kept plane
    normal): a grain-wall collision gives e_n, as with the default."""
    out = {}
    for mode in ("trial_force", "overlap_rate"):
        m = two_type_materials(E_wall=3.5714e5, e_n=0.5)
        m.choices = {"state_classification": mode}
        out[mode] = run_binary(tmp_path / mode, target=target, v_impact_m_s=1.0, materials=m)
    assert out["overlap_rate"]["restitution"] == pytest.approx(0.5, rel=1e-3)
    assert out["overlap_rate"]["restitution"] == pytest.approx(out["trial_force"]["restitution"], rel=1e-12)


def test_overlap_rate_chunks_and_ranks(tmp_path):
    """The extra history value travels between ranks and through a run's
    set-up pass (rate 0 there: the state and force of the step before): the
    dense adhesive block in 1 and 3 runs, and on 1 and 2 ranks."""
    m = two_type_materials(E_wall=3.5714e5, alpha_c=0.3)
    m.choices = {"state_classification": "overlap_rate"}
    one = run_block(tmp_path / "one", materials=m, nsteps=1500)
    three = run_block(tmp_path / "three", materials=m, nsteps=1500, chunks=3)
    par = run_block(tmp_path / "np2", materials=m, nsteps=1500, np_ranks=2, processors="1 2 1")
    assert one["contacts"] > 100
    for key in ("ke", "rke", "vx"):
        assert three[key] == pytest.approx(one[key], rel=1e-10, abs=1e-15), key
        assert par[key] == pytest.approx(one[key], rel=1e-8, abs=1e-14), key


# ---------------------------------------------------------------------------
# errors: at set-up, naming the key and its readings; on the decks' side first
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("prop,caller,readings", [
    ("adhesiveTangentialStiffness", "model walton", ("k2_over_k1", "k1")),
    ("stateClassification", "model walton", ("trial_force", "overlap_rate")),
    ("state4Tangential", "tangential walton_coulomb", ("net_normal", "bonded")),
])
@pytest.mark.parametrize("value", ["2", "0.5", "-1"])
def test_bad_switch_value_stops_liggghts(tmp_path, prop, caller, readings, value):
    line = f"fix m_sw all property/global {prop} scalar {value}"
    pattern = (rf"{caller}: {prop} is {value}, allowed 0 \({readings[0]}, the default\) "
               rf"or 1 \({readings[1]}\)")
    with pytest.raises(LiggghtsError, match=pattern):
        run_deck(binary_deck(material_lines(two_type_materials()) + "\n" + line), tmp_path)


def test_overlap_rate_given_after_pair_style_stops_liggghts(tmp_path):
    deck = binary_deck(material_lines(two_type_materials())).replace(
        "pair_coeff * *", "pair_coeff * *\nfix m_sw all property/global stateClassification scalar 1")
    with pytest.raises(LiggghtsError, match=r"model walton: stateClassification 1 \(overlap_rate\) "
                                            r".*define fix property/global stateClassification before pair_style"):
        run_deck(deck, tmp_path)


@pytest.mark.parametrize("key,value,pattern", [
    ("state_classification", "rate", r"materials\.choices\.state_classification = 'rate': "
                                     r"allowed 'trial_force' \(the default\) or 'overlap_rate'"),
    ("adhesive_tangential_stiffness", "k2", r"materials\.choices\.adhesive_tangential_stiffness = 'k2': "
                                            r"allowed 'k2_over_k1' \(the default\) or 'k1'"),
    ("state4_tangential", 1, r"materials\.choices\.state4_tangential = 1: "
                             r"allowed 'net_normal' \(the default\) or 'bonded'"),
    ("state5_tangential", "bonded", r"materials\.choices\.state5_tangential: unknown switch"),
])
def test_bad_switch_value_refused_by_the_decks(key, value, pattern):
    with pytest.raises(ParameterError, match=pattern):
        material_lines(mat(**{key: value}))
