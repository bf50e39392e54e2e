"""Generation from a discrete proto symbol: a genetic algorithm and the exact best path.

Inamura Sec. 3.3 generates a motion from a proto symbol {A, B} (a left-to-right
discrete HMM over motion-element labels) by searching, with a genetic algorithm,
for the label sequence O = (o_1 .. o_l) of fixed length l that maximises
P(O | A, B), then turning the labels into joint angles. The paper gives no GA
parameters; ours are in :class:`GeneticSettings`, with their reasons.

The objective max_O P(O | A, B) sums over state paths; finding its maximiser is
NP-hard for HMMs in general (the "most probable string", Casacuberta & de la
Higuera 2000; Lyngsø & Pedersen 2002), which is why the paper says "there is no
general algorithm". Two things *are* exact, and :func:`best_path` computes both:

* max over (Q, O) of the joint P(O, Q | A, B): for a given state the best label
  is argmax_m B[i, m], so a Viterbi pass over the states with the best label's
  emission gives the optimum path and its labels O* (dynamic programming);
* an upper bound: for every O, P(O) = sum_Q P(Q) prod_t B[q_t, o_t] <=
  sum_Q P(Q) prod_t max_m B[q_t, m], the forward likelihood with each state's
  best emission.

So log P(O*) <= max_O log P(O) <= ``upper_bound``: the GA's result is compared
with both (its gap to the DP's labels may be of either sign; its gap to the
bound is never negative). All likelihoods include the exit from the last state
(HTK semantics, :mod:`mimesis.left_to_right`).
"""

from dataclasses import dataclass

import numpy as np
from scipy.special import logsumexp

from .checks import check_positive_integer, check_random_state, check_real
from .discrete import check_is_proto_symbol, check_proto_symbol
from .left_to_right import _forward, log_likelihood, viterbi


def _check_length(length, n_states):
    if not (isinstance(length, int | np.integer) and length >= n_states):
        raise ValueError(f"the sequence length l must be an integer >= the {n_states} nodes "
                         f"(each node emits at least one label), got {length!r}")


def label_log_b(emission, labels):
    """``(T, N)`` log emission probabilities log B[i, O_t] of a ``(T,)`` label sequence.

    The ``log_b`` of :mod:`mimesis.left_to_right`. Any label array works: labels
    of shape S give log_b of shape S + (N,).
    """
    with np.errstate(divide="ignore"):
        return np.moveaxis(np.log(emission)[:, labels], 0, -1)


def population_log_likelihood(self_transition, emission, population, exit=True):
    """Forward log P(O) (nats, exit included) of each row of a ``(P, l)`` label array -> ``(P,)``.

    The recursion of :func:`mimesis.left_to_right.log_likelihood` run for the
    whole population at once (its batched forward pass): the GA's cost is this
    call, and one chromosome at a time would be P times as many Python loops.
    Rows with no admissible path give -inf. ``exit=False`` drops the exit: the
    sum over every state the last frame may be in (the ablation of HTK's exit).
    """
    with np.errstate(divide="ignore"):
        log_stay, log_move = np.log(self_transition), np.log1p(-self_transition)
    log_b = label_log_b(emission, population.T)  # (l, P, N), the layout of _forward
    alpha = _forward(log_b, log_stay, log_move)[-1]
    if not exit:
        return logsumexp(alpha, axis=1)
    return alpha[:, -1] + log_move[-1]


def memoised_fitness(self_transition, emission, exit=True):
    """:func:`population_log_likelihood` that computes each distinct chromosome once.

    Returns ``fitness(population) -> (P,)``. A GA population repeats itself: elites,
    children equal to a parent, converged individuals (about half of a search's
    chromosomes were seen before, chapter 11's models). Each row of the batched forward
    pass depends on that row alone, so a remembered value equals, bit for bit, what
    evaluating the chromosome again would give (``tests/mimesis/test_genetic.py``).
    """
    known = {}  # ``exit`` is that of population_log_likelihood

    def fitness(population):
        population = np.ascontiguousarray(population, dtype=np.int64)
        keys = [row.tobytes() for row in population]
        new = {}
        for k, key in enumerate(keys):
            if key not in known:
                new.setdefault(key, k)
        if new:
            values = population_log_likelihood(self_transition, emission,
                                               population[list(new.values())], exit)
            known.update(zip(new, values.tolist(), strict=True))
        return np.array([known[key] for key in keys])

    return fitness


@dataclass(frozen=True)
class BestPath:
    """What :func:`best_path` returns (Inamura Sec. 3.3's objective, solved where it is exact).

    Attributes
    ----------
    labels : ndarray (l,) int
        O*: the best label of each state along the best path.
    states : ndarray (l,) int
        Q*: the best state path (starts in 0, ends in N - 1).
    log_joint : float
        max over (Q, O) of log P(O, Q) (nats): the exact optimum of the joint.
    log_likelihood : float
        Forward log P(O*) (nats): the GA's reference.
    upper_bound : float
        A bound on max_O log P(O) (nats): forward with each state's best emission.
    """

    labels: np.ndarray
    states: np.ndarray
    log_joint: float
    log_likelihood: float
    upper_bound: float


def best_path(self_transition, emission, length):
    """The exact best joint state-and-label path of ``length`` frames, by dynamic programming.

    Viterbi (Rabiner Eq. 32-35, with the exit) over the states with the
    per-state best label's log emission max_m log B[i, m]; see the module
    docstring for why this is exact for the joint and a lower and upper bound
    for the marginal. Raises ``ValueError`` when ``length`` is below the number
    of nodes N.
    """
    a, b = check_proto_symbol(self_transition, emission)
    _check_length(length, len(a))
    with np.errstate(divide="ignore"):
        best = np.log(b.max(axis=1))
    log_b = np.broadcast_to(best, (length, len(a)))
    log_joint, states = viterbi(log_b, a)
    labels = b.argmax(axis=1)[states]
    return BestPath(labels=labels, states=states, log_joint=log_joint,
                    log_likelihood=log_likelihood(label_log_b(b, labels), a),
                    upper_bound=log_likelihood(log_b, a))


#: How the initial population and the mutations draw labels (:class:`GeneticSettings`).
OPERATORS = ("model", "uniform")


@dataclass(frozen=True)
class GeneticSettings:
    """Parameters of :func:`genetic_search` (neither Inamura nor the reference code gives any).

    Attributes
    ----------
    population_size : int
        Chromosomes per generation (100: the fitness of a whole population costs
        one vectorised forward pass over its new chromosomes, a few ms for l = 100,
        N = 20).
    n_generations : int
        Upper limit on generations (200).
    patience : int
        Stop after this many generations without improving the best (30).
    tournament_size : int
        Parents are the best of this many drawn at random (3: mild pressure).
    n_elite : int
        Best chromosomes copied unchanged (2; at least 1, so that the best
        fitness never decreases and the last population holds the best found).
    crossover_rate : float
        Probability that a pair exchanges a two-point segment (0.9).
    mutation_rate : float or None
        Per-gene mutation probability; None means 1 / l (one gene a chromosome
        on average). A mutated gene is drawn from the emissions of the node at
        that gene's relative position, i.e. from labels the model can emit there.
    initial : str
        ``"model"``: the initial population is sampled from the model along random
        admissible paths; ``"uniform"`` (an ablation): every gene uniform in [0, M).
    mutation : str
        ``"model"`` as above; ``"uniform"`` (an ablation): a mutated gene that is
        not copied from its neighbour is uniform in [0, M), the model unread.
    exit : bool
        Fitness with the exit from the last node (True, HTK's semantics) or
        without it (the ablation: a chromosome may end in any node).
    """

    population_size: int = 100
    n_generations: int = 200
    patience: int = 30
    tournament_size: int = 3
    n_elite: int = 2
    crossover_rate: float = 0.9
    mutation_rate: float | None = None
    initial: str = "model"
    mutation: str = "model"
    exit: bool = True

    def __post_init__(self):
        for name in ("population_size", "n_generations", "patience", "tournament_size",
                     "n_elite"):
            check_positive_integer(name, getattr(self, name))
        if self.population_size < 2:
            raise ValueError(f"population_size must be an integer >= 2, got "
                             f"{self.population_size!r}")
        if self.tournament_size > self.population_size:
            raise ValueError(f"tournament_size {self.tournament_size} exceeds the population "
                             f"of {self.population_size}")
        if not self.n_elite < self.population_size:
            raise ValueError(f"n_elite must be an integer in [1, population_size) (elitism keeps "
                             f"the best fitness from decreasing), got {self.n_elite!r}")
        check_real("crossover_rate", self.crossover_rate, positive=False)
        if not self.crossover_rate <= 1:
            raise ValueError(f"crossover_rate must lie in [0, 1], got {self.crossover_rate!r}")
        if self.mutation_rate is not None:
            check_real("mutation_rate", self.mutation_rate, positive=True)
            if not self.mutation_rate <= 1:
                raise ValueError(f"mutation_rate must lie in (0, 1] or be None, "
                                 f"got {self.mutation_rate!r}")
        for name in ("initial", "mutation"):
            if getattr(self, name) not in OPERATORS:
                raise ValueError(f"{name} must be one of {list(OPERATORS)}, got "
                                 f"{getattr(self, name)!r}")
        if not isinstance(self.exit, bool):
            raise ValueError(f"exit must be True or False, got {self.exit!r}")


@dataclass(frozen=True)
class GeneticResult:
    """What :func:`genetic_search` returns.

    Attributes
    ----------
    labels : ndarray (l,) int
        The best chromosome found.
    log_likelihood : float
        Its forward log P(O) (nats, exit included): the fitness.
    history : ndarray (G + 1,)
        The population's best fitness after initialisation and after each of
        the G generations run (non-decreasing, by elitism).
    """

    labels: np.ndarray
    log_likelihood: float
    history: np.ndarray


def _draw(cumulative, rows, rng):
    """One label from each of the emission rows ``rows`` (inverse CDF, vectorised)."""
    u = rng.random(rows.shape)[..., None]
    return np.minimum((cumulative[rows] < u).sum(axis=-1), cumulative.shape[1] - 1)


def _initial_population(n, self_transition, length, cumulative, rng, shape=4.0):
    """Labels drawn from the emissions along ``n`` random admissible paths of ``length`` frames.

    Node i of a path lasts 1 frame plus its share of the other l - N frames,
    the shares in proportion to Gamma(``shape``, 1 / (1 - a_ii) / ``shape``) draws
    (mean: the node's expected stay).
    """
    n_states = len(self_transition)
    weights = rng.gamma(shape, 1.0 / (1.0 - self_transition) / shape, size=(n, n_states))
    share = np.cumsum(weights, axis=1) / weights.sum(axis=1, keepdims=True) * (length - n_states)
    ends = np.arange(1, n_states + 1) + np.floor(share + 1e-9).astype(int)  # last end == l
    states = (np.arange(length)[None, :, None] >= ends[:, None, :]).sum(axis=2)
    return _draw(cumulative, states, rng)


def _expected_nodes(self_transition, length):
    """``(l,)`` the node each frame is in when every node lasts its expected share of ``length``.

    A node's expected stay is 1 / (1 - a_ii) frames; the stays are scaled to fill
    ``length`` frames.
    """
    ends = np.cumsum(1.0 / (1.0 - self_transition))
    return np.minimum(np.searchsorted(ends / ends[-1] * length, np.arange(length) + 0.5),
                      len(self_transition) - 1)


def genetic_search(self_transition, emission, length, settings=None, random_state=None):
    """The label sequence of ``length`` frames most likely under a DHMM, by GA (Inamura Sec. 3.3).

    A generational GA over chromosomes of ``length`` labels in [0, M), numpy
    vectorised over the population: fitness the forward log P(O) with the exit
    (without it if ``settings.exit`` is False; ``log_likelihood`` is then that fitness)
    (:func:`population_log_likelihood`, each distinct chromosome computed once:
    :func:`memoised_fitness`); tournament selection, two-point
    crossover, per-gene mutation from the emissions of the node at the gene's
    relative position, elitism (see :class:`GeneticSettings`). The initial
    population is sampled from the model along random admissible paths.
    Seeded by ``random_state`` (int, Generator or None). Returns a
    :class:`GeneticResult`. Raises ``ValueError`` for bad settings, a bad
    ``random_state`` or a ``length`` below the number of nodes.
    """
    settings = GeneticSettings() if settings is None else settings
    if not isinstance(settings, GeneticSettings):
        raise TypeError(f"settings must be GeneticSettings, got {type(settings).__name__}")
    a, b = check_proto_symbol(self_transition, emission)
    n_states = len(a)
    _check_length(length, n_states)
    rng = check_random_state(random_state)
    n = settings.population_size
    cumulative = np.cumsum(b, axis=1)
    rate = 1.0 / length if settings.mutation_rate is None else settings.mutation_rate
    node_at = _expected_nodes(a, length)

    if settings.initial == "model":
        population = _initial_population(n, a, length, cumulative, rng)
    else:
        population = rng.integers(b.shape[1], size=(n, length))
    evaluate = memoised_fitness(a, b, settings.exit)
    fitness = evaluate(population)
    history = [fitness.max()]
    stale = 0
    for _ in range(settings.n_generations):
        contestants = rng.integers(n, size=(n, settings.tournament_size))
        parents = population[contestants[np.arange(n), fitness[contestants].argmax(axis=1)]]
        half = n // 2
        mothers, fathers = parents[:half].copy(), parents[half: 2 * half].copy()
        cuts = np.sort(rng.integers(length + 1, size=(half, 2)), axis=1)
        frames = np.arange(length)
        swap = ((frames >= cuts[:, :1]) & (frames < cuts[:, 1:])
                & (rng.random((half, 1)) < settings.crossover_rate))
        mothers[swap], fathers[swap] = fathers[swap], mothers[swap].copy()
        children = np.concatenate([mothers, fathers, parents[2 * half:]])
        mutate = rng.random(children.shape) < rate
        drawn = (_draw(cumulative, np.broadcast_to(node_at, children.shape)[mutate], rng)
                 if settings.mutation == "model" else
                 rng.integers(b.shape[1], size=int(mutate.sum())))
        rows, frames = np.nonzero(mutate)
        neighbour = np.clip(frames + rng.choice([-1, 1], size=frames.shape), 0, length - 1)
        copy = rng.random(frames.shape) < 0.5
        children[mutate] = np.where(copy, children[rows, neighbour], drawn)
        elite = np.argsort(fitness)[::-1][: settings.n_elite]
        children[: settings.n_elite] = population[elite]
        population = children
        fitness = evaluate(population)
        best = fitness.max()
        stale = 0 if best > history[-1] else stale + 1
        history.append(best)
        if stale >= settings.patience:
            break
    winner = int(np.argmax(fitness))
    return GeneticResult(labels=population[winner].copy(), log_likelihood=float(fitness[winner]),
                         history=np.array(history))


def generate_by_ga(proto_symbol, length, settings=None, random_state=None):
    """A ``(length, D)`` motion from a proto symbol by GA (Inamura Sec. 3.3).

    ``proto_symbol`` is a :class:`mimesis.discrete.ProtoSymbol` (else ``TypeError``).
    The GA's best label sequence is decoded frame by frame to its elements' means
    (no smoothing: the motion is piecewise constant at the sampling rate). Returns
    ``(motion, GeneticResult)``.
    """
    check_is_proto_symbol(proto_symbol)
    dhmm = proto_symbol.dhmm
    result = genetic_search(dhmm.self_transition_, dhmm.emission_, length, settings, random_state)
    return proto_symbol.elements.decode(result.labels), result
