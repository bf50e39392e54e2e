"""The Table I-IV experiments: what mixed motions do on the iCub (Huang 2013 Sec. II-E, III).

This module ties the body-agnostic Mimesis Model (:mod:`mimesis`) to a body
(:mod:`robot`). For each scenario, two proto symbols trained on the human
demonstrations are mixed with the paper's coefficients, a motion is generated
from each mixture, and the iCub replays it: Pinocchio forward kinematics gives
the first estimate of the box it grasps, MuJoCo confirms it (training, Tables I
and III). A line is fitted from coefficient to effect; for untrained boxes the
line gives coefficients, and the motions generated with them are tried on
boxes of exactly those sizes or heights (testing, Tables II and IV).

The paper's test values (27, 30, 36, 40 cm in its trained 25-43 cm; 50, 55,
60, 63 cm in 49-64 cm) are moved to the same relative positions inside our own
trained ranges, because our robot's ranges are not the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mimesis import EffectModel, LeftToRightHMM, generate, interpolate
from mimesis.demonstrations import DATA_DIR, PRIMITIVES, load_primitive
from replication.compute import SweepExecutor, cached
from replication.paper import paper_table
from robot.confirmation import Confirmation, confirm_height, confirm_size
from robot.estimate import GraspEstimate, estimate_grasp
from robot.grasp import Box, TrialResult, TrialSettings, run_trial
from robot.icub import load_icub
from robot.kinematics import Body, LimitViolation

#: Frames per second of the demonstrations and of every generated motion (Kinect's rate).
SAMPLE_RATE_HZ = 30.0
#: States per proto symbol. Huang 2013 uses ten, "determined by five-fold cross
#: validation"; chapter 3 runs that cross-validation on our demonstrations.
N_STATES = 10
#: Sampled motions averaged into one generated motion (Huang 2013 Sec. II-D; the
#: reference C++ code also uses 30).
N_SAMPLES = 30
#: Seed of every generation: the same random numbers for every mixture, so that a
#: table's rows differ by their coefficients, not by their draws.
GENERATION_SEED = 0
#: Coefficients of the first primitive in the training rows (Tables I and III).
TRAINING_COEFFICIENTS = (0.0, 0.2, 0.5, 0.8, 1.0)
#: Every MuJoCo trial of the experiments. A generated motion may pass a joint limit
#: (the paper warns of it for extrapolation); the robot's position control cannot
#: go there, so the set-points are clipped, and :attr:`Motion.violations` and each
#: trial's ``violations`` report where and by how much.
TRIAL_SETTINGS = TrialSettings(clip=True)
#: Modules a MuJoCo trial's outcome depends on, besides the trial function's own
#: (with the project modules they import): the key of every cached trial.
TRIAL_DEPENDS = ("robot.grasp", "robot.scene")


def trial_executor() -> SweepExecutor:
    """The ``pool`` of every confirmation search: trials over both cores (or Dask), each cached."""
    return SweepExecutor(desc="MuJoCo trials", cache_depends=TRIAL_DEPENDS)


@dataclass(frozen=True)
class Scenario:
    """One of the paper's two experiments.

    ``primitives`` are the two mixed demonstrations in the paper's column order;
    ``quantity`` is ``"size"`` (box width between the palms) or ``"height"``
    (box centre above the floor); ``tables`` the paper's (training, testing) tables.
    """

    name: str
    primitives: tuple[str, str]
    quantity: str
    tables: tuple[int, int]


SCENARIOS = {
    "size": Scenario("size", ("small_box", "big_box"), "size", (1, 2)),
    "height": Scenario("height", ("high_box", "low_box"), "height", (3, 4)),
}


@dataclass(frozen=True)
class Motion:
    """A motion generated from a mixture: ``coefficients`` (2,), ``trajectory`` (T, 8)
    radians, ``times`` (T,) seconds, and the joint-limit excursions found in it."""

    coefficients: np.ndarray
    trajectory: np.ndarray
    times: np.ndarray
    violations: tuple[LimitViolation, ...]


@dataclass(frozen=True)
class TrainingRow:
    """One row of Table I or III: a mixture, its FK estimate and its MuJoCo confirmation.

    ``size`` is the search over box widths at the estimated box centre; for the
    height scenario ``height`` is the search over box heights with a box of the
    confirmed width (``None`` in the size scenario, or when no width held).
    """

    motion: Motion
    estimate: GraspEstimate
    size: Confirmation
    height: Confirmation | None


@dataclass(frozen=True)
class TestingRow(TrainingRow):
    """One row of Table II or IV: a target, the predicted mixture, and the trial on the target.

    ``target`` (metres) stands for the paper's ``paper_target`` (see
    :func:`mapped_targets`); ``trial`` is the MuJoCo trial of the generated motion
    on a box of exactly the target width, or at exactly the target height (with
    the confirmed width; ``None`` if no width held).
    """

    target: float
    paper_target: float
    trial: TrialResult | None


@dataclass(frozen=True)
class ScenarioResult:
    """Everything one scenario computes."""

    scenario: Scenario
    training: tuple[TrainingRow, ...]
    effect: EffectModel
    testing: tuple[TestingRow, ...]


@cached(depends=("mimesis",), data=(DATA_DIR,), data_args=("data_dir",))
def train_models(primitives=PRIMITIVES, n_states=N_STATES, data_dir=None):
    """One proto symbol per primitive, fitted on its 15 filtered demonstrations."""
    return {
        name: LeftToRightHMM(n_states).fit(load_primitive(name, data_dir).sequences)
        for name in primitives
    }


def generate_motion(models, primitives, coefficients, body: Body, seed=GENERATION_SEED):
    """Interpolate ``models[primitives]`` with ``coefficients`` (Eq. 5-11), generate (Sec. II-D).

    The motion is checked against ``body``'s joint limits; excursions are kept in
    :attr:`Motion.violations`, never clipped here.
    """
    coefficients = np.asarray(coefficients, dtype=float)
    model = interpolate([models[p] for p in primitives], coefficients)
    trajectory = generate(model, N_SAMPLES, random_state=seed)
    times = np.arange(len(trajectory)) / SAMPLE_RATE_HZ
    violations = tuple(body.limit_violations(trajectory, times))
    return Motion(coefficients, trajectory, times, violations)


def confirm(quantity, motion: Motion, estimate: GraspEstimate, pool, progress=False):
    """Confirm a motion's FK estimate in MuJoCo; returns the ``(size, height)`` searches.

    The width search always runs: it finds the boxes the motion squeezes at the
    estimated centre. A box exactly as wide as the estimate is merely touched, so
    the height search uses the centre of the confirmed widths.
    """
    size = confirm_size(motion.trajectory, motion.times, estimate, settings=TRIAL_SETTINGS,
                        pool=pool, progress=progress)
    if quantity == "size" or size.reported is None:
        return size, None
    return size, confirm_height(motion.trajectory, motion.times, estimate, width=size.reported,
                                settings=TRIAL_SETTINGS, pool=pool, progress=progress)


def measured(row: TrainingRow) -> float | None:
    """The effect a row's motion achieved, metres: the centre of its confirmed interval."""
    return (row.size if row.height is None else row.height).reported


def run_training(scenario: Scenario, models, body: Body, pool, progress=False):
    """Tables I / III: the effect of each training mixture, estimated then confirmed."""
    rows = []
    for c in TRAINING_COEFFICIENTS:
        motion = generate_motion(models, scenario.primitives, (c, 1.0 - c), body)
        estimate = estimate_grasp(body, motion.trajectory, motion.times)
        rows.append(TrainingRow(motion, estimate,
                                *confirm(scenario.quantity, motion, estimate, pool, progress)))
    return tuple(rows)


def fit_effect(rows) -> EffectModel:
    """The learning step (Sec. II-E): a line from the second coefficient to the confirmed effect.

    Rows whose motion grasped nothing in MuJoCo have no effect and are left out;
    at least three must remain.
    """
    grasped = [r for r in rows if measured(r) is not None]
    if len(grasped) < 3:
        raise ValueError(
            f"only {len(grasped)} of {len(rows)} training motions grasped a box in MuJoCo; "
            "a line needs at least 3"
        )
    coefficients = np.array([r.motion.coefficients for r in grasped])
    return EffectModel().fit(coefficients, np.array([measured(r) for r in grasped]))


def mapped_targets(scenario: Scenario, effect: EffectModel):
    """The paper's test values moved to the same relative positions in our trained range.

    Returns ``(targets, paper_targets)``, both ``(4,)`` metres.
    """
    training, testing = (paper_table(n) for n in scenario.tables)
    paper_lo, paper_hi = training.values_cm.min() / 100, training.values_cm.max() / 100
    paper_targets = testing.values_cm / 100
    relative = (paper_targets - paper_lo) / (paper_hi - paper_lo)
    lo, hi = effect.effect_range_
    return lo + relative * (hi - lo), paper_targets


def fk_value(quantity, estimate: GraspEstimate) -> float:
    """The FK estimate of a scenario's effect, metres: box width or box-centre height."""
    return estimate.box_size if quantity == "size" else estimate.box_height


def target_box(quantity, estimate: GraspEstimate, size: Confirmation, target):
    """The ``(box, centre)`` of a target: exactly the target width at the estimated centre,
    or the confirmed width at exactly the target height; ``None`` if no width held."""
    if quantity == "size":
        return Box.of_width(target), estimate.box_centre
    if size.reported is None:
        return None
    return Box.of_width(size.reported), np.r_[estimate.box_centre[:2], target]


def try_target(quantity, motion: Motion, estimate: GraspEstimate, size: Confirmation, target):
    """One MuJoCo trial of ``motion`` on its :func:`target_box`; ``None`` if there is none."""
    placed = target_box(quantity, estimate, size, target)
    if placed is None:
        return None
    return run_trial(motion.trajectory, motion.times, *placed, settings=TRIAL_SETTINGS)


def run_testing(scenario: Scenario, models, effect: EffectModel, body: Body, pool,
                progress=False):
    """Tables II / IV: untrained targets -> predicted coefficients -> motions -> MuJoCo."""
    targets, paper_targets = mapped_targets(scenario, effect)
    rows = []
    for target, paper_target, coefficients in zip(targets, paper_targets,
                                                  effect.inverse(targets), strict=True):
        motion = generate_motion(models, scenario.primitives, coefficients, body)
        estimate = estimate_grasp(body, motion.trajectory, motion.times)
        size, height = confirm(scenario.quantity, motion, estimate, pool, progress)
        rows.append(TestingRow(
            motion, estimate, size, height, float(target), float(paper_target),
            try_target(scenario.quantity, motion, estimate, size, target),
        ))
    return tuple(rows)


def run_scenario(name, models=None, body=None, pool=None, progress=False) -> ScenarioResult:
    """Train, learn and test one scenario (``"size"`` or ``"height"``) end to end.

    ``models`` default to :func:`train_models`; ``body`` to the iCub; ``pool`` to
    :func:`trial_executor` (cached trials over both cores).
    """
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose one of {sorted(SCENARIOS)}")
    scenario = SCENARIOS[name]
    models = models if models is not None else train_models(scenario.primitives)
    body = body if body is not None else load_icub()
    own_pool = pool is None
    pool = trial_executor() if own_pool else pool
    try:
        training = run_training(scenario, models, body, pool, progress)
        effect = fit_effect(training)
        testing = run_testing(scenario, models, effect, body, pool, progress)
    finally:
        if own_pool:
            pool.shutdown()
    return ScenarioResult(scenario, training, effect, testing)
