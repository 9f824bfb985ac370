"""Critical time step of the walton law (contact_laws.md section 5), and the
step of a scene's parameter set.

Same rule as the plugin's guard (contact_models/normal_model_walton.h), so a
deck can be checked and its step chosen before LIGGGHTS starts:

    dt_crit = min over grain types i and contact partners j of
              min( sqrt(m_i / max(k2, k3)), sqrt(J_i / (k_s2 R_i^2)) )

with the grain's own mass m_i (the lightest grain: smallest radius), the
unloading stiffness k2 = k1 / e_n^2 at the largest radii (stiffest contact),
k_s2 = k_s k2/k1, J = 2/5 m R^2; a wall or obstacle is a mirror grain of the
touching grain's radius.  All SI.
"""
from __future__ import annotations

import math

import numpy as np

from .materials import Materials, grain_radii, scene_materials
from .params import ParameterError, number, positive


def harmonic(a, b):
    """2ab/(a+b): two springs in series written as a harmonic mean; 0 where
    a + b = 0. Numbers, or numpy arrays (element by element)."""
    if np.ndim(a) == 0 and np.ndim(b) == 0:
        return 2.0 * a * b / (a + b) if a + b > 0 else 0.0
    a, b = np.asarray(a, float), np.asarray(b, float)
    s = a + b
    return np.where(s > 0, 2.0 * a * b / np.where(s > 0, s, 1.0), 0.0)


def contact_stiffnesses(m: Materials, a: str, b: str, r_a_m, r_b_m):
    """(k1, k2, k3, k_s) in N/m for a contact of types a, b with radii in m
    (numbers, or numpy arrays of radii: arrays of stiffnesses)."""
    pa, pb = m.per_type[a], m.per_type[b]
    kna, knb = pa["E_n"] * r_a_m, pb["E_n"] * r_b_m
    k1 = harmonic(kna, knb)
    ks = harmonic(pa["nu"] * kna, pb["nu"] * knb)
    p = m.pair(a, b)
    k2 = k1 / p["e_n"] ** 2
    k3 = k1 * p.get("alpha_c", 0.0)
    return k1, k2, k3, ks


def critical_time_step(m: Materials, grains: dict[str, tuple[float, float, float]]) -> tuple[float, str]:
    """dt_crit in s and the limiting pair "a-b".

    ``grains[type] = (r_min_m, r_max_m, density_kg_m3)`` for every type that
    has atoms; every other type of ``m`` is a wall (mirror grain).  Both ends
    of each size range are checked (for the walton law the smallest grain
    limits, m/k growing with R).
    """
    best = (math.inf, "")
    for a, (rmin, rmax, rho) in grains.items():
        for ra in (rmin, rmax):
            mass = rho * 4.0 / 3.0 * math.pi * ra ** 3
            for b in m.types:
                rb = grains[b][1] if b in grains else ra
                _, k2, k3, ks = contact_stiffnesses(m, a, b, ra, rb)
                dt = math.sqrt(mass / max(k2, k3))
                ks2 = ks / m.pair(a, b)["e_n"] ** 2
                if ks2 > 0:
                    dt = min(dt, math.sqrt(0.4 * mass / ks2))
                if dt < best[0]:
                    best = (dt, f"{a}-{b}")
    return best


def scene_time_step(p: dict) -> dict:
    """{time_step, dt_crit, safe_step, limiting_pair} in s; checks the step."""
    m = scene_materials(p)
    r, rmin, rmax, rho = grain_radii(p)
    dt_crit, pair = critical_time_step(m, {"grain": (rmin, rmax, rho)})
    factor = number(p, "materials.critical_time_step_factor", 0.0, 1.0, lo_open=True)
    safe = factor * dt_crit
    if p.get("time_step") is not None:
        dt = positive(p, "time_step")
        key = "time_step"
    else:
        dt = number(p, "time_step_fraction", 0.0, lo_open=True) * dt_crit
        key = "time_step_fraction"
    if dt > safe * (1 + 1e-12):
        raise ParameterError(
            f"{key}: time step {dt:.4g} s is above the safe step {safe:.4g} s "
            f"(= {factor:g} x dt_crit {dt_crit:.4g} s, pair {pair})")
    return {"time_step": dt, "dt_crit": dt_crit, "safe_step": safe, "limiting_pair": pair}

