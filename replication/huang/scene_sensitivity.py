"""How the success maps move with the stand's top: the scene half of the sensitivity study.

The primary scene (:func:`replication.huang.scenarios.scenario_scene`) puts every box
on a stand whose top is :data:`~replication.huang.scenarios.STAND_FRACTION` of the
narrowest box in the squeezing direction: 1.5 cm in the size scenario, 8.3 cm in
the height scenario. That rule stays the primary result. Here the success maps
(coefficient x width, coefficient x height, the map's seed, grid and coefficients)
are run again with the top's width along the squeeze axis (y) set to each value of
:data:`STAND_TOPS`, its depth along x unchanged. The values were fixed before these
trials ran, but after the primary results were seen (the book says so):

- 4 cm, the default top of :class:`robot.grasp.Stand`, chosen there as narrower
  than the narrowest box of the earlier size range (5 cm);
- 10 cm, the diameter of the cylinder stand the project used before the scene
  rule, on which the same motions lifted 16-24 cm boxes (under the earlier,
  more lenient success test).

In the height scenario the rule's top is wider than 4 cm, so there the study
narrows the top as well as widening it.

The rule's own value is the primary map itself (no trial is repeated). A box not
wider than the stand's top cannot be squeezed without the palms landing on the
stand (:func:`robot.grasp.check_stand` refuses it); such a cell is not simulated
and gets the outcome :data:`NOT_WIDER`. Cells where a wide top gets in the way of a
narrow box show up as "hit the stand". Module of its own so that the primary
run's cache key (:mod:`replication.huang.experiment`) does not depend on it.
"""

from __future__ import annotations

from dataclasses import replace

from replication.huang.experiment import (
    CACHE_DATA,
    generate_motion,
    run_many,
    success_map,
    train_models,
    trial_job,
)
from replication.huang.scenarios import (
    COARSE_STEP,
    GENERATION_SEEDS,
    MAP_COEFFICIENTS,
    RESOLUTION,
    ScenarioScene,
    get_scenario,
    scenario_scene,
)
from replication.pipeline.cache import cached
from robot.grasp import failure
from robot.icub import load_icub

#: Widths of the stand's top along the squeeze axis, metres, besides the rule's own.
STAND_TOPS = (0.04, 0.10)
#: The outcome of a cell whose box is not wider than the stand's top (not simulated).
NOT_WIDER = "box not wider than the stand top"


def with_stand_top(scene: ScenarioScene, top_width) -> ScenarioScene:
    """``scene`` with its stand's top ``top_width`` metres wide along y (depth unchanged)."""
    top_width = float(top_width)
    if not top_width > 0:
        raise ValueError(f"a stand top must be a positive width in metres; got {top_width!r}")
    return replace(scene, stand_top=(scene.stand_top[0], top_width))


def fits(scene: ScenarioScene, value) -> bool:
    """Whether the box of a tested ``value`` (metres) is wider than ``scene``'s stand top."""
    box, _ = scene.placement(value)
    return box.width > scene.stand_top[1]


def sensitivity_values(scene: ScenarioScene, step) -> list[float]:
    """The scene's tested values every ``step`` metres (a multiple of the fine resolution)."""
    every = round(step / RESOLUTION)
    if every < 1 or abs(every * RESOLUTION - step) > 1e-9:
        raise ValueError(f"step {step!r} m is not a multiple of the {RESOLUTION} m resolution")
    return [float(v) for v in scene.values[::every]]


@cached(depends=("replication.huang.scene_sensitivity",), data=CACHE_DATA)
def scene_sensitivity(name, stand_tops=STAND_TOPS, coefficients=MAP_COEFFICIENTS,
                      seed=GENERATION_SEEDS[0], step=COARSE_STEP):
    """The success map of scenario ``name`` with each stand top of ``stand_tops`` and the rule's.

    Returns ``(stand_top, c_2, value, TrialResult)`` tuples (metres; results without
    records), the rule's top first, read from :func:`~replication.huang.experiment.success_map`
    at the same cells; ``step`` metres is the maps' grid step (the primary map's 2 cm).
    """
    scenario = get_scenario(name)
    body = load_icub()
    scene = scenario_scene(scenario, body)
    values = sensitivity_values(scene, step)
    kept = {round(v, 9) for v in values}
    rule = scene.stand_top[1]
    cells = [(rule, c2, v, t) for c2, v, t in success_map(name, coefficients, seed)
             if round(v, 9) in kept]
    models = train_models(scenario.primitives)
    motions = {c2: generate_motion(models, scenario.primitives, (1 - c2, c2), body, seed)
               for c2 in coefficients}
    planned = [(float(top), float(c2), v) for top in stand_tops for c2 in coefficients
               for v in values]
    scenes = {top: with_stand_top(scene, top) for top in stand_tops}
    tried = [p for p in planned if fits(scenes[p[0]], p[2])]
    trials = iter(run_many([trial_job(scenes[top], motions[c2], v) for top, c2, v in tried],
                           "scene sensitivity"))
    for top, c2, v in planned:
        result = (replace(next(trials), record=None) if fits(scenes[top], v)
                  else failure(NOT_WIDER))
        cells.append((top, c2, v, result))
    return cells
