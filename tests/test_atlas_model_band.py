"""The model-choice band (postproc.atlas.model_band) on synthetic choices tables."""

import math

import numpy as np
import pandas as pd
import pytest

from conftest import choice_row as row
from postproc.atlas import (ATLAS_BAND_COLUMNS, BAND_COLUMNS, CHOICES_COLUMNS, band_at,
                            band_for_prediction, band_table, widen_interval, with_model_band)


def choices():
    """cannon at Fr 2.5 and 4.8, slow drag at Fr 1.0; alpha_c 0.5 and 1."""
    rows = [
        # cannon, alpha 0.5: tangential_k1 wins at Fr 2.5 (-0.12), rolling at 4.8 (+0.08)
        row("tangential_k1", "cannon", 2.5, 0.5, -0.12, sem=0.03),
        row("rolling", "cannon", 2.5, 0.5, 0.05),
        row("timestep", "cannon", 2.5, 0.5, 0.50, is_open=False),     # a control: never counts
        row("tangential_k1", "cannon", 4.8, 0.5, 0.02),
        row("rolling", "cannon", 4.8, 0.5, 0.08, sem=0.02),
        # cannon, alpha 1
        row("tangential_k1", "cannon", 2.5, 1.0, 0.20, sem=0.04),
        row("rolling", "cannon", 2.5, 1.0, 0.10),
        row("tangential_k1", "cannon", 4.8, 1.0, 0.03),
        row("rolling", "cannon", 4.8, 1.0, -0.04),
        # slow drag, one Fr; one choice not computed at alpha 1
        row("tangential_k1", "slow_drag", 1.0, 0.5, 0.06),
        row("rolling", "slow_drag", 1.0, 0.5, -0.09),
        row("tangential_k1", "slow_drag", 1.0, 1.0, 0.15),
        row("rolling", "slow_drag", 1.0, 1.0, np.nan),
        # a choice with a control: +0.30 against the default, +0.02 of its own
        row("bed_settled", "slow_drag", 1.0, 1.0, 0.30, control="bed_control", own=0.02),
    ]
    return pd.DataFrame(rows, columns=list(CHOICES_COLUMNS))


@pytest.fixture(scope="module")
def bands():
    return band_table(choices())


def pick(bands, method, Fr, alpha):
    b = bands[(bands["method"] == method) & np.isclose(bands["Fr"], Fr)
              & np.isclose(bands["alpha_c"], alpha)]
    assert len(b) == 1
    return b.iloc[0]


# ------------------------------------------------------------------------- band_table
def test_band_table_max_abs_change_and_its_choice(bands):
    assert list(bands.columns) == list(BAND_COLUMNS)
    assert len(bands) == 6
    b = pick(bands, "cannon", 2.5, 0.5)
    # |-0.12| beats 0.05; the closed control's 0.50 does not count
    assert b["band_rel"] == pytest.approx(0.12) and b["band_choice"] == "tangential_k1"
    assert b["band_sign"] == -1 and b["band_rel_noise"] == pytest.approx(0.03)
    assert b["n_choices"] == 2
    b = pick(bands, "cannon", 4.8, 0.5)
    assert (b["band_rel"], b["band_choice"], b["band_sign"]) == (pytest.approx(0.08), "rolling", 1)
    assert b["band_rel_noise"] == pytest.approx(0.02)
    b = pick(bands, "slow_drag", 1.0, 0.5)
    assert (b["band_rel"], b["band_choice"], b["band_sign"]) == (pytest.approx(0.09), "rolling", -1)
    # a missing (NaN) row is not measured; a choice with a control counts by its
    # own change (0.02 against its control, not 0.30 against the default)
    b = pick(bands, "slow_drag", 1.0, 1.0)
    assert b["n_choices"] == 2 and b["band_choice"] == "tangential_k1"
    assert b["band_rel"] == pytest.approx(0.15)


def test_band_table_excludes_closed_choices():
    t = pd.DataFrame([row("timestep", "cannon", 2.5, 0.5, 0.5, is_open=False),
                      row("rolling", "cannon", 2.5, 0.5, 0.01)])
    b = band_table(t)
    assert len(b) == 1 and b.iloc[0]["band_choice"] == "rolling"
    assert b.iloc[0]["band_rel"] == pytest.approx(0.01)
    # only closed choices at a point: no band row there
    assert band_table(t.iloc[:1]).empty
    # 'open' read back from a CSV as text
    t["open"] = ["false", "true"]
    assert band_table(t).iloc[0]["band_choice"] == "rolling"


def test_band_table_missing_column():
    t = choices().drop(columns=["own_change"])
    with pytest.raises(ValueError) as e:
        band_table(t)
    msg = str(e.value)
    assert "own_change missing" in msg and "expected columns" in msg
    assert ", ".join(CHOICES_COLUMNS) in msg


# ---------------------------------------------------------------------------- band_at
def test_alpha_zero_has_no_band(bands):
    b = band_at(bands, "cannon", 3.0, 0.0)
    assert b["band_rel"] == 0.0 and b["band_choice"] == ""
    assert b["Fr_measured_at"] is None and b["alpha_c_measured_at"] is None
    assert "cohesive runs only" in b["rule"] and b["extrapolated_alpha"] is False
    # even for a method with no band rows
    assert band_at(bands.iloc[0:0], "cannon", 3.0, 0.0)["band_rel"] == 0.0


def test_nearest_Fr_in_log(bands):
    # at alpha 0.5: band 0.12 at Fr 2.5, 0.08 at Fr 4.8; geometric mean sqrt(12) = 3.464
    # Fr 3.6 is nearer 2.5 in linear Fr (1.1 vs 1.2) but nearer 4.8 in ln Fr
    b = band_at(bands, "cannon", 3.6, 0.5)
    assert b["Fr_measured_at"] == pytest.approx(4.8) and b["band_rel"] == pytest.approx(0.08)
    assert b["band_choice"] == "rolling" and b["alpha_c_measured_at"] == pytest.approx(0.5)
    b = band_at(bands, "cannon", 3.4, 0.5)
    assert b["Fr_measured_at"] == pytest.approx(2.5) and b["band_rel"] == pytest.approx(0.12)
    # the tie in ln Fr: the larger band (0.12 at 2.5)
    b = band_at(bands, "cannon", math.sqrt(2.5 * 4.8), 0.5)
    assert b["Fr_measured_at"] == pytest.approx(2.5) and b["band_rel"] == pytest.approx(0.12)
    # outside the measured Fr: the nearest end, flagged
    b = band_at(bands, "cannon", 11.2, 0.5)
    assert b["Fr_measured_at"] == pytest.approx(4.8) and b["extrapolated_Fr"] is True
    assert "extrapolated" in b["rule"]
    assert band_at(bands, "slow_drag", 0.32, 0.5)["Fr_measured_at"] == pytest.approx(1.0)
    assert band_at(bands, "cannon", 3.6, 0.5)["extrapolated_Fr"] is False


def test_alpha_bracketing_rule(bands):
    # at Fr 4.8: 0.08 (alpha 0.5), 0.04 (alpha 1); at Fr 2.5: 0.12, 0.20
    b = band_at(bands, "cannon", 4.8, 0.75)
    assert b["band_rel"] == pytest.approx(0.08) and b["alpha_c_measured_at"] == pytest.approx(0.5)
    b = band_at(bands, "cannon", 2.5, 0.75)
    assert b["band_rel"] == pytest.approx(0.20) and b["alpha_c_measured_at"] == pytest.approx(1.0)
    assert b["band_choice"] == "tangential_k1" and "the larger band" in b["rule"]
    assert b["extrapolated_alpha"] is False
    # exactly at a measured alpha_c: that one alone
    b = band_at(bands, "cannon", 4.8, 1.0)
    assert b["band_rel"] == pytest.approx(0.04) and b["band_choice"] == "rolling"
    # between 0 and the smallest measured: the smallest's band, not flagged
    b = band_at(bands, "cannon", 2.5, 0.2)
    assert b["band_rel"] == pytest.approx(0.12) and b["alpha_c_measured_at"] == pytest.approx(0.5)
    assert b["extrapolated_alpha"] is False
    # above the largest measured: the largest's, flagged
    b = band_at(bands, "cannon", 2.5, 1.5)
    assert b["band_rel"] == pytest.approx(0.20) and b["alpha_c_measured_at"] == pytest.approx(1.0)
    assert b["extrapolated_alpha"] is True and "extrapolated" in b["rule"]


def test_missing_method(bands):
    with pytest.raises(ValueError) as e:
        band_at(bands[bands["method"] == "cannon"], "slow_drag", 1.0, 0.5)
    msg = str(e.value)
    assert "'slow_drag'" in msg and "no band rows" in msg and "choices table" in msg


def test_bad_arguments(bands):
    with pytest.raises(ValueError, match="alpha_c must be >= 0"):
        band_at(bands, "cannon", 2.5, -0.1)
    with pytest.raises(ValueError, match="Fr must be > 0"):
        band_at(bands, "cannon", 0.0, 0.5)


# --------------------------------------------------------------- the atlas, predictions
def test_with_model_band_on_atlas_rows(bands):
    atlas = pd.DataFrame({"obstacle": "r44", "method": ["slow_drag", "cannon", "cannon", "cannon"],
                          "alpha_c": [0.5, 0.0, 0.2, 1.0], "Fr": [0.6, 4.8, 4.8, 9.4],
                          "Cd": [5.0, 2.0, 2.1, 2.5]})
    out = with_model_band(atlas, bands)
    assert list(out.columns[:5]) == list(atlas.columns)
    assert out["model_band_rel"].tolist() == pytest.approx([0.09, 0.0, 0.08, 0.04])
    assert out["model_band_choice"].tolist() == ["rolling", "", "rolling", "rolling"]
    assert "cohesive runs only" in out["model_band_rule"].iloc[1]
    # a method without band rows: NaN and said so, dry rows still 0
    part = with_model_band(atlas, bands[bands["method"] == "cannon"])
    assert math.isnan(part["model_band_rel"].iloc[0])
    assert "no band rows for slow_drag" in part["model_band_rule"].iloc[0]
    assert part["model_band_rel"].iloc[1] == 0.0


def test_widen_interval_adds_in_log(bands):
    pred = {"Cd": 2.0, "lo": 1.6, "hi": 2.5, "method": "cannon", "Fr": 4.8, "alpha_c": 0.5,
            "obstacle": "r44"}
    band = band_for_prediction(bands, pred)
    out = widen_interval(pred, band)
    assert math.log(out["hi"] / out["Cd"]) == pytest.approx(math.log(2.5 / 2.0) + math.log(1.08))
    assert math.log(out["Cd"] / out["lo"]) == pytest.approx(math.log(2.0 / 1.6) + math.log(1.08))
    assert (out["lo_seed_fit"], out["hi_seed_fit"]) == (1.6, 2.5)
    assert out["model_band_rel"] == pytest.approx(0.08) and out["model_band_choice"] == "rolling"
    assert out["model_band_Fr_measured_at"] == pytest.approx(4.8)
    assert pred["lo"] == 1.6                                         # not modified in place
    other = band_for_prediction(bands, dict(pred, obstacle="wedge60_mu0"))
    assert other["band_rel"] == band["band_rel"] and "any obstacle" in other["rule"]
    # mixed methods: the larger band
    mixed = band_for_prediction(bands, dict(pred, method="slow_drag/cannon", Fr=1.6))
    assert mixed["band_rel"] == pytest.approx(0.12)


def test_atlas_build_choices_option(tmp_path, bands, capsys):
    """atlas.py build --choices: the band columns when the table exists, else none."""
    from conftest import load_script
    script = load_script("atlas")
    atlas = pd.DataFrame({"obstacle": "r44", "method": ["cannon", "cannon"], "alpha_c": [0.0, 0.5],
                          "Fr": [2.5, 2.5], "Cd": [2.0, 2.4]})
    assert script.with_choices_band(atlas, None) is atlas
    assert list(script.with_choices_band(atlas, tmp_path / "none.csv").columns) == list(atlas.columns)
    assert "none.csv not found" in capsys.readouterr().err
    path = tmp_path / "cohesive_choices.csv"
    choices().to_csv(path, index=False)
    out = script.with_choices_band(atlas, path)
    assert list(out.columns) == list(atlas.columns) + list(ATLAS_BAND_COLUMNS)
    assert out["model_band_rel"].tolist() == pytest.approx([0.0, 0.12])
    assert out["model_band_choice"].tolist() == ["", "tangential_k1"]
