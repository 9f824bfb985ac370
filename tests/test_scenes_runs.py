"""Short variants of the scenes, run with LIGGGHTS (np = 2), checking physics.

One small deposit (about 4 000 grains) serves the cannon and slow-drag runs,
as in the study (one sample, many runs).  Whole module: about 2 minutes.
"""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from decks import scenes
import meshes

NP = 2
G = 9.81
A43 = math.radians(43.0)


def read_dump(path):
    """{column: array} of a one-snapshot dump custom file."""
    lines = Path(path).read_text().splitlines()
    i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
    cols = lines[i].split()[2:]
    data = np.loadtxt(lines[i + 1:], ndmin=2) if len(lines) > i + 1 else np.zeros((0, len(cols)))
    return {c: data[:, k] for k, c in enumerate(cols)}, int(lines[1])


def dumps(run):
    files = sorted((run / "dump").glob("particles.*.txt"), key=lambda p: int(p.name.split(".")[1]))
    return [read_dump(f) for f in files]


def force(run):
    with open(run / "force.csv") as fh:
        header = fh.readline().strip().split(",")
    a = np.loadtxt(run / "force.csv", delimiter=",", skiprows=1, ndmin=2)
    return {h: a[:, k] for k, h in enumerate(header)}


@pytest.fixture(scope="module")
def deposit(tmp_path_factory):
    out = tmp_path_factory.mktemp("deposit")
    p = {"sample": {"length": 0.12, "width": 0.10, "thickness": 0.034}}
    scenes.run_scene("deposit", p, out, np=NP)
    return out


def test_deposit_reaches_rest_and_random_packing(deposit):
    desc = yaml.safe_load((deposit / "sample.yaml").read_text())
    par = yaml.safe_load((deposit / "params.yaml").read_text())
    ke = np.loadtxt(deposit / "ke.csv", delimiter=",", skiprows=1)
    assert desc["at_rest"] and ke[-1, 1] < par["rest"]["ke_per_mass"]
    assert ke[:, 1].max() > 100 * par["rest"]["ke_per_mass"]       # it did fall
    assert desc["rest_time"] < par["rest"]["max_time"]
    # target solid fraction of a poured random packing of frictional spheres
    assert desc["solid_fraction_core"] == pytest.approx(par["fill"]["solid_fraction_expected"], abs=0.04)
    assert 0.56 < desc["solid_fraction_core"] < 0.64
    # thickness: the grain count was sized for the wanted thickness at Phi = 0.6
    assert desc["thickness"] == pytest.approx(par["sample"]["thickness"], rel=0.15)
    # wall layer removed: no centre closer than trim to the mould walls
    s = scenes.read_sample(deposit / "sample.data")
    x, z = s["pos"][:, 0], s["pos"][:, 2]
    L, W, trim = par["mould"]["length"], par["mould"]["width"], par["trim"]
    assert x.min() >= trim and x.max() <= L - trim and z.min() >= trim and z.max() <= W - trim
    assert len(x) < par["derived"]["n_grains_initial"]
    assert desc["width"] == pytest.approx(par["sample"]["width"], abs=2 * 2.466e-3)
    # polydisperse within +-2 %
    r = s["radius"]
    assert r.min() >= 2.466e-3 * 0.98 - 1e-12 and r.max() <= 2.466e-3 * 1.02 + 1e-12
    assert r.min() < 2.466e-3 * 0.985 and r.max() > 2.466e-3 * 1.015
    # resting overlaps are kept (16 digits): walton plastic overlaps, below 5 % of R
    from scipy.spatial import cKDTree
    pairs = cKDTree(s["pos"]).query_pairs(2 * r.max(), output_type="ndarray")
    gap = np.linalg.norm(s["pos"][pairs[:, 0]] - s["pos"][pairs[:, 1]], axis=1) - r[pairs].sum(axis=1)
    assert gap.min() > -0.05 * 2.466e-3 and (gap < 0).sum() > len(r)   # in contact, small overlaps


CANNON = {"flume": {"width": 0.10},
          "cannon": {"feed_length": 0.25, "h_i": 0.03, "V_i": 3.0, "D_tir": 0.15, "Phi_i": 0.5},
          "output": {"dump_every_s": 0.005}}


@pytest.fixture(scope="module")
def cannon(deposit, tmp_path_factory):
    out = tmp_path_factory.mktemp("cannon")
    res = scenes.run_scene("cannon", scenes.merge(CANNON, {"sample": str(deposit / "sample.data")}),
                           out, np=NP)
    return out, res


def test_cannon_feeding_zone_keeps_V_i_exactly_and_the_rest_falls(cannon):
    out, res = cannon
    par = yaml.safe_load((out / "params.yaml").read_text())
    V, x_feed = par["cannon"]["V_i"], par["derived"]["x_feed"]
    n_feed_checked = n_gravity_checked = 0
    for d, step in dumps(out)[1:]:
        t = step * par["time_step"]
        feed = d["x"] < x_feed
        n_feed_checked += feed.sum()
        assert np.array_equal(d["vx"][feed], np.full(feed.sum(), V))
        assert not d["vy"][feed].any() and not d["vz"][feed].any()
        # free grains well upstream of the obstacle, above the base layer: gravity
        tau = (d["x"] - x_feed) / V
        free = (d["x"] > x_feed + 0.01) & (d["x"] < x_feed + 0.05) & (d["y"] > 0.012)
        # before the dead zone grows back into this slab (the front reaches the obstacle at D/V)
        if free.sum() > 30 and 0.02 < t < par["cannon"]["D_tir"] / V:
            gain = (d["vx"][free] - V).mean() / (G * math.sin(A43) * tau[free].mean())
            assert 0.6 < gain < 1.3, (t, gain)
            n_gravity_checked += 1
    assert n_feed_checked > 1000 and n_gravity_checked >= 3
    assert "1 by 1 by 2 MPI processor grid" in res.log


def test_cannon_feed_exclusion_is_the_same_flow(cannon, tmp_path):
    """The default deck keeps idle feed grains out of the neighbour lists and
    walls and runs in chunks; the same scene without it gives the same
    force series (same rows, no step lost or repeated at the chunk joints) and
    the same plateau (chaotic flow: not bit-exact, the atom order differs)."""
    out, _ = cannon
    par = yaml.safe_load((out / "params.yaml").read_text())
    deck = (out / "in.deck").read_text()
    plan = par["derived"]["feed_exclusion"]
    walls = [l for l in deck.splitlines() if l.startswith("fix w_")]
    assert plan["n_chunks"] > 10 and len(walls) == 4 and all(" active wall/gran" in l for l in walls)
    assert "neigh_modify    include active" in deck and "fix feed all setforce" in deck
    off = tmp_path / "off"
    # params.yaml names the sample from its run folder
    scenes.run_scene("cannon", scenes.merge(CANNON, {"sample": str(out / par["sample"]),
                                                     "cannon": {"feed_exclusion": False}}), off, np=NP)
    assert "include active" not in (off / "in.deck").read_text()
    a, b = force(out), force(off)
    assert np.array_equal(a["time_s"], b["time_s"])
    assert a["time_s"][-1] == pytest.approx(par["derived"]["n_steps"] * par["time_step"],
                                            abs=par["output"]["force_every"] * par["time_step"])
    half = len(a["fx_N"]) // 2
    assert a["fx_N"][half:].mean() == pytest.approx(b["fx_N"][half:].mean(), rel=0.05)
    # its speed is measured, not asserted: the feed_exclusion knob of
    # `snakemake speed_vs_error` (no timing in a pass/fail test)


def test_cannon_force_rises_from_zero_to_the_dynamic_pressure_scale(cannon):
    out, _ = cannon
    par = yaml.safe_load((out / "params.yaml").read_text())
    f = force(out)
    t, fx = f["time_s"], f["fx_N"]
    assert t[0] > 0 and np.all(np.diff(t) > 0)
    D, V = par["cannon"]["D_tir"], par["cannon"]["V_i"]
    # nothing reaches the obstacle before the front travels D_tir (gravity helps a bit)
    assert not fx[t < 0.8 * D / V].any()
    assert fx[t < 1.2 * D / V].max() > 0
    scale = par["derived"]["force_scale_N"]          # 0.5 rho Phi V^2 l_o min(h_o, h_i)
    assert scale == pytest.approx(0.5 * 2500 * 0.5 * 9 * 0.04 * 0.03)
    plateau = (t > D / V + 0.02) & (t < par["cannon"]["feed_length"] / V + 0.02)
    cd = fx[plateau].mean() / scale
    assert 1.0 < cd < 4.0, cd                         # the study: Cd about 1.9 - 2.7


def test_cannon_mass_conserved_until_the_deletion_region(cannon):
    out, _ = cannon
    par = yaml.safe_load((out / "params.yaml").read_text())
    (xlo, xhi), (ylo, yhi), _ = par["derived"]["box"]
    snaps = dumps(out)
    assert len(snaps[0][0]["id"]) == par["derived"]["n_grains"]
    dt_dump = par["output"]["dump_every_s"]
    lost_total = 0
    for (a, _), (b, _) in zip(snaps[:-1], snaps[1:]):
        gone = ~np.isin(a["id"], b["id"])
        lost_total += gone.sum()
        assert np.isin(b["id"], a["id"]).all()       # nobody appears
        reach = np.sqrt(a["vx"] ** 2 + a["vy"] ** 2) * dt_dump + 0.5 * G * dt_dump ** 2 + 0.005
        near_exit = (a["x"] > xhi - reach) | (a["y"] > yhi - reach) | (a["x"] < xlo + reach)
        assert near_exit[gone].all()
    assert lost_total > 0.3 * par["derived"]["n_grains"]   # passed grains were deleted


def test_cannon_wedge_force_split(deposit, tmp_path):
    p = scenes.merge(CANNON, {"sample": str(deposit / "sample.data"),
                              "obstacle": {"screen": None, "shape": "wedge", "apex_deg": 90},
                              "cannon": {"feed_length": 0.15, "duration": 0.085},
                              "output": {"dump_every_s": 0.0}})
    scenes.run_scene("cannon", p, tmp_path, np=NP)
    f = force(tmp_path)
    assert {"fn_N", "ft_N"} <= set(f)
    assert np.allclose(f["fn_N"] + f["ft_N"], f["fx_N"], atol=1e-9 * max(1, abs(f["fx_N"]).max()))
    on = f["time_s"] > 0.065
    assert f["fn_N"][on].mean() > 0 and f["ft_N"][on].mean() > 0
    assert f["ft_N"][on].mean() < f["fn_N"][on].mean()


def test_slow_drag_obstacle_keeps_its_speed(deposit, tmp_path):
    par_d = yaml.safe_load((deposit / "params.yaml").read_text())
    p = {"sample": str(deposit / "sample.data"), "mould": par_d["mould"],
         "drag": {"speed": 0.5, "start_gap": 0.01, "end_gap": 0.03}, "output": {"dump_every_s": 0.05}}
    scenes.run_scene("slow_drag", p, tmp_path, np=NP)
    par = yaml.safe_load((tmp_path / "params.yaml").read_text())
    f = force(tmp_path)
    t, xf = f["time_s"], f["x_face_m"]
    x0, V = par["obstacle"]["x_face"], par["drag"]["speed"]
    assert np.allclose(xf, x0 - V * t, atol=1e-9)
    assert xf[-1] == pytest.approx(par["obstacle"]["x_face_end"], abs=V * 10 * par["time_step"] + 1e-9)
    fx = f["fx_N"]
    assert (fx[t > 0.02] > 0).mean() > 0.9           # the bed resists the motion (+X on the obstacle)
    # order of magnitude: passive earth pressure 0.5 K_p rho Phi g h^2 l_o, K_p = 3 (30 deg)
    h = yaml.safe_load((deposit / "sample.yaml").read_text())["thickness"]
    fp = 0.5 * 3 * 2500 * 0.6 * G * h ** 2 * 0.04
    assert 1.0 < fx[t > 0.05].mean() / fp < 30
    # walls kept: no grain lost
    snaps = dumps(tmp_path)
    assert all(len(d["id"]) == len(snaps[0][0]["id"]) for d, _ in snaps)


def test_full_flume_fill_that_loses_grains_stops_with_a_clear_error(tmp_path):
    """A reservoir that does not hold its fill (grains over or through the gate)
    must stop the run before the gate opens: simulated by deleting a few grains
    during the fill."""
    from decks.run import LiggghtsError, run_deck
    p = {"reservoir": {"length": 0.06, "height_upper": 0.053, "height_at_gate": 0.05},
         "rest": {"min_time": 0.005, "ke_per_mass": 1.0e3}, "flow": {"duration": 0.01}}
    deck = scenes.render_scene("full_flume", p, tmp_path).read_text()
    marker = "# the reservoir must hold its fill"
    assert marker in deck
    par = yaml.safe_load((tmp_path / "params.yaml").read_text())
    xu = par["reservoir"]["x_upper"]
    loss = f"region lossbox block {xu} {xu + 0.02} INF INF INF INF units box\ndelete_atoms region lossbox\n"
    with pytest.raises(LiggghtsError, match="the fill lost grains"):
        run_deck(deck.replace(marker, loss + marker), tmp_path, np=1)
    assert not (tmp_path / "fill.data").exists()


def test_full_flume_reduced(tmp_path):
    p = {"reservoir": {"length": 0.06, "height_upper": 0.053, "height_at_gate": 0.05},
         "flow": {"duration": 0.12}, "output": {"dump_every_s": 0.04}}
    res = scenes.run_scene("full_flume", p, tmp_path, np=NP)
    par = yaml.safe_load((tmp_path / "params.yaml").read_text())
    fill = yaml.safe_load((tmp_path / "fill.yaml").read_text())
    assert 0.50 < fill["solid_fraction"] < 0.64       # the reservoir is full (study: about 0.59)
    snaps = dumps(tmp_path)
    d0, s0 = snaps[0]
    assert s0 == 0 and len(d0["id"]) == fill["n_grains"]
    xg = par["reservoir"]["x_gate"]
    assert d0["x"].max() < xg and (d0["y"] + 0 <= 0.06).all()
    # the gate is gone: the front moves down the flume under gravity, mass conserved
    d1, s1 = snaps[-1]
    t1 = s1 * par["time_step"]
    assert len(d1["id"]) == fill["n_grains"]
    run = d1["x"].max() - d0["x"].max()
    slide = 0.5 * G * (math.sin(A43) - math.tan(math.radians(19)) * math.cos(A43)) * t1 ** 2
    assert 0.5 * slide < run < 0.5 * G * t1 ** 2 + 0.05
    assert d1["vx"].mean() > 0.3 * G * (math.sin(A43) - math.tan(math.radians(30)) * math.cos(A43)) * t1
    assert "1 by 1 by 2 MPI processor grid" in res.log

    # the same fill again (fill.from_data), the gate lifted at 0.5 m/s instead of removed:
    # no new fill, the same grains at t = 0, and the opening holds the front back
    lift = scenes.merge(p, {"fill": {"from_data": str(tmp_path / "fill.data")},
                            "gate": {"opening": "lift", "lift_speed": 0.5, "lift_height": 0.03},
                            "flow": {"duration": 0.08}})
    run2 = tmp_path / "lift"
    scenes.run_scene("full_flume", lift, run2, np=NP)
    deck = (run2 / "in.deck").read_text()
    # no fill; the cut again (it removes nothing from a fill cut the same way) before the opening
    assert "label rest_loop" not in deck and not (run2 / "init.data").exists()
    assert deck.index("delete_atoms region excess") < deck.index("unfix gate\n")
    assert deck.index("move/mesh mesh gate") < deck.index("\nrestart ")   # no restart with the gate up
    par2 = yaml.safe_load((run2 / "params.yaml").read_text())
    assert len(par2["derived"]["fill_from_sha256"]) == 64
    snaps2 = dumps(run2)
    e0, _ = snaps2[0]
    assert np.array_equal(np.sort(e0["id"]), np.sort(d0["id"]))
    past = lambda d: int((d["x"] > xg).sum())
    d_inst = next(d for d, st in snaps if st * par["time_step"] == pytest.approx(0.04, abs=1e-4))
    d_lift = next(d for d, st in snaps2 if st * par2["time_step"] == pytest.approx(0.04, abs=1e-4))
    assert past(d_lift) < 0.7 * past(d_inst)

    # the same fill under a lid (reservoir.lid): put in r_max above the cut plane, it
    # touches no grain at the opening (none is thrown), and it holds the fill below it
    lidded = scenes.merge(p, {"fill": {"from_data": str(tmp_path / "fill.data")},
                              "reservoir": {"lid": True}, "flow": {"duration": 0.04},
                              "output": {"dump_every_s": 0.02}})
    run3 = tmp_path / "lid"
    scenes.run_scene("full_flume", lidded, run3, np=NP)
    deck3 = (run3 / "in.deck").read_text()
    assert "meshes gate lid obst" in deck3 and "meshes lid obst" in deck3
    lid_tris = meshes.read_stl_triangles(run3 / "meshes" / "lid.stl")
    n = np.cross(lid_tris[0, 1] - lid_tris[0, 0], lid_tris[0, 2] - lid_tris[0, 0])
    n = n / np.linalg.norm(n) * np.sign(n[1])
    for d, st in dumps(run3):
        t = st * par2["time_step"]
        speed = np.sqrt(d["vx"] ** 2 + d["vy"] ** 2 + d["vz"] ** 2)
        # a released column throws its front at most at the dam-break speed 2 sqrt(g h);
        # a lid overlapping the fill by up to a radius would throw grains at metres per second
        assert speed.max() < 2 * math.sqrt(G * 0.05), t
        inside = d["x"] < xg
        gap = (np.c_[d["x"], d["y"], d["z"]][inside] - lid_tris[0, 0]) @ n + d["radius"][inside]
        assert gap.max() < 0.05 * par2["grain"]["mean_radius"], t   # under the lid, overlaps small


def test_full_flume_deposit_friction_packs_the_fill_denser(tmp_path):
    """fill.friction_deg: a frictionless deposit packs the same lattice denser
    than the study's 30 deg (nearer random close packing: 0.59 against 0.53
    over this 15 x 20 x 5 cm box, walls included), and the flow then runs with
    the pair's friction again (the deck gives it back before the opening)."""
    p = {"reservoir": {"length": 0.15, "height_upper": 0.05, "height_at_gate": 0.05},
         "rest": {"min_time": 0.1}, "flow": {"duration": 0.002},
         "output": {"dump_every_s": 0.0, "restart_every_s": 0.0}}
    phi = {}
    for mu in (None, 0.0):
        run = tmp_path / f"mu_{mu}"
        scenes.run_scene("full_flume", scenes.merge(p, {"fill": {"friction_deg": mu}}), run, np=NP)
        phi[mu] = yaml.safe_load((run / "fill.yaml").read_text())["solid_fraction"]
    assert phi[0.0] > phi[None] + 0.03, phi
    deck = (tmp_path / "mu_0.0" / "in.deck").read_text()
    assert deck.rindex("fix m_mu ") < deck.index("unfix gate\n")


def test_interrupted_cannon_resumes_from_restart(deposit, tmp_path):
    """A cannon run killed mid-flow (mpirun alone: its ranks, in process
    groups of their own, outlive it about a second, writing on; the resumed
    run waits for them, decks.scenes.runner.check_folder_free) continues
    from its restart files: the force series is complete (times increasing, same rows as an uninterrupted
    run) and its plateau agrees with the uninterrupted one (granular restarts
    are not bit-exact: velocities enter the forces at half steps)."""
    import os
    import signal
    import subprocess
    import time

    from decks.run import command, mpi_env

    p = {"sample": str(deposit / "sample.data"), "flume": {"width": 0.10},
         "cannon": {"feed_length": 0.25, "h_i": 0.03, "tail": 0.03},
         "output": {"dump_every_s": 0.01, "restart_every_s": 0.01}}
    ref = tmp_path / "ref"
    scenes.run_scene("cannon", p, ref, np=NP)
    run = tmp_path / "int"
    deck = scenes.render_scene("cannon", p, run)
    # a group of its own for the killpg below, in this session (tests/fake_slurm.py says why)
    proc = subprocess.Popen(command(deck, NP), cwd=run, env=mpi_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, preexec_fn=os.setpgrp)
    t0 = time.time()
    while len(list((run / "restart").glob("flow.*.restart"))) < 2:   # two complete restarts
        assert proc.poll() is None and time.time() - t0 < 300, "the run ended before two restarts"
        time.sleep(0.1)
    time.sleep(1.0)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    n_before = len(force(run)["time_s"])
    scenes.run_scene("cannon", p, run, np=NP)
    assert (run / "resumed_from.txt").exists()
    a, b = force(ref), force(run)
    assert n_before < len(b["time_s"]) == len(a["time_s"])
    assert np.all(np.diff(b["time_s"]) > 0)
    assert np.allclose(a["time_s"], b["time_s"])
    half = len(a["fx_N"]) // 2
    assert b["fx_N"][half:].mean() == pytest.approx(a["fx_N"][half:].mean(), rel=0.05)
    # the resumed run kept the snapshots written before the kill
    assert len(list((run / "dump").glob("particles.*"))) == len(list((ref / "dump").glob("particles.*")))
    # a changed deck does not resume from another run's restart files, nor keeps its snapshots
    p2 = scenes.merge(p, {"cannon": {"V_i": 2.5}})
    (run / "resumed_from.txt").unlink()
    stale = run / "dump" / "particles.999999999.txt"
    stale.write_text("ITEM: TIMESTEP\n999999999\n")
    scenes.run_scene("cannon", p2, run, np=NP)
    assert not (run / "resumed_from.txt").exists()
    assert not stale.exists()
