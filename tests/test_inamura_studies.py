import numpy as np
import pytest

from replication.inamura import development_study as study
from robot.whole_body import WHOLE_BODY_JOINTS


def test_the_knee_limit_bounds_only_the_knees_in_radians():
    limit = study.knee_limit(40.0)
    knees = [WHOLE_BODY_JOINTS.index(f"{s}_knee") for s in "lr"]
    np.testing.assert_allclose(limit.lower[knees], np.deg2rad(-40.0))
    np.testing.assert_allclose(limit.upper[knees], np.deg2rad(4.0), atol=1e-3)  # the iCub's
    others = np.setdiff1d(np.arange(20), knees)
    assert np.all(np.isinf(limit.lower[others])) and np.all(np.isinf(limit.upper[others]))
    motion = np.zeros((3, 20))
    motion[:, knees[0]] = np.deg2rad([-10.0, -60.0, -95.0])
    assert study.max_knee_deg(motion) == pytest.approx(95.0)
    assert limit.within_fraction(motion) == pytest.approx(1 / 3)
    assert study.max_knee_deg(limit.apply(motion)) == pytest.approx(40.0)


class _Elements:
    """Stand-in for MotionElements: only means_ and tags_ are read by the area rule."""

    def __init__(self, points_deg, side="l"):
        means = np.zeros((len(points_deg), 20))
        means[:, list(study.LEG_COLUMNS[side])] = np.deg2rad(points_deg)
        self.means_ = means
        self.tags_ = [("step", k, 0) for k in range(len(points_deg))]


def test_areas_follow_the_stated_rule():
    # the human lifts the knee to 90 deg at a hip of 80 deg; the limit is 40 deg
    knee = np.linspace(0.0, -90.0, 19)
    reference = np.zeros((19, 20))
    columns = study.LEG_COLUMNS["l"]
    reference[:, columns[0]] = np.deg2rad(80.0)
    reference[:, columns[1]] = np.deg2rad(knee)
    elements = _Elements([[80, -85, 0],    # on the deep part of the human trajectory: A
                          [80, -41, 0],    # near the clipped trajectory: B
                          [82, -38, 3],    # also B
                          [80, -10, 0],    # reachable part: neither
                          [20, -60, 0]])   # far from both: neither
    in_a, in_b = study.areas(elements, reference, "l")
    assert in_a.tolist() == [0] and in_b.tolist() == [1, 2]
