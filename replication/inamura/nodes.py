"""Sec. 5.4: the number of nodes of the swing proto-symbol, by the generation error E_theta.

The motion elements are learned from the six known behaviours (the headline
codebook of Table 1); for each number of nodes N a swing DHMM is trained on the
swing recordings, a motion is generated from it, and E_theta (Eq. 12) measures
it against the demonstrated swing, a time-normalised mean of recordings. The
paper varies N from 10 to 40 and blames a bump at 24 on "the stochastic process
of HMMs"; we repeat each N over several seeds. Two generators
(:data:`GENERATORS`): ``averaging`` (:func:`mimesis.discrete.generate_by_averaging`)
and ``ga``, the paper's (:func:`mimesis.genetic.generate_by_ga`, default
settings, l the rounded mean training length). Two data (:data:`DATA`):
``training`` (elements, DHMM and the reference from all ten repetitions, as the
paper) and ``held_out`` (elements and DHMM from repetitions 1-8, the reference
the mean of 9 and 10).
"""

from __future__ import annotations

import numpy as np

from mimesis import select_n_states
from mimesis.discrete import ProtoSymbol, generate_by_averaging, generation_error, mean_motion
from mimesis.elements import MotionElements
from mimesis.genetic import generate_by_ga
from replication.inamura.recognition import CODEBOOKS, ELEMENT_PARAMS, HEADLINE
from replication.pipeline.cache import cached
from replication.pipeline.parallel import parallel_map

NODES = tuple(range(10, 41))
SEEDS = tuple(range(5))
N_SAMPLES = 30  #: sampled label sequences averaged per generated motion
FIG9_NODES = (20, 24, 25, 40)
BEHAVIOUR = "swing"
GENERATORS = ("averaging", "ga")
DATA = ("training", "held_out")
#: Repetitions learnt in the ``held_out`` data (the rest are the reference).
N_TRAIN = 8


def swing_elements(data):
    """The motion elements of ``data``'s recordings of the headline codebook's behaviours."""
    return MotionElements(**ELEMENT_PARAMS).fit({b: data[b] for b in CODEBOOKS[HEADLINE]})


def _generate(generator, proto, length, seed):
    if generator == "averaging":
        return generate_by_averaging(proto, N_SAMPLES, seed)
    return generate_by_ga(proto, length, random_state=seed)[0]


def generated(elements, sequences, n_nodes, seed, n_samples=N_SAMPLES):
    """The ``(T_u, 20)`` motion generated from an ``n_nodes`` proto-symbol of ``sequences``."""
    return generate_by_averaging(ProtoSymbol.fit(elements, sequences, n_nodes), n_samples, seed)


@cached(depends=("replication.inamura.nodes",))
def node_errors(data, elements, nodes=NODES, seeds=SEEDS, behaviour=BEHAVIOUR,
                generator="averaging", reference=None):
    """Rows ``{nodes, seed, e_theta}`` (E_theta in radians) for every N and seed.

    The swing DHMMs are trained on ``data[behaviour]``; ``reference`` (``(T, D)``)
    defaults to their time-normalised mean.
    """
    if generator not in GENERATORS:
        raise ValueError(f"generator must be one of {list(GENERATORS)}, got {generator!r}")
    sequences = data[behaviour]
    reference = mean_motion(sequences) if reference is None else reference
    length = int(round(np.mean([len(s) for s in sequences])))
    rows = []
    for n in nodes:
        proto = ProtoSymbol.fit(elements, sequences, n)
        for seed in seeds:
            motion = _generate(generator, proto, length, seed)
            rows.append({"nodes": int(n), "seed": int(seed),
                         "e_theta": round(generation_error(reference, motion), 6)})
    return rows


def _study(data, generator, which):
    if which == "training":
        return node_errors(data, swing_elements(data), generator=generator)
    train = {b: s[:N_TRAIN] for b, s in data.items()}
    return node_errors(train, swing_elements(train), generator=generator,
                       reference=mean_motion(data[BEHAVIOUR][N_TRAIN:]))


def nodes_rows(data):
    """The rows of ``nodes.csv``: ``{generator, data, nodes, seed, e_theta}``, every study.

    The four (generator, data) studies run over both cores (each cached).
    """
    cases = [(g, d) for g in GENERATORS for d in DATA]
    done = parallel_map(_study, [(data, g, d) for g, d in cases], desc="nodes studies")
    return [{"generator": g, "data": d, **row}
            for (g, d), rows in zip(cases, done, strict=True) for row in rows]


@cached(depends=("replication.inamura.nodes",))
def cross_validated_states(data, candidates=(5, 10, 15, 20, 25, 30, 35, 40),
                           behaviour=BEHAVIOUR):
    """Chapter 3's choice for the same swings: grouped 5-fold CV of a continuous HMM."""
    sequences = data[behaviour]
    return select_n_states(sequences, np.arange(len(sequences)), candidates, n_folds=5)
