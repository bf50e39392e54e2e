"""The results do not depend on the BLAS thread count (``make`` runs one thread a process)."""

import warnings

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

from mimesis import EffectModel, LeftToRightHMM
from mimesis.family import BilinearSquare
from mimesis.genetic import GeneticSettings, genetic_search
from replication.experiments import PRIMITIVES, load_primitive


def _results():
    sequences = load_primitive(PRIMITIVES[0]).sequences
    hmm = LeftToRightHMM(10).fit(sequences)
    rng = np.random.default_rng(0)
    t = rng.uniform(0, 1, (25, 2))
    family = BilinearSquare()
    effects = np.column_stack([0.07 + 0.13 * t[:, 0] + 0.02 * t[:, 0] * t[:, 1],
                               0.6 + 0.2 * t[:, 1]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gp = EffectModel("gp", family=family).fit(family.coefficients(t), effects)
    emission = rng.dirichlet(np.ones(40), hmm.n_states)
    search = genetic_search(hmm.self_transition_, emission, 60,
                            GeneticSettings(n_generations=30), random_state=0)
    return [hmm.means_, hmm.variances_, hmm.self_transition_, gp.loo_predictions_,
            search.labels, search.history]


def test_one_and_two_blas_threads_give_the_same_bits():
    with threadpool_limits(limits=1, user_api="blas"):
        assert {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"} == {1}
        one = _results()
    with threadpool_limits(limits=2, user_api="blas"):
        assert {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"} == {2}
        two = _results()
    for a, b in zip(one, two, strict=True):
        np.testing.assert_array_equal(a, b)
