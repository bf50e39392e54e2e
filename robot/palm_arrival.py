"""When each palm first reaches the box, and how far the box moved before the second did.

A per-trial diagnostic of a recorded grasp trial (:class:`robot.grasp.TrialRecord`, or the
:class:`~robot.grasp.TrialFeatures` a trial's result keeps):
a box pushed by one palm before the other arrives can be shoved off a narrow stand
before it is ever squeezed. :func:`palm_arrival` measures that from the samples the
record keeps (no new simulation); it judges nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robot.checks import check_number
from robot.grasp import TrialFeatures, TrialRecord, as_features


@dataclass(frozen=True)
class PalmArrival:
    """The two palms' first contacts with the box in one trial.

    ``left`` and ``right`` are the times (seconds from the first frame) of each hand
    link's first contact with the box, nan if it never touched it; ``gap`` is the
    later minus the earlier (nan unless both touched); ``moved`` is the largest
    horizontal (x, y) distance, metres, of the box centre from its start before
    the second palm's first contact (over the whole record if a palm never
    touched, nan if neither did); ``pushed`` says whether ``moved`` exceeds the
    ``knock_distance`` it was computed with.
    """

    left: float
    right: float
    gap: float
    moved: float
    pushed: bool

    @property
    def palms(self) -> int:
        """How many palms touched the box at all: 0, 1 or 2."""
        return int(np.isfinite(self.left)) + int(np.isfinite(self.right))


def _first(times, touching) -> float:
    hits = np.flatnonzero(touching)
    return float(times[hits[0]]) if len(hits) else float("nan")


def palm_arrival(record: TrialRecord | TrialFeatures, knock_distance: float) -> PalmArrival:
    """The :class:`PalmArrival` of ``record``; ``knock_distance`` metres decides ``pushed``."""
    record = as_features(record)
    check_number("knock_distance", knock_distance, above=0, scalar_arrays=True,
                 expected="a positive number of metres")
    times = record.times
    left = _first(times, record.pair("box", "left hand") > 0)
    right = _first(times, record.pair("box", "right hand") > 0)
    if np.isnan(left) and np.isnan(right):
        return PalmArrival(left, right, float("nan"), float("nan"), False)
    second = max(left, right)  # nan if one palm never arrived
    before = times < second if np.isfinite(second) else np.ones(len(times), dtype=bool)
    moved = float(record.shift[before].max()) if before.any() else 0.0
    return PalmArrival(left, right, float(abs(left - right)), moved,
                       bool(moved > knock_distance))
