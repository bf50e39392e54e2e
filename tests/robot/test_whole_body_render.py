import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from robot.whole_body import WHOLE_BODY_JOINTS, skeleton  # noqa: E402
from robot.whole_body_render import (  # noqa: E402
    key_frames_side_by_side,
    leg_curves,
    load_icub_whole_body,
)


def test_the_icub_takes_the_20_joints_and_bends_its_knee():
    body = load_icub_whole_body()
    assert body.joint_names == WHOLE_BODY_JOINTS
    straight = np.zeros(20)
    bent = straight.copy()
    bent[WHOLE_BODY_JOINTS.index("l_hip_pitch")] = np.deg2rad(80)
    bent[WHOLE_BODY_JOINTS.index("l_knee")] = np.deg2rad(-90)
    height = skeleton(body, straight)[..., 2].max()
    assert 0.8 < height < 1.2  # the iCub is about 1.04 m tall
    # thigh forward and shin down: the left foot rises off the floor (the right stays on it)
    lowest_left = min(p[2] for seg in skeleton(body, bent) for p in seg if p[1] < -0.03)
    assert lowest_left > 0.1


def test_figures_have_one_panel_per_frame_and_joint():
    motion = np.zeros((30, 20))
    fig = key_frames_side_by_side([("a", "performer", motion), ("b", "icub", motion[:20])],
                                  [0, 10, 29])
    assert len(fig.axes) == 6
    fig = leg_curves({"zero": motion}, limit_deg=-40)
    assert [ax.get_title() for ax in fig.axes] == [
        "l_hip_pitch", "l_knee", "l_ankle_pitch", "r_hip_pitch", "r_knee", "r_ankle_pitch"]
