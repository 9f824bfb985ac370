"""Binary collisions with the walton law (scenes.md section 5).

Non-adhesive: restitution v_after/v_before = e_n = sqrt(k1/k2) exactly, for
any impact speed and stiffness; tolerance 1 % (the issue's), measured error
is ~1e-5 at dt = 0.02 dt_crit.

Adhesive (alpha_c = k3/k1 > 0), energy balance of one collision: loading on
k1 to delta_max stores (1/2) k1 delta_max^2 = (1/2) m_eff v0^2; unloading on
k2 returns (1/2) k1^2 delta_max^2 / k2 down to delta_c = delta_max (1 - k1/k2);
separating from delta_c to 0 against the attraction costs the triangle
(0,0)-(delta_c,0)-(delta*, -k3 delta*), delta* = k2 delta_c/(k2+k3), i.e.
(1/2) k2 k3 delta_c^2 / (k2 + k3).  With e = e_n, a = alpha_c:

    e_eff^2 = e^2 - a (1 - e^2)^2 / (1 + a e^2)        (bound if <= 0)

independent of the speed (the law is linear).  e = 0.5, a = 0.5 is the
borderline e_eff = 0.
"""
import math

import numpy as np
import pytest

from decks.timestep import contact_stiffnesses
from decks.verification import R_MEAN, grain_mass, run_binary, two_type_materials


def e_eff_adhesive(e: float, a: float) -> float:
    v2 = e * e - a * (1 - e * e) ** 2 / (1 + a * e * e)
    return math.sqrt(v2) if v2 > 0 else 0.0


@pytest.mark.parametrize("target", ["grain", "plane", "mesh"])
@pytest.mark.parametrize("e_n", [0.3, 0.5, 0.9])
@pytest.mark.parametrize("v_impact", [0.5, 3.0])
def test_restitution_equals_e_n(tmp_path, target, e_n, v_impact):
    m = two_type_materials(E_wall=3.5714e5, e_n=e_n)
    r = run_binary(tmp_path, target=target, v_impact_m_s=v_impact, materials=m)
    assert r["restitution"] == pytest.approx(e_n, rel=0.01)
    # the overlap peak is the elastic one of the loading branch: v sqrt(m_eff/k1)
    assert r["max_overlap_m"] == pytest.approx(v_impact * math.sqrt(r["m_eff"] / r["k1"]), rel=0.02)


@pytest.mark.parametrize("target", ["grain", "plane"])
def test_restitution_independent_of_stiffness(tmp_path, target):
    e = []
    for E in (1.0e6, 1.0e7, 1.0e8):
        m = two_type_materials(E_grain=E, E_wall=E / 28, e_n=0.5)
        e.append(run_binary(tmp_path / f"E{E:g}", target=target, v_impact_m_s=1.0,
                            materials=m)["restitution"])
    assert max(e) - min(e) < 0.005
    assert np.allclose(e, 0.5, rtol=0.01)


@pytest.mark.parametrize("e_n,alpha", [(0.5, 0.1), (0.5, 0.2), (0.5, 0.3), (0.9, 1.0), (0.7, 0.5)])
@pytest.mark.parametrize("v_impact", [0.5, 2.0])
def test_adhesive_restitution_energy_balance(tmp_path, e_n, alpha, v_impact):
    m = two_type_materials(e_n=e_n, alpha_c=alpha)
    r = run_binary(tmp_path, target="grain", v_impact_m_s=v_impact, materials=m,
                   duration_factor=4.0)
    expected = e_eff_adhesive(e_n, alpha)
    assert expected > 0.1
    assert r["restitution"] == pytest.approx(expected, rel=0.01)
    assert r["gap_end_m"] > 0          # the pair has separated


@pytest.mark.parametrize("alpha", [0.5, 1.0])
def test_unbreakable_pair_stays_bound_and_bounded(tmp_path, alpha):
    """e = 0.5 and alpha >= 0.5: e_eff^2 <= 0, the pair cannot separate. It
    oscillates on a k2 line (states 2 and 3) with no damping: the overlap
    stays inside (0, delta_max] and the kinetic energy does not grow."""
    m = two_type_materials(e_n=0.5, alpha_c=alpha)
    v0 = 1.0
    r = run_binary(tmp_path, target="grain", v_impact_m_s=v0, materials=m,
                   duration_factor=40.0, trace_every=5)
    tr = r["trace"]
    t, gap, v1, v2 = tr.T
    delta_max = v0 * math.sqrt(r["m_eff"] / r["k1"])
    in_contact = gap < 0
    first = np.argmax(in_contact)
    after = slice(first, None)
    assert in_contact[after].all(), "the bound pair separated"
    assert (-gap[after]).max() <= delta_max * 1.01
    rel_speed = np.abs(v2 - v1)
    n = len(rel_speed[after])
    early = rel_speed[after][n // 8: n // 4].max()
    late = rel_speed[after][-n // 8:].max()
    assert np.isfinite(late) and late <= early * 1.02
    if alpha == 0.5:
        # borderline: the pair ends with (almost) no relative motion
        assert late < 0.05 * v0


@pytest.mark.parametrize("v_impact", [4.0, 5.0])
def test_soft_plane_wall_holds_a_grain_pressed_past_its_centre(tmp_path, v_impact):
    """LIGGGHTS' primitive planes are two-sided; the walton model keeps a plane
    contact's first normal, so a grain whose centre is pressed through a very
    soft wall (the cohesive-run PVC, k1 about 175 N/m; overlap 1.5-1.9 R) is
    still pushed back and leaves with e_n, on its own side."""
    m = two_type_materials(E_wall=3.5714e4, e_n=0.5)
    r = run_binary(tmp_path, target="plane", v_impact_m_s=v_impact, materials=m)
    assert r["max_overlap_m"] > 1.4 * R_MEAN                 # the centre crossed the plane
    assert r["max_overlap_m"] == pytest.approx(v_impact * math.sqrt(r["m_eff"] / r["k1"]), rel=0.02)
    assert r["restitution"] == pytest.approx(0.5, rel=0.01)
    assert r["trace"][-1, 1] > 0                               # back on its side, gap open


def test_oblique_impact_on_soft_plane_past_its_centre_slides_with_the_kept_contact_point(tmp_path):
    """An oblique impact, sliding throughout, on the very soft plane of the
    test above (the centre crosses the plane).  The rigid-body answer of a
    sliding collision, J_t = mu J_n, and the angular momentum balance
    I dw = integral of -cri n x F_t dt about the kept contact point,
    cri = R - delta/2 with delta = R + |d| past the centre.  Before 0.1.1 the
    torque arm past the centre was the flipped geometry's (R + |d|)/2 instead
    of (R - |d|)/2 and the slip velocity's rotational part had the wrong sign;
    the balance was then off by +177 % (measured).  In the discrete run the
    impulses are exact sums of the traced per-step forces (velocity Verlet,
    zero force at both ends): measured errors ~1e-10."""
    e_n, v_n = 0.5, 4.5
    mu = math.tan(math.radians(19.0))                   # PVC wall friction
    v_t = 3.0 * v_n                 # sliding throughout needs v_t/v_n > 3.5 mu (1 + e) = 1.81
    m = two_type_materials(E_wall=3.5714e4, e_n=e_n, friction_wall_deg=19.0)
    r = run_binary(tmp_path, target="plane", v_impact_m_s=v_n, drift_m_s=v_t, materials=m,
                   box_m=0.1, trace_every=1, trace_spin=True)
    t, gap, vx, _, vy, wz, fx, fy = r["trace"].T
    R, dt = R_MEAN, r["dt_s"]
    mass = grain_mass(R)
    inertia = 0.4 * mass * R * R
    assert r["max_overlap_m"] > 1.4 * R_MEAN               # the centre crossed the plane
    # (a) normal momentum: restitution e_n, back on its own side
    assert r["restitution"] == pytest.approx(e_n, rel=0.01)
    assert gap[-1] > 0 and fx[-1] == 0.0 and fy[-1] == 0.0
    # (b) tangential momentum: sliding at every step that carries a force
    loaded = fx > 0
    assert loaded.sum() > 1000
    assert np.allclose(-fy[loaded], mu * fx[loaded], rtol=1e-6, atol=0)
    J_n = mass * (vx[-1] + v_n)
    J_t = mass * (vy[-1] - v_t)
    assert -J_t / J_n == pytest.approx(mu, rel=1e-6)
    assert vy[-1] - v_t == pytest.approx(-mu * (1 + e_n) * v_n, rel=1e-6)
    # (c) angular momentum about the kept contact point (n = +x):
    #     tau_z = -cri (n x F_t)_z = -cri F_y, cri = R - delta/2
    delta = -gap
    cri = R - 0.5 * delta
    torque_impulse = np.sum(np.where(loaded, -cri * fy, 0.0)) * dt
    assert inertia * wz[-1] == pytest.approx(torque_impulse, rel=1e-6)
    # friction opposes the slip of the contact point (v_t - cri w_z) and spins
    # the grain so that it decreases: w_z > 0 for v_t > 0 and n = +x
    slip = vy - cri * wz
    assert (slip[loaded] > 0).all() and (fy[loaded] < 0).all()
    assert wz[-1] > 0
    assert vy[-1] - R * wz[-1] < v_t


def test_oblique_impact_on_soft_plane_past_its_centre_sticks_on_the_kept_slip_velocity(tmp_path):
    """The sliding test above cannot see the slip velocity (a sliding force is
    mu F_n whatever the slip).  A slow tangential speed: the contact sticks for
    most of the impact, much of it past the centre, and in every sticking step
    the force increment is -k_s(state) V_s dt with V_s = v_t - cri w_z the slip
    of the kept contact point (n = +x; k_s loading, k_s/e_n^2 unloading), the
    half-step velocities of velocity Verlet reconstructed from the trace.
    Before 0.1.1 past the centre V_s was v_t + cri' w_z (wrong sign and arm):
    misfit 2.2 x the largest increment, now ~5e-11 (measured)."""
    e_n, v_n = 0.5, 4.5
    mu = math.tan(math.radians(19.0))
    m = two_type_materials(E_wall=3.5714e4, e_n=e_n, friction_wall_deg=19.0)
    r = run_binary(tmp_path, target="plane", v_impact_m_s=v_n, drift_m_s=0.3 * v_n, materials=m,
                   box_m=0.1, trace_every=1, trace_spin=True)
    t, gap, vx, _, vy, wz, fx, fy = r["trace"].T
    R, dt = R_MEAN, r["dt_s"]
    mass = grain_mass(R)
    inertia = 0.4 * mass * R * R
    ks = contact_stiffnesses(m, "grain", "wall", R, R)[3]
    delta = -gap
    cri = R - 0.5 * delta
    kt = np.where(delta >= np.maximum.accumulate(delta), ks, ks / e_n ** 2)   # state 1, else 2
    v_half = vy - 0.5 * dt * fy / mass                  # the velocities the step's force saw
    w_half = wz - 0.5 * dt * (-cri * fy) / inertia
    expected = -kt * (v_half - cri * w_half) * dt
    loaded = fx > 0
    stick = np.zeros_like(loaded)
    stick[1:] = loaded[1:] & loaded[:-1] & (np.abs(fy[1:]) < (1 - 1e-9) * mu * fx[1:])
    crossed = stick & (delta > R)
    assert crossed.sum() > 1000 and (stick & (delta < R)).sum() > 100
    dF = np.zeros_like(fy)
    dF[1:] = np.diff(fy)
    scale = np.abs(expected[stick]).max()
    assert np.abs(dF[stick] - expected[stick]).max() < 1e-6 * scale
