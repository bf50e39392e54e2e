"""Speed of the robot side: FK estimate, one grasp trial against bare physics, one success set.

Targets: the FK estimate of a 300-frame trajectory under 5 ms; one grasp
trial (placing the box and stand in the compiled model, simulating,
recording, judging) at most 1.1x the wall time of a bare ``mj_step`` loop
over the same steps with the same controls on the same compiled model; a
success set that needs far fewer trials than a blind scan; the scenes of the
robustness study's seven physics variants in one process under 150 MB beyond the
default scene (the solver variants share its compiled model; only the servo-held
joints need another, about 50 MB). Also prints how success depends on box mass and
friction.
"""

import os
import time
import timeit

import mujoco
import numpy as np
import psutil

from robot.confirmation import HEIGHT_RANGE, SIZE_RANGE, sensitivity, success_set
from robot.estimate import estimate_grasp
from robot.grasp import Box, Stand, TrialSettings, run_trial, scene_for
from robot.icub import load_icub
from robot.scene import Physics
from robot.scripted import scripted_grasp

WIDTH, CENTRE = 0.16, np.array([-0.28, 0.0, 0.65])
STAND = Stand(tuple(CENTRE[:2]))
MASSES = (0.15, 0.5, 1.0, 2.0, 4.0)  # kg
FRICTIONS = (0.05, 0.1, 0.2, 0.5, 1.0)
REPEATS = 7
#: The physics variants of the robustness study (replication.huang.robustness.VARIANTS).
VARIANTS = (Physics(noslip_iterations=0), Physics(noslip_iterations=50),
            Physics(cone="pyramidal"), Physics(timestep=0.001), Physics(arm_damping=5.0),
            Physics(arm_damping=0.0), Physics(held_joints="servo"))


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


def variant_memory():
    """Resident memory (MB) this process gains for the scenes of :data:`VARIANTS`."""
    process = psutil.Process()
    scene_for()
    before = process.memory_info().rss
    start = time.perf_counter()
    for physics in VARIANTS:
        scene_for(physics)
    return (process.memory_info().rss - before) / 1e6, time.perf_counter() - start


def main():
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores "
          "(wall times below are inflated by any other load)")
    grown, seconds = variant_memory()
    print(f"scenes of {len(VARIANTS)} physics variants beyond the default: +{grown:.0f} MB "
          f"resident, {seconds:.1f} s (target < 150 MB)")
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
    wall_times = {"trial": [], "bare": []}
    cpu_times = {"trial": [], "bare": []}

    def trial():
        run_trial(trajectory, times, box, CENTRE, stand=STAND)

    for _ in range(REPEATS):  # interleaved, so that both see the same load
        for name, run in (("trial", trial), ("bare", bare)):
            scene.reset(trajectory[0])
            wall, cpu = time.perf_counter(), time.process_time()
            run()
            wall_times[name].append(time.perf_counter() - wall)
            cpu_times[name].append(time.process_time() - cpu)
    simulated = n_steps * scene.model.opt.timestep
    wall = min(wall_times["trial"])
    print(f"grasp trial: {n_steps} steps ({simulated:.1f} s simulated) in {wall:.3f} s, "
          f"{simulated / wall:.0f}x real time; bare mj_step loop {min(wall_times['bare']):.3f} s")
    for kind, measured in (("wall", wall_times), ("CPU", cpu_times)):
        best = min(measured["trial"]) / min(measured["bare"])
        paired = np.median(np.array(measured["trial"]) / np.array(measured["bare"]))
        print(f"  trial / bare, {kind} time: {best:.3f} best of {REPEATS} each, {paired:.3f} "
              f"median of back-to-back pairs (target <= 1.1)")

    estimate = estimate_grasp(body, trajectory, times)

    searches = {
        "width": (SIZE_RANGE, estimate.box_size,
                  lambda w: (trajectory, times, Box.of_width(w), CENTRE, STAND, settings)),
        "height": (HEIGHT_RANGE, estimate.box_height,
                   lambda h: (trajectory, times, Box.of_width(WIDTH), np.r_[CENTRE[:2], h],
                              STAND, settings)),
    }
    for name, (value_range, seed, job_at) in searches.items():
        start = timeit.default_timer()
        found = success_set(job_at, value_range, seed)
        seconds = timeit.default_timer() - start
        runs = ", ".join(f"{lo * 100:.1f}-{hi * 100:.1f} cm" for lo, hi in found.runs)
        print(f"success set of the scripted grasp, box {name} {value_range[0] * 100:.0f}-"
              f"{value_range[1] * 100:.0f} cm: {runs or 'none'}; {found.trials} trials "
              f"against {found.blind_trials} blind ({found.blind_trials / found.trials:.1f}x "
              f"fewer), {seconds:.1f} s in one process")

    table = sensitivity(trajectory, times, WIDTH, CENTRE, MASSES, FRICTIONS, stand=STAND)
    print(f"outcome by box mass (rows, kg) and friction (columns), {WIDTH * 100:.0f} cm box:")
    print("        " + "".join(f"{f:>18}" for f in FRICTIONS))
    for m, row in zip(MASSES, table, strict=True):
        print(f"{m:>6.2f}  " + "".join(f"{r.reason:>18}" for r in row))


if __name__ == "__main__":
    main()
