"""Contact parameters of the walton / walton_coulomb laws, per atom type and
per type pair, and their LIGGGHTS ``fix property/global`` form; the materials
and grain sizes of a scene's parameter set.

Units: stiffness modulus E_n in Pa, stiffness ratio nu, restitution e_n,
friction as an angle in degrees (written to the deck as tan(phi)), adhesion
ratio alpha_c; all dimensionless but E_n.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

# ParameterError lives with the parameter helpers; importable from here as before
from .params import ParameterError, number, positive, value

#: atom types of the scene decks, in deck order (type 1 grain, 2 wall, 3 obstacle;
#: a cannon with ``cannon.feed_adhesion: false`` adds 4, its feed grains: :func:`with_feed_type`)
TYPES = ("grain", "wall", "obstacle")

#: switches of the cohesive law that the reference leaves open (decision 0029,
#: docs/contact_models.md): ``materials.choices.<key>`` -> (the plugin's
#: optional global scalar property, (reading 0 = the default, reading 1)).
#: A deck gets the property line only for a value other than the default.
CHOICES = {
    # k_s in the adhesive states 3 and 4: k_s k2/k1 (decision 0002) or plain k_s
    "adhesive_tangential_stiffness": ("adhesiveTangentialStiffness", ("k2_over_k1", "k1")),
    # the normal state: the trial force against the k1, 0, -k3 lines (decision
    # 0005) or the state table read literally with the overlap rate's sign
    "state_classification": ("stateClassification", ("trial_force", "overlap_rate")),
    # the Coulomb limit: tan(phi) (F_n - F_n^adh) (0 in state 4), or
    # tan(phi) max(F_n, 0) + F_s^coh (the bonded spring kept in state 4)
    "state4_tangential": ("state4Tangential", ("net_normal", "bonded")),
}


def check_choices(choices: dict, where: str = "materials.choices") -> None:
    """Refuse an unknown switch or a value that is not one of its two readings."""
    if not isinstance(choices, dict):
        raise ParameterError(f"{where} = {choices!r}: must be a mapping of "
                             f"{', '.join(CHOICES)}")
    for key, v in choices.items():
        if key not in CHOICES:
            raise ParameterError(f"{where}.{key}: unknown switch (known: {', '.join(CHOICES)})")
        default, other = CHOICES[key][1]
        if v not in (default, other):
            raise ParameterError(f"{where}.{key} = {v!r}: allowed {default!r} (the default) "
                                 f"or {other!r}")


@dataclass
class Materials:
    """Atom types in deck order (type 1 = ``types[0]``) with their parameters.

    ``per_type[name] = {"E_n": Pa, "nu": -}``;
    ``per_pair["a-b"] = {"e_n": -, "friction_deg": deg, "alpha_c": -}``
    (pair keys in either order; alpha_c optional, default 0);
    ``choices[key]`` the cohesive law's switches (:data:`CHOICES`; absent:
    the default reading).
    """

    types: list[str]
    per_type: dict[str, dict]
    per_pair: dict[str, dict] = field(default_factory=dict)
    choices: dict[str, str] = field(default_factory=dict)

    def choice(self, key: str) -> str:
        """The reading of switch ``key`` (its default when not given)."""
        return self.choices.get(key, CHOICES[key][1][0])

    @property
    def history_values(self) -> int:
        """Contact history values of a grain-grain contact (walton, walton_coulomb):
        delta_c, state, [delta_prev with state_classification overlap_rate], fs (3)."""
        return 5 + (self.choice("state_classification") == "overlap_rate")

    def type_id(self, name: str) -> int:
        return self.types.index(name) + 1

    def pair(self, a: str, b: str) -> dict:
        for key in (f"{a}-{b}", f"{b}-{a}"):
            if key in self.per_pair:
                return self.per_pair[key]
        raise ParameterError(f"materials: no pair parameters for '{a}-{b}'")

    def check(self) -> None:
        """Refuse a missing or out-of-range contact parameter (ParameterError,
        named by its key and unit) before LIGGGHTS reads the deck."""
        for name in self.types:
            if name not in self.per_type:
                raise ParameterError(f"materials: no parameters for type '{name}'")
            p = self.per_type[name]
            if not p.get("E_n", 0) > 0:
                raise ParameterError(f"materials.{name}.E_n = {p.get('E_n')} Pa, allowed > 0")
            if not p.get("nu", -1) >= 0:
                raise ParameterError(f"materials.{name}.nu = {p.get('nu')}, allowed >= 0")
        for a in self.types:
            for b in self.types:
                p = self.pair(a, b)
                e = p.get("e_n")
                if e is None or not 0 < e <= 1:
                    raise ParameterError(f"materials.{a}-{b}.e_n = {e}, allowed 0 < e_n <= 1")
                f = p.get("friction_deg")
                if f is None or not 0 <= f < 90:
                    raise ParameterError(
                        f"materials.{a}-{b}.friction_deg = {f}, allowed 0 <= phi < 90")
                al = p.get("alpha_c", 0.0)
                if not al >= 0:
                    raise ParameterError(f"materials.{a}-{b}.alpha_c = {al}, allowed >= 0")
        check_choices(self.choices)

    def matrix(self, key: str, default=None, transform=lambda v: v) -> list[float]:
        out = []
        for a in self.types:
            for b in self.types:
                v = self.pair(a, b).get(key, default)
                out.append(transform(v))
        return out

    @property
    def adhesive(self) -> bool:
        return any(v > 0 for v in self.matrix("alpha_c", 0.0))


def _fmt(values) -> str:
    return " ".join(f"{v:.10g}" for v in values)


def choice_lines(m: Materials) -> str:
    """The ``fix property/global`` lines of the switches of ``m`` that are not
    at their default (:data:`CHOICES`; "" for the defaults).  They must come
    before ``pair_style`` and ``fix wall/gran``: with state_classification
    overlap_rate the contact history gets one more value when the model is
    created."""
    check_choices(m.choices)
    lines = []
    for key, (prop, readings) in CHOICES.items():
        v = m.choice(key)
        if v != readings[0]:
            lines.append(f"fix m_{prop} all property/global {prop} scalar {readings.index(v)}"
                         f"    # materials.choices.{key}: {v}")
    return "\n".join(lines)


def material_lines(m: Materials, time_step_factor: float | None = None, check: bool = True,
                   choices: bool = True) -> str:
    """The ``fix property/global`` lines of the walton laws for ``m``.

    ``check=False`` skips the Python range checks (to test the plugin's own);
    ``choices=False`` leaves out the switches' lines (:func:`choice_lines`;
    the scene decks write them before ``pair_style``)."""
    if check:
        m.check()
    n = len(m.types)
    lines = [
        f"fix m_E all property/global stiffnessModulus peratomtype "
        f"{_fmt(m.per_type[t]['E_n'] for t in m.types)}",
        f"fix m_nu all property/global stiffnessRatio peratomtype "
        f"{_fmt(m.per_type[t]['nu'] for t in m.types)}",
        f"fix m_e all property/global coefficientRestitution peratomtypepair {n} "
        f"{_fmt(m.matrix('e_n'))}",
        friction_line(m),
    ]
    if any(v != 0 for v in m.matrix("alpha_c", 0.0)):
        lines.append(f"fix m_alpha all property/global adhesionRatio peratomtypepair {n} "
                     f"{_fmt(m.matrix('alpha_c', 0.0))}")
    if time_step_factor is not None:
        lines.append(f"fix m_dt all property/global criticalTimeStepFactor scalar "
                     f"{time_step_factor:.6g}")
    if choices and choice_lines(m):
        lines.append(choice_lines(m))
    return "\n".join(lines)


def friction_line(m: Materials) -> str:
    """The ``fix m_mu`` line (tan of each pair's friction angle).  Given again
    with other values in a deck, it changes the friction from the next run on
    (the contact laws read their properties at each run's set-up)."""
    return (f"fix m_mu all property/global coefficientFriction peratomtypepair {len(m.types)} "
            f"{_fmt(m.matrix('friction_deg', transform=lambda d: math.tan(math.radians(d))))}")


def builtin_hooke_lines(n_types: int, youngs_Pa: float = 9.6519e7, poisson: float = 0.25,
                        e_n: float = 0.5, friction_deg: float = 30.0, char_velocity_m_s: float = 3.0,
                        hysteresis: bool = False) -> str:
    """Property lines of LIGGGHTS' built-in hooke (and hooke/hysteresis) model,
    the baseline of the benchmarks.  With the defaults k_n is about 25 000 N/m
    for the mean reference pair, the walton k1 of the study."""
    n = n_types
    mat = lambda v: " ".join([f"{v:.10g}"] * (n * n))
    lines = [
        f"fix m_Y all property/global youngsModulus peratomtype {' '.join([f'{youngs_Pa:.10g}'] * n)}",
        f"fix m_p all property/global poissonsRatio peratomtype {' '.join([f'{poisson:.10g}'] * n)}",
        f"fix m_e all property/global coefficientRestitution peratomtypepair {n} {mat(e_n)}",
        f"fix m_mu all property/global coefficientFriction peratomtypepair {n} "
        f"{mat(math.tan(math.radians(friction_deg)))}",
        f"fix m_cv all property/global characteristicVelocity scalar {char_velocity_m_s:.10g}",
    ]
    if hysteresis:
        lines += [f"fix m_k2 all property/global coefficientMaxElasticStiffness peratomtypepair {n} {mat(1.0 / e_n ** 2)}",
                  f"fix m_kc all property/global coefficientAdhesionStiffness peratomtypepair {n} {mat(0.0)}",
                  f"fix m_phi all property/global coefficientPlasticityDepth peratomtypepair {n} {mat(0.05)}"]
    return "\n".join(lines)


# ---------------------------------------------------------------------------
# the materials and grains of a scene's parameter set
# ---------------------------------------------------------------------------

def scene_materials(p: dict) -> Materials:
    """Materials (types grain, wall, obstacle) of a parameter set."""
    mp = value(p, "materials")
    div = number(p, "materials.E_n_divided_by", 0.0, lo_open=True)
    # the study lowers every stiffness (walls included) in its cohesive runs;
    # wall_E_n_divided_by keeps the PVC walls stiffer (a documented departure:
    # at E_n/10 grains under a cohesive dead zone sink up to 2 R into the base)
    wall_div = div if mp.get("wall_E_n_divided_by") is None else \
        number(p, "materials.wall_E_n_divided_by", 0.0, lo_open=True)
    per_type = {}
    for t in TYPES:
        positive(p, f"materials.{t}.E_n")
        number(p, f"materials.{t}.nu", 0.0)
        per_type[t] = {"E_n": float(mp[t]["E_n"]) / (wall_div if t == "wall" else div),
                       "nu": float(mp[t]["nu"])}
    pairs = {}
    for key, v in value(p, "materials.pairs").items():
        pairs[key] = dict(v)
    for key in ("grain-grain", "grain-wall", "grain-obstacle"):
        if key not in pairs:
            raise ParameterError(f"materials.pairs.{key}: missing value")
        number(p, f"materials.pairs.{key}.e_n", 0.0, 1.0, lo_open=True)
        number(p, f"materials.pairs.{key}.friction_deg", 0.0, 90.0, hi_open=True)
        if key != "grain-grain" and float(pairs[key].get("alpha_c", 0.0)) != 0.0:
            raise ParameterError(f"materials.pairs.{key}.alpha_c = {pairs[key]['alpha_c']}: "
                                 "only grain-grain contacts are adhesive in the study")
    number({"a": pairs["grain-grain"].get("alpha_c", 0.0)}, "a", 0.0)
    # wall/obstacle pairs never touch each other: any valid value
    for a, b in (("wall", "wall"), ("wall", "obstacle"), ("obstacle", "obstacle")):
        pairs.setdefault(f"{a}-{b}", {"e_n": 0.5, "friction_deg": 0.0})
    choices = mp.get("choices") or {}
    check_choices(choices)
    m = Materials(list(TYPES), per_type, pairs, dict(choices))
    m.check()
    return m


#: the fourth atom type of a cannon with ``cannon.feed_adhesion: false``: feed grains
FEED_TYPE = "feed"


def with_feed_type(m: Materials) -> Materials:
    """``m`` with a fourth atom type, the cannon's feed grains (``cannon.feed_adhesion:
    false``): the grain's element parameters and every pair of the grain's, but no
    adhesion with the flow's grains (feed-grain alpha_c = 0); feed-feed is grain-grain
    (alpha_c kept: the feed holds together as the flow's grains do)."""
    g = "grain"
    per_type = dict(m.per_type)
    per_type[FEED_TYPE] = dict(m.per_type[g])
    pairs = dict(m.per_pair)
    for other in m.types:
        if other != g:
            pairs[f"{FEED_TYPE}-{other}"] = dict(m.pair(g, other))
    pairs[f"{FEED_TYPE}-{g}"] = {**m.pair(g, g), "alpha_c": 0.0}
    pairs[f"{FEED_TYPE}-{FEED_TYPE}"] = dict(m.pair(g, g))
    out = Materials(list(m.types) + [FEED_TYPE], per_type, pairs)
    out.check()
    return out


def grain_radii(p: dict) -> tuple[float, float, float, float]:
    """(R_mean, R_min, R_max) in m and the density in kg/m^3 of the grains (radii uniform in R_mean (1 +- spread))."""
    r = positive(p, "grain.mean_radius")
    s = number(p, "grain.radius_spread", 0.0, 0.5, hi_open=True)
    rho = positive(p, "grain.density")
    return r, r * (1 - s), r * (1 + s), rho

