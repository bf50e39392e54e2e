"""The paper's claims about Tables I-IV, judged by rules fixed before the results."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from replication.huang.controls import (
    gate,
)
from replication.huang.effect_lines import CM, paper_effect_summary
from replication.huang.experiment import (
    ScenarioResult,
    effects_by_mixture,
    fk_value,
)
from replication.huang.scenarios import TRIAL_SETTINGS
from replication.huang.thresholds import rejudged
from robot.grasp import TESTS


def scenario_facts(result: ScenarioResult) -> dict:
    """The numbers chapter 8's summary states about one scenario (lengths in cm).

    ``held``: training runs (mixture x seed) with an effect, of ``n_training``;
    ``mixtures_held``: mixtures that lifted a box in every seed, of ``n_mixtures``;
    ``monotone``: the per-mixture medians change monotonically with c_2;
    ``lifted``: test runs (target x seed) that lifted their target box, of ``n_testing``;
    ``targets_all_seeds``: targets lifted in every seed, of ``n_targets``;
    ``fk_gap_cm``: median of effect minus FK estimate over the held training runs.
    """
    quantity = result.scenario.quantity
    grouped = effects_by_mixture(result.training)
    medians = [np.median(e) for e in grouped.values() if e]
    steps = np.diff(medians)
    held = [r for r in result.training if r.effect is not None]
    n_seeds = len(result.seeds)
    targets = sorted({t.target for t in result.testing})
    per_target = [sum(r.trial.success for r in result.testing if r.target == t) for t in targets]
    return {
        "scenario": result.scenario.name,
        "n_training": len(result.training),
        "held": len(held),
        "n_mixtures": len(grouped),
        "mixtures_held": sum(len(e) == n_seeds for e in grouped.values()),
        "monotone": bool(len(steps) and (np.all(steps >= 0) or np.all(steps <= 0))),
        "n_testing": len(result.testing),
        "lifted": sum(r.trial.success for r in result.testing),
        "n_targets": len(targets),
        "targets_all_seeds": sum(n == n_seeds for n in per_target),
        "fk_gap_cm": (None if not held else round(float(np.median(
            [r.effect - fk_value(quantity, r.estimate) for r in held])) * CM, 1)),
    }


def verdict(k: int, n: int) -> str:
    """The rule, fixed before the results: a claim holds if it holds in every case counted,
    partly if in at least half of them, else not."""
    if n == 0:
        raise ValueError("a verdict needs at least one case")
    if k == n:
        return "holds"
    return f"partly ({k} of {n})" if 2 * k >= n else f"does not hold ({k} of {n})"


def fk_trend(result: ScenarioResult) -> dict:
    """The FK estimate against the coefficient over every training motion (no MuJoCo).

    ``medians_cm``: the per-mixture median FK value, in coefficient order; ``monotone``:
    they change monotonically with c_2; ``slope_cm`` and ``r2``: the least-squares line
    of FK value (cm) on c_2 over every motion and its R^2.
    """
    quantity = result.scenario.quantity
    c2 = np.array([float(r.motion.coefficients[1]) for r in result.training])
    fk = np.array([fk_value(quantity, r.estimate) * CM for r in result.training])
    keys = sorted(set(np.round(c2, 6)))
    medians = [float(np.median(fk[np.round(c2, 6) == k])) for k in keys]
    steps = np.diff(medians)
    slope, intercept = np.polyfit(c2, fk, 1)
    residual = fk - (slope * c2 + intercept)
    total = float(((fk - fk.mean()) ** 2).sum())
    return {"medians_cm": medians,
            "monotone": bool(len(steps) and (np.all(steps >= 0) or np.all(steps <= 0))),
            "slope_cm": float(slope),
            "r2": 1.0 - float((residual ** 2).sum()) / total if total > 0 else float("nan")}


def paper_claims(result: ScenarioResult, robust, controls=None, tests=TESTS) -> list[dict]:
    """The paper's claims about one scenario, under each success test, with our counts.

    ``robust`` is :func:`replication.huang.robustness.robustness` of the same scenario and
    ``controls`` its :func:`replication.huang.controls.controls` (None: not gated); ``tests`` the
    success tests to judge under (default both of :data:`~robot.grasp.TESTS`). A claim
    that needs MuJoCo is "not testable" under a test whose positive controls fail in the
    tables' scene (:func:`replication.huang.controls.gate`), naming them; otherwise
    :func:`verdict` decides. The tables' own test judges the trials as run; the other
    re-judges their records (:func:`~replication.huang.thresholds.rejudged`); the
    robustness re-runs keep no records, so their rows are under the tables' test only.
    The motion-level claim (the FK estimate follows the coefficient) needs no contact
    simulation and is not gated.
    """
    paper_slope = paper_effect_summary(result.scenario.name)["slope_cm"]
    trend = fk_trend(result)
    sign = "+" if paper_slope > 0 else "-"
    rows = [{"scenario": result.scenario.name, "test": "none (kinematics)",
             "claim": "the FK estimate moves monotonically with the coefficient, in the "
                      "paper's direction",
             "ours": f"medians {trend['medians_cm'][0]:.1f} to {trend['medians_cm'][-1]:.1f} "
                     f"cm, {'monotone' if trend['monotone'] else 'not monotone'}; line "
                     f"{trend['slope_cm']:+.1f} cm, R^2 {trend['r2']:.2f} (paper's effect "
                     f"line {sign})",
             "verdict": verdict(int(trend["monotone"] and np.sign(trend["slope_cm"])
                                    == np.sign(paper_slope)), 1)}]
    for test in tests:
        judged = (result if test == TRIAL_SETTINGS.test else
                  rejudged(result, replace(TRIAL_SETTINGS, test=test)))
        failed = [] if controls is None else gate(controls, "tables", "nominal", test)
        for claim, k, n, text in _claim_counts(judged, robust if test == TRIAL_SETTINGS.test
                                               else (), paper_slope):
            rows.append({"scenario": result.scenario.name, "test": test, "claim": claim,
                         "ours": text,
                         "verdict": ("not testable: positive controls failed ("
                                     + "; ".join(failed) + ")") if failed else verdict(k, n)})
    return rows


def _claim_counts(result: ScenarioResult, robust, paper_slope):
    """``(claim, k, n, text)`` of each MuJoCo claim of :func:`paper_claims`."""
    facts = scenario_facts(result)
    training, testing = result.scenario.tables
    variants = [r for r in robust if r.variant != "nominal"]
    names = sorted({r.variant for r in variants})
    rows = [
        ("every training mixture lifts a box", facts["held"], facts["n_training"],
         f"{facts['held']} of {facts['n_training']} runs (mixture x seed)"),
        ("the effect is monotone in the coefficient, in the paper's direction",
         int(result.effect is not None and facts["monotone"]
             and np.sign(result.effect.coef_) == np.sign(paper_slope)), 1,
         "no line learned" if result.effect is None else
         f"medians {'monotone' if facts['monotone'] else 'not monotone'}, slope "
         f"{result.effect.coef_ * CM:+.1f} cm (paper {paper_slope:+.1f} cm)"),
        ("the motions from the inverted line lift the untrained boxes", facts["lifted"],
         max(facts["n_testing"], 1),
         ("not tested: no line learned" if result.effect is None else
          "not tested: no test motions were run (the tables' test learned no line)")
         if not facts["n_testing"] else
         f"{facts['lifted']} of {facts['n_testing']} runs (target x seed)"),
    ]
    for table in (training, testing):
        trials = [r.trial for r in variants if r.table == table]
        if trials:
            k = sum(t.success for t in trials)
            rows.append((f"Table {('I', 'II', 'III', 'IV')[table - 1]}'s final rows lift under "
                         "the physics variants", k, len(trials),
                         f"{k} of {len(trials)} (row x seed x {len(names)} variants)"))
    return rows
