"""Nonlinear effect models on Tables I and III (Huang 2013 Sec. IV: "higher order or nonlinear
regression may need to be employed").

For each scenario, each regressor of :data:`mimesis.effect.REGRESSORS` is fitted
to the same training runs as the paper's line (every seed,
:func:`replication.huang.experiment.run_scenario`); its leave-one-out error is
reported, and its inverse gives the coefficients for the same untrained targets
as Tables II and IV, whose motions (one per seed) are tried on the same scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mimesis import EffectModel
from mimesis.effect import REGRESSORS, min_points
from replication.huang.experiment import (
    CACHE_DATA,
    TestingRun,
    run_scenario,
    run_testing,
    train_models,
    trained_range,
)
from replication.pipeline.cache import cached
from robot.icub import load_icub


@dataclass(frozen=True)
class RegressorResult:
    """One regressor on one scenario: the fitted model and its test runs (every seed)."""

    scenario: str
    regressor: str
    effect: EffectModel
    testing: tuple[TestingRun, ...]

    @property
    def success_rate(self) -> float:
        """Fraction of the test runs that lifted the box (nan: none was tried)."""
        if not self.testing:
            return float("nan")
        return float(np.mean([run.trial.success for run in self.testing]))


def fit_regressor(training, regressor) -> EffectModel | None:
    """``regressor``'s effect model of the training runs that lifted a box; ``None`` when
    too few lifted one (:func:`mimesis.effect.min_points`) or all at one mixture."""
    held = [r for r in training if r.effect is not None]
    if (len(held) < min_points(regressor, 1)
            or len({float(r.motion.coefficients[1]) for r in held}) < 2):
        return None
    return EffectModel(regressor).fit(np.array([r.motion.coefficients for r in held]),
                                      np.array([r.effect for r in held]))


@cached(depends=("replication.beyond.regressors",), data=CACHE_DATA)
def compare_regressors(scenario_name, regressors=REGRESSORS) -> tuple[RegressorResult, ...]:
    """Every regressor on one scenario's training runs, and its inverse tried in MuJoCo.

    The linear regressor's test runs are the scenario's own (Table II or IV). A
    regressor the training runs cannot determine is left out.
    """
    result = run_scenario(scenario_name)
    models = train_models(result.scenario.primitives)
    body = load_icub()
    out = []
    for regressor in regressors:
        effect = fit_regressor(result.training, regressor)
        if effect is None:
            continue
        testing = (result.testing if regressor == "linear" else
                   run_testing(result.scenario, result.scene, models, body, effect,
                               trained_range(result.training), result.seeds))
        out.append(RegressorResult(scenario_name, regressor, effect, testing))
    return tuple(out)
