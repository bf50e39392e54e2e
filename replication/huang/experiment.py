"""The Table I-IV experiments: what mixed motions do on the iCub (Huang 2013 Sec. II-E, III).

This module ties the body-agnostic Mimesis Model (:mod:`mimesis`) to a body
(:mod:`robot`). For each scenario, two proto symbols trained on the human
demonstrations are mixed with the paper's coefficients, a motion is generated
from each mixture with each of :data:`GENERATION_SEEDS`, and the iCub replays it
in one scene fixed for the whole scenario (:func:`scenario_scene`): MuJoCo finds
every box width (or height) the motion lifts (its success set), and the motion's
effect is one statistic of that set (:func:`effect_of`). A line is fitted from
coefficient to effect over every seed's points; for untrained boxes the line gives
coefficients, and the motions generated with them (one per seed) are tried on
boxes of exactly those sizes or heights (testing, Tables II and IV).

Everything that decides a number is fixed here before any trial runs: the scene
rule, the seeds, the statistic, the grids, the physics variants and the
threshold factors. The paper's test values (27, 30, 36, 40 cm in its trained
25-43 cm; 50, 55, 60, 63 cm in 49-64 cm) are moved to the same relative positions
inside our own trained ranges, because our robot's ranges are not the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from mimesis import EffectModel, LeftToRightHMM, generate, interpolate
from replication.compute import cached, parallel_map
from replication.paper import paper_table
from robot.confirmation import grid, success_sets
from robot.demonstrations import (  # SAMPLE_RATE_HZ: of every generated motion too
    DATA_DIR,
    PRIMITIVES,
    SAMPLE_RATE_HZ,
    load_primitive,
    load_scenes,
)
from robot.estimate import GraspEstimate, estimate_grasp
from robot.grasp import Box, Stand, TrialSettings, arm_reach, judge, trial
from robot.human import ANTHROPOMETRY, BODY_HEIGHT
from robot.icub import load_icub
from robot.kinematics import Body, LimitViolation
from robot.support import support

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
#: go there, so the set-points are clipped, and :attr:`Motion.violations` and each
#: trial's ``violations`` report where and by how much. The tables are judged with the
#: success test they were first computed with (``"absolute tilt"``); the restated test of
#: :mod:`robot.grasp` re-judges the same records (:func:`rejudged`) and the positive
#: controls (:mod:`replication.controls`) calibrate both.
TRIAL_SETTINGS = TrialSettings(clip=True, test="absolute tilt")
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
#: Threshold factors of the sensitivity study: each success threshold moved by -50 %
#: and +50 %, one at a time, on the recorded trials.
THRESHOLD_FACTORS = (0.5, 1.5)
#: The success thresholds of :class:`~robot.grasp.TrialSettings` the study moves.
THRESHOLDS = ("min_lift", "max_slip", "max_tilt")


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
CACHE_DEPENDS = ("replication.experiments",)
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


# --- Physics robustness of the final rows ---------------------------------------------


@dataclass(frozen=True)
class Variant:
    """A change of the physics or of the box, and what a failure under it would say.

    ``physics`` holds :class:`~robot.scene.Physics` fields to replace; the box's
    mass and friction are multiplied by ``mass_factor`` and ``friction_factor``.
    """

    name: str
    physics: tuple = ()
    mass_factor: float = 1.0
    friction_factor: float = 1.0
    meaning: str = ""


#: Passive damping of the arm joints in the "arm damping" variant, N m s / rad: five
#: times the iCub model's own 1.0 (its URDF), against the arm servos' kp of 60 N m / rad.
ARM_DAMPING = 5.0
#: The variants every final row is re-run under, fixed before the results.
VARIANTS = (
    Variant("noslip 0", (("noslip_iterations", 0),),
            meaning="soft contacts creep without the no-slip pass: a failure here only is "
                    "the solver's, not the grasp's"),
    Variant("noslip 50", (("noslip_iterations", 50),),
            meaning="a stricter no-slip pass: a grasp that fails here leans on solver slack"),
    Variant("pyramidal cone", (("cone", "pyramidal"),),
            meaning="another friction-cone model: a failure says the outcome hangs on it"),
    Variant("1 ms step", (("timestep", 0.001),),
            meaning="half the time step: a failure says the outcome is a discretisation effect"),
    Variant("arm damping", (("arm_damping", ARM_DAMPING),),
            meaning="five times the model's arm-joint damping: a failure says the grasp needs "
                    "arms that follow their set-points briskly"),
    Variant("undamped arms", (("arm_damping", 0.0),),
            meaning="no arm-joint damping at all: a failure says the grasp needs the model's "
                    "damping to keep the servos from overshooting into the box"),
    Variant("non-arm joints as servos", (("held_joints", "servo"),),
            meaning="torso, legs, head and wrists held by stiff servos instead of welds: a "
                    "failure says the grasp needs a perfectly rigid body"),
    Variant("compliant wrists", (("held_joints", "compliant wrists"),),
            meaning="the six wrist joints as passive spring-dampers (7.9 N m/rad, the URDF's "
                    "1 N m s/rad), giving under the squeeze as the paper's robot's wrists did: "
                    "a failure says the grasp needs rigid wrists"),
    Variant("box mass x2", mass_factor=2.0,
            meaning="a heavier box: a failure says the squeeze holds the nominal box only"),
    Variant("friction x0.5", friction_factor=0.5,
            meaning="a more slippery box: a failure says the grip relies on high friction"),
)


def variant_job(job: tuple, variant: Variant) -> tuple:
    """A trial's arguments (:func:`trial_job`) under ``variant``."""
    trajectory, times, box, centre, stand, settings = job
    box = replace(box, mass=box.mass * variant.mass_factor,
                  friction=box.friction * variant.friction_factor)
    settings = replace(settings, physics=replace(settings.physics, **dict(variant.physics)))
    return trajectory, times, box, centre, stand, settings


@dataclass(frozen=True)
class RobustnessTrial:
    """One final row (``table``, ``row``, ``seed``) at ``value`` metres under ``variant``.

    ``trial`` is kept without its record; ``support`` is what carried the box in the final
    hold (:func:`robot.support.support`, read from the record) if it was lifted, else None.
    """

    variant: str
    table: int
    row: int
    seed: int
    value: float
    trial: object
    support: object = None


def final_rows(result: ScenarioResult):
    """``(table, row, seed, value, job)`` of every final row: each training run at its effect,
    each test run at its target."""
    training, testing = result.scenario.tables
    mixtures = list(effects_by_mixture(result.training))
    targets = sorted({t.target for t in result.testing})
    rows = [(training, mixtures.index(round(float(r.motion.coefficients[1]), 6)) + 1,
             r.motion.seed, r.effect, trial_job(result.scene, r.motion, r.effect))
            for r in result.training if r.effect is not None]
    rows += [(testing, targets.index(r.target) + 1, r.motion.seed, r.target,
              trial_job(result.scene, r.motion, r.target)) for r in result.testing]
    return rows


@cached(depends=CACHE_DEPENDS, data=CACHE_DATA)
def robustness(name, seeds=GENERATION_SEEDS, variants=VARIANTS) -> list[RobustnessTrial]:
    """Every final row of a scenario re-run under every variant (plus the nominal physics)."""
    rows = final_rows(run_scenario(name, seeds))
    plan = [(Variant("nominal"), row) for row in rows]
    plan += [(variant, row) for variant in variants for row in rows]
    trials = run_many([variant_job(row[4], variant) for variant, row in plan], "robustness")
    return [RobustnessTrial(variant.name, table, row, seed, value, replace(result, record=None),
                            support(result.record, TRIAL_SETTINGS.min_hold)
                            if result.success else None)
            for (variant, (table, row, seed, value, _)), result in zip(plan, trials, strict=True)]


# --- Threshold sensitivity: the recorded trials re-judged -----------------------------


def threshold_variants(settings: TrialSettings = TRIAL_SETTINGS):
    """``(threshold, factor, settings)`` for each of :data:`THRESHOLDS` moved by each factor."""
    return [(name, factor, replace(settings, **{name: getattr(settings, name) * factor}))
            for name in THRESHOLDS for factor in THRESHOLD_FACTORS]


def _rejudge(result, settings):
    return result if result.record is None else judge(result.record, settings)


def rejudged(result: ScenarioResult, settings: TrialSettings) -> ScenarioResult:
    """``result`` with every recorded trial judged again under ``settings``, no new trial.

    Success sets are recomputed from the tried values (an edge that moves between
    two tried values is located to them only); the line is refitted to the new
    effects (``effect`` is None when fewer than three remain); the test trials are
    re-judged on the same targets.
    """
    training = []
    for run in result.training:
        results = {v: _rejudge(r, settings) for v, r in run.results.items()}
        found = success_runs(list(results), [r.success for r in results.values()])
        training.append(replace(run, results=results, runs=tuple(found),
                                effect=effect_of(found, fk_value(result.scenario.quantity,
                                                                 run.estimate))))
    testing = tuple(replace(run, trial=_rejudge(run.trial, settings)) for run in result.testing)
    effect = learn(training)
    return replace(result, training=tuple(training), effect=effect, testing=testing)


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
