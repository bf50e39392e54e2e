"""The restated success test (robot.grasp.judge) on hand-built records with known answers.

No simulation: each record is a box on a stand, two palms that grip it at a given sample,
a lift that starts at another, and a slip or turn placed where the case needs it.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from robot.grasp import FORCE_PAIRS, Box, Stand, TrialRecord, TrialSettings, judge

RESTATED = TrialSettings()
OLD = TrialSettings(test="absolute tilt")
N = 100  #: samples, 40 ms apart: 4 s, the last 1 s (25 samples) the final hold
DT = 0.04
START = np.array([-0.28, 0.0, 0.65])


def rotation_y(degrees):
    return Rotation.from_euler("y", degrees, degrees=True).as_matrix()


def record(grip=30, liftoff=40, rise=0.05, turn_box=None, turn_palms=None, slide=None):
    """A record: palms touch from ``grip``, the box leaves the stand at ``liftoff`` and rises
    ``rise`` metres over 20 samples. ``turn_box``/``turn_palms``: (n,) degrees about y of the
    box / both palms; ``slide``: (n,) metres the left palm moves over the box along x."""
    times = np.arange(N) * DT
    z = START[2] + rise * np.clip((np.arange(N) - liftoff + 1) / 20, 0, 1)
    box_position = np.tile(START, (N, 1))
    box_position[:, 2] = z
    turn_box = np.zeros(N) if turn_box is None else turn_box
    turn_palms = np.zeros(N) if turn_palms is None else turn_palms
    box_rotation = np.array([rotation_y(a) for a in turn_box])
    palm_rotation = np.array([[rotation_y(a)] * 2 for a in turn_palms])
    # Palm points on the box faces, in the box's frame, carried with the box.
    local = np.array([[0.0, -0.08, 0.0], [0.0, 0.08, 0.0]])
    local = np.repeat(local[None], N, axis=0)
    if slide is not None:
        local[:, 0, 0] += slide
    palms = box_position[:, None] + np.einsum("nij,nkj->nki", box_rotation, local)
    force = np.zeros((N, len(FORCE_PAIRS)))
    column = {pair: k for k, pair in enumerate(FORCE_PAIRS)}
    force[grip:, column["box", "left hand"]] = 5.0
    force[grip:, column["box", "right hand"]] = 5.0
    force[:liftoff, column["box", "stand"]] = 1.5
    return TrialRecord(start=START, box=Box.of_width(0.16), stand=Stand((-0.28, 0.0)),
                       trajectory_end=2.5, planned_end=4.0, stopped=None, penetrates=False,
                       violations=(), times=times, box_position=box_position,
                       box_rotation=box_rotation, palms=palms, palm_rotation=palm_rotation,
                       force=force)


def ramp(start, total, length=10):
    """(N,) from 0 at ``start`` to ``total`` over ``length`` samples."""
    return total * np.clip((np.arange(N) - start) / length, 0, 1)


def test_a_clean_grasp_passes_both_tests():
    for settings in (RESTATED, OLD):
        result = judge(record(), settings)
        assert result.success and result.reason == "lifted"
        assert result.slip == pytest.approx(0, abs=1e-12)
        assert result.turn == pytest.approx(0, abs=1e-6)
        assert result.lift == pytest.approx(0.05)


def test_grip_and_lift_off_in_one_sample_count():
    # The squeeze lifts the box in the sample both palms first touch: the palms took it.
    rec = record(grip=40, liftoff=40)
    assert judge(rec, RESTATED).success
    assert judge(rec, OLD).reason == "not in the palms"


def test_a_box_lifted_before_the_grip_is_not_in_the_palms():
    assert judge(record(grip=45, liftoff=40), RESTATED).reason == "not in the palms"


def test_a_box_turning_with_the_hands_passes_the_restated_test():
    # Box and palms turn 30 deg together after lift-off: no turn relative to the palms.
    angle = ramp(45, 30.0)
    rec = record(turn_box=angle, turn_palms=angle)
    result = judge(rec, RESTATED)
    assert result.success and result.turn == pytest.approx(0, abs=1e-6)
    assert result.tilt == pytest.approx(np.deg2rad(30))
    assert judge(rec, OLD).reason == "tilted"


def test_a_box_turning_in_the_palms_fails():
    # The box turns 20 deg, the palms not: 20 deg relative to them.
    result = judge(record(turn_box=ramp(45, 20.0)), RESTATED)
    assert result.reason == "turned in the palms"
    assert result.turn == pytest.approx(np.deg2rad(20))


def test_slip_is_measured_from_lift_off():
    # The left palm slides 1.5 cm over the box while it still rests on the stand (the
    # squeeze settling it), then holds: the restated test passes, the old one called it slip.
    rec = record(slide=ramp(31, 0.015, length=5))
    restated = judge(rec, RESTATED)
    assert restated.success and restated.slip == pytest.approx(0, abs=1e-12)
    old = judge(rec, OLD)
    assert old.reason == "slipped" and old.grip_slip == pytest.approx(0.015)


def test_slip_after_lift_off_fails():
    result = judge(record(slide=ramp(50, 0.015)), RESTATED)
    assert result.reason == "slipped" and result.slip == pytest.approx(0.015)


def test_not_raised_comes_before_slipped():
    # A box raised 2 cm only, which also slipped: the first thing wrong is the lift.
    assert judge(record(rise=0.02, slide=ramp(50, 0.015)), RESTATED).reason == "not raised"


@pytest.mark.parametrize(("slide_at", "turn_at", "reason"),
                         [(45, 70, "slipped"), (70, 45, "turned in the palms")])
def test_the_first_failure_in_time_is_reported(slide_at, turn_at, reason):
    rec = record(slide=ramp(slide_at, 0.015, length=2), turn_box=ramp(turn_at, 20.0, length=2))
    assert judge(rec, RESTATED).reason == reason


def test_a_box_sagging_in_the_final_hold_is_not_raised():
    # Raised 5 cm, then lowered to 2 cm for the final hold, held firmly throughout.
    rec = record()
    position = rec.box_position.copy()
    position[-25:, 2] = START[2] + 0.02
    palms = rec.palms.copy()
    palms[-25:, :, 2] -= 0.03
    result = judge(replace(rec, box_position=position, palms=palms), RESTATED)
    assert result.reason == "not raised" and result.lift == pytest.approx(0.02)
