"""Bad parameters stop LIGGGHTS at set-up with the property and the pair in
the message; so does a time step above the safe step, with both values."""
import re

import pytest

from decks import LiggghtsError
from decks.materials import ParameterError, material_lines
from decks.render import render_deck
from decks.run import run_deck
from decks.timestep import critical_time_step
from decks.verification import R_MEAN, run_binary, two_type_materials


def binary_deck(materials_text: str, dt_s: float = 1e-6) -> str:
    return render_deck("verification_binary.in.j2", dict(
        target="grain", radius_m=R_MEAN, density=2500, v_impact_m_s=1.0, dt_s=dt_s, nsteps=10,
        gap_m=1e-4, drift_m_s=0.0, y0_m=0.0, box_m=0.05, skin_m=5e-4, ntypes=2,
        materials=materials_text, trace_every=10))


@pytest.mark.parametrize("change,pattern", [
    (dict(e_n=1.2), r"coefficientRestitution \(e_n\) of type pair \(1,1\) is 1\.2, allowed 0 < e_n <= 1"),
    (dict(e_wall=0.0), r"coefficientRestitution \(e_n\) of type pair \(1,2\) is 0, allowed"),
    (dict(alpha_c=-0.1), r"adhesionRatio \(alpha_c\) of type pair \(1,1\) is -0\.1, allowed >= 0"),
    (dict(E_wall=0.0), r"stiffnessModulus \(E_n, Pa\) of atom type 2 is 0, allowed > 0"),
    (dict(nu_grain=-0.2), r"stiffnessRatio \(nu\) of atom type 1 is -0\.2, allowed >= 0"),
    (dict(friction_deg=-10.0), r"coefficientFriction \(tan phi\) of type pair \(1,1\) is -0\.17\d+, allowed >= 0"),
])
def test_bad_parameter_stops_liggghts(tmp_path, change, pattern):
    m = two_type_materials(**change)
    with pytest.raises(ParameterError):
        m.check()                                   # the Python side says it first
    with pytest.raises(LiggghtsError, match=pattern):
        run_deck(binary_deck(material_lines(m, check=False)), tmp_path)


def test_time_step_above_safe_step_stops(tmp_path):
    m = two_type_materials()
    dt_crit, _ = critical_time_step(m, {"grain": (R_MEAN, R_MEAN, 2500)})
    with pytest.raises(LiggghtsError) as exc:
        run_deck(binary_deck(material_lines(m), dt_s=0.55 * dt_crit), tmp_path)
    msg = str(exc.value)
    found = re.search(r"timestep (\S+) s exceeds the safe step (\S+) s", msg)
    assert found, msg
    assert float(found.group(1)) == pytest.approx(0.55 * dt_crit, rel=1e-5)
    assert float(found.group(2)) == pytest.approx(0.5 * dt_crit, rel=1e-5)


def test_time_step_factor_is_configurable(tmp_path):
    m = two_type_materials()
    dt_crit, _ = critical_time_step(m, {"grain": (R_MEAN, R_MEAN, 2500)})
    run_deck(binary_deck(material_lines(m, time_step_factor=0.6), dt_s=0.55 * dt_crit), tmp_path)
    with pytest.raises(LiggghtsError, match=r"criticalTimeStepFactor is 3, allowed 0 < C_t <= 2"):
        run_deck(binary_deck(material_lines(m, time_step_factor=3.0), dt_s=1e-7), tmp_path / "b")


@pytest.mark.parametrize("E_wall,nu_grain,e_wall", [(1e7, 0.21, 0.5), (3.5714e5, 0.21, 0.5),
                                                    (1e9, 0.21, 0.3), (1e7, 0.9, 0.5)])
def test_python_and_plugin_agree_on_dt_crit(tmp_path, E_wall, nu_grain, e_wall):
    """The plugin prints its dt_crit; decks.timestep computes the same value
    (translation or rotation, grain-grain or grain-wall, whichever limits)."""
    m = two_type_materials(E_wall=E_wall, nu_grain=nu_grain, e_wall=e_wall)
    r = run_binary(tmp_path, target="plane", materials=m)
    logged = float(re.search(r"dt_crit (\S+) s", (tmp_path / "stdout.txt").read_text()).group(1))
    assert logged == pytest.approx(r["dt_crit_s"], rel=1e-5)
