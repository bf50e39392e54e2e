"""All four primitives at once: box width and height varied together (beyond Huang 2013).

The paper mixes two proto symbols per scenario and leaves "control in multiple
dimensions, through interpolation between multiple proto symbols" to future
work (Sec. IV). Here the four proto symbols (all with the same number of
states, :data:`replication.huang.scenarios.N_STATES`) are mixed over the bilinear
square of :class:`mimesis.family.BilinearSquare`, corners in the order of
:data:`CORNERS`: small (u, v) = (0, 0), big (1, 0), high (1, 1), low (0, 1).
That order follows the four primitives around the outline of their effects
(width, height) measured in Tables I and III, so the square does not fold, and
it makes the paper's two segments edges of the square: v = 0 is Table I's
small-big segment (u = c_big), v = 1 is Table III's low-high segment
(u = c_high).

The scene (:func:`four_way_scene`) follows the rule of
:func:`replication.huang.scenarios.scenario_scene` over all four primitives: box
depth and height the mean of the four demonstrated boxes scaled to the iCub,
centre at the mean distance x of the FK box centres of all their recordings,
on the midplane. Training: the mixtures of a :data:`TRAINING_GRID` x
:data:`TRAINING_GRID` grid of (u, v), each generated with the first generation
seed; the widths it lifts (success set over the size scenario's width grid) at
the height where its hands close (FK), then the heights it lifts (over the
height grid) with a box of the width found; each effect is the centre of the
widest run of successes (:func:`replication.huang.experiment.effect_of`). The width
search's height is the one thing here that depends on the motion: a scene of
fixed height cannot test widths for mixtures whose hands close 30 cm apart in
height. A two-output :class:`~mimesis.effect.EffectModel` maps (u, v) to (width,
height). Testing: untrained boxes at :data:`TEST_FRACTIONS` of the trained width
range times the same fractions of the trained height range (fixed before any
result), each inverted to coefficients by each regressor, generated and tried
once on a box of exactly that width at exactly that height in the scene.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from mimesis import BilinearSquare, EffectModel
from mimesis.effect import REGRESSORS, min_points
from replication.huang.experiment import (
    CACHE_DATA,
    Motion,
    effect_of,
    generate_motion,
    run_many,
    train_models,
    trial_job,
)
from replication.huang.scenarios import (
    COARSE,
    GENERATION_SEEDS,
    HEIGHT_RANGE,
    RESOLUTION,
    STAND_FRACTION,
    WIDTH_RANGE,
    ScenarioScene,
    body_scale,
)
from replication.pipeline.cache import cached
from robot.confirmation import success_sets
from robot.demonstrations import load_primitive, load_scenes
from robot.estimate import GraspEstimate, estimate_grasp
from robot.grasp import TrialResult
from robot.icub import load_icub

#: The proto symbols at the corners (0, 0), (1, 0), (1, 1), (0, 1) of the square.
CORNERS = ("small_box", "big_box", "high_box", "low_box")
#: Values of u and of v in the training grid (3 x 3 = 9 mixtures, the four corners included).
TRAINING_GRID = (0.0, 0.5, 1.0)
#: Positions of the test widths and heights inside the trained ranges (3 x 3 boxes).
TEST_FRACTIONS = (0.25, 0.5, 0.75)
#: The family of the four-way mixtures.
FAMILY = BilinearSquare()


@dataclass(frozen=True)
class FourWayScene:
    """The box's depth and height (metres) and its centre's distance ``x`` (metres)."""

    depth: float
    height: float
    x: float

    def width_scene(self, z) -> ScenarioScene:
        """Widths tested with the box centre at height ``z`` metres."""
        narrowest = WIDTH_RANGE[0]
        return ScenarioScene("size", self.depth, self.height, None,
                             np.array([self.x, 0.0, float(z)]),
                             (STAND_FRACTION * self.depth, STAND_FRACTION * narrowest),
                             WIDTH_RANGE)

    def height_scene(self, width) -> ScenarioScene:
        """Heights tested with a box ``width`` metres wide."""
        return ScenarioScene("height", self.depth, self.height, float(width),
                             np.array([self.x, 0.0, 0.0]),
                             (STAND_FRACTION * self.depth, STAND_FRACTION * float(width)),
                             HEIGHT_RANGE)


def four_way_scene(body, data_dir=None) -> FourWayScene:
    """The scene rule of the module docstring (no trial involved)."""
    demonstrated = load_scenes(data_dir)["primitives"]
    boxes = np.array([demonstrated[p]["box_size_m"] for p in CORNERS]) * body_scale()
    depth, _, height = boxes.mean(axis=0)
    xs = []
    for name in CORNERS:
        demos = load_primitive(name, data_dir)
        xs += [estimate_grasp(body, q, t).box_centre[0]
               for q, t in zip(demos.sequences, demos.times, strict=True)]
    return FourWayScene(float(depth), float(height), float(np.mean(xs)))


@dataclass(frozen=True)
class GridRow:
    """One training mixture: its motion, FK estimate and success sets (value -> result)."""

    parameters: np.ndarray  #: (u, v)
    motion: Motion
    estimate: GraspEstimate
    width_results: dict
    width: float | None  #: metres, the effect of the width success set (None: nothing lifted)
    height_results: dict
    height: float | None  #: metres, the effect of the height success set

    @property
    def effect(self):
        """(width, height) metres it lifted, or None."""
        if self.width is None or self.height is None:
            return None
        return np.array([self.width, self.height])

    @property
    def trials(self):
        return len(self.width_results) + len(self.height_results)


@dataclass(frozen=True)
class BoxTrial:
    """One untrained box: the target, the regressor's coefficients, the motion and the trial."""

    regressor: str
    target: np.ndarray  #: (width, height) metres
    motion: Motion
    estimate: GraspEstimate
    predicted: np.ndarray  #: (width, height) metres the effect model predicts
    trial: TrialResult


@dataclass(frozen=True)
class FourWay:
    """Everything the four-way experiment computes."""

    scene: FourWayScene
    training: tuple[GridRow, ...]
    effects: dict  #: regressor name -> fitted two-output EffectModel
    tests: tuple[BoxTrial, ...]


def training_parameters():
    """The ``(n, 2)`` (u, v) of the training grid."""
    return np.array([(u, v) for v in TRAINING_GRID for u in TRAINING_GRID])


def _success_sets(searches, runner):
    """The success sets of ``(scene, motion, estimate value)`` searches, searched together."""
    return success_sets([(lambda v, scene=scene, motion=motion: trial_job(scene, motion, v),
                          scene.value_range, value) for scene, motion, value in searches],
                        resolution=RESOLUTION, coarse=COARSE, run_many=runner)


def run_training(scene: FourWayScene, models, body, runner=run_many):
    """Every training mixture generated, estimated and its success sets found: every
    mixture's widths together, then the heights of those that lifted a box."""
    planned = []
    for t in training_parameters():
        coefficients = FAMILY.coefficients(t[None])[0]
        motion = generate_motion(models, CORNERS, coefficients, body, GENERATION_SEEDS[0])
        planned.append((t, motion, estimate_grasp(body, motion.trajectory, motion.times)))
    widths = _success_sets([(scene.width_scene(e.box_height), m, e.box_size)
                            for _, m, e in planned], runner)
    width = [effect_of(w.runs, e.box_size) for w, (_, _, e) in zip(widths, planned, strict=True)]
    lifted = [k for k, w in enumerate(width) if w is not None]
    heights = dict(zip(lifted, _success_sets(
        [(scene.height_scene(width[k]), planned[k][1], planned[k][2].box_height)
         for k in lifted], runner), strict=True))
    rows = []
    for k, (t, motion, estimate) in enumerate(planned):
        found = heights.get(k)
        rows.append(GridRow(t, motion, estimate, widths[k].results, width[k],
                            found.results if found else {},
                            effect_of(found.runs, estimate.box_height) if found else None))
    return tuple(rows)


def fit(rows, regressor="linear") -> EffectModel:
    """The two-output effect model of the rows that lifted a box."""
    held = [r for r in rows if r.effect is not None]
    return EffectModel(regressor, family=FAMILY).fit(
        np.array([r.motion.coefficients for r in held]), np.array([r.effect for r in held]))


def learn(rows, regressors=REGRESSORS) -> dict:
    """``{regressor: fit(rows, regressor)}`` for each regressor the lifted rows can determine.

    A regressor needs :func:`mimesis.effect.min_points` lifted mixtures; with fewer,
    it is left out (no model is a result, not a crash).
    """
    held = sum(r.effect is not None for r in rows)
    return {name: fit(rows, name) for name in regressors
            if held >= min_points(name, FAMILY.n_parameters)}


def untrained_boxes(rows):
    """The ``(9, 2)`` untrained (width, height) boxes, metres (:data:`TEST_FRACTIONS` of the
    ranges the training rows lifted)."""
    effects = np.array([r.effect for r in rows if r.effect is not None])
    (w0, h0), (w1, h1) = effects.min(axis=0), effects.max(axis=0)
    return np.array([(w0 + a * (w1 - w0), h0 + b * (h1 - h0))
                     for b in TEST_FRACTIONS for a in TEST_FRACTIONS])


def run_testing(scene: FourWayScene, models, body, effects: dict, targets, runner=run_many):
    """Each regressor's inverse for each target, generated and tried once in MuJoCo.

    ``effects`` maps regressor name -> fitted EffectModel. A target a model cannot
    reach inside its trained range gets the nearest mixture (the inverse warns).
    """
    planned = []
    for regressor, effect in effects.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            coefficients = effect.inverse(targets)
            predicted = effect.predict(coefficients)
        for target, c, p in zip(targets, coefficients, predicted, strict=True):
            motion = generate_motion(models, CORNERS, c, body, GENERATION_SEEDS[0])
            planned.append((regressor, target, motion,
                            estimate_grasp(body, motion.trajectory, motion.times), p))
    jobs = [trial_job(scene.height_scene(target[0]), motion, target[1])
            for _, target, motion, _, _ in planned]
    trials = runner(jobs, "four-way testing")
    return tuple(BoxTrial(*p, trial) for p, trial in zip(planned, trials, strict=True))


@cached(depends=("replication.beyond.four_way",), data=CACHE_DATA)
def run_four_way(regressors=REGRESSORS) -> FourWay:
    """Training grid, one effect model per regressor, test grid (module docstring)."""
    models = train_models(CORNERS)
    body = load_icub()
    scene = four_way_scene(body)
    rows = run_training(scene, models, body)
    effects = learn(rows, regressors)
    tests = (run_testing(scene, models, body, effects, untrained_boxes(rows)) if effects
             else ())
    return FourWay(scene, rows, effects, tests)


def csv_rows(rows, tests) -> list[dict]:
    """``data/results/four_way.csv``: training mixtures, then each regressor's test boxes."""
    out = []

    def coefficients(c):
        return {f"c_{n}": round(float(x), 4) for n, x in zip(CORNERS, c, strict=True)}

    for r in rows:
        effect = r.effect
        out.append({"split": "train", "regressor": "", **coefficients(r.motion.coefficients),
                    "width_cm": "" if effect is None else round(100 * effect[0], 2),
                    "height_cm": "" if effect is None else round(100 * effect[1], 2),
                    "outcome": "lifted" if effect is not None else "nothing lifted",
                    "predicted_width_cm": "", "predicted_height_cm": ""})
    for t in tests:
        out.append({"split": "test", "regressor": t.regressor,
                    **coefficients(t.motion.coefficients),
                    "width_cm": round(100 * t.target[0], 2),
                    "height_cm": round(100 * t.target[1], 2), "outcome": t.trial.reason,
                    "predicted_width_cm": round(100 * t.predicted[0], 2),
                    "predicted_height_cm": round(100 * t.predicted[1], 2)})
    return out


def success_rates(tests) -> dict:
    """Fraction of test boxes lifted, per regressor."""
    names = dict.fromkeys(t.regressor for t in tests)
    return {n: float(np.mean([t.trial.success for t in tests if t.regressor == n])) for n in names}
