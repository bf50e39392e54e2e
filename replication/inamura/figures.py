"""Figures of the Inamura chapters (matplotlib): data, Table 1, Fig. 8 and Fig. 9 analogues."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from robot.whole_body import SAMPLE_RATE_HZ, WHOLE_BODY_JOINTS


def behaviour_joints(data, joints=("r_shoulder_yaw", "l_hip_pitch", "l_knee", "r_knee")):
    """Every repetition of every behaviour for a few joints (deg against s): one row per
    behaviour, one column per joint, so that a joint's use compares down its column."""
    fig, axes = plt.subplots(len(data), len(joints), figsize=(9, 1.15 * len(data) + 0.6),
                             sharex=True, sharey="col", squeeze=False)
    for row, (behaviour, sequences) in enumerate(data.items()):
        for col, joint in enumerate(joints):
            ax = axes[row, col]
            j = WHOLE_BODY_JOINTS.index(joint)
            for s in sequences:
                ax.plot(np.arange(len(s)) / SAMPLE_RATE_HZ, np.rad2deg(s[:, j]), lw=0.7,
                        color=f"C{row}")
            if row == 0:
                ax.set_title(f"{joint} (deg)", fontsize=10)
        axes[row, 0].set_ylabel(behaviour, fontsize=10)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def labels_by_behaviour(elements, sequences):
    """The elements each behaviour's frames are quantised to, coloured by their owner.

    ``sequences`` maps behaviour -> one ``(T, D)`` motion; one row of labels per behaviour.
    """
    owners = list(elements.models_)
    fig, ax = plt.subplots(figsize=(8, 0.45 * len(sequences) + 1.0))
    for row, theta in enumerate(sequences.values()):
        labels = elements.quantize(theta)
        owner = np.array([owners.index(elements.tags_[k][0]) for k in labels])
        ax.scatter(np.arange(len(labels)) / SAMPLE_RATE_HZ, np.full(len(labels), row),
                   c=[f"C{o}" for o in owner], s=12, marker="s")
    ax.set(yticks=range(len(sequences)), yticklabels=list(sequences), xlabel="time (s)",
           ylim=(len(sequences) - 0.5, -0.5))
    handles = [plt.Line2D([], [], color=f"C{k}", marker="s", ls="", label=o)
               for k, o in enumerate(owners)]
    ax.legend(handles=handles, title="element of", fontsize=7, title_fontsize=7,
              bbox_to_anchor=(1.01, 1.0), loc="upper left")
    ax.grid(False)
    fig.tight_layout()
    return fig


def r_values(ours, paper, inputs, threshold=None):
    """R per input, ours beside the paper's, log scale (Table 1's last column)."""
    fig, ax = plt.subplots(figsize=(7, 3.2))
    x = np.arange(len(inputs))
    ax.bar(x - 0.2, ours, 0.4, label="ours (nats)")
    ax.bar(x + 0.2, paper, 0.4, label="paper", color="0.6")
    if threshold is not None:
        ax.axhline(threshold, color="C3", ls="--", lw=1, label="our threshold")
    ax.set(xticks=x, xticklabels=inputs, yscale="log", ylabel="R = best - second (nats)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def nodes_curve(rows, cross_validated=None):
    """Fig. 8 analogue: E_theta (rad) against the number of nodes, each seed and the mean."""
    nodes = np.array([r["nodes"] for r in rows])
    errors = np.array([r["e_theta"] for r in rows])
    grid = np.unique(nodes)
    mean = np.array([errors[nodes == n].mean() for n in grid])
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.scatter(nodes, errors, s=8, color="0.6", label="one sampling seed")
    ax.plot(grid, mean, color="C0", marker="o", ms=3, label="mean over seeds")
    if cross_validated is not None:
        ax.axvline(cross_validated, color="C2", ls=":", label="cross-validated CHMM states")
    ax.set(xlabel="number of nodes N", ylabel=r"$E_\theta$ (rad)", ylim=(0, None))
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def generated_joint(reference, motions, joint="r_shoulder_yaw"):
    """Fig. 9 analogue: one joint of the generated motions (solid) and the original (dashed).

    ``motions`` maps a number of nodes to a ``(T_u, 20)`` generated motion; all are
    drawn against normalised time 0..1 so that their lengths do not matter.
    """
    j = WHOLE_BODY_JOINTS.index(joint)
    fig, axes = plt.subplots(1, len(motions), figsize=(3.0 * len(motions), 2.8), sharey=True,
                             squeeze=False)
    for ax, (n, motion) in zip(axes[0], motions.items(), strict=True):
        ax.plot(np.linspace(0, 1, len(reference)), np.rad2deg(reference[:, j]), "k--", lw=1,
                label="original (mean)")
        ax.plot(np.linspace(0, 1, len(motion)), np.rad2deg(motion[:, j]), color="C3",
                label="generated")
        ax.set(title=f"{n} nodes", xlabel="normalised time")
    axes[0, 0].set_ylabel(f"{joint} (deg)")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def nodes_studies(rows):
    """Fig. 8 for every (generator, data) study of ``nodes.csv``: seed means and their spread.

    ``rows`` are dicts with ``generator``, ``data``, ``nodes``, ``seed``, ``e_theta``;
    one line per study, the band the range over seeds.
    """
    fig, ax = plt.subplots(figsize=(6.8, 3.8))
    cases = list(dict.fromkeys((r["generator"], r["data"]) for r in rows))
    for k, case in enumerate(cases):
        chosen = [r for r in rows if (r["generator"], r["data"]) == case]
        nodes = np.array([r["nodes"] for r in chosen])
        errors = np.array([r["e_theta"] for r in chosen], dtype=float)
        grid = np.unique(nodes)
        per = [errors[nodes == n] for n in grid]
        ax.plot(grid, [e.mean() for e in per], color=f"C{k}", marker="o", ms=2.5,
                label=f"{case[0]}, {case[1].replace('_', '-')}")
        ax.fill_between(grid, [e.min() for e in per], [e.max() for e in per], color=f"C{k}",
                        alpha=0.15, lw=0)
    ax.axvline(25, color="k", ls=":", lw=0.8)
    ax.set(xlabel="number of nodes N", ylabel=r"$E_\theta$ (rad)", ylim=(0, None))
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def sweep_curves(rows, columns=(("within_limit_fraction", "frames within\nthe limit"),
                                ("R", "R (nats)"), ("R_observed", "R under D^0's\nproto-symbols"),
                                ("e_theta", r"$E_\theta$ (rad)"))):
    """The mimesis loop's log for every run of ``development_sweep.csv`` (one line each)."""
    fig, axes = plt.subplots(len(columns), 1, figsize=(7, 2.0 * len(columns)), sharex=True)
    runs = list(dict.fromkeys((r["seed"], r["v_threshold"]) for r in rows))
    for k, run in enumerate(runs):
        chosen = [r for r in rows if (r["seed"], r["v_threshold"]) == run]
        loops = [int(r["loop"]) for r in chosen]
        for ax, (key, _) in zip(axes, columns, strict=True):
            ax.plot(loops, [float(r[key]) for r in chosen], lw=0.8, color=f"C{k % 10}",
                    label=f"seed {run[0]}, V_th {run[1]}")
    for ax, (_, label) in zip(axes, columns, strict=True):
        ax.set_ylabel(label, fontsize=8)
    axes[0].legend(fontsize=6, ncol=3)
    axes[-1].set_xlabel("loop")
    fig.tight_layout()
    return fig


def r_variants(folds_by_name, inputs, threshold=None):
    """Median R over the folds of every input, one bar group per input and a bar per variant
    (``folds_by_name``: ``{name: [Fold]}``), log scale; dashed: ``threshold``."""
    fig, ax = plt.subplots(figsize=(7.4, 3.4))
    x = np.arange(len(inputs))
    width = 0.8 / len(folds_by_name)
    for k, (name, folds) in enumerate(folds_by_name.items()):
        median = [np.median([f.R[f.inputs.index(b)] for f in folds]) for b in inputs]
        ax.bar(x - 0.4 + (k + 0.5) * width, np.maximum(median, 1e-1), width, label=name)
    if threshold is not None:
        ax.axhline(threshold, color="k", ls="--", lw=1, label="headline threshold")
    ax.set(xticks=x, xticklabels=inputs, yscale="log", ylabel="median R (nats)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def ga_ablations(rows, methods, behaviours):
    """Each GA run's gap to the DP path (nats) per behaviour, one marker per method."""
    fig, ax = plt.subplots(figsize=(7.4, 3.4))
    x = np.arange(len(behaviours))
    for k, method in enumerate(methods):
        for j, b in enumerate(behaviours):
            gaps = [r["gap_to_dp"] for r in rows if r["method"] == method and r["behaviour"] == b]
            ax.scatter(np.full(len(gaps), x[j] - 0.3 + 0.6 * k / max(len(methods) - 1, 1)), gaps,
                       s=10, color=f"C{k}", label=method if j == 0 else None)
    ax.axhline(0, color="k", lw=0.8)
    ax.set(xticks=x, xticklabels=behaviours, ylabel="log P(GA) - log P(DP path) (nats)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
