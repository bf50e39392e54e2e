"""The book's sentences on Tables I-IV and their companions, every number computed."""

from __future__ import annotations

from collections import Counter

import numpy as np

from replication.huang.controls import (
    combinations,
    control_counts,
    first_passing,
)
from replication.huang.effect_lines import CM, effect_summary, paper_effect_summary
from replication.huang.experiment import (
    ScenarioResult,
    fk_value,
)
from replication.huang.scenarios import TRIAL_SETTINGS
from replication.huang.tables import (
    GAP_BOUNDS,
    scene_attribution,
    sensitivity_counts,
    testing_rows,
    training_rows,
)
from replication.huang.thresholds import THRESHOLD_FACTORS
from replication.pipeline.notebook import span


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

    ``cells`` are :func:`~replication.huang.scene_sensitivity.scene_sensitivity`'s, ``arrivals``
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


def _threshold_value(threshold, value) -> str:
    """A success threshold's value in the book's units: degrees for an angle, else cm."""
    if threshold in ("max_tilt", "max_turn"):
        return f"{np.rad2deg(value):.1f} deg"
    return f"{value * CM:g} cm"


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
    noun = "size" if quantity == "size" else "height"
    if len(medians) == 1:
        text += (f"Only one mixture lifted a box; its median {noun} is {medians[0]:.1f} cm "
                 f"(the paper's {noun}s run {span(paper, unit=' cm', start='from')}). ")
    elif medians:
        text += (f"The median {noun}s run {span(medians, unit=' cm', start='from')} (the "
                 f"paper's {span(paper, unit=' cm', start='from')}). ")
    if medians:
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
    (:func:`replication.huang.lift.lift_summary`), computed."""
    old, new = "absolute tilt", "restated"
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
