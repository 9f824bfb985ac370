"""Stored energy of one walton contact (postproc.contact_energy) against the
work done on it, integrated by hand along load / unload / reload paths: the
dissipated work (done on the contact minus stored) never decreases, is
constant while the contact unloads or reloads on its k2 line or its k3
branch, and equals all the work done once the contact has opened (stored 0).
Pure paths (a transcription of the plugin's state table), the plugin's own
path (tests/test_contact_path.py's driven grain) and a free binary collision
(KE + stored = KE_0 - dissipated at every step)."""
import math

import numpy as np
import pytest

from decks.timestep import contact_stiffnesses
from decks.verification import grain_mass, run_binary, run_path, two_type_materials
from postproc.contact_energy import (contact_energy_J, normal_energy_J, pair_stiffnesses, plane_energy_J,
                                     tangential_energy_J, tangential_stiffness)

K1 = 24660.0            # N/m: E_n 1e7 Pa x R 2.466 mm
E_N = 0.5


def trial_force_law(deltas, k1, k2, k3):
    """F_n, delta_c, state along an overlap path: the plugin's default
    classification (normal_model_walton.h's table, decision 0005)."""
    dc = 0.0
    F, DC, S = [], [], []
    for d in deltas:
        if d <= 0:
            dc, f, s = 0.0, 0.0, 0
        else:
            f2, f1 = k2 * (d - dc), k1 * d
            if f2 >= f1:
                s, f, dc = 1, f1, d * (1 - k1 / k2)
            elif f2 > 0:
                s, f = 2, f2
            elif k3 <= 0:
                s, f = 3, 0.0
            elif f2 > -k3 * d:
                s, f = 3, f2
            else:
                s, f, dc = 4, -k3 * d, d * (k2 + k3) / k2
        F.append(f), DC.append(dc), S.append(s)
    return np.array(F), np.array(DC), np.array(S)


def work_done(delta, force):
    """Work done on the contact from the first point: the trapezoid rule of
    F d(delta) (exact on each straight piece of the law)."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(delta))])


def path(*legs, step=1e-8):
    """Overlaps from 0 through the turning points ``legs`` (m), ``step`` apart."""
    pts = [0.0]
    for target in legs:
        n = max(1, int(round(abs(target - pts[-1]) / step)))
        pts.extend(np.linspace(pts[-1], target, n + 1)[1:])
    return np.array(pts)


def check_ledger(delta, force, dc, state, k1, k2, k3, tol_J):
    stored, adhesive = normal_energy_J(delta, dc, state, k1, k2, k3)
    diss = work_done(delta, force) - stored
    assert np.diff(diss).min() > -tol_J, "dissipated work decreased: energy created"
    assert diss.min() > -tol_J
    assert (adhesive <= tol_J).all() and (adhesive <= stored + tol_J).all()   # elastic part >= 0
    return stored, adhesive, diss


def test_stiffnesses_are_the_decks():
    m = two_type_materials(E_wall=3.5714e5, alpha_c=0.5)
    for a, b, ra, rb in (("grain", "grain", 2.4e-3, 2.5e-3), ("grain", "wall", 2.4e-3, 2.4e-3)):
        got = pair_stiffnesses(m, a, b, np.array([ra]), np.array([rb]))
        assert np.allclose([g[0] for g in got], contact_stiffnesses(m, a, b, ra, rb), rtol=1e-14)


def test_hand_values():
    k1, k3 = K1, 0.5 * K1
    k2 = k1 / E_N ** 2
    d = 4e-5
    dc = d * (1 - k1 / k2)                       # on the k1 line at its peak
    # non-adhesive: the k2 line down to delta_c gives back (k1 d)^2 / (2 k2)
    s, a = normal_energy_J(d, dc, 1, k1, k2, 0.0)
    assert s == pytest.approx((k1 * d) ** 2 / (2 * k2), rel=1e-12) and a == 0.0
    # adhesive: minus the triangle 0 - delta* - delta_c under the axis
    d_star = k2 * dc / (k2 + k3)
    s, a = normal_energy_J(d, dc, 1, k1, k2, k3)
    assert a == pytest.approx(-0.5 * k3 * dc * d_star, rel=1e-12)
    assert s == pytest.approx((k1 * d) ** 2 / (2 * k2) + a, rel=1e-12)
    # state 0 (set-up pass, no history yet) is read as state 1
    assert normal_energy_J(d, 0.0, 0, k1, k2, k3)[0] == pytest.approx(s, rel=1e-12)
    # on the k3 branch and in the non-adhesive state 3
    assert normal_energy_J(1e-5, 1e-5 * (k2 + k3) / k2, 4, k1, k2, k3)[0] == pytest.approx(-0.5 * k3 * 1e-10)
    assert normal_energy_J(2e-5, dc, 3, k1, k2, 0.0) == (0.0, 0.0)
    assert normal_energy_J(-1e-6, dc, 2, k1, k2, k3) == (0.0, 0.0)


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
def test_pure_paths_dissipation_never_decreases(alpha):
    k1, k2, k3 = K1, K1 / E_N ** 2, alpha * K1
    # load to 40 um, unload to 5 (states 2, 3, 4 with adhesion), reload to 30 (inside the
    # envelope), on past the old peak to 60 (state 1 again), unload to 20, reload to 35, open
    d = path(4e-5, 0.5e-5, 3e-5, 6e-5, 2e-5, 3.5e-5, 0.0)
    f, dc, st = trial_force_law(d, k1, k2, k3)
    assert set(np.unique(st)) >= ({1, 2, 3, 4} if alpha else {1, 2, 3})
    # the trapezoid rule cuts the corner of a step that crosses a kink of the
    # law (k2 line to k3 branch): up to (k2 + k3) step^2 / 2 created there
    tol = 0.5 * (k2 + k3) * 1e-8 ** 2 * 1.01
    stored, adhesive, diss = check_ledger(d, f, dc, st, k1, k2, k3, tol)
    # constant while unloading / reloading inside the envelope (states 2, 3, 4)
    inside = (st[1:] != 1) & (st[:-1] != 1)
    assert np.abs(np.diff(diss)[inside]).max() < tol
    assert np.abs(np.diff(diss)[inside & (st[1:] == st[:-1])]).max() < 1e-18   # no kink: exact
    # closed at the end: nothing stored, all the work dissipated
    assert stored[-1] == 0.0 and diss[-1] == pytest.approx(work_done(d, f)[-1])
    # at the first peak: (1 - k1/k2) of the elastic work on the k1 line, and the adhesive triangle
    i = int(np.argmax(d >= 4e-5))
    assert diss[i] == pytest.approx(0.5 * k1 * d[i] ** 2 * (1 - k1 / k2)
                                    + 0.5 * k3 * dc[i] * k2 * dc[i] / (k2 + k3), rel=1e-5)
    if alpha:
        assert adhesive.min() < 0 and stored.min() < 0


def test_tangential_spring():
    """F_s^2 / (2 k_t) with the state's stiffness; a slip path with a Coulomb
    limit: dissipation grows only while sliding.  A change of state at fixed
    F_s changes the value by k2/k1 without work (the incremental law has no
    potential: documented, reported by the ledger)."""
    ks, k1, k2 = 5000.0, K1, K1 / E_N ** 2
    assert tangential_stiffness([0, 1, 2, 3, 4], ks, k1, k2, 0.0).tolist() == [ks, ks, 4 * ks, 0.0, 4 * ks]
    assert tangential_stiffness([3, 4], ks, k1, k2, 0.5 * k1).tolist() == [4 * ks, 4 * ks]
    assert tangential_stiffness([2, 3, 4], ks, k1, k2, 0.5 * k1, "k1").tolist() == [4 * ks, ks, ks]
    with pytest.raises(ValueError):
        tangential_stiffness(1, ks, k1, k2, 0.0, "k3")
    kt, fmax = ks, 0.05
    s = np.concatenate([np.linspace(0, 3e-5, 301), np.linspace(3e-5, -2e-5, 501)[1:]])
    F, W = [0.0], [0.0]
    for a, b in zip(s[:-1], s[1:]):
        f = float(np.clip(F[-1] - kt * (b - a), -fmax, fmax))
        W.append(W[-1] - 0.5 * (F[-1] + f) * (b - a))      # work done on the spring
        F.append(f)
    F, W = np.array(F), np.array(W)
    diss = W - tangential_energy_J(F, kt)
    assert np.diff(diss).min() > -1e-15 and diss[-1] > 0
    sticking = np.abs(F[1:]) < fmax * (1 - 1e-9)
    assert np.abs(np.diff(diss)[sticking]).max() < 1e-13
    # vector form; the jump of a state change
    assert tangential_energy_J(np.array([[3.0, 4.0, 0.0]]), 10.0)[0] == pytest.approx(1.25)
    e1, e2 = (contact_energy_J(1e-5, 0.75e-5, st, 0.02, k1, k2, 0.0, ks)["tangential_J"] for st in (1, 2))
    assert e1 / e2 == pytest.approx(k2 / k1)


def test_plane_contact_from_its_force():
    """A plane wall's contact known by its force and overlap (no history in
    LIGGGHTS' output): the stored energy of the non-adhesive law's history."""
    k1, k2, ks = K1, K1 / E_N ** 2, 5000.0
    d = path(4e-5, 1e-5, 3e-5, 5e-5, 0.0)
    f, dc, st = trial_force_law(d, k1, k2, 0.0)
    ft = np.where((st == 3) | (st == 0), 0.0, 0.01)       # no tangential force without a normal one
    normal, tang = plane_energy_J(f, ft, d, k1, k2, ks)
    e = contact_energy_J(d, dc, st, ft, k1, k2, 0.0, ks)
    assert np.allclose(normal, e["normal_J"], rtol=1e-9, atol=1e-18)
    # state 1 told by F_n = k1 delta: a point of state 2 on the k1 line (the reload reaching it,
    # within rounding) is read as state 1, the state it takes at the next step
    on_k1 = np.isclose(f, k1 * d, rtol=1e-9, atol=0)
    assert np.allclose(tang[~on_k1 | (st == 1)], e["tangential_J"][~on_k1 | (st == 1)], rtol=1e-12, atol=0)
    assert np.count_nonzero(on_k1 & (st == 2)) == 1
    assert plane_energy_J(-1.0, 0.5, 1e-5, k1, k2, ks) == (0.0, 0.0)


V = 0.01      # m/s, driving speed (tests/test_contact_path.py's)
DT = 1.0e-6   # s


def steps(d_m):
    return int(round(d_m / (V * DT)))


@pytest.mark.parametrize("alpha", [0.0, 0.5])
def test_plugin_path_ledger_closes(tmp_path, alpha):
    """The plugin's own force, delta_c and state along a driven path: the
    work done on the contact minus its stored energy never decreases, and
    all of it is dissipated once the contact has opened."""
    seg = [(-V, steps(4e-5)), (V, steps(3.5e-5)), (-V, steps(1.5e-5)), (V, steps(3e-5))]
    r = run_path(tmp_path, seg, materials=two_type_materials(e_n=E_N, alpha_c=alpha))
    k1, k2, k3, ks = r["k"]
    d, fn, dc, st = r["delta_m"], r["Fn_N"], r["delta_c_m"], r["state"]
    tol = 0.5 * (k2 + k3) * (V * DT) ** 2 * 1.01     # a kink's trapezoid error (above)
    stored, adhesive, diss = check_ledger(d, fn, dc, st, k1, k2, k3, tol)
    assert set(np.unique(st)) == ({1, 2, 3, 4} if alpha else {1, 2, 3})
    # the last dumped step is the last one in contact (delta < one step of 1e-8 m)
    assert abs(stored[-1]) < 1e-6 * np.abs(stored).max()
    assert diss[-1] == pytest.approx(work_done(d, fn)[-1], rel=1e-6)
    if alpha:
        assert adhesive.min() < 0


def test_binary_collision_ke_plus_stored(tmp_path):
    """A free adhesive collision (alpha_c 0.2, e_n 0.5, 1 m/s; 0.02 dt_crit):
    at every step KE + stored = KE_0 - dissipated, dissipated never decreases
    (to the leapfrog's (omega dt)^2 shadow term), and after the contact the
    dissipated energy is the law's, KE_0 (1 - e_eff^2)."""
    a, e = 0.2, E_N
    m = two_type_materials(e_n=e, alpha_c=a)
    r = run_binary(tmp_path, "grain", 1.0, materials=m, trace_every=1, contacts_every=1)
    c, tr = r["contacts"], r["trace"]
    mass = grain_mass(2.466e-3)
    step_tr = np.rint(tr[:, 0] / r["dt_s"]).astype(int)
    ke = 0.5 * mass * (tr[:, 2] ** 2 + tr[:, 3] ** 2)
    ke0 = 0.5 * mass * 2 * 0.5 ** 2
    k1, k2, k3, _ = contact_stiffnesses(m, "grain", "grain", 2.466e-3, 2.466e-3)
    stored_c, _ = normal_energy_J(c["delta_m"], c["delta_c_m"], c["state"], k1, k2, k3)
    stored = np.zeros(len(tr))
    idx = np.searchsorted(step_tr, c["step"])
    assert (step_tr[idx] == c["step"]).all()
    stored[idx] = stored_c
    diss = ke0 - ke - stored
    assert len(c["step"]) > 100 and set(np.unique(c["state"])) == {1, 2, 3, 4}
    assert diss.min() > -1e-4 * ke0
    assert np.diff(diss).min() > -1e-4 * ke0
    e_eff2 = e ** 2 - a * (1 - e ** 2) ** 2 / (1 + a * e ** 2)
    assert diss[-1] == pytest.approx(ke0 * (1 - e_eff2), rel=2e-3)
    assert stored[-1] == 0.0 and math.isclose(r["restitution"] ** 2, e_eff2, rel_tol=5e-3)
