"""Materials of the scenes: the cohesive-run stiffness and the wall option."""
import pytest
import yaml

from decks import materials, scenes
from decks.scenes.common import CONTACT_COLUMNS


def test_cohesive_stiffness_divides_every_type_like_the_study():
    p = scenes.cohesive_variant(scenes.default_params("cannon"), 1.0)
    m = scenes.scene_materials(p)
    assert m.per_type["grain"]["E_n"] == pytest.approx(1.0e6)
    assert m.per_type["wall"]["E_n"] == pytest.approx(3.5714e4)
    assert m.per_type["obstacle"]["E_n"] == pytest.approx(1.0e6)
    assert m.pair("grain", "grain")["alpha_c"] == 1.0


def test_walls_can_keep_the_dry_stiffness():
    p = scenes.merge(scenes.cohesive_variant(scenes.default_params("cannon"), 1.0),
                     {"materials": {"wall_E_n_divided_by": 1.0}})
    m = scenes.scene_materials(p)
    assert m.per_type["grain"]["E_n"] == pytest.approx(1.0e6)
    assert m.per_type["wall"]["E_n"] == pytest.approx(3.5714e5)
    with pytest.raises(scenes.ParameterError, match="wall_E_n_divided_by"):
        scenes.scene_materials(scenes.merge(p, {"materials": {"wall_E_n_divided_by": 0.0}}))


# ---------------------------------------------------------------------------
# materials.choices: the cohesive law's switches (decision 0029)
# ---------------------------------------------------------------------------

SWITCH_PROPS = ("adhesiveTangentialStiffness", "stateClassification", "state4Tangential")
OTHER_READINGS = {"adhesive_tangential_stiffness": "k1", "state_classification": "overlap_rate",
                  "state4_tangential": "bonded"}


def _render(tmp_path, choices):
    p = scenes.merge(scenes.default_params("deposit"),
                     {"materials": {"choices": choices}, "output": {"contacts_every_s": 0.01}})
    scenes.render_scene("deposit", p, tmp_path)
    return (tmp_path / "in.deck").read_text(), yaml.safe_load((tmp_path / "params.yaml").read_text())


def test_default_choices_write_no_property_line(tmp_path):
    p = scenes.default_params("cannon")
    assert p["materials"]["choices"] == {"adhesive_tangential_stiffness": "k2_over_k1",
                                         "state_classification": "trial_force",
                                         "state4_tangential": "net_normal"}
    deck, record = _render(tmp_path, {})
    assert not any(prop in deck for prop in SWITCH_PROPS)
    assert record["materials"]["choices"] == p["materials"]["choices"]
    assert record["output"]["contact_columns"] == CONTACT_COLUMNS
    # given explicitly at its default: the same deck
    deck2, _ = _render(tmp_path / "explicit", dict(p["materials"]["choices"]))
    assert deck2 == deck


@pytest.mark.parametrize("key", sorted(OTHER_READINGS))
def test_other_reading_writes_its_line_before_pair_style(tmp_path, key):
    deck, record = _render(tmp_path, {key: OTHER_READINGS[key]})
    prop = materials.CHOICES[key][0]
    lines = [l for l in deck.splitlines() if "property/global" in l and any(s in l for s in SWITCH_PROPS)]
    assert len(lines) == 1 and f"{prop} scalar 1" in lines[0]
    assert deck.index(lines[0]) < deck.index("\npair_style") < deck.index("wall/gran")
    cols = record["output"]["contact_columns"]
    if key == "state_classification":
        # one more contact history value: the previous overlap, after state
        assert cols[cols.index("state") + 1] == "delta_prev" and len(cols) == 13
        # state written "%.0f" (a double: "%d" printed garbage), then delta_prev, fs, delta
        assert "c_pgl[13]" in deck and '%.0f %.10g %.10g %.10g %.10g %.10g"' in deck
    else:
        assert cols == CONTACT_COLUMNS and "c_pgl[13]" not in deck


@pytest.mark.parametrize("choices,pattern", [
    ({"state_classification": "rate"},
     r"materials\.choices\.state_classification = 'rate': allowed 'trial_force' \(the default\) or 'overlap_rate'"),
    ({"adhesive_tangential_stiffness": "k_s"},
     r"materials\.choices\.adhesive_tangential_stiffness = 'k_s': allowed 'k2_over_k1' \(the default\) or 'k1'"),
    ({"state4_tangential": None},
     r"materials\.choices\.state4_tangential = None: allowed 'net_normal' \(the default\) or 'bonded'"),
    ({"state4": "bonded"}, r"materials\.choices\.state4: unknown switch \(known: adhesive_tangential_stiffness"),
])
def test_bad_choice_is_refused_naming_the_key(choices, pattern):
    p = scenes.merge(scenes.default_params("cannon"), {"materials": {"choices": choices}})
    with pytest.raises(scenes.ParameterError, match=pattern):
        scenes.scene_materials(p)


def test_config_check_knows_the_switches():
    from pipeline import param_check
    known = param_check.known_params("cannon")
    assert param_check.unknown_keys({"materials": {"choices": {"state_classification": "overlap_rate"}}},
                                    known) == []
    out = param_check.unknown_keys({"materials": {"choices": {"state_clasification": "overlap_rate"}}}, known)
    assert len(out) == 1 and "unknown key" in out[0] and "state_classification" in out[0]
