"""Coulomb limit with cohesion (contact_laws.md section 4): a grain pressed on
another (state 1, overlap delta) and then sheared (orbiting about it at
constant overlap) slides at

    |F_s| = F_n tan(phi) + F_s^coh,   F_s^coh = -F_n^adh tan(phi),
    F_n^adh = -k3 k2 delta_c / (k2 + k3),  delta_c = delta (1 - k1/k2).
"""
import math

import pytest

from decks.verification import run_path, two_type_materials

V, PRESS_STEPS = 0.01, 3000          # 30 um of overlap at 1e-8 m per step


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("phi_deg", [18.0, 30.0])
def test_sliding_force_with_cohesion(tmp_path, alpha, phi_deg):
    m = two_type_materials(e_n=0.5, alpha_c=alpha, friction_deg=phi_deg)
    r = run_path(tmp_path, [(-V, PRESS_STEPS)], materials=m, orbit_period_s=0.5, orbit_steps=3000)
    k1, k2, _, ks = r["k"]
    k3 = alpha * k1
    delta = V * 1.0e-6 * PRESS_STEPS
    fn = k1 * delta
    delta_c = delta * (1 - k1 / k2)
    f_adh = -k3 * k2 * delta_c / (k2 + k3)
    f_slide = fn * math.tan(math.radians(phi_deg)) - f_adh * math.tan(math.radians(phi_deg))
    orbit = r["step"] > PRESS_STEPS
    assert r["delta_m"][orbit] == pytest.approx(delta, rel=1e-6)      # overlap kept
    assert r["Fn_N"][orbit] == pytest.approx(fn, rel=1e-6)
    ft = r["Ft_N"][orbit]
    # elastic build-up first (strictly below the limit), then sliding at the limit
    assert ft[0] < 0.5 * f_slide
    assert ft[-500:] == pytest.approx(f_slide, rel=1e-6)
    assert ft.max() <= f_slide * (1 + 1e-9)
