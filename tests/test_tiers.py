"""The test tiers (tests/conftest.py, tests/tiers.json): what make test-fast
selects and which tests make test keeps on one worker."""
import json

from conftest import HEAVY_GROUP, TIERS_FILE, _function_id, tier_of

TIERS = {"unit", "liggghts", "pipeline", "liggghts+pipeline"}


def test_a_tier_names_what_the_test_starts():
    assert tier_of(set()) == "unit"
    assert tier_of({"pipeline"}) == "pipeline"
    assert tier_of({"liggghts"}) == "liggghts"
    assert tier_of({"pipeline", "liggghts"}) == "liggghts+pipeline"


def test_every_recorded_tier_is_one_of_the_four():
    tiers = json.loads(TIERS_FILE.read_text())
    assert set(tiers.values()) <= TIERS, set(tiers.values()) - TIERS
    assert list(tiers) == sorted(tiers)


def test_every_test_that_starts_liggghts_and_no_other_is_in_the_one_worker_group(request):
    tiers = json.loads(TIERS_FILE.read_text())
    seen = set()
    for item in request.session.items:
        tier = tiers.get(_function_id(item.nodeid), "unclassified")
        groups = [m.args[0] if m.args else m.kwargs.get("name") for m in item.iter_markers("xdist_group")]
        heavy = "liggghts" in tier.split("+") or tier == "unclassified"
        assert (groups == [HEAVY_GROUP]) == heavy, (item.nodeid, tier, groups)
        for kind in tier.split("+"):
            assert item.get_closest_marker(kind) is not None, (item.nodeid, kind)
        seen.add(tier)
    assert seen, "no test collected"
