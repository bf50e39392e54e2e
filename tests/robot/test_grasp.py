"""Grasp trials in contact simulation (robot.grasp): the success test on scripted trials."""

import inspect
import re
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest

import robot.grasp
from robot.estimate import estimate_grasp
from robot.grasp import (
    FORCE_PAIRS,
    REASONS,
    Box,
    Stand,
    TrialSettings,
    final_hold,
    grip_index,
    judge,
    run_trial,
    scene_for,
    simulate,
    trial,
)
from robot.icub import load_icub
from robot.kinematics import JointLimitError
from robot.scene import WRIST_DEFLECTION, WRIST_SQUEEZE, Physics
from robot.scripted import scripted_grasp

CENTRE = np.array([-0.28, 0.0, 0.65])
STAND = Stand((-0.28, 0.0))
SETTINGS = TrialSettings()
OLD = TrialSettings(test="absolute tilt")  # the success test used before the restated one


@pytest.fixture(scope="module")
def body():
    return load_icub()


@pytest.fixture(scope="module")
def motion(body):
    return scripted_grasp(body, 0.16, CENTRE)


@pytest.fixture(scope="module")
def estimate(body, motion):
    return estimate_grasp(body, *motion)


def placed(scene):
    """The stand's and box's geometry and start pose as the compiled model holds them."""
    m = scene.model
    return np.r_[m.geom_size[scene.stand_geom], m.geom_pos[scene.stand_geom],
                 m.geom_size[scene.box_geom], m.body_pos[scene.box_body]]


def recorded(*args, settings=None, **kwargs):
    """``(result, record)``: :func:`run_trial`'s result and the full record it was judged
    from (the result keeps only the record's features)."""
    record = simulate(*args, settings=settings, **kwargs)
    return judge(record, settings), record


@pytest.fixture(scope="module")
def lifted(motion):
    result, record = recorded(*motion, Box.of_width(0.16), CENTRE, stand=STAND)
    return result, placed(scene_for()), record


@pytest.fixture(scope="module")
def tilted(body):
    """A lift of 10 cm: the 4-DOF arms turn the hands, and the firmly held box, as they rise."""
    result, record = recorded(*scripted_grasp(body, 0.16, CENTRE, lift=0.10),
                              Box.of_width(0.16), CENTRE, stand=STAND)
    return result, placed(scene_for()), record


def rise(record):
    return record.box_position[:, 2] - record.start[2]


def palm_rise(record):
    """How far the palm midpoint rose from the grip to the end, metres."""
    palms = record.palms[:, :, 2].mean(axis=1)
    return palms[-1] - palms[grip_index(record)]


def test_scripted_grasp_is_lifted(lifted):
    result, _, record = lifted
    s = SETTINGS
    assert result.success and result.reason == "lifted"
    assert result.lift >= s.min_lift and result.slip <= s.max_slip and result.tilt <= s.max_tilt
    assert result.mean_force > 0 and result.max_force >= result.mean_force
    assert not result.hand_stand and not result.arm_stand
    assert record.stopped is None and record.times[-1] >= record.planned_end - 0.01
    # Held by both palms, off the stand, at the end; the box rose with the palms.
    assert record.pair("box", "left hand")[-1] > 0 and record.pair("box", "right hand")[-1] > 0
    assert record.pair("box", "stand")[-1] == 0 and record.pair("box", "stand")[0] > 0
    assert rise(record)[-1] >= result.lift
    assert palm_rise(record) > 0.05
    # The result keeps the record's features: judged again from them, the same verdict.
    assert replace(judge(result.record), record=None) == replace(result, record=None)


def test_judge_re_decides_without_simulating(lifted):
    result, _, _ = lifted
    again = judge(result.record, SETTINGS)
    assert (again.reason, again.lift, again.slip, again.tilt) == (
        result.reason, result.lift, result.slip, result.tilt)
    # The scripted lift tilts the box ~14 deg: under the absolute-tilt test half the tilt
    # limit rejects it, the same record; the restated test ignores the absolute tilt.
    strict = judge(result.record, replace(OLD, max_tilt=SETTINGS.max_tilt / 2))
    assert strict.reason == "tilted" and strict.tilt == result.tilt
    assert judge(result.record, replace(SETTINGS, max_tilt=SETTINGS.max_tilt / 2)).success
    # The box turns about a degree relative to the palms: a tenth of a degree of max_turn
    # rejects it as turned, nothing else.
    assert 0 < result.turn < np.deg2rad(3)
    turned = judge(result.record, replace(SETTINGS, max_turn=result.turn / 2))
    assert turned.reason == "turned in the palms" and turned.turn == result.turn
    higher = judge(result.record, replace(SETTINGS, min_lift=result.lift + 0.001))
    assert higher.reason == "not raised"
    assert judge(result.record, replace(SETTINGS, min_hold=1.5)).success
    with pytest.raises(ValueError, match="min_hold = 2.0 s on a record with a 1.5"):
        judge(result.record, replace(SETTINGS, hold_time=2.0, min_hold=2.0))


def test_box_turning_with_the_hands_passes_the_restated_test_only(tilted):
    # The 10 cm lift turns the hands, and the box with them, beyond 15 deg from vertical:
    # the paper's own box "may rotate some angle after lifting" (restated test: lifted);
    # the absolute-tilt test rejects the same record.
    result, _, _ = tilted
    assert result.success and result.tilt > SETTINGS.max_tilt and result.turn < np.deg2rad(3)
    old = judge(result.record, OLD)
    assert old.reason == "tilted" and not old.success and old.tilt == result.tilt
    # Otherwise a good grasp: raised and held without slipping.
    assert result.lift >= SETTINGS.min_lift and result.slip <= SETTINGS.max_slip


def test_box_sliding_down_the_palms_is_rejected(body):
    # A light squeeze on a slippery, heavier box: the box rises, but less than the palms.
    result, record = recorded(*scripted_grasp(body, 0.16, CENTRE, squeeze=0.004),
                              Box.of_width(0.16, friction=0.4, mass=0.3), CENTRE, stand=STAND)
    # Restated test: never raised min_lift, so "not raised" comes first; the old test
    # measured the slip from the grip and called it slipped.
    assert result.reason == "not raised" and not result.success
    old = judge(result.record, OLD)
    assert old.reason == "slipped" and old.grip_slip > SETTINGS.max_slip
    assert (record.pair("box", "left hand")[-1] > 0) and (record.pair("box", "right hand")[-1] > 0)
    assert 0.002 < rise(record)[-1] < palm_rise(record) - SETTINGS.max_slip / 2


def test_box_turning_between_the_palms_is_slipping(lifted):
    # The lifted record with the palms sliding 2 cm apart along x after the grip, one
    # forward and one back (the box turns about its vertical axis between them): their
    # midpoint stays where it was on the box, each palm slides over its face.
    result, _, record = lifted
    grip = grip_index(record)
    liftoff = grip + int(np.flatnonzero(record.pair("box", "stand")[grip:] == 0)[0])
    ramp = np.clip((np.arange(len(record.times)) - liftoff) / 20, 0, 1) * 0.02
    palms = record.palms.copy()
    palms[:, 0, 0] += ramp
    palms[:, 1, 0] -= ramp
    turned = judge(replace(record, palms=palms))
    np.testing.assert_allclose(palms.mean(axis=1), record.palms.mean(axis=1))
    assert turned.reason == "slipped" and turned.slip > 0.019
    assert result.slip < 0.002  # the recorded palms did not slide


def test_box_held_between_the_forearms_is_rejected(body):
    # A box behind the hands, between the forearms: lifted, but never touched by a palm.
    motion = scripted_grasp(body, 0.16, CENTRE, lift=0.10)
    centre = np.array([-0.15, 0.0, 0.625])
    result, record = recorded(*motion, Box((0.06, 0.15, 0.10)), centre,
                              stand=Stand((-0.15, 0.0), top=(0.04, 0.04)))
    assert result.reason == "not in the palms" and not result.success
    assert rise(record)[-1] > SETTINGS.min_lift  # raised and held: the old test called it lifted
    assert record.pair("box", "left arm")[-1] > 0 and record.pair("box", "right arm")[-1] > 0
    assert record.pair("box", "left hand").max() == 0 == record.pair("box", "right hand").max()


def test_compliant_wrists_give_under_the_squeeze_and_still_lift(motion, lifted):
    """The scripted grasp with the wrists as springs: lifted, the wrists turned by the
    squeeze (the stiffness rule's reference squeeze, at most, turns one by WRIST_DEFLECTION),
    the box held more softly than by rigid wrists."""
    physics = Physics(held_joints="compliant wrists")
    deflections = []
    result = run_trial(*motion, Box.of_width(0.16), CENTRE, stand=STAND,
                       settings=TrialSettings(physics=physics),
                       observer=lambda t, s: deflections.append(s.data.qpos[s.held_qpos]
                                                                - s.held_angles))
    assert result.success and result.reason == "lifted"
    assert result.mean_force <= WRIST_SQUEEZE
    turned = np.abs(deflections).max(axis=0)  # rad, per wrist joint
    assert (turned > np.deg2rad(0.2)).all() and turned.max() < WRIST_DEFLECTION
    rigid, _, _ = lifted
    assert result.mean_force < rigid.mean_force


def test_scene_does_not_depend_on_the_motion(lifted, tilted):
    (_, first_scene, first), (_, second_scene, second) = lifted, tilted
    np.testing.assert_array_equal(first_scene, second_scene)
    assert first.stand == second.stand == STAND
    np.testing.assert_array_equal(first.start, second.start)
    # The stand reaches from the floor to the box's bottom face, under the given position.
    stand_half, stand_pos = first_scene[:3], first_scene[3:6]
    np.testing.assert_allclose(stand_half, [0.03, 0.02, (CENTRE[2] - 0.05) / 2])
    np.testing.assert_allclose(stand_pos, [*STAND.position, (CENTRE[2] - 0.05) / 2])


def test_much_wider_box_is_knocked_off_and_the_trial_stops(motion, estimate):
    result = run_trial(*motion, Box.of_width(estimate.box_size + 0.10), estimate.box_centre)
    assert not result.success and result.reason == "knocked off"
    record = result.record
    assert record.stopped == "box on the floor"
    assert record.times[-1] < record.trajectory_end  # stopped early
    for loose in (replace(SETTINGS, min_lift=0.015, max_slip=0.015, max_tilt=0.4),):
        assert not judge(record, loose).success


@pytest.fixture(scope="module")
def untouched(motion, estimate):
    return recorded(*motion, Box.of_width(estimate.box_size - 0.06), estimate.box_centre)


def test_much_narrower_box_is_never_touched(untouched):
    result, record = untouched
    assert not result.success and result.reason == "no contact"
    assert result.max_force == 0 and abs(rise(record)).max() < 1e-3
    assert not result.hand_stand and not result.arm_stand


@pytest.mark.parametrize("part, flag", [("left hand", "hand_stand"), ("right arm", "arm_stand")])
def test_a_robot_touching_the_stand_under_the_box_is_named(untouched, part, flag):
    # The same record with the robot pressing on the stand for one sample while the box rests.
    _, record = untouched
    force = record.force.copy()
    force[len(force) // 2, FORCE_PAIRS.index(("stand", part))] = 3.0
    result = judge(replace(record, force=force))
    assert result.reason == "hit the stand" and getattr(result, flag)
    # Once the box has left the stand, touching the stand does not name the failure.
    off = force.copy()
    off[:, FORCE_PAIRS.index(("box", "stand"))] = 0.0
    result = judge(replace(record, force=off))
    assert result.reason == "no contact" and getattr(result, flag)


def test_same_trial_twice_gives_the_same_result(motion, lifted):
    again, record = recorded(*motion, Box.of_width(0.16), CENTRE, stand=STAND)
    first, _, first_record = lifted
    for name in ("success", "reason", "lift", "slip", "tilt", "max_force", "mean_force"):
        assert getattr(again, name) == getattr(first, name), name
    np.testing.assert_array_equal(record.box_position, first_record.box_position)
    np.testing.assert_array_equal(record.force, first_record.force)


def test_every_reason_is_defined():
    # Every outcome string the module can return is defined in REASONS, and nothing more.
    source = inspect.getsource(robot.grasp)
    returned = set(re.findall(r'reason = "([^"]+)"', source))
    returned |= set(re.findall(r'reason = "[^"]+" if .* else "([^"]+)"', source))
    returned |= set(re.findall(r'failure\("([^"]+)"\)', source))
    assert returned == set(REASONS) and len(REASONS) == 13
    assert all(isinstance(v, str) and v for v in REASONS.values())


def test_joint_beyond_its_limit_is_reported(body, motion, estimate):
    trajectory, times = motion
    bad = trajectory.copy()
    bad[100, 3] = body.upper[3] + np.deg2rad(5)  # l_elbow at frame 100
    with pytest.raises(JointLimitError) as err:
        run_trial(bad, times, Box.of_width(estimate.box_size), estimate.box_centre)
    (v,) = err.value.violations
    assert v.joint == "l_elbow" and v.time == times[100] and v.n_frames == 1
    assert v.amount == pytest.approx(np.deg2rad(5))
    assert "l_elbow exceeds its limit by 5.00 deg" in str(err.value)


def test_unstable_simulation_is_a_failure_not_a_crash(motion, estimate, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    wild = TrialSettings(physics=Physics(timestep=0.05, kp=1e6, integrator="euler",
                                         noslip_iterations=0))
    result = run_trial(*motion, Box.of_width(estimate.box_size), estimate.box_centre,
                       settings=wild)
    assert not result.success and result.reason == "unstable"
    assert result.record.stopped == "unstable"
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()  # MuJoCo's warning went to the trial


def test_a_warning_while_setting_up_a_trial_goes_to_the_trial(motion, tmp_path, monkeypatch):
    # mj_forward in GraspScene.reset warns, here of a non-finite control, at time 0.
    monkeypatch.chdir(tmp_path)
    scene = scene_for()
    reset = scene.reset

    def bad_reset(angles):
        reset(angles)
        scene.data.ctrl[0] = np.nan
        mujoco.mj_forward(scene.model, scene.data)

    monkeypatch.setattr(scene, "reset", bad_reset)
    with pytest.warns(RuntimeWarning, match="CTRL at ACTUATOR 0"):
        run_trial(*motion, Box.of_width(0.16), CENTRE, stand=STAND, scene=scene,
                  settings=TrialSettings(hold_time=0.1, min_hold=0.1))
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"size": (0.12, 0.0, 0.1)}, "width must be positive metres; got 0.0"),
        ({"size": (0.12, 0.16, -0.1)}, "height must be positive metres; got -0.1"),
        ({"size": (0.12, 0.16)}, "depth, width, height"),
        ({"mass": 0.0}, "mass must be positive kg; got 0.0"),
        ({"friction": -1.0}, "friction must be non-negative; got -1.0"),
        ({"friction": None}, "friction must be non-negative; got None"),
        ({"mass": "0.15"}, "mass must be positive kg; got '0.15'"),
        ({"mass": True}, "mass must be positive kg; got True"),
        ({"size": "abc"}, r"Box.size must be \(depth, width, height\); got 'abc'"),
        ({"size": None}, r"Box.size must be \(depth, width, height\); got None"),
    ],
)
def test_bad_box_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Box(**kwargs)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"top": (0.06, 0.0)}, "Stand.top must be 2 positive metres"),
        ({"top": (0.06,)}, "Stand.top must be 2 positive metres"),
        ({"position": (np.nan, 0.0)}, "Stand.position must be 2 finite metres"),
        ({"top": None}, r"Stand.top must be 2 positive metres \(depth, width\); got None"),
        ({"position": "ab"}, r"Stand.position must be 2 finite metres \(x, y\); got 'ab'"),
    ],
)
def test_bad_stand_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Stand(**kwargs)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"max_slip": -0.01}, "TrialSettings.max_slip must be a positive finite number; got -0.01"),
        ({"min_hold": float("nan")}, "TrialSettings.min_hold must be a positive"),
        ({"record_every": 2.5}, "record_every must be an integer >= 1; got 2.5"),
        ({"physics": "fast"}, "TrialSettings.physics must be a robot.scene.Physics"),
        ({"clip": "no"}, "TrialSettings.clip must be True or False; got 'no'"),
        ({"record_every": float("nan")}, "record_every must be an integer >= 1; got nan"),
        ({"record_every": float("inf")}, "record_every must be an integer >= 1; got inf"),
        ({"record_every": "20"}, "record_every must be an integer >= 1; got '20'"),
    ],
)
def test_bad_settings_are_named(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        TrialSettings(**kwargs)


def test_a_box_holds_plain_numbers():
    box = Box(mass=np.array(0.2), friction=np.float64(0.5))
    assert type(box.mass) is float and type(box.friction) is float
    assert hash(box) == hash(Box(mass=0.2, friction=0.5))


@pytest.mark.parametrize("scale, settings", [
    (1e3, SETTINGS),  # times in milliseconds
    (1e6, SETTINGS),
    (1.0, TrialSettings(record_every=10**9)),
    (1.0, TrialSettings(hold_time=1e9)),
    (1.0, TrialSettings(physics=Physics(timestep=1e-12))),
    (1.0, TrialSettings(physics=Physics(timestep=1e-300))),
])
def test_a_trial_too_long_to_simulate_is_named(motion, scale, settings):
    trajectory, times = motion
    with pytest.raises(ValueError, match=r"of trajectory plus hold_time .* s at timestep .* s "
                                         r"\(record_every \d+ steps\) takes .* steps, more "
                                         r"than MAX_STEPS = 100000"):
        run_trial(trajectory, times * scale, Box.of_width(0.16), CENTRE, stand=STAND,
                  settings=settings)


def test_max_steps_leaves_a_wide_margin_over_the_longest_motion(motion):
    demonstrations = Path(__file__).parents[2] / "data" / "demonstrations"
    longest = max([motion[1][-1], *(np.loadtxt(f, delimiter=",", skiprows=1, usecols=0)[-1]
                                    for f in demonstrations.glob("*_rep*.csv"))])
    # Its trial, with the hold, fits even at a 0.1 ms step (ten times finer than any variant's).
    assert (longest + SETTINGS.hold_time) / 0.0001 < robot.grasp.MAX_STEPS


@pytest.mark.parametrize("call, message", [
    (lambda rec: judge(rec, Physics()), "settings must be a robot.grasp.TrialSettings; "
                                        "got Physics"),
    (lambda rec: judge(rec, "x"), "settings must be a robot.grasp.TrialSettings; got str 'x'"),
    (lambda rec: judge(rec, {}), r"settings must be a robot.grasp.TrialSettings; got dict \{\}"),
    (lambda rec: judge(None), "record must be a robot.grasp.TrialRecord or TrialFeatures; "
                              "got NoneType None"),
    (lambda rec: judge(rec.times), "record must be a robot.grasp.TrialRecord or "
                                   "TrialFeatures; got ndarray"),
    (lambda rec: scene_for("x"), "physics must be a robot.scene.Physics; got str 'x'"),
])
def test_judge_and_scene_for_name_a_wrong_type(lifted, call, message):
    with pytest.raises(TypeError, match=message):
        call(lifted[0].record)


@pytest.mark.parametrize("kwargs, message", [
    ({"settings": 0}, "settings must be a robot.grasp.TrialSettings; got int 0"),
    ({"settings": ""}, "settings must be a robot.grasp.TrialSettings; got str ''"),
    ({"scene": "x"}, "scene must be a robot.scene.GraspScene; got str 'x'"),
    ({"stand": (-0.28, 0.0)}, r"stand must be a robot.grasp.Stand; got tuple \(-0.28, 0.0\)"),
])
def test_run_trial_names_an_argument_of_the_wrong_type(motion, kwargs, message):
    with pytest.raises(TypeError, match=message):
        run_trial(*motion, Box.of_width(0.16), CENTRE, **{"stand": STAND, **kwargs})


def test_bad_trial_input_is_named(motion):
    trajectory, times = motion
    box = Box.of_width(0.16)
    with pytest.raises(ValueError, match=r"\(T, 8\)"):
        run_trial(trajectory[:, :6], times, box, CENTRE)
    with pytest.raises(ValueError, match="a trajectory needs at least 2 frames; got 0"):
        run_trial(np.empty((0, 8)), np.empty(0), box, CENTRE)
    with pytest.raises(ValueError, match="a trajectory needs at least 2 frames; got 1"):
        run_trial(trajectory[:1], times[:1], box, CENTRE)
    nan = trajectory.copy()
    nan[4, 6] = np.nan
    with pytest.raises(ValueError, match="nan in column 'r_shoulder_yaw' at frame 4"):
        run_trial(nan, times, box, CENTRE)
    with pytest.raises(ValueError, match="out of reach"):
        run_trial(trajectory, times, box, [-1.0, 0.0, 0.65])
    with pytest.raises(ValueError, match="below the floor"):
        run_trial(trajectory, times, box, [-0.28, 0.0, 0.03])
    with pytest.raises(ValueError, match="box centre must be 3 finite"):
        run_trial(trajectory, times, box, [-0.28, np.nan, 0.65])
    with pytest.raises(TypeError, match="robot.grasp.Box"):
        run_trial(trajectory, times, (0.12, 0.16, 0.1), CENTRE)
    with pytest.raises(TypeError, match="must be a robot.grasp.TrialSettings; got Physics"):
        run_trial(trajectory, times, box, CENTRE, settings=Physics())
    with pytest.raises(ValueError, match="not above the stand's top"):
        run_trial(trajectory, times, box, CENTRE, stand=Stand((-0.20, 0.0)))
    with pytest.raises(ValueError, match="not narrower than the box"):
        run_trial(trajectory, times, Box.of_width(0.04), CENTRE, stand=STAND)


@pytest.mark.parametrize("centre", [[-1.0, 0.0, 0.65], [-0.28, 0.0, 0.03]])
def test_trial_names_an_unplaceable_box_out_of_reach(motion, centre):
    result = trial(*motion, Box.of_width(0.16), centre)
    assert not result.success and result.reason == "out of reach" and result.record is None


@pytest.mark.parametrize("centre, message", [
    ([np.nan, 0.0, 0.65], r"\[nan, 0.0, 0.65\]"), ([0.0, 0.0], r"\[0.0, 0.0\]"), ("x", "'x'"),
    (None, "None"),
])
def test_trial_raises_for_a_malformed_centre(motion, centre, message):
    with pytest.raises(ValueError, match="box centre must be 3 finite metres; got " + message):
        trial(*motion, Box.of_width(0.16), centre)


def test_trial_raises_for_a_box_that_is_not_a_box(motion):
    with pytest.raises(TypeError, match=r"box must be a robot.grasp.Box; got tuple \(0.12"):
        trial(*motion, (0.12, 0.16, 0.1), CENTRE)


@pytest.mark.parametrize("name", ["max_tilt", "max_turn"])
def test_a_tilt_limit_in_degrees_is_refused(name):
    with pytest.raises(ValueError, match=rf"{name} is radians, .* got 15.0: degrees\?"):
        TrialSettings(**{name: 15.0})


def test_an_unknown_test_is_refused():
    with pytest.raises(ValueError, match=r"test must be one of \('restated', 'absolute tilt'\); "
                                         r"got 'paper'"):
        TrialSettings(test="paper")


@pytest.mark.parametrize("bad", [float("nan"), -1.0, "1"])
def test_final_hold_names_a_bad_min_hold(motion, bad):
    record = simulate(*motion, Box.of_width(0.16), CENTRE, stand=STAND)
    with pytest.raises(ValueError, match=rf"min_hold .*got {re.escape(repr(bad))}"):
        final_hold(record, bad)


def test_an_observer_that_cannot_be_called_is_named(motion):
    with pytest.raises(TypeError, match="observer must be callable.*got 1"):
        run_trial(*motion, Box.of_width(0.16), CENTRE, stand=STAND, observer=1)
