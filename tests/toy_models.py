"""Small known models shared by the tests of interpolation, model selection and figures."""

import numpy as np

from mimesis import LeftToRightHMM


def toy(means, variance=0.05, stay=(2.0, 5.0, 4.0)):
    """A 3-state, 2-D model with the given stay times s_i (frames)."""
    stay = np.asarray(stay, dtype=float)
    means = np.asarray(means, dtype=float)
    return LeftToRightHMM.from_parameters(means, np.full(means.shape, variance),
                                          (stay - 1.0) / stay)


A = toy([[0, 0], [1, 0], [2, 0]], stay=(2.0, 5.0, 4.0))
B = toy([[0, 1], [1, 2], [2, 3]], variance=0.2, stay=(3.0, 1.5, 4.0))
