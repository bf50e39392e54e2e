"""Tables I-IV and their companions as rows: our values beside the paper's, for book and CSV.

Each function turns what :mod:`replication.experiments` computes into the rows
of one table; the notebooks show those rows as Markdown and :func:`replication.output.write_csv`
writes the same rows to ``data/results/``. Lengths are in centimetres, as in the
paper. Over seeds, a training row gives the median and range of the effect, a
testing row the number of seeds whose motion lifted the target box.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace

import numpy as np

from replication.controls import (
    CONTROL_COLUMNS,
    combinations,
    control_counts,
    control_rows,
    controls,
    first_passing,
    gate,
    gate_rows,
)
from replication.experiments import (
    GENERATION_SEEDS,
    SCENARIOS,
    THRESHOLD_FACTORS,
    TRIAL_SETTINGS,
    ScenarioResult,
    effects_by_mixture,
    fk_value,
    rejudged,
    robustness,
    run_scenario,
    success_map,
    threshold_variants,
)
from replication.notebook import markdown_table, span
from replication.paper import paper_effect, paper_table
from replication.scene_sensitivity import NOT_WIDER, scene_sensitivity
from robot.grasp import TESTS
from robot.palm_arrival import palm_arrival
from robot.support import support

CM = 100.0  #: centimetres per metre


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


def effect_summary(result: ScenarioResult) -> dict:
    """The learned line (Fig. 6 / 9) over every seed's points: effect = a + b c_second, in cm."""
    return _line_summary(result.scenario.name, f"c_{result.scenario.primitives[1]}",
                         result.effect, CM)


def paper_effect_summary(scenario_name: str) -> dict:
    """The same line fitted to the paper's Table I (or III), as :func:`effect_summary`."""
    number = SCENARIOS[scenario_name].tables[0]
    return _line_summary(scenario_name, f"c_{paper_table(number).labels[1]}",
                         paper_effect(number), 1.0)


def _line_summary(name, regressor, effect, to_cm):
    if effect is None:
        return {"scenario": name, "regressor": regressor, "points": 0, "intercept_cm": None,
                "slope_cm": None, "r2": None, "loo_rmse_cm": None}
    return {
        "scenario": name,
        "regressor": regressor,
        "points": len(effect.loo_predictions_),
        "intercept_cm": round(effect.intercept_ * to_cm, 2),
        "slope_cm": round(effect.coef_ * to_cm, 2),
        "r2": round(effect.r2_, 4),
        "loo_rmse_cm": round(effect.loo_rmse_ * to_cm, 2),
    }


def paper_self_check(scenario_name: str) -> list[dict]:
    """The paper checked against itself: its testing table recomputed from its training table.

    The paper's own line (:func:`~replication.paper.paper_effect`) inverted at its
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

    ``robustness`` is what :func:`replication.experiments.robustness` returns.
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

    ``cells`` are :func:`replication.scene_sensitivity.scene_sensitivity`'s tuples.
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


def sensitivity_text(cells, scenario_name) -> str:
    """The book's sentences on one scenario's scene sensitivity, computed."""
    counts = sensitivity_counts(cells, scenario_name)
    rule = counts[0]
    parts = [f"with a {r['stand_top_cm']:.1f} cm top: {r['lifted']} of {r['tried']}"
             + (f" ({r['not_tried']} boxes not wider than it, not tried)"
                if r["not_tried"] else "")
             + (f", {r['hit_the_stand']} hitting the stand" if r["hit_the_stand"] else "")
             for r in counts[1:]]
    share = scene_attribution(cells)
    return (f"lifted with the rule's {rule['stand_top_cm']:.1f} cm stand top: {rule['lifted']} "
            f"of {rule['tried']} cells; " + "; ".join(parts) + ". "
            f"Of the {share['cells']} cells tried with every top, {share['every_top']} lift "
            f"with every top, {share['some_tops']} with some only (the stand decides them) "
            f"and {share['no_top']} with none; of the cells that fail with the rule's top, "
            f"{share['rescued']} lift with another.")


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


def arrival_text(rows) -> str:
    """The book's sentence on the palm-arrival diagnostic of one scenario, computed."""
    if not rows:
        return "No training trial failed."
    total = sum(r["failures"] for r in rows)
    both = sum(r["both_palms"] for r in rows)
    return (f"Of {total} failed training trials, {sum(r['no_palm'] for r in rows)} were "
            f"touched by no palm, {sum(r['one_palm_only'] for r in rows)} by one palm only "
            f"and {both} by both; of these {both}, the second palm arrived less than "
            f"{GAP_BOUNDS[0]:.1f} s after the first in "
            f"{sum(r['gap_under_0.1_s'] for r in rows)}, {GAP_BOUNDS[0]:.1f}-"
            f"{GAP_BOUNDS[1]:.1f} s after in {sum(r['gap_0.1_to_0.5_s'] for r in rows)} and "
            f"more than {GAP_BOUNDS[1]:.1f} s after in "
            f"{sum(r['gap_over_0.5_s'] for r in rows)}. In "
            f"{sum(r['pushed_before_second_palm'] for r in rows)} of the {total} the box had "
            f"moved more than {TRIAL_SETTINGS.knock_distance * CM:.0f} cm horizontally before "
            "the second palm touched it (or by the end, if it never did).")


def support_rows(result: ScenarioResult, robust=()) -> list[dict]:
    """``support.csv``: what carried every lifted box of the primary run, training (every seed,
    every value the searches tried) and testing, and of its final rows under the physics
    variants (``robust``, :func:`~replication.experiments.robustness`'s trials; the nominal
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


def support_text(rows) -> str:
    """The book's sentence on :func:`support_rows` of one scenario, computed."""
    held = [r for r in rows if r["lifted"]]
    if not held:
        return "No trial lifted a box."
    lifted = sum(r["lifted"] for r in held)
    parts = ", ".join(f"{r['lifted']} {r['trials']}" for r in held)
    weakest = min(r["palm_capacity_min"] for r in held)
    touched = sum(r["arm_or_body_contact"] for r in held)
    forces = [r["arm_or_body_force_max"] for r in held if r["arm_or_body_force_max"] is not None]
    text = (f"In every sample of the final hold of all {lifted} lifted trials ({parts}), the "
            f"palms' squeeze could hold at least {weakest:.1f} times the box's weight by "
            "friction; ")
    if not touched:
        return text + "no arm and not the body touched any of these boxes in the hold."
    return text + (f"an arm or the body touched the box in the hold in {touched} of them, "
                   f"with at most {max(forces):.2f} times its weight.")


def scene_verdict_text(scenario_name, cells, arrivals) -> str:
    """What the stand's top says about one scenario's failures, computed: the map cells the
    top decides (the scene's failures), those no top rescues, and the primary run's failures
    that the one-palm push explains.

    ``cells`` are :func:`~replication.scene_sensitivity.scene_sensitivity`'s, ``arrivals``
    :func:`arrival_rows` of the scenario's primary run.
    """
    counts = sensitivity_counts(cells, scenario_name)
    best = max(counts[1:], key=lambda r: r["lifted"])
    share = scene_attribution(cells)
    total = sum(r["failures"] for r in arrivals)
    pushed = sum(r["pushed_before_second_palm"] for r in arrivals)
    text = (f"Box {scenario_name}: map cells lifted with the rule's "
            f"{counts[0]['stand_top_cm']:.1f} cm top: {counts[0]['lifted']}; with the best other "
            f"top ({best['stand_top_cm']:.1f} cm): {best['lifted']}. Of the rule's failed cells, "
            f"{share['rescued']} lift with another top: those failures are the scene's. "
            f"{share['no_top']} of the "
            f"{share['cells']} cells tried with every top fail with every top: those are not "
            "the stand's but the motion's, the robot's or the success test's. ")
    if arrivals:
        common = arrivals[0]
        text += (f"Of the primary run's {total} failed training trials, {pushed} had the box "
                 f"pushed more than {TRIAL_SETTINGS.knock_distance * CM:.0f} cm before the "
                 f"second palm arrived, the most the one-palm push can explain; the most "
                 f"common failure, {common['reason']} ({common['failures']}), had both palms "
                 f"on the box in {common['both_palms']}, within {GAP_BOUNDS[0]:.1f} s of each "
                 f"other in {common['gap_under_0.1_s']}.")
    return text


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


def _threshold_value(threshold, value) -> str:
    """A success threshold's value in the book's units: degrees for the tilt, else cm."""
    return f"{np.rad2deg(value):.1f} deg" if threshold == "max_tilt" else f"{value * CM:g} cm"


def threshold_text(rows: list[dict]) -> str:
    """Chapter 8's sentence on :func:`threshold_summary` rows: per scenario, the threshold
    change that lifts the most training runs, and what the tables then show."""
    sentences = []
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        own = [r for r in rows if r["scenario"] == scenario]
        nominal = next(r for r in own if r["threshold"] == "nominal")
        best = max((r for r in own if r["threshold"] != "nominal"),
                   key=lambda r: (r["training_lifted"], r["testing_lifted"]))
        head = (f"Box {scenario}: {nominal['training_lifted']} of {nominal['n_training']} "
                "training runs lift with the nominal thresholds")
        if best["training_lifted"] <= nominal["training_lifted"]:
            sentences.append(f"{head}, and no threshold moved by "
                             f"x{' or x'.join(f'{f:g}' for f in THRESHOLD_FACTORS)} lifts more.")
            continue
        line = ("no line is learned" if best["slope_cm"] is None else
                f"the line's slope is {best['slope_cm']:+.1f} cm with R^2 {best['r2']:.2f}")
        tested = (f"{best['testing_lifted']} of {best['n_testing']} test runs lift"
                  if best["n_testing"] else "nothing is tested")
        sentences.append(
            f"{head}; the most with {best['threshold']} x {best['factor']:g} "
            f"({_threshold_value(best['threshold'], best['value'])}): "
            f"{best['training_lifted']} of {best['n_training']}, the "
            f"medians per mixture {best['median_effects_cm']} cm, {line}, and {tested}.")
    return " ".join(sentences)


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


def result_tables(seeds=GENERATION_SEEDS) -> dict[str, list[dict]]:
    """Every CSV of ``data/results/`` by file name, from the cached experiments."""
    tables: dict[str, list[dict]] = {"seeds.csv": [], "robustness.csv": [],
                                     "robustness_counts.csv": [], "thresholds.csv": [],
                                     "claims.csv": [], "scene_sensitivity.csv": [],
                                     "scene_sensitivity_counts.csv": [], "palm_arrival.csv": [],
                                     "support.csv": [], "controls.csv": [],
                                     "controls_gate.csv": []}
    lines = []
    for name, scenario in SCENARIOS.items():
        checked = controls(name)  # first: the gate decides what the claims can say
        result = run_scenario(name, seeds)
        training, testing = scenario.tables
        tables[f"table{training}.csv"] = training_rows(result)
        tables[f"table{testing}.csv"] = testing_rows(result)
        tables[f"paper_check_table{testing}.csv"] = paper_self_check(name)
        tables[f"success_map_{name}.csv"] = map_rows(success_map(name), scenario.quantity)
        tables["seeds.csv"] += seeds_rows(result)
        tables["robustness.csv"] += robustness_rows(robustness(name, seeds))
        tables["robustness_counts.csv"] += robustness_counts(robustness(name, seeds))
        tables["claims.csv"] += paper_claims(result, robustness(name, seeds), checked)
        tables["controls.csv"] += control_rows(checked)
        tables["controls_gate.csv"] += gate_rows(checked)
        tables["thresholds.csv"] += threshold_summary(result)
        cells = scene_sensitivity(name)
        tables["scene_sensitivity.csv"] += sensitivity_rows(cells, name)
        tables["scene_sensitivity_counts.csv"] += sensitivity_counts(cells, name)
        tables["palm_arrival.csv"] += arrival_rows(result)
        tables["support.csv"] += support_rows(result, robustness(name, seeds))
        lines.append(effect_summary(result))
    tables["effect_lines.csv"] = lines
    return tables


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

    ``robust`` is :func:`replication.experiments.robustness` of the same scenario and
    ``controls`` its :func:`replication.controls.controls` (None: not gated); ``tests`` the
    success tests to judge under (default both of :data:`~robot.grasp.TESTS`). A claim
    that needs MuJoCo is "not testable" under a test whose positive controls fail in the
    tables' scene (:func:`replication.controls.gate`), naming them; otherwise
    :func:`verdict` decides. The tables' own test judges the trials as run; the other
    re-judges their records (:func:`~replication.experiments.rejudged`); the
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


def training_text(result: ScenarioResult) -> str:
    """The book's paragraph on a training table: counts and ranges, computed."""
    quantity = result.scenario.quantity
    rows = training_rows(result)
    held = [r for r in result.training if r.effect is not None]
    lifted_everywhere = sum(r["seeds_lifted"] == r["n_seeds"] for r in rows)
    several = sum(len(r.runs) > 1 for r in result.training)
    paper = [r["paper_cm"] for r in rows]
    text = (f"{len(held)} of {len(result.training)} training runs (mixture x seed) lifted a "
            f"box; {lifted_everywhere} of {len(rows)} mixtures did in every seed. ")
    medians = [r["effect_median_cm"] for r in rows if r["effect_median_cm"] is not None]
    if medians:
        text += (f"The median {'sizes' if quantity == 'size' else 'heights'} run "
                 f"{span(medians, unit=' cm', start='from')} (the paper's "
                 f"{span(paper, unit=' cm', start='from')}). ")
        gap = [(r.effect - fk_value(quantity, r.estimate)) * CM for r in held]
        text += f"The effect lies {span(gap, '+.1f', ' cm')} from the FK estimate. "
    else:
        text += ("No mixture lifted a box in any seed (the paper's lifted "
                 f"{span(paper, unit=' cm')}). ")
    if several:
        text += f"{several} motions lift more than one separate run of values. "
    if quantity == "height":
        separations = [r.estimate.box_size * CM for r in result.training]
        text += (f"At the FK grasp instant the motions have closed the palms to "
                 f"{span(separations, unit=' cm')} apart, against a box "
                 f"{result.scene.width * CM:.1f} cm "
                 "wide: the iCub's shorter arms, driven by the human's angles, close further "
                 "than the box. ")
    reasons = Counter(t.reason for r in result.training for t in r.results.values()
                      if not t.success)
    text += ("Failures over all trials: "
             + ", ".join(f"{reason} {n}" for reason, n in reasons.most_common()) + ". ")
    text += (f"The searches used {sum(r['trials'] for r in rows)} MuJoCo trials where blind "
             f"scans of the fine grid would have used {sum(r['blind_trials'] for r in rows)}.")
    if result.effect is None:
        text += (" With fewer than three effects (or effects of one mixture only) no line "
                 "can be fitted: nothing is learned, and there is nothing to test.")
    return text


def testing_text(result: ScenarioResult) -> str:
    """The book's paragraph on a testing table: seeds that lifted each target, computed."""
    rows = testing_rows(result)
    if not result.testing:
        return (f"No line was learned, so none of the paper's {len(rows)} targets could be "
                "turned into coefficients and tried. The paper reports all of them lifted.")
    lifted = sum(r["seeds_lifted"] for r in rows)
    runs = sum(r["n_seeds"] for r in rows)
    everywhere = sum(r["seeds_lifted"] == r["n_seeds"] for r in rows)
    return (f"{lifted} of {runs} test runs (target x seed) lifted the box of their target; "
            f"{everywhere} of {len(rows)} targets were lifted in every seed. The paper "
            f"reports each of its {len(rows)} targets lifted, once.")


def robustness_text(robust) -> str:
    """The book's sentence on the robustness re-runs: rows, variants, lifts, computed."""
    nominal = [r for r in robust if r.variant == "nominal"]
    variants = [r for r in robust if r.variant != "nominal"]
    if not nominal:
        return ("No final row to re-run: no training run lifted a box, so no effect and no "
                "test target exists.")
    names = sorted({r.variant for r in variants})
    return (f"{len(nominal)} final rows (table row x seed), re-run at exactly their reported "
            f"value: {sum(r.trial.success for r in nominal)} lift with the nominal physics, "
            f"{sum(r.trial.success for r in variants)} of {len(variants)} under the "
            f"{len(names)} variants.")


def map_text(cells) -> str:
    """The book's sentence on a success map: cells lifted and the outcomes, computed."""
    reasons = Counter(trial.reason for _, _, trial in cells)
    lifted = [(c, v) for c, v, trial in cells if trial.success]
    text = (f"{len(lifted)} of {len(cells)} cells lifted the box. Outcomes: "
            + ", ".join(f"{reason} {n}" for reason, n in reasons.most_common()) + ".")
    if lifted:
        coefficients = sorted({c for c, _ in lifted})
        text += (f" Lifts occur for c_2 {span(coefficients, start='from')} and values "
                 f"{span([v * CM for _, v in lifted], unit=' cm', start='from')}.")
    return text


def line_text(result: ScenarioResult) -> str:
    """The book's sentence comparing our line with the paper's, computed."""
    ours, theirs = effect_summary(result), paper_effect_summary(result.scenario.name)
    name = result.scenario.name
    if ours["slope_cm"] is None:
        return (f"Box {name}: no line was learned (fewer than three effects, or one mixture "
                f"only), against the paper's slope {theirs['slope_cm']:+.2f} cm with R^2 "
                f"{theirs['r2']:.3f}.")
    sign = "the same sign" if (ours["slope_cm"] > 0) == (theirs["slope_cm"] > 0) else (
        "opposite signs")
    return (f"Box {name}: our slope {ours['slope_cm']:+.2f} cm against the paper's "
            f"{theirs['slope_cm']:+.2f} cm ({sign}), R^2 {ours['r2']:.3f} against "
            f"{theirs['r2']:.3f}, leave-one-out error {ours['loo_rmse_cm']:.2f} cm against "
            f"{theirs['loo_rmse_cm']:.2f} cm, on {ours['points']} points against "
            f"{theirs['points']}.")


def claims_text(claims) -> str:
    """The book's closing sentences on the paper's claims, computed: what could be tested
    first, then what holds."""
    untestable = [c for c in claims if c["verdict"].startswith("not testable")]
    tested = [c for c in claims if not c["verdict"].startswith("not testable")]
    text = ""
    if untestable:
        tests = sorted({c["test"] for c in untestable})
        text += (f"{len(untestable)} of {len(claims)} claim rows are not testable: the positive "
                 f"controls fail in the tables' scene under the {' and the '.join(tests)} "
                 "test, so a failure there says nothing about the method. ")
    if tested:
        held = [c for c in tested if c["verdict"] == "holds"]
        text += (f"Of the {len(tested)} testable, {len(held)} hold"
                 + (": " + "; ".join(f"{c['scenario']}: {c['claim']} ({c['test']})"
                                     for c in held) if held else "") + ".")
        others = [c for c in tested if c["verdict"] != "holds"]
        if others:
            text += (" Not holding: " + "; ".join(
                f"{c['scenario']}: {c['claim']} ({c['test']}), {c['verdict']}"
                for c in others) + ".")
    return text.strip()


def _counts_text(trials, scene, physics, test) -> str:
    return ", ".join(f"{primitive} {lifted}/{n}" for (_, primitive), (lifted, n)
                     in control_counts(trials, scene, physics, test).items())


def factors_text(controls_by_scenario, lift_summary_rows) -> str:
    """Chapter 8's closing paragraph: how much each factor explains, from the positive
    controls (``{scenario: controls}``) and the generated lift
    (:func:`replication.lift.lift_summary`), computed."""
    old, new = TRIAL_SETTINGS.test, "restated"
    text = ("**The success test.** Restating the test from the paper's words changes the "
            "controls in the tables' scene from "
            + "; ".join(f"{name} {_counts_text(t, 'tables', 'nominal', old)}"
                        for name, t in controls_by_scenario.items())
            + f" (the {old} test) to "
            + "; ".join(f"{name} {_counts_text(t, 'tables', 'nominal', new)}"
                        for name, t in controls_by_scenario.items())
            + ". ")
    best = []
    for name, trials in controls_by_scenario.items():
        lifted = {scene: sum(k for k, _ in counts.values())
                  for scene, physics, test, counts in combinations(trials)
                  if physics == "nominal" and test == new}
        scene = max(lifted, key=lifted.get)
        best.append(f"{name}: {scene} ({_counts_text(trials, scene, 'nominal', new)})")
    passing = {name: first_passing(trials, new) for name, trials in
               controls_by_scenario.items()}
    text += ("**The scene.** "
             + ("No candidate scene passes every control" if not any(passing.values()) else
                "Every control passes in " + "; ".join(f"{name}: {scene}" for name, scene
                                                       in passing.items() if scene))
             + "; the best, counted in lifted control trials, are " + "; ".join(best) + ". ")
    wrists = []
    for name, trials in controls_by_scenario.items():
        wrists.append(f"{name} {_counts_text(trials, 'tables', 'compliant wrists', new)}")
    text += ("**The physics.** Compliant wrists, as the paper's robot had, give "
             + "; ".join(wrists) + " in the tables' scene under the restated test. ")
    paper = [r for r in lift_summary_rows if r["source"] == "paper"]
    ratios = [r["lift_ratio"] for r in paper]
    text += (f"**The generated lift.** The paper's averaging lifts the pure primitives "
             f"{min(ratios):.0%} to {max(ratios):.0%} of their recordings' median "
             f"(chapter 5): even a calibrated instrument would see the generated motions "
             f"raise the box less than the demonstrations.")
    return text
