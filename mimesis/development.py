"""The closed mimesis loop: motion elements developed under the learner's body (Inamura Sec. 4.2).

Starting from a database D^0 of observed (others') motions, each loop
(1) generates a motion of the target behaviour from its proto symbol and the
current motion elements, (2) executes it on the learner's body (here: its
joint limits, :class:`JointLimit`), (3) judges the executed motion
(:class:`Judge`: E_theta of Eq. 12, R of Eq. 5, V of Eq. 13), (4) adds it to the
database if the judgement is good (D^{t+1} = {D^t, O}) and relearns the motion
elements and proto symbols (Eq. 10, 11). Body-agnostic: the limit, the judge,
the learning and the generation are passed in.

**The acceptance direction.** The paper accepts a motion "when the value V is
larger than a certain threshold". But E_theta is an error (larger = farther
from the demonstration) and 1/R grows as the recognition gets more ambiguous,
so a large V is a bad motion: read literally, the rule keeps the worst
candidates. :class:`Judge` accepts V <= threshold by default
(``rule="below"``) and offers the literal reading as ``rule="above"``.
"""

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .checks import check_positive_integer, check_real, check_seed, real_array
from .discrete import generation_error
from .hmm import check_sequences
from .recognition import recognize

#: Joint-limit values beyond this (radians) are taken for degrees: no joint turns 2 pi.
MAX_LIMIT_RAD = 2 * np.pi


class JointLimit:
    """Per-joint limits of the learner's body, radians, ``(D,)`` each (infinite = free joint).

    The paper does not say how its knee limit acts; here the executed motion is
    the generated one clipped into the limits (a position servo that stops at
    its end stop), :meth:`apply`.
    """

    def __init__(self, lower, upper):
        lower, upper = real_array(lower, "lower"), real_array(upper, "upper")
        if lower.ndim != 1 or lower.shape != upper.shape:
            raise ValueError(f"lower and upper must be (D,) arrays of one shape, got "
                             f"{lower.shape} and {upper.shape}")
        for name, values in (("lower", lower), ("upper", upper)):
            if np.isnan(values).any():
                raise ValueError(f"{name} limit of joint {np.flatnonzero(np.isnan(values))[0]} "
                                 "is NaN")
            big = np.flatnonzero(np.isfinite(values) & (np.abs(values) > MAX_LIMIT_RAD))
            if big.size:
                raise ValueError(f"{name} limit of joint {big[0]} is {values[big[0]]}: beyond "
                                 f"2 pi, degrees where radians are expected?")
        crossed = np.flatnonzero(lower > upper)
        if crossed.size:
            j = crossed[0]
            raise ValueError(f"joint {j}: lower limit {lower[j]} is above upper limit {upper[j]}")
        self.lower, self.upper = lower, upper

    @classmethod
    def free(cls, n_joints):
        """No limit on any of ``n_joints`` joints."""
        check_positive_integer("n_joints", n_joints)
        return cls(np.full(n_joints, -np.inf), np.full(n_joints, np.inf))

    def _check(self, motion):
        motion = real_array(motion, "the motion")
        if motion.ndim != 2 or motion.shape[1] != len(self.lower):
            raise ValueError(f"the motion must be (T, {len(self.lower)}), got {motion.shape}")
        return check_sequences([motion])[0]

    def apply(self, motion):
        """The ``(T, D)`` motion as the body executes it: each joint clipped into its limits."""
        return np.clip(self._check(motion), self.lower, self.upper)

    def within_fraction(self, motion):
        """Fraction of the frames of a ``(T, D)`` motion with every joint within its limits."""
        motion = self._check(motion)
        return float(np.mean(np.all((motion >= self.lower) & (motion <= self.upper), axis=1)))


@dataclass(frozen=True)
class Judgement:
    """The judgement of one executed motion (Inamura Sec. 4.2, step 2).

    Attributes
    ----------
    label : object
        The proto symbol that recognises the motion best (Eq. 6).
    e_theta : float
        Outer evaluation, Eq. 12 (radians): :func:`mimesis.discrete.generation_error`
        against the reference.
    margin : float
        Inner evaluation R, Eq. 5 (nats, >= 0).
    value : float
        V = alpha E_theta + beta / R (Eq. 13); inf when R = 0.
    accepted : bool
        Recognised as the target, R > 0, and V on the accepted side of the threshold.
    """

    label: object
    e_theta: float
    margin: float
    value: float
    accepted: bool


class Judge:
    """Inamura's judgement V = alpha E_theta + beta / R (Eq. 13) with a threshold.

    Parameters
    ----------
    alpha : float
        Weight of E_theta (1/rad), > 0.
    beta : float
        Weight of 1/R (nats), > 0.
    threshold : float
        The V threshold.
    rule : {"below", "above"}
        "below" (ours): accept V <= threshold, small V = close to the
        demonstration and unambiguous; "above": the paper's literal "V larger
        than a certain threshold" (see the module docstring).

    A motion not recognised as the target (or with R = 0) is never accepted. Bad
    arguments raise ``ValueError`` naming them.
    """

    def __init__(self, alpha, beta, threshold, rule="below"):
        check_real("alpha", alpha, positive=True)
        check_real("beta", beta, positive=True)
        check_real("threshold", threshold, positive=None)
        if rule not in ("below", "above"):
            raise ValueError(f"rule must be 'below' or 'above', got {rule!r}")
        self.alpha, self.beta, self.threshold, self.rule = alpha, beta, threshold, rule

    def value(self, e, margin):
        """V (Eq. 13) of an E_theta and an R (both >= 0; R may be inf)."""
        check_real("E_theta", e, positive=False)
        if not margin >= 0:  # NaN fails too
            raise ValueError(f"R must be >= 0, got {margin!r}")
        return self.alpha * e + (self.beta / margin if margin > 0 else np.inf)

    def __call__(self, motion, reference, models, target):
        """Judge a ``(T, D)`` executed motion against the ``reference`` of ``target``.

        ``models`` maps each behaviour to a proto symbol with ``.score(motion)``;
        ``target`` must be one of its labels and ``reference`` ``(T', D)``.
        """
        if np.ndim(reference) != 2 or np.shape(reference)[1:] != np.shape(motion)[1:]:
            raise ValueError(f"reference must be (T, D) with the motion's D, got shape "
                             f"{np.shape(reference)} for a motion of shape {np.shape(motion)}")
        recognition = recognize(motion, models)
        if target not in models:
            raise ValueError(f"target {target!r} is not a label of the models {list(models)}")
        e = generation_error(reference, motion)
        v = self.value(e, recognition.margin)
        good_side = v <= self.threshold if self.rule == "below" else v > self.threshold
        recognised = recognition.label == target and recognition.margin > 0
        return Judgement(label=recognition.label, e_theta=e, margin=recognition.margin,
                         value=float(v), accepted=bool(recognised and np.isfinite(v)
                                                        and good_side))


@dataclass(frozen=True)
class LoopRecord:
    """One loop of :func:`develop`.

    Attributes
    ----------
    loop : int
        0-based loop index.
    accepted : bool
        Whether a candidate was added to the database this loop.
    judgement : Judgement
        The judgement of the candidate kept (the accepted one with the lowest
        V, or when every candidate was rejected, the one with the lowest V).
    n_rejected : int
        Candidates rejected this loop.
    database_size : int
        Motions of the target in the database after this loop.
    generated : ndarray (T, D)
        That candidate as generated, before the limit.
    executed : ndarray (T, D)
        The same after the limit (what was judged and, if accepted, stored).
    within_limit_fraction : float
        Fraction of the generated frames within the limits, before the limit.
    """

    loop: int
    accepted: bool
    judgement: Judgement
    n_rejected: int
    database_size: int
    generated: np.ndarray
    executed: np.ndarray
    within_limit_fraction: float


@dataclass(frozen=True)
class Development:
    """What :func:`develop` returns: the log, the final database and models.

    ``sources[behaviour][k]`` is "observed" or "self" for ``database[behaviour][k]``.
    """

    records: list
    database: dict
    sources: dict
    models: object
    outcome: str = field(default="")


def _checked(models, target):
    """``models``, once their ``proto_symbols`` are a mapping that has ``target``."""
    proto_symbols = getattr(models, "proto_symbols", None)
    if not isinstance(proto_symbols, Mapping):
        raise TypeError(f"the models (learn's result or models=) need .proto_symbols, a dict "
                        f"behaviour -> proto symbol; got {type(models).__name__}")
    if target not in proto_symbols:
        raise ValueError(f"target {target!r} has no proto symbol in the models: their labels "
                         f"are {list(proto_symbols)}")
    return models


def develop(database, target, *, learn, generate, limit, judge, reference, n_loops=80,
            n_candidates=1, random_state=0, models=None):
    """Run the mimesis loop (Inamura Sec. 4.2, steps 1-4) ``n_loops`` times.

    Parameters
    ----------
    database : dict
        D^0: behaviour -> list of observed ``(T_k, D)`` motions. Not modified.
    target : str
        The behaviour generated and developed.
    learn : callable
        ``learn(database) -> models``: B_C and B_D (Eq. 10, 11) on a database.
        ``models.proto_symbols`` must map each behaviour to an object with
        ``.score(motion)`` (for R); anything else is for ``generate``.
    generate : callable
        ``generate(models, target, rng) -> (T, D)`` motion (e.g. by GA).
    limit : JointLimit
        The learner's body.
    judge : Judge
        The judgement of an executed motion.
    reference : array (T, D)
        theta_in of Eq. 12: the observed ideal motion of the target.
    n_loops, n_candidates : int
        Loops, and motions generated and judged in each (the accepted one with
        the lowest V is added; the paper generates one).
    random_state : int or None
        Seed (a non-negative int; None for fresh entropy); each candidate has its own
        stream.
    models : optional
        What ``learn(database)`` returns for D^0, when the caller has it already
        (it calibrated the judge on them, say): the first loop starts from these
        instead of learning them again. ``learn`` then runs once per accepted motion.

    A loop whose every candidate is rejected leaves the database and models as
    they were and is logged as such; the run always ends after ``n_loops``
    loops, and :attr:`Development.outcome` says how many were accepted.
    Arguments of the wrong type raise ``TypeError``, bad values (a ``target``
    missing from the database or from the models' proto symbols) ``ValueError``.
    """
    check_positive_integer("n_loops", n_loops)
    check_positive_integer("n_candidates", n_candidates)
    check_seed(random_state)
    if not isinstance(database, Mapping):
        raise TypeError(f"database must be a dict behaviour -> motions, got "
                        f"{type(database).__name__}")
    for name, value in (("learn", learn), ("generate", generate), ("judge", judge)):
        if not callable(value):
            raise TypeError(f"{name} must be callable, got {value!r}")
    if target not in database:
        raise ValueError(f"target {target!r} is not in the database ({sorted(database)})")
    if not isinstance(limit, JointLimit):
        raise TypeError(f"limit must be a JointLimit, got {type(limit).__name__}")
    database = {name: list(motions) for name, motions in database.items()}
    sources = {name: ["observed"] * len(motions) for name, motions in database.items()}
    models = _checked(learn(database) if models is None else models, target)
    streams = np.random.SeedSequence(random_state).spawn(n_loops * n_candidates)
    records = []
    for loop in range(n_loops):
        candidates = []
        for k in range(n_candidates):
            generated = np.asarray(generate(models, target,
                                            np.random.default_rng(streams[loop * n_candidates
                                                                          + k])))
            executed = limit.apply(generated)
            candidates.append((judge(executed, reference, models.proto_symbols, target),
                               generated, executed))
        accepted = [c for c in candidates if c[0].accepted]
        pool = accepted or candidates
        judgement, generated, executed = min(pool, key=lambda c: c[0].value)
        if accepted:
            database[target].append(executed)
            sources[target].append("self")
            models = _checked(learn(database), target)
        records.append(LoopRecord(
            loop=loop, accepted=bool(accepted), judgement=judgement,
            n_rejected=len(candidates) - len(accepted), database_size=len(database[target]),
            generated=generated, executed=executed,
            within_limit_fraction=limit.within_fraction(generated)))
    n_accepted = sum(r.accepted for r in records)
    outcome = (f"no candidate accepted in {n_loops} loops: the database and models are D^0's"
               if n_accepted == 0 else f"{n_accepted} of {n_loops} loops accepted a motion")
    return Development(records=records, database=database, sources=sources, models=models,
                       outcome=outcome)
