"""The grasping scene in MuJoCo, built in code from the installed iCub URDF.

The paper's robot ran in Webots (Huang 2013 Sec. II-C); we use MuJoCo for the
contact simulation. The scene holds the iCub standing on the floor, a
cylindrical stand and a free box on it, and one position actuator on each of
the paper's 8 arm joints. Every other joint (legs, torso, head, wrists) is
removed and its link welded at :data:`robot.icub.POSTURE`, so the robot has
exactly the 8 DOF of the paper; the wrists are therefore rigid, unlike the
paper's compliant Webots wrists (Sec. III).

Compiling the robot's meshes costs about a second, so a :class:`GraspScene` is
compiled once and :meth:`GraspScene.place_box` changes the box and stand in
the compiled model; ``tests/test_scene.py`` checks this against a fresh
compile.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from robot.icub import MODEL_NAME, POSTURE, ROOT_HEIGHT, _model, package_dir, urdf_path
from robot.kinematics import ARM_JOINTS, PALM_FRAMES

#: Box dimensions other than the squeezed width, metres: depth along x and
#: height along z, in the iCub's scale (the paper's boxes were 15-20 cm deep
#: and 10-15 cm high for a 1.75 m human; the iCub is 1.04 m tall).
BOX_DEPTH = 0.12
BOX_HEIGHT = 0.10

#: Contact bit masks: robot geoms collide with the environment, not with each other.
ROBOT_CONTYPE, ENVIRONMENT_CONTYPE = 2, 1


@dataclass(frozen=True)
class Physics:
    """Every physical parameter of the scene.

    The defaults are contact settings that held a squeezed box when this
    project started (friction 1, condim 4, elliptic cone, implicitfast, 2 ms,
    kp 60, gravity compensation, noslip iterations against creep); none is
    tuned to a result. ``tests/test_grasp.py`` checks that they lift a scripted
    grasp and fail a box much too wide or too narrow.
    """

    timestep: float = 0.002  #: seconds
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    condim: int = 4  #: sliding and torsional friction on the box
    noslip_iterations: int = 10  #: removes the creep of a squeezed box under gravity
    torsional_friction: float = 0.005  #: metres
    rolling_friction: float = 0.0001  #: metres
    kp: float = 60.0  #: position gain of the arm actuators, N m / rad
    kv: float = 0.0  #: velocity gain of the arm actuators, N m s / rad
    gravity_compensation: bool = True  #: on every robot body
    stand_radius: float = 0.05  #: metres
    stand_friction: float = 1.0
    floor_friction: float = 1.0

    def __post_init__(self):
        for name in ("timestep", "kp", "stand_radius"):
            if not getattr(self, name) > 0:
                raise ValueError(f"Physics.{name} must be positive; got {getattr(self, name)!r}")
        if self.condim not in (1, 3, 4, 6):
            raise ValueError(f"Physics.condim must be 1, 3, 4 or 6; got {self.condim!r}")


def _quat(rotation):
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(rotation, dtype=float).ravel())
    return q


def robot_spec(model_name: str = MODEL_NAME, physics: Physics | None = None,
               posture: dict | None = None) -> mujoco.MjSpec:
    """The iCub as an ``MjSpec``: 8 arm joints with position actuators, palm sites.

    The URDF is read from the installed package and its ``package://`` mesh
    paths made absolute in memory. The root is raised by
    :data:`~robot.icub.ROOT_HEIGHT` so the soles touch the floor (z = 0).
    Joints outside the 8 are welded at ``posture`` (radians by joint name,
    default :data:`~robot.icub.POSTURE`; unnamed joints at 0).
    """
    physics = physics or Physics()
    posture = POSTURE if posture is None else posture
    text = urdf_path(model_name).read_text().replace("package://", f"{package_dir()}/")
    spec = mujoco.MjSpec.from_string(text)
    spec.worldbody.first_body().pos = [0.0, 0.0, ROOT_HEIGHT]
    held = {j.name for j in spec.joints} - set(ARM_JOINTS)
    unknown = sorted(set(posture) - held)
    if unknown:
        raise KeyError(f"posture names {unknown}, which are not held joints of {model_name}")
    pinocchio_model = _model(model_name)
    for palm in PALM_FRAMES:
        frame = pinocchio_model.frames[pinocchio_model.getFrameId(palm)]
        joint = spec.joint(pinocchio_model.names[frame.parentJoint])
        joint.parent.add_site(
            name=palm, pos=frame.placement.translation, quat=_quat(frame.placement.rotation),
            size=[0.01, 0, 0], rgba=[1, 0, 0, 1],
        )
    for joint in list(spec.joints):
        if joint.name in ARM_JOINTS:
            continue
        body = joint.parent
        angle = posture.get(joint.name, 0.0)
        if angle:
            turn, quat = np.empty(4), np.empty(4)
            mujoco.mju_axisAngle2Quat(turn, np.asarray(joint.axis, dtype=float), angle)
            mujoco.mju_mulQuat(quat, np.asarray(body.quat, dtype=float), turn)
            body.quat = quat
        spec.delete(joint)
    for body in spec.worldbody.find_all(mujoco.mjtObj.mjOBJ_BODY):
        body.gravcomp = 1.0 if physics.gravity_compensation else 0.0
    # The convex hulls of neighbouring links overlap: robot geoms touch only the environment.
    for geom in spec.worldbody.find_all(mujoco.mjtObj.mjOBJ_GEOM):
        geom.contype, geom.conaffinity = ROBOT_CONTYPE, ENVIRONMENT_CONTYPE
    for name in ARM_JOINTS:
        actuator = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=physics.kp, kv=physics.kv if physics.kv > 0 else -1)
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960
    option = spec.option
    option.timestep = physics.timestep
    option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{physics.integrator.upper()}")
    option.cone = getattr(mujoco.mjtCone, f"mjCONE_{physics.cone.upper()}")
    option.noslip_iterations = physics.noslip_iterations
    return spec


def add_environment(spec: mujoco.MjSpec, physics: Physics | None = None) -> mujoco.MjSpec:
    """Add floor, stand, free box and a light to ``spec`` in place.

    The box and stand get placeholder sizes; :meth:`GraspScene.place_box`
    sets the real ones. The box geom has contact priority, so its friction
    and ``condim`` govern all its contacts.
    """
    physics = physics or Physics()
    world = spec.worldbody
    env = {"contype": ENVIRONMENT_CONTYPE, "conaffinity": ENVIRONMENT_CONTYPE | ROBOT_CONTYPE}
    world.add_light(name="sun", pos=[0, 0, 3], dir=[0, 0, -1],
                    type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    world.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.1],
        friction=[physics.floor_friction, 0.005, 0.0001], rgba=[0.8, 0.8, 0.8, 1], **env,
    )
    world.add_geom(
        name="stand", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[physics.stand_radius, 0.3, 0],
        pos=[-0.3, 0, 0.3], friction=[physics.stand_friction, 0.005, 0.0001],
        rgba=[0.45, 0.3, 0.2, 1], **env,
    )
    box = world.add_body(name="box", pos=[-0.3, 0, 0.65])
    box.add_freejoint(name="box")
    box.add_geom(
        name="box", type=mujoco.mjtGeom.mjGEOM_BOX, size=[BOX_DEPTH / 2, 0.08, BOX_HEIGHT / 2],
        mass=0.15, priority=1, condim=physics.condim,
        friction=[1.0, physics.torsional_friction, physics.rolling_friction],
        rgba=[0.2, 0.5, 0.9, 1], **env,
    )
    world.add_camera(name="front", pos=[-1.2, 0.0, 1.35], xyaxes=[0, -1, 0, 0.65, 0, 0.92])
    world.add_camera(name="side", pos=[-0.9, 1.3, 1.0], xyaxes=[-0.82, -0.57, 0, 0.14, -0.2, 1])
    world.add_camera(name="close", pos=[-0.85, 0.45, 1.05],
                     xyaxes=[-0.62, -0.785, 0, 0.356, -0.281, 0.891])
    return spec


class GraspScene:
    """The compiled scene: iCub, floor, stand and one free box.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    arm_qpos : ndarray (8,)
        ``qpos`` addresses of :data:`~robot.kinematics.ARM_JOINTS`.
    left_geoms, right_geoms : ndarray
        Geom ids of the left and right arm (upper arm to hand).
    """

    def __init__(self, model_name: str = MODEL_NAME, physics: Physics | None = None,
                 posture: dict | None = None):
        physics = physics or Physics()
        self.physics = physics
        self.spec = add_environment(robot_spec(model_name, physics, posture), physics)
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        name2id = mujoco.mj_name2id
        self.arm_qpos = np.array(
            [m.jnt_qposadr[name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in ARM_JOINTS]
        )
        self.palm_sites = np.array([name2id(m, mujoco.mjtObj.mjOBJ_SITE, p) for p in PALM_FRAMES])
        self.box_body = name2id(m, mujoco.mjtObj.mjOBJ_BODY, "box")
        self.box_geom = name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "box")
        self.stand_geom = name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "stand")
        self.box_qpos = m.jnt_qposadr[name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "box")]
        self.left_geoms = self._arm_geoms("l_shoulder_1")
        self.right_geoms = self._arm_geoms("r_shoulder_1")

    def _arm_geoms(self, shoulder):
        m = self.model
        top = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, shoulder)
        bodies = [top]
        for b in range(top + 1, m.nbody):
            if m.body_parentid[b] in bodies:
                bodies.append(b)
        return np.flatnonzero(np.isin(m.geom_bodyid, bodies))

    def place_box(self, size, mass, friction, centre):
        """Resize the box and stand, and set the box at rest on the stand at ``centre``.

        ``size`` is (depth x, width y, height z) in metres, ``mass`` kg, ``centre``
        (3,) metres in the floor frame. The stand reaches from the floor to the
        box's bottom face.
        """
        m = self.model
        half = np.asarray(size, dtype=float) / 2
        g = self.box_geom
        m.geom_size[g] = half
        m.geom_rbound[g] = np.linalg.norm(half)
        m.geom_aabb[g] = np.r_[0, 0, 0, half]
        m.geom_friction[g, 0] = friction
        b = self.box_body
        m.body_mass[b] = mass
        m.body_inertia[b] = mass / 3 * (np.sum(half**2) - half**2)
        stand_half = (centre[2] - half[2]) / 2
        s = self.stand_geom
        m.geom_size[s, :2] = self.physics.stand_radius, stand_half
        m.geom_pos[s] = centre[0], centre[1], stand_half
        m.geom_rbound[s] = np.hypot(self.physics.stand_radius, stand_half)
        m.geom_aabb[s] = np.r_[0, 0, 0, self.physics.stand_radius, self.physics.stand_radius,
                               stand_half]
        m.qpos0[self.box_qpos:self.box_qpos + 7] = np.r_[centre, 1, 0, 0, 0]
        m.body_pos[b] = centre
        mujoco.mj_setConst(m, self.data)

    def reset(self, angles):
        """Put the arms at ``angles`` (8,) radians, at rest, and the box at its start."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.arm_qpos] = angles
        self.data.ctrl[:] = angles
        mujoco.mj_forward(self.model, self.data)

    def palm_positions(self, angles):
        """Palm positions (2, 3) in metres for arm ``angles`` (8,), by MuJoCo kinematics."""
        self.data.qpos[self.arm_qpos] = angles
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[self.palm_sites].copy()
