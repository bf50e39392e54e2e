"""robot.palm_arrival on synthetic records: first contacts, gap, push before the second palm."""

import numpy as np
import pytest

from robot.grasp import FORCE_PAIRS, Box, Stand, TrialRecord
from robot.palm_arrival import palm_arrival

LEFT, RIGHT = FORCE_PAIRS.index(("box", "left hand")), FORCE_PAIRS.index(("box", "right hand"))


def record(left_from=None, right_from=None, drift=0.0, n=50, dt=0.04):
    """A record of n samples: each palm touches the box from its index on (None: never);
    the box drifts ``drift`` metres along y per sample once the first palm touches."""
    times = np.arange(n) * dt
    force = np.zeros((n, len(FORCE_PAIRS)))
    firsts = [k for k in (left_from, right_from) if k is not None]
    if left_from is not None:
        force[left_from:, LEFT] = 3.0
    if right_from is not None:
        force[right_from:, RIGHT] = 3.0
    start = np.array([-0.29, 0.0, 0.57])
    position = np.tile(start, (n, 1))
    if firsts:
        position[min(firsts):, 1] += drift * np.arange(1, n - min(firsts) + 1)
    return TrialRecord(start=start, box=Box(), stand=Stand(), trajectory_end=1.0,
                       planned_end=2.5, stopped=None, penetrates=False, violations=(),
                       times=times, box_position=position,
                       box_rotation=np.tile(np.eye(3), (n, 1, 1)),
                       palms=np.zeros((n, 2, 3)),
                       palm_rotation=np.tile(np.eye(3), (n, 2, 1, 1)), force=force)


def test_gap_is_the_time_between_the_first_contacts():
    arrival = palm_arrival(record(left_from=30, right_from=10), 0.02)
    assert arrival.right == pytest.approx(0.40)
    assert arrival.left == pytest.approx(1.20)
    assert arrival.gap == pytest.approx(0.80)
    assert arrival.palms == 2


def test_a_box_shoved_before_the_second_palm_is_pushed():
    # the right palm touches at sample 10 and the box moves 2 mm a sample from there:
    # by sample 29, the last before the left palm's first contact, it moved 20 x 2 mm
    arrival = palm_arrival(record(left_from=30, right_from=10, drift=0.002), 0.02)
    assert arrival.moved == pytest.approx(0.002 * 20)
    assert arrival.pushed
    assert not palm_arrival(record(left_from=30, right_from=10, drift=0.0005), 0.02).pushed


def test_simultaneous_palms_push_nothing_before_the_second():
    arrival = palm_arrival(record(left_from=12, right_from=12, drift=0.01), 0.02)
    assert arrival.gap == 0.0
    assert arrival.moved == 0.0 and not arrival.pushed


def test_one_palm_only_measures_the_whole_record():
    arrival = palm_arrival(record(right_from=40, drift=0.003), 0.02)
    assert np.isnan(arrival.left) and np.isnan(arrival.gap)
    assert arrival.palms == 1
    assert arrival.moved == pytest.approx(0.003 * 10)
    assert arrival.pushed


def test_no_palm_no_push():
    arrival = palm_arrival(record(), 0.02)
    assert arrival.palms == 0 and np.isnan(arrival.moved) and not arrival.pushed


def test_bad_knock_distance_is_named():
    with pytest.raises(ValueError, match="knock_distance"):
        palm_arrival(record(), -1.0)
