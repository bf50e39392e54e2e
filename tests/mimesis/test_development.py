from types import SimpleNamespace

import numpy as np
import pytest

from mimesis import LeftToRightHMM, generate, recognize
from mimesis.development import JointLimit, Judge, develop
from mimesis.discrete import generation_error

T = np.linspace(0.0, 1.0, 50)


def behaviours(seed=0, n=6):
    """A 2-joint toy body: 'step' bends joint 0 to 1.4 rad; 'reach' and 'wave' do other things."""
    rng = np.random.default_rng(seed)
    shapes = {
        "step": lambda s: np.column_stack([1.4 * np.sin(np.pi * s) ** 2, 0.3 * np.sin(np.pi * s)]),
        "reach": lambda s: np.column_stack([0.2 * s, 1.0 * s]),
        "wave": lambda s: np.column_stack([0.1 + 0 * s, 0.6 * np.sin(4 * np.pi * s)]),
    }
    return {name: [shape(T) + rng.normal(0, 0.02, (len(T), 2)) for _ in range(n)]
            for name, shape in shapes.items()}


def learn(database):
    models = {name: LeftToRightHMM(n_states=6, random_state=0).fit(motions)
              for name, motions in database.items()}
    return SimpleNamespace(proto_symbols=models)


def averaged(models, target, rng):
    return generate(models.proto_symbols[target], n_samples=30, random_state=rng)


def run(limit, n_loops=6, threshold=3.0, learn=learn, given=False):
    """The loop on the toy body; ``given``: D^0's models passed in (``models=``)."""
    database = behaviours()
    reference = np.mean(database["step"], axis=0)
    start = learn(database)
    first = limit.apply(averaged(start, "step", np.random.default_rng(0)))
    e0 = generation_error(reference, first)
    r0 = recognize(first, start.proto_symbols).margin
    judge = Judge(alpha=1 / max(e0, 1e-3), beta=r0, threshold=threshold)
    return develop(database, "step", learn=learn, generate=averaged, limit=limit, judge=judge,
                   reference=reference, n_loops=n_loops, random_state=1,
                   models=start if given else None)


def knee_limit(upper=0.7):
    return JointLimit(np.array([-np.inf, -np.inf]), np.array([upper, np.inf]))


def test_with_no_limit_acceptance_keeps_the_elements_on_the_human_trajectory():
    result = run(JointLimit.free(2))
    assert sum(r.accepted for r in result.records) >= 3
    human = np.mean(behaviours()["step"], axis=0)
    means = result.models.proto_symbols["step"].means_
    nearest = np.min(np.linalg.norm(means[:, None] - human[None], axis=2), axis=1)
    assert nearest.max() < 0.1  # rad; the knee bends 1.4 rad


def test_with_a_limit_the_within_limit_fraction_rises_and_recognition_stays():
    result = run(knee_limit(), n_loops=16)
    fractions = [r.within_limit_fraction for r in result.records]
    assert sum(r.accepted for r in result.records) >= 8
    assert np.mean(fractions[-5:]) > np.mean(fractions[:3]) + 0.1
    human = behaviours(seed=5)  # new human repetitions, not in the database
    for name, motions in human.items():
        for motion in motions[:2]:
            assert recognize(motion, result.models.proto_symbols).label == name
    assert result.sources["step"].count("self") == sum(r.accepted for r in result.records)


def test_d0_models_passed_in_are_not_learnt_again_and_change_nothing():
    calls = []

    def counted(database):
        calls.append(len(database["step"]))
        return learn(database)

    learnt = run(knee_limit(), learn=counted)
    learnt_calls, calls[:] = list(calls), []
    given = run(knee_limit(), learn=counted, given=True)
    accepted = sum(r.accepted for r in given.records)
    assert accepted >= 2
    # the helper's own start (for the judge), develop's D^0, then one per accepted motion
    assert learnt_calls == [6, 6, *range(7, 7 + accepted)]
    assert calls == learnt_calls[1:] and calls.count(6) == 1
    for a, b in zip(learnt.records, given.records, strict=True):
        assert (a.accepted, a.judgement.value) == (b.accepted, b.judgement.value)
        np.testing.assert_array_equal(a.executed, b.executed)


def test_a_loop_that_rejects_everything_finishes_and_says_so():
    result = run(knee_limit(), n_loops=3, threshold=-1.0)
    assert not any(r.accepted for r in result.records)
    assert "no candidate accepted in 3 loops" in result.outcome
    assert [r.database_size for r in result.records] == [6, 6, 6]
    assert all(r.n_rejected == 1 for r in result.records)


def test_the_literal_rule_accepts_the_worse_motions():
    reference = np.zeros((4, 2))
    models = {name: LeftToRightHMM.from_parameters(np.full((1, 2), mean), np.ones((1, 2)),
                                                   np.array([0.5]))
              for name, mean in (("a", 0.0), ("b", 8.0))}
    close, far = np.zeros((4, 2)), np.full((4, 2), 3.0)
    ours = Judge(alpha=1.0, beta=10.0, threshold=2.0)
    literal = Judge(alpha=1.0, beta=10.0, threshold=2.0, rule="above")
    near = ours(close, reference, models, "a")
    assert near.accepted and not literal(close, reference, models, "a").accepted
    judged = ours(far, reference, models, "a")
    margin = models["a"].score(far) - models["b"].score(far)
    assert judged.label == "a" and judged.margin == pytest.approx(margin)
    assert judged.e_theta == pytest.approx(3 * np.sqrt(2))
    assert judged.value == pytest.approx(3 * np.sqrt(2) + 10.0 / margin) and not judged.accepted
    assert literal(far, reference, models, "a").accepted
    assert not ours(close, reference, models, "b").accepted  # recognised as a, not b


def test_the_limit_clips_and_counts_frames_within():
    limit = knee_limit(0.5)
    motion = np.array([[0.2, 9.0], [0.7, -9.0], [0.5, 0.0], [1.0, 1.0]])
    np.testing.assert_allclose(limit.apply(motion)[:, 0], [0.2, 0.5, 0.5, 0.5])
    np.testing.assert_allclose(limit.apply(motion)[:, 1], motion[:, 1])
    assert limit.within_fraction(motion) == 0.5


@pytest.mark.parametrize("lower, upper, message", [
    ([0.0, 1.0], [1.0, 0.5], "joint 1: lower limit 1.0 is above upper limit 0.5"),
    ([-40.0, 0.0], [4.0, 1.0], "degrees"),
    ([0.0, np.nan], [1.0, 1.0], "NaN"),
])
def test_bad_limits_are_named(lower, upper, message):
    with pytest.raises(ValueError, match=message):
        JointLimit(lower, upper)


def test_bad_loop_arguments_are_named():
    with pytest.raises(ValueError, match="n_loops"):
        develop({"step": []}, "step", learn=learn, generate=averaged, limit=JointLimit.free(2),
                judge=Judge(1.0, 1.0, 1.0), reference=np.zeros((3, 2)), n_loops=0)
    with pytest.raises(ValueError, match="target 'kick'"):
        develop({"step": []}, "kick", learn=learn, generate=averaged, limit=JointLimit.free(2),
                judge=Judge(1.0, 1.0, 1.0), reference=np.zeros((3, 2)))
    with pytest.raises(ValueError, match="rule"):
        Judge(1.0, 1.0, 1.0, rule="larger")


def two_models():
    return {name: LeftToRightHMM.from_parameters(np.full((1, 2), mean), np.ones((1, 2)),
                                                 np.array([0.5]))
            for name, mean in (("a", 0.0), ("b", 8.0))}


@pytest.mark.parametrize("call, error, message", [
    (lambda: JointLimit.free(-1), ValueError, "n_joints must be a positive integer, got -1"),
    (lambda: JointLimit.free(2.5), ValueError, "n_joints must be a positive integer, got 2.5"),
    (lambda: knee_limit().apply(np.full((3, 2), np.nan)), ValueError, "non-finite value nan"),
    (lambda: knee_limit().within_fraction(np.zeros((0, 2))), ValueError, "has no frames"),
    (lambda: Judge("1", 1.0, 1.0), ValueError, "alpha must be a finite positive number, got '1'"),
    (lambda: Judge(1.0, None, 1.0), ValueError, "beta must be a finite positive number, got None"),
    (lambda: Judge(1.0, 1.0, None), ValueError, "threshold must be a finite number, got None"),
    (lambda: Judge(1.0, 1.0, True), ValueError, "threshold must be a finite number, got True"),
    (lambda: Judge(1.0, 1.0, 1.0).value(0.1, np.nan), ValueError, "R must be >= 0, got nan"),
    (lambda: Judge(1.0, 1.0, 1.0)(np.zeros((4, 2)), np.zeros((4, 2)), two_models(), "zzz"),
     ValueError, r"target 'zzz' is not a label of the models \['a', 'b'\]"),
    (lambda: Judge(1.0, 1.0, 1.0)(np.zeros((4, 2)), np.zeros((4, 1)), two_models(), "a"),
     ValueError, r"reference must be \(T, D\) with the motion's D, got shape \(4, 1\)"),
])
def test_bad_limit_and_judge_arguments_are_named(call, error, message):
    with pytest.raises(error, match=message):
        call()


def never(database):
    raise AssertionError("learn was called")


def toy_loop(**changes):
    database = {name: motions[:2] for name, motions in behaviours(n=2).items()}
    arguments = dict(learn=learn, generate=averaged, limit=JointLimit.free(2),
                     judge=Judge(1.0, 1.0, 100.0), reference=database["step"][0], n_loops=1)
    arguments.update(changes)
    return develop(arguments.pop("database", database), arguments.pop("target", "step"),
                   **arguments)


@pytest.mark.parametrize("changes, error, message", [
    ({"database": [[np.zeros((3, 2))]]}, TypeError, "database must be a dict .*, got list"),
    ({"judge": None}, TypeError, "judge must be callable, got None"),
    ({"learn": lambda database: object()}, TypeError,
     r"need \.proto_symbols, a dict behaviour -> proto symbol; got object"),
    ({"learn": lambda database: SimpleNamespace(proto_symbols={"wave": None})}, ValueError,
     r"target 'step' has no proto symbol in the models: their labels are \['wave'\]"),
    ({"n_loops": True}, ValueError, "n_loops must be a positive integer, got True"),
    # refused before the database is learnt
    ({"random_state": -1, "learn": never}, ValueError,
     "random_state must be None or a non-negative integer, got -1"),
    ({"random_state": 1.5, "learn": never}, ValueError, "random_state .* got 1.5"),
    ({"random_state": "0", "learn": never}, ValueError, "random_state .* got '0'"),
])
def test_bad_develop_arguments_are_named(changes, error, message):
    with pytest.raises(error, match=message):
        toy_loop(**changes)
