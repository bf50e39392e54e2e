"""Recognition of a motion by its proto symbols (Inamura Sec. 3.2)."""

from dataclasses import dataclass

import numpy as np

from .hmm import check_fitted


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


def recognize(sequence, models):
    """Recognise a ``(T, D)`` sequence among ``models`` (a dict label -> fitted HMM).

    At least two models are required: R compares the best with the second best,
    and with one model there is nothing to tell it from.
    """
    if len(models) < 2:
        raise ValueError(f"recognize needs at least 2 models to compute R, got {len(models)}")
    for model in models.values():
        check_fitted(model)
    scores = {label: model.score(sequence) for label, model in models.items()}
    values = np.array(list(scores.values()))
    order = np.argsort(values)[::-1]
    labels = list(scores)
    return Recognition(log_likelihoods=scores, label=labels[order[0]],
                       margin=float(values[order[0]] - values[order[1]]))
