"""sweep.by_alpha_c: settings for some alpha_c of one method (a cohesive slow
drag's longer bed and later plateau window), merged over the config's, and
checked as those sections are."""

import copy

import pytest
import yaml
from snakemake.utils import validate

from pipeline import param_check, sweep

from conftest import ROOT

SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"

BASE = {
    "ranks": 2,
    "sweep": {"Fr_by_method": {"slow_drag": [0.6], "cannon": [2.5]}, "alpha_c": [0.0, 1.0],
              "obstacles": [{"name": "r44", "screen": "r44"}], "seeds": [1], "cohesive_stiffness": True},
    "samples": {"slow_drag": {"sample": {"length": 0.30, "width": 0.20, "thickness": 0.05}, "trim_walls": []}},
    "scene_defaults": {"slow_drag": {"mould": {"length": 0.30, "width": 0.20}, "drag": {"end_gap": 0.09}}},
    "reduction": {"postproc": {"dt_s": 0.025,
                               "slow_drag_plateau": {"start_travel_m": 0.06, "end_wall_gap_m": 0.09}}},
}
ENTRY = {"alpha_c": [1.0], "method": "slow_drag",
         "samples": {"sample": {"length": 0.45}},
         "scene_defaults": {"mould": {"length": 0.45}},
         "reduction": {"slow_drag_plateau": {"start_travel_m": 0.20, "end_wall_gap_m": 0.09}}}


def _cfg(entry=ENTRY):
    cfg = copy.deepcopy(BASE)
    cfg["sweep"]["by_alpha_c"] = [copy.deepcopy(entry)]
    return cfg


def test_entries_apply_to_their_method_and_alpha_only():
    cfg = _cfg()
    validate(cfg, str(SCHEMA))
    samples, runs = sweep.expand(cfg)
    coh = runs["slow_drag_r44_a1_Fr0p6_s1"]
    dry = runs["slow_drag_r44_a0_Fr0p6_s1"]
    assert coh["overrides"]["mould"] == {"length": 0.45, "width": 0.20}
    assert dry["overrides"]["mould"] == {"length": 0.30, "width": 0.20}
    assert samples[coh["sample"]]["overrides"]["sample"]["length"] == 0.45
    assert samples[dry["sample"]]["overrides"]["sample"]["length"] == 0.30
    assert coh["sample"] != dry["sample"]          # its own deposit, hashed on its parameters
    # the reduction: the config's, the entry's merged over it; none given to the others
    assert coh["reduction"] == {"dt_s": 0.025,
                                "slow_drag_plateau": {"start_travel_m": 0.20, "end_wall_gap_m": 0.09}}
    assert "reduction" not in dry and "reduction" not in runs["cannon_r44_a1_Fr2p5_s1"]
    assert runs["cannon_r44_a1_Fr2p5_s1"]["overrides"].get("mould") is None
    # without the entry, the other runs are exactly as before (their records' keys hold)
    _, plain = sweep.expand(BASE)
    for rid in ("slow_drag_r44_a0_Fr0p6_s1", "cannon_r44_a1_Fr2p5_s1"):
        assert plain[rid] == runs[rid]
    param_check.check_config(cfg)
    param_check.check_sweep(cfg, samples, runs)


@pytest.mark.parametrize("change, message", [
    (lambda e: e["scene_defaults"].update(mould={"lenght": 0.45}),
     r"sweep\.by_alpha_c\[0\]\.scene_defaults\.mould\.lenght = 0\.45: unknown key \(did you mean length\?\)"),
    (lambda e: e["samples"].update(sampel={"length": 0.45}),
     r"sweep\.by_alpha_c\[0\]\.samples\.sampel = .*unknown key \(did you mean sample\?\)"),
    (lambda e: e.update(alpha_c=[0.5]),
     r"sweep\.by_alpha_c\[0\]\.alpha_c\[0\] = 0\.5: not one of sweep\.alpha_c \(0, 1\)"),
    (lambda e: e["scene_defaults"].update(drag={"speed": 0.3}),
     r"sweep\.by_alpha_c\[0\]\.scene_defaults\.drag\.speed = 0\.3: set by sweep\.Fr"),
])
def test_a_bad_entry_is_refused_naming_its_key(change, message):
    entry = copy.deepcopy(ENTRY)
    change(entry)
    with pytest.raises(param_check.ConfigError, match=message):
        param_check.check_config(_cfg(entry))


def test_an_entry_reduction_and_values_get_the_checks_of_their_sections():
    entry = copy.deepcopy(ENTRY)
    entry["reduction"]["slow_drag_plateau"]["start_travel_m"] = 2.0
    cfg = _cfg(entry)
    with pytest.raises(param_check.ConfigError, match=r"slow_drag_plateau\.start_travel_m = 2\.0: must be in \[0, 1\] m"):
        param_check.check_sweep(cfg, *sweep.expand(cfg))
    entry = copy.deepcopy(ENTRY)
    entry["scene_defaults"]["mould"]["length"] = 0.40          # the 45 cm bed in a 40 cm mould
    cfg = _cfg(entry)
    with pytest.raises(param_check.ConfigError, match=r"sample\.length = 0\.45 m: the slow drag's bed does not fit"):
        param_check.check_sweep(cfg, *sweep.expand(cfg))


def test_the_schema_refuses_an_unknown_entry_key():
    cfg = _cfg(dict(ENTRY, methd="slow_drag"))
    with pytest.raises(param_check.ConfigError, match=r"sweep\.by_alpha_c\[0\]\.methd = .*unknown key \(did you mean method\?\)"):
        param_check.check_keys(cfg, SCHEMA)
    assert yaml.safe_load(SCHEMA.read_text())["properties"]["sweep"]["properties"]["by_alpha_c"]["default"] == []
