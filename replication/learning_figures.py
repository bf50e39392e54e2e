"""Figures of the learning step (Huang 2013 Fig. 6, 7, 9, 10): the fitted lines and the renders."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from mimesis import EffectModel
from replication.experiments import (
    TRIAL_SETTINGS,
    ScenarioResult,
    fk_value,
    measured,
    target_box,
)
from replication.paper import paper_table
from replication.results import CM
from robot.render import key_times, render_keyframes

KEY_FRAME_TITLES = ("start", "reach", "grasp", "hold")


def _line(ax, effect: EffectModel, scale, **style):
    c = np.linspace(0.0, 1.0, 2)
    ax.plot(c, scale * (effect.intercept_ + effect.coef_ * c), **style)


def regression_figure(result: ScenarioResult):
    """Fig. 6 / 9: confirmed effect against the second coefficient, ours beside the paper's.

    Left: our training mixtures (dots, bars spanning the MuJoCo success
    interval), the fitted line, and the test motions at their predicted
    coefficients (filled: lifted, open: not). Right: the paper's Tables I/II
    (or III/IV) and the same regression fitted to them.
    """
    scenario = result.scenario
    quantity = "box size" if scenario.quantity == "size" else "box height"
    second = scenario.primitives[1]
    fig, (ours, theirs) = plt.subplots(1, 2, figsize=(10, 4))
    for row in result.training:
        searched = row.size if scenario.quantity == "size" else row.height
        c2 = row.motion.coefficients[1]
        if searched is None or searched.interval is None:
            ours.plot(c2, fk_value(scenario.quantity, row.estimate) * CM, "x", color="C3")
            continue
        lo, hi = searched.interval
        ours.errorbar(c2, measured(row) * CM, yerr=[[(measured(row) - lo) * CM],
                                                     [(hi - measured(row)) * CM]],
                      fmt="o", color="C0", capsize=3)
    _line(ours, result.effect, CM, color="C0", label="fitted line")
    for row in result.testing:
        lifted = row.trial is not None and row.trial.success
        ours.plot(row.motion.coefficients[1], row.target * CM, "s", color="C2",
                  markerfacecolor="C2" if lifted else "none")
    ours.plot([], [], "o", color="C0", label="training: confirmed (bar: success interval)")
    ours.plot([], [], "x", color="C3", label="training: nothing held (at its FK estimate)")
    ours.plot([], [], "s", color="C2", label="test: lifted (open: not)")
    ours.set(title="this replication (iCub in MuJoCo)", xlabel=f"c_{second}",
             ylabel=f"{quantity} (cm)")
    ours.legend(fontsize=8)
    training, testing = (paper_table(n) for n in scenario.tables)
    paper_effect = EffectModel().fit(training.coefficients, training.values_cm)
    theirs.plot(training.coefficients[:, 1], training.values_cm, "o", color="C1",
                label=f"Table {training.name.split()[1]} (training)")
    _line(theirs, paper_effect, 1.0, color="C1", label="same regression")
    theirs.plot(testing.coefficients[:, 1], testing.values_cm, "s", color="C2",
                label=f"Table {testing.name.split()[1]} (testing, printed)")
    theirs.set(title="Huang et al. 2013 (Webots iCub)", xlabel=f"c_{training.labels[1]}",
               ylabel=f"{quantity} (cm)")
    theirs.legend(fontsize=8)
    fig.tight_layout()
    return fig


def keyframe_figure(result: ScenarioResult, width=320, height=240, camera="close"):
    """Fig. 7 / 10: each test motion on its target box at four key instants (MuJoCo renders)."""
    rows = result.testing
    fig, axes = plt.subplots(len(rows), 4, figsize=(10, 2.0 * len(rows)), squeeze=False)
    unit = "size" if result.scenario.quantity == "size" else "height"
    for axes_row, row in zip(axes, rows, strict=True):
        motion = row.motion
        placed = target_box(result.scenario.quantity, row.estimate, row.size, row.target)
        images = ([] if placed is None else
                  render_keyframes(motion.trajectory, motion.times, *placed,
                                   key_times(row.estimate, motion.times, TRIAL_SETTINGS),
                                   width=width, height=height, camera=camera,
                                   settings=TRIAL_SETTINGS))
        for k, ax in enumerate(axes_row):
            ax.set_axis_off()
            if k < len(images):
                ax.imshow(images[k])
            if k == 0:
                outcome = "no width held" if row.trial is None else row.trial.reason
                ax.set_title(f"box {unit} {row.target * CM:.1f} cm: {outcome}", fontsize=8,
                             loc="left")
            else:
                ax.set_title(KEY_FRAME_TITLES[k], fontsize=8)
    fig.tight_layout()
    return fig
