"""The iCub, from the official ``icub-models`` package, as a :class:`~robot.kinematics.Body`.

We use ``iCubGazeboV2_5`` from icub-models 3.2.0: it ships STL meshes that
both Pinocchio and MuJoCo read (the v1-era models use ``.dae`` meshes MuJoCo
cannot load) and it is the model the iCub project keeps for simulation. Its
18 placeholder link inertias do not matter here: the arms run under position
control with gravity compensation. The URDF is read from the installed
package; no edited copy lives in this repository.

The hands are single rigid links without fingers, and the model has no palm
frame; we add one at the centre of the inner face of each hand's collision
mesh, with the palm normal along the hand frame's -y axis.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import icub_models
import numpy as np
import pinocchio as pin

from robot.kinematics import PALM_FRAMES, Body

MODEL_NAME = "iCubGazeboV2_5"

#: Palm points in the ``l_hand`` / ``r_hand`` frames, metres: the centre of
#: the inner face of the hand's collision mesh (measured from the STL files).
PALM_OFFSETS = {"l_hand": (0.069, -0.018, 0.044), "r_hand": (-0.069, -0.018, 0.044)}

#: Height of ``root_link`` above the soles in the model's zero posture, metres.
ROOT_HEIGHT = 0.6194

#: Joints outside the paper's 8 DOF are held at 0 rad (legs straight, torso
#: upright, wrists neutral, head forward).
POSTURE: dict[str, float] = {}

#: The iCub's wrist joints (pronation-supination, pitch, yaw; left then right): held at
#: :data:`POSTURE` like the other joints outside the 8, or compliant
#: (``robot.scene.Physics(held_joints="compliant wrists")``).
WRIST_JOINTS = (
    "l_wrist_prosup", "l_wrist_pitch", "l_wrist_yaw",
    "r_wrist_prosup", "r_wrist_pitch", "r_wrist_yaw",
)


def urdf_path(model_name: str = MODEL_NAME) -> Path:
    """The installed URDF of an iCub model."""
    return Path(icub_models.get_model_file(model_name))


def package_dir() -> Path:
    """The directory that ``package://`` mesh paths in the URDF are relative to."""
    return Path(icub_models.get_models_path()).parent.parent


def add_palm_frames(model: pin.Model, offsets=PALM_OFFSETS) -> pin.Model:
    """Add the :data:`~robot.kinematics.PALM_FRAMES` to ``model`` in place."""
    for palm, (hand, offset) in zip(PALM_FRAMES, offsets.items(), strict=True):
        hand_id = model.getFrameId(hand)
        hand_frame = model.frames[hand_id]
        placement = hand_frame.placement * pin.SE3(np.eye(3), np.array(offset, dtype=float))
        model.addFrame(
            pin.Frame(palm, hand_frame.parentJoint, hand_id, placement, pin.FrameType.OP_FRAME)
        )
    return model


@cache
def _model(model_name: str) -> pin.Model:
    return add_palm_frames(pin.buildModelFromUrdf(str(urdf_path(model_name))))


def load_icub(model_name: str = MODEL_NAME) -> Body:
    """The iCub standing on the floor, its 8 arm joints free, the rest at :data:`POSTURE`."""
    return Body(pin.Model(_model(model_name)), ROOT_HEIGHT, POSTURE)
