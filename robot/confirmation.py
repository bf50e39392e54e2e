"""Confirming the FK estimate in contact simulation (Huang 2013 Sec. III-A and III-B).

The paper estimates a motion's box "by forward kinematics, and then
verified by robot executing the motion". Here the verification finds the
motion's whole **success set**: every value on a grid of ``resolution``
metres in a stated range (box widths, or box-centre heights) at which a
MuJoCo trial (:func:`robot.grasp.trial`) succeeds. It does not assume the
successes form one interval (slip, tilt, the stand and the lift criterion can
each fail inside a range of widths):

1. a coarse scan every ``coarse`` grid steps over the whole range, aligned
   so that the grid value nearest the FK estimate is one of its points (the
   seed);
2. every edge, a pair of neighbouring coarse points with different outcomes,
   is bisected down to neighbouring grid values, all edges in the same round.

Grid values between two tried values with the same outcome are taken to share
it. So a run of successes shorter than the coarse step that lies strictly
between two failing coarse points is missed, and so is a gap of failures
shorter than the coarse step inside a run (two runs then look like one): the
search finds every run, and every gap, at least ``coarse * resolution``
long. ``blind_trials`` counts the trials of a blind scan of every grid value,
which finds everything at the resolution.

Trials are run through ``run_many(jobs) -> results`` (default: in this
process, one after another), so a caller can pass a parallel or cached map
(e.g. ``replication.pipeline.parallel.parallel_map``); ``job_at(value)`` gives the
arguments of :func:`robot.grasp.trial` for a grid value. Which trials run does
not depend on ``run_many``. :func:`success_sets` runs many searches round by
round together, so that each call of ``run_many`` holds many trials.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from robot.checks import check_number, is_number
from robot.grasp import Box, TrialSettings, trial

#: Box widths searched, metres: from 5 cm, wider than the default stand's top
#: (:class:`robot.grasp.Stand`, 4 cm) so the palms cannot land on it, to a box
#: wider than the iCub's elbows are apart (Huang 2013 Sec. III).
SIZE_RANGE = (0.05, 0.50)
#: Box-centre heights above the floor searched, metres: from below the iCub's
#: waist to above its head.
HEIGHT_RANGE = (0.30, 1.10)
#: Grid step, metres (5 mm).
RESOLUTION = 0.005
#: Grid steps between the points of the coarse scan (2 cm at 5 mm).
COARSE = 4
#: Most values of a grid: far more than the project's (97 at 5 mm), and a blind scan of
#: them would take days of trials.
MAX_GRID = 10**6


def run_in_process(jobs):
    """The default ``run_many``: :func:`robot.grasp.trial` on each job, in order."""
    return [trial(*job) for job in jobs]


@dataclass(frozen=True)
class SuccessSet:
    """Where a motion succeeds on a grid (see the module docstring).

    ``runs`` are the (lo, hi) grid values, metres, of each maximal run of
    successes, in increasing order (empty: none); ``results`` maps each tried
    value (metres) to its :class:`~robot.grasp.TrialResult`.
    """

    runs: tuple[tuple[float, float], ...]
    estimate: float  #: m, the FK value the coarse scan was aligned on
    seed: float  #: m, the grid value nearest the estimate
    trials: int  #: trials run
    blind_trials: int  #: grid values in the range: the trials of a blind scan
    resolution: float  #: m
    coarse: int  #: grid steps between coarse points
    value_range: tuple[float, float]  #: m
    results: dict = field(repr=False)

    @property
    def values(self) -> np.ndarray:
        """Every grid value that succeeds (tried, or between two tried successes), metres."""
        if not self.runs:
            return np.empty(0)
        lo = self.value_range[0]
        return np.concatenate([
            np.round(lo + self.resolution * np.arange(
                round((a - lo) / self.resolution), round((b - lo) / self.resolution) + 1), 9)
            for a, b in self.runs
        ])


def grid(value_range, resolution=RESOLUTION) -> np.ndarray:
    """The grid values of ``value_range`` (lo, hi) metres every ``resolution``, both ends in.

    Raises ``ValueError`` unless the range is a whole number (at least 1, the grid at
    most :data:`MAX_GRID` values) of steps of ``resolution``.
    """
    check_number("resolution", resolution, above=0, scalar_arrays=True,
                 expected="positive metres")
    ends = tuple(value_range) if isinstance(value_range, (tuple, list, np.ndarray)) else ()
    if not (len(ends) == 2 and all(is_number(v, scalar_arrays=True) for v in ends)
            and ends[0] < ends[1]):
        raise ValueError(f"value_range must be finite (lo, hi) with lo < hi; got {value_range!r}")
    lo, hi = (float(v) for v in ends)
    ratio = (hi - lo) / resolution
    n = np.floor(ratio + 1e-9)
    if n < 1 or n >= MAX_GRID or ratio - n > 1e-6:
        raise ValueError(f"value_range {value_range!r} must be a whole number of steps of "
                         f"resolution {resolution!r} m, from 1 to {MAX_GRID - 1}; "
                         f"it is {ratio:.6g}")
    return np.round(lo + resolution * np.arange(int(n) + 1), 9)


def success_set(job_at: Callable[[float], tuple], value_range, estimate, *,
                resolution=RESOLUTION, coarse=COARSE,
                run_many: Callable[[list], list] = run_in_process) -> SuccessSet:
    """Every grid value of ``value_range`` at which a motion succeeds (module docstring).

    ``job_at(value)`` returns the job (arguments of :func:`robot.grasp.trial`,
    or of whatever ``run_many`` runs: each result needs ``.success``) for a
    grid value in metres; ``estimate`` is the FK value (metres) the coarse
    scan is aligned on.
    """
    return success_sets([(job_at, value_range, estimate)], resolution=resolution,
                        coarse=coarse, run_many=run_many)[0]


def success_sets(searches, *, resolution=RESOLUTION, coarse=COARSE,
                 run_many: Callable[[list], list] = run_in_process) -> list[SuccessSet]:
    """:func:`success_set` of each ``(job_at, value_range, estimate)`` of ``searches``.

    The searches advance together: each round (the coarse scans, then each
    bisection step) is one ``run_many`` call with the trials of every search
    still running, so a parallel or cluster map gets many trials at once
    instead of a few per call. Each search tries exactly the values it would
    alone.
    """
    check_number("coarse", coarse, at_least=1, integer=True, scalar_arrays=True,
                 expected="an integer >= 1 grid steps")
    coarse = int(coarse)
    prepared = []
    for job_at, value_range, estimate in searches:
        values = grid(value_range, resolution)
        check_number("estimate", estimate, scalar_arrays=True, expected="finite metres")
        seed = int(np.clip(np.rint((estimate - values[0]) / resolution), 0, len(values) - 1))
        prepared.append((job_at, values, float(estimate), seed))
    searching = {k: _search(len(values), seed, coarse)
                 for k, (_, values, _, seed) in enumerate(prepared)}
    asked = {k: next(search) for k, search in searching.items()}
    found = {}
    while asked:
        wanted = [(k, i) for k, indices in asked.items() for i in indices]
        outcomes = run_many([prepared[k][0](float(prepared[k][1][i])) for k, i in wanted])
        if len(outcomes) != len(wanted):
            raise ValueError(f"run_many returned {len(outcomes)} results for {len(wanted)} jobs")
        answers = {k: [] for k in asked}
        for (k, _), outcome in zip(wanted, outcomes, strict=True):
            answers[k].append(outcome)
        for k, answer in answers.items():
            try:
                asked[k] = searching[k].send(answer)
            except StopIteration as stop:
                found[k] = stop.value
                del asked[k]
    return [_success_set(values, found[k], estimate, seed, resolution, coarse)
            for k, (_, values, estimate, seed) in enumerate(prepared)]


def _search(n, seed, coarse):
    """The search of the module docstring over grid indices ``0..n-1``, as a generator: it
    yields the indices to try next, is sent their results, and returns ``{index: result}``."""
    results = {}

    def run(indices):
        indices = [i for i in dict.fromkeys(indices) if i not in results]
        results.update(zip(indices, (yield indices), strict=True))

    yield from run(sorted({0, n - 1, *range(seed % coarse, n, coarse)}))
    edges = [(a, b) for a, b in zip(sorted(results)[:-1], sorted(results)[1:], strict=True)
             if results[a].success != results[b].success]
    while edges:
        yield from run([(a + b) // 2 for a, b in edges if b - a > 1])
        narrowed = []
        for a, b in edges:
            if b - a > 1:
                mid = (a + b) // 2
                a, b = (mid, b) if results[mid].success == results[a].success else (a, mid)
            narrowed.append((a, b))
        edges = [(a, b) for a, b in narrowed if b - a > 1]
    return results


def _success_set(values, results, estimate, seed, resolution, coarse):
    """The :class:`SuccessSet` of the tried grid indices ``results`` of ``values``."""
    n = len(values)
    tried = sorted(results)
    success = np.zeros(n, dtype=bool)
    for a, b in zip(tried[:-1], tried[1:], strict=True):
        if results[a].success and results[b].success:
            success[a:b + 1] = True
    for i in tried:
        success[i] = results[i].success
    return SuccessSet(
        runs=_runs(values, success), estimate=estimate, seed=float(values[seed]),
        trials=len(results), blind_trials=n, resolution=float(resolution), coarse=coarse,
        value_range=(float(values[0]), float(values[-1])),
        results={float(values[i]): results[i] for i in tried},
    )


def blind_scan(job_at: Callable[[float], tuple], value_range, *, resolution=RESOLUTION,
               run_many: Callable[[list], list] = run_in_process) -> SuccessSet:
    """The reference :func:`success_set` finds: a trial at every grid value."""
    values = grid(value_range, resolution)
    outcomes = run_many([job_at(float(v)) for v in values])
    if len(outcomes) != len(values):
        raise ValueError(f"run_many returned {len(outcomes)} results for {len(values)} jobs")
    success = np.array([r.success for r in outcomes])
    return SuccessSet(
        runs=_runs(values, success), estimate=float("nan"), seed=float("nan"),
        trials=len(values), blind_trials=len(values), resolution=float(resolution), coarse=1,
        value_range=(float(values[0]), float(values[-1])),
        results=dict(zip(values.tolist(), outcomes, strict=True)),
    )


def _runs(values, success):
    edges = np.diff(np.r_[0, success.astype(int), 0])
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return tuple((float(values[a]), float(values[b])) for a, b in zip(starts, ends, strict=True))


def sensitivity(trajectory, times, width, centre, masses, frictions, *, stand=None,
                settings: TrialSettings | None = None,
                run_many: Callable[[list], list] = run_in_process) -> np.ndarray:
    """Trial outcomes over box ``masses`` (kg) x ``frictions``: an object array of TrialResult.

    The box is ``width`` metres wide at ``centre`` (3,) metres on ``stand``.
    """
    for name, values in (("masses", masses), ("frictions", frictions)):
        if np.ndim(values) != 1 or not len(values):
            raise ValueError(f"{name} must be a non-empty 1-D sequence; got {values!r}")
    centre = np.asarray(centre, dtype=float)
    jobs = [(trajectory, times, Box.of_width(width, mass=m, friction=f), centre, stand, settings)
            for m in masses for f in frictions]
    table = np.empty((len(masses), len(frictions)), dtype=object)
    table.ravel()[:] = run_many(jobs)
    return table
