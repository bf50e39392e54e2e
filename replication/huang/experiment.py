"""The Table I-IV experiment end to end: motions, trials, success sets, the line, the maps.

For each scenario (:mod:`replication.huang.scenarios`), two proto symbols trained on
the human demonstrations are mixed with the paper's coefficients, a motion is
generated from each mixture with each seed, and the iCub replays it in the
scenario's scene: MuJoCo finds every box width (or height) the motion lifts (its
success set), and the motion's effect is one statistic of that set
(:func:`effect_of`). A line is fitted from coefficient to effect over every seed's
points; for untrained boxes the line gives coefficients, and the motions generated
with them are tried on boxes of exactly those sizes or heights (Tables II and IV).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from mimesis import EffectModel, LeftToRightHMM, generate, interpolate
from replication.huang.paper import paper_table
from replication.huang.scenarios import (
    COARSE,
    COARSE_STEP,
    GENERATION_SEEDS,
    MAP_COEFFICIENTS,
    N_SAMPLES,
    N_STATES,
    RESOLUTION,
    TRAINING_COEFFICIENTS,
    TRIAL_SETTINGS,
    Scenario,
    ScenarioScene,
    get_scenario,
    scenario_scene,
)
from replication.pipeline.cache import cached
from replication.pipeline.parallel import parallel_map
from robot.confirmation import success_sets
from robot.demonstrations import (  # SAMPLE_RATE_HZ: of every generated motion too
    DATA_DIR,
    PRIMITIVES,
    SAMPLE_RATE_HZ,
    load_primitive,
)
from robot.estimate import GraspEstimate, estimate_grasp
from robot.grasp import trial
from robot.icub import load_icub
from robot.kinematics import Body, LimitViolation

# --- Motions --------------------------------------------------------------------------


@dataclass(frozen=True)
class Motion:
    """A motion generated from a mixture with one seed: ``coefficients`` (2,),
    ``trajectory`` (T, 8) radians, ``times`` (T,) seconds, and its joint-limit excursions."""

    coefficients: np.ndarray
    seed: int
    trajectory: np.ndarray
    times: np.ndarray
    violations: tuple[LimitViolation, ...]


@cached(depends=("mimesis",), data=(DATA_DIR,), data_args=("data_dir",))
def train_models(primitives=PRIMITIVES, n_states=N_STATES, data_dir=None):
    """One proto symbol per primitive, fitted on its 15 filtered demonstrations."""
    return {
        name: LeftToRightHMM(n_states).fit(load_primitive(name, data_dir).sequences)
        for name in primitives
    }


def generate_motion(models, primitives, coefficients, body: Body, seed: int, state_paths=1):
    """Interpolate ``models[primitives]`` with ``coefficients`` (Eq. 5-11), generate (Sec. II-D).

    ``seed`` seeds the sampling of the generation; ``state_paths`` is
    :func:`mimesis.generate`'s (1, the paper's averaging, in every table). The motion
    is checked against ``body``'s joint limits; excursions are kept in
    :attr:`Motion.violations`, never clipped here.
    """
    coefficients = np.round(np.asarray(coefficients, dtype=float), 12)  # 1 - 0.8 is 0.2
    model = interpolate([models[p] for p in primitives], coefficients)
    trajectory = generate(model, N_SAMPLES, random_state=seed, state_paths=state_paths)
    times = np.arange(len(trajectory)) / SAMPLE_RATE_HZ
    violations = tuple(body.limit_violations(trajectory, times))
    return Motion(coefficients, int(seed), trajectory, times, violations)


def fk_value(quantity, estimate: GraspEstimate) -> float:
    """The FK estimate of a scenario's effect, metres: box width or box-centre height."""
    return estimate.box_size if quantity == "size" else estimate.box_height


# --- The statistic of a success set ---------------------------------------------------


def success_runs(values, successes) -> list[tuple[float, float]]:
    """The maximal runs of consecutive successes: ``(first, last)`` value of each run.

    ``values`` are sorted grid values (the ones tried) and ``successes`` their
    booleans; adjacent entries of ``values`` count as consecutive.
    """
    runs, start = [], None
    for k, (value, ok) in enumerate(zip(values, successes, strict=True)):
        if ok and start is None:
            start = value
        if start is not None and (not ok or k == len(values) - 1):
            runs.append((float(start), float(value if ok else values[k - 1])))
            start = None
    return runs


def effect_of(runs, estimate_value) -> float | None:
    """The effect of a motion, chosen before any result: the centre of its widest run.

    ``runs`` are the (lo, hi) metres of every run of successes; a tie in width goes
    to the run whose centre is nearest the FK ``estimate_value``. ``None`` when
    the motion lifted nothing.
    """
    if not runs:
        return None
    widest = max(hi - lo for lo, hi in runs)
    tied = [(lo + hi) / 2 for lo, hi in runs if hi - lo >= widest - 1e-9]
    return float(min(tied, key=lambda c: abs(c - estimate_value)))


# --- Runs, rows and results -----------------------------------------------------------


@dataclass(frozen=True)
class TrainingRun:
    """One training mixture with one seed: its motion, FK estimate and success set.

    ``results`` maps every tried value (metres) to its TrialResult; ``runs`` are
    the (lo, hi) runs of successes on the fine grid; ``effect`` is
    :func:`effect_of` them (None: nothing lifted); ``trials`` and
    ``blind_trials`` count the MuJoCo trials used and those of a blind scan.
    """

    motion: Motion
    estimate: GraspEstimate
    results: dict
    runs: tuple[tuple[float, float], ...]
    effect: float | None
    trials: int
    blind_trials: int


@dataclass(frozen=True)
class TestingRun:
    """One untrained target with one seed: the predicted mixture's motion on the target box."""

    target: float  #: metres, the box width or height tried
    paper_target: float  #: metres, the paper's target it stands for
    motion: Motion
    estimate: GraspEstimate
    trial: object  #: the TrialResult on the target box


@dataclass(frozen=True)
class ScenarioResult:
    """Everything one scenario computes (every seed); ``effect`` is None (and ``testing``
    empty) when the training runs gave no line (:func:`learn`)."""

    scenario: Scenario
    scene: ScenarioScene
    seeds: tuple[int, ...]
    training: tuple[TrainingRun, ...]
    effect: EffectModel | None
    testing: tuple[TestingRun, ...]


def fit_effect(runs) -> EffectModel:
    """The learning step (Sec. II-E): a line from c_2 to the effect, over every seed's points.

    Runs whose motion lifted nothing have no effect and are left out; at least
    three must remain.
    """
    held = [r for r in runs if r.effect is not None]
    if len(held) < 3:
        raise ValueError(f"only {len(held)} of {len(runs)} training motions lifted a box in "
                         "MuJoCo; a line needs at least 3")
    return EffectModel().fit(np.array([r.motion.coefficients for r in held]),
                             np.array([r.effect for r in held]))


def learn(runs) -> EffectModel | None:
    """The learned line, or None when the runs cannot give one: fewer than three effects,
    or effects of one mixture only (the book then says that nothing could be learned)."""
    held = [r for r in runs if r.effect is not None]
    if len(held) < 3 or len({round(float(r.motion.coefficients[1]), 6) for r in held}) < 2:
        return None
    return fit_effect(runs)


def trained_range(runs) -> tuple[float, float]:
    """The trained range of effects, metres: lowest and highest per-mixture median over seeds."""
    medians = [np.median(effects) for effects in effects_by_mixture(runs).values() if effects]
    if len(medians) < 2:
        raise ValueError(f"a trained range needs two mixtures that lifted a box; got "
                         f"{len(medians)}")
    return float(min(medians)), float(max(medians))


def effects_by_mixture(runs) -> dict[float, list[float]]:
    """The effects (metres) of every seed, keyed by the mixture's c_2, in coefficient order."""
    grouped: dict[float, list[float]] = {}
    for run in runs:
        key = round(float(run.motion.coefficients[1]), 6)
        grouped.setdefault(key, [])
        if run.effect is not None:
            grouped[key].append(run.effect)
    return grouped


def mapped_targets(scenario: Scenario, trained: tuple[float, float]):
    """The paper's test values moved to the same relative positions in our ``trained`` range.

    ``trained`` is (lo, hi) metres (:func:`trained_range`). Returns ``(targets,
    paper_targets)``, both ``(4,)`` metres.
    """
    training, testing = (paper_table(n) for n in scenario.tables)
    paper_lo, paper_hi = training.values_cm.min() / 100, training.values_cm.max() / 100
    paper_targets = testing.values_cm / 100
    relative = (paper_targets - paper_lo) / (paper_hi - paper_lo)
    lo, hi = trained
    return lo + relative * (hi - lo), paper_targets


# --- MuJoCo: trials, success sets, the scenario end to end ----------------------------

#: What the cached experiments depend on: this module and every project module it
#: imports (robot, mimesis, ...), the demonstrations and the paper's tables.
CACHE_DEPENDS = ("replication.huang.experiment",)
CACHE_DATA = ("data/demonstrations", "data/paper")


def trial_job(scene: ScenarioScene, motion: Motion, value, settings=TRIAL_SETTINGS) -> tuple:
    """The arguments of one MuJoCo trial (:func:`robot.grasp.trial`) of ``motion`` in ``scene``
    at a width or height ``value`` (metres).

    Everything but the trajectory and its times comes from the scene and
    ``value``: the box and the stand never depend on the motion under test.
    """
    box, centre = scene.placement(value)
    return (motion.trajectory, motion.times, box, centre, scene.stand(centre), settings)


#: What a trial's outcome depends on: robot.grasp and the robot modules it imports.
TRIAL_DEPENDS = ("robot.grasp",)


def run_many(jobs, desc="trials") -> list:
    """Every trial of ``jobs`` (:func:`trial_job` tuples) over both cores, each kept in the
    results cache under :data:`TRIAL_DEPENDS`: an edit of the experiments reuses the trials,
    an edit of the robot reruns them."""
    return parallel_map(trial, jobs, desc=desc, cache_depends=TRIAL_DEPENDS)


def run_training(scenario, scene, models, body, seeds=GENERATION_SEEDS, runner=run_many):
    """Tables I / III: every training mixture with every seed, its FK estimate, success set
    and effect. The success sets are searched together (one ``runner`` call per round)."""
    planned = []
    for seed in seeds:
        for c in TRAINING_COEFFICIENTS:
            motion = generate_motion(models, scenario.primitives, (c, 1.0 - c), body, seed)
            estimate = estimate_grasp(body, motion.trajectory, motion.times)
            planned.append((motion, estimate, fk_value(scenario.quantity, estimate)))
    found = success_sets([(lambda v, motion=motion: trial_job(scene, motion, v),
                           scene.value_range, value) for motion, _, value in planned],
                         resolution=RESOLUTION, coarse=COARSE, run_many=runner)
    return tuple(TrainingRun(motion, estimate, f.results, f.runs, effect_of(f.runs, value),
                             f.trials, f.blind_trials)
                 for (motion, estimate, value), f in zip(planned, found, strict=True))


def run_testing(scenario, scene, models, body, effect: EffectModel, trained,
                seeds=GENERATION_SEEDS, runner=run_many):
    """Tables II / IV: each target's predicted mixture, generated with every seed, on the target."""
    targets, paper_targets = mapped_targets(scenario, trained)
    coefficients = effect.inverse(targets)
    planned = [(float(t), float(p), generate_motion(models, scenario.primitives, c, body, seed))
               for t, p, c in zip(targets, paper_targets, coefficients, strict=True)
               for seed in seeds]
    trials = runner([trial_job(scene, motion, t) for t, _, motion in planned], "testing")
    return tuple(TestingRun(t, p, motion, estimate_grasp(body, motion.trajectory, motion.times),
                            result)
                 for (t, p, motion), result in zip(planned, trials, strict=True))


@cached(depends=CACHE_DEPENDS, data=CACHE_DATA)
def run_scenario(name, seeds=GENERATION_SEEDS) -> ScenarioResult:
    """Train, learn and test one scenario (``"size"`` or ``"height"``) end to end, every seed.

    Computed once and kept in the results cache: chapters 6-8 and ``reproduce`` share it.
    """
    scenario = get_scenario(name)
    seeds = tuple(int(s) for s in seeds)
    if not seeds:
        raise ValueError("run_scenario needs at least one generation seed")
    models = train_models(scenario.primitives)
    body = load_icub()
    scene = scenario_scene(scenario, body)
    training = run_training(scenario, scene, models, body, seeds)
    effect = learn(training)
    testing = (() if effect is None else
               run_testing(scenario, scene, models, body, effect, trained_range(training), seeds))
    return ScenarioResult(scenario, scene, seeds, training, effect, testing)


# --- Success maps: coefficient x width (height) ----------------------------------------


@cached(depends=CACHE_DEPENDS, data=CACHE_DATA)
def success_map(name, coefficients=MAP_COEFFICIENTS, seed=GENERATION_SEEDS[0],
                step=COARSE_STEP):
    """Every cell of c_2 (``coefficients``) x the scenario's grid every ``step`` metres.

    One trial per cell of the motion generated with ``seed``; returns a list of
    ``(c_2, value, TrialResult)`` (without the records: the maps are not re-judged).
    """
    scenario = get_scenario(name)
    models = train_models(scenario.primitives)
    body = load_icub()
    scene = scenario_scene(scenario, body)
    values = scene.values[::int(round(step / RESOLUTION))]
    motions = {c2: generate_motion(models, scenario.primitives, (1 - c2, c2), body, seed)
               for c2 in coefficients}
    cells = [(float(c2), float(v), motions[c2]) for c2 in coefficients for v in values]
    trials = run_many([trial_job(scene, motion, v) for _, v, motion in cells], "success map")
    return [(c2, v, replace(result, record=None))
            for (c2, v, _), result in zip(cells, trials, strict=True)]



def map_estimates(name, coefficients=MAP_COEFFICIENTS, seed=GENERATION_SEEDS[0]):
    """The FK estimate (metres) of each success-map motion, keyed by c_2 (no MuJoCo)."""
    scenario = get_scenario(name)
    models = train_models(scenario.primitives)
    body = load_icub()
    estimates = {}
    for c2 in coefficients:
        motion = generate_motion(models, scenario.primitives, (1 - c2, c2), body, seed)
        estimates[float(c2)] = fk_value(scenario.quantity,
                                        estimate_grasp(body, motion.trajectory, motion.times))
    return estimates
