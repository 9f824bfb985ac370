"""Fr, reference area and Cd against the study's own numbers (numerical_results.yaml,
experiments_force.csv)."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from postproc.dimensionless import drag_coefficient, froude, reference_area

REF = Path(__file__).resolve().parents[1] / ".." / "shared" / "reference"


def test_full_flume_centre_values():
    # numerical_results.yaml: h_c = 3.05 cm, U_c = 3.2 m/s, Phi_c = 0.5, F = 14.67 N on r44
    Fr = froude(3.2, 0.0305)
    assert Fr == pytest.approx(5.850, abs=5e-4)
    area = reference_area(0.04, 0.04, 0.0305)
    assert area["S_o_m2"] == pytest.approx(0.04 * 0.0305)
    assert area["formula"] == "S_o = l_o * min(h_o, h_e)" and area["choice"] == "min"
    assert drag_coefficient(14.67, 2500, 0.5, 3.2, area["S_o_m2"]) == pytest.approx(1.879, abs=5e-4)


def test_cannon_reference_froude():
    # parameters.yaml cannon_reference: V_i = 3 m/s, h_i = 4 cm -> Fr 4.8
    assert froude(3.0, 0.04) == pytest.approx(4.8, abs=0.02)


def test_reference_area_choices():
    a = reference_area(0.04, 0.03, 0.05, "max")
    assert a["h_ref_m"] == 0.05 and a["S_o_m2"] == pytest.approx(0.002)
    b = reference_area(0.04, 0.03, 0.05, "min", width_correction=True, R_m_m=0.0025)
    assert b["l_eff_m"] == pytest.approx(0.045) and b["S_o_m2"] == pytest.approx(0.045 * 0.03)
    assert b["formula"] == "S_o = (l_o + 2 R_m) * min(h_o, h_e)"
    with pytest.raises(ValueError):
        reference_area(0.04, 0.03, 0.05, "mean")
    with pytest.raises(ValueError):
        reference_area(0.04, 0.03, 0.05, width_correction=True)


EXPERIMENTS = [  # screen, h_o, l_o (m), F (N), wall velocity, S_o, Cd(0.40), Cd(0.59)
    ("r33", 0.03, 0.03, 11.3, 2.72, 9.0e-4, 3.395, 2.302),
    ("r44", 0.04, 0.04, 15.0, 2.72, 12.08e-4, 3.358, 2.276),
    ("r38", 0.03, 0.08, 26.4, 2.72, 24.0e-4, 2.973, 2.015),
    ("r48", 0.04, 0.08, 30.7, 2.72, 24.16e-4, 3.435, 2.329),
]


@pytest.mark.parametrize("screen,h_o,l_o,F,U,S,cd40,cd59", EXPERIMENTS)
def test_experimental_drag_coefficients(screen, h_o, l_o, F, U, S, cd40, cd59):
    # bead B, h_e = 3.02 cm at D_o = 10 cm (experiments_flow.csv); S_o = l_o min(h_o, h_e)
    area = reference_area(l_o, h_o, 0.0302)
    assert area["S_o_m2"] == pytest.approx(S, rel=1e-9)
    assert drag_coefficient(F, 2500, 0.40, U, S) == pytest.approx(cd40, abs=2e-3)
    assert drag_coefficient(F, 2500, 0.59, U, S) == pytest.approx(cd59, abs=2e-3)


def test_experiment_table_file_if_present():
    f = REF / "experiments_force.csv"
    if not f.exists():
        pytest.skip("shared/reference not beside the repository")
    df = pd.read_csv(f)
    df = df[~df["screen"].str.startswith("c")]                     # rectangles only
    for _, r in df.iterrows():
        Cd = drag_coefficient(r.F_palier_N, 2500, 0.40, r.wall_velocity_m_s, r.S_o_m2)
        assert Cd == pytest.approx(r["Cd_Phi_0.40"], abs=2e-3), r.screen
    flow = pd.read_csv(REF / "experiments_flow.csv")
    fr = [froude(u, h / 100) for u, h in zip(flow.wall_velocity_depth_mean_m_s, flow.h_palier_cm)]
    np.testing.assert_allclose(fr, flow.Fr_wall, atol=2e-3)
