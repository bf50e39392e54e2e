"""The human demonstrator: the iCub's kinematic tree resized to a 1.75 m adult.

Huang 2013 (Sec. III) recorded a person with a Kinect and replayed the arm
angles on the iCub unchanged, because "the iCub has the same joint
configuration of arm as the one provided by Kinect". The recordings are not
public, so our demonstrator is a copy of the iCub's Pinocchio model with only
its translations changed: the joint axes, signs, zero posture and limits stay
the iCub's, so a recorded angle means the same rotation on both bodies, and the
difference in size is left for the learning step to discover.

Segment lengths follow D. A. Winter, *Biomechanics and Motor Control of Human
Movement* (4th ed., Wiley 2009), Fig. 4.1, segment lengths as fractions of body
height H after Drillis & Contini (1966): shoulder (acromion) height 0.818 H,
shoulder width 0.259 H, upper arm 0.186 H, forearm 0.146 H, hand 0.108 H.

How the lengths are mapped onto the tree (our choices, not Winter's):

* the shoulder point is the origin of ``*_shoulder_roll``, the elbow point the
  origin of ``*_elbow``, the wrist point the origin of ``*_wrist_pitch``;
* everything proximal to the shoulder (legs, torso, neck, the root height) is
  scaled by one factor that puts the shoulder points at 0.818 H above the
  soles; the two shoulder points are then moved sideways to 0.259 H apart;
* the upper-arm, forearm and hand placements are each scaled by their own
  factor so that shoulder-elbow = 0.186 H, elbow-wrist = 0.146 H and
  wrist-palm centre = 0.108 H / 2 (we put the palm centre at half the hand's
  length, an assumption);
* the front of the chest is :data:`CHEST_FRONT` = 0.10 m in front of the
  shoulder points (half of an assumed 0.20 m chest depth at shoulder level; not
  from Winter). The scene distances of the demonstrations are measured from it.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pinocchio as pin

from robot.checks import check_number
from robot.icub import ROOT_HEIGHT, load_icub
from robot.kinematics import PALM_FRAMES, Body

#: Body height of the demonstrator, metres.
BODY_HEIGHT = 1.75
#: The body heights a human model may have, metres.
HEIGHT_RANGE = (1.0, 2.2)

#: Segment lengths as fractions of body height (Winter 2009, Fig. 4.1, after
#: Drillis & Contini 1966).
ANTHROPOMETRY = {
    "shoulder_height": 0.818,
    "shoulder_width": 0.259,
    "upper_arm": 0.186,
    "forearm": 0.146,
    "hand": 0.108,
}

#: Distance from the shoulder points forward to the front of the chest, metres
#: (an assumption: half of a 0.20 m chest depth).
CHEST_FRONT = 0.10

#: The Psi pose (Kinect's calibration posture, Huang 2013 Sec. III): both arms
#: raised over the head, palms facing in. (pitch, roll, yaw, elbow) =
#: (-95, 15, 15, 85) deg on each arm, in :data:`~robot.kinematics.ARM_JOINTS`
#: order; with the wrists at 0 the palm normals are within 2 deg of +-y.
PSI_POSE = np.deg2rad([-95.0, 15.0, 15.0, 85.0] * 2)

#: Which joints' placements (and the frames attached to them) belong to each
#: arm segment; every other joint belongs to the trunk.
_SEGMENTS = {
    "upper_arm": ("shoulder_yaw", "elbow"),
    "forearm": ("wrist_prosup", "wrist_pitch"),
    "hand": ("wrist_yaw",),
}


def _origins(model: pin.Model, q=None) -> dict[str, np.ndarray]:
    """World positions (metres, root frame) of every joint origin and palm frame."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model) if q is None else q)
    pin.updateFramePlacements(model, data)
    out = {model.names[i]: data.oMi[i].translation.copy() for i in range(1, model.njoints)}
    for palm in PALM_FRAMES:
        out[palm] = data.oMf[model.getFrameId(palm)].translation.copy()
    return out


def _arm_points(model: pin.Model, side: str) -> tuple[np.ndarray, ...]:
    """Shoulder, elbow, wrist and palm points of one arm at the zero posture."""
    o = _origins(model)
    return (o[f"{side}_shoulder_roll"], o[f"{side}_elbow"], o[f"{side}_wrist_pitch"],
            o[f"{side}_palm"])


def segment_lengths(model: pin.Model, base_height: float) -> dict[str, float]:
    """The :data:`ANTHROPOMETRY` quantities of a body with palm frames, metres."""
    shoulder, elbow, wrist, palm = _arm_points(model, "l")
    r_shoulder = _arm_points(model, "r")[0]
    return {
        "shoulder_height": float(shoulder[2] + base_height),
        "shoulder_width": float(np.linalg.norm(shoulder - r_shoulder)),
        "upper_arm": float(np.linalg.norm(elbow - shoulder)),
        "forearm": float(np.linalg.norm(wrist - elbow)),
        "hand": 2.0 * float(np.linalg.norm(palm - wrist)),
    }


def _segment_of(joint_name: str) -> str:
    for segment, suffixes in _SEGMENTS.items():
        if joint_name[2:] in suffixes:
            return segment
    return "trunk"


@cache
def _human_model(height: float) -> tuple[pin.Model, float]:
    icub = load_icub()
    model = pin.Model(icub.model)
    target = {k: f * height for k, f in ANTHROPOMETRY.items()}
    have = segment_lengths(model, ROOT_HEIGHT)
    scale = {s: target[s] / have[s] for s in _SEGMENTS}
    scale["trunk"] = target["shoulder_height"] / have["shoulder_height"]
    joint_segment = [None] + [_segment_of(model.names[i]) for i in range(1, model.njoints)]
    for i in range(1, model.njoints):
        model.jointPlacements[i].translation *= scale[joint_segment[i]]
    for frame in model.frames:
        if frame.parentJoint > 0:
            frame.placement.translation *= scale[joint_segment[frame.parentJoint]]
    base_height = ROOT_HEIGHT * scale["trunk"]
    # Widen the shoulders: shift each shoulder-pitch joint sideways in its parent frame.
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    width = segment_lengths(model, base_height)["shoulder_width"]
    for side, sign in (("l", -1.0), ("r", 1.0)):
        joint = model.getJointId(f"{side}_shoulder_pitch")
        parent_rotation = data.oMi[model.parents[joint]].rotation
        shift = np.array([0.0, sign * (target["shoulder_width"] - width) / 2.0, 0.0])
        model.jointPlacements[joint].translation += parent_rotation.T @ shift
    return model, base_height


def human_model(height: float = BODY_HEIGHT) -> tuple[pin.Model, float]:
    """A fresh copy of the human's Pinocchio model and its root height above the soles (m).

    ``height`` is the body height, a number of metres in :data:`HEIGHT_RANGE`;
    anything else is a ``ValueError`` naming it.
    """
    lowest, highest = HEIGHT_RANGE
    check_number("body height", height, at_least=lowest, at_most=highest,
                 expected=f"a number of metres between {lowest} and {highest}")
    model, base_height = _human_model(float(height))
    return pin.Model(model), base_height


def load_human(height: float = BODY_HEIGHT, posture=None) -> Body:
    """The human demonstrator of body height ``height`` (metres) as a :class:`Body`.

    ``height`` must lie in :data:`HEIGHT_RANGE` (:func:`human_model`).
    ``posture`` sets joints outside the 8 arm joints (radians), e.g. a forward
    lean ``{"torso_pitch": 0.3}`` (positive leans forward); see :class:`Body`.
    """
    model, base_height = human_model(height)
    return Body(model, base_height, posture)


def shoulder_points(body: Body) -> np.ndarray:
    """Left and right shoulder points ``(2, 3)`` of an upright body, metres above the floor."""
    o = _origins(body.model, body.neutral)
    out = np.array([o["l_shoulder_roll"], o["r_shoulder_roll"]])
    out[:, 2] += body.base_height
    return out
