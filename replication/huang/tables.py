"""Tables I-IV and their companions as rows: our values beside the paper's, for book and CSV.

Each function turns what :mod:`replication.huang.experiment` computes into the rows
of one table; the notebooks show those rows as Markdown and
:func:`replication.pipeline.output.write_csv` writes the same rows to ``data/results/``.
Lengths are in centimetres, as in the paper. Over seeds, a training row gives the median
and range of the effect, a testing row the number of seeds whose motion lifted the target
box.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from replication.huang.controls import (
    CONTROL_COLUMNS,
)
from replication.huang.effect_lines import CM
from replication.huang.experiment import (
    ScenarioResult,
    effects_by_mixture,
    fk_value,
)
from replication.huang.paper import paper_effect, paper_table
from replication.huang.scenarios import SCENARIOS, TRIAL_SETTINGS
from replication.huang.scene_sensitivity import NOT_WIDER
from replication.huang.thresholds import rejudged, threshold_variants
from replication.pipeline.notebook import markdown_table
from robot.palm_arrival import palm_arrival
from robot.support import support


def _cm(value):
    return None if value is None else round(float(value) * CM, 1)


def runs_text(runs) -> str:
    """Every run of successes as text, e.g. ``"6.0-8.5; 10.0-17.5"`` cm, or ``"none"``."""
    return "; ".join(f"{lo * CM:.1f}-{hi * CM:.1f}" for lo, hi in runs) or "none"


def _mixture(primitives, coefficients):
    """The table columns of a mixture: one rounded coefficient per primitive."""
    return {f"c_{name}": round(float(c), 3) for name, c in zip(primitives, coefficients,
                                                             strict=True)}


def _excursions(motion):
    """The joint-limit excursions of a generated motion (clipped in MuJoCo), or "none"."""
    return "; ".join(str(v) for v in motion.violations) or "none"


def seeds_rows(result: ScenarioResult) -> list[dict]:
    """``seeds.csv``: one row per table, row and seed; effect (training) or outcome (testing)."""
    scenario = result.scenario
    training, testing = scenario.tables
    rows = []
    mixtures = list(effects_by_mixture(result.training))
    for run in result.training:
        rows.append({
            "scenario": scenario.name, "table": training,
            "row": mixtures.index(round(float(run.motion.coefficients[1]), 6)) + 1,
            "seed": run.motion.seed,
            **_mixture(("first", "second"), run.motion.coefficients),
            "target_cm": None,
            "fk_estimate_cm": _cm(fk_value(scenario.quantity, run.estimate)),
            "runs_cm": runs_text(run.runs), "effect_cm": _cm(run.effect), "outcome": None,
            "trials": run.trials, "blind_trials": run.blind_trials,
            "limit_excursions": _excursions(run.motion),
        })
    targets = sorted({t.target for t in result.testing})
    for run in result.testing:
        rows.append({
            "scenario": scenario.name, "table": testing, "row": targets.index(run.target) + 1,
            "seed": run.motion.seed,
            **_mixture(("first", "second"), run.motion.coefficients),
            "target_cm": _cm(run.target),
            "fk_estimate_cm": _cm(fk_value(scenario.quantity, run.estimate)),
            "runs_cm": None, "effect_cm": None, "outcome": run.trial.reason,
            "trials": 1, "blind_trials": 1, "limit_excursions": _excursions(run.motion),
        })
    return rows


def training_rows(result: ScenarioResult) -> list[dict]:
    """Table I (size) or III (height): one dict per mixture, aggregated over the seeds."""
    scenario = result.scenario
    paper = paper_table(scenario.tables[0])
    grouped = effects_by_mixture(result.training)
    rows = []
    for (c2, effects), paper_c, paper_value in zip(grouped.items(), paper.coefficients,
                                                   paper.values_cm, strict=True):
        runs = [r for r in result.training if round(float(r.motion.coefficients[1]), 6) == c2]
        if not np.isclose(paper_c[1], c2):
            raise ValueError(f"mixture c_2 = {c2} is not the paper's {paper_c[1]} of "
                             f"{paper.name}")
        fk = [fk_value(scenario.quantity, r.estimate) for r in runs]
        rows.append({
            **_mixture(scenario.primitives, (1 - c2, c2)),
            "fk_median_cm": _cm(np.median(fk)),
            "seeds_lifted": len(effects),
            "n_seeds": len(runs),
            "effect_median_cm": _cm(np.median(effects)) if effects else None,
            "effect_min_cm": _cm(min(effects)) if effects else None,
            "effect_max_cm": _cm(max(effects)) if effects else None,
            "paper_cm": float(paper_value),
            "trials": sum(r.trials for r in runs),
            "blind_trials": sum(r.blind_trials for r in runs),
            "seeds_with_excursions": sum(bool(r.motion.violations) for r in runs),
        })
    return rows


def testing_rows(result: ScenarioResult) -> list[dict]:
    """Table II (size) or IV (height): one dict per target, counted over the seeds."""
    scenario = result.scenario
    first, second = scenario.primitives
    paper = paper_table(scenario.tables[1])
    if not result.testing:  # no line was learned: nothing to test
        return [{"paper_target_cm": float(value), "target_cm": None,
                 f"c_{first}": None, f"c_{second}": None,
                 f"paper_c_{first}": float(c[0]), f"paper_c_{second}": float(c[1]),
                 "seeds_lifted": 0, "n_seeds": 0, "outcomes": "not tested: no line learned",
                 "lift_median_cm": None, "seeds_with_excursions": 0}
                for value, c in zip(paper.values_cm, paper.coefficients, strict=True)]
    targets = sorted({t.target for t in result.testing})
    rows = []
    for target, paper_c in zip(targets, paper.coefficients, strict=True):
        runs = [r for r in result.testing if r.target == target]
        reasons = Counter(r.trial.reason for r in runs)
        lifts = [r.trial.lift for r in runs if r.trial.success]
        rows.append({
            "paper_target_cm": _cm(runs[0].paper_target),
            "target_cm": _cm(target),
            **_mixture((first, second), runs[0].motion.coefficients),
            f"paper_c_{first}": float(paper_c[0]),
            f"paper_c_{second}": float(paper_c[1]),
            "seeds_lifted": reasons.get("lifted", 0),
            "n_seeds": len(runs),
            "outcomes": "; ".join(f"{reason} {n}" for reason, n in sorted(reasons.items())),
            "lift_median_cm": _cm(np.median(lifts)) if lifts else None,
            "seeds_with_excursions": sum(bool(r.motion.violations) for r in runs),
        })
    return rows


def paper_self_check(scenario_name: str) -> list[dict]:
    """The paper checked against itself: its testing table recomputed from its training table.

    The paper's own line (:func:`~replication.huang.paper.paper_effect`) inverted at its
    printed targets gives coefficients, beside the coefficients the paper printed.
    """
    scenario = SCENARIOS[scenario_name]
    training, testing = (paper_table(n) for n in scenario.tables)
    effect = paper_effect(scenario.tables[0])
    first, second = training.labels
    rows = []
    for target, printed, recomputed in zip(testing.values_cm, testing.coefficients,
                                           effect.inverse(testing.values_cm), strict=True):
        rows.append({
            "target_cm": float(target),
            f"paper_c_{first}": float(printed[0]),
            f"paper_c_{second}": float(printed[1]),
            "paper_sum": round(float(printed.sum()), 3),
            f"refit_c_{first}": round(float(recomputed[0]), 3),
            f"refit_c_{second}": round(float(recomputed[1]), 3),
            f"difference_c_{second}": round(float(printed[1] - recomputed[1]), 3),
        })
    return rows


#: The columns of ``robustness.csv``.
ROBUSTNESS_COLUMNS = ("variant", "table", "row", "seed", "target_cm", "outcome",
                      "hand_stand_contact", "arm_stand_contact")


def robustness_rows(robustness) -> list[dict]:
    """``robustness.csv``: one row per variant, table, row and seed, with the outcome.

    ``robustness`` is what :func:`replication.huang.robustness.robustness` returns.
    """
    return [{"variant": r.variant, "table": r.table, "row": r.row, "seed": r.seed,
             "target_cm": _cm(r.value), "outcome": r.trial.reason,
             "hand_stand_contact": r.trial.hand_stand, "arm_stand_contact": r.trial.arm_stand}
            for r in robustness]


#: The columns of ``robustness_counts.csv``.
COUNTS_COLUMNS = ("variant", "table", "lifted", "trials", "failures")


#: The header of every results file that may have no rows (nothing lifted, nothing re-run).
CSV_COLUMNS = {"robustness.csv": ROBUSTNESS_COLUMNS, "robustness_counts.csv": COUNTS_COLUMNS,
               "controls.csv": CONTROL_COLUMNS}


def robustness_counts(robustness) -> list[dict]:
    """Per variant and table: how many of the rows (all seeds) succeed, and the failure reasons."""
    grouped: dict[tuple, list] = {}
    for r in robustness:
        grouped.setdefault((r.variant, r.table), []).append(r.trial)
    rows = []
    for (variant, table), trials in grouped.items():
        reasons = Counter(t.reason for t in trials if not t.success)
        rows.append({"variant": variant, "table": table,
                     "lifted": sum(t.success for t in trials), "trials": len(trials),
                     "failures": "; ".join(f"{k} {n}" for k, n in sorted(reasons.items()))
                     or "none"})
    return rows


def map_rows(success_map, quantity) -> list[dict]:
    """``success_map_size.csv`` / ``success_map_height.csv``: one row per map cell."""
    column = "width_cm" if quantity == "size" else "height_cm"
    return [{"coefficient": round(float(c), 3), column: _cm(value),
             "outcome": "lifted" if trial.success else "not lifted", "reason": trial.reason}
            for c, value, trial in success_map]


def sensitivity_rows(cells, scenario_name) -> list[dict]:
    """``scene_sensitivity.csv``: one row per stand top and map cell (cm), with the outcome.

    ``cells`` are :func:`replication.huang.scene_sensitivity.scene_sensitivity`'s tuples.
    """
    return [{"scenario": scenario_name, "stand_top_cm": round(top * CM, 2),
             "coefficient": round(float(c), 3), "value_cm": _cm(value),
             "outcome": ("not tried" if trial.reason == NOT_WIDER
                         else "lifted" if trial.success else "not lifted"),
             "reason": trial.reason}
            for top, c, value, trial in cells]


def sensitivity_counts(cells, scenario_name) -> list[dict]:
    """Per stand top: cells lifted, cells tried, cells not tried (box not wider than the top),
    and the failure reasons, counted."""
    rows = []
    for top in dict.fromkeys(top for top, *_ in cells):
        trials = [t for s, _, _, t in cells if s == top]
        tried = [t for t in trials if t.reason != NOT_WIDER]
        reasons = Counter(t.reason for t in tried if not t.success)
        lifted = [(c, v) for s, c, v, t in cells if s == top and t.success]
        rows.append({"scenario": scenario_name, "stand_top_cm": round(top * CM, 2),
                     "lifted": len(lifted), "tried": len(tried),
                     "not_tried": len(trials) - len(tried),
                     "coefficients_lifted": len({c for c, _ in lifted}),
                     "hit_the_stand": reasons.get("hit the stand", 0),
                     "failures": "; ".join(f"{k} {n}" for k, n in reasons.most_common())
                     or "none"})
    return rows


def scene_attribution(cells) -> dict:
    """Which map cells the stand's top decides: over the cells tried with every top, how many
    lift with every top, with some tops only (the scene decides), with none.

    ``cells`` as in :func:`sensitivity_rows`; also returns the cells that fail with the
    rule's top (the first) but lift with another, ``rescued``.
    """
    outcomes: dict[tuple, dict] = {}
    for top, c, value, trial in cells:
        outcomes.setdefault((round(c, 6), round(value, 9)), {})[top] = trial
    tops = list(dict.fromkeys(top for top, *_ in cells))
    both = [o for o in outcomes.values()
            if len(o) == len(tops) and all(t.reason != NOT_WIDER for t in o.values())]
    lifts = [sum(t.success for t in o.values()) for o in both]
    return {"cells": len(both), "every_top": sum(k == len(tops) for k in lifts),
            "some_tops": sum(0 < k < len(tops) for k in lifts),
            "no_top": sum(k == 0 for k in lifts),
            "rescued": sum(not o[tops[0]].success and any(t.success for t in o.values())
                           for o in both)}


#: Bounds (s) of the classes of the time between the two palms' first contacts.
GAP_BOUNDS = (0.1, 0.5)


def arrival_rows(result: ScenarioResult) -> list[dict]:
    """``palm_arrival.csv``: the primary run's failed training trials (every seed), by reason.

    For each failure reason: how many trials, how many were touched by no palm, one
    palm only or both; of those with both, how many had their first contacts less
    than 0.1 s, 0.1-0.5 s or more apart (:data:`GAP_BOUNDS`) and the median gap; and
    how many boxes moved more than ``knock_distance`` horizontally before the
    second palm arrived (:func:`robot.palm_arrival.palm_arrival`).
    """
    grouped: dict[str, list] = {}
    for run in result.training:
        for trial in run.results.values():
            if not trial.success and trial.record is not None:
                grouped.setdefault(trial.reason, []).append(
                    palm_arrival(trial.record, TRIAL_SETTINGS.knock_distance))
    short, long = GAP_BOUNDS
    rows = []
    for reason, arrivals in sorted(grouped.items(), key=lambda item: -len(item[1])):
        gaps = [a.gap for a in arrivals if a.palms == 2]
        rows.append({
            "scenario": result.scenario.name, "reason": reason, "failures": len(arrivals),
            "no_palm": sum(a.palms == 0 for a in arrivals),
            "one_palm_only": sum(a.palms == 1 for a in arrivals),
            "both_palms": len(gaps),
            "gap_under_0.1_s": sum(g < short for g in gaps),
            "gap_0.1_to_0.5_s": sum(short <= g <= long for g in gaps),
            "gap_over_0.5_s": sum(g > long for g in gaps),
            "gap_median_s": round(float(np.median(gaps)), 2) if gaps else None,
            "pushed_before_second_palm": sum(a.pushed for a in arrivals),
        })
    return rows


def support_rows(result: ScenarioResult, robust=()) -> list[dict]:
    """``support.csv``: what carried every lifted box of the primary run, training (every seed,
    every value the searches tried) and testing, and of its final rows under the physics
    variants (``robust``, :func:`~replication.huang.robustness.robustness`'s trials; the nominal
    ones are training and testing trials already), by :func:`robot.support.support` over the
    success test's final hold.

    Per part: lifted trials; the smallest and the median palm friction capacity over the
    box's weight (each trial's smallest over its hold); trials in which an arm or the body
    touched the box in the hold, and the largest such normal force over the weight.
    """
    def held(trials):
        return [support(t.record, TRIAL_SETTINGS.min_hold) for t in trials
                if t.success and t.record is not None]

    parts = {"training": held(t for run in result.training for t in run.results.values()),
             "testing": held(run.trial for run in result.testing),
             "physics variants": [r.support for r in robust
                                  if r.variant != "nominal" and r.trial.success]}
    rows = []
    for part, supports in parts.items():
        capacity = [h.palm_capacity for h in supports]
        touched = [h.arm_force for h in supports if h.arm_contact > 0]
        rows.append({
            "scenario": result.scenario.name, "trials": part, "lifted": len(supports),
            "palm_capacity_min": round(min(capacity), 2) if supports else None,
            "palm_capacity_median": round(float(np.median(capacity)), 2) if supports else None,
            "arm_or_body_contact": len(touched),
            "arm_or_body_force_max": round(max(touched), 3) if touched else None,
        })
    return rows


def threshold_summary(result: ScenarioResult) -> list[dict]:
    """Every table under each success threshold moved by each factor (recorded trials re-judged).

    One row per (threshold, factor), the nominal thresholds first: training runs
    that lifted a box, the median effect per mixture, the refitted line's slope
    and R^2, and the test runs that lifted their target.
    """
    studies = [("nominal", 1.0, TRIAL_SETTINGS), *threshold_variants()]
    rows = []
    for threshold, factor, settings in studies:
        judged = rejudged(result, settings)
        grouped = effects_by_mixture(judged.training)
        rows.append({
            "scenario": result.scenario.name,
            "threshold": threshold,
            "factor": factor,
            "value": (None if threshold == "nominal"
                      else round(float(getattr(settings, threshold)), 4)),
            "training_lifted": sum(r.effect is not None for r in judged.training),
            "n_training": len(judged.training),
            "median_effects_cm": "; ".join("-" if not e else f"{np.median(e) * CM:.1f}"
                                           for e in grouped.values()),
            "slope_cm": None if judged.effect is None else round(judged.effect.coef_ * CM, 2),
            "r2": None if judged.effect is None else round(judged.effect.r2_, 3),
            "testing_lifted": sum(r.trial.success for r in judged.testing),
            "n_testing": len(judged.testing),
        })
    return rows


def table_cells(rows: list[dict]) -> list[list]:
    """The values of each row dict as a list, ``"-"`` where there is none (nothing lifted)."""
    return [["-" if v is None else v for v in row.values()] for row in rows]


#: The book's column titles of the CSV columns (the others are shown as they are).
HEADERS = {
    "fk_median_cm": "FK estimate, median (cm)", "seeds_lifted": "seeds lifted",
    "n_seeds": "seeds", "effect_median_cm": "ours, median (cm)",
    "effect_min_cm": "ours, min (cm)", "effect_max_cm": "ours, max (cm)",
    "paper_cm": "paper (cm)", "trials": "trials", "blind_trials": "blind trials",
    "seeds_with_excursions": "seeds with joint-limit excursions",
    "paper_target_cm": "paper target (cm)", "target_cm": "our target (cm)",
    "outcomes": "outcomes over seeds", "lift_median_cm": "lift, median (cm)",
    "fk_estimate_cm": "FK estimate (cm)", "runs_cm": "every run of successes (cm)",
    "effect_cm": "effect (cm)", "limit_excursions": "joint-limit excursions",
}


def _decimals(key):
    if key.startswith("paper_c_"):
        return 2
    if key.startswith("c_") or key in ("r2", "factor", "value"):
        return 3
    return 1


def markdown_rows(rows: list[dict], keys=None, empty="(no rows)") -> str:
    """``rows`` (dicts) as a Markdown table of their ``keys`` (default all), with book titles;
    the text ``empty`` when there are no rows."""
    if not rows:
        return empty
    keys = list(rows[0]) if keys is None else list(keys)
    return markdown_table([HEADERS.get(k, k.replace("_", " ")) for k in keys],
                          table_cells([{k: r[k] for k in keys} for r in rows]),
                          decimals=[_decimals(k) for k in keys])
