"""validate_run.py (pipeline.validation.runner) on one short real cannon (a
lattice sample, no deposit):
the energy ledger closes, nothing is lost, and both time-step guards stop
an unsafe step with their messages.  About 20 s."""
import json
import time

import numpy as np
import pandas as pd
import pytest

from conftest import load_script
from decks import scenes
from pipeline.validation import instrument, segments
from postproc.validation import stability, table

validate_run = load_script("validate_run")

R = 2.466e-3
W = 0.06


@pytest.fixture(scope="module")
def lattice_sample(tmp_path_factory):
    """A cubic-lattice sample 6 cm x 6 cm x 3 cm (solid fraction about 0.5)."""
    out = tmp_path_factory.mktemp("lattice")
    rng = np.random.default_rng(3)
    a = 2 * R * 1.02 * 1.01
    xs = np.arange(a / 2, 0.06, a)
    ys = np.arange(a / 2, 0.035, a)
    zs = np.arange(a / 2 + 0.0005, W - a / 2, a)
    X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
    pos = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    r = rng.uniform(0.98 * R, 1.02 * R, len(pos))
    box = [[0, 0.07], [0, 0.05], [0, W]]
    return scenes.write_atoms_data(out / "sample.data", r, 2500.0, pos, box)


def _run(spec, outdir, sample, *extra):
    code = validate_run.main([json.dumps(spec), str(outdir), "--sample", str(sample), "--np", "1",
                              "--lock", "", "--ledger-every", "20", *extra])
    return code, json.loads((outdir / "result.json").read_text())


BASE = {"flume": {"width": W}, "obstacle": {"screen": "r44"},
        "cannon": {"V_i": 3.0, "h_i": 0.025, "Phi_i": 0.33, "D_tir": 0.05, "feed_length": 0.10,
                   "duration": 0.045, "pass_margin": 0.2},
        "output": {"dump_every_s": 0.002}}


def test_instrumented_run_energy_overlap_losses(lattice_sample, tmp_path):
    spec = {"group": "stability", "scene": "cannon", "case": "t", "overrides": BASE, "expect": "ok"}
    code, res = _run(spec, tmp_path, lattice_sample, "--instrument")
    assert code == 0 and res["status"] == "ok", res["message"]
    s = res["stability"]
    e = s["energy"]
    assert e["finite"] and e["all_atoms_window"]
    assert e["input_J"] > 0
    # grains hit the obstacle: energy dissipated, none created
    assert 0.01 < e["dissipated_frac"] < 1.0
    assert e["min_dissipated_frac"] > -1e-3
    assert s["atoms"]["unexplained"] == 0 and s["atoms"]["appeared"] == 0
    assert 0.01 < s["max_overlap_grain_grain_over_R"] < 0.5
    assert s["max_speed_m_s"] < 3 * s["speed_bound_m_s"]      # ejecta at the edge: faster than V_i
    assert res["wall_time_s"] > 0 and res["steps"] > 1000


COHESIVE = {"materials": {"E_n_divided_by": 10.0, "pairs": {"grain-grain": {"alpha_c": 1.0}}}}


def test_instrumented_run_with_contact_dumps_closes_the_stored_ledger(lattice_sample, tmp_path):
    """A cohesive case with ``dump_contacts`` (alpha_c 1, E_n/10): the run
    itself is the one without the dumps (ledger and forces bit for bit), the
    ledger with the stored energy has no drop (energy created) beyond the
    feeding zone's half-step effects (1e-5 of the input), the contacts end
    bound (stored < 0, mostly adhesive), and the deck's own ledger is kept."""
    over = scenes.merge(BASE, COHESIVE)
    spec = {"group": "stability", "scene": "cannon", "case": "c", "overrides": over, "expect": "ok"}
    code, plain = _run(spec, tmp_path / "plain", lattice_sample, "--instrument")
    assert code == 0 and "energy_stored" not in plain["stability"]
    code, res = _run(dict(spec, dump_contacts=True), tmp_path / "dumps", lattice_sample, "--instrument")
    assert code == 0 and res["status"] == "ok", res["message"]
    led = (tmp_path / "dumps" / "ledger.csv").read_text().splitlines()
    assert led[0].endswith(",p_feed_W")
    assert [l.rsplit(",", 1)[0] for l in led[1:]] == (tmp_path / "plain" / "ledger.csv").read_text().splitlines()[1:]
    assert (tmp_path / "dumps" / "force.csv").read_text() == (tmp_path / "plain" / "force.csv").read_text()
    s, e = res["stability"], res["stability"]["energy_stored"]
    assert s["energy"] == plain["stability"]["energy"]
    assert e["feed_work_rule"] == "trapezoid" and e["n_lines"] == s["energy"]["n_lines"]
    assert e["max_drop_frac"] < 1e-5 and e["min_dissipated_frac"] > -1e-5
    assert e["stored_J"] < 0 and e["adhesive_J"] <= e["stored_J"] and e["min_adhesive_J"] <= e["adhesive_J"]
    parts = e["stored_parts_end_J"]
    assert parts["pairs_normal_J"] < 0 < parts["pairs_tangential_J"] and parts["planes_J"] > 0
    assert e["stored_J"] == pytest.approx(sum(v for k, v in parts.items() if k != "adhesive_J"))
    # the bound contacts' energy: dissipated (with it) above the input, KE + stored < 0
    assert e["dissipated_frac"] > 1.0 > e["dissipated_frac_without_stored"]
    assert e["remaining_J"] + e["stored_J"] < 0 and e["n_adhesive_end"] > 100
    row = stability.stability_row(res, {})
    assert row["stored_end_J"] == e["stored_J"] and "stored_end_J" not in stability.stability_row(plain, {})
    md = stability.stability_markdown(pd.DataFrame([stability.stability_row(plain, {}), row]))
    assert "Ledger with the energy stored in the contacts" in md and "| c | -0." in md


def test_guards_stop_the_unsafe_step(lattice_sample, tmp_path):
    spec = {"group": "stability", "scene": "cannon", "case": "p", "expect": "python_guard",
            "overrides": scenes.merge(BASE, {"time_step_fraction": 0.525})}
    code, res = _run(spec, tmp_path / "p", lattice_sample)
    assert code == 0 and res["status"] == "guard_stopped"
    assert "above the safe step" in res["message"]
    spec = {"group": "stability", "scene": "cannon", "case": "l", "expect": "liggghts_guard",
            "timestep_factor": 1.05, "overrides": scenes.merge(BASE, {"time_step_fraction": 0.5})}
    code, res = _run(spec, tmp_path / "l", lattice_sample)
    assert code == 0 and res["status"] == "guard_stopped", res["message"]
    assert "exceeds the safe step" in res["message"]
    assert res["timestep"]["run_s"] == pytest.approx(1.05 * res["timestep"]["safe_step_s"], rel=1e-6)
    # at the safe step itself the plugin accepts it
    spec = dict(spec, expect="ok", timestep_factor=1.0,
                overrides=scenes.merge(spec["overrides"], {"cannon": {"duration": 0.002}}))
    code, res = _run(spec, tmp_path / "ok", lattice_sample, "--instrument")
    assert code == 0 and res["status"] == "ok", res["message"]


def test_instrumented_run_renders_the_scene_options(lattice_sample, tmp_path):
    """What validate_run sets for a stability run (no LIGGGHTS run): the
    ledger every --ledger-every steps and gravity on all, the step scaled for
    a liggghts_guard run only (the deck's instrumentation: the cannon's
    ``instrument`` options, tests/test_scenes_validation.py)."""
    assert instrument.instrument_options(20) == {"instrument": {
        "energy_ledger_every": 20, "gravity_on_all": True, "timestep_factor": 1.0}}
    assert instrument.instrument_options(None, 1.05)["instrument"] == {
        "energy_ledger_every": None, "gravity_on_all": False, "timestep_factor": 1.05}
    # the contact dumps: only asked with a ledger, absent otherwise (the other decks unchanged)
    assert instrument.instrument_options(20, contacts_at_ledger=True)["instrument"]["contacts_at_ledger"] is True
    assert "contacts_at_ledger" not in instrument.instrument_options(None, contacts_at_ledger=True)["instrument"]
    params = scenes.merge(scenes.merge(scenes.default_params("cannon"), BASE), instrument.instrument_options(20))
    params["sample"] = str(lattice_sample)
    deck = scenes.render_scene("cannon", params, tmp_path).read_text()
    assert deck.index("fix vl_print all print 20 ") < deck.index("# flow run")
    assert "fix grav all gravity" in deck and instrument.LEDGER_COLUMNS in deck


def test_killed_plain_run_resumes_and_keeps_its_wall_time(lattice_sample, tmp_path):
    """A plain validation run that was killed (its wall-time segment left open)
    continues from its restart files; a finished run asked again, or a
    changed deck, starts afresh."""
    over = scenes.merge(BASE, {"output": {"restart_every_s": 0.01}})
    spec = {"group": "cannon", "scene": "cannon", "case": "r", "overrides": over, "expect": "ok"}
    window = ["--postproc", json.dumps({"plateau": [0.02, 0.04]})]    # the flow past the obstacle
    code, first = _run(spec, tmp_path, lattice_sample, *window)
    assert code == 0 and first["status"] == "ok", first["message"]
    assert first["resumed_from"] is None and len(first["wall_time_segments"]) == 1
    assert len(list((tmp_path / "restart").glob("flow.*.restart"))) == 2
    # what open_segment leaves behind when the run is killed
    segments.open_segment(tmp_path, time.time())
    code, res = _run(spec, tmp_path, lattice_sample, *window)
    assert code == 0 and res["status"] == "ok", res["message"]
    assert res["resumed_from"] in ("flow.a.restart", "flow.b.restart")
    segs = res["wall_time_segments"]
    assert [s["ended"].split()[0] for s in segs] == ["finished", "killed", "finished"]
    assert res["wall_time_total_s"] == pytest.approx(sum(s["wall_s"] for s in segs))
    assert res["steps"] < first["steps"]                     # only the part after the restart ran
    assert res["summary"]["F_palier_N"] == pytest.approx(first["summary"]["F_palier_N"], rel=0.05)
    # the reduction alone again, its result.json gone (Snakemake removes a failed job's output):
    # the times come from the ledger
    (tmp_path / "result.json").unlink()
    # (asked with another --np: the result keeps the ranks the run used, from its log)
    code, red = _run(spec, tmp_path, lattice_sample, *window, "--reduce-only", "--np", "2")
    assert code == 0 and red["summary"]["F_palier_N"] == res["summary"]["F_palier_N"]
    assert red["ranks"] == res["ranks"] == 1
    assert red["wall_time_total_s"] == pytest.approx(res["wall_time_total_s"])
    assert red["resumed_from"] == res["resumed_from"]
    # asked again after finishing: a fresh run, one segment
    code, res = _run(spec, tmp_path, lattice_sample, *window)
    assert code == 0 and res["resumed_from"] is None and len(res["wall_time_segments"]) == 1
    assert res["steps"] == first["steps"]
    # killed, but the deck changed meanwhile: not resumed from the other deck's restarts
    segments.open_segment(tmp_path, time.time())
    spec2 = dict(spec, overrides=scenes.merge(over, {"cannon": {"V_i": 2.5}}))
    code, res = _run(spec2, tmp_path, lattice_sample, *window)
    assert code == 0 and res["resumed_from"] is None and len(res["wall_time_segments"]) == 1


def test_wall_time_text_sums_segments():
    one = {"wall_time_s": 12.0, "wall_time_segments": [{"wall_s": 12.0}]}
    assert table.wall_time_text(one) == "12 s wall"
    three = {"wall_time_s": 3600.0, "resumed_from": "flow.b.restart",
             "wall_time_segments": [{"wall_s": 3000.0}, {"wall_s": 600.0}, {"wall_s": 3600.0}]}
    text = table.wall_time_text(three)
    assert text.startswith("7200 s wall in 3 segments (2.00 h") and "flow.b.restart" in text
