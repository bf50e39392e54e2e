"""Collision filtering (robot.scene.filter_collisions): the intended pairs, and nothing changed.

The check over every trial of the book is ``bench/collision_filter.py``; these are
known-answer cases.
"""

import dataclasses
from dataclasses import replace

import mujoco
import numpy as np
import pytest

from robot.demonstrations import DATA_DIR, read_recording
from robot.estimate import estimate_grasp
from robot.grasp import Box, Stand, TrialSettings, run_trial, scene_for
from robot.icub import load_icub
from robot.scene import GraspScene, Physics, add_environment, robot_spec
from robot.scripted import scripted_grasp

CENTRE = np.array([-0.28, 0.0, 0.65])
SERVO = Physics(held_joints="servo")

#: The robot geoms (mesh names) of the forearm-and-hand subtrees, one side (l_ or r_).
FOREARM = ("elbow_prosup", "forearm", "wrist_pitch", "hand")
#: The robot geoms of every link, one side, without the forearm and hand.
REST_OF_ARM = ("shoulder_1", "shoulder_2", "upper_arm", "elbow")
LEG = ("hip_1", "hip_2", "upper_thigh", "thigh", "shank", "ankle", "foot")
TRUNK = ("root_link", "lap_belt_1", "lap_belt_2", "chest_bb", "neck_1", "neck_2", "head")


def mesh(part):
    return f"sim_sea_2-5_{part}_prt-binary"


def names(model):
    """Each geom's name, or its mesh's name; the feet's sole boxes are ``sole``."""
    out = []
    for g in range(model.ngeom):
        if model.geom(g).name:
            out.append(model.geom(g).name)
        elif model.geom_dataid[g] >= 0:
            out.append(model.mesh(model.geom_dataid[g]).name)
        else:
            out.append(f"{model.body(model.geom_bodyid[g]).name} sole")
    return out


def partners(model, name):
    """The names of every geom whose contype/conaffinity bits let it collide with ``name``."""
    label = names(model)
    a = label.index(name)
    ct, ca = model.geom_contype, model.geom_conaffinity
    return {label[b] for b in range(model.ngeom)
            if b != a and (ct[a] & ca[b] or ct[b] & ca[a])}


@pytest.fixture(scope="module")
def filtered():
    return GraspScene(physics=SERVO)  # every link a body of its own: the soles are named


@pytest.fixture(scope="module")
def unfiltered():
    return GraspScene(physics=SERVO, collisions="all")


def robot_geoms(model):
    return set(names(model)) - {"box", "stand", "floor"}


def test_filtered_scene_collides_exactly_the_intended_pairs(filtered):
    m = filtered.model
    forearms = {mesh(f"{s}_{p}") for s in "lr" for p in FOREARM if p != "hand"} | {
        "l_hand", "r_hand"}
    soles = {"l_ankle_2 sole", "r_ankle_2 sole"}
    feet = {mesh("l_foot"), mesh("r_foot")} | soles
    everything = {mesh(f"{s}_{p}") for s in "lr" for p in (*REST_OF_ARM, *LEG)} | {
        mesh(p) for p in TRUNK} | forearms | soles
    assert robot_geoms(m) == everything  # the lists above name every robot geom
    assert partners(m, "box") == everything | {"stand", "floor"}
    assert partners(m, "stand") == forearms | {"box"}
    assert partners(m, "floor") == feet | {"box"}
    for name in everything - forearms - feet:
        assert partners(m, name) == {"box"}, name
    for name in forearms:
        assert partners(m, name) == {"box", "stand"}, name


def test_unfiltered_scene_is_the_original(unfiltered):
    m = unfiltered.model
    robot = robot_geoms(m)
    assert partners(m, "box") == robot | {"stand", "floor"}
    assert partners(m, "stand") == robot | {"box", "floor"}  # floor: same body, never tested
    for name in robot:
        assert partners(m, name) == {"box", "stand", "floor"}, name


def test_filtering_changes_only_the_contact_bits(filtered, unfiltered):
    a, b = filtered.model, unfiltered.model
    changed = []
    for field in dir(a):
        x, y = getattr(a, field), getattr(b, field)
        if isinstance(x, np.ndarray) and not np.array_equal(x, y):
            changed.append(field)
    # body_*: the union of each body's geom bits, which MuJoCo's broad phase tests first
    assert sorted(changed) == ["body_conaffinity", "body_contype", "geom_conaffinity",
                               "geom_contype"]


def contact_pairs(scene):
    d, label = scene.data, names(scene.model)
    return {frozenset((label[g1], label[g2])) for g1, g2 in d.contact.geom[:d.ncon]}


@pytest.mark.parametrize(("moved", "onto"), [("stand", mesh("l_upper_arm")),
                                              ("stand", mesh("chest_bb")),
                                              ("floor", "l_hand")])
def test_an_excluded_pair_makes_no_contact(filtered, unfiltered, moved, onto):
    pairs = {}
    for scene in (filtered, unfiltered):
        m, d = scene.model, scene.data
        g, target = names(m).index(moved), names(m).index(onto)
        scene.reset(np.zeros(8))
        saved = m.geom_pos[g].copy()
        m.geom_pos[g] = d.geom_xpos[target]  # the stand or the floor through that geom
        try:
            mujoco.mj_setConst(m, d)  # refits the world body's bounding volumes
            mujoco.mj_forward(m, d)
            pairs[scene.collisions] = contact_pairs(scene)
        finally:
            m.geom_pos[g] = saved
            mujoco.mj_setConst(m, d)
    assert frozenset((moved, onto)) in pairs["all"]  # they do overlap
    assert frozenset((moved, onto)) not in pairs["filtered"]


def leaves(obj, prefix=""):
    """Every leaf of a result as ``{name: bytes}``: arrays and floats bit for bit."""
    if dataclasses.is_dataclass(obj):
        out = {}
        for f in dataclasses.fields(obj):
            out.update(leaves(getattr(obj, f.name), f"{prefix}{f.name}."))
        return out
    if isinstance(obj, np.ndarray):
        return {prefix: (obj.dtype.str, obj.shape, obj.tobytes())}
    if isinstance(obj, float):
        return {prefix: np.float64(obj).tobytes()}
    return {prefix: repr(obj)}


def both(trajectory, times, box, centre, physics=None):
    settings = TrialSettings(physics=physics or Physics())
    return [run_trial(trajectory, times, box, centre, stand=Stand.under(centre),
                      settings=settings, scene=scene_for(settings.physics, collisions=c))
            for c in ("filtered", "all")]


def assert_bit_identical(results):
    a, b = (leaves(r) for r in results)
    assert a.keys() == b.keys()
    assert [k for k in a if a[k] != b[k]] == []


@pytest.mark.parametrize("physics", [None, SERVO, Physics(held_joints="compliant wrists")])
def test_scripted_grasp_is_bit_identical(physics):
    motion = scripted_grasp(load_icub(), 0.16, CENTRE, lift=0.10)
    results = both(*motion, Box.of_width(0.16), CENTRE, physics)
    assert results[0].success and results[0].record.force[:, 0].any()  # lifted in the palms
    assert_bit_identical(results)


def test_a_recording_is_bit_identical():
    times, angles = read_recording(DATA_DIR / "big_box_rep1_lp01hz.csv")
    estimate = estimate_grasp(load_icub(), angles, times)
    results = both(angles, times, Box.of_width(estimate.box_size), estimate.box_centre)
    assert results[0].record.force[:, :2].any()  # the palms touch the box
    assert_bit_identical(results)


def test_a_result_differing_in_one_bit_is_caught():
    motion = scripted_grasp(load_icub(), 0.16, CENTRE, lift=0.10)
    result = both(*motion, Box.of_width(0.16), CENTRE)[0]
    force = result.record.force.copy()
    force[-1, 0] = np.nextafter(force[-1, 0], np.inf)
    with pytest.raises(AssertionError):
        assert_bit_identical([result, replace(result, record=replace(result.record,
                                                                     force=force))])


@pytest.mark.parametrize("build", [lambda c: GraspScene(collisions=c),
                                   lambda c: add_environment(robot_spec(), collisions=c)])
def test_an_unknown_collision_rule_is_named(build):
    with pytest.raises(ValueError, match="'none'"):
        build("none")
