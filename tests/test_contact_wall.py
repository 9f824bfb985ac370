"""Coulomb friction of the grain-wall contact (the flume's PVC base: the
walton / walton_coulomb wall law, E_n 3.5714e5 Pa, friction 19 deg), against
rigid-body mechanics of one sphere on a plane:

- launched at v0 without spin on a level base, it slips with deceleration
  mu g until v = 5/7 v0 (rolling), at t = 2 v0 / (7 mu g);
- the friction given again mid-run (``fix m_mu`` redefined, as the full
  flume's fill.friction_deg does) applies from the next run on;
- on the 43 deg flume base it rolls without slipping (mu >= 2/7 tan 43 deg),
  accelerating at 5/7 g sin 43 deg: the base friction does no work on it.
"""
import math

import numpy as np
import pytest

from decks.run import run_deck

G = 9.81
R = 2.466e-3
MU_WALL = math.tan(math.radians(19.0))
MU_GRAIN = math.tan(math.radians(30.0))
MU_OBST = math.tan(math.radians(18.0))


def _deck(gvec, v0, steps, every=100, then=""):
    mu = [MU_GRAIN, MU_WALL, MU_OBST, MU_WALL, 0, 0, MU_OBST, 0, 0]
    return f"""units si
atom_style sphere
atom_modify map array
boundary f f p
newton off
communicate single vel yes
region box block -0.5 3.0 -0.01 0.1 -0.05 0.05 units box
create_box 3 box
neighbor 0.001 bin
neigh_modify delay 0
pair_style gran model walton tangential walton_coulomb
pair_coeff * *
fix m_E all property/global stiffnessModulus peratomtype 1e7 357140 1e7
fix m_nu all property/global stiffnessRatio peratomtype 0.21 0.31 0.34
fix m_e all property/global coefficientRestitution peratomtypepair 3 {' '.join(['0.5'] * 9)}
fix m_mu all property/global coefficientFriction peratomtypepair 3 {' '.join(f'{m:.10g}' for m in mu)}
fix m_dt all property/global criticalTimeStepFactor scalar 0.5
timestep 9.679287374e-06
create_atoms 1 single 0.0 {R * 0.9999:.10g} 0.0 units box
set atom 1 diameter {2 * R:.10g} density 2500
velocity all set {v0} 0.0 0.0 units box
fix grav all gravity {G} vector {gvec[0]:.10g} {gvec[1]:.10g} 0.0
fix w_base all wall/gran model walton tangential walton_coulomb primitive type 2 yplane 0.0
fix integr all nve/sphere
variable t equal step*dt
variable vx equal vx[1]
variable wz equal omegaz[1]
fix out all print {every} "${{t}} ${{vx}} ${{wz}}" file slide.txt screen no title "t vx wz"
run {steps}
{then}"""


def _series(tmp_path, gvec, v0, steps):
    run_deck(_deck(gvec, v0, steps), tmp_path)
    d = np.loadtxt(tmp_path / "slide.txt", skiprows=1)
    return d[:, 0], d[:, 1], d[:, 2]


def test_slip_then_roll_on_the_level_pvc_base(tmp_path):
    v0 = 1.0
    t, vx, wz = _series(tmp_path, (0.0, -1.0), v0, 15000)
    t_roll = 2 * v0 / (7 * MU_WALL * G)
    slip = (t > 0.005) & (t < 0.8 * t_roll)          # after the first settling onto the wall
    decel = -np.polyfit(t[slip], vx[slip], 1)[0]
    assert decel == pytest.approx(MU_WALL * G, rel=0.01)
    rolling = t > 1.2 * t_roll
    assert vx[rolling] == pytest.approx(5 / 7 * v0, rel=0.005)
    assert -wz[rolling] * R == pytest.approx(vx[rolling], rel=0.005)   # no slip: v = -omega_z R
    t_reached = t[np.argmax(vx <= 5 / 7 * v0 * 1.002)]
    assert t_reached == pytest.approx(t_roll, rel=0.03)


def test_rolls_without_slip_down_the_43_degree_base(tmp_path):
    a = math.radians(43.0)
    assert MU_WALL >= 2 / 7 * math.tan(a)            # the condition for rolling without slip
    t, vx, wz = _series(tmp_path, (math.sin(a), -math.cos(a)), 0.0, 20000)
    late = t > 0.02
    acc = np.polyfit(t[late], vx[late], 1)[0]
    assert acc == pytest.approx(5 / 7 * G * math.sin(a), rel=0.01)
    assert -wz[late] * R == pytest.approx(vx[late], rel=0.01)


def test_friction_given_again_applies_from_the_next_run(tmp_path):
    """decks.materials.friction_line redefined between two runs (the full
    flume's deposit friction, then the flow's): the slip deceleration changes
    from mu_1 g to mu_2 g at the second run."""
    from decks.materials import Materials, friction_line
    mu2 = math.tan(math.radians(5.0))
    m = Materials(types=["grain", "wall", "obstacle"],
                  per_type={t: {"E_n": 1e7, "nu": 0.2} for t in ("grain", "wall", "obstacle")},
                  per_pair={"grain-grain": {"e_n": 0.5, "friction_deg": 30.0},
                            "grain-wall": {"e_n": 0.5, "friction_deg": 5.0},
                            "grain-obstacle": {"e_n": 0.5, "friction_deg": 18.0},
                            "wall-wall": {"e_n": 0.5, "friction_deg": 0.0},
                            "obstacle-obstacle": {"e_n": 0.5, "friction_deg": 0.0},
                            "wall-obstacle": {"e_n": 0.5, "friction_deg": 0.0}})
    v0, n1 = 1.0, 2000                               # 0.019 s at mu_1, then mu_2 (both slipping)
    run_deck(_deck((0.0, -1.0), v0, n1, every=20, then=friction_line(m) + "\nrun 3000\n"), tmp_path)
    t, vx = np.loadtxt(tmp_path / "slide.txt", skiprows=1, usecols=(0, 1)).T
    t1 = n1 * 9.679287374e-06
    first = (t > 0.005) & (t < t1 - 1e-4)
    second = t > t1 + 1e-3
    assert vx[second].min() > 5 / 7 * v0 * 1.01                  # still slipping
    assert -np.polyfit(t[first], vx[first], 1)[0] == pytest.approx(MU_WALL * G, rel=0.01)
    assert -np.polyfit(t[second], vx[second], 1)[0] == pytest.approx(mu2 * G, rel=0.02)
