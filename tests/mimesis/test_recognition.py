import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from mimesis import LeftToRightHMM, recognize


def models():
    rng = np.random.default_rng(0)
    return {name: LeftToRightHMM.from_parameters(rng.normal(size=(5, 3)),
                                                 rng.uniform(0.05, 0.3, (5, 3)), np.full(5, 0.85))
            for name in ("reach", "lift", "push")}


@pytest.mark.parametrize("name", ["reach", "lift", "push"])
def test_picks_the_generating_model(name):
    known = models()
    sequence = known[name].sample(1, random_state=1)[0]
    result = recognize(sequence, known)
    assert result.label == name
    scores = sorted(result.log_likelihoods.values(), reverse=True)
    assert result.log_likelihoods[name] == scores[0]
    assert result.margin == pytest.approx(scores[0] - scores[1])
    assert result.margin > 0
    assert result.log_likelihoods["lift"] == known["lift"].score(sequence)


def test_bad_input():
    known = models()
    seq = known["reach"].sample(1, random_state=2)[0]
    with pytest.raises(ValueError, match="at least 2 models to compute R, got 1"):
        recognize(seq, {"reach": known["reach"]})
    with pytest.raises(NotFittedError, match="not fitted"):
        recognize(seq, {"reach": known["reach"], "new": LeftToRightHMM(n_states=5)})
    with pytest.raises(AttributeError):
        recognize(seq, known).label = "other"  # the result is frozen


class _Scorer:
    """Any object with score() will do: a fixed log-likelihood per model."""

    def __init__(self, value):
        self.value = value

    def score(self, sequence):
        return self.value - len(sequence)


def test_any_model_with_score_and_named_errors():
    result = recognize(np.zeros((4, 2)), {"a": _Scorer(-1.0), "b": _Scorer(-7.5)})
    assert result.label == "a" and result.margin == pytest.approx(6.5)
    assert result.log_likelihoods == {"a": -5.0, "b": -11.5}
    with pytest.raises(ValueError, match=r"got 1: \['only'\]"):
        recognize(np.zeros((4, 2)), {"only": _Scorer(0.0)})
    with pytest.raises(TypeError, match="model 'b' \\(str\\) has no score"):
        recognize(np.zeros((4, 2)), {"a": _Scorer(0.0), "b": "not a model"})
    with pytest.raises(TypeError, match="models must be a dict"):
        recognize(np.zeros((4, 2)), [_Scorer(0.0), _Scorer(1.0)])
    # no finite score: an error naming the scores, not a NaN R; one finite score: R = inf
    with pytest.raises(ValueError, match=r"no model gives the sequence a finite log-likelihood"
                                         r": \{'a': -inf, 'b': -inf\}"):
        recognize(np.zeros((4, 2)), {"a": _Scorer(-np.inf), "b": _Scorer(-np.inf)})
    result = recognize(np.zeros((4, 2)), {"a": _Scorer(-np.inf), "b": _Scorer(0.0)})
    assert result.label == "b" and result.margin == np.inf
