"""The MuJoCo scene (robot.scene) against Pinocchio and against a fresh compile."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from robot.grasp import scene_for
from robot.icub import ROOT_HEIGHT, _model, load_icub
from robot.kinematics import ARM_JOINTS, Body
from robot.scene import (
    BOX_DEPTH,
    BOX_HEIGHT,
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


def test_place_box_matches_a_fresh_compile(scene):
    size, mass, centre = (BOX_DEPTH, 0.21, BOX_HEIGHT), 0.4, np.array([-0.3, 0.02, 0.7])
    scene.place_box(size, mass, 0.7, centre)
    spec = add_environment(robot_spec())
    spec.geom("box").size = np.array(size) / 2
    spec.geom("box").mass = mass
    spec.geom("box").friction[0] = 0.7
    spec.body("box").pos = centre
    stand_half = (centre[2] - size[2] / 2) / 2
    spec.geom("stand").size = [Physics().stand_radius, stand_half, 0]
    spec.geom("stand").pos = [centre[0], centre[1], stand_half]
    fresh = spec.compile()
    m = scene.model
    for name in ("geom_size", "geom_pos", "geom_rbound", "geom_aabb", "geom_friction",
                 "body_mass", "body_inertia", "body_subtreemass", "qpos0", "dof_invweight0"):
        np.testing.assert_allclose(getattr(m, name), getattr(fresh, name), atol=1e-12,
                                   err_msg=name)
    # Same physics: drop the arms onto nothing, the box rests on the stand.
    runs = []
    for model in (m, fresh):
        data = mujoco.MjData(model)
        for _ in range(200):
            mujoco.mj_step(model, data)
        runs.append(data.qpos.copy())
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-12)


def test_bad_physics_is_named():
    with pytest.raises(ValueError, match="timestep"):
        Physics(timestep=0)
    with pytest.raises(ValueError, match="condim"):
        Physics(condim=2)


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
