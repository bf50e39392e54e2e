"""Physics robustness: every final row of Tables I-IV re-run under physics and box variants."""

from __future__ import annotations

from dataclasses import dataclass, replace

from replication.huang.experiment import (
    CACHE_DATA,
    CACHE_DEPENDS,
    ScenarioResult,
    effects_by_mixture,
    run_many,
    run_scenario,
    trial_job,
)
from replication.huang.scenarios import GENERATION_SEEDS, TRIAL_SETTINGS
from replication.pipeline.cache import cached
from robot.support import support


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
    """A trial's arguments (:func:`~replication.huang.experiment.trial_job`) under ``variant``."""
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


