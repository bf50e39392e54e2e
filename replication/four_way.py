"""All four primitives at once: box width and height varied together (beyond Huang 2013).

The paper mixes two proto symbols per scenario and leaves "control in multiple
dimensions, through interpolation between multiple proto symbols" to future
work (Sec. IV). Here the four proto symbols (all with the same number of
states, :data:`replication.experiments.N_STATES`) are mixed over the bilinear
square of :class:`mimesis.family.BilinearSquare`, corners in the order of
:data:`CORNERS`: small (u, v) = (0, 0), big (1, 0), high (1, 1), low (0, 1).
That order follows the four primitives around the outline of their effects
(width, height) measured in Tables I and III, so the square does not fold, and
it makes the paper's two segments edges of the square: v = 0 is Table I's
small-big segment (u = c_big), v = 1 is Table III's low-high segment
(u = c_high).

Training: the mixtures of a :data:`TRAINING_GRID` x :data:`TRAINING_GRID` grid
of (u, v), each generated, estimated by forward kinematics and confirmed in
MuJoCo exactly as a Table III row (a width search at the FK centre, then a
height search with the confirmed width). A two-output
:class:`~mimesis.effect.EffectModel` maps (u, v) to (width, height).
Testing: untrained boxes at :data:`TEST_FRACTIONS` of the trained width range
times the same fractions of the trained height range (fixed before any result),
each inverted to coefficients by each regressor, generated and tried once on a
box of exactly that width with its centre at exactly that height (at the
motion's FK position).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from mimesis import BilinearSquare, EffectModel
from mimesis.effect import REGRESSORS
from replication.experiments import (
    TRIAL_SETTINGS,
    Motion,
    confirm,
    generate_motion,
)
from robot.confirmation import Confirmation, _trial
from robot.estimate import GraspEstimate, estimate_grasp
from robot.grasp import Box, TrialResult

#: The proto symbols at the corners (0, 0), (1, 0), (1, 1), (0, 1) of the square.
CORNERS = ("small_box", "big_box", "high_box", "low_box")
#: Values of u and of v in the training grid (3 x 3 = 9 mixtures, the four corners included).
TRAINING_GRID = (0.0, 0.5, 1.0)
#: Positions of the test widths and heights inside the trained ranges (3 x 3 boxes).
TEST_FRACTIONS = (0.25, 0.5, 0.75)
#: The family of the four-way mixtures.
FAMILY = BilinearSquare()


@dataclass(frozen=True)
class GridRow:
    """One training mixture: its motion, FK estimate and MuJoCo confirmations."""

    parameters: np.ndarray  #: (u, v)
    motion: Motion
    estimate: GraspEstimate
    size: Confirmation
    height: Confirmation | None

    @property
    def effect(self):
        """(width, height) metres it lifted (centres of the confirmed intervals), or None."""
        if self.height is None or self.height.reported is None:
            return None
        return np.array([self.size.reported, self.height.reported])


@dataclass(frozen=True)
class BoxTrial:
    """One untrained box: the target, the regressor's coefficients, the motion and the trial."""

    regressor: str
    target: np.ndarray  #: (width, height) metres
    motion: Motion
    estimate: GraspEstimate
    predicted: np.ndarray  #: (width, height) metres the effect model predicts
    trial: TrialResult


def training_parameters():
    """The ``(n, 2)`` (u, v) of the training grid."""
    return np.array([(u, v) for v in TRAINING_GRID for u in TRAINING_GRID])


def run_training(models, body, pool):
    """Every training mixture generated, estimated and confirmed (module docstring)."""
    rows = []
    for t in training_parameters():
        coefficients = FAMILY.coefficients(t[None])[0]
        motion = generate_motion(models, CORNERS, coefficients, body)
        estimate = estimate_grasp(body, motion.trajectory, motion.times)
        size, height = confirm("height", motion, estimate, pool)
        rows.append(GridRow(t, motion, estimate, size, height))
    return tuple(rows)


def fit(rows, regressor="linear") -> EffectModel:
    """The two-output effect model of the rows that lifted a box."""
    held = [r for r in rows if r.effect is not None]
    return EffectModel(regressor, family=FAMILY).fit(
        np.array([r.motion.coefficients for r in held]), np.array([r.effect for r in held]))


def untrained_boxes(effect: EffectModel):
    """The ``(9, 2)`` untrained (width, height) boxes, metres (:data:`TEST_FRACTIONS`)."""
    (w0, w1), (h0, h1) = effect.effect_ranges_
    return np.array([(w0 + a * (w1 - w0), h0 + b * (h1 - h0))
                     for b in TEST_FRACTIONS for a in TEST_FRACTIONS])


def run_testing(models, body, effects: dict, targets, pool):
    """Each regressor's inverse for each target, generated and tried once in MuJoCo.

    ``effects`` maps regressor name -> fitted EffectModel.
    """
    planned = []
    for regressor, effect in effects.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # unreachable targets: nearest mixture
            coefficients = effect.inverse(targets)
            predicted = effect.predict(coefficients)
        for target, c, p in zip(targets, coefficients, predicted, strict=True):
            motion = generate_motion(models, CORNERS, c, body)
            planned.append((regressor, target, motion,
                            estimate_grasp(body, motion.trajectory, motion.times), p))
    jobs = [(m.trajectory, m.times, Box.of_width(target[0]),
             np.r_[estimate.box_centre[:2], target[1]], TRIAL_SETTINGS)
            for _, target, m, estimate, _ in planned]
    trials = list(pool.map(_trial, *zip(*jobs, strict=True)))
    return tuple(BoxTrial(*p[:4], p[4], trial) for p, trial in zip(planned, trials, strict=True))


def run_four_way(models, body, pool, regressors=REGRESSORS):
    """Training grid, one effect model per regressor, test grid: ``(rows, effects, tests)``."""
    rows = run_training(models, body, pool)
    effects = {name: fit(rows, name) for name in regressors}
    tests = run_testing(models, body, effects, untrained_boxes(effects["linear"]), pool)
    return rows, effects, tests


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
                    "outcome": "lifted" if effect is not None else "nothing held",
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
