"""The atlas and the cohesive choices as typed study records (pipeline.atlas_study,
pipeline.choice_study): what their rule files read, tested as plain Python."""
import copy
import re
from pathlib import Path

import pytest
import yaml

from pipeline import atlas_study, choice_study

ROOT = Path(__file__).resolve().parent.parent
SCHEMAS = ROOT / "workflow" / "schemas"


@pytest.fixture
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)          # the configs name each other relative to the checkout


def test_the_atlas_study_holds_every_run_of_its_config(at_root):
    a = atlas_study.load("config/atlas.yaml", SCHEMAS)
    # 4 alpha_c x (4 slow-drag + 10 cannon Fr) x 3 seeds; the check: 2 Fr x 2 alpha_c x 2 methods x 3 seeds
    assert len(a.atlas_ids) == 4 * 14 * 3 == 168
    assert len(a.reference_ids) == 24 and len(a.trim_pairs) == 8 * 3
    assert set(a.runs) == set(a.atlas_ids) | set(a.reference_ids)
    assert all(r.startswith("atlas_") for r in a.atlas_ids) and all(r.startswith("atlasref_") for r in a.reference_ids)
    # every run names a registered sample; the slow drag's check reuses the atlas' beds (not trimmed)
    assert {r["sample"] for r in a.runs.values()} == set(a.samples)
    ref_slow = {a.runs[r]["sample"] for r in a.reference_ids if a.runs[r]["scene"] == "slow_drag"}
    assert ref_slow and all(s.startswith("atlas_") for s in ref_slow)
    assert len(a.samples) == 9          # 3 seeds x (cannon, slow drag, the cannon's reference-size deposit)
    for atlas_run, ref_run in a.trim_pairs:
        assert atlas_run[len("atlas_"):] == ref_run[len("atlasref_"):]
    assert a.records_dir == "data/atlas/runs"
    assert atlas_study.load("config/atlas.yaml", SCHEMAS) is a           # read once per file


def test_a_check_point_outside_the_atlas_is_refused_naming_it(at_root):
    a = atlas_study.load("config/atlas.yaml", SCHEMAS)
    conf = copy.deepcopy(a.conf)
    conf["atlas"]["reference_size"]["check"]["Fr_by_method"] = {"cannon": [3.0]}
    with pytest.raises(ValueError, match=r"atlas.reference_size.check points not in the atlas sweep: .*Fr3"):
        atlas_study.expand(conf, "my_atlas.yaml")


def test_the_choices_study_pairs_each_run_with_an_atlas_default(at_root):
    a = atlas_study.load("config/atlas.yaml", SCHEMAS)
    c = choice_study.load("config/cohesive_choices.yaml", a, SCHEMAS)
    assert c.error is None and len(c.runs) > 0
    assert c.ids == sorted(c.runs)
    assert {p[2] for p in c.pairs} == set(c.runs)
    defaults = {p[1] for p in c.pairs if p[1].startswith("atlas_")}
    assert defaults and defaults <= set(a.atlas_ids)
    assert all(r["reduction"] is not None for r in c.runs.values())
    assert c.known_choices()[0] == "default" and len(c.known_choices()) == 1 + len(c.conf["choices"])
    assert choice_study.load("config/cohesive_choices.yaml", a, SCHEMAS) is c


def test_a_choices_config_on_another_atlas_carries_its_error_and_no_run(at_root, tmp_path):
    a = atlas_study.load("config/atlas.yaml", SCHEMAS)
    conf = yaml.safe_load((ROOT / "config/cohesive_choices.yaml").read_text())
    conf["base_config"] = "config/other_atlas.yaml"
    path = tmp_path / "choices.yaml"
    path.write_text(yaml.safe_dump(conf))
    c = choice_study.load(str(path), a, SCHEMAS)
    assert c.runs == {} and c.pairs == ()
    assert "is not the atlas' config" in c.error and "config/other_atlas.yaml" in c.error


def test_the_obstacle_studies_are_one_set_of_runs_with_their_fr_batches(at_root):
    from pipeline import obstacle_studies
    s = obstacle_studies.load("config/parametric.yaml", SCHEMAS)
    assert s.ids == tuple(sorted(s.runs)) and all(r.startswith("param_") for r in s.ids)
    assert {r["sample"] for r in s.runs.values()} == set(s.samples)
    assert all(r["ranks"] == int(s.conf["ranks"]) for r in s.runs.values())
    across = s.conf["parametric"]["across_Fr"]
    at_fr = s.selected({"Fr": across["Fr"]})
    # each across-Fr obstacle at each of its Fr and alpha_c, 3 seeds: one run each, never twice
    assert len(at_fr) == len(across["obstacles"]) * len(across["Fr"]) * len(across["alpha_c"]) * 3
    assert {s.runs[r]["obstacle"] for r in at_fr} == set(across["obstacles"])
    width = s.selected({"studies": ["width"]})
    assert width and all("width" in s.members[s.runs[r]["obstacle"]] for r in width)
    with pytest.raises(ValueError, match=r"parametric_select.studies: \['nope'\] not in .*studies: screens"):
        s.selected({"studies": ["nope"]})
    assert s.records_dir == "data/obstacles/runs"


def test_an_across_fr_obstacle_in_no_study_is_refused_naming_the_known_ones(at_root):
    from pipeline import obstacle_studies
    s = obstacle_studies.load("config/parametric.yaml", SCHEMAS)
    conf = copy.deepcopy(s.conf)
    conf["parametric"]["across_Fr"]["obstacles"] = ["r44", "no_such"]
    with pytest.raises(ValueError, match=r"parametric.across_Fr.obstacles \['no_such'\] are in no study"):
        obstacle_studies.expand(conf, "my_parametric.yaml", check=False)


def test_the_material_studies_hold_each_value_once_and_their_batches(at_root):
    from pipeline import material_studies
    s = material_studies.load("config/materials.yaml", SCHEMAS)
    assert s.ids == sorted(s.runs) and all(r.startswith("mat_") for r in s.ids)
    assert {r["sample"] for r in s.runs.values()} == set(s.samples)
    assert all(r["ranks"] == int(s.conf["ranks"]) for r in s.runs.values())
    assert set(s.members) == set(s.runs)
    # a study's batch: its own runs and the reference runs at its points
    e_n = s.selected({"studies": ["e_n"]})
    assert e_n and all(any(m.study == "e_n" for m in s.members[r]) for r in e_n)
    assert any(r.startswith("mat_reference_") for r in e_n)
    with pytest.raises(ValueError, match=r"materials_select.studies: \['nope'\] not in .*studies: k_n"):
        s.selected({"studies": ["nope"]})
    assert material_studies.load("config/materials.yaml", SCHEMAS) is s


def test_a_material_value_out_of_range_is_refused_naming_the_file(at_root):
    from pipeline import material_studies
    s = material_studies.load("config/materials.yaml", SCHEMAS)
    conf = copy.deepcopy(s.conf)
    conf["materials"]["studies"][1]["values"] = [0.5, 1.5]         # e_n above 1
    with pytest.raises(ValueError, match=r"my_materials.yaml: .*e_n.* = 1.5 -, allowed 0 < e_n <= 1"):
        material_studies.expand(conf, "my_materials.yaml", check=False)


def test_the_bed_study_takes_its_reference_bed_from_the_atlas_records(at_root):
    from pipeline import bed_study
    s = bed_study.load("config/slow_drag_bed.yaml", SCHEMAS)
    sb = s.conf["slow_drag_bed"]
    others = [b for b in sb["beds"] if b["name"] != sb["reference_bed"]]
    # every bed but the reference has its own runs and deposits; the reference's are the atlas records
    assert {r.split("_")[1] for r in s.ids} == {b["name"] for b in others}
    assert len(s.runs) == len(others) * len(s.reference)
    assert all(p.startswith(f"{sb['atlas_records']}/atlas_slow_drag_") for p in s.reference.values())
    assert {r["sample"] for r in s.runs.values()} == set(s.samples)
    # a reference record of another key is named, not silently taken: the error names
    # reference runs only, and there is an error exactly when it names one
    named = set(re.findall(r"atlas_slow_drag_\w+", s.error or ""))
    assert named <= {f"atlas_{rid}" for rid in s.reference}
    assert (s.error is None) == (not named)


def test_a_bed_list_without_its_reference_carries_the_error(at_root):
    from pipeline import bed_study
    s = bed_study.load("config/slow_drag_bed.yaml", SCHEMAS)
    conf = copy.deepcopy(s.conf)
    conf["slow_drag_bed"]["reference_bed"] = "nope"
    b = bed_study.expand(conf, "my_bed.yaml")
    assert b.runs == {} and "include reference_bed 'nope'" in b.error
