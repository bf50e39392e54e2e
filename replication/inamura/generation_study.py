"""Inamura Sec. 3.3 and 5.2: generation from the discrete proto symbols, by GA, by the exact
best path and by averaging, on the synthetic whole-body behaviours.

``python -m replication.inamura.generation_study [--out DIR]`` writes
``data/results/inamura/generation.csv``: per behaviour, the exact best path
(``dp``), the GA for each seed (``ga``), a GA allowed five times the generations
for the first seed (``ga_long``) and sampling-and-averaging for each seed
(``averaging``), with the likelihood reached, its gaps to the DP path and to the
upper bound, E_theta against the mean demonstration and the GA generations run
(the time each method takes is measured by ``bench/bench_genetic.py``), and
``ga_ablation.csv``: the same rows for the GA with one of its model-informed
parts replaced (:data:`ABLATIONS`), seeds as ``ga``, so that each compares with
the GA as built and with the DP path of ``generation.csv``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mimesis.discrete import fit_proto_symbols, generate_by_averaging, generation_error, mean_motion
from mimesis.elements import MotionElements
from mimesis.genetic import GeneticSettings, best_path, generate_by_ga
from replication.inamura.command import parse_out
from replication.inamura.recognition import ELEMENT_PARAMS, N_NODES
from replication.pipeline.cache import cached
from replication.pipeline.output import csv_writer, write_results
from replication.pipeline.parallel import parallel_map
from robot.whole_body import KNOWN, STEP, load_all

#: The behaviours learnt: the six of Table 1 and the stepping of Sec. 5.2.
BEHAVIOURS = (*KNOWN, STEP)
#: Repetitions 1-8 of each behaviour are learnt; 9 and 10 are held out (recognition after the loop).
N_TRAIN = 8
#: Seeds of the GA and of the averaging runs.
SEEDS = tuple(range(5))
#: A longer GA, once per behaviour (seed 0), to show what a smaller gap to the optimum does.
LONG_SETTINGS = GeneticSettings(n_generations=1000, patience=100)
#: Samples averaged per motion by the averaging baseline (the reference code's GEN_NUM).
N_AVERAGED = 30
#: The GA ablations: method -> the settings that differ from the GA as built.
ABLATIONS = {"ga_uniform_initial": {"initial": "uniform"},
             "ga_uniform_mutation": {"mutation": "uniform"},
             "ga_no_exit": {"exit": False}}


@dataclass(frozen=True)
class Learned:
    """Motion elements and each behaviour's proto symbol (``proto_symbols[b].score(theta)``)."""

    elements: MotionElements
    proto_symbols: dict


def split(data, n_train=N_TRAIN):
    """``(train, held_out)``: the first ``n_train`` recordings of each behaviour, and the rest."""
    return ({b: s[:n_train] for b, s in data.items()}, {b: s[n_train:] for b, s in data.items()})


def load_split(behaviours=BEHAVIOURS):
    """The whole-body recordings (:mod:`robot.whole_body`) split by :func:`split`."""
    return split(load_all(behaviours))


@cached(depends=("replication.inamura.generation_study",))
def learn(train, **dhmm_params) -> Learned:
    """B_C and B_D (Inamura Eq. 10, 11) on ``{behaviour: [(T, 20) radians]}``.

    The elements and nodes of Chapter 9-10 (:data:`ELEMENT_PARAMS`, :data:`N_NODES`),
    the codebook made of every behaviour learnt (the stepping included). Cached:
    chapters 11 and 12 and each run of the mimesis loop learn D^0 once between them.
    """
    elements = MotionElements(**ELEMENT_PARAMS).fit(train)
    return Learned(elements, fit_proto_symbols(elements, train, N_NODES, **dhmm_params))


def motion_length(sequences):
    """l: the rounded mean length of a behaviour's recordings (frames)."""
    return int(round(np.mean([len(s) for s in sequences])))


def _row(behaviour, method, seed, log_likelihood, motion, proto_symbol, reference, best,
         generations):
    return {"behaviour": behaviour, "method": method, "seed": seed,
            "log_likelihood": round(float(log_likelihood), 3),
            "gap_to_dp": round(float(log_likelihood - best.log_likelihood), 3),
            "gap_to_bound": round(float(best.upper_bound - log_likelihood), 3),
            "requantised_log_likelihood": round(float(proto_symbol.score(motion)), 3),
            "e_theta": round(generation_error(reference, motion), 4),
            "generations": generations}


@cached(depends=("replication.inamura.generation_study",))
def generation_rows(learned: Learned, train, seeds=SEEDS, settings: GeneticSettings | None = None,
                    behaviours=BEHAVIOURS):
    """The rows of ``generation.csv`` (see the module docstring), one dict per run.

    ``log_likelihood`` is the forward log P(O) (nats, exit included) of the
    generated label sequence (for averaging, of the averaged motion's Eq. 4
    labels); ``requantised_log_likelihood`` that of the decoded motion quantised
    again; ``e_theta`` (rad) against the time-normalised mean of the
    behaviour's training recordings; ``generations`` the GA generations run.
    Timings are measured by ``bench/bench_genetic.py``, not here: every column
    is the same on every run. The behaviours run in parallel (both cores, or a
    Dask cluster: :func:`replication.pipeline.parallel.parallel_map`).
    """
    jobs = [(learned, train[b], b, seeds, settings) for b in behaviours]
    return [row for rows in parallel_map(behaviour_rows, jobs, desc="GA study") for row in rows]


@cached(depends=("replication.inamura.generation_study",))
def ablation_rows(learned: Learned, train, seeds=SEEDS, behaviours=BEHAVIOURS):
    """The rows of ``ga_ablation.csv``: :func:`generation_rows`' columns for each of
    :data:`ABLATIONS` (``method``) and seed, plus ``fitness``, the GA's own objective.

    ``log_likelihood`` is always the forward log P(O) *with* the exit (what
    recognition scores), so that ``ga_no_exit`` compares with the others; its
    ``fitness`` is the objective without the exit that it maximised.
    """
    jobs = [(learned, train[b], b, seeds) for b in behaviours]
    return [row for rows in parallel_map(behaviour_ablation_rows, jobs, desc="GA ablations")
            for row in rows]


def behaviour_ablation_rows(learned: Learned, recordings, behaviour, seeds):
    """:func:`ablation_rows` of one behaviour."""
    proto = learned.proto_symbols[behaviour]
    dhmm = proto.dhmm
    reference = mean_motion(recordings)
    length = motion_length(recordings)
    best = best_path(dhmm.self_transition_, dhmm.emission_, length)
    rows = []
    for method, changed in ABLATIONS.items():
        for seed in seeds:
            motion, result = generate_by_ga(proto, length, GeneticSettings(**changed),
                                            random_state=seed)
            row = _row(behaviour, method, seed, dhmm.score(result.labels), motion, proto,
                       reference, best, len(result.history) - 1)
            rows.append({**row, "fitness": round(result.log_likelihood, 3)})
    return rows


def behaviour_rows(learned: Learned, recordings, behaviour, seeds, settings):
    """:func:`generation_rows` of one behaviour, whose training ``recordings`` are given."""
    proto = learned.proto_symbols[behaviour]
    dhmm = proto.dhmm
    reference = mean_motion(recordings)
    length = motion_length(recordings)
    best = best_path(dhmm.self_transition_, dhmm.emission_, length)
    rows = [_row(behaviour, "dp", "", best.log_likelihood,
                 learned.elements.decode(best.labels), proto, reference, best, "")]
    runs = [("ga", seed, settings) for seed in seeds] + [("ga_long", seeds[0], LONG_SETTINGS)]
    for method, seed, ga_settings in runs:
        motion, result = generate_by_ga(proto, length, ga_settings, random_state=seed)
        rows.append(_row(behaviour, method, seed, result.log_likelihood, motion, proto,
                         reference, best, len(result.history) - 1))
    for seed in seeds:
        motion = generate_by_averaging(proto, N_AVERAGED, random_state=seed)
        rows.append(_row(behaviour, "averaging", seed, proto.score(motion), motion, proto,
                         reference, best, ""))
    return rows


def main(argv=None):
    out = parse_out(argv, "python -m replication.inamura.generation_study",
                    "Inamura Sec. 3.3 and 5.2: write generation.csv (GA, best path, averaging)")
    train, _ = load_split()
    learned = learn(train)
    paths = write_results(out, {"generation.csv": csv_writer(generation_rows(learned, train)),
                                "ga_ablation.csv": csv_writer(ablation_rows(learned, train))})
    for path in paths:
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
