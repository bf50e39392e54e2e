"""Positive controls of the grasp experiment: motions known to be good, in each scenario's scene.

Before a table of Huang 2013 can say anything about the Mimesis Model, the
instrument (scene, success test, physics) must pass motions known to be good.
Two controls per scenario, fixed before any result of them was seen:

- **scripted**: the scripted squeeze-and-lift (:func:`robot.scripted.scripted_grasp`,
  not a motion of the paper) at :data:`N_SCRIPTED` values evenly spread over the
  scenario's range, the span of its recordings' values;
- **recording**: every smooth (1 Hz) training recording of each primitive,
  replayed on the iCub on the box its own forward kinematics gives (its
  :func:`control_value`), in the scene.

Each control, per primitive, must lift at least :data:`GATE` of its trials
(:func:`gate`). Each is run in two scenes: the one the tables use
(:func:`replication.experiments.scenario_scene`) and the scene taken from the
iCub's own replay of the recordings (:func:`replay_scene`), and judged under
both success tests of :data:`robot.grasp.TESTS`, re-judged from the same
records.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from replication.compute import cached
from replication.experiments import (
    CACHE_DATA,
    CACHE_DEPENDS,
    SCENARIOS,
    STAND_FRACTION,
    TRIAL_SETTINGS,
    WIDTH_RANGE,
    ScenarioScene,
    fk_value,
    get_scenario,
    run_many,
    scenario_scene,
)
from robot.demonstrations import DATA_DIR, load_scenes, read_recording
from robot.estimate import estimate_grasp
from robot.grasp import TESTS, judge
from robot.icub import load_icub
from robot.scripted import scripted_grasp

#: Share of a control's trials, per primitive, that must lift (the issue's 90 %).
GATE = 0.9
#: Values of the scripted control per scenario.
N_SCRIPTED = 6
#: Approach height of the scripted control above the box centre, metres: the scripted
#: grasp's default 12 cm puts the palms out of the iCub's reach above the high box.
SCRIPTED_ABOVE = 0.06
#: The two scenes the controls are run in.
SCENES = ("tables", "replay")
#: Cut-off of the smooth recordings replayed, Hz.
SMOOTH_HZ = 1


def smooth_recordings(primitive, data_dir=None):
    """The smooth (1 Hz) training recordings of ``primitive``: ``[(trajectory (T, 8) rad,
    times (T,) s)]``, one per repetition."""
    data_dir = DATA_DIR if data_dir is None else data_dir
    repetitions = load_scenes(data_dir)["primitives"][primitive]["repetitions"]
    out = []
    for rep in repetitions:
        times, angles = read_recording(
            data_dir / f"{primitive}_rep{rep['repetition']}_lp{SMOOTH_HZ:02d}hz.csv")
        out.append((angles, times))
    return out


def squeeze_allowance(scenario) -> float:
    """Metres a box is wider than the palms' FK separation where the hands stop closing:
    twice the demonstrator's squeeze into each face (``squeeze_depth_m`` of
    ``scenes.json``, the same for both primitives). A position-controlled hand holds a
    box only when commanded inside it: the hands stop where the FK grasp instant is, so
    the box they squeeze is wider by the press into each face."""
    primitives = load_scenes()["primitives"]
    depths = {primitives[p]["squeeze_depth_m"] for p in scenario.primitives}
    if len(depths) != 1:
        raise ValueError(f"scenario {scenario.name!r}: its primitives squeeze by different "
                         f"depths {sorted(depths)} m")
    return 2 * depths.pop()


def replay_scene(scenario) -> ScenarioScene:
    """The scene taken from the iCub's own replay of the recordings, by a rule stated first.

    - **Box centre**: the mean palm midpoint at the FK grasp instant
      (:func:`robot.estimate.estimate_grasp`) over the smooth recordings of both
      primitives, on the robot's midplane (y = 0).
    - **Box width** (height scenario; the tested value in the size scenario): the mean
      palm separation there plus :func:`squeeze_allowance`.
    - **Depth and height**: the demonstrated boxes' own (mean of the two primitives),
      not scaled by body height: the same objects, grasped where the robot's palms meet.
      Their depth (15-17.5 cm) covers both primitives' grasp points, which lie up to
      10 cm apart along x (the demonstrator's trunk lean, ``torso_pitch_rad`` of
      ``scenes.json``).
    - **The stand** as in :func:`~replication.experiments.scenario_scene`.
    """
    body = load_icub()
    demonstrated = load_scenes()["primitives"]
    depth, _, height = np.mean([demonstrated[p]["box_size_m"] for p in scenario.primitives],
                               axis=0)
    estimates = [estimate_grasp(body, q, t) for p in scenario.primitives
                 for q, t in smooth_recordings(p)]
    centre = np.mean([e.box_centre for e in estimates], axis=0)
    centre[1] = 0.0
    base = scenario_scene(scenario, body)
    if scenario.quantity == "size":
        return replace(base, depth=float(depth), height=float(height), centre=centre,
                       stand_top=(float(STAND_FRACTION * depth),
                                  STAND_FRACTION * WIDTH_RANGE[0]))
    width = float(np.mean([e.box_size for e in estimates]) + squeeze_allowance(scenario))
    return replace(base, depth=float(depth), height=float(height), width=width, centre=centre,
                   stand_top=(float(STAND_FRACTION * depth), float(STAND_FRACTION * width)))


def control_value(scenario, scene_name, estimate) -> float:
    """The value (metres) a motion with this FK ``estimate`` is tried at in a control: its FK
    value, plus :func:`squeeze_allowance` for a width in the replay scene."""
    value = fk_value(scenario.quantity, estimate)
    if scenario.quantity == "size" and scene_name == "replay":
        value += squeeze_allowance(scenario)
    return value


def scene_of(scenario, scene_name) -> ScenarioScene:
    """One of :data:`SCENES` for ``scenario``; a ValueError naming an unknown scene."""
    if scene_name not in SCENES:
        raise ValueError(f"unknown control scene {scene_name!r}; choose one of {SCENES}")
    return scenario_scene(scenario) if scene_name == "tables" else replay_scene(scenario)


@dataclass(frozen=True)
class ControlTrial:
    """One control trial: ``control`` ("scripted" or "recording"), ``primitive`` (the
    recording's, or "scripted"), its ``value`` (metres) and the result under each test."""

    scenario: str
    scene: str
    control: str
    primitive: str
    value: float
    results: dict  #: test name -> TrialResult (without the record)


def control_jobs(scenario, scene: ScenarioScene, scene_name):
    """``(control, primitive, value, job)`` of every control trial of a scenario in ``scene``.

    Raises ``ValueError`` naming the control whose motion cannot be built (a scripted
    value out of the arms' reach).
    """
    body = load_icub()
    planned = []
    for primitive in scenario.primitives:
        for q, t in smooth_recordings(primitive):
            value = control_value(scenario, scene_name, estimate_grasp(body, q, t))
            planned.append(("recording", primitive, value, q, t))
    values = [v for *_, v, _, _ in planned]
    for value in np.linspace(min(values), max(values), N_SCRIPTED):
        box, centre = scene.placement(value)
        try:
            q, t = scripted_grasp(body, box.width, centre, above=SCRIPTED_ABOVE)
        except ValueError as error:
            raise ValueError(f"{scenario.name} scenario, {scene_name} scene: the scripted "
                             f"control at {value:.3f} m cannot be built: {error}") from error
        planned.append(("scripted", "scripted", float(value), q, t))
    jobs = []
    for control, primitive, value, q, t in planned:
        box, centre = scene.placement(value)
        jobs.append((control, primitive, float(value),
                     (q, t, box, centre, scene.stand(centre), TRIAL_SETTINGS)))
    return jobs


@cached(depends=CACHE_DEPENDS + ("replication.controls",), data=CACHE_DATA)
def controls(name) -> list[ControlTrial]:
    """Every control trial of scenario ``name`` in both :data:`SCENES`, judged under both
    tests (the records re-judged, then dropped)."""
    scenario = get_scenario(name)
    planned = []
    for scene_name in SCENES:
        planned += [(scene_name, *job) for job in
                    control_jobs(scenario, scene_of(scenario, scene_name), scene_name)]
    results = run_many([job for *_, job in planned], "controls")
    out = []
    for (scene_name, control, primitive, value, _), result in zip(planned, results,
                                                                  strict=True):
        judged = {test: replace(judge(result.record, replace(TRIAL_SETTINGS, test=test))
                                if result.record is not None else result, record=None)
                  for test in TESTS}
        out.append(ControlTrial(name, scene_name, control, primitive, value, judged))
    return out


def control_counts(trials, scene_name, test):
    """``{(control, primitive): (lifted, n)}`` of the trials in ``scene_name`` under ``test``."""
    counts: dict = {}
    for trial in trials:
        if trial.scene == scene_name:
            lifted, n = counts.get((trial.control, trial.primitive), (0, 0))
            counts[trial.control, trial.primitive] = (
                lifted + trial.results[test].success, n + 1)
    return counts


def gate(trials, scene_name, test) -> list[str]:
    """The controls that fail the gate in ``scene_name`` under ``test``: one sentence each
    naming the control, its primitive and its count; empty when all pass."""
    return [f"{control} control of {primitive}: {lifted} of {n} lifted (needs "
            f"{GATE:.0%})" for (control, primitive), (lifted, n)
            in control_counts(trials, scene_name, test).items() if lifted < GATE * n]


CONTROL_COLUMNS = ("scenario", "scene", "test", "control", "primitive", "value_cm", "outcome",
                   "reason", "lift_cm", "slip_cm", "rotation_deg", "abs_tilt_deg")


def _round(value, scale, decimals):
    return None if value is None or not np.isfinite(value) else round(float(value) * scale,
                                                                      decimals)


def control_rows(trials) -> list[dict]:
    """``controls.csv``: one row per control trial and test (:data:`CONTROL_COLUMNS`)."""
    return [{"scenario": t.scenario, "scene": t.scene, "test": test, "control": t.control,
             "primitive": t.primitive, "value_cm": round(t.value * 100, 1),
             "outcome": "lifted" if r.success else "failed", "reason": r.reason,
             "lift_cm": _round(r.lift, 100, 1), "slip_cm": _round(r.slip, 100, 2),
             "rotation_deg": _round(r.turn, 180 / np.pi, 1),
             "abs_tilt_deg": _round(r.tilt, 180 / np.pi, 1)}
            for t in trials for test, r in t.results.items()]


def gate_rows(trials) -> list[dict]:
    """The gate, per scenario, scene, test, control and primitive: lifted of n and pass."""
    rows = []
    for scene_name in SCENES:
        for test in TESTS:
            for (control, primitive), (lifted, n) in control_counts(trials, scene_name,
                                                                    test).items():
                rows.append({"scenario": trials[0].scenario, "scene": scene_name,
                             "test": test, "control": control, "primitive": primitive,
                             "lifted": lifted, "trials": n, "passes": lifted >= GATE * n})
    return rows


def all_controls():
    """:func:`controls` of every scenario, in :data:`~replication.experiments.SCENARIOS`
    order."""
    return {name: controls(name) for name in SCENARIOS}
