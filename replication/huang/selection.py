"""Chapter 3's cross-validated number of states on the Huang demonstrations, cached.

Grouped five-fold cross-validation (:func:`mimesis.select_n_states`) of every
primitive's training demonstrations, one group per repetition. It is the
slowest computation of the Huang chapters outside MuJoCo, so it is kept in
the results cache (:mod:`replication.pipeline.cache`) that the book, nbval and the
tests share.
"""

from __future__ import annotations

from mimesis import select_n_states
from replication.pipeline.cache import cached
from robot.demonstrations import DATA_DIR, PRIMITIVES, load_primitive

#: Numbers of states tried (the paper's ten among them).
CANDIDATES = (2, 4, 6, 8, 10, 12, 16)
#: Folds of the grouped cross-validation ("five-fold", Huang 2013 Sec. III).
N_FOLDS = 5


@cached(depends=("replication.huang.selection",), data=(DATA_DIR,))
def state_selections(candidates=CANDIDATES, n_folds=N_FOLDS, primitives=PRIMITIVES):
    """``{primitive: StateSelection}`` over ``candidates`` for each of ``primitives``."""
    selections = {}
    for name in primitives:
        demos = load_primitive(name)
        selections[name] = select_n_states(demos.sequences, demos.groups, candidates,
                                           n_folds=n_folds, n_jobs=2)
    return selections
