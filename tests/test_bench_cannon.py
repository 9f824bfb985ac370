"""Correctness of the benchmark scripts on tiny inputs (no timing in pass/fail)."""
import importlib.util
import math
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "workflow" / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


bc = _load("bench_cannon")
br = _load("bench_report")

LOG = """\
Step Atoms KinEng fx
       0    20000    1.5 0
     300    19990    1.4 2.5
     600    19980    1.3 3.1
Loop time of 2.5 on 2 procs for 600 steps with 19980 atoms, finish time Mon

Pair  time (%) = 1.0 (40.0)
Neigh time (%) = 0.5 (20.0)
Comm  time (%) = 0.25 (10.0)
Outpt time (%) = 0.125 (5.0)
Other time (%) = 0.625 (25.0)

Nlocal:    9990 ave 10100 max 9880 min
Histogram: 1 0 0 0 0 0 0 0 0 1
Neighbor list builds = 17
Dangerous builds = 0
"""


def test_parse_liggghts_log():
    assert bc.parse_loop(LOG) == (2.5, 2, 600)
    b = bc.parse_breakdown(LOG)
    assert b == {"pair": 40.0, "neigh": 20.0, "comm": 10.0, "outpt": 5.0, "other": 25.0}
    assert bc.parse_thermo_atoms(LOG) == [20000, 19990, 19980]
    nl = bc.parse_nlocal(LOG)
    assert nl == {"avg": 9990.0, "max": 10100.0, "min": 9880.0}
    assert bc.parse_neigh_builds(LOG) == 17


def test_parse_sums_the_runs_of_a_chunked_deck():
    second = LOG.replace("Loop time of 2.5", "Loop time of 7.5").replace("       0    20000", "     600    19980") \
        .replace("     300    19990", "     900    19970").replace("     600    19980    1.3", "    1200    19960    1.3") \
        .replace("Pair  time (%) = 1.0 (40.0)", "Pair  time (%) = 5.0 (66.7)")
    two = LOG + "\n" + second
    assert bc.parse_loop(two) == (10.0, 2, 1200)
    assert bc.parse_thermo_atoms(two) == [20000, 19990, 19980, 19970, 19960]   # step 600 once
    assert bc.parse_neigh_builds(two) == 34
    b = bc.parse_breakdown(two)       # seconds: pair 6, neigh 1, comm 0.5, outpt 0.25, other 1.25 (of 9)
    assert b["pair"] == pytest.approx(600 / 9) and b["other"] == pytest.approx(125 / 9)
    assert sum(b.values()) == pytest.approx(100.0)
    with pytest.raises(ValueError):
        bc.parse_loop("no run here")
    assert math.isnan(bc.parse_breakdown("")["pair"])


def test_parse_rss_and_yade():
    assert bc.parse_maxrss_kb("Command exited with non-zero status 1\n123456\n") == 123456
    assert bc.parse_maxrss_kb("") is None
    r = bc.parse_yade_result('noise\nYADE_RESULT {"bodies": 10, "steps": 5, "wall_s": 0.5}\n')
    assert r["bodies"] == 10 and r["wall_s"] == 0.5
    with pytest.raises(ValueError):
        bc.parse_yade_result("nothing")


def _row(model, ranks, pts, size=20000, variant="v"):
    return {"variant": variant, "size": size, "model": model, "ranks": ranks, "pts_per_s": pts}


def test_derive_ratios_and_efficiency():
    hooke, walton = bc.MODELS["hooke"][0], bc.MODELS["walton"][0]
    rows = bc.derive([_row(hooke, 1, 5.0), _row(hooke, 2, 9.0), _row(walton, 1, 6.0),
                      _row(walton, 2, 11.4), _row(walton, 1, 1.0, size=100)])
    assert rows[2]["ratio_to_hooke"] == pytest.approx(1.2)
    assert rows[3]["parallel_efficiency"] == pytest.approx(0.95)
    assert rows[1]["parallel_efficiency"] == pytest.approx(0.9)
    assert math.isnan(rows[4]["ratio_to_hooke"])          # no baseline at that size


def test_parse_set_overrides():
    assert bc.parse_set(["neighbor_skin=2.5e-3", "output.dump_every_s=0"]) == \
        {"neighbor_skin": 2.5e-3, "output": {"dump_every_s": 0}}


def test_fcc_sample_has_no_overlaps(tmp_path):
    import numpy as np
    from scipy.spatial import cKDTree
    from decks.scenes import read_sample
    n = bc.fcc_sample(tmp_path / "s.data", length=0.03, width=0.03, thickness=0.02)
    s = read_sample(tmp_path / "s.data")
    assert len(s["radius"]) == n > 50
    pairs = cKDTree(s["pos"]).query_pairs(2 * s["radius"].max(), output_type="ndarray")
    d = np.linalg.norm(s["pos"][pairs[:, 0]] - s["pos"][pairs[:, 1]], axis=1)
    assert (d > s["radius"][pairs].sum(axis=1)).all()
    assert s["pos"][:, 1].min() - s["radius"].max() >= 0.0


def test_builtin_deck_swaps_model_and_properties(tmp_path):
    bc.fcc_sample(tmp_path / "s.data", length=0.05, width=0.198, thickness=0.046)
    deck, record = bc.render(tmp_path / "scene", bc.scene_params(tmp_path / "s.data", 2000, 0.05, {}), 100)
    assert "thermo 10" in deck and record["derived"]["n_steps"] == 100
    h = bc.builtin_deck(deck, "hysteresis", record)
    assert not [l for l in h.splitlines() if "walton" in l.split("#")[0]]    # comments only
    assert "pair_style      gran model hooke/hysteresis tangential history" in h
    assert "coefficientMaxElasticStiffness" in h and "youngsModulus" in h
    assert h.count("model hooke/hysteresis tangential history") == deck.count("model walton tangential walton_coulomb")


def test_report_tables(tmp_path):
    hooke, walton = bc.MODELS["hooke"][0], bc.MODELS["walton"][0]
    rows = []
    for variant, f in (("before", 1.0), ("after", 1.3)):
        for ranks in (1, 2):
            for model, pts in ((hooke, 5e6), (walton, 5.5e6), ("YADE 2023.02a ViscElMat (threads)", 0.8e6)):
                rows.append({**{k: float("nan") for k in bc.COLS}, "variant": variant, "size": 20000,
                             "engine": "YADE" if "YADE" in model else "LIGGGHTS 3.8", "model": model,
                             "ranks": ranks, "grains": 20000, "steps": 100,
                             "pts_per_s": pts * f * (1.9 if ranks == 2 else 1.0),
                             "peak_rss_mb_per_rank": 100.0, "neigh_builds": 3})
    bc.derive(rows)
    csv_path = tmp_path / "b.csv"
    import csv
    with open(csv_path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=bc.COLS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    md = br.report(br.read_rows([csv_path]), commands={"before": "cmd1", "after": "cmd2"})
    assert "| before | 20000 |" in md and "| after | 20000 |" in md
    assert "cmd1" in md and "cmd2" in md
    # targets: plugin / hooke 1.1, walton / YADE 6.875 at 1 rank
    assert "1.10" in md and "6.88" in md


def test_the_sweep_ranks_bench_sums_every_liggghts_run_and_checks_its_ranks(tmp_path):
    import json
    bs = _load("bench_sweep_ranks")
    for kind, name, steps, loop in (("samples", "s1", 1000, 0.5), ("runs", "a", 3000, 1.5), ("runs", "b", 0, 0.0)):
        d = tmp_path / kind / name
        d.mkdir(parents=True)
        rec = {"particle_steps": steps, "loop_time_s": loop} if steps else {"scene": "cannon"}
        (d / "provenance.json").write_text(json.dumps(rec))
    assert bs.liggghts_work(tmp_path) == {"particle_steps": 4000, "loop_s": 2.0, "runs": 2}
    for bad in (["--ranks", "3"], ["--ranks", "0"], ["--ranks", "2", "2"], ["--cores", "2", "--repeats", "0"]):
        with pytest.raises(SystemExit, match=r"--ranks: each 1 \.\. --cores \(2\)"):
            bs.main(bad)


def test_paired_speed_pairs_the_same_runs_and_gives_the_geometric_mean():
    import numpy as np
    from pipeline.benchmarks import paired_speed, paired_speed_summary
    base = [{"run": f"r{i}", "method": "cannon" if i < 3 else "slow_drag", "particle_steps_per_s": 1e6}
            for i in range(5)] + [{"run": "only_base", "method": "cannon", "particle_steps_per_s": 1e6}]
    factors = [1.1, 1.2, 1.3, 2.0, 0.5]
    new = [{"run": f"r{i}", "method": b["method"], "particle_steps_per_s": 1e6 * f}
           for i, (b, f) in enumerate(zip(base, factors))] + [{"run": "r9", "method": "cannon",
                                                               "particle_steps_per_s": None}]
    t = paired_speed(base, new)
    assert list(t["run"]) == ["r0", "r1", "r2", "r3", "r4"] and np.allclose(t["ratio"], factors)
    s = paired_speed_summary(t).set_index("method")
    assert s.loc["cannon", "n"] == 3 and s.loc["all", "n"] == 5
    assert s.loc["cannon", "ratio_geomean"] == pytest.approx((1.1 * 1.2 * 1.3) ** (1 / 3))
    assert s.loc["slow_drag", "ratio_geomean"] == pytest.approx(1.0)         # 2.0 and 0.5
    assert s.loc["all", "ratio_lo"] < s.loc["all", "ratio_geomean"] < s.loc["all", "ratio_hi"]
    assert (s.loc["slow_drag", "ratio_min"], s.loc["slow_drag", "ratio_max"]) == pytest.approx((0.5, 2.0))
