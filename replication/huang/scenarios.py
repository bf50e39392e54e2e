"""The two scenarios of Huang 2013 Sec. III and everything fixed before any trial runs.

Box size (Tables I-II) and box height (Tables III-IV): which primitives are mixed,
which quantity is varied, the seeds, the coefficients, the grids of every success
set and the rule that fixes each scenario's one scene (:func:`scenario_scene`). The
experiment itself is :mod:`replication.huang.experiment`; the physics variants and
the threshold factors, also fixed before the results, are in
:mod:`replication.huang.robustness` and :mod:`replication.huang.thresholds`. The
paper's test values (27, 30, 36, 40 cm in its trained 25-43 cm; 50, 55, 60, 63 cm in
49-64 cm) are moved to the same relative positions inside our own trained ranges,
because our robot's ranges are not the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot.confirmation import grid
from robot.demonstrations import load_primitive, load_scenes
from robot.estimate import estimate_grasp
from robot.grasp import Box, Stand, TrialSettings, arm_reach
from robot.human import ANTHROPOMETRY, BODY_HEIGHT
from robot.icub import load_icub
from robot.kinematics import Body

#: States per proto symbol. Huang 2013 uses ten, "determined by five-fold cross
#: validation"; chapter 3 runs that cross-validation on our demonstrations.
N_STATES = 10
#: Sampled motions averaged into one generated motion (Huang 2013 Sec. II-D; the
#: reference C++ code also uses 30).
N_SAMPLES = 30
#: Seeds of the generation, fixed before any trial: every mixture is generated once
#: per seed, with the same seeds for every mixture, so that a table's rows differ by
#: their coefficients and the spread over seeds shows what the draw alone changes.
#: ``python -m replication reproduce --seeds N`` runs more.
GENERATION_SEEDS = (0, 1, 2, 3, 4)
#: Coefficients of the first primitive in the training rows (Tables I and III).
TRAINING_COEFFICIENTS = (0.0, 0.2, 0.5, 0.8, 1.0)
#: Coefficients of the second primitive in the success maps.
MAP_COEFFICIENTS = tuple(round(0.1 * k, 1) for k in range(11))
#: Every MuJoCo trial of the experiments. A generated motion may pass a joint limit
#: (the paper warns of it for extrapolation); the robot's position control cannot
#: go there, so the set-points are clipped, and each motion's and each trial's
#: ``violations`` report where and by how much. The tables are judged with the
#: success test restated from the paper's words (:mod:`robot.grasp`); the absolute-tilt
#: test the project used before re-judges the same records
#: (:func:`~replication.huang.thresholds.rejudged`), and the positive controls
#: (:mod:`replication.huang.controls`) calibrate both.
TRIAL_SETTINGS = TrialSettings(clip=True)
#: Fine resolution of every success set, metres (the issue's 5 mm).
RESOLUTION = 0.005
#: Fine steps between the points of the coarse scan that starts every success set
#: (2 cm): a run of successes, or a gap, shorter than that can be missed
#: (:func:`robot.confirmation.success_set`). The success maps use the same step.
COARSE = 4
COARSE_STEP = COARSE * RESOLUTION
#: The grids searched, metres. Box widths from a box the palms can just pinch to
#: one whose faces lie at the arms' reach (0.38 m from the shoulders) at the scene's
#: distance; box-centre heights from below the iCub's waist to above its head (a box
#: the arms cannot reach there is an "out of reach" failure, not simulated).
WIDTH_RANGE = (0.02, 0.50)
HEIGHT_RANGE = (0.30, 1.10)
#: The stand's top, as a fraction of the narrowest box it carries in the squeezing
#: direction (and of the box depth along x): narrower than every box tested, so that
#: palms closing on a box can never land on the stand instead.
STAND_FRACTION = 0.75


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


def get_scenario(name) -> Scenario:
    """The scenario called ``name`` (``"size"`` or ``"height"``), or a ValueError naming it."""
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose one of {sorted(SCENARIOS)}")
    return SCENARIOS[name]


# --- The scene of a scenario: fixed by a rule, before any trial -------------------------


def body_scale() -> float:
    """The iCub's size relative to the demonstrator: the ratio of their shoulder heights.

    The iCub's shoulders stand about 0.79 m above its soles, the demonstrator's
    0.818 x 1.75 m (Winter's anthropometry, :mod:`robot.human`).
    """
    shoulders, _ = arm_reach()
    return float(shoulders[:, 2].mean() / (ANTHROPOMETRY["shoulder_height"] * BODY_HEIGHT))


@dataclass(frozen=True)
class ScenarioScene:
    """The one scene of a scenario, the same for every row, motion and seed.

    The box is ``depth`` x width x ``height`` metres; in the size scenario its
    width is the tested value and its centre is fixed at ``centre``; in the
    height scenario the width is ``width`` and the tested value is the centre's
    height above the floor, ``centre[2]`` being unused. The stand is a post under
    the box centre, from the floor to the box bottom, with a ``stand_top``
    (x, y) metres narrower than every box it carries. ``values`` is the grid of
    tested widths or heights, metres.
    """

    quantity: str
    depth: float
    height: float
    width: float | None
    centre: np.ndarray
    stand_top: tuple[float, float]
    value_range: tuple[float, float]

    @property
    def values(self) -> np.ndarray:
        """The fine grid of tested values, metres."""
        return grid(self.value_range)

    def stand(self, centre) -> Stand:
        """The stand under a box ``centre`` (3,) metres."""
        return Stand(position=tuple(np.asarray(centre, dtype=float)[:2]), top=self.stand_top)

    def placement(self, value) -> tuple[Box, np.ndarray]:
        """The box and its centre (3,) metres for a tested width or height ``value``."""
        value = float(value)
        if self.quantity == "size":
            return Box(size=(self.depth, value, self.height)), self.centre.copy()
        return Box(size=(self.depth, self.width, self.height)), np.r_[self.centre[:2], value]


def scenario_scene(scenario: Scenario, body: Body | None = None, data_dir=None) -> ScenarioScene:
    """The scene rule, stated before any trial and independent of the motion under test.

    - **Box dimensions** are the demonstrated boxes scaled to the iCub by
      :func:`body_scale` (the paper's human boxes for a human body, ours for the
      iCub): the mean of the scenario's two demonstrated boxes. In the size
      scenario the width is the tested value (depth and height from the two
      boxes); in the height scenario the width is the scaled demonstrated width.
    - **Box position** is where the iCub's own palms meet when it replays the
      demonstrations of the two primitives: the mean of the forward-kinematics
      box centres (:func:`robot.estimate.estimate_grasp`) over all their training
      recordings, on the robot's midplane (y = 0). The size scenario keeps the
      whole centre; the height scenario keeps its distance (x) and tests heights.
    - **The stand** reaches from the floor to the box bottom, under the box
      centre, with a top :data:`STAND_FRACTION` of the narrowest box in the
      squeezing direction (and of the box depth along x).
    """
    body = body if body is not None else load_icub()
    scale = body_scale()
    demonstrated = load_scenes(data_dir)["primitives"]
    boxes = np.array([demonstrated[p]["box_size_m"] for p in scenario.primitives]) * scale
    depth, width, height = boxes.mean(axis=0)
    centres = []
    for name in scenario.primitives:
        demos = load_primitive(name, data_dir)
        centres += [estimate_grasp(body, q, t).box_centre
                    for q, t in zip(demos.sequences, demos.times, strict=True)]
    centre = np.mean(centres, axis=0)
    centre[1] = 0.0
    if scenario.quantity == "size":
        narrowest = WIDTH_RANGE[0]
        return ScenarioScene("size", float(depth), float(height), None, centre,
                             (float(STAND_FRACTION * depth), STAND_FRACTION * narrowest),
                             WIDTH_RANGE)
    return ScenarioScene("height", float(depth), float(height), float(width), centre,
                         (float(STAND_FRACTION * depth), float(STAND_FRACTION * width)),
                         HEIGHT_RANGE)


