"""Instructing the iCub in words until it lifts the box (Huang 2013 Sec. I and IV, in MuJoCo).

The paper's example: from the "grasp low box" motion, "not high enough, go
higher to grasp" should give a motion closer to "grasp high box". Here each
scenario's proto symbols carry their effect labels (:data:`LABELS`) and the
effect model learned from its training mixtures (Table I or III), forming a
:class:`mimesis.instruction.LabelledSpace`; a session starts from one
demonstrated primitive with a box it misses, and a scripted person
(:func:`person`) watches each failed attempt and says what a person would,
until the box is lifted or :data:`MAX_ATTEMPTS` attempts have been made.

Fixed before any session was run:

- the boxes: the width session's box is the one the "grasp big box" motion
  lifts in Table I (its confirmed width at its FK centre), and the session
  starts from "grasp small box". The height session starts from "grasp low
  box"; its box is at the height the "grasp high box" motion lifts in Table III,
  at that motion's FK position, and as wide as every Table III mixture that held
  a box could hold (the middle of the intersection of their confirmed widths):
  the session is about height, so the width should not decide it. (A first run
  used the high-box motion's own confirmed width, 10.75 cm, which only that
  motion holds; the loop then went back and forth at the right height without a
  lift. The chapter shows that run too.) The box stays where it is for every
  attempt.
- the person: after a failure they look at where the hands closed (the FK grasp
  instant, :mod:`robot.estimate`) against the box: for height, the box centre
  minus the palm midpoint's height; for width, the box width minus the palm
  separation. They name the direction of that gap and the step nearest to its
  size (:data:`mimesis.instruction.STEPS`: "a bit" below 3.5 cm, plain up to
  7.5 cm, "much" beyond: halfway between the stated steps), in the phrases of
  :data:`PHRASES`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mimesis import EffectModel, LabelledSpace
from mimesis.instruction import STEPS, InstructionError
from replication import four_way
from replication.experiments import (
    SCENARIOS,
    TRIAL_SETTINGS,
    Motion,
    Scenario,
    TrainingRow,
    generate_motion,
    measured,
    run_training,
    train_models,
)
from replication.reproduce import RESULTS_DIR
from replication.results import write_csv
from robot.confirmation import _trial, trial_pool
from robot.estimate import GraspEstimate, estimate_grasp
from robot.grasp import Box, TrialResult
from robot.icub import load_icub

#: Effect label of each proto symbol (Huang Sec. I: "grasp low box", "grasp high box").
LABELS = {"small_box": "small", "big_box": "big", "low_box": "low", "high_box": "high"}
#: Effect of each scenario, as named by the instruction grammar.
EFFECTS = {"size": "width", "height": "height"}
#: What the scripted person says, by effect, direction and degree.
PHRASES = {
    ("height", 1): {"a bit": "a bit higher", "": "not high enough, go higher to grasp",
                    "much": "much higher"},
    ("height", -1): {"a bit": "a bit lower", "": "too high, go lower", "much": "much lower"},
    ("width", 1): {"a bit": "a bit wider", "": "bigger box", "much": "much wider"},
    ("width", -1): {"a bit": "a bit smaller", "": "smaller", "much": "much smaller"},
}
#: Attempts after which a session gives up.
MAX_ATTEMPTS = 8
#: The sessions: (scenario name, primitive started from, primitive whose training box is used).
SESSIONS = {"height": ("height", "low_box", "high_box"), "width": ("size", "small_box", "big_box")}


def labelled_space(scenario: Scenario, training, models, regressor="linear") -> LabelledSpace:
    """The scenario's proto symbols with their labels and an effect model of its training rows.

    Rows whose motion held nothing in MuJoCo are left out, as in
    :func:`replication.experiments.fit_effect`.
    """
    grasped = [r for r in training if measured(r) is not None]
    effect = EffectModel(regressor).fit(np.array([r.motion.coefficients for r in grasped]),
                                        np.array([measured(r) for r in grasped]))
    names = list(scenario.primitives)
    return LabelledSpace(names, {n: LABELS[n] for n in names}, effect,
                         [EFFECTS[scenario.quantity]],
                         durations=np.stack([models[n].durations_ for n in names]))


def common_width(training) -> float:
    """The middle of the widths (metres) every training row that held a box could hold."""
    intervals = [r.size.interval for r in training if measured(r) is not None]
    low, high = max(i[0] for i in intervals), min(i[1] for i in intervals)
    if low > high:
        raise ValueError(f"no box width is held by every training mixture: the confirmed "
                         f"widths {intervals} m do not overlap")
    return (low + high) / 2


def session_box(scenario: Scenario, row: TrainingRow, training, own_width=False):
    """The session's ``(box, centre)`` from the training ``row`` whose box it is (module
    docstring); ``own_width`` gives the height session that row's own confirmed width."""
    centre = np.array(row.estimate.box_centre, dtype=float)
    width = row.size.reported
    if scenario.quantity == "height":
        centre[2] = row.height.reported
        width = width if own_width else common_width(training)
    return Box.of_width(width), centre


def gap(effect: str, estimate: GraspEstimate, box: Box, centre) -> float:
    """What the person sees, metres: the box's height (or width) minus the hands' at the grasp."""
    if effect == "height":
        return float(centre[2] - estimate.box_height)
    return float(box.width - estimate.box_size)


def person(effect: str, seen_gap: float) -> str:
    """The scripted person's instruction for a failed attempt that missed by ``seen_gap`` metres."""
    size = abs(seen_gap)
    halfway = ((STEPS["a bit"] + STEPS[""]) / 2, (STEPS[""] + STEPS["much"]) / 2)
    degree = "a bit" if size < halfway[0] else ("" if size < halfway[1] else "much")
    return PHRASES[effect, 1 if seen_gap >= 0 else -1][degree]


@dataclass(frozen=True)
class Attempt:
    """One attempt of a session: the instruction that led to it (``"start"`` for the first),
    the mixture, the motion, where its hands closed, what the person saw and the trial."""

    session: str
    attempt: int
    instruction: str
    coefficients: np.ndarray
    predicted: float
    motion: Motion
    estimate: GraspEstimate
    gap: float
    trial: TrialResult
    note: str = ""  #: a refused instruction's reason, if any


def run_session(name, space: LabelledSpace, scenario: Scenario, models, body, box: Box, centre,
                start, max_attempts=MAX_ATTEMPTS):
    """Attempts from the primitive ``start`` until the box is lifted (or ``max_attempts``).

    A refused instruction (:class:`~mimesis.instruction.InstructionError`) ends
    the session with its reason in the last attempt's ``note``; nothing raises.
    """
    effect = EFFECTS[scenario.quantity]
    coefficients = np.eye(len(space.names))[space.names.index(start)]
    instruction = "start"
    attempts = []
    for k in range(1, max_attempts + 1):
        motion = generate_motion(models, scenario.primitives, coefficients, body)
        estimate = estimate_grasp(body, motion.trajectory, motion.times)
        trial = _trial(motion.trajectory, motion.times, box, centre, TRIAL_SETTINGS)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            predicted = float(space.effect.predict(coefficients[None])[0])
        seen = gap(effect, estimate, box, centre)
        attempts.append(Attempt(name, k, instruction, coefficients, predicted, motion, estimate,
                                seen, trial))
        if trial.success:
            break
        instruction = person(effect, seen)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                coefficients = space.instruct(instruction, coefficients).after
        except InstructionError as error:
            attempts[-1] = Attempt(**{**attempts[-1].__dict__, "note": str(error)})
            break
    return attempts


def csv_rows(attempts) -> list[dict]:
    """``data/results/instructions.csv``: one row per attempt, one column per coefficient."""
    rows = []
    for a in attempts:
        names = SCENARIOS[SESSIONS[a.session][0]].primitives
        row = {"session": a.session, "attempt": a.attempt, "instruction": a.instruction}
        for primitive in LABELS:
            row[f"c_{primitive}"] = (round(float(a.coefficients[names.index(primitive)]), 4)
                                     if primitive in names else "")
        row.update({
            "predicted_cm": round(100 * a.predicted, 1),
            "seen_gap_cm": round(100 * a.gap, 1),
            "outcome": a.trial.reason,
            "lift_cm": round(100 * a.trial.lift, 1) if np.isfinite(a.trial.lift) else "",
            "note": a.note,
        })
        rows.append(row)
    return rows


def run_sessions(models, body, training, regressor="linear", max_attempts=MAX_ATTEMPTS,
                 own_width=False):
    """Both sessions (:data:`SESSIONS`); ``training`` maps scenario name -> its training rows.

    Returns ``{session: (space, box, centre, attempts)}``; ``own_width`` as in
    :func:`session_box` (the first run's box).
    """
    out = {}
    for name, (scenario_name, start, source) in SESSIONS.items():
        scenario = SCENARIOS[scenario_name]
        rows = training[scenario_name]
        space = labelled_space(scenario, rows, models, regressor)
        row = next(r for r in rows if r.motion.coefficients[scenario.primitives.index(source)] == 1)
        box, centre = session_box(scenario, row, rows, own_width)
        out[name] = (space, box, centre, run_session(name, space, scenario, models, body, box,
                                                     centre, start, max_attempts))
    return out


def instruct_once(text, scenario_name="height", start=None, regressor="linear") -> str:
    """``python -m replication instruct TEXT``: the mixture after one instruction, as text.

    The effect model is learned from the scenario's training mixtures in MuJoCo
    (Table I or III); ``start`` defaults to the scenario's second primitive alone.
    """
    scenario = SCENARIOS[scenario_name]
    body = load_icub()
    models = train_models(scenario.primitives)
    pool = trial_pool()
    try:
        training = run_training(scenario, models, body, pool)
    finally:
        pool.shutdown()
    space = labelled_space(scenario, training, models, regressor)
    start = np.eye(2)[1] if start is None else np.asarray(start, dtype=float)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        step = space.instruct(text, start)
    names = scenario.primitives
    lines = [f"{text!r}: toward {', '.join(step.toward.values())}",
             "coefficients " + ", ".join(f"c_{n} {c:.3f} -> {a:.3f}"
                                         for n, c, a in zip(names, step.before, step.after,
                                                            strict=True)),
             f"predicted {space.outputs[0]} {100 * step.predicted_before[0]:.1f} cm -> "
             f"{100 * step.predicted_after[0]:.1f} cm"]
    lines += [f"warning: {w.message}" for w in caught]
    return "\n".join(lines)


def write_results(out_dir=RESULTS_DIR) -> list[Path]:
    """Run both sessions and the four-way grids; write ``instructions.csv`` and ``four_way.csv``.

    Both files are written to temporary names first and moved into place only
    when both are complete.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    body = load_icub()
    models = train_models()
    pool = trial_pool()
    try:
        training = {name: run_training(s, models, body, pool) for name, s in SCENARIOS.items()}
        sessions = run_sessions(models, body, training)
        rows, _, tests = four_way.run_four_way(models, body, pool)
    finally:
        pool.shutdown()
    attempts = [a for *_, session in sessions.values() for a in session]
    tables = {"instructions.csv": csv_rows(attempts),
              "four_way.csv": four_way.csv_rows(rows, tests)}
    temporary = {name: write_csv(out_dir / f".{name}.tmp", table)
                 for name, table in tables.items()}
    return [path.replace(out_dir / name) for name, path in temporary.items()]
