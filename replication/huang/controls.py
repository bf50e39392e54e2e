"""Positive controls of the grasp experiment: motions known to be good, in each scenario's scene.

Before a table of Huang 2013 can say anything about the Mimesis Model, the
instrument (scene, success test, physics) must pass motions known to be good.
Two controls per scenario, fixed before any result of them was seen:

- **scripted**: the scripted squeeze-and-lift (:func:`robot.scripted.scripted_grasp`,
  not a motion of the paper) at :data:`N_SCRIPTED` values evenly spread over the
  span of the scenario's recordings' values;
- **recording**: every smooth (1 Hz) training recording of each primitive,
  replayed on the iCub on the box its own forward kinematics gives (its
  :func:`control_value`), in the scene.

Each control, per primitive, must lift at least :data:`GATE` of its trials
(:func:`gate`). The controls run in every candidate scene of :data:`SCENE_RULES`
(the tables' scene first, then the scenes taken from the iCub's own replay of
the recordings, in the order of preference stated here before any control ran),
under the nominal physics and with compliant wrists (:data:`PHYSICS`), and are
judged under both success tests of :data:`robot.grasp.TESTS`, re-judged from the
same records.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from replication.huang.experiment import CACHE_DATA, CACHE_DEPENDS, fk_value, run_many
from replication.huang.scenarios import (
    STAND_FRACTION,
    TRIAL_SETTINGS,
    WIDTH_RANGE,
    ScenarioScene,
    get_scenario,
    scenario_scene,
)
from replication.pipeline.cache import cached
from robot.demonstrations import DATA_DIR, load_scenes, read_recording
from robot.estimate import estimate_grasp
from robot.grasp import TESTS, judge
from robot.icub import load_icub
from robot.scene import Physics
from robot.scripted import scripted_grasp

#: Share of a control's trials, per primitive, that must lift (the issue's 90 %).
GATE = 0.9
#: Values of the scripted control per scenario.
N_SCRIPTED = 6
#: Approach height of the scripted control above the box centre, metres: the scripted
#: grasp's default 12 cm puts the palms out of the iCub's reach above the high box.
SCRIPTED_ABOVE = 0.06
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


@dataclass(frozen=True)
class SceneRule:
    """A rule for a scenario's scene: the tables'
    (:func:`~replication.huang.scenarios.scenario_scene`) or one taken from the replay
    (:func:`replay_scene`) with the box's depth and height
    ``dims`` ("demonstrated": the human boxes' own; "scaled": scaled by body height, as the
    tables' scene) and the ``squeeze`` allowance on the width or not."""

    name: str
    replay: bool = True
    dims: str = "demonstrated"
    squeeze: bool = False

    def __post_init__(self):
        if self.dims not in DIMS:
            raise ValueError(f"SceneRule {self.name!r}: dims must be one of {DIMS}; "
                             f"got {self.dims!r}")
        for field_name in ("replay", "squeeze"):
            if not isinstance(getattr(self, field_name), bool):
                raise ValueError(f"SceneRule {self.name!r}: {field_name} must be True or "
                                 f"False; got {getattr(self, field_name)!r}")


#: The box's depth and height in a replay scene: the demonstrated boxes' own, or the tables'
#: scaled by body height.
DIMS = ("demonstrated", "scaled")


#: The candidate scenes, in the order of preference stated before any control ran: the
#: tables' scene, then the issue's rule taken literally (the replay's palm separation
#: and midpoint, the demonstrated boxes' depth and height), then with the squeeze
#: allowance, then with the tables' scaled depth and height.
SCENE_RULES = (
    SceneRule("tables", replay=False),
    SceneRule("replay"),
    SceneRule("replay + squeeze", squeeze=True),
    SceneRule("replay + squeeze, scaled box", dims="scaled", squeeze=True),
)
#: The physics the controls run under: the nominal and the compliant wrists of the
#: paper's robot (:class:`robot.scene.Physics`, ``held_joints="compliant wrists"``).
PHYSICS = {"nominal": Physics(), "compliant wrists": Physics(held_joints="compliant wrists")}


def get_rule(name) -> SceneRule:
    """The scene rule called ``name``, or a ValueError naming it."""
    rules = {rule.name: rule for rule in SCENE_RULES}
    if name not in rules:
        raise ValueError(f"unknown scene rule {name!r}; choose one of {sorted(rules)}")
    return rules[name]


def replay_scene(scenario, rule: SceneRule) -> ScenarioScene:
    """The scene taken from the iCub's own replay of the recordings by ``rule``.

    - **Box centre**: the mean palm midpoint at the FK grasp instant
      (:func:`robot.estimate.estimate_grasp`) over the smooth recordings of both
      primitives, on the robot's midplane (y = 0).
    - **Box width** (height scenario; the tested value in the size scenario): the mean
      palm separation there, plus :func:`squeeze_allowance` if ``rule.squeeze``.
    - **Depth and height**: the demonstrated boxes' own (mean of the two primitives), not
      scaled by body height, for ``rule.dims == "demonstrated"``: the same objects,
      grasped where the robot's palms meet. Their depth (15-17.5 cm) covers both
      primitives' grasp points, up to 10 cm apart along x (the demonstrator's trunk lean,
      ``torso_pitch_rad`` of ``scenes.json``). ``"scaled"`` keeps the tables' scaled ones.
    - **The stand** as in :func:`~replication.huang.scenarios.scenario_scene`.
    """
    body = load_icub()
    base = scenario_scene(scenario, body)
    depth, height = base.depth, base.height
    if rule.dims == "demonstrated":
        demonstrated = load_scenes()["primitives"]
        depth, _, height = (float(v) for v in np.mean(
            [demonstrated[p]["box_size_m"] for p in scenario.primitives], axis=0))
    estimates = [estimate_grasp(body, q, t) for p in scenario.primitives
                 for q, t in smooth_recordings(p)]
    centre = np.mean([e.box_centre for e in estimates], axis=0)
    centre[1] = 0.0
    if scenario.quantity == "size":
        return replace(base, depth=depth, height=height, centre=centre,
                       stand_top=(STAND_FRACTION * depth, STAND_FRACTION * WIDTH_RANGE[0]))
    width = float(np.mean([e.box_size for e in estimates])
                  + (squeeze_allowance(scenario) if rule.squeeze else 0.0))
    return replace(base, depth=depth, height=height, width=width, centre=centre,
                   stand_top=(STAND_FRACTION * depth, STAND_FRACTION * width))


def control_value(scenario, rule: SceneRule, estimate) -> float:
    """The value (metres) a motion with this FK ``estimate`` is tried at in a control: its FK
    value, plus :func:`squeeze_allowance` for a width under a rule with ``squeeze``."""
    value = fk_value(scenario.quantity, estimate)
    if scenario.quantity == "size" and rule.squeeze:
        value += squeeze_allowance(scenario)
    return value


def scene_of(scenario, rule: SceneRule) -> ScenarioScene:
    """The scene of ``scenario`` by ``rule``."""
    return replay_scene(scenario, rule) if rule.replay else scenario_scene(scenario)


@dataclass(frozen=True)
class ControlTrial:
    """One control trial: ``control`` ("scripted" or "recording") of ``primitive`` (the
    recording's, or "scripted") at ``value`` metres, in the scene of rule ``scene`` under
    ``physics``, with its result under each test (records dropped)."""

    scenario: str
    scene: str
    physics: str
    control: str
    primitive: str
    value: float
    results: dict  #: test name -> TrialResult


def control_jobs(scenario, rule: SceneRule, physics: Physics):
    """``(control, primitive, value, job)`` of every control trial of a scenario in the
    scene of ``rule``, under ``physics``.

    Raises ``ValueError`` naming the scenario, scene and value of a scripted control that
    cannot be built (out of the arms' reach).
    """
    body = load_icub()
    scene = scene_of(scenario, rule)
    settings = replace(TRIAL_SETTINGS, physics=physics)
    planned = [("recording", primitive,
                control_value(scenario, rule, estimate_grasp(body, q, t)), q, t)
               for primitive in scenario.primitives for q, t in smooth_recordings(primitive)]
    values = [value for _, _, value, _, _ in planned]
    for value in np.linspace(min(values), max(values), N_SCRIPTED):
        box, centre = scene.placement(value)
        try:
            q, t = scripted_grasp(body, box.width, centre, above=SCRIPTED_ABOVE)
        except ValueError as error:
            raise ValueError(f"{scenario.name} scenario, scene {rule.name!r}: the scripted "
                             f"control at {value:.3f} m cannot be built: {error}") from error
        planned.append(("scripted", "scripted", float(value), q, t))
    jobs = []
    for control, primitive, value, q, t in planned:
        box, centre = scene.placement(value)
        jobs.append((control, primitive, float(value),
                     (q, t, box, centre, scene.stand(centre), settings)))
    return jobs


@cached(depends=CACHE_DEPENDS + ("replication.huang.controls",), data=CACHE_DATA)
def controls(name, rules=SCENE_RULES, physics=tuple(PHYSICS)) -> list[ControlTrial]:
    """Every control trial of scenario ``name`` in the scene of each of ``rules`` under each
    of ``physics`` (names of :data:`PHYSICS`), judged under every test of
    :data:`~robot.grasp.TESTS` from the same record."""
    scenario = get_scenario(name)
    planned = [(rule.name, physics_name, *job) for rule in rules for physics_name in physics
               for job in control_jobs(scenario, rule, PHYSICS[physics_name])]
    results = run_many([job for *_, job in planned], "controls")
    out = []
    for (rule, physics_name, control, primitive, value, job), result in zip(
            planned, results, strict=True):
        judged = {test: replace(judge(result.record, replace(job[5], test=test))
                                if result.record is not None else result, record=None)
                  for test in TESTS}
        out.append(ControlTrial(name, rule, physics_name, control, primitive, value, judged))
    return out


def control_counts(trials, scene, physics, test) -> dict:
    """``{(control, primitive): (lifted, n)}`` of the trials in ``scene`` (a rule's name)
    under ``physics`` and ``test``."""
    counts: dict = {}
    for trial in trials:
        if trial.scene == scene and trial.physics == physics:
            lifted, n = counts.get((trial.control, trial.primitive), (0, 0))
            counts[trial.control, trial.primitive] = (
                lifted + trial.results[test].success, n + 1)
    return counts


def gate(trials, scene="tables", physics="nominal", test=TRIAL_SETTINGS.test) -> list[str]:
    """The controls that fail the gate (:data:`GATE`): one sentence each naming the control,
    its primitive and its count; empty when every control passes."""
    counts = control_counts(trials, scene, physics, test)
    if not counts:
        raise ValueError(f"no control trials in scene {scene!r} under physics {physics!r}")
    return [f"{control_name(control, primitive)}: {lifted} of {n} lifted (needs {GATE:.0%})"
            for (control, primitive), (lifted, n) in counts.items() if not passes(lifted, n)]


class ControlsFailed(RuntimeError):
    """The positive controls of a scenario fail the gate in the tables' scene: its tables
    would measure the instrument, not the method. ``failures``: ``{scenario: [sentence
    of :func:`gate`, ...]}``."""

    def __init__(self, failures: dict[str, list[str]]):
        self.failures = failures
        super().__init__(
            "the positive controls fail in the tables' scene, so no table is computed: "
            + "; ".join(f"{name} scenario: " + ", ".join(failed)
                        for name, failed in failures.items())
            + " (chapter 1; --ungated computes the tables anyway, marked as measuring the "
            "instrument)")


def gate_failures(trials_by_scenario, test=TRIAL_SETTINGS.test) -> dict[str, list[str]]:
    """``{scenario: failing controls}`` (:func:`gate`, the tables' scene, nominal physics,
    ``test``) of every scenario of ``trials_by_scenario`` whose controls fail."""
    failures = {name: gate(trials, "tables", "nominal", test)
                for name, trials in trials_by_scenario.items()}
    return {name: failed for name, failed in failures.items() if failed}


def gate_report(trials_by_scenario, ungated, test=TRIAL_SETTINGS.test) -> str:
    """``gate.txt`` of a results set: the gate's verdict per scenario, and whether the tables
    beside it were computed although it failed (``ungated``)."""
    failures = gate_failures(trials_by_scenario, test)
    lines = [f"Positive controls in the tables' scene, nominal physics, {test} test "
             f"(each control and primitive must lift {GATE:.0%}; chapter 1):"]
    for name in trials_by_scenario:
        lines.append(f"- {name}: " + ("fails: " + "; ".join(failures[name])
                                      if name in failures else "passes"))
    if failures:
        lines.append("The tables of a failing scenario measure the instrument, not the method: "
                     + ("they were computed anyway (--ungated)." if ungated else
                        "they were not computed."))
    return "\n".join(lines) + "\n"


def gated(trials, what: str, markdown: str, test=TRIAL_SETTINGS.test) -> str:
    """A chapter's ``markdown`` (a table of ``what``, e.g. "Table I") in the place the gate
    gives it: as it is when the scenario's controls pass; otherwise folded away under a
    title that says it measures the uncalibrated instrument, the failed controls shown in
    its place (a MyST dropdown, closed)."""
    failed = gate(trials, "tables", "nominal", test)
    if not failed:
        return markdown
    return (f"The positive controls fail in this scene ({'; '.join(failed)}), so {what} "
            "is not a result about the method.\n\n"
            f"```{{dropdown}} {what}, computed anyway: what the uncalibrated instrument "
            f"measures\n{markdown}\n```")


def passes(lifted, n) -> bool:
    """The gate's rule for one control and primitive: at least :data:`GATE` of ``n`` lifted."""
    return lifted >= GATE * n


def combinations(trials):
    """``(scene, physics, test, counts)`` for every scene, physics and test of ``trials``, in
    their order, with :func:`control_counts` of each."""
    for scene in dict.fromkeys(t.scene for t in trials):
        for physics in dict.fromkeys(t.physics for t in trials):
            for test in TESTS:
                yield scene, physics, test, control_counts(trials, scene, physics, test)


def control_name(control, primitive) -> str:
    """How the book names a control: "the scripted grasp" or "the recordings of big_box"."""
    return "the scripted grasp" if control == "scripted" else f"the recordings of {primitive}"


CONTROL_COLUMNS = ("scenario", "scene", "physics", "test", "control", "primitive", "value_cm",
                   "outcome", "reason", "lift_cm", "slip_cm", "rotation_deg", "abs_tilt_deg")


def _round(value, scale, decimals):
    return None if not np.isfinite(value) else round(float(value) * scale, decimals)


def control_rows(trials) -> list[dict]:
    """``controls.csv``: one row per control trial and test (:data:`CONTROL_COLUMNS`)."""
    return [{"scenario": t.scenario, "scene": t.scene, "physics": t.physics, "test": test,
             "control": t.control, "primitive": t.primitive, "value_cm": round(t.value * 100, 1),
             "outcome": "lifted" if r.success else "failed", "reason": r.reason,
             "lift_cm": _round(r.lift, 100, 1), "slip_cm": _round(r.slip, 100, 2),
             "rotation_deg": _round(r.turn, 180 / np.pi, 1),
             "abs_tilt_deg": _round(r.tilt, 180 / np.pi, 1)}
            for t in trials for test, r in t.results.items()]


def gate_rows(trials) -> list[dict]:
    """``controls_gate.csv``: per scene, physics, test, control and primitive, the trials
    lifted of those run and whether that passes :data:`GATE`."""
    return [{"scenario": trials[0].scenario, "scene": scene, "physics": physics, "test": test,
             "control": control, "primitive": primitive, "lifted": lifted, "trials": n,
             "passes": passes(lifted, n)}
            for scene, physics, test, counts in combinations(trials)
            for (control, primitive), (lifted, n) in counts.items()]


def first_passing(trials, test="restated", physics="nominal") -> str | None:
    """The first scene rule of :data:`SCENE_RULES`, in their stated order, whose controls
    all pass under ``test`` and ``physics``; None if none does."""
    for rule in SCENE_RULES:
        if any(t.scene == rule.name for t in trials) and not gate(trials, rule.name,
                                                                  physics, test):
            return rule.name
    return None


def calibration_rows(trials) -> list[dict]:
    """One row per scene rule, physics and test of a scenario's controls: each control's
    count ("small_box 3/5") and whether all pass the gate."""
    return [{"scenario": trials[0].scenario, "scene": scene, "physics": physics, "test": test,
             **{primitive: f"{lifted}/{n}" for (_, primitive), (lifted, n) in counts.items()},
             "gate": "passes" if all(passes(*c) for c in counts.values()) else "fails"}
            for scene, physics, test, counts in combinations(trials)]


def gate_text(trials, test=TRIAL_SETTINGS.test) -> str:
    """The sentence a chapter opens its tables with: whether the instrument the tables use
    (the tables' scene, nominal physics, ``test``) passes its positive controls."""
    failed = gate(trials, "tables", "nominal", test)
    name = trials[0].scenario
    if not failed:
        return (f"The positive controls of the {name} scenario pass in the tables' scene under "
                f"the {test} test: the tables below test the method.")
    return (f"**The instrument is not calibrated.** In the tables' scene, under the {test} "
            f"test these tables use, the positive controls of the {name} scenario fail: "
            + "; ".join(failed) + ". The tables below measure the instrument, not the method, so "
            "each is folded away in its place (open it to see it); chapter 8 judges none of "
            "the paper's claims from them.")


def controls_text(trials_by_scenario) -> str:
    """The book's paragraph on the controls of every scenario: what passes where, computed."""
    sentences = []
    for name, trials in trials_by_scenario.items():
        rows = calibration_rows(trials)
        passing = [(r["scene"], r["physics"], r["test"]) for r in rows if r["gate"] == "passes"]
        verdicts = {test: "pass" if not gate(trials, "tables", "nominal", test) else "fail"
                    for test in TESTS}
        sentence = f"{name.capitalize()} scenario: in the tables' scene the controls "
        sentence += (f"{verdicts[TESTS[0]]} under both tests" if len(set(verdicts.values())) == 1
                     else " and ".join(f"{v} under the {test} test"
                                       for test, v in verdicts.items()))
        sentence += (f"; {len(passing)} of {len(rows)} combinations of "
                     "scene, physics and test pass every control"
                     + (": " + ", ".join(f"{s} / {p} / {t}" for s, p, t in passing)
                        if passing else "") + ".")
        sentences.append(sentence)
    return " ".join(sentences)
