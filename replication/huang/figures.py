"""Figures and tables of the book's chapters on the Mimesis Model (matplotlib).

The drawings of bodies and raw demonstrations are in :mod:`robot.drawing`; this
module draws what the chapters on abstraction, interpolation and generation
(Huang 2013 Sec. II-B to II-D) compute with :mod:`mimesis` (the analyses
themselves live there: :mod:`mimesis.interpolation`, :mod:`mimesis.model_selection`,
:mod:`mimesis.duration`).
Every function returning a figure takes its numbers as arguments, so that what
is drawn is what the chapter's tables show. Angles are plotted in degrees, times
in seconds; frames are at ``sample_rate_hz``.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from mimesis import interpolate
from mimesis.generation import sample_normalised
from mimesis.interpolation import mixed_stay_times, variance_ratio
from mimesis.model_selection import summed_selection


def _label(name):
    return name.replace("_", " ")


def scene_rows(scenes):
    """One table row per primitive of ``load_scenes()``: box, stand, lift, lean, durations.

    Returns ``(header, rows)``; lengths in cm, leans in degrees, durations in seconds
    (the minimum and maximum over the repetitions).
    """
    header = ["primitive", "box, depth x length x height (cm)", "stand (cm)", "lift (cm)",
              "trunk lean (deg)", "duration (s)", "repetitions"]
    rows = []
    for name, scene in scenes["primitives"].items():
        reps = scene["repetitions"]
        if not reps:
            raise ValueError(f"primitive {name!r} has no repetitions in the scene file")
        lean = np.rad2deg([r["torso_pitch_rad"] for r in reps])
        duration = [r["duration_s"] for r in reps]
        lift = 100 * np.array([r["lift_m"] for r in reps])
        box = " x ".join(f"{100 * s:.0f}" for s in scene["box_size_m"])
        rows.append((_label(name), box, round(100 * scene["stand_height_m"]),
                     _span(lift, 0), _span(lean, 0), _span(duration, 1), len(reps)))
    return header, rows


def _span(values, decimals):
    """``"lo-hi"`` (or one value when they agree) at ``decimals`` decimals."""
    lo, hi = (f"{v:.{decimals}f}" for v in (np.min(values), np.max(values)))
    return lo if lo == hi else f"{lo}-{hi}"


def state_durations(models, lengths):
    """Each model's expected state durations stacked into one bar, beside its data's lengths.

    ``models`` maps primitive -> fitted HMM; ``lengths`` primitive -> the frame
    counts of its training sequences. One horizontal bar per primitive, a
    segment per state (``durations_``, frames); the dots are the training
    lengths and the black tick their mean.
    """
    fig, ax = plt.subplots(figsize=(7.0, 0.6 + 0.55 * len(models)))
    for row, (name, model) in enumerate(models.items()):
        left = np.r_[0.0, np.cumsum(model.durations_)[:-1]]
        n = len(model.durations_)
        ax.barh(row, model.durations_, left=left, height=0.5, edgecolor="w", linewidth=0.8,
                color=[plt.cm.viridis(i / max(n - 1, 1)) for i in range(n)])
        frames = np.asarray(lengths[name], dtype=float)
        ax.plot(frames, np.full(len(frames), row + 0.38), "k.", ms=3)
        ax.plot([frames.mean()] * 2, [row - 0.3, row + 0.3], "k-", lw=1.5)
    ax.set_yticks(range(len(models)), [_label(n) for n in models])
    ax.invert_yaxis()
    ax.set_xlabel(r"frames (one segment per state: its expected duration $s_i$)")
    ax.grid(axis="y", visible=False)
    fig.tight_layout()
    return fig


def selection_curves(selections, marked=None):
    """Held-out log-likelihood per frame against the number of states (two panels).

    ``selections`` maps primitive -> :class:`~mimesis.StateSelection`; left, one
    curve per primitive with standard errors; right, their sum. ``marked`` (a
    number of states) is drawn as a vertical line on both.
    """
    fig, (ax, total) = plt.subplots(1, 2, figsize=(9.0, 3.4))
    for name, s in selections.items():
        ax.errorbar(s.candidates, s.mean, yerr=s.sem, marker="o", ms=3, capsize=2,
                    label=_label(name))
    mean, sem = summed_selection(selections.values())
    candidates = next(iter(selections.values())).candidates
    total.errorbar(candidates, mean, yerr=sem, marker="o", ms=3, capsize=2, color="k")
    for a in (ax, total):
        a.set_xlabel(r"number of states $N$")
        if marked is not None:
            a.axvline(marked, color="0.5", ls=":", lw=1)
    ax.set_ylabel("held-out log-likelihood per frame (nats)")
    ax.legend(fontsize=8)
    total.set_title("sum over the four primitives", fontsize=10)
    fig.tight_layout()
    return fig


def distance_heatmap(distances, labels):
    """The Eq. 3 distance matrix as an annotated image (one axis)."""
    distances = np.asarray(distances)
    fig, ax = plt.subplots(figsize=(4.4, 3.6))
    image = ax.imshow(distances, cmap="viridis")
    ticks = range(len(labels))
    ax.set_xticks(ticks, [_label(n) for n in labels], rotation=30)
    ax.set_yticks(ticks, [_label(n) for n in labels])
    ax.grid(False)
    for i in ticks:
        for j in ticks:
            ax.text(j, i, f"{distances[i, j]:.1f}", ha="center", va="center", fontsize=8,
                    color="w" if distances[i, j] < distances.max() / 2 else "k")
    fig.colorbar(image, ax=ax, label=r"$DB$ (Eq. 3)")
    fig.tight_layout()
    return fig


def proto_symbol_space(space, mixtures=None):
    """The anchors of a 3-D :class:`~mimesis.ProtoSymbolSpace` and interpolated points.

    ``mixtures`` maps a scenario name to ``(located (K, 3), embedded (K, 3))``: the
    points ``space.locate`` gives (crosses, joined to the anchors by a line) and
    those ``space.embed`` gives (dots).
    """
    if space.coordinates_.shape[1] != 3:
        raise ValueError(f"need a 3-D space, got {space.coordinates_.shape[1]} dimensions")
    fig = plt.figure(figsize=(5.5, 4.8))
    ax = fig.add_subplot(projection="3d")
    for name, point in space.points_.items():
        ax.scatter(*point, color="k", s=30, depthshade=False)
        ax.text(*point, " " + _label(name), fontsize=8)
    for k, (name, (located, embedded)) in enumerate((mixtures or {}).items()):
        color = f"C{k}"
        ax.plot(*np.asarray(located).T, "x-", color=color, lw=0.8, label=f"{name}: locate")
        ax.scatter(*np.asarray(embedded).T, color=color, s=18, depthshade=False,
                   label=f"{name}: embed")
    ax.set(xlabel=r"$y_1$", ylabel=r"$y_2$", zlabel=r"$y_3$")
    if mixtures:
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


def interpolation_panels(models, names, coefficients, joint, joint_name):
    """Eq. 6, 10 and 11 at work between two proto symbols: a figure of three panels.

    Stay time of each state against the first model's coefficient; the mean of
    column ``joint`` per state for each coefficient; and the ratio of the mixed
    variance to the linearly mixed one, sum c_j^2 sigma_j^2 / sum c_j sigma_j^2,
    averaged over states and joints.
    """
    coefficients = np.asarray(coefficients, dtype=float)
    fine = np.linspace(0.0, 1.0, 21)
    stays = mixed_stay_times(models, fine)
    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.4))
    for i in range(stays.shape[1]):
        axes[0].plot(fine, stays[:, i], color=plt.cm.viridis(i / (stays.shape[1] - 1)), lw=1)
    axes[0].set(xlabel=f"$c$ ({_label(names[0])})", ylabel=r"stay time $s_i$ (frames)",
                title="Eq. 6: one line per state")
    for c in coefficients:
        mixed = interpolate(models, [c, 1.0 - c])
        axes[1].plot(np.arange(1, mixed.n_states + 1), np.rad2deg(mixed.means_[:, joint]),
                     marker="o", ms=3, label=f"$c = {c:g}$")
    axes[1].set(xlabel=r"state $i$", ylabel=f"mean of {joint_name} (deg)", title="Eq. 10")
    axes[1].legend(fontsize=7)
    ratio = [variance_ratio(models, (c, 1.0 - c)) for c in fine]
    axes[2].plot(fine, ratio, color="k")
    axes[2].set(xlabel=f"$c$ ({_label(names[0])})", ylim=(0, 1.05),
                ylabel="mixed / linearly mixed variance", title=r"Eq. 11: $c^2$ rule")
    fig.tight_layout()
    return fig


def sampled_motions(model, n_samples, random_state):
    """The samples behind one :func:`mimesis.generate` call and their average.

    Draws exactly as ``generate(model, n_samples, random_state)`` does, so the
    average equals its result. Returns ``(samples, normalised, average)``: the
    ``n_samples`` sampled ``(T_k, D)`` motions, the same time-normalised to
    ``(n_samples, T_u, D)`` (Eq. 12), and their ``(T_u, D)`` mean.
    """
    samples, normalised = sample_normalised(model, n_samples, random_state)
    return samples, normalised, normalised.mean(axis=0)


def samples_and_average(samples, normalised, average, joint, joint_name, sample_rate_hz):
    """Sampled motions of one joint before and after Eq. 12, with their average (2 axes)."""
    fig, (raw, norm) = plt.subplots(1, 2, figsize=(9.0, 3.4), sharey=True)
    for s in samples:
        raw.plot(np.arange(len(s)) / sample_rate_hz, np.rad2deg(s[:, joint]), color="0.6",
                 lw=0.6)
    times = np.arange(normalised.shape[1]) / sample_rate_hz
    for s in normalised:
        norm.plot(times, np.rad2deg(s[:, joint]), color="0.6", lw=0.6)
    norm.plot(times, np.rad2deg(average[:, joint]), color="C3", lw=2, label="average")
    raw.set(xlabel="time (s)", ylabel=f"{joint_name} (deg)",
            title=f"{len(samples)} sampled motions")
    norm.set(xlabel="time (s)", title="time-normalised (Eq. 12) and averaged")
    norm.legend(fontsize=8)
    fig.tight_layout()
    return fig


def generated_against_demonstrations(demonstrations, generated, joints, joint_names,
                                     sample_rate_hz):
    """Per primitive (one column each), demonstrations in grey and the generated motion.

    ``demonstrations`` maps primitive -> list of ``(T_k, D)`` training sequences;
    ``generated`` primitive -> ``(T, D)``; one row of axes per entry of ``joints``.
    """
    fig, axes = plt.subplots(len(joints), len(demonstrations), squeeze=False,
                             figsize=(2.8 * len(demonstrations), 2.4 * len(joints)),
                             sharex="col")
    for col, (name, sequences) in enumerate(demonstrations.items()):
        for row, (joint, joint_name) in enumerate(zip(joints, joint_names, strict=True)):
            ax = axes[row, col]
            for s in sequences:
                ax.plot(np.arange(len(s)) / sample_rate_hz, np.rad2deg(s[:, joint]),
                        color="0.7", lw=0.6)
            motion = generated[name]
            ax.plot(np.arange(len(motion)) / sample_rate_hz, np.rad2deg(motion[:, joint]),
                    color="C3", lw=1.8)
            if col == 0:
                ax.set_ylabel(f"{joint_name} (deg)", fontsize=8)
            if row == 0:
                ax.set_title(_label(name), fontsize=10)
            if row == len(joints) - 1:
                ax.set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def length_spread(coefficients, lengths, expected, sample_rate_hz, name):
    """Generated durations over seeds (box per coefficient) and the mixed stay times' sum.

    ``lengths`` is ``(K, S)`` frames for the ``K`` coefficients, ``expected`` ``(K,)``
    the sum of the mixed stay times (frames). One axis, in seconds.
    """
    coefficients = np.asarray(coefficients, dtype=float)
    seconds = np.asarray(lengths) / sample_rate_hz
    fig, ax = plt.subplots(figsize=(5.5, 3.4))
    ax.boxplot(seconds.T, positions=coefficients, widths=0.05, manage_ticks=False)
    ax.plot(coefficients, np.asarray(expected) / sample_rate_hz, "o--", color="C3", ms=4,
            label="sum of mixed stay times")
    ax.set(xlabel=f"$c$ ({_label(name)})", ylabel="generated duration (s)",
           xlim=(coefficients.min() - 0.1, coefficients.max() + 0.1))
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def lift_profiles(curves, title):
    """Palm-midpoint height and palm separation against time, grasp instants marked.

    ``curves`` maps a source to a list of ``(times (T,) s, height (T,) m,
    separation (T,) m, grasp_index)`` (:func:`replication.huang.lift.profiles`): the
    ``"recordings"`` in grey, the other sources in colour, one dot where each stops
    closing. Two axes, in cm.
    """
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.4), sharex=True)
    colours = iter(("C3", "C0", "C2", "C1"))
    for source, entries in curves.items():
        recorded = source == "recordings"
        colour = "0.65" if recorded else next(colours)
        for k, (times, height, separation, grasp) in enumerate(entries):
            label = source if k == 0 else None
            for ax, values in zip(axes, (height, separation), strict=True):
                ax.plot(times, 100 * values, color=colour, lw=0.6 if recorded else 1.8,
                        label=label)
                ax.plot(times[grasp], 100 * values[grasp], "o", color=colour,
                        ms=3 if recorded else 6, mec="k" if not recorded else colour, mew=0.6)
    axes[0].set_ylabel("palm midpoint height (cm)")
    axes[1].set_ylabel("palm separation (cm)")
    for ax in axes:
        ax.set_xlabel("time (s)")
    axes[0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
