"""A job the pipeline tests cache and sweep: top-level, so worker processes import it."""

import numpy as np

#: ``power``'s calls in this process: empty when its results came from the cache.
CALLS = []


def power(base, exponent=2):
    CALLS.append((base, exponent))
    return {"value": base ** exponent, "array": np.full(3, float(base))}
