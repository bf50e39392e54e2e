"""Recognition of a motion by its proto symbols (Inamura Sec. 3.2, Eq. 5-6).

Works with any model that has ``score(sequence) -> log-likelihood``: a
:class:`~mimesis.hmm.LeftToRightHMM` on joint angles, or a
:class:`~mimesis.discrete.ProtoSymbol` that quantises them first.
"""

from dataclasses import dataclass

import numpy as np
from sklearn.exceptions import NotFittedError


@dataclass(frozen=True)
class Recognition:
    """Outcome of :func:`recognize`.

    Attributes
    ----------
    log_likelihoods : dict
        Label -> log-likelihood (nats) of the sequence under that model.
    label : object
        The label of the most likely model (Inamura Eq. 6).
    margin : float
        Inamura's criterion R (Eq. 5): log of the best over the second-best
        likelihood, the difference of their log-likelihoods (nats, >= 0). A
        high value means an unambiguous recognition.
    """

    log_likelihoods: dict
    label: object
    margin: float


def _check_scorer(label, model):
    if not callable(getattr(model, "score", None)):
        raise TypeError(f"model {label!r} ({type(model).__name__}) has no score(sequence) method")
    if not hasattr(model, "fit"):
        return  # not an estimator: nothing to check
    fitted = getattr(model, "__sklearn_is_fitted__", None)
    fitted = fitted() if fitted else any(v.endswith("_") and not v.startswith("__")
                                         for v in vars(model))
    if not fitted:
        raise NotFittedError(f"model {label!r}: this {type(model).__name__} is not fitted yet")


def recognize(sequence, models):
    """Recognise a sequence among ``models`` (a dict label -> fitted model with ``score``).

    At least two models are required: R compares the best with the second best,
    and with one model there is nothing to tell it from. R is ``inf`` when only one
    model gives the sequence a non-zero likelihood; when none does (for example a
    sequence shorter than every model's states) there is no recognition and a
    ``ValueError`` names the scores (rather than a NaN R).
    """
    if not isinstance(models, dict):
        raise TypeError(f"models must be a dict label -> model, got {type(models).__name__}")
    if len(models) < 2:
        raise ValueError(f"recognize needs at least 2 models to compute R, got {len(models)}: "
                         f"{list(models)}")
    for label, model in models.items():
        _check_scorer(label, model)
    scores = {label: float(model.score(sequence)) for label, model in models.items()}
    values = np.array(list(scores.values()))
    if not np.isfinite(values.max()):
        raise ValueError(f"no model gives the sequence a finite log-likelihood: {scores} "
                         "(a sequence shorter than every model's states has none)")
    order = np.argsort(values)[::-1]
    labels = list(scores)
    return Recognition(log_likelihoods=scores, label=labels[order[0]],
                       margin=float(values[order[0]] - values[order[1]]))
