"""Confirming the FK estimate in contact simulation (Huang 2013 Sec. III-A and III-B).

The paper estimates a motion's box "by forward kinematics, and then
verified by robot executing the motion". Here the verification is a search
over box widths (or box heights) on a grid of ``resolution`` metres: each grid
value is one MuJoCo trial (:func:`robot.grasp.run_trial`). The search starts
at the grid value nearest the FK estimate and walks outward, nearest values
first, until a trial succeeds; then it extends the success to both sides until
each side fails. It finds one interval of successes: the one nearest the
estimate. The idea behind it is that a squeeze fails below and above some
width (too narrow: no contact; too wide: the hands land on the box), and a
height below and above some height. That is not always so: slip, tilt and
the 2 cm lift criterion can fail inside a range of widths, so a motion may
succeed on two or more separate runs of the grid, and the search then
reports only the run nearest the estimate. A full scan of the grid (what
``blind_trials`` counts) finds them all; the book shows one.

Trials run in fixed pairs, one per process when ``n_jobs=2``; which trials
run never depends on ``n_jobs``, so results are the same with one process or
two. ``blind_trials`` is the cost of scanning the whole feasible range at the
same resolution, the alternative the estimate saves.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from robot.estimate import GraspEstimate
from robot.grasp import (
    Box,
    TrialResult,
    TrialSettings,
    arm_reach,
    check_placement,
    run_trial,
    scene_for,
)

#: Feasible box widths, metres: from a box the hands can just pinch to one
#: wider than the iCub's elbows are apart (Huang 2013 Sec. III).
SIZE_RANGE = (0.02, 0.50)
#: Feasible box-centre heights above the floor, metres: from below the iCub's
#: waist to above its head.
HEIGHT_RANGE = (0.30, 1.10)
#: Grid step of the search, metres.
RESOLUTION = 0.005
#: Trials per round of the search (the machine has 2 cores).
BATCH = 2


@dataclass(frozen=True)
class Confirmation:
    """Where a motion succeeds, found by contact simulation.

    ``interval`` is (lo, hi) metres, the lowest and highest grid values of the
    contiguous successes around the first success found (None if none);
    ``reported`` is its centre, the value for the paper's tables; ``estimate``
    the FK value the search started from; ``trials`` the MuJoCo trials used;
    ``blind_trials`` the grid points of the whole feasible range; ``results``
    maps each tried value (metres) to its :class:`~robot.grasp.TrialResult`.
    """

    quantity: str  #: "size" (box width) or "height" (box centre above the floor)
    interval: tuple[float, float] | None
    reported: float | None
    estimate: float
    trials: int
    blind_trials: int
    resolution: float
    results: dict = field(repr=False)


def _trial(trajectory, times, box, centre, settings) -> TrialResult:
    """One trial; a box that cannot be placed is a failure "out of reach"."""
    try:
        check_placement(box, centre)
    except ValueError:
        nan = float("nan")
        return TrialResult(False, "out of reach", nan, nan, nan, nan, 0.0, 0.0)
    return run_trial(trajectory, times, box, centre, settings=settings)


def _warm_up(settings):
    scene_for(settings.physics)
    arm_reach()


def trial_pool(n_jobs=2, settings: TrialSettings | None = None) -> Executor:
    """A process pool whose workers have compiled the scene; reuse it across searches."""
    settings = settings or TrialSettings()
    return ProcessPoolExecutor(
        n_jobs, mp_context=multiprocessing.get_context("spawn"),
        initializer=_warm_up, initargs=(settings,),
    )


def search(trial_at, grid, seed_index, *, pool=None, progress=False, desc="confirm"):
    """Find the successes around ``seed_index`` on ``grid`` (see the module docstring).

    ``trial_at(value)`` returns the arguments of :func:`_trial` for a grid
    value. Returns the dict grid index -> TrialResult of every trial run, and
    the (lo, hi) grid indices of the success interval, or None.
    """
    results: dict[int, TrialResult] = {}
    bar = tqdm(total=len(grid), desc=desc, disable=not progress, leave=False)

    def run(indices):
        args = [trial_at(grid[i]) for i in indices]
        if pool is None:
            outcomes = [_trial(*a) for a in args]
        else:
            outcomes = list(pool.map(_trial, *zip(*args, strict=True)))
        results.update(zip(indices, outcomes, strict=True))
        bar.update(len(indices))

    outward = [seed_index + s * k for k in range(len(grid)) for s in ((1, -1) if k else (1,))]
    outward = [i for i in outward if 0 <= i < len(grid)]
    interval = None
    for start in range(0, len(outward), BATCH):
        run(outward[start:start + BATCH])
        found = [i for i in outward[:start + BATCH] if results[i].success]
        if found:
            interval = [found[0], found[0]]
            break
    while interval is not None:
        for side, step in ((0, -1), (1, 1)):
            while interval[side] + step in results and results[interval[side] + step].success:
                interval[side] += step
        pending = [i + s for i, s in zip(interval, (-1, 1), strict=True)
                   if 0 <= i + s < len(grid) and i + s not in results]
        if not pending:
            break
        run(pending)
    bar.close()
    return results, None if interval is None else tuple(interval)


def _confirm(quantity, value_range, estimate_value, trial_at, resolution, pool, n_jobs, progress):
    if not resolution > 0:
        raise ValueError(f"resolution must be positive metres; got {resolution!r}")
    lo, hi = value_range
    steps = np.arange(int(np.floor((hi - lo) / resolution + 1e-9)) + 1)
    grid = np.round(lo + resolution * steps, 9)
    seed = int(np.clip(np.rint((estimate_value - lo) / resolution), 0, len(grid) - 1))
    own_pool = pool is None and n_jobs > 1
    if own_pool:
        pool = trial_pool(n_jobs)
    try:
        results, found = search(trial_at, grid, seed, pool=pool, progress=progress,
                                desc=f"confirm {quantity}")
    finally:
        if own_pool:
            pool.shutdown()
    interval = None if found is None else (float(grid[found[0]]), float(grid[found[1]]))
    return Confirmation(
        quantity, interval, None if interval is None else float(np.mean(interval)),
        float(estimate_value), len(results), len(grid), resolution,
        {float(grid[i]): r for i, r in sorted(results.items())},
    )


def confirm_size(trajectory, times, estimate: GraspEstimate, *, mass=0.15, friction=1.0,
                 settings: TrialSettings | None = None, resolution=RESOLUTION,
                 value_range=SIZE_RANGE, pool: Executor | None = None, n_jobs=2,
                 progress=False) -> Confirmation:
    """The box widths (metres) a motion grasps, searched from ``estimate.box_size``.

    The box centre stays at ``estimate.box_centre``. Pass a ``pool`` from
    :func:`trial_pool` to reuse worker processes across calls; otherwise
    ``n_jobs`` processes are started for this call (``n_jobs=1``: in process).
    """
    settings = settings or TrialSettings()
    centre = np.asarray(estimate.box_centre, dtype=float)

    def trial_at(width):
        box = Box.of_width(width, mass=mass, friction=friction)
        return trajectory, times, box, centre, settings

    return _confirm("size", value_range, estimate.box_size, trial_at, resolution, pool, n_jobs,
                    progress)


def confirm_height(trajectory, times, estimate: GraspEstimate, *, width=None, mass=0.15,
                   friction=1.0, settings: TrialSettings | None = None, resolution=RESOLUTION,
                   value_range=HEIGHT_RANGE, pool: Executor | None = None, n_jobs=2,
                   progress=False) -> Confirmation:
    """The box-centre heights (metres above the floor) at which a motion grasps a box.

    The box is ``width`` metres wide (default: the FK ``estimate.box_size``)
    at the estimate's horizontal position; the search starts from
    ``estimate.box_height``. ``pool`` and ``n_jobs`` as in :func:`confirm_size`.
    """
    settings = settings or TrialSettings()
    box = Box.of_width(estimate.box_size if width is None else width, mass=mass,
                       friction=friction)
    xy = np.asarray(estimate.box_centre, dtype=float)[:2]

    def trial_at(height):
        return trajectory, times, box, np.r_[xy, height], settings

    return _confirm("height", value_range, estimate.box_height, trial_at, resolution, pool,
                    n_jobs, progress)



def sensitivity(trajectory, times, width, centre, masses, frictions, *,
                settings: TrialSettings | None = None, pool: Executor | None = None,
                n_jobs=2, progress=False) -> np.ndarray:
    """Trial outcomes over box ``masses`` (kg) x ``frictions``: an object array of TrialResult.

    The box is ``width`` metres wide at ``centre`` (3,) metres.
    """
    settings = settings or TrialSettings()
    centre = np.asarray(centre, dtype=float)
    boxes = [Box.of_width(width, mass=m, friction=f) for m in masses for f in frictions]
    args = [(trajectory, times, box, centre, settings) for box in boxes]
    own_pool = pool is None and n_jobs > 1
    if own_pool:
        pool = trial_pool(n_jobs, settings)
    try:
        mapped = map(_trial, *zip(*args, strict=True)) if pool is None else pool.map(
            _trial, *zip(*args, strict=True))
        outcomes = list(tqdm(mapped, total=len(args), desc="sensitivity", disable=not progress,
                             leave=False))
    finally:
        if own_pool:
            pool.shutdown()
    table = np.empty((len(masses), len(frictions)), dtype=object)
    table.ravel()[:] = outcomes
    return table
