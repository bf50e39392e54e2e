"""Sec. 5.4: the number of nodes of the swing proto-symbol, by the generation error E_theta.

The motion elements are learned once from every repetition of the observed
behaviours; for each number of nodes N a swing DHMM is trained on the ten
swing repetitions, a motion is generated from it by averaging
(:func:`mimesis.discrete.generate_by_averaging`, seeded), and E_theta (Eq. 12)
measures it against the demonstrated swing, the time-normalised mean of the
ten repetitions. The paper varies N from 10 to 40 and blames a bump at 24 on
"the stochastic process of HMMs"; we repeat each N over several sampling seeds.
"""

from __future__ import annotations

import numpy as np

from mimesis import select_n_states
from mimesis.discrete import ProtoSymbol, generate_by_averaging, generation_error, mean_motion
from mimesis.elements import MotionElements
from replication.compute import cached
from replication.inamura.recognition import CODEBOOKS, ELEMENT_PARAMS

NODES = tuple(range(10, 41))
SEEDS = tuple(range(5))
N_SAMPLES = 30  #: sampled label sequences averaged per generated motion
FIG9_NODES = (20, 24, 25, 40)
BEHAVIOUR = "swing"


def swing_elements(data):
    """The motion elements of every repetition of the observed behaviours."""
    return MotionElements(**ELEMENT_PARAMS).fit({b: data[b] for b in CODEBOOKS["observed"]})


def generated(elements, sequences, n_nodes, seed, n_samples=N_SAMPLES):
    """The ``(T_u, 20)`` motion generated from an ``n_nodes`` proto-symbol of ``sequences``."""
    return generate_by_averaging(ProtoSymbol.fit(elements, sequences, n_nodes), n_samples, seed)


@cached(depends=("replication.inamura.nodes",))
def node_errors(data, elements, nodes=NODES, seeds=SEEDS, behaviour=BEHAVIOUR):
    """Rows ``{nodes, seed, e_theta}`` (E_theta in radians) for every N and seed."""
    sequences = data[behaviour]
    reference = mean_motion(sequences)
    rows = []
    for n in nodes:
        proto = ProtoSymbol.fit(elements, sequences, n)
        for seed in seeds:
            motion = generate_by_averaging(proto, N_SAMPLES, seed)
            rows.append({"nodes": int(n), "seed": int(seed),
                         "e_theta": round(generation_error(reference, motion), 6)})
    return rows


@cached(depends=("replication.inamura.nodes",))
def cross_validated_states(data, candidates=(5, 10, 15, 20, 25, 30, 35, 40),
                           behaviour=BEHAVIOUR):
    """Chapter 3's choice for the same swings: grouped 5-fold CV of a continuous HMM."""
    sequences = data[behaviour]
    return select_n_states(sequences, np.arange(len(sequences)), candidates, n_folds=5)
