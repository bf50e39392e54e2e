"""Chapter 12's summary of the mimesis loop on loops whose counts and means are known."""

from types import SimpleNamespace

import numpy as np
import pytest

from replication.inamura.loop_summary import (
    distance_to_human,
    ends,
    judged,
    streaks,
    stretch_rows,
    sweep_text,
)
from robot.whole_body import STEP


def loops(accepted):
    return [{"loop": k, "accepted": a, "within_limit_fraction": k / 10, "max_knee_deg": 90 - k,
             "e_theta": 1.0, "R": 800.0 + k, "database_size": 10 + sum(accepted[:k + 1])}
            for k, a in enumerate(accepted)]


def test_stretches_count_and_average_their_loops():
    rows = loops([False] * 3 + [True] * 3)
    first, second = stretch_rows(rows, 3)
    assert first == ("0-2", 0, pytest.approx(0.1), 89.0, 1.0, 801.0, 10)
    assert second == ("3-5", 3, pytest.approx(0.4), 86.0, 1.0, 804.0, 13)
    assert ends(rows, stretch=2) == pytest.approx((0.05, 0.45))


@pytest.mark.parametrize("accepted, expected", [
    ([True, False, False, True, False, True, True], (2, 5)),
    ([False, False], (2, None)),
    ([True, True], (0, 0)),
])
def test_streaks(accepted, expected):
    assert streaks(loops(accepted)) == expected


def test_judged_counts_and_averages_each_side():
    records = [SimpleNamespace(accepted=a, judgement=SimpleNamespace(e_theta=e))
               for a, e in ((True, 1.0), (True, 2.0), (False, 4.0))]
    assert judged(records, True) == (2, 1.5)
    assert judged(records, False) == (1, 4.0)
    assert judged(records[:2], False)[0] == 0 and np.isnan(judged(records[:2], False)[1])


def test_distance_to_human_is_the_nearest_frame_in_degrees():
    means = np.zeros((3, 20))
    means[1, 0] = np.deg2rad(3.0)
    means[2, :] = 1.0  # not a stepping element
    elements = SimpleNamespace(means_=means, tags_=[(STEP, 0, 0), (STEP, 1, 0), ("walk", 0, 0)])
    reference = np.zeros((4, 20))
    reference[3, 0] = np.deg2rad(4.0)
    assert distance_to_human(elements, reference) == pytest.approx([0.0, 1.0])


def test_the_sweep_paragraph():
    runs = [{"R_first": 800, "R_last": 900, "R_observed_last": 850, "within_first": 0.5,
             "within_last": 0.75, "self": s, "observed": 8} for s in (3, 40)]
    text = sweep_text(runs)
    assert text.startswith("Over the 2 runs: the within-limit fraction changes by +0.25 to +0.25")
    assert "R by +100 to +100 nats" in text and "add +50 to +50 nats" in text
    assert text.endswith("hold 3-40 self against 8 observed stepping motions.")
