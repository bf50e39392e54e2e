"""Inamura Sec. 4.2 and 5.3: the mimesis loop on the iCub with its knees limited to 40 deg.

The learner is the iCub (``iCubGazeboV2_5``) whose knees are limited, for this
experiment, to 40 deg of flexion (its own knees bend to 124 deg; the synthetic
performer's stepping bends them to about 95). The database D^0 holds the
performer's recordings (repetitions 1-8 of the six behaviours of Table 1 and of
the stepping); the loop generates stepping by GA, clips the knees into the
limit (:class:`mimesis.development.JointLimit`), judges the clipped motion,
keeps it if good and relearns (:func:`mimesis.development.develop`).

Choices (the paper gives none of these values):

* alpha = 1 / median E_theta and beta = median R over :data:`N_CALIBRATION`
  GA generations from D^0, clipped; so each term of V is about 1 for a typical
  first motion, and :data:`V_THRESHOLD` = 2 accepts a motion at least as good
  as a typical first one in the sum of the two. Fixed before any loop ran.
* Relearning refits the stepping CHMM (its elements) on the grown stepping
  data and every DHMM on the requantised database; the other behaviours' CHMMs
  are not refit, their data do not change (EM from the same start on the same
  data gives the same models).
* Areas A and B of Fig. 7 (:func:`areas`), per leg in (hip pitch, knee, ankle
  pitch), degrees: over the frames where the human's knee bends beyond the
  limit, H is the human trajectory and S the same clipped to the limit. An
  element is in A if it lies within :data:`AREA_RADIUS_DEG` of H and nearer H
  than S, in B if within that radius of S and nearer S than H.

``python -m replication.inamura.development_study [--out DIR]`` writes
``data/results/inamura/development.csv`` (one row per loop of the run with seed
:data:`SEED` and V_th :data:`V_THRESHOLD`); :mod:`replication.inamura.loop_sweep`
runs the loop over other seeds and thresholds.
"""

from __future__ import annotations

import numpy as np

from mimesis import recognize
from mimesis.development import JointLimit, Judge, develop
from mimesis.discrete import fit_proto_symbols, generation_error, mean_motion
from mimesis.genetic import GeneticSettings, generate_by_ga
from replication.inamura.command import parse_out
from replication.inamura.generation_study import Learned, learn, load_split, motion_length
from replication.inamura.recognition import N_NODES
from replication.pipeline.cache import cached
from replication.pipeline.output import csv_writer, write_results
from robot.whole_body import DATA_DIR, STEP, WHOLE_BODY_JOINTS, joint_limits

#: The experiment's knee limit: flexion up to this many degrees (iCub sign: knee >= -40 deg).
KNEE_LIMIT_DEG = 40.0
#: Loops of the mimesis loop (Inamura Sec. 5.3).
N_LOOPS = 80
#: GA generations from D^0 that calibrate alpha and beta.
N_CALIBRATION = 10
#: Accept V <= this (our reading of Eq. 13's rule; the literal reading accepts V > it).
V_THRESHOLD = 2.0
#: The GA of the loop (that of :mod:`mimesis.genetic`'s defaults).
LOOP_SETTINGS = GeneticSettings()
#: Radius of areas A and B, degrees.
AREA_RADIUS_DEG = 10.0
#: Seed of the loop's generations (the calibration uses the seeds before it).
SEED = 1000
KNEES = tuple(WHOLE_BODY_JOINTS.index(f"{side}_knee") for side in "lr")
LEG_COLUMNS = {side: tuple(WHOLE_BODY_JOINTS.index(f"{side}_{j}")
                           for j in ("hip_pitch", "knee", "ankle_pitch")) for side in "lr"}


def knee_limit(limit_deg=KNEE_LIMIT_DEG):
    """The learner: knees between -``limit_deg`` (flexion) and the iCub's own upper limit."""
    lower, upper = np.full(20, -np.inf), np.full(20, np.inf)
    _, icub_upper = joint_limits()
    for k in KNEES:
        lower[k], upper[k] = -np.deg2rad(limit_deg), icub_upper[k]
    return JointLimit(lower, upper)


def relearner(start: Learned, target):
    """``learn(database)`` for the loop: the target's elements refit, every DHMM refit."""
    def relearn(database):
        elements = start.elements.refit(target, database[target])
        return Learned(elements, fit_proto_symbols(elements, database, N_NODES))
    return relearn


def ga_generator(length, settings=LOOP_SETTINGS):
    """``generate(models, target, rng)`` for the loop: GA generation (Inamura Sec. 3.3)."""
    def generate(models, target, rng):
        return generate_by_ga(models.proto_symbols[target], length, settings, random_state=rng)[0]
    return generate


@cached(depends=("replication.inamura.development_study",), data=(DATA_DIR,))
def calibration_motions(target=STEP, n_runs=N_CALIBRATION):
    """The GA motions from D^0's models that calibrate the judge, before any limit.

    ``n_runs`` motions ``(l, 20)`` radians, seeds 0 to ``n_runs`` - 1, generated as
    the loop generates (:func:`ga_generator`). Cached: the same motions serve every
    learner and rule :func:`run` is asked for; only the limit applied to them differs.
    """
    train, _ = load_split()
    generate = ga_generator(motion_length(train[target]))
    learned = learn(train)
    return [generate(learned, target, np.random.default_rng(seed)) for seed in range(n_runs)]


def calibrate(motions, limit, reference, proto_symbols):
    """``(alpha, beta)``: 1 / median E_theta and median R of ``motions`` clipped by ``limit``."""
    clipped = [limit.apply(motion) for motion in motions]
    e = [generation_error(reference, motion) for motion in clipped]
    r = [recognize(motion, proto_symbols).margin for motion in clipped]
    return 1.0 / float(np.median(e)), float(np.median(r))


def max_knee_deg(motion):
    """The largest knee flexion (degrees, positive) of a ``(T, 20)`` motion, either leg."""
    return float(-np.rad2deg(np.asarray(motion)[:, KNEES].min()))


@cached(depends=("replication.inamura.development_study",), data=(DATA_DIR,))
def run(n_loops=N_LOOPS, limit_deg=KNEE_LIMIT_DEG, rule="below", target=STEP, seed=SEED,
        v_threshold=V_THRESHOLD):
    """The loop end to end; returns ``(development, setup)``, setup a dict of what it used.

    ``limit_deg`` None is a learner without a knee limit. The models learnt from
    D^0 and the calibration's motions come from the results cache, so runs that
    differ only in the limit, the rule or the loops share them.
    """
    train, held_out = load_split()
    start = learn(train)
    reference = mean_motion(train[target])
    length = motion_length(train[target])
    limit = knee_limit(limit_deg) if limit_deg is not None else JointLimit.free(20)
    alpha, beta = calibrate(calibration_motions(target), limit, reference, start.proto_symbols)
    judge = Judge(alpha, beta, v_threshold, rule=rule)
    development = develop(train, target, learn=relearner(start, target),
                          generate=ga_generator(length), limit=limit, judge=judge,
                          reference=reference, n_loops=n_loops, random_state=seed,
                          models=start)
    return development, {"start": start, "train": train, "held_out": held_out,
                         "reference": reference, "limit": limit, "judge": judge}


def loop_rows(development, **extra):
    """The rows of ``development.csv``, one per loop (:class:`mimesis.development.LoopRecord`),
    each starting with the ``extra`` columns."""
    return [{**extra, "loop": r.loop, "accepted": int(r.accepted), "label": r.judgement.label,
             "e_theta": round(r.judgement.e_theta, 4), "R": round(r.judgement.margin, 2),
             "V": round(r.judgement.value, 4), "database_size": r.database_size,
             "max_knee_deg": round(max_knee_deg(r.generated), 2),
             "within_limit_fraction": round(r.within_limit_fraction, 4)}
            for r in development.records]


def leg_points(motion_or_means, side):
    """The (hip pitch, knee, ankle pitch) columns of one leg, degrees: ``(n, 3)``."""
    return np.rad2deg(np.asarray(motion_or_means)[:, list(LEG_COLUMNS[side])])


def target_elements(elements, target=STEP):
    """The means ``(n, 20)`` of the target behaviour's elements."""
    return elements.means_[[k for k, tag in enumerate(elements.tags_) if tag[0] == target]]


def areas(elements, reference, side, limit_deg=KNEE_LIMIT_DEG, radius_deg=AREA_RADIUS_DEG,
          target=STEP):
    """Indices (into :func:`target_elements`) of the elements in areas A and B of one leg.

    See the module docstring for the rule. Returns ``(a, b)``, two int arrays.
    """
    human = leg_points(reference, side)
    beyond = human[:, 1] < -limit_deg
    if not beyond.any():
        return np.array([], dtype=int), np.array([], dtype=int)
    h = human[beyond]
    s = h.copy()
    s[:, 1] = -limit_deg
    points = leg_points(target_elements(elements, target), side)
    d_h = np.linalg.norm(points[:, None] - h[None], axis=2).min(axis=1)
    d_s = np.linalg.norm(points[:, None] - s[None], axis=2).min(axis=1)
    return (np.flatnonzero((d_h <= radius_deg) & (d_h < d_s)),
            np.flatnonzero((d_s <= radius_deg) & (d_s < d_h)))


def recognition_rows(proto_symbols, held_out):
    """Label and R of every held-out human recording under ``proto_symbols``."""
    rows = []
    for behaviour, motions in held_out.items():
        for k, motion in enumerate(motions):
            result = recognize(motion, proto_symbols)
            rows.append({"input": behaviour, "repetition": k, "label": result.label,
                         "R": round(result.margin, 1)})
    return rows


def elements_figure(ax, elements, reference, side, selves=(), limit_deg=KNEE_LIMIT_DEG,
                    target=STEP):
    """Fig. 6/7 analogue on a 3-D axis: the target's elements, the human and self trajectories."""
    human = leg_points(reference, side)
    for k, motion in enumerate(selves):
        p = leg_points(motion, side)
        ax.plot(*p.T, color="C1", lw=0.6, alpha=0.4, label="self (accepted)" if k == 0 else None)
    ax.plot(*human.T, color="k", lw=1.5, label="human (mean)")
    points = leg_points(target_elements(elements, target), side)
    in_a, in_b = areas(elements, reference, side, limit_deg, target=target)
    other = np.setdiff1d(np.arange(len(points)), np.union1d(in_a, in_b))
    ax.scatter(*points[other].T, color="C0", s=12, label="elements")
    ax.scatter(*points[in_a].T, color="C2", s=30, marker="^", label=f"area A ({len(in_a)})")
    ax.scatter(*points[in_b].T, color="C3", s=30, marker="s", label=f"area B ({len(in_b)})")
    ax.set(xlabel=f"{side}_hip_pitch (deg)", ylabel=f"{side}_knee (deg)",
           zlabel=f"{side}_ankle_pitch (deg)")
    return in_a, in_b


def main(argv=None):
    out = parse_out(argv, "python -m replication.inamura.development_study",
                    "Inamura Sec. 4.2 and 5.3: write development.csv, the mimesis loop")
    development, _ = run()
    path, = write_results(out, {"development.csv": csv_writer(loop_rows(development))})
    print(development.outcome)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
