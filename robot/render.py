"""Offscreen pictures of a grasp trial: key frames (the paper's Fig. 7 and 10) and a GIF.

Rendering runs headless through EGL (Mesa's llvmpipe on a machine without a
GPU). ``MUJOCO_GL`` and ``PYOPENGL_PLATFORM`` default to ``egl`` when unset;
the GL context is created here from the backend they name, so it does not
matter whether :mod:`mujoco` was imported before this module. Frames are
deterministic: the simulation is, and the software rasteriser is.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

import imageio.v3 as iio  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from robot.estimate import GraspEstimate  # noqa: E402
from robot.grasp import Box, Stand, TrialSettings, run_trial, scene_for  # noqa: E402


def _gl_context(width, height):
    backend = os.environ["MUJOCO_GL"].lower()
    if backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    else:
        from mujoco.glfw import GLContext
    return GLContext(width, height)


class Camera:
    """An offscreen renderer of a scene's fixed camera; call :meth:`close` when done."""

    def __init__(self, model, camera="front", width=640, height=480):
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise ValueError(
                f"{width} x {height} exceeds the offscreen buffer "
                f"{model.vis.global_.offwidth} x {model.vis.global_.offheight}"
            )
        camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if camera_id < 0:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise ValueError(f"unknown camera {camera!r}; the scene has {names}")
        self.model, self.width, self.height = model, width, height
        self._context = _gl_context(width, height)
        self._context.make_current()
        self._scene = mujoco.MjvScene(model, maxgeom=2000)
        self._render = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._render)
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = camera_id
        self._option, self._perturb = mujoco.MjvOption(), mujoco.MjvPerturb()
        self._viewport = mujoco.MjrRect(0, 0, width, height)

    def __call__(self, data) -> np.ndarray:
        """The camera's view of ``data`` as an RGB ``(height, width, 3)`` uint8 image."""
        self._context.make_current()
        mujoco.mjv_updateScene(self.model, data, self._option, self._perturb, self._camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._viewport, self._scene, self._render)
        image = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(image, None, self._viewport, self._render)
        return np.flipud(image).copy()

    def close(self):
        self._render.free()
        self._context.free()


def _record(trajectory, times, box, centre, at_times, camera, width, height, settings,
            stand=None):
    """Run a trial, rendering the first recorded sample at or after each of ``at_times``."""
    settings = settings or TrialSettings()
    at_times = np.sort(np.asarray(at_times, dtype=float))
    scene = scene_for(settings.physics)
    view = Camera(scene.model, camera, width, height)
    frames = []
    start = float(np.asarray(times, dtype=float)[0])

    def observe(t, scene):
        while len(frames) < len(at_times) and t >= at_times[len(frames)] - start - 1e-9:
            frames.append(view(scene.data))

    try:
        result = run_trial(trajectory, times, box, centre, stand=stand, settings=settings,
                           scene=scene, observer=observe)
    finally:
        view.close()
    return frames, result


def key_times(estimate: GraspEstimate, times, settings: TrialSettings | None = None):
    """Four instants (seconds) like the paper's Fig. 7 and 10 panels: start, reach, grasp, hold.

    The start, halfway to the FK grasp instant, the grasp instant, and the end
    of the hold after the trajectory.
    """
    settings = settings or TrialSettings()
    t0, grasp = float(times[0]), estimate.grasp_time
    return [t0, (t0 + grasp) / 2, grasp, float(times[-1]) + settings.hold_time]


def frame_times(times, fps: float, settings: TrialSettings | None = None) -> np.ndarray:
    """Instants (seconds) every ``1 / fps`` from ``times[0]`` to the end of the final hold."""
    settings = settings or TrialSettings()
    times = np.asarray(times, dtype=float)
    return times[0] + np.arange(0.0, times[-1] - times[0] + settings.hold_time, 1.0 / fps)


def render_keyframes(trajectory, times, box: Box, centre, at_times, width=640, height=480,
                     camera="front", settings: TrialSettings | None = None,
                     stand: Stand | None = None) -> list[np.ndarray]:
    """RGB uint8 pictures ``(height, width, 3)`` of a trial at ``at_times`` (seconds).

    The trial is :func:`robot.grasp.run_trial` with the same arguments; times
    past its end (trajectory plus hold) get no picture. ``camera`` is "front",
    "side" or "close" (an oblique view of the hands and the box).
    """
    return _record(trajectory, times, box, centre, at_times, camera, width, height, settings,
                   stand)[0]


def write_animation(path, trajectory, times, box: Box, centre, fps=10, width=320, height=240,
                    camera="front", settings: TrialSettings | None = None):
    """Write a GIF of a trial at ``fps`` frames per second; returns the trial's result."""
    frames, result = _record(trajectory, times, box, centre, frame_times(times, fps, settings),
                             camera, width, height, settings)
    iio.imwrite(path, np.stack(frames), duration=1000.0 / fps, loop=0)
    return result
