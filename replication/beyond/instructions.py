"""Instructing the iCub in words until it lifts the box (Huang 2013 Sec. I and IV, in MuJoCo).

The paper's example: from the "grasp low box" motion, "not high enough, go
higher to grasp" should give a motion closer to "grasp high box". Here each
scenario's proto symbols carry their effect labels (:data:`LABELS`) and the
effect model learned from its training mixtures (Table I or III, every seed:
:func:`replication.huang.experiment.run_scenario`), forming a
:class:`mimesis.instruction.LabelledSpace`; a session starts from one
demonstrated primitive with a box it misses, and a scripted person
(:func:`person`) watches each failed attempt and says what a person would,
until the box is lifted or :data:`MAX_ATTEMPTS` attempts have been made.

Fixed before any session was run:

- the boxes: the scenario's own scene (:func:`replication.huang.scenarios.scenario_scene`,
  the same box and stand as Tables I-IV), at the effect the *other* primitive
  achieved in training (the median over seeds): the height session starts from
  "grasp low box" with the box at the height "grasp high box" lifts; the width
  session starts from "grasp small box" with a box as wide as "grasp big box"
  lifts. The box stays where it is for every attempt; every motion is generated
  with the first generation seed.
- the person: after a failure they look at where the hands closed (the FK grasp
  instant, :mod:`robot.estimate`) against the box: for height, the box centre
  minus the palm midpoint's height; for width, the box width minus the palm
  separation. They name the direction of that gap and the step nearest to its
  size (:data:`mimesis.instruction.STEPS`: "a bit" below 3.5 cm, plain up to
  7.5 cm, "much" beyond: halfway between the stated steps), in the phrases of
  :data:`PHRASES`.

Added after the sessions had been run with the paper's effect model and the
chapters' test (both stopped without a lift; chapter 13 labels the additions):

- the effect models that set the steps (:data:`EFFECT_MODELS`): the paper's, learned
  from the MuJoCo-confirmed effects of the training mixtures (the centre of each
  motion's widest success run), and one learned from the same motions'
  forward-kinematics estimates (the paper's first estimate, Sec. III-B), which every
  mixture has whether or not it lifted a box: where too few mixtures lift for a
  confirmed line, only the FK model can size a step.
- the success tests a session is judged by (:data:`SUCCESS_TESTS`): the chapters'
  (:data:`replication.huang.scenarios.TRIAL_SETTINGS`), and the absolute-tilt test (the
  chapters' test when the sessions were added) with its tilt limit times 1.5, the threshold
  study's value of the limit that bound then (chapter 8); the
  training effects, the box and every attempt are then judged by it from the same
  recorded trials.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from mimesis import EffectModel, LabelledSpace
from mimesis.instruction import STEPS, InstructionError, parse
from replication.beyond import four_way
from replication.beyond.regressors import fit_regressor
from replication.huang.experiment import (
    CACHE_DATA,
    Motion,
    effects_by_mixture,
    fk_value,
    generate_motion,
    run_many,
    run_scenario,
    train_models,
    trial_job,
)
from replication.huang.robustness import VARIANTS, variant_job
from replication.huang.scenarios import (
    GENERATION_SEEDS,
    TRIAL_SETTINGS,
    Scenario,
    ScenarioScene,
    get_scenario,
)
from replication.huang.thresholds import rejudged
from replication.pipeline.cache import cached
from replication.pipeline.output import RESULTS_DIR, check_out_dir, write_csv
from replication.pipeline.output import write_results as write_set
from robot.estimate import GraspEstimate, estimate_grasp
from robot.grasp import TrialResult, TrialSettings, judge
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


#: Where a session's step sizes come from (module docstring).
EFFECT_MODELS = ("confirmed", "fk")


class NoEffectModelError(ValueError):
    """Too few training mixtures lifted a box to learn the confirmed effect model."""
#: The success tests a session is judged by (module docstring).
SUCCESS_TESTS = {
    "nominal": TRIAL_SETTINGS,
    "tilt x1.5": replace(TRIAL_SETTINGS, test="absolute tilt",
                         max_tilt=TRIAL_SETTINGS.max_tilt * 1.5),
}


def fk_effect(scenario: Scenario, training, regressor="linear") -> EffectModel:
    """``regressor``'s effect model of every training motion's forward-kinematics estimate."""
    return EffectModel(regressor).fit(
        np.array([r.motion.coefficients for r in training]),
        np.array([fk_value(scenario.quantity, r.estimate) for r in training]))


def labelled_space(scenario: Scenario, training, models, regressor="linear",
                   effect_model="confirmed") -> LabelledSpace:
    """The scenario's proto symbols with their labels and an effect model of its training runs.

    ``effect_model`` "confirmed" learns from the MuJoCo-confirmed effects, leaving
    out the runs that lifted nothing (as :func:`replication.huang.experiment.fit_effect`);
    "fk" from every run's forward-kinematics estimate (:func:`fk_effect`).
    """
    if effect_model not in EFFECT_MODELS:
        raise ValueError(f"effect_model must be one of {EFFECT_MODELS}; got {effect_model!r}")
    effect = (fit_regressor(training, regressor) if effect_model == "confirmed"
              else fk_effect(scenario, training, regressor))
    if effect is None:
        raise NoEffectModelError(f"too few {scenario.name} training mixtures lifted a box "
                                 f"for a {regressor} effect model")
    names = list(scenario.primitives)
    return LabelledSpace(names, {n: LABELS[n] for n in names}, effect,
                         [EFFECTS[scenario.quantity]],
                         durations=np.stack([models[n].durations_ for n in names]))


def session_value(scenario: Scenario, training, source) -> float:
    """The box's width or height, metres: the median effect of ``source`` alone over seeds."""
    c2 = 1.0 if scenario.primitives.index(source) == 1 else 0.0
    effects = effects_by_mixture(training)[c2]
    if not effects:
        raise ValueError(f"{source!r} lifted nothing in training: no box to start a session with")
    return float(np.median(effects))


def gap(effect: str, estimate: GraspEstimate, value) -> float:
    """What the person sees, metres: the box's height (or width) minus the hands' at the grasp."""
    return float(value - (estimate.box_height if effect == "height" else estimate.box_size))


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


def run_session(name, space: LabelledSpace, scenario: Scenario, scene: ScenarioScene, models,
                body, value, start, max_attempts=MAX_ATTEMPTS,
                settings: TrialSettings = TRIAL_SETTINGS):
    """Attempts from the primitive ``start`` until the box at ``value`` is lifted.

    ``value`` is the box's width or height in ``scene`` (metres). Each trial runs
    with the chapters' settings and is judged by ``settings`` (thresholds only:
    :func:`robot.grasp.judge` of its record). A refused instruction
    (:class:`~mimesis.instruction.InstructionError`) ends the session with its
    reason in the last attempt's ``note``; nothing raises.
    """
    effect = EFFECTS[scenario.quantity]
    coefficients = np.eye(len(space.names))[space.names.index(start)]
    instruction = "start"
    attempts = []
    for k in range(1, max_attempts + 1):
        # A mixture past a primitive is deliberate (an instruction's move, at most
        # mimesis.instruction.EXTRAPOLATION_LIMIT past it); the attempts table shows it.
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="negative mixing coefficients")
            motion = generate_motion(models, scenario.primitives, coefficients, body,
                                     GENERATION_SEEDS[0])
        estimate = estimate_grasp(body, motion.trajectory, motion.times)
        trial = run_many([trial_job(scene, motion, value)], f"session {name}")[0]
        if settings != TRIAL_SETTINGS:
            trial = judge(trial.record, settings)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            predicted = float(space.effect.predict(coefficients[None])[0])
        seen = gap(effect, estimate, value)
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
            attempts[-1] = replace(attempts[-1], note=str(error))
            break
    return attempts


def csv_rows(sessions, variants=None) -> list[dict]:
    """``data/results/instructions.csv``: one row per attempt of each of ``sessions`` (a dict
    of :class:`Session` as :func:`run_sessions` returns), one column per coefficient; a
    session that could not start has one row, attempt 0, outcome "not started" and why.
    ``variants`` (:func:`lifting_attempts_under_variants`) fills ``variants_lifted`` of
    each lifting attempt: "k of n" physics variants under which it lifts too."""
    rows = []
    for key, session in sessions.items():
        rows += _attempt_rows(session)
        if variants and key in variants:
            rows[-1]["variants_lifted"] = variants_lifted(variants[key])
    return rows


def variants_lifted(results) -> str:
    """"k of n": of the ``(variant name, TrialResult)`` pairs of one session's lifting
    attempt (:func:`lifting_attempts_under_variants`), under how many it lifts too."""
    return f"{sum(result.success for _, result in results)} of {len(results)}"


def _attempt_rows(session) -> list[dict]:
    if not session.attempts:
        return [dict.fromkeys(COLUMNS["instructions.csv"], "") | {
            "session": session.name, "effect_model": session.effect_model,
            "success_test": session.success_test, "attempt": 0, "outcome": "not started",
            "note": session.note}]
    rows = []
    for a in session.attempts:
        names = get_scenario(SESSIONS[a.session][0]).primitives
        row = {"session": a.session, "effect_model": session.effect_model,
               "success_test": session.success_test, "attempt": a.attempt,
               "instruction": a.instruction}
        for primitive in LABELS:
            row[f"c_{primitive}"] = (round(float(a.coefficients[names.index(primitive)]), 4)
                                     if primitive in names else "")
        row.update({
            "predicted_cm": round(100 * a.predicted, 1),
            "seen_gap_cm": round(100 * a.gap, 1),
            "outcome": a.trial.reason,
            "lift_cm": round(100 * a.trial.lift, 1) if np.isfinite(a.trial.lift) else "",
            "note": a.note,
            "variants_lifted": "",
        })
        rows.append(row)
    return rows


@dataclass(frozen=True)
class Session:
    """A session's labelled space, scene, box value (metres) and attempts, with the effect
    model that set its steps and the success test that judged it; ``note`` says why a
    session could not start (no effect model, or no box), with no attempts."""

    name: str
    effect_model: str
    success_test: str
    space: LabelledSpace | None
    scene: ScenarioScene
    value: float | None
    attempts: tuple[Attempt, ...]
    note: str = ""

    @property
    def verdict(self) -> str:
        """How the session ended, in words."""
        if not self.attempts:
            return f"could not start: {self.note}"
        last = self.attempts[-1]
        if last.trial.success:
            return f"lifted at attempt {last.attempt}"
        return (f"not lifted after {last.attempt} attempts"
                + (f" ({last.note})" if last.note else ""))


@cached(depends=("replication.beyond.instructions",), data=CACHE_DATA)
def run_sessions(regressor="linear", max_attempts=MAX_ATTEMPTS) -> dict:
    """Every session of :data:`SESSIONS` with every effect model of :data:`EFFECT_MODELS`
    under every success test of :data:`SUCCESS_TESTS`, in MuJoCo:
    ``{(session name, effect model, success test): Session}``."""
    body = load_icub()
    out = {}
    for test, settings in SUCCESS_TESTS.items():
        for name, (scenario_name, start, source) in SESSIONS.items():
            result = run_scenario(scenario_name)
            if settings != TRIAL_SETTINGS:
                result = rejudged(result, settings)
            scenario = result.scenario
            models = train_models(scenario.primitives)
            for effect_model in EFFECT_MODELS:
                key = (name, effect_model, test)
                try:
                    space = labelled_space(scenario, result.training, models, regressor,
                                           effect_model)
                    value = session_value(scenario, result.training, source)
                except ValueError as error:
                    out[key] = Session(*key, None, result.scene, None, (), str(error))
                    continue
                out[key] = Session(*key, space, result.scene, value, tuple(run_session(
                    name, space, scenario, result.scene, models, body, value, start,
                    max_attempts, settings)))
    return out


@cached(depends=("replication.beyond.instructions",), data=CACHE_DATA)
def lifting_attempts_under_variants(regressor="linear", variants=VARIANTS) -> dict:
    """The lifting attempt of every session that lifts, re-run under each physics variant
    of chapter 8 (:data:`replication.huang.robustness.VARIANTS`) and judged by the session's
    success test: ``{session key: ((variant name, TrialResult), ...)}`` (no records)."""
    plan = []
    for key, session in run_sessions(regressor).items():
        if session.attempts and session.attempts[-1].trial.success:
            job = trial_job(session.scene, session.attempts[-1].motion, session.value)
            plan += [(key, variant, variant_job(job, variant)) for variant in variants]
    trials = run_many([job for *_, job in plan], "session variants")
    out = {}
    for (key, variant, _), result in zip(plan, trials, strict=True):
        settings = SUCCESS_TESTS[key[2]]
        if settings != TRIAL_SETTINGS:
            result = judge(result.record, settings)
        out.setdefault(key, []).append((variant.name, replace(result, record=None)))
    return {key: tuple(results) for key, results in out.items()}


def instruct_once(text, scenario_name="height", start=None, regressor="linear",
                  effect_model="confirmed") -> str:
    """``python -m replication instruct TEXT``: the mixture after one instruction, as text.

    The effect model (:data:`EFFECT_MODELS`) is learned from the scenario's
    training runs in MuJoCo (Table I or III, from the results cache once
    computed); ``start`` defaults to the scenario's second primitive alone.
    """
    parse(text)  # a bad instruction fails before any computing
    if effect_model not in EFFECT_MODELS:
        raise ValueError(f"effect_model must be one of {EFFECT_MODELS}; got {effect_model!r}")
    result = run_scenario(scenario_name)
    scenario = result.scenario
    space = labelled_space(scenario, result.training, train_models(scenario.primitives),
                           regressor, effect_model)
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


#: The header of each file :func:`write_results` writes (written even with no rows).
COLUMNS = {
    "instructions.csv": ("session", "effect_model", "success_test", "attempt", "instruction",
                         *(f"c_{name}" for name in LABELS), "predicted_cm", "seen_gap_cm",
                         "outcome", "lift_cm", "note", "variants_lifted"),
    "four_way.csv": ("split", "regressor", *(f"c_{name}" for name in four_way.CORNERS),
                     "width_cm", "height_cm", "outcome", "predicted_width_cm",
                     "predicted_height_cm"),
}


def write_results(out_dir=RESULTS_DIR) -> list[Path]:
    """Run both sessions and the four-way grids; write ``instructions.csv`` and ``four_way.csv``.

    ``out_dir`` is checked before any computing; both files are written whole or
    not at all (:func:`replication.pipeline.output.write_results`).
    """
    out_dir = check_out_dir(out_dir)
    sessions = run_sessions()
    grid = four_way.run_four_way()
    tables = {"instructions.csv": csv_rows(sessions, lifting_attempts_under_variants()),
              "four_way.csv": four_way.csv_rows(grid.training, grid.tests)}
    return write_set(out_dir, {name: (lambda path, rows=rows, name=name:
                                      write_csv(path, rows, COLUMNS[name]))
                               for name, rows in tables.items()})
