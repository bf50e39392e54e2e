"""The grasping scene in MuJoCo, built in code from the installed iCub URDF.

The paper's robot ran in Webots (Huang 2013 Sec. II-C); we use MuJoCo for the
contact simulation. The scene holds the iCub standing on the floor, a
rectangular stand and a free box on it, and one actuator on each of the
paper's 8 arm joints. Every other joint (legs, torso, head, wrists) is by
default removed and its link welded at :data:`robot.icub.POSTURE`, so the
robot has exactly the 8 DOF of the paper; the wrists are therefore rigid,
unlike the paper's compliant Webots wrists (Sec. III). ``Physics(held_joints=
"servo")`` keeps those joints instead, each held at its posture by a stiff
position servo; ``Physics(held_joints="compliant wrists")`` keeps only the six
wrist joints, as passive spring-dampers about their posture angles (the
stiffness rule is in :class:`Physics`), and welds the rest.

The arm actuators are position servos whose set-point is integrated from the
commanded joint velocity (MuJoCo's ``intvelocity``): a trial commands one
velocity per block of steps and MuJoCo runs the block in C
(``mj_step(..., nstep)``), which follows a trajectory linearly interpolated
between the block ends exactly.

Only the geom pairs that can touch are tested for contact (:func:`filter_collisions`;
``collisions="all"`` builds the unfiltered scene, to compare).

Compiling the robot's meshes costs about a second and about 50 MB, so a
:class:`GraspScene` is compiled once: :meth:`GraspScene.place` changes the box
and stand in the compiled model, and :meth:`GraspScene.configure` the solver
settings and arm damping (:data:`RUNTIME_FIELDS`) of a :class:`Physics`, so the
robustness study's solver variants share one model; ``tests/robot/test_scene.py``
checks both against a fresh compile.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import mujoco
import numpy as np

from robot.checks import check_number
from robot.icub import (
    MODEL_NAME,
    POSTURE,
    ROOT_HEIGHT,
    WRIST_JOINTS,
    _model,
    package_dir,
    urdf_path,
)
from robot.kinematics import ARM_JOINTS, PALM_FRAMES

#: Box dimensions other than the squeezed width, metres: depth along x and
#: height along z, in the iCub's scale (the paper's boxes were 15-20 cm deep
#: and 10-15 cm high for a 1.75 m human; the iCub is 1.04 m tall).
BOX_DEPTH = 0.12
BOX_HEIGHT = 0.10

#: Contact bit masks of the unfiltered scene: robot geoms collide with the environment,
#: not with each other.
ROBOT_CONTYPE, ENVIRONMENT_CONTYPE = 2, 1
#: How :func:`add_environment` filters collisions: "filtered" (:func:`filter_collisions`)
#: or "all" (every robot geom against floor, stand and box).
COLLISIONS = ("filtered", "all")
#: Groups of the filtered scene, one ``contype`` bit each (:func:`filter_collisions`).
BOX_GROUP, STAND_GROUP, FLOOR_GROUP, REACH_GROUP, ROBOT_GROUP, FOOT_GROUP = 1, 2, 4, 8, 16, 32
#: Links whose subtrees (elbow link, forearm, wrist, hand) can touch the stand.
FOREARM_LINKS = ("l_elbow_1", "r_elbow_1")
#: Links whose geoms (foot mesh, sole) stand on the floor.
FOOT_LINKS = ("l_ankle_2", "r_ankle_2")

#: MuJoCo's integrators and friction cones, by the lower-case names Physics takes.
INTEGRATORS = tuple(n[len("mjINT_"):].lower() for n in mujoco.mjtIntegrator.__members__)
CONES = tuple(n[len("mjCONE_"):].lower() for n in mujoco.mjtCone.__members__)
#: What happens to the joints outside the 8 arm joints.
HELD_JOINTS = ("weld", "servo", "compliant wrists")

#: The compliant wrists' stiffness rule (:class:`Physics`): a reference squeeze, N (the
#: nominal scripted grasp's mean squeeze in its hold, 7.8 N under rigid wrists when this
#: was written, rounded), acting at the palm point, whose distance from the wrist pitch
#: axis is WRIST_LEVER metres (the largest of the three wrist axes; ``tests/robot/test_scene.py``
#: measures it on the model), turns the wrist by WRIST_DEFLECTION radians.
WRIST_SQUEEZE = 8.0
WRIST_LEVER = 0.0866
WRIST_DEFLECTION = float(np.deg2rad(5.0))
#: Stiffness of each compliant wrist joint, N m / rad (7.94): the rule above.
WRIST_STIFFNESS = WRIST_SQUEEZE * WRIST_LEVER / WRIST_DEFLECTION
#: Damping of each compliant wrist joint, N m s / rad: the iCub URDF's own
#: ``<dynamics damping="1.0">`` of the wrist joints.
WRIST_DAMPING = 1.0

#: Fields of :class:`Physics` that :meth:`GraspScene.configure` sets on a compiled model:
#: physics that differ only in these share one compiled scene (``tests/robot/test_scene.py``
#: checks the configured model against a fresh compile).
RUNTIME_FIELDS = ("timestep", "integrator", "cone", "noslip_iterations", "arm_damping")

#: Geom categories of :attr:`GraspScene.category`, the rows and columns of contact forces.
CATEGORIES = ("left hand", "right hand", "left arm", "right arm", "body", "box", "stand",
              "floor")


#: The largest value of MuJoCo's int fields (``mjOption.noslip_iterations``).
MAX_INT = int(np.iinfo(np.int32).max)


def check_type(name, value, cls):
    """Return ``value``, or raise ``TypeError`` naming it unless it is a ``cls``."""
    if not isinstance(value, cls):
        raise TypeError(f"{name} must be a {cls.__module__}.{cls.__qualname__}; "
                        f"got {type(value).__name__} {value!r:.80}")
    return value


@dataclass(frozen=True)
class Physics:
    """Every physical parameter of the scene (hashable: scenes are cached by it).

    The defaults are contact settings that held a squeezed box when this
    project started (friction 1, condim 4, elliptic cone, implicitfast, 2 ms,
    kp 60, gravity compensation, noslip iterations against creep); none is
    tuned to a result. The physics variants of the robustness study change
    ``noslip_iterations`` (0, 10, 50), ``cone``, ``timestep`` (2 ms, 1 ms),
    ``arm_damping`` and ``held_joints``; the box's mass and friction are
    :class:`robot.grasp.Box` fields.

    ``held_joints="compliant wrists"`` makes each of the six wrist joints a passive
    spring (``wrist_stiffness``, to its posture angle) and damper (``wrist_damping``),
    as the paper's robot's wrists gave under the squeeze (Huang 2013 Sec. III: "the
    wrist joints will change due to the force applied by the arm ... a certain amount
    of compliance"). No authoritative value exists to copy: the real iCub's wrists are
    position-controlled, their impedance ``stiffness`` and ``damping`` are 0 (unused)
    in robotology/robots-configuration (``iCubGenova04/hardware/motorControl/
    left_arm-eb24-j4_7-mc.xml``), the icub-models URDF gives the wrists a damping of
    1.0 N m s / rad and no stiffness, and the paper does not give its Webots model's
    wrist settings. The stiffness is therefore chosen by a stated rule, not measured:
    the reference squeeze :data:`WRIST_SQUEEZE` (8 N, the nominal scripted grasp's)
    at the palm point (:data:`WRIST_LEVER`, 8.66 cm from the wrist pitch axis) turns
    a wrist by :data:`WRIST_DEFLECTION` (5 deg, a ninth of the smallest wrist range,
    yaw's 45 deg): 7.94 N m / rad. The damping is the URDF's 1.0, which with the
    inertia about the wrist axes (0.011-0.021 kg m^2 in this model, mostly the hand's
    placeholder 0.01) is 1.2-1.7 times critical: the wrists settle without ringing,
    in about damping / stiffness = 0.13 s. The wrist fields act only with that ``held_joints``;
    other values of them with another are refused.
    """

    timestep: float = 0.002  #: seconds
    integrator: str = "implicitfast"  #: one of :data:`INTEGRATORS`
    cone: str = "elliptic"  #: friction cone, "elliptic" or "pyramidal"
    condim: int = 4  #: sliding and torsional friction on the box
    noslip_iterations: int = 10  #: removes the creep of a squeezed box under gravity
    torsional_friction: float = 0.005  #: metres
    rolling_friction: float = 0.0001  #: metres
    kp: float = 60.0  #: position gain of the arm actuators, N m / rad
    kv: float = 0.0  #: velocity gain of the arm actuators, N m s / rad
    #: passive damping of the 8 arm joints, N m s / rad; None keeps the model's own (the
    #: iCub URDF's ``<dynamics damping="1.0">``), which damps the position servos
    arm_damping: float | None = None
    gravity_compensation: bool = True  #: on every robot body
    #: "weld": removed and welded; "servo": stiff position servos; "compliant wrists":
    #: the six wrist joints as spring-dampers, the rest welded
    held_joints: str = "weld"
    servo_kp: float = 600.0  #: gain of the held-joint servos (ten times ``kp``), N m / rad
    servo_damping: float = 5.0  #: passive damping of the servo-held joints, N m s / rad
    #: of each wrist joint with held_joints="compliant wrists", N m / rad, to its posture
    wrist_stiffness: float = WRIST_STIFFNESS
    wrist_damping: float = WRIST_DAMPING  #: of each compliant wrist joint, N m s / rad
    stand_friction: float = 1.0  #: of robot-stand contacts (the box's own friction governs its)
    floor_friction: float = 1.0

    def __post_init__(self):
        for name in ("timestep", "kp", "servo_kp", "wrist_stiffness"):
            check_number(f"Physics.{name}", getattr(self, name), above=0)
        for name in ("torsional_friction", "rolling_friction", "kv", "arm_damping",
                     "servo_damping", "wrist_damping", "stand_friction", "floor_friction"):
            if name != "arm_damping" or self.arm_damping is not None:
                check_number(f"Physics.{name}", getattr(self, name), at_least=0)
        check_number("Physics.noslip_iterations", self.noslip_iterations, at_least=0,
                     integer=True, at_most=MAX_INT)
        for name, allowed in (("integrator", INTEGRATORS), ("cone", CONES),
                              ("held_joints", HELD_JOINTS)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"Physics.{name} must be one of {allowed}; "
                                 f"got {getattr(self, name)!r}")
        if isinstance(self.condim, bool) or not isinstance(self.condim, (int, np.integer)) \
                or self.condim not in (1, 3, 4, 6):
            raise ValueError(f"Physics.condim must be 1, 3, 4 or 6; got {self.condim!r}")
        if not isinstance(self.gravity_compensation, bool):
            raise ValueError("Physics.gravity_compensation must be True or False; "
                             f"got {self.gravity_compensation!r}")
        if self.held_joints != "compliant wrists":
            for name, default in (("wrist_stiffness", WRIST_STIFFNESS),
                                  ("wrist_damping", WRIST_DAMPING)):
                if getattr(self, name) != default:
                    raise ValueError(
                        f"Physics.{name} acts only with held_joints='compliant wrists'; "
                        f"got {name}={getattr(self, name)!r} with held_joints="
                        f"{self.held_joints!r}")

    def structural(self) -> Physics:
        """This physics with every field of :data:`RUNTIME_FIELDS` at its default: what
        must be compiled into a model."""
        defaults = {f.name: f.default for f in fields(Physics) if f.name in RUNTIME_FIELDS}
        return replace(self, **defaults)


def check_physics(physics) -> Physics:
    """``physics``, or the default :class:`Physics` for None; ``TypeError`` naming anything
    else."""
    return Physics() if physics is None else check_type("physics", physics, Physics)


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
    Joints outside the 8 are held at ``posture`` (radians by joint name,
    default :data:`~robot.icub.POSTURE`; unnamed joints at 0): welded there, or
    with ``physics.held_joints == "servo"`` kept and driven there by position
    servos (actuators after the 8 arm actuators), or with ``"compliant wrists"``
    the six :data:`~robot.icub.WRIST_JOINTS` kept as passive springs to there
    (and dampers) and the rest welded. The hand links' geoms are named
    ``l_hand`` and ``r_hand``.
    """
    physics = check_physics(physics)
    posture = POSTURE if posture is None else posture
    text = urdf_path(model_name).read_text().replace("package://", f"{package_dir()}/")
    spec = mujoco.MjSpec.from_string(text)
    spec.worldbody.first_body().pos = [0.0, 0.0, ROOT_HEIGHT]
    held = {j.name for j in spec.joints} - set(ARM_JOINTS)
    unknown = sorted(set(posture) - held)
    if unknown:
        raise KeyError(f"posture names {unknown}, which are not held joints of {model_name}")
    for hand in ("l_hand", "r_hand"):
        for k, geom in enumerate(spec.body(hand).geoms):
            geom.name = hand if k == 0 else f"{hand}_{k}"
    pinocchio_model = _model(model_name)
    for palm in PALM_FRAMES:
        frame = pinocchio_model.frames[pinocchio_model.getFrameId(palm)]
        joint = spec.joint(pinocchio_model.names[frame.parentJoint])
        joint.parent.add_site(
            name=palm, pos=frame.placement.translation, quat=_quat(frame.placement.rotation),
            size=[0.01, 0, 0], rgba=[1, 0, 0, 1],
        )
    servos = []
    for joint in list(spec.joints):
        if joint.name in ARM_JOINTS:
            if physics.arm_damping is not None:
                joint.damping = [physics.arm_damping, 0, 0]
            continue
        if physics.held_joints == "servo":
            joint.damping = [physics.servo_damping, 0, 0]
            servos.append(joint.name)
            continue
        if physics.held_joints == "compliant wrists" and joint.name in WRIST_JOINTS:
            joint.stiffness = [physics.wrist_stiffness, 0, 0]
            joint.springref = posture.get(joint.name, 0.0)
            joint.damping = [physics.wrist_damping, 0, 0]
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
        actuator.set_to_intvelocity(kp=physics.kp, kv=physics.kv if physics.kv > 0 else -1,
                                    inheritrange=True)
        actuator.actearly = True
    for name in servos:
        actuator = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=physics.servo_kp)
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960
    _set_options(spec.option, physics)
    return spec


def _set_options(option, physics):
    """The solver options of ``physics`` on an ``MjSpec``'s or ``MjModel``'s ``option``."""
    option.timestep = physics.timestep
    option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{physics.integrator.upper()}")
    option.cone = getattr(mujoco.mjtCone, f"mjCONE_{physics.cone.upper()}")
    option.noslip_iterations = physics.noslip_iterations


def add_environment(spec: mujoco.MjSpec, physics: Physics | None = None,
                    collisions: str = "filtered") -> mujoco.MjSpec:
    """Add floor, stand, free box and a light to ``spec`` (a :func:`robot_spec`) in place.

    The box and stand get placeholder sizes; :meth:`GraspScene.place`
    sets the real ones. The stand is a rectangular pillar (a box geom). The
    box geom has contact priority, so its friction and ``condim`` govern all
    its contacts. ``collisions="filtered"`` then applies :func:`filter_collisions`;
    ``"all"`` keeps every robot geom colliding with floor, stand and box.
    """
    physics = check_physics(physics)
    if collisions not in COLLISIONS:
        raise ValueError(f"collisions must be one of {COLLISIONS}; got {collisions!r}")
    world = spec.worldbody
    env = {"contype": ENVIRONMENT_CONTYPE, "conaffinity": ENVIRONMENT_CONTYPE | ROBOT_CONTYPE}
    world.add_light(name="sun", pos=[0, 0, 3], dir=[0, 0, -1],
                    type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    world.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.1],
        friction=[physics.floor_friction, 0.005, 0.0001], rgba=[0.8, 0.8, 0.8, 1], **env,
    )
    world.add_geom(
        name="stand", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.03, 0.02, 0.3],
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
    if collisions == "filtered":
        filter_collisions(spec)
    return spec


def filter_collisions(spec: mujoco.MjSpec) -> mujoco.MjSpec:
    """Keep only the geom pairs that can touch, in place, with MuJoCo's contype/conaffinity.

    The rule: the box collides with the stand, the floor and every robot geom (hands,
    forearms, upper arms, torso, legs, head); the stand with the box and the
    :data:`FOREARM_LINKS` subtrees (elbow link, forearm, wrist, hand); the floor with the
    box and the :data:`FOOT_LINKS` geoms. Dropped: every other robot geom against stand and
    floor (the arms against the floor, the upper arms, torso, legs and head against the
    stand, the legs against the floor). The reason: collision detection is about half of a
    step, and those pairs never touch in the book's trials, whereas the box was measured
    touching the torso and the arms, and the feet stand on the floor (they move only with
    ``Physics(held_joints="servo")``). Robot geoms do not collide with each other, as in
    the unfiltered scene. ``bench/collision_filter.py`` checks the rule: it simulates every
    trial of the book in both scenes and compares every bit of the results (README).
    """
    def assign(geoms, contype, conaffinity):
        for geom in geoms:
            geom.contype, geom.conaffinity = contype, conaffinity

    def subtrees(links):
        return [g for link in links for g in spec.body(link).find_all(mujoco.mjtObj.mjOBJ_GEOM)]

    assign(spec.worldbody.find_all(mujoco.mjtObj.mjOBJ_GEOM), ROBOT_GROUP, BOX_GROUP)
    assign(subtrees(FOREARM_LINKS), REACH_GROUP, BOX_GROUP | STAND_GROUP)
    assign(subtrees(FOOT_LINKS), ROBOT_GROUP | FOOT_GROUP, BOX_GROUP | FLOOR_GROUP)
    assign([spec.geom("box")], BOX_GROUP,
           STAND_GROUP | FLOOR_GROUP | REACH_GROUP | ROBOT_GROUP)
    assign([spec.geom("stand")], STAND_GROUP, BOX_GROUP | REACH_GROUP)
    assign([spec.geom("floor")], FLOOR_GROUP, BOX_GROUP | FOOT_GROUP)
    return spec


class GraspScene:
    """The compiled scene: iCub, floor, stand and one free box.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    physics : Physics
        What the model is set to: compiled with its structural part, configured
        (:meth:`configure`) with the rest.
    arm_qpos : ndarray (8,)
        ``qpos`` addresses of :data:`~robot.kinematics.ARM_JOINTS`.
    held_joints : tuple of str
        The joints outside the 8 arm joints that the model keeps (none when they
        are welded), in model order; ``held_qpos`` their ``qpos`` addresses and
        ``held_angles`` their posture angles, radians.
    category : ndarray (ngeom,)
        Index into :data:`CATEGORIES` of every geom: the hand links, the rest
        of each arm (upper arm and forearm), the rest of the robot, box, stand, floor.
    collisions : str
        One of :data:`COLLISIONS`: "filtered" (:func:`filter_collisions`, the default) or
        "all" (the unfiltered scene, to check that the filter changes nothing).
    """

    def __init__(self, model_name: str = MODEL_NAME, physics: Physics | None = None,
                 posture: dict | None = None, collisions: str = "filtered"):
        physics = check_physics(physics)
        self.posture = dict(POSTURE if posture is None else posture)
        structure = physics.structural()
        self.physics = structure
        self.collisions = collisions
        # The spec is not kept: it holds a second copy of the meshes (about 100 MB).
        self.model = add_environment(robot_spec(model_name, structure, self.posture),
                                     structure, collisions).compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        name2id = mujoco.mj_name2id
        arm = [name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ARM_JOINTS]
        self.arm_qpos = m.jnt_qposadr[arm]
        self._arm_dofs = m.jnt_dofadr[arm]
        self._model_damping = m.dof_damping[self._arm_dofs].copy()  # the URDF's own
        kept = [j for j in range(m.njnt) if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE
                and m.joint(j).name not in ARM_JOINTS]
        self.held_joints = tuple(m.joint(j).name for j in kept)
        self.held_qpos = m.jnt_qposadr[kept].astype(int)
        self.held_angles = np.array([self.posture.get(j, 0.0) for j in self.held_joints])
        # The servos' set-points: the posture of each servo's joint (actuators after the 8).
        self._servo_angles = np.array([self.posture.get(m.joint(int(j)).name, 0.0)
                                       for j in m.actuator_trnid[len(ARM_JOINTS):, 0]])
        self.palm_sites = np.array([name2id(m, mujoco.mjtObj.mjOBJ_SITE, p) for p in PALM_FRAMES])
        self.box_body = name2id(m, mujoco.mjtObj.mjOBJ_BODY, "box")
        self.box_geom = name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "box")
        self.stand_geom = name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "stand")
        self.box_qpos = m.jnt_qposadr[name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "box")]
        self.box_dof = m.jnt_dofadr[name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "box")]
        category = np.full(m.ngeom, CATEGORIES.index("body"))
        for side, shoulder in (("left", "l_shoulder_1"), ("right", "r_shoulder_1")):
            category[self._arm_geoms(shoulder)] = CATEGORIES.index(f"{side} arm")
        for side, hand in (("left", "l_hand"), ("right", "r_hand")):
            hand_geoms = [g for g in range(m.ngeom)
                          if m.geom(g).name == hand or m.geom(g).name.startswith(f"{hand}_")]
            category[hand_geoms] = CATEGORIES.index(f"{side} hand")
        for name in ("box", "stand", "floor"):
            category[name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name)] = CATEGORIES.index(name)
        self.category = category
        self._tables = {}
        self.configure(physics)

    def configure(self, physics: Physics):
        """Set the :data:`RUNTIME_FIELDS` of ``physics`` on the compiled model.

        The model then equals a fresh compile with ``physics``; ``physics`` must
        otherwise equal the scene's (``ValueError`` naming the fields that differ;
        ``TypeError`` if it is not a :class:`Physics`).
        """
        check_type("physics", physics, Physics)
        structure, compiled = physics.structural(), self.physics.structural()
        if structure != compiled:
            differ = [f.name for f in fields(Physics)
                      if getattr(structure, f.name) != getattr(compiled, f.name)]
            raise ValueError(f"this scene was compiled with other {differ}; compile a "
                             f"GraspScene for that physics (robot.grasp.scene_for does)")
        _set_options(self.model.opt, physics)
        self.model.dof_damping[self._arm_dofs] = (
            self._model_damping if physics.arm_damping is None else physics.arm_damping)
        self.physics = physics

    def _arm_geoms(self, shoulder):
        m = self.model
        top = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, shoulder)
        bodies = [top]
        for b in range(top + 1, m.nbody):
            if m.body_parentid[b] in bodies:
                bodies.append(b)
        return np.flatnonzero(np.isin(m.geom_bodyid, bodies))

    def place(self, size, mass, friction, centre, stand_top, stand_position):
        """Resize the box and stand; set the box at rest on the stand at ``centre``.

        ``size`` is the box's (depth x, width y, height z) in metres, ``mass``
        kg, ``centre`` (3,) metres in the floor frame; the stand's top is
        ``stand_top`` (depth x, width y) metres, its axis at ``stand_position``
        (x, y) metres, and it reaches from the floor to the box's bottom face.
        The model then equals a fresh compile of that scene (``tests/robot/test_scene.py``)
        except in the layout of the world body's bounding-volume tree (its boxes
        are refitted) and in the statistics only the viewer uses (``meansize``,
        ``extent``, ``center``).
        """
        m = self.model
        half = np.asarray(size, dtype=float) / 2
        g = self.box_geom
        m.geom_size[g] = half
        m.geom_rbound[g] = np.linalg.norm(half)
        m.geom_aabb[g, :3], m.geom_aabb[g, 3:] = 0.0, half
        m.geom_friction[g, 0] = friction
        b = self.box_body
        m.body_mass[b] = mass
        m.body_inertia[b] = mass / 3 * (np.sum(half**2) - half**2)
        stand_half = (stand_top[0] / 2, stand_top[1] / 2, (centre[2] - half[2]) / 2)
        s = self.stand_geom
        m.geom_size[s] = stand_half
        m.geom_pos[s] = *stand_position, stand_half[2]
        m.geom_rbound[s] = np.linalg.norm(stand_half)
        m.geom_aabb[s, :3], m.geom_aabb[s, 3:] = 0.0, stand_half
        for qpos in (m.qpos0, m.qpos_spring):
            qpos[self.box_qpos:self.box_qpos + 3] = centre
            qpos[self.box_qpos + 3:self.box_qpos + 7] = 1, 0, 0, 0
        m.body_pos[b] = centre
        d = self.data
        mujoco.mj_setConst(m, d)  # also refits the geoms' bounding volume hierarchy
        # mj_setConst leaves the statistics the compiler derived from the masses; the
        # solver's tolerance is scaled by meaninertia. Recomputed as the compiler does.
        diagonal = d.M[m.M_rowadr + m.M_rownnz - 1]  # the mass matrix at qpos0
        m.stat.meaninertia = sum(diagonal.tolist()) / m.nv
        m.stat.meanmass = sum(m.body_mass[1:].tolist()) / (m.nbody - 1)

    def reset(self, angles):
        """Put the arms at ``angles`` (8,) radians, at rest, and the box at its start."""
        mujoco.mj_resetData(self.model, self.data)
        n = len(ARM_JOINTS)
        self.data.qpos[self.arm_qpos] = angles
        self.data.act[:n] = angles
        self.data.qpos[self.held_qpos] = self.held_angles
        self.data.ctrl[n:] = self._servo_angles
        mujoco.mj_forward(self.model, self.data)

    def palm_positions(self, angles):
        """Palm positions (2, 3) in metres for arm ``angles`` (8,), by MuJoCo kinematics."""
        self.data.qpos[self.arm_qpos] = angles
        self.data.qpos[self.held_qpos] = self.held_angles
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[self.palm_sites].copy()

    def pair_table(self, pairs) -> np.ndarray:
        """A ``(ngeom, ngeom)`` table for :meth:`contact_forces`: the index in ``pairs`` (pairs
        of :data:`CATEGORIES` names, in either order) of each pair of geoms, else ``len(pairs)``."""
        pairs = tuple(pairs)
        if pairs not in self._tables:
            self._tables[pairs] = self._pair_table(pairs)
        return self._tables[pairs]

    def _pair_table(self, pairs):
        n = len(CATEGORIES)
        table = np.full((n, n), len(pairs))
        for k, (a, b) in enumerate(pairs):
            i, j = CATEGORIES.index(a), CATEGORIES.index(b)
            table[i, j] = table[j, i] = k
        return table[self.category[:, None], self.category[None, :]]

    def contact_forces(self, table, n) -> np.ndarray:
        """Total normal force (N) of each of the ``n`` pairs of a :meth:`pair_table`, ``(n,)``.

        From the contacts and constraint forces of the last ``mj_forward`` or ``mj_step``.
        """
        d = self.data
        if d.ncon == 0 or d.nefc == 0:
            return np.zeros(n)
        contact = d.contact
        # Contacts without a constraint (e.g. between two parts welded to the world) have
        # efc_address -1 and no force.
        address = contact.efc_address
        excluded = address.min() < 0
        if excluded:
            valid = address >= 0
            address = np.where(valid, address, 0)
        if self.model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC:
            normal = d.efc_force[address]
        else:  # a pyramid's normal force is the sum of its edge forces
            dim = contact.dim
            rows = np.where(dim > 1, 2 * (dim - 1), 1)
            first = np.cumsum(rows) - rows
            flat = np.repeat(address - first, rows) + np.arange(rows.sum())
            normal = np.add.reduceat(d.efc_force[np.minimum(flat, d.nefc - 1)], first)
        if excluded:
            normal[~valid] = 0.0
        geom = contact.geom
        return np.bincount(table[geom[:, 0], geom[:, 1]], weights=normal, minlength=n + 1)[:n]
