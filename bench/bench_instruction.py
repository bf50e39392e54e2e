"""Speed of instructions in words and of the four-way grids (Huang Sec. I, IV; issue 14).

Targets: parsing and applying one instruction under 10 ms without the simulation,
for each regressor (the two-primitive spaces and the four-way square); the
four-way training grid (3 x 3 mixtures, each confirmed by width and height
searches) and test grid (3 x 3 boxes x 3 regressors, one trial each) together
under 2 minutes of MuJoCo on 2 cores.
"""

import os
import subprocess
import sys
import tempfile
import timeit
import warnings

import numpy as np

from mimesis import BilinearSquare, EffectModel, LabelledSpace
from mimesis.effect import REGRESSORS


def _best_seconds(func, repeat, number=1):
    return min(timeit.repeat(func, repeat=repeat, number=number)) / number


def _spaces(regressor):
    c2 = np.linspace(0.0, 1.0, 5)
    pair = EffectModel(regressor).fit(np.column_stack([1 - c2, c2]), 0.85 - 0.18 * c2)
    height = LabelledSpace(["high_box", "low_box"], {"high_box": "high", "low_box": "low"},
                           pair, ["height"], durations=np.full((2, 10), 10.0))
    family = BilinearSquare()
    u, v = np.meshgrid(*[np.linspace(0, 1, 3)] * 2)
    t = np.column_stack([u.ravel(), v.ravel()])
    corners = np.array([[0.07, 0.61], [0.21, 0.56], [0.11, 0.85], [0.09, 0.67]])
    four = EffectModel(regressor, family=family).fit(family.coefficients(t),
                                                     family.coefficients(t) @ corners)
    labels = {"small_box": "small", "big_box": "big", "high_box": "high", "low_box": "low"}
    square = LabelledSpace(list(labels), labels, four, ["width", "height"],
                           durations=np.full((4, 10), 10.0))
    return height, square


def _time_instructions(regressor):
    height, square = _spaces(regressor)
    start2, start4 = np.array([0.2, 0.8]), np.full(4, 0.25)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        one = _best_seconds(lambda: height.instruct("not high enough, go higher to grasp",
                                                    start2), repeat=5, number=20)
        two = _best_seconds(lambda: square.instruct("a bit bigger and higher", start4),
                            repeat=5, number=10)
    print(f"instruct ({regressor}): two primitives {one * 1e3:.2f} ms, four-way two moves "
          f"{two * 1e3:.2f} ms (target < 10 ms)")


def main():
    for regressor in REGRESSORS:
        _time_instructions(regressor)
    _time_four_way()


FOUR_WAY = """
import time
from replication.beyond import four_way
start = time.perf_counter()
grid = four_way.run_four_way()
seconds = time.perf_counter() - start
trials = sum(r.trials for r in grid.training) + len(grid.tests)
print(f"four-way grids: {len(grid.training)} training mixtures "
      f"({len(four_way.TRAINING_GRID)} x {len(four_way.TRAINING_GRID)}) and {len(grid.tests)} "
      f"test trials ({len(four_way.TEST_FRACTIONS) ** 2} boxes x {len(grid.effects)} "
      f"regressors), {trials} MuJoCo trials: {seconds:.1f} s on 2 processes (target < 120 s)")
"""


def _time_four_way():
    """The four-way grids from an empty results cache, in a fresh process."""
    with tempfile.TemporaryDirectory() as cache:
        subprocess.run([sys.executable, "-c", FOUR_WAY], check=True,
                       env={**os.environ, "MIMESIS_CACHE": cache})


if __name__ == "__main__":
    main()
