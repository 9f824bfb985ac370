"""The cohesive-run scene switches (decision 0030, issue 22): their decks, their
checks and one short LIGGGHTS run each.

- ``cannon.cohesive_start``: ``fresh`` (default) or ``relaxed`` (the placed
  sample rests with adhesion before the launch);
- ``cannon.feed_adhesion``: true (default) or false (feed grains are type 4,
  no adhesion with the flow's type 1, retyped at each chunk boundary);
- slow drag ``bed_adhesion``: ``dry`` (default) or ``settled`` (the bed's
  deposit settles with the run's adhesion and stiffness; a bed per alpha_c).

The default decks are byte-identical to those before the switches
(tests/test_decks_unchanged.py); here the switches' defaults given explicitly
render the same files as leaving them out. The runs are small (a few hundred
grains, np = 1, a few seconds each).
"""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import write_bcc_sample
from pipeline import param_check, sweep
from decks import scenes
from decks.run import run_deck

COHESIVE = {"materials": {"E_n_divided_by": 10.0, "pairs": {"grain-grain": {"alpha_c": 1.0}}}}
#: a small cannon on a stand-in sample (body-centred lattice, 8 x 5 x 2 cm)
SMALL = scenes.merge(COHESIVE, {
    "flume": {"width": 0.05},
    "obstacle": {"screen": None, "shape": "flat", "width": 0.02, "height": 0.02},
    "cannon": {"feed_length": 0.10, "h_i": 0.015, "V_i": 1.0, "D_tir": 0.03, "Phi_i": 0.42, "tail": 0.02},
    "output": {"dump_every_s": 0.01, "thermo_every": 500}})


def bcc(path, L, W, H):
    """A stand-in sample (conftest.write_bcc_sample) of the reference grains at ``path``."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return write_bcc_sample(path, L, W, H, 2.466e-3, 2500.0, "stand-in sample")


def read_dump(path):
    """{column: array} of a one-snapshot dump custom file, sorted by id."""
    lines = Path(path).read_text().splitlines()
    i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
    cols = lines[i].split()[2:]
    data = np.loadtxt(lines[i + 1:], ndmin=2)
    data = data[np.argsort(data[:, cols.index("id")])]
    return {c: data[:, k] for k, c in enumerate(cols)}


def force_times(run):
    return np.loadtxt(run / "force.csv", delimiter=",", skiprows=1, ndmin=2)[:, 0]


@pytest.fixture(scope="module")
def stand_in(tmp_path_factory):
    d = tmp_path_factory.mktemp("stand_in")
    return bcc(d / "sample.data", 0.08, 0.05, 0.02)


def render(tmp_path, name, sample, extra=None):
    out = tmp_path / name
    scenes.render_scene("cannon", scenes.merge(SMALL, {"sample": str(sample), **(extra or {})}), out)
    return out, (out / "in.deck").read_text(), yaml.safe_load((out / "params.yaml").read_text())


# ---------------------------------------------------------------------------
# the defaults, given explicitly, render the same files
# ---------------------------------------------------------------------------

def test_explicit_defaults_render_the_same_cannon_and_slow_drag(tmp_path, stand_in):
    a, deck_a, par_a = render(tmp_path, "implicit", stand_in)
    b, deck_b, par_b = render(tmp_path, "explicit", stand_in, {"cannon": {
        "cohesive_start": "fresh", "feed_adhesion": True, "relax_time": 0.25, "relax_gravity": "normal"}})
    assert deck_a == deck_b
    assert (a / "sample_placed.data").read_bytes() == (b / "sample_placed.data").read_bytes()
    assert par_a["deck_sha256"] == par_b["deck_sha256"]
    # recorded like every parameter
    assert par_a["cannon"]["cohesive_start"] == "fresh" and par_a["cannon"]["feed_adhesion"] is True
    assert "relax" not in par_a["derived"] and "feed_type" not in par_a["derived"]
    for bad in ("relax", "feed_type", "ft_pts", "flow_zone", "type 4", "reset_timestep"):
        assert bad not in deck_a
    bed = bcc(tmp_path / "bed" / "sample.data", 0.10, 0.05, 0.02)
    sd = {"sample": str(bed), "mould": {"length": 0.10, "width": 0.05},
          "drag": {"speed": 0.5, "start_gap": 0.01, "end_gap": 0.03}}
    scenes.render_scene("slow_drag", sd, tmp_path / "sd1")
    scenes.render_scene("slow_drag", scenes.merge(sd, {"bed_adhesion": "dry"}), tmp_path / "sd2")
    assert (tmp_path / "sd1" / "in.deck").read_text() == (tmp_path / "sd2" / "in.deck").read_text()
    assert yaml.safe_load((tmp_path / "sd1" / "params.yaml").read_text())["bed_adhesion"] == "dry"


@pytest.mark.parametrize("extra,message", [
    ({"cannon": {"cohesive_start": "warm"}}, "cannon.cohesive_start = 'warm': allowed 'fresh', 'relaxed'"),
    ({"cannon": {"cohesive_start": "relaxed"}}, "cannon.cohesive_start = 'relaxed' needs cannon.feed_exclusion: false"),
    ({"cannon": {"relax_gravity": "up", "feed_exclusion": False}}, "cannon.relax_gravity = 'up': allowed 'normal', 'flume'"),
    ({"cannon": {"relax_time": 0.0}}, "cannon.relax_time = 0, allowed > 0"),
    ({"cannon": {"feed_adhesion": "no"}}, "cannon.feed_adhesion = 'no': must be true or false"),
])
def test_the_cannon_switches_refuse_a_bad_value_naming_the_key(stand_in, extra, message):
    with pytest.raises(scenes.ParameterError) as e:
        scenes.check_params("cannon", scenes.merge(SMALL, {"sample": str(stand_in), **extra}))
    assert message in str(e.value)


# ---------------------------------------------------------------------------
# cannon.cohesive_start: relaxed
# ---------------------------------------------------------------------------

def test_relaxed_start_deck(tmp_path, stand_in):
    """The relaxation comes before the feeding zone's setforce and the outputs;
    the rest of the deck (flow steps, outputs) is the fresh start's."""
    off = {"cannon": {"feed_exclusion": False}}
    f, fresh, par_f = render(tmp_path, "fresh", stand_in, off)
    r, relaxed, par_r = render(tmp_path, "relaxed", stand_in, scenes.merge(off, {"cannon": {
        "cohesive_start": "relaxed", "relax_time": 0.02}}))
    lines = relaxed.splitlines()
    at = {k: next(i for i, l in enumerate(lines) if l.startswith(k)) for k in (
        "fix grav", "fix w_base", "fix integr", "fix w_relax_back", "run ", "unfix w_relax_front",
        "velocity all set 1 0.0 0.0 units box", "reset_timestep 0", "fix feed all setforce", "fix force_out",
        "dump parts")}
    assert at["fix grav"] < at["fix w_base"] < at["fix integr"] < at["fix w_relax_back"] < at["run "] \
        < at["unfix w_relax_front"] < at["velocity all set 1 0.0 0.0 units box"] < at["reset_timestep 0"] \
        < at["fix feed all setforce"] < at["fix force_out"] < at["dump parts"]
    dt = par_r["time_step"]
    n = par_r["derived"]["relax"]["n_steps"]
    assert n == round(0.02 / dt) and lines[at["run "]] == f"run {n}"
    # gravity: g cos a along -y while resting, then the flume's, the same fix replaced in place
    a = math.radians(43.0)
    assert lines[at["fix grav"]] == f"fix grav all gravity {9.81 * math.cos(a):.10g} vector 0 -1 0.0"
    flume = next(l for l in fresh.splitlines() if l.startswith("fix grav"))
    assert flume in lines[at["unfix w_relax_front"]:at["reset_timestep 0"]]
    # the end walls at the sample's back and front (x_feed)
    assert lines[at["fix w_relax_back"]].endswith("xplane 0")
    assert f"xplane {par_r['derived']['x_feed']:.10g}" in relaxed
    # from the setforce on, the deck is the fresh one's: same steps, outputs, flow run
    tail = lambda text: text[text.index("# feeding zone"):]
    assert tail(relaxed) == tail(fresh)
    assert par_r["derived"]["n_steps"] == par_f["derived"]["n_steps"]
    # the sample rests at first: no velocity in the data file
    data = (r / "sample_placed.data").read_text()
    assert "1.0000000000000000e+00 0.0000000000000000e+00" not in data.split("Velocities")[1]
    assert "1.0000000000000000e+00 0.0000000000000000e+00" in (f / "sample_placed.data").read_text()
    # a resumed run (from a flow restart) does not relax again
    rs = scenes.render_scene("cannon", scenes.merge(SMALL, {"sample": str(stand_in), "resume_from": "restart/x",
                                                              **scenes.merge(off, {"cannon": {"cohesive_start": "relaxed"}})}), r)
    assert "reset_timestep" not in rs.read_text() and flume in rs.read_text()


def test_relaxed_start_run(tmp_path, stand_in):
    """The sample rests (its kinetic energy falls), is launched at V_i with its
    contacts, and the flow runs the fresh start's steps and force rows from t = 0."""
    off = {"cannon": {"feed_exclusion": False}, "output": {"force_every": 50}}
    fr = tmp_path / "fresh"
    scenes.run_scene("cannon", scenes.merge(SMALL, {"sample": str(stand_in), **off}), fr, np=1)
    rx = tmp_path / "relaxed"
    res = scenes.run_scene("cannon", scenes.merge(SMALL, {"sample": str(stand_in), **scenes.merge(off, {
        "cannon": {"cohesive_start": "relaxed", "relax_time": 0.25}})}), rx, np=1)
    ke = np.loadtxt(rx / "relax.csv", delimiter=",", skiprows=1, ndmin=2)
    assert ke[-1, 0] == pytest.approx(0.25, abs=0.02)
    assert ke[:, 1].max() > 100 * ke[-1, 1] and ke[-1, 1] < 1e-5          # it settled, then rested
    assert "relaxed start: kinetic energy per unit mass" in res.log
    # launched: every grain at (V_i, 0, 0), in contact with its neighbours (the fresh start: none)
    a, b = read_dump(fr / "dump" / "particles.0.txt"), read_dump(rx / "dump" / "particles.0.txt")
    assert np.all(b["vx"] == 1.0) and not b["vy"].any() and not b["vz"].any()
    assert b["c_ncontact"].mean() > 3 and a["c_ncontact"].mean() < 0.1
    # the flow's times and rows are the fresh start's
    assert np.array_equal(force_times(fr), force_times(rx))
    assert sorted(p.name for p in (fr / "dump").iterdir()) == sorted(p.name for p in (rx / "dump").iterdir())


# ---------------------------------------------------------------------------
# cannon.feed_adhesion: false
# ---------------------------------------------------------------------------

def test_feed_type_deck(tmp_path, stand_in):
    f, fresh, par_f = render(tmp_path, "one_type", stand_in)
    t, deck, par = render(tmp_path, "feed_type", stand_in, {"cannon": {"feed_adhesion": False}})
    # four types: the feed's pairs are the grain's, no adhesion with type 1
    mat = {l.split()[1]: l.split()[6:] for l in deck.splitlines() if l.startswith("fix m_") and "peratomtype" in l}
    assert mat["m_E"] == ["1000000", "35714", "1000000", "1000000"]
    alpha = np.array(mat["m_alpha"][1:], float).reshape(4, 4)
    assert mat["m_alpha"][0] == "4" and alpha[0, 0] == 1 and alpha[3, 3] == 1 and alpha[0, 3] == alpha[3, 0] == 0
    mu = np.array(mat["m_mu"][1:], float).reshape(4, 4)
    assert np.array_equal(mu[3], mu[0][[3, 1, 2, 0]]) and np.array_equal(mu[:, 3], mu[3])
    # the time step and its check are the three types' (the feed pairs are no stiffer)
    assert par["time_step"] == par_f["time_step"]
    assert par["derived"]["feed_type"]["dt_crit"] == pytest.approx(par_f["time_step_info"]["dt_crit"], rel=1e-12)
    # every grain starts as type 4; retyped before each chunk's run; type 1 kept in use
    lines = deck.splitlines()
    assert "set group all type 4" in lines
    assert "fix ft_pdd all particledistribution/discrete 32452843 1 ft_pts 1.0" in lines
    i = lines.index("set region flow_zone type 1")
    assert lines.index("label feed_chunk") < i < lines.index('if "${target} > ${now}" then "run ${target} upto"')
    assert f"region flow_zone block {par['derived']['x_feed']:.10g} INF INF INF INF INF units box" in lines
    assert "4 atom types" in (t / "sample_placed.data").read_text()
    ft = par["derived"]["feed_type"]
    assert ft["chunk_steps"] == par["derived"]["feed_exclusion"]["chunk_steps"]
    assert ft["lag_feed_travel_m"] == pytest.approx(0.005, rel=0.01)
    # a resumed run keeps the types of its restart file
    rs = scenes.render_scene("cannon", scenes.merge(SMALL, {"sample": str(stand_in), "resume_from": "restart/x",
                                                              "cannon": {"feed_adhesion": False}}), t).read_text()
    assert "set group all type 4" not in rs and "set region flow_zone type 1" in rs and "ft_pdd" in rs
    # without the exclusion the chunks are kept for the retyping
    _, plain, par_p = render(tmp_path, "no_exclusion", stand_in, {"cannon": {"feed_adhesion": False, "feed_exclusion": False}})
    assert "neigh_modify    include active" not in plain and "set region flow_zone type 1" in plain
    assert par_p["derived"]["feed_type"]["n_chunks"] > 10
    # the default deck has none of it
    assert "3 atom types" in (f / "sample_placed.data").read_text() and "flow_zone" not in fresh


def test_feed_type_run(tmp_path, stand_in):
    """At each chunk boundary the grains past x_feed become type 1, those inside
    stay type 4; a feed-flow contact (types 1-4) carries no tension, while
    flow-flow contacts do (alpha_c = 1)."""
    out = tmp_path / "run"
    p = scenes.merge(SMALL, {"sample": str(stand_in), "cannon": {"feed_adhesion": False, "tail": 0.0}})
    scenes.render_scene("cannon", p, out)
    par = yaml.safe_load((out / "params.yaml").read_text())
    N, dt = par["derived"]["feed_type"]["chunk_steps"], par["time_step"]
    # snapshots (grains and contacts) at the chunk boundaries, before each retyping
    p = scenes.merge(p, {"cannon": {"duration": 30 * N * dt}, "output": {"dump_every_s": N * dt, "contacts_every_s": N * dt}})
    deck = scenes.render_scene("cannon", p, out).read_text()
    # the contact dump's own format prints the id columns as integers of doubles: kept as numbers here
    deck = "\n".join(l for l in deck.splitlines() if not l.startswith("dump_modify contacts"))
    run_deck(deck, out, np=1)
    x_feed = par["derived"]["x_feed"]
    steps = sorted(int(f.name.split(".")[1]) for f in (out / "dump").glob("particles.*.txt"))
    assert len(steps) > 20
    checked = 0
    tension = {"1-4": [], "1-1": []}
    for s0, s1 in zip(steps[:-1], steps[1:]):
        a, b = read_dump(out / "dump" / f"particles.{s0}.txt"), read_dump(out / "dump" / f"particles.{s1}.txt")
        ids = np.intersect1d(a["id"], b["id"])
        ia, ib = np.searchsorted(a["id"], ids), np.searchsorted(b["id"], ids)
        # the retyping at s0: past x_feed -> 1, else unchanged
        want = np.where(a["x"][ia] >= x_feed, 1, a["type"][ia])
        assert np.array_equal(b["type"][ib], want)
        checked += len(ids)
        # a grain past x_feed still of type 4 left the zone within the last chunk
        lag = (b["type"] == 4) & (b["x"] >= x_feed)
        assert np.all(b["x"][lag] - x_feed <= 1.05 * N * dt * par["cannon"]["V_i"])
        cf = out / "dump" / f"contacts.{s1}.txt"
        if int(cf.read_text().splitlines()[3]) == 0:
            continue
        c = np.loadtxt(cf, skiprows=9, ndmin=2)
        c = c[(c[:, 0] > 0) & (c[:, 1] > 0)]                     # grain-grain contacts
        if not len(c):
            continue
        k1, k2 = np.searchsorted(b["id"], c[:, 0]), np.searchsorted(b["id"], c[:, 1])
        branch = np.column_stack([b[q][k1] - b[q][k2] for q in "xyz"])
        fn = (c[:, 3:6] * branch).sum(axis=1) / np.linalg.norm(branch, axis=1)   # > 0: repulsion
        t1, t2 = b["type"][k1], b["type"][k2]
        tension["1-4"].append(fn[t1 != t2])
        tension["1-1"].append(fn[(t1 == 1) & (t2 == 1)])
    assert checked > 5000
    f14, f11 = np.concatenate(tension["1-4"]), np.concatenate(tension["1-1"])
    assert len(f14) > 50 and f14.min() >= 0.0                # feed-flow: no adhesion
    assert (f11 < 0).sum() > 100                               # flow-flow: adhesive


# ---------------------------------------------------------------------------
# slow drag bed_adhesion: settled
# ---------------------------------------------------------------------------

def small_sweep(bed: str) -> dict:
    return {"results": "results", "sweep": {"Fr_by_method": {"slow_drag": [0.8]}, "alpha_c": [0.0, 1.0],
                                           "obstacles": [{"name": "f2", "shape": "flat", "width": 0.02, "height": 0.01}],
                                           "seeds": [1]},
            "samples": {"slow_drag": {"sample": {"length": 0.08, "width": 0.05, "thickness": 0.02}, "trim_walls": []}},
            "scene_defaults": {"slow_drag": {"bed_adhesion": bed, "mould": {"length": 0.08, "width": 0.05},
                                             "drag": {"start_gap": 0.01, "end_gap": 0.04}}}}


def test_settled_beds_are_one_per_alpha_c_and_dry_beds_are_shared():
    dry_s, dry_r = sweep.expand(small_sweep("dry"))
    cfg = small_sweep("dry")
    del cfg["scene_defaults"]["slow_drag"]["bed_adhesion"]
    assert sweep.expand(cfg)[0].keys() == dry_s.keys()             # the default: the same sample ids
    assert len(dry_s) == 1 and len({r["sample"] for r in dry_r.values()}) == 1
    s, r = sweep.expand(small_sweep("settled"))
    assert len(s) == 2
    for run in r.values():
        dep = s[run["sample"]]["overrides"]["materials"]
        assert dep["pairs"]["grain-grain"]["alpha_c"] == run["alpha_c"]
        assert dep["E_n_divided_by"] == run["overrides"]["materials"]["E_n_divided_by"] == 10.0
    cfg = small_sweep("settled")
    param_check.check_sweep(cfg, s, r)
    # the keys a settled bed takes from its run are not the deposit's to set
    cfg["samples"]["slow_drag"]["materials"] = {"pairs": {"grain-grain": {"alpha_c": 0.5}}}
    assert any(m.startswith("samples.slow_drag.materials.pairs.grain-grain.alpha_c = 0.5: set from each run's own value")
               for m in param_check.config_problems(cfg))
    bad = small_sweep("wet")
    with pytest.raises(param_check.ConfigError, match=r"scene_defaults\.slow_drag\.bed_adhesion = 'wet': allowed 'dry', 'settled'"):
        param_check.check_sweep(bad, *sweep.expand(bad))


def test_settled_bed_deposit_runs_with_adhesion_and_the_slow_drag_checks_it(tmp_path):
    samples, runs = sweep.expand(small_sweep("settled"))
    run = next(r for r in runs.values() if r["alpha_c"] == 1.0)
    dep_dir = tmp_path / "samples" / run["sample"]
    dep = scenes.merge(scenes.default_params("deposit"), samples[run["sample"]]["overrides"])
    scenes.run_scene("deposit", dep, dep_dir, np=1)
    deck = (dep_dir / "in.deck").read_text()
    assert "fix m_alpha all property/global adhesionRatio peratomtypepair 3 1 0 0" in deck
    assert "stiffnessModulus peratomtype 1000000 35714 1000000" in deck       # the run's E_n / 10
    assert yaml.safe_load((dep_dir / "sample.yaml").read_text())["at_rest"]
    # the run reads its own bed ...
    p = scenes.merge(scenes.default_params("slow_drag"), run["overrides"])
    p["sample"] = str(dep_dir / "sample.data")
    scenes.render_scene("slow_drag", p, tmp_path / "run")
    par = yaml.safe_load((tmp_path / "run" / "params.yaml").read_text())
    assert par["derived"]["bed_settled_with"]["materials.pairs.grain-grain.alpha_c"] == 1.0
    assert "# Bed settled with the run's adhesion" in (tmp_path / "run" / "in.deck").read_text()
    # ... and refuses the alpha_c 0 run's, and a bed with no deposit record
    other = next(r for r in runs.values() if r["alpha_c"] == 0.0)
    q = scenes.merge(scenes.default_params("slow_drag"), other["overrides"])
    q["sample"] = str(dep_dir / "sample.data")
    with pytest.raises(scenes.ParameterError, match=r"settled with materials\.pairs\.grain-grain\.alpha_c = 1\.0, the run has 0\.0"):
        scenes.render_scene("slow_drag", q, tmp_path / "other")
    lone = bcc(tmp_path / "lone" / "sample.data", 0.08, 0.05, 0.02)
    with pytest.raises(scenes.ParameterError, match="no deposit record params.yaml"):
        scenes.render_scene("slow_drag", scenes.merge(p, {"sample": str(lone)}), tmp_path / "lone_run")
