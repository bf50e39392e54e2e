"""Short H.264 videos: a grasp trial rendered by MuJoCo, or any sequence of frames.

:func:`encode_mp4` writes frames with imageio's ffmpeg plugin (``libx264``,
``yuv420p``, one encoder thread and bit-exact flags, so the same frames give the
same bytes on every run); :func:`trial_frames` renders a trial, from the first
sample of its trajectory to the end of its final hold, with
:func:`robot.render.render_keyframes` (the same simulation as the trial itself).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import imageio.v3 as iio
import numpy as np

from robot.grasp import Box, Stand, TrialSettings
from robot.render import frame_times, render_keyframes

#: x264's constant rate factor: 23 is its default; higher is smaller and blurrier.
CRF = 28
#: ffmpeg options for bytes that depend on the frames only (no encoder tag, no metadata).
EXACT = ["-threads", "1", "-fflags", "+bitexact", "-flags", "+bitexact", "-map_metadata", "-1"]


def check_frames(frames) -> np.ndarray:
    """``frames`` as a ``(n, height, width, 3)`` uint8 array; a ValueError naming the shape
    or dtype that is not one (yuv420p needs an even height and width)."""
    frames = np.asarray(frames)
    if frames.ndim != 4 or frames.shape[3] != 3 or len(frames) == 0:
        raise ValueError(f"frames must be (n >= 1, height, width, 3) RGB; got {frames.shape}")
    if frames.dtype != np.uint8:
        raise ValueError(f"frames must be uint8; got {frames.dtype}")
    if frames.shape[1] % 2 or frames.shape[2] % 2:
        raise ValueError(f"H.264 (yuv420p) needs an even height and width; got "
                         f"{frames.shape[1]} x {frames.shape[2]}")
    return frames


def encode_mp4(frames, fps: float) -> bytes:
    """The MP4 (H.264) of ``frames`` ``(n, height, width, 3)`` uint8 at ``fps`` frames/s."""
    frames = check_frames(frames)
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps must be a positive number of frames per second; got {fps!r}")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "video.mp4"
        iio.imwrite(path, frames, plugin="FFMPEG", fps=fps, codec="libx264",
                    pixelformat="yuv420p", macro_block_size=1, ffmpeg_log_level="error",
                    ffmpeg_params=["-crf", str(CRF), *EXACT])
        return path.read_bytes()


def trial_frames(trajectory, times, box: Box, centre, *, stand: Stand | None = None,
                 settings: TrialSettings | None = None, fps: float = 12.0, width: int = 400,
                 height: int = 300, camera: str = "front") -> np.ndarray:
    """A trial (:func:`robot.grasp.run_trial`'s arguments) rendered by MuJoCo's ``camera``
    at ``fps``: ``(n, height, width, 3)`` uint8 frames."""
    return np.stack(render_keyframes(trajectory, times, box, centre,
                                     frame_times(times, fps, settings), width=width,
                                     height=height, camera=camera, settings=settings,
                                     stand=stand))


def stick_figure_frames(rows, step: int = 4, panel_px: tuple[int, int] = (220, 280)):
    """Whole-body motions as stick figures side by side, one panel per motion, every
    ``step`` samples of the longest: ``(n, height, width, 3)`` uint8 frames.

    ``rows`` is a list of ``(title, body name, (T, 20) radians)`` as for
    :func:`robot.whole_body_render.key_frames_side_by_side` (body "performer" or "icub");
    a shorter motion is read at the same relative time, so motions of other lengths line
    up. ``panel_px`` is one panel's (width, height), even pixels.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from robot.whole_body import load_performer
    from robot.whole_body_render import _draw, load_icub_whole_body

    bodies = {"performer": (load_performer(), 1.9, "C0"),
              "icub": (load_icub_whole_body(), 1.1, "C3")}
    unknown = [name for _, name, _ in rows if name not in bodies]
    if unknown or not rows:
        raise ValueError(f"rows must name bodies of {sorted(bodies)}; got {unknown or rows}")
    if panel_px[0] % 2 or panel_px[1] % 2:
        raise ValueError(f"panel_px must be even pixels; got {panel_px}")
    longest = max(len(motion) for _, _, motion in rows)
    dpi = 100
    fig, axes = plt.subplots(1, len(rows), figsize=(len(rows) * panel_px[0] / dpi,
                                                    panel_px[1] / dpi),
                             dpi=dpi, subplot_kw={"projection": "3d"}, squeeze=False)
    frames = []
    try:
        for frame in range(0, longest, step):
            for ax, (title, name, motion) in zip(axes[0], rows, strict=True):
                body, height, colour = bodies[name]
                k = min(round(frame * (len(motion) - 1) / max(longest - 1, 1)), len(motion) - 1)
                ax.cla()
                _draw(ax, body, motion[k], height, colour)
                ax.set_title(title, fontsize=8)
            fig.subplots_adjust(left=0, right=1, bottom=0, top=0.92, wspace=0)
            fig.canvas.draw()
            frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    finally:
        plt.close(fig)
    return np.stack(frames)
