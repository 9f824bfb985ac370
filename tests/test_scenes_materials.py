"""Materials of the scenes: the cohesive-run stiffness and the wall option."""
import pytest

from decks import scenes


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
