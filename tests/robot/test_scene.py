"""The MuJoCo scene (robot.scene) against Pinocchio and against a fresh compile."""

from dataclasses import replace

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from robot.grasp import Box, Stand, TrialSettings, judge, run_trial, scene_for, simulate
from robot.icub import ROOT_HEIGHT, WRIST_JOINTS, _model, load_icub
from robot.kinematics import ARM_JOINTS, Body
from robot.scene import (
    BOX_DEPTH,
    BOX_HEIGHT,
    CATEGORIES,
    WRIST_DAMPING,
    WRIST_LEVER,
    GraspScene,
    Physics,
    add_environment,
    robot_spec,
)
from robot.scripted import scripted_grasp


@pytest.fixture(scope="module")
def body():
    return load_icub()


@pytest.fixture(scope="module")
def scene():
    return scene_for()


def test_robot_has_the_papers_8_dof(scene):
    m = scene.model
    assert m.nu == 8 and m.nq == 8 + 7  # arm joints and the box's free joint
    assert [m.actuator(i).name for i in range(m.nu)] == list(ARM_JOINTS)
    assert [m.joint(int(m.actuator_trnid[i, 0])).name for i in range(m.nu)] == list(ARM_JOINTS)
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], Physics().kp)


def test_pinocchio_and_mujoco_agree_on_the_palms(body, scene):
    trajectory, _ = scripted_grasp(body, 0.16, [-0.28, 0.0, 0.65])
    rng = np.random.default_rng(3)
    postures = np.concatenate([trajectory, rng.uniform(body.lower, body.upper, (50, 8))])
    expected = body.palm_positions(postures)
    got = np.array([scene.palm_positions(q) for q in postures])
    np.testing.assert_allclose(got, expected, atol=1e-6, rtol=0)


def fresh_compile(size, mass, friction, centre, top, position):
    """The scene compiled from scratch with this box and stand."""
    spec = add_environment(robot_spec())
    spec.geom("box").size = np.array(size) / 2
    spec.geom("box").mass = mass
    spec.geom("box").friction[0] = friction
    spec.body("box").pos = centre
    stand_half = (centre[2] - size[2] / 2) / 2
    spec.geom("stand").size = [top[0] / 2, top[1] / 2, stand_half]
    spec.geom("stand").pos = [*position, stand_half]
    return spec.compile()


#: Model arrays that describe the bounding-volume tree's layout, which place() refits
#: but does not rebuild (the stand's own box is compared separately).
TREE = {"bvh_aabb", "bvh_child", "bvh_nodeid", "bvh_depth"}


def test_place_matches_a_fresh_compile(scene):
    size, mass, centre = (BOX_DEPTH, 0.21, BOX_HEIGHT), 0.4, np.array([-0.3, 0.02, 0.7])
    top, position = (0.05, 0.03), (-0.29, 0.01)
    # Another box and stand first: nothing of them may remain.
    scene.place((0.2, 0.4, 0.3), 1.3, 0.2, np.array([-0.25, -0.03, 0.9]), (0.1, 0.2),
                (-0.25, -0.03))
    scene.place(size, mass, 0.7, centre, top, position)
    fresh = fresh_compile(size, mass, 0.7, centre, top, position)
    m = scene.model
    compared = 0
    for name in dir(m):
        value = getattr(m, name)
        if name.startswith("_") or name in TREE or not isinstance(value, np.ndarray) \
                or value.dtype.kind not in "biuf":
            continue
        np.testing.assert_allclose(value, getattr(fresh, name), atol=1e-12, err_msg=name)
        compared += 1
    assert compared > 200
    for name in ("meaninertia", "meanmass"):  # the solver's tolerance scales with meaninertia
        assert getattr(m.stat, name) == pytest.approx(getattr(fresh.stat, name), rel=1e-14)

    def stand_box(model):
        return model.bvh_aabb[model.bvh_nodeid == scene.stand_geom]

    np.testing.assert_allclose(stand_box(m), stand_box(fresh), atol=1e-12)
    # Same physics: drop the arms onto nothing, the box rests on the stand.
    runs = []
    for model in (m, fresh):
        data = mujoco.MjData(model)
        for _ in range(200):
            mujoco.mj_step(model, data)
        runs.append(data.qpos.copy())
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"timestep": 0}, "Physics.timestep must be a positive finite number; got 0"),
        ({"condim": 2}, "Physics.condim must be 1, 3, 4 or 6; got 2"),
        ({"condim": True}, "Physics.condim must be 1, 3, 4 or 6; got True"),
        ({"condim": 4.5}, "Physics.condim must be 1, 3, 4 or 6; got 4.5"),
        ({"integrator": "rk5"}, "Physics.integrator must be one of .*'implicitfast'.*; got 'rk5'"),
        ({"cone": "round"}, "Physics.cone must be one of .*; got 'round'"),
        ({"held_joints": "glue"}, "Physics.held_joints must be one of .*; got 'glue'"),
        ({"arm_damping": -1.0}, "Physics.arm_damping must be a non-negative finite number; "
                                "got -1.0"),
        ({"stand_friction": -0.5}, "Physics.stand_friction must be a non-negative"),
        ({"torsional_friction": float("nan")}, "Physics.torsional_friction must be"),
        ({"noslip_iterations": -1}, "Physics.noslip_iterations must be a non-negative integer"),
        ({"noslip_iterations": 2.5}, "Physics.noslip_iterations must be a non-negative integer"),
        ({"noslip_iterations": float("inf")}, "Physics.noslip_iterations must be a non-negative "
                                              "integer at most 2147483647; got inf"),
        ({"noslip_iterations": 10**12}, "noslip_iterations must be a non-negative integer at "
                                        "most 2147483647; got 1000000000000"),
        ({"kp": "60"}, "Physics.kp must be a positive finite number; got '60'"),
        ({"gravity_compensation": 1}, "Physics.gravity_compensation must be True or False"),
        ({"held_joints": "compliant wrists", "wrist_stiffness": 0},
         "Physics.wrist_stiffness must be a positive finite number; got 0"),
        ({"held_joints": "compliant wrists", "wrist_stiffness": float("inf")},
         "Physics.wrist_stiffness must be a positive finite number; got inf"),
        ({"held_joints": "compliant wrists", "wrist_damping": -1.0},
         "Physics.wrist_damping must be a non-negative finite number; got -1.0"),
        ({"wrist_stiffness": 5.0}, "Physics.wrist_stiffness acts only with held_joints="
                                   "'compliant wrists'; got wrist_stiffness=5.0 with "
                                   "held_joints='weld'"),
        ({"held_joints": "servo", "wrist_damping": 2.0},
         "Physics.wrist_damping acts only with .*held_joints='servo'"),
    ],
)
def test_bad_physics_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Physics(**kwargs)


def test_physics_variants_are_hashable_and_cached():
    variants = [Physics(noslip_iterations=0), Physics(noslip_iterations=50),
                Physics(cone="pyramidal"), Physics(timestep=0.001), Physics(arm_damping=1.0),
                Physics(held_joints="servo")]
    assert len({hash(v) for v in variants} | {hash(Physics())}) == len(variants) + 1
    assert scene_for(Physics()) is scene_for(Physics())
    # Solver variants share the compiled model; the servo-held joints need their own.
    shared = {id(scene_for(v)) for v in variants[:-1]}
    assert shared == {id(scene_for(Physics()))}
    assert scene_for(variants[-1]) is not scene_for(Physics())
    assert scene_for(Physics(timestep=0.001)).model.opt.timestep == 0.001
    assert scene_for(Physics()).model.opt.timestep == 0.002


def compiled_arrays(model):
    """Every numeric array of ``model`` and every field of its solver options, by name."""
    arrays = {name: getattr(model, name) for name in dir(model) if not name.startswith("_")}
    arrays = {k: v for k, v in arrays.items()
              if isinstance(v, np.ndarray) and v.dtype.kind in "biuf"}
    for name in dir(model.opt):
        value = getattr(model.opt, name)
        if not name.startswith("_") and isinstance(value, (int, float, np.ndarray)):
            arrays[f"opt.{name}"] = np.asarray(value)
    return arrays


@pytest.mark.parametrize("physics", [
    Physics(noslip_iterations=0), Physics(noslip_iterations=50), Physics(cone="pyramidal"),
    Physics(timestep=0.001), Physics(integrator="rk4"), Physics(arm_damping=5.0),
    Physics(arm_damping=0.0), Physics(timestep=0.001, cone="pyramidal", arm_damping=2.0),
    Physics(held_joints="servo", noslip_iterations=0, arm_damping=5.0),
    Physics(held_joints="compliant wrists", cone="pyramidal", arm_damping=0.0),
])
def test_a_configured_scene_matches_a_fresh_compile(physics):
    """A shared scene configured for ``physics`` (after another physics) is bit for bit the
    model compiled with it."""
    scene = GraspScene(physics=replace(physics, timestep=0.0005, cone="elliptic",
                                       noslip_iterations=3, arm_damping=7.0))
    scene.configure(physics)
    fresh = compiled_arrays(add_environment(robot_spec(physics=physics), physics).compile())
    configured = compiled_arrays(scene.model)
    assert configured.keys() == fresh.keys() and len(fresh) > 200
    for name, value in fresh.items():
        np.testing.assert_array_equal(configured[name], value, err_msg=name)
    assert scene.physics == physics


def test_a_scene_refuses_physics_it_was_not_compiled_for(scene):
    with pytest.raises(ValueError, match=r"compiled with other \['held_joints'\]"):
        scene.configure(Physics(held_joints="servo"))
    with pytest.raises(ValueError, match=r"other \['kp', 'condim'\]|other \['condim', 'kp'\]"):
        scene.configure(Physics(kp=30.0, condim=3))
    with pytest.raises(TypeError, match="physics must be a robot.scene.Physics; got dict"):
        scene.configure({"timestep": 0.001})


@pytest.mark.parametrize("make", [GraspScene, robot_spec, lambda physics: add_environment(
    mujoco.MjSpec(), physics)])
def test_a_physics_of_the_wrong_type_is_named(make):
    with pytest.raises(TypeError, match="physics must be a robot.scene.Physics; got int 0"):
        make(physics=0)


def test_the_arm_joints_keep_the_models_damping_unless_it_is_set():
    """The iCub URDF damps every arm joint by 1 N m s/rad; ``arm_damping`` replaces that."""
    def arm_damping(physics):
        scene = scene_for(physics)
        dofs = scene.model.jnt_dofadr[[scene.model.joint(n).id for n in ARM_JOINTS]]
        return scene.model.dof_damping[dofs]

    np.testing.assert_array_equal(arm_damping(Physics()), 1.0)
    np.testing.assert_array_equal(arm_damping(Physics(arm_damping=0.0)), 0.0)
    np.testing.assert_array_equal(arm_damping(Physics(arm_damping=5.0)), 5.0)


@pytest.mark.parametrize("cone", ["elliptic", "pyramidal"])
def test_contact_forces_match_mujoco(body, cone):
    scene = scene_for(Physics(cone=cone))
    run_trial(*scripted_grasp(body, 0.16, [-0.28, 0.0, 0.65]), Box.of_width(0.16),
              [-0.28, 0.0, 0.65], scene=scene, settings=TrialSettings(hold_time=0.2, min_hold=0.2))
    m, d = scene.model, scene.data
    assert d.ncon > 2  # held: hands on the box
    n = len(CATEGORIES)
    expected = np.zeros((n, n))
    force = np.zeros(6)
    for i in range(d.ncon):
        mujoco.mj_contactForce(m, d, i, force)
        a, b = sorted(scene.category[d.contact.geom[i]])
        expected[a, b] += force[0]
    pairs = [(a, b) for i, a in enumerate(CATEGORIES) for b in CATEGORIES[i:]]
    got = scene.contact_forces(scene.pair_table(pairs), len(pairs))
    np.testing.assert_allclose(got, expected[np.triu_indices(n)], atol=1e-9)
    hands = scene.pair_table([("box", "left hand"), ("right hand", "box")])
    assert (scene.contact_forces(hands, 2) > 0).all()


def test_servo_held_joints_hold_the_posture(scene):
    servo = GraspScene(physics=Physics(held_joints="servo"))
    # Every joint but the 8 arm joints and the box's free joint has a servo.
    assert servo.model.nu == 8 + servo.model.njnt - 9 > 8 == scene.model.nu
    angles = np.deg2rad([-40, 30, 10, 60, -40, 30, 10, 60])
    for s in (scene, servo):
        s.place((BOX_DEPTH, 0.16, BOX_HEIGHT), 0.15, 1.0, np.array([-0.28, 0, 0.65]),
                (0.06, 0.04), (-0.28, 0.0))
        s.reset(angles)
        for _ in range(100):
            mujoco.mj_step(s.model, s.data)
    np.testing.assert_allclose(servo.data.site_xpos[servo.palm_sites],
                               scene.data.site_xpos[scene.palm_sites], atol=2e-3)


def test_held_joints_are_welded_at_the_posture():
    posture = {"torso_pitch": 0.3, "torso_yaw": -0.2, "l_wrist_pitch": 0.4}
    body = Body(pin.Model(_model("iCubGazeboV2_5")), ROOT_HEIGHT, posture)
    scene = GraspScene(posture=posture)
    postures = np.random.default_rng(5).uniform(body.lower, body.upper, (20, 8))
    got = np.array([scene.palm_positions(q) for q in postures])
    np.testing.assert_allclose(got, body.palm_positions(postures), atol=1e-6, rtol=0)


def test_unknown_joint_in_the_posture_is_named():
    with pytest.raises(KeyError, match="l_knee_typo"):
        robot_spec(posture={"l_knee_typo": 0.1})


def test_contacts_without_constraints_have_no_force(scene):
    # A box resting exactly on a 1 m stand: MuJoCo lists the contacts at distance 0 but
    # excludes them from the solver (efc_address -1, no constraint rows at all).
    m, d = scene.model, scene.data
    scene.place((BOX_DEPTH, 0.16, BOX_HEIGHT), 0.15, 1.0, np.array([-0.28, 0, 1.05]),
                (0.06, 0.04), (-0.28, 0.0))
    scene.reset(np.deg2rad([-40, 30, 10, 60, -40, 30, 10, 60]))
    assert d.ncon > 0 and d.nefc == 0 and (d.contact.efc_address < 0).all()
    table = scene.pair_table([("box", "stand"), ("left hand", "box")])
    np.testing.assert_array_equal(scene.contact_forces(table, 2), [0.0, 0.0])
    mujoco.mj_step(m, d, 10)  # a few steps later the box presses on the stand
    assert scene.contact_forces(table, 2)[0] > 0


def test_a_trial_is_the_same_on_a_fresh_scene_and_after_other_trials(body, scene):
    centre, stand = np.array([-0.28, 0.0, 0.65]), Stand((-0.28, 0.0))
    motion = scripted_grasp(body, 0.16, centre)
    # On the cached scene, after trials that leave other state behind: one stopped early
    # (box on the floor, mid-fall), one heavier box elsewhere on another stand.
    first = simulate(*motion, Box.of_width(0.16), centre, stand=stand, scene=scene)
    wide = run_trial(*motion, Box.of_width(0.26), centre, stand=stand, scene=scene)
    assert wide.record.stopped == "box on the floor"
    run_trial(*motion, Box.of_width(0.14, mass=0.5, friction=0.3), [-0.25, 0.01, 0.70],
              stand=Stand((-0.25, 0.01)), scene=scene)
    # ... and one under other solver settings and damping, which reconfigure the scene.
    other = TrialSettings(physics=Physics(timestep=0.001, cone="pyramidal", arm_damping=5.0))
    run_trial(*motion, Box.of_width(0.16), centre, stand=stand, scene=scene, settings=other)
    assert scene.model.opt.timestep == 0.001
    again = simulate(*motion, Box.of_width(0.16), centre, stand=stand, scene=scene)
    fresh = simulate(*motion, Box.of_width(0.16), centre, stand=stand, scene=GraspScene())
    assert judge(first).success
    for other in (again, fresh):
        for name in ("times", "box_position", "box_rotation", "palms", "palm_rotation",
                     "force"):
            np.testing.assert_array_equal(getattr(other, name), getattr(first, name),
                                          err_msg=name)


COMPLIANT = Physics(held_joints="compliant wrists")


def test_compliant_wrists_add_the_six_wrist_joints_as_springs():
    posture = {"l_wrist_pitch": -0.2, "r_wrist_yaw": 0.1, "torso_pitch": 0.1}
    scene = GraspScene(physics=replace(COMPLIANT, wrist_stiffness=3.0, wrist_damping=0.5),
                       posture=posture)
    m = scene.model
    # 6 DOF more than the nominal 8 arm joints and the box's free joint; no new actuator.
    assert (m.nq, m.nv, m.nu, m.njnt) == (8 + 7 + 6, 8 + 6 + 6, 8, 8 + 1 + 6)
    assert sorted(scene.held_joints) == sorted(WRIST_JOINTS)
    for name in WRIST_JOINTS:
        joint = m.joint(name)
        assert joint.stiffness[0] == 3.0 and m.dof_damping[joint.dofadr[0]] == 0.5
        assert m.qpos_spring[joint.qposadr[0]] == posture.get(name, 0.0)
    np.testing.assert_array_equal(scene.held_angles,
                                  [posture.get(j, 0.0) for j in scene.held_joints])
    # The other held joints are welded at the posture: the palms are Pinocchio's there.
    body = Body(pin.Model(_model("iCubGazeboV2_5")), ROOT_HEIGHT, posture)
    postures = np.random.default_rng(6).uniform(body.lower, body.upper, (10, 8))
    got = np.array([scene.palm_positions(q) for q in postures])
    np.testing.assert_allclose(got, body.palm_positions(postures), atol=1e-6, rtol=0)
    defaults = GraspScene(physics=COMPLIANT).model
    np.testing.assert_array_equal(defaults.dof_damping[defaults.jnt_dofadr[
        [defaults.joint(j).id for j in WRIST_JOINTS]]], WRIST_DAMPING)  # the URDF's 1.0


def test_a_wrist_deflects_by_torque_over_stiffness():
    """Torques on the hands, no contact, gravity compensated: at rest each wrist spring
    balances the torque's component along its axis, k (q - q_posture) = tau . axis."""
    posture, k = {"l_wrist_pitch": -0.2, "r_wrist_yaw": 0.1}, 5.0
    scene = GraspScene(physics=replace(COMPLIANT, wrist_stiffness=k), posture=posture)
    m, d = scene.model, scene.data
    scene.place((BOX_DEPTH, 0.16, BOX_HEIGHT), 0.15, 1.0, np.array([-0.8, 0, 0.65]),
                (0.06, 0.04), (-0.8, 0.0))  # out of the hands' way
    scene.reset(np.deg2rad([-40, 30, 10, 60, -40, 30, 10, 60]))
    torque = {"l": np.array([0.3, -0.2, 0.25]), "r": np.array([-0.2, 0.3, -0.1])}  # N m
    for side, tau in torque.items():
        d.xfrc_applied[m.body(f"{side}_hand").id, 3:] = tau
    mujoco.mj_step(m, d, 1500)  # 3 s, about 24 time constants damping / stiffness
    mujoco.mj_forward(m, d)
    robot = scene.category < CATEGORIES.index("box")
    assert not robot[d.contact.geom[:d.ncon]].any()
    deflection = np.array([d.qpos[m.joint(j).qposadr[0]] - posture.get(j, 0.0)
                           for j in WRIST_JOINTS])
    load = np.array([torque[j[0]] @ d.xaxis[m.joint(j).id] for j in WRIST_JOINTS])
    assert np.abs(deflection).min() > np.deg2rad(2)  # every wrist joint is loaded
    np.testing.assert_allclose(k * deflection, load, atol=1e-5, rtol=0)


def test_the_wrist_lever_of_the_stiffness_rule_is_the_models():
    """WRIST_LEVER is the palm point's distance from the wrist pitch axis, the largest of
    the three wrist axes', at the zero posture."""
    scene = scene_for(COMPLIANT)
    m, d = scene.model, scene.data
    scene.reset(np.zeros(8))
    for palm, side in zip(scene.palm_sites, "lr", strict=True):
        levers = {}
        for joint in ("wrist_prosup", "wrist_pitch", "wrist_yaw"):
            j = m.joint(f"{side}_{joint}").id
            r = d.site_xpos[palm] - d.xanchor[j]
            levers[joint] = np.linalg.norm(r - (r @ d.xaxis[j]) * d.xaxis[j])
        assert max(levers, key=levers.get) == "wrist_pitch"
        assert levers["wrist_pitch"] == pytest.approx(WRIST_LEVER, abs=5e-4)


def test_compliant_wrists_compile_their_own_scene(scene):
    compliant = scene_for(COMPLIANT)
    assert compliant is not scene and compliant is not scene_for(Physics(held_joints="servo"))
    assert scene_for(replace(COMPLIANT, noslip_iterations=0)) is compliant  # a runtime field
    assert scene_for(replace(COMPLIANT, wrist_stiffness=3.0)) is not compliant
    with pytest.raises(ValueError, match=r"compiled with other \['held_joints'\]"):
        scene.configure(COMPLIANT)
    with pytest.raises(ValueError, match=r"compiled with other \['wrist_damping'\]"):
        compliant.configure(replace(COMPLIANT, wrist_damping=2.0))
