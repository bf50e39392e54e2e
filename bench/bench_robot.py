"""Speed of the robot side: FK estimate, one grasp trial, one confirmation search.

Targets: the FK estimate of a 300-frame trajectory under 5 ms; a grasp trial
at least 30x real time on one core; one table row's confirmation search under
10 s on 2 cores. Also prints the trials the FK seed saves against a blind
scan, and how success depends on box mass and friction.
"""

import os
import time
import timeit

import numpy as np

from robot.confirmation import confirm_height, confirm_size, sensitivity, trial_pool
from robot.estimate import estimate_grasp
from robot.grasp import Box, TrialSettings, run_trial, scene_for
from robot.icub import load_icub
from robot.scripted import scripted_grasp

WIDTH, CENTRE = 0.16, np.array([-0.28, 0.0, 0.65])
MASSES = (0.15, 0.5, 1.0, 2.0, 4.0)  # kg
FRICTIONS = (0.05, 0.1, 0.2, 0.5, 1.0)


def main():
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores "
          "(wall times below are inflated by any other load)")
    body = load_icub()
    trajectory, times = scripted_grasp(body, WIDTH, CENTRE)

    frames = np.linspace(times[0], times[-1], 300)
    long = np.column_stack([np.interp(frames, times, q) for q in trajectory.T])
    fk = min(timeit.repeat(lambda: estimate_grasp(body, long, frames), repeat=20, number=1))
    print(f"FK estimate, 300 frames: {fk * 1e3:.2f} ms (target < 5 ms)")

    estimate = estimate_grasp(body, trajectory, times)
    box = Box.of_width(estimate.box_size)
    scene_for()
    wall = min(timeit.repeat(lambda: run_trial(trajectory, times, box, estimate.box_centre),
                             repeat=3, number=1))
    simulated = times[-1] - times[0] + TrialSettings().hold_time
    print(f"grasp trial: {simulated:.1f} s simulated in {wall:.3f} s, "
          f"{simulated / wall:.0f}x real time on one core (target >= 30x)")

    start = time.perf_counter()
    with trial_pool(2) as pool:
        list(pool.map(abs, range(2)))
        ready = time.perf_counter()
        size = confirm_size(trajectory, times, estimate, pool=pool)
        searched = time.perf_counter()
        height = confirm_height(trajectory, times, estimate, width=size.reported, pool=pool)
        table = sensitivity(trajectory, times, size.reported, estimate.box_centre, MASSES,
                            FRICTIONS, pool=pool)
    print(f"process pool start (2 workers, scene compiled): {ready - start:.2f} s")
    for name, c, seconds in (("size", size, searched - ready), ("height", height, None)):
        lo, hi = c.interval
        timing = f" in {seconds:.2f} s on 2 processes (target < 10 s)" if seconds else ""
        print(f"confirm {name}: estimate {c.estimate:.3f} m, success {lo:.3f}-{hi:.3f} m, "
              f"reported {c.reported:.3f} m; {c.trials} trials vs {c.blind_trials} blind "
              f"({c.blind_trials / c.trials:.1f}x fewer){timing}")
    print(f"success by box mass (rows, kg) and friction (columns), {size.reported:.3f} m box:")
    print("        " + "".join(f"{f:>13}" for f in FRICTIONS))
    for m, row in zip(MASSES, table, strict=True):
        print(f"{m:>6.2f}  " + "".join(f"{r.reason:>13}" for r in row))


if __name__ == "__main__":
    main()
