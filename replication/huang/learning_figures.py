"""Figures of the learning step (Huang 2013 Fig. 6, 7, 9, 10) and their success maps."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from replication.huang.effect_lines import CM
from replication.huang.experiment import (
    ScenarioResult,
    effects_by_mixture,
    fk_value,
    map_estimates,
    run_scenario,
    success_map,
)
from replication.huang.paper import paper_effect, paper_table
from replication.huang.scenarios import GENERATION_SEEDS, SCENARIOS, TRIAL_SETTINGS
from replication.huang.scene_sensitivity import scene_sensitivity
from replication.pipeline.cache import cached
from robot.render import key_times, render_keyframes

KEY_FRAME_TITLES = ("start", "reach", "grasp", "hold")
#: :func:`robot.render.render_keyframes` kept in the results cache: each set of pictures
#: re-runs its trial to draw it, which every execution of a chapter (the book's, nbval's)
#: would otherwise repeat.
keyframes = cached(depends=("robot.render",))(render_keyframes)
#: One colour per trial outcome in the success maps.
REASON_COLOURS = {
    "lifted": "C2", "no contact": "0.9", "knocked off": "C3", "slipped": "C1",
    "dropped": "C4", "unstable": "k", "penetrates at start": "C5", "out of reach": "0.6",
    "hit the stand": "C6", "not in the palms": "C9", "tilted": "C8", "not raised": "C0",
    "turned in the palms": "C7",
}


def _line(ax, effect, scale, **style):
    if effect is None:  # no line was learned
        return
    c = np.linspace(0.0, 1.0, 2)
    ax.plot(c, scale * (effect.intercept_ + effect.coef_ * c), **style)


def _quantity(result):
    return "box size" if result.scenario.quantity == "size" else "box height"


def regression_figure(result: ScenarioResult):
    """Fig. 6 / 9: effect against the second coefficient over every seed, beside the paper's.

    Left: every seed's effect (small dots), the median per mixture with a bar over
    the seeds' range, the line fitted to all points, and the test targets at their
    predicted coefficients labelled with the seeds that lifted them. Right: the
    paper's Tables I/II (or III/IV) and the same regression fitted to them.
    """
    scenario = result.scenario
    second = scenario.primitives[1]
    fig, (ours, theirs) = plt.subplots(1, 2, figsize=(10, 4))
    for run in result.training:
        c2 = run.motion.coefficients[1]
        if run.effect is None:
            ours.plot(c2, fk_value(scenario.quantity, run.estimate) * CM, "x", color="C3", ms=5)
        else:
            ours.plot(c2, run.effect * CM, ".", color="C0", alpha=0.5)
    for c2, effects in effects_by_mixture(result.training).items():
        if effects:
            median = np.median(effects)
            ours.errorbar(c2, median * CM, yerr=[[(median - min(effects)) * CM],
                                                 [(max(effects) - median) * CM]],
                          fmt="o", color="C0", capsize=4, mfc="white")
    _line(ours, result.effect, CM, color="C0", label="line through every seed's points")
    n_seeds = len(result.seeds)
    for target in sorted({t.target for t in result.testing}):
        runs = [r for r in result.testing if r.target == target]
        lifted = sum(r.trial.success for r in runs)
        c2 = runs[0].motion.coefficients[1]
        ours.plot(c2, target * CM, "s", color="C2",
                  markerfacecolor="C2" if lifted == n_seeds else "none")
        ours.annotate(f"{lifted}/{n_seeds}", (c2, target * CM), textcoords="offset points",
                      xytext=(6, -10), fontsize=8, color="C2")
    ours.plot([], [], ".", color="C0", label="training: one seed's effect")
    ours.plot([], [], "o", color="C0", mfc="white", label="median over seeds (bar: range)")
    if any(run.effect is None for run in result.training):
        ours.plot([], [], "x", color="C3", label="nothing lifted (at its FK estimate)")
    if result.testing:
        ours.plot([], [], "s", color="C2", mfc="none",
                  label="test target: seeds that lifted it (filled: all)")
    ours.set(title="this replication (iCub in MuJoCo)", xlabel=f"c_{second}",
             ylabel=f"{_quantity(result)} (cm)")
    ours.legend(fontsize=7)
    training, testing = (paper_table(n) for n in scenario.tables)
    theirs.plot(training.coefficients[:, 1], training.values_cm, "o", color="C1",
                label=f"{training.name} (training)")
    _line(theirs, paper_effect(training.number), 1.0, color="C1", label="same regression")
    theirs.plot(testing.coefficients[:, 1], testing.values_cm, "s", color="C2",
                label=f"{testing.name} (testing, printed)")
    theirs.set(title="Huang et al. 2013 (Webots iCub)", xlabel=f"c_{training.labels[1]}",
               ylabel=f"{_quantity(result)} (cm)")
    theirs.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _draw_map(ax, cells, result: ScenarioResult, fk_estimates, seen):
    """Draw ``cells`` ``(c_2, value, TrialResult)`` on ``ax`` with the line and FK estimates;
    a reason not in the set ``seen`` gets a legend label (and is added to it). Cells of a
    reason without a colour (not simulated) are left blank."""
    coefficients = sorted({c for c, _, _ in cells})
    width = 0.8 * (np.diff(coefficients).min() if len(coefficients) > 1 else 0.1)
    values = sorted({v for _, v, _ in cells})
    height = (np.diff(values).min() if len(values) > 1 else 0.01) * CM
    for c2, value, trial in cells:
        if trial.reason not in REASON_COLOURS:
            continue
        label = None if trial.reason in seen else trial.reason
        seen.add(trial.reason)
        ax.add_patch(plt.Rectangle((c2 - width / 2, value * CM - height / 2), width, height,
                                   color=REASON_COLOURS[trial.reason], label=label))
    first = "learned line (all seeds)" not in seen
    seen.update({"learned line (all seeds)", "FK estimate"})
    _line(ax, result.effect, CM, color="C0", lw=2,
          label="learned line (all seeds)" if first else None)
    c = sorted(fk_estimates)
    ax.plot(c, [fk_estimates[k] * CM for k in c], "x--", color="k", lw=1,
            label="FK estimate" if first else None)
    ax.set(xlim=(coefficients[0] - width, coefficients[-1] + width),
           ylim=(values[0] * CM - height, values[-1] * CM + height),
           xlabel=f"c_{result.scenario.primitives[1]}", ylabel=f"{_quantity(result)} (cm)")


def success_map_figure(cells, result: ScenarioResult, fk_estimates):
    """The companion of Fig. 6 / 9: every (c_2, width or height) cell, lifted or why not.

    ``cells`` are ``(c_2, value, TrialResult)``; ``fk_estimates`` maps c_2 to the FK
    estimate (metres) of the map's motion. The line fitted to the training points
    and the FK estimates are drawn on top.
    """
    fig, ax = plt.subplots(figsize=(8.0, 4.5))
    _draw_map(ax, cells, result, fk_estimates, set())
    ax.set_title(f"success map, seed {result.seeds[0]}: one MuJoCo trial per cell")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    return fig


def scene_sensitivity_figure(cells, result: ScenarioResult, fk_estimates):
    """The success map once per stand top (:mod:`~replication.huang.scene_sensitivity`), side by
    side.

    ``cells`` are ``(stand_top, c_2, value, TrialResult)``, metres; blank cells hold a box
    not wider than the stand's top (not simulated).
    """
    tops = list(dict.fromkeys(top for top, *_ in cells))
    fig, axes = plt.subplots(1, len(tops), figsize=(3.6 * len(tops) + 2.0, 4.0), sharey=True,
                             squeeze=False)
    seen: set = set()
    rule = tops[0]
    for ax, top in zip(axes[0], tops, strict=True):
        _draw_map(ax, [(c, v, t) for s, c, v, t in cells if s == top], result, fk_estimates,
                  seen)
        lifted = sum(t.success for s, _, _, t in cells if s == top)
        ax.set_title(f"stand top {top * CM:.1f} cm{' (rule)' if top == rule else ''}: "
                     f"{lifted} lifted", fontsize=9)
    for ax in axes[0][1:]:
        ax.set_ylabel("")
    handles, labels = [], []
    for ax in axes[0]:  # each reason is labelled on the first map it appears in
        more_handles, more_labels = ax.get_legend_handles_labels()
        handles += more_handles
        labels += more_labels
    axes[0][-1].legend(handles, labels, fontsize=7, loc="center left",
                       bbox_to_anchor=(1.01, 0.5))
    fig.suptitle(f"success maps of seed {result.seeds[0]} with other stand tops "
                 "(blank: box not wider than the top)", fontsize=10)
    fig.tight_layout()
    return fig


def keyframe_figure(result: ScenarioResult, width=640, height=480, camera="close",
                    columns=2):
    """Fig. 7 / 10: each test target's first-seed motion on its box at four key instants,
    rendered ``width`` x ``height`` pixels, ``columns`` pictures a row (2: two rows per
    target, each picture half the figure's width)."""
    seed = result.seeds[0]
    rows = sorted((r for r in result.testing if r.motion.seed == seed), key=lambda r: r.target)
    if not rows:  # no line was learned, so no test motion exists
        fig, ax = plt.subplots(figsize=(10, 1.0))
        ax.set_axis_off()
        ax.text(0.5, 0.5, "no test motions: no line was learned from the training runs",
                ha="center", va="center")
        return fig
    if columns not in (1, 2, 4):
        raise ValueError(f"columns must be 1, 2 or 4 (pictures a row); got {columns!r}")
    lines = len(KEY_FRAME_TITLES) // columns  # rows of pictures per target
    side = 10 / columns  # inches a picture
    fig, axes = plt.subplots(len(rows) * lines, columns, squeeze=False,
                             figsize=(10, len(rows) * lines * (side * height / width + 0.3)))
    unit = "size" if result.scenario.quantity == "size" else "height"
    for k_row, row in enumerate(rows):
        motion = row.motion
        box, centre = result.scene.placement(row.target)
        images = keyframes(motion.trajectory, motion.times, box, centre,
                           key_times(row.estimate, motion.times, TRIAL_SETTINGS),
                           width=width, height=height, camera=camera,
                           settings=TRIAL_SETTINGS, stand=result.scene.stand(centre))
        panels = axes[k_row * lines:(k_row + 1) * lines].ravel()
        for k, ax in enumerate(panels):
            ax.set_axis_off()
            if k < len(images):  # a trial stopped early (the box fell) has fewer pictures
                ax.imshow(images[k])
            title = KEY_FRAME_TITLES[k]
            if k == 0:
                title = (f"box {unit} {row.target * CM:.1f} cm, seed {seed}: "
                         f"{row.trial.reason}; {title}")
            ax.set_title(title, fontsize=10, loc="left" if k == 0 else "center")
    fig.tight_layout()
    return fig


#: The paper's figure numbers of each scenario: (regression, renders).
FIGURES = {"size": (6, 7), "height": (9, 10)}


def result_figures(seeds=GENERATION_SEEDS, renders=True) -> dict:
    """Every figure of ``data/results/`` by file name (Fig. 6, 7, 9, 10 and the success maps)."""
    figures = {}
    for name in SCENARIOS:
        result = run_scenario(name, seeds)
        regression, frames = FIGURES[name]
        figures[f"fig{regression}.png"] = regression_figure(result)
        figures[f"success_map_{name}.png"] = success_map_figure(
            success_map(name), result, map_estimates(name))
        figures[f"scene_sensitivity_{name}.png"] = scene_sensitivity_figure(
            scene_sensitivity(name), result, map_estimates(name))
        if renders:
            figures[f"fig{frames}.png"] = keyframe_figure(result)
    return figures
