"""Contact persistence tracker and normal-state counts."""

import numpy as np
import pytest

from postproc.contacts import IntervalTracker, contact_persistence, count_by_state, pair_keys


def test_pair_keys_order_independent():
    np.testing.assert_array_equal(pair_keys([1, 5], [2, 3]), pair_keys([2, 3], [1, 5]))
    assert len(set(pair_keys([1, 2, 1], [2, 3, 3]).tolist())) == 3


def test_interval_tracker_known_durations():
    # contacts: A present snapshots 0-9 (censored at start), B 2-4 (3), C 3-8 (6),
    # B again 6-7 (2), D 7-9 (open at end, censored). dt = 1 ms.
    A, B, C, D = pair_keys([1, 1, 2, 3], [2, 3, 3, 4])
    tr = IntervalTracker()
    for i in range(10):
        keys = [A]
        if 2 <= i <= 4 or 6 <= i <= 7:
            keys.append(B)
        if 3 <= i <= 8:
            keys.append(C)
        if i >= 7:
            keys.append(D)
        tr.update(keys, time_s=i * 1e-3)
    s = tr.summary()
    assert s["n_closed"] == 3                      # B, C, B
    assert s["mean_duration_snapshots"] == pytest.approx((3 + 6 + 2) / 3)
    assert s["mean_duration_s"] == pytest.approx((11 / 3) * 1e-3)
    assert s["n_censored"] == 2                    # A (open at start and end), D (open at end)
    assert contact_persistence(2e-3, 8e-3) == pytest.approx(0.25)


def test_count_by_state():
    c = count_by_state([1, 1, 2, 3.0, 2, 2, 4, 1])
    assert c == {1: 3, 2: 3, 3: 1, 4: 1}
    assert count_by_state([])[1] == 0
    assert count_by_state([5])[5] == 1      # unknown states are reported, not dropped
