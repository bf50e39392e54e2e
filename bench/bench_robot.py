"""Speed of the robot side: FK estimate, one grasp trial against bare physics, one success set.

Targets: the FK estimate of a 300-frame trajectory under 5 ms; one grasp
trial (placing the box and stand in the compiled model, simulating,
recording, judging) at most 1.1x the wall time of a bare ``mj_step`` loop
over the same steps with the same controls on the same compiled model; a
success set that needs far fewer trials than a blind scan. Also prints how
success depends on box mass and friction.
"""

import os
import timeit

import mujoco
import numpy as np

from robot.confirmation import SIZE_RANGE, sensitivity, success_set
from robot.estimate import estimate_grasp
from robot.grasp import Box, Stand, TrialSettings, run_trial, scene_for
from robot.icub import load_icub
from robot.scripted import scripted_grasp

WIDTH, CENTRE = 0.16, np.array([-0.28, 0.0, 0.65])
STAND = Stand(tuple(CENTRE[:2]))
MASSES = (0.15, 0.5, 1.0, 2.0, 4.0)  # kg
FRICTIONS = (0.05, 0.1, 0.2, 0.5, 1.0)
REPEATS = 7


def bare_loop(scene, trajectory, times, settings):
    """A function running the trial's steps with its controls and nothing else."""
    m, d = scene.model, scene.data
    every = settings.record_every
    block = m.opt.timestep * every
    n_blocks = int(np.ceil((times[-1] - times[0] + settings.hold_time) / block))
    knots = np.arange(n_blocks + 1) * block
    setpoints = np.column_stack([np.interp(knots, times - times[0], q) for q in trajectory.T])
    velocities = np.diff(setpoints, axis=0) / block

    def run():
        for v in velocities:
            d.ctrl[:8] = v
            mujoco.mj_step(m, d, every)

    return run, n_blocks * every


def main():
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores "
          "(wall times below are inflated by any other load)")
    body = load_icub()
    trajectory, times = scripted_grasp(body, WIDTH, CENTRE)

    frames = np.linspace(times[0], times[-1], 300)
    long = np.column_stack([np.interp(frames, times, q) for q in trajectory.T])
    fk = min(timeit.repeat(lambda: estimate_grasp(body, long, frames), repeat=20, number=1))
    print(f"FK estimate, 300 frames: {fk * 1e3:.2f} ms (target < 5 ms)")

    settings = TrialSettings()
    scene = scene_for()
    box = Box.of_width(WIDTH)
    bare, n_steps = bare_loop(scene, trajectory, times, settings)
    trial_times, bare_times = [], []
    for _ in range(REPEATS):  # interleaved, so that both see the same load
        trial_times.append(min(timeit.repeat(
            lambda: run_trial(trajectory, times, box, CENTRE, stand=STAND), repeat=1, number=1)))
        scene.reset(trajectory[0])
        bare_times.append(min(timeit.repeat(bare, repeat=1, number=1)))
    wall, physics = min(trial_times), min(bare_times)
    paired = np.median(np.array(trial_times) / np.array(bare_times))
    simulated = n_steps * scene.model.opt.timestep
    print(f"grasp trial: {n_steps} steps ({simulated:.1f} s simulated) in {wall:.3f} s, "
          f"{simulated / wall:.0f}x real time; bare mj_step loop {physics:.3f} s; "
          f"ratio {wall / physics:.3f} best of {REPEATS} each, {paired:.3f} median of "
          f"{REPEATS} back-to-back pairs (target <= 1.1)")

    estimate = estimate_grasp(body, trajectory, times)

    def job_at(width):
        return trajectory, times, Box.of_width(width), CENTRE, STAND, settings

    start = timeit.default_timer()
    found = success_set(job_at, SIZE_RANGE, estimate.box_size)
    seconds = timeit.default_timer() - start
    runs = ", ".join(f"{lo * 100:.1f}-{hi * 100:.1f} cm" for lo, hi in found.runs) or "none"
    print(f"success set of the scripted grasp over {SIZE_RANGE[0] * 100:.0f}-"
          f"{SIZE_RANGE[1] * 100:.0f} cm: {runs}; {found.trials} trials against "
          f"{found.blind_trials} blind ({found.blind_trials / found.trials:.1f}x fewer), "
          f"{seconds:.1f} s in one process")

    table = sensitivity(trajectory, times, WIDTH, CENTRE, MASSES, FRICTIONS, stand=STAND)
    print(f"outcome by box mass (rows, kg) and friction (columns), {WIDTH * 100:.0f} cm box:")
    print("        " + "".join(f"{f:>18}" for f in FRICTIONS))
    for m, row in zip(MASSES, table, strict=True):
        print(f"{m:>6.2f}  " + "".join(f"{r.reason:>18}" for r in row))


if __name__ == "__main__":
    main()
