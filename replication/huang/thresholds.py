"""Threshold sensitivity: the recorded trials of a scenario re-judged with moved thresholds."""

from __future__ import annotations

from dataclasses import replace

from replication.huang.experiment import ScenarioResult, effect_of, fk_value, learn, success_runs
from replication.huang.scenarios import TRIAL_SETTINGS
from robot.grasp import TrialSettings, judge

#: Threshold factors of the sensitivity study: each success threshold moved by -50 %
#: and +50 %, one at a time, on the recorded trials.
THRESHOLD_FACTORS = (0.5, 1.5)
#: The success thresholds of :class:`~robot.grasp.TrialSettings` the study moves, by the
#: success test that reads them: the restated test limits the box's turn in the palms,
#: the absolute-tilt test its tilt from the vertical.
THRESHOLDS = {"restated": ("min_lift", "max_slip", "max_turn"),
              "absolute tilt": ("min_lift", "max_slip", "max_tilt")}


def threshold_variants(settings: TrialSettings = TRIAL_SETTINGS):
    """``(threshold, factor, settings)`` for each threshold of ``settings``' test
    (:data:`THRESHOLDS`) moved by each factor."""
    return [(name, factor, replace(settings, **{name: getattr(settings, name) * factor}))
            for name in THRESHOLDS[settings.test] for factor in THRESHOLD_FACTORS]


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

