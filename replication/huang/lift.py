"""The lift of generated motions: each pure primitive against its recordings (chapter 5).

Two measures of a trajectory come from its FK estimate
(:func:`robot.estimate.estimate_grasp`): how far the palms rise after they stop
closing (:attr:`~robot.estimate.GraspEstimate.lift`) and the height at which they
stop (``box_height``, the closing height). For each of the four primitives, mixed
with c = 1 in its scenario as in the tables, the generated motion of every seed of
:data:`~replication.huang.scenarios.GENERATION_SEEDS` is compared with the primitive's 15
training recordings, for the paper's averaging and for the reference code's
(:data:`AVERAGINGS`). The diagnosis (:func:`diagnosis`) says where the lift is lost:
in the states (their means) or in the averaging (when the sampled state paths
leave the grasp state, against how long the recorded lift lasts).
"""

from __future__ import annotations

import numpy as np

from mimesis import interpolate
from mimesis.checks import check_random_state
from mimesis.generation import REFERENCE_STATE_PATHS, averaged_states
from replication.huang.experiment import CACHE_DATA, generate_motion, train_models
from replication.huang.scenarios import GENERATION_SEEDS, N_SAMPLES, SCENARIOS
from replication.pipeline.cache import cached
from robot.demonstrations import SAMPLE_RATE_HZ, load_primitive
from robot.estimate import estimate_grasp
from robot.icub import load_icub

#: The averagings compared, by name: the ``state_paths`` of :func:`mimesis.generate`.
#: "paper" (1) is the headline generation of every table; "reference C++" draws each
#: sample along the average of the reference code's ``GEN_NUM_Q`` state paths.
AVERAGINGS = {"paper": 1, "reference C++": REFERENCE_STATE_PATHS}
#: Issue 24's goal, fixed before the results: a generated lift within this fraction
#: of its recordings' median lift.
TOLERANCE = 0.25


def pure_primitives():
    """``(primitive, scenario, coefficients)`` of the four pure primitives (c = 1)."""
    return [(name, scenario, tuple(float(k == j) for k in range(2)))
            for scenario in SCENARIOS.values() for j, name in enumerate(scenario.primitives)]


#: The measures of :func:`lift_rows` that :func:`lift_summary` summarises, metres.
MEASURES = ("lift_m", "closing_height_m", "bottom_m", "top_m")


def _measures(estimate, times):
    """The lift measures of one FK estimate: metres, and the grasp instant's timing."""
    k = estimate.grasp_index
    height = estimate.midpoint[:, 2]
    top = k + int(np.argmax(height[k:]))
    return {"lift_m": estimate.lift, "closing_height_m": estimate.box_height,
            "bottom_m": float(height[:top + 1].min()), "top_m": float(height[top]),
            "grasp_fraction": k / (len(times) - 1), "rise_time_s": float(times[top] - times[k])}


@cached(data=CACHE_DATA)
def lift_rows(seeds=GENERATION_SEEDS):
    """One dict per trajectory: every recording and every seed's generated motion.

    Keys: ``primitive``; ``source`` ("recordings" or a name of :data:`AVERAGINGS`);
    ``seed`` (the recording's index for recordings); ``lift_m`` and
    ``closing_height_m`` (metres); ``top_m`` (their sum, the highest palm midpoint
    after the grasp instant) and ``bottom_m`` (the lowest before that top, metres);
    ``grasp_fraction`` (the grasp instant as a fraction of
    the duration); ``rise_time_s`` (seconds from the grasp instant to that top).
    """
    body, models = load_icub(), train_models()
    rows = []
    for name, scenario, coefficients in pure_primitives():
        recordings = load_primitive(name)
        for k, (q, t) in enumerate(zip(recordings.sequences, recordings.times, strict=True)):
            rows.append({"primitive": name, "source": "recordings", "seed": k,
                         **_measures(estimate_grasp(body, q, t), t)})
        for source, state_paths in AVERAGINGS.items():
            for seed in seeds:
                motion = generate_motion(models, scenario.primitives, coefficients, body,
                                         seed, state_paths=state_paths)
                rows.append({"primitive": name, "source": source, "seed": int(seed),
                             **_measures(estimate_grasp(body, motion.trajectory, motion.times),
                                         motion.times)})
    return rows


def lift_summary(rows, tolerance=TOLERANCE):
    """Per primitive and source of :func:`lift_rows`: the spread of each of :data:`MEASURES`.

    One dict each with ``primitive``, ``source``, ``n`` and, for every measure
    (say ``lift_m``), its median, min and max over the source's trajectories
    (``lift_m_median``, ``lift_m_min``, ``lift_m_max``). A generated source also has
    ``lift_ratio`` (its median lift over the recordings' median), ``height_offset_m``
    (its median closing height minus the recordings') and ``within`` (how many seeds
    lift within ``tolerance`` of the recordings' median lift).
    """
    summary = []
    for name, _, _ in pure_primitives():
        recorded = None
        for source in ("recordings", *AVERAGINGS):
            picked = [r for r in rows if r["primitive"] == name and r["source"] == source]
            if not picked:
                raise ValueError(f"no rows of {name} from {source!r}")
            entry = {"primitive": name, "source": source, "n": len(picked)}
            for measure in MEASURES:
                values = np.array([r[measure] for r in picked])
                entry |= {f"{measure}_median": float(np.median(values)),
                          f"{measure}_min": float(values.min()),
                          f"{measure}_max": float(values.max())}
            if recorded is None:
                recorded = entry
            else:
                lift = np.array([r["lift_m"] for r in picked])
                entry["lift_ratio"] = entry["lift_m_median"] / recorded["lift_m_median"]
                entry["height_offset_m"] = (entry["closing_height_m_median"]
                                            - recorded["closing_height_m_median"])
                entry["within"] = int(np.sum(np.abs(lift / recorded["lift_m_median"] - 1)
                                             <= tolerance))
            summary.append(entry)
    return summary


def boundary_spread(model, state, state_paths, seeds=GENERATION_SEEDS, n_samples=N_SAMPLES):
    """When the state sequences behind one generated motion leave ``state``, and how spread.

    The state sequences are the ones :func:`mimesis.generate` draws with the same
    ``n_samples``, seed and ``state_paths`` (:func:`mimesis.generation.averaged_states`).
    Each sequence's exit from ``state`` is placed in the generated motion's time, its
    normalised time times T_u / rate. Returns ``(mean, sd)`` in seconds, averaged over
    ``seeds``; the SD is how far apart in the average the samples' steps out of
    ``state`` fall.
    """
    means, sds = [], []
    for seed in seeds:
        states, lengths = averaged_states(model, n_samples, state_paths,
                                          check_random_state(seed))
        exits = (states <= state).sum(axis=1) / lengths * round(lengths.mean()) / SAMPLE_RATE_HZ
        means.append(exits.mean())
        sds.append(exits.std(ddof=1))
    return float(np.mean(means)), float(np.mean(sds))


@cached(data=CACHE_DATA)
def diagnosis(seeds=GENERATION_SEEDS):
    """Where each pure primitive's lift goes, one dict per primitive.

    - ``grasp_state``: the state (0-based, of ``n_states``) the recordings are in at
      their grasp instant (the most common over their Viterbi paths), with its stay
      ``grasp_state_s`` and the stays after it ``after_s`` (seconds, Eq. 5);
    - ``state_mean_lift_m``: the lift the state means hold, the highest FK palm
      midpoint of the means of the states from ``grasp_state`` on minus that of
      ``grasp_state``: what an averaging with no timing spread would keep;
    - ``rise_time_s``: the recordings' median time from the grasp instant to the top;
    - ``exit_sd_s`` per averaging (a dict by name of :data:`AVERAGINGS`): the spread of
      the sampled steps out of ``grasp_state`` (:func:`boundary_spread`).
    """
    body, models = load_icub(), train_models()
    rows = []
    for name, scenario, coefficients in pure_primitives():
        model = interpolate([models[p] for p in scenario.primitives], coefficients)
        recordings = load_primitive(name)
        grasp = []
        rise = []
        for q, t in zip(recordings.sequences, recordings.times, strict=True):
            estimate = estimate_grasp(body, q, t)
            grasp.append(int(model.decode(q)[1][estimate.grasp_index]))
            rise.append(_measures(estimate, t)["rise_time_s"])
        g = int(np.bincount(grasp).argmax())
        heights = body.palm_positions(model.means_).mean(axis=1)[:, 2]
        stays = model.durations_ / SAMPLE_RATE_HZ
        rows.append({
            "primitive": name, "n_states": len(model.means_), "grasp_state": g,
            "grasp_state_share": grasp.count(g) / len(grasp),
            "grasp_state_s": float(stays[g]), "after_s": float(stays[g + 1:].sum()),
            "state_mean_lift_m": float(heights[g:].max() - heights[g]),
            "rise_time_s": float(np.median(rise)),
            "exit_sd_s": {source: boundary_spread(model, g, paths, seeds)[1]
                          for source, paths in AVERAGINGS.items()},
        })
    return rows


def profiles(name, seed=GENERATION_SEEDS[0]):
    """The palm curves of one primitive: its recordings and its motions generated with ``seed``.

    Maps ``"recordings"`` and each name of :data:`AVERAGINGS` to a list of
    ``(times (T,) s, height (T,) m, separation (T,) m, grasp_index)``, the palm
    midpoint's height and the palm separation of :func:`robot.estimate.estimate_grasp`.
    """
    body, models = load_icub(), train_models()
    pure = {n: (s, c) for n, s, c in pure_primitives()}
    if name not in pure:
        raise ValueError(f"unknown primitive {name!r}; expected one of {sorted(pure)}")
    scenario, coefficients = pure[name]
    recordings = load_primitive(name)
    curves = {"recordings": list(zip(recordings.times, recordings.sequences, strict=True))}
    for source, state_paths in AVERAGINGS.items():
        motion = generate_motion(models, scenario.primitives, coefficients, body, seed,
                                 state_paths=state_paths)
        curves[source] = [(motion.times, motion.trajectory)]
    out = {}
    for source, pairs in curves.items():
        out[source] = []
        for times, q in pairs:
            estimate = estimate_grasp(body, q, times)
            out[source].append((times, estimate.midpoint[:, 2], estimate.separation,
                                estimate.grasp_index))
    return out
