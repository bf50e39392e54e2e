"""The book's videos, rendered: grasp trials chosen from the results, generated motions
beside the recordings they were learned from, and Inamura's stepping and loop.

Per scenario, :func:`trial_picks` chooses from the trials :func:`run_scenario` already
ran (training rows, then testing rows, each seed and value in order) the first that
lifted its box and the first of each failure reason; :func:`scenario_clips` renders
them again in MuJoCo (the same deterministic simulation) as small H.264 MP4s.
:func:`generation_clips` shows each scenario's first primitive as recorded (its first
smooth recording, replayed on the iCub as in the positive controls) beside the motion
its proto symbol generates, on the same box. :func:`inamura_clips` shows Inamura's
stepping and the mimesis loop's motions as stick figures. The clips are kept in the
results cache (bytes, well under 1 MB each), keyed by this module's source and what it imports:
:mod:`replication.book.media` writes and embeds them and is in no key.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from replication.huang.controls import SCENE_RULES, control_value, smooth_recordings
from replication.huang.experiment import (
    CACHE_DATA,
    CACHE_DEPENDS,
    Motion,
    ScenarioResult,
    generate_motion,
    run_scenario,
    train_models,
    trial_job,
)
from replication.huang.scenarios import (
    GENERATION_SEEDS,
    TRIAL_SETTINGS,
    get_scenario,
    scenario_scene,
)
from replication.inamura import development_study
from replication.pipeline.cache import cached
from robot.estimate import estimate_grasp
from robot.grasp import REASONS
from robot.icub import load_icub
from robot.video import encode_mp4, stick_figure_frames, trial_frames
from robot.whole_body import DATA_DIR as WHOLE_BODY_DATA
from robot.whole_body import STEP

#: Frames per second, and the frame size (pixels) of every trial video.
FPS = 10
WIDTH, HEIGHT = 320, 240
#: Frames per second of the stick-figure videos: every 4th sample of the 50 Hz recordings.
WHOLE_BODY_FPS = 12.5
#: What the cached clips depend on beyond the experiments.
MEDIA_DEPENDS = CACHE_DEPENDS + ("replication.huang.controls", "replication.book.videos",
                                 "robot.video")
#: Reasons with nothing to show: the box could not be placed, so no trial was simulated.
UNSHOWN = ("out of reach",)


@dataclass(frozen=True)
class Clip:
    """One video: ``name`` (its file name without ``.mp4``), a one-line ``caption`` and the
    MP4 ``data``."""

    name: str
    caption: str
    data: bytes


@dataclass(frozen=True)
class Pick:
    """A trial chosen to be shown: its outcome ``reason``, the ``row`` ("training" or
    "testing"), the ``motion`` and the width or height ``value`` (metres) it was tried at."""

    reason: str
    row: str
    motion: Motion
    value: float


def trial_picks(result: ScenarioResult) -> list[Pick]:
    """The first trial that lifted its box, then the first of each failure reason (in the
    order of :data:`robot.grasp.REASONS`, but :data:`UNSHOWN`), over the training then the
    testing rows."""
    first = {}
    for run in result.training:
        for value in sorted(run.results):
            first.setdefault(run.results[value].reason, Pick(
                run.results[value].reason, "training", run.motion, float(value)))
    for run in result.testing:
        first.setdefault(run.trial.reason, Pick(run.trial.reason, "testing", run.motion,
                                                float(run.target)))
    order = ["lifted", *(r for r in REASONS if r != "lifted")]
    unknown = set(first) - set(order)
    if unknown:
        raise ValueError(f"trial reasons {sorted(unknown)} are none of robot.grasp.REASONS")
    return [first[r] for r in order if r in first and r not in UNSHOWN]


def slug(text: str) -> str:
    """``text`` as a file-name part: lower case, words joined by ``-``."""
    return "-".join("".join(c if c.isalnum() else " " for c in text.lower()).split())


def value_text(quantity: str, value: float) -> str:
    """A tried value (metres) for a caption: "a 16.0 cm wide box" (size) or "a box centred
    72.5 cm above the floor" (height)."""
    if quantity == "size":
        return f"a {100 * value:.1f} cm wide box"
    if quantity == "height":
        return f"a box centred {100 * value:.1f} cm above the floor"
    raise ValueError(f"quantity {quantity!r} is neither 'size' nor 'height'")


def _render(job) -> np.ndarray:
    trajectory, times, box, centre, stand, settings = job
    return trial_frames(trajectory, times, box, centre, stand=stand, settings=settings,
                        fps=FPS, width=WIDTH, height=HEIGHT)


@cached(depends=MEDIA_DEPENDS, data=CACHE_DATA)
def scenario_clips(name) -> list[Clip]:
    """The videos of :func:`trial_picks` for scenario ``name``, front camera."""
    result = run_scenario(name)
    clips = []
    for pick in trial_picks(result):
        c = pick.motion.coefficients
        caption = (f"{pick.reason}: a {pick.row} motion (c = {c[0]:.2f}, {c[1]:.2f}, seed "
                   f"{pick.motion.seed}) on {value_text(result.scene.quantity, pick.value)}")
        frames = _render(trial_job(result.scene, pick.motion, pick.value))
        clips.append(Clip(f"{name}-{slug(pick.reason)}", caption, encode_mp4(frames, FPS)))
    return clips


def side_by_side(left, right) -> np.ndarray:
    """Two frame sequences ``(n, h, w, 3)`` of one size side by side; the shorter one holds
    its last frame until the longer ends."""
    left, right = np.asarray(left), np.asarray(right)
    if left.shape[1:] != right.shape[1:]:
        raise ValueError(f"frames of {left.shape[1:]} and {right.shape[1:]} differ in size")
    n = max(len(left), len(right))

    def hold(frames):
        return np.concatenate([frames, np.repeat(frames[-1:], n - len(frames), axis=0)])

    return np.concatenate([hold(left), hold(right)], axis=2)


@cached(depends=MEDIA_DEPENDS, data=CACHE_DATA)
def generation_clips() -> list[Clip]:
    """Per scenario, its first primitive's first smooth recording replayed on the iCub
    (left) beside the motion its proto symbol generates with the first seed (right), both
    on the box the recording's forward kinematics gives, in the tables' scene."""
    body, clips = load_icub(), []
    for name in ("size", "height"):
        scenario = get_scenario(name)
        scene = scenario_scene(scenario, body)
        primitive = scenario.primitives[0]
        q, t = smooth_recordings(primitive)[0]
        value = control_value(scenario, SCENE_RULES[0], estimate_grasp(body, q, t))
        recorded = Motion(np.array([1.0, 0.0]), -1, q, t, ())
        generated = generate_motion(train_models(scenario.primitives), scenario.primitives,
                                    (1.0, 0.0), body, GENERATION_SEEDS[0])
        frames = side_by_side(_render(trial_job(scene, recorded, value, TRIAL_SETTINGS)),
                              _render(trial_job(scene, generated, value, TRIAL_SETTINGS)))
        caption = (f"{primitive.replace('_', ' ')}: its first recording replayed on the iCub "
                   f"(left) and the motion its proto symbol generates (right, seed "
                   f"{GENERATION_SEEDS[0]}), on {value_text(scene.quantity, value)}")
        clips.append(Clip(f"{name}-{primitive.replace('_', '-')}-recorded-generated",
                          caption, encode_mp4(frames, FPS)))
    return clips


@cached(depends=MEDIA_DEPENDS + ("replication.inamura.development_study",),
        data=(WHOLE_BODY_DATA,))
def inamura_clips() -> list[Clip]:
    """Inamura's stepping as stick figures (no body of ours renders a whole-body motion in
    MuJoCo): the performer's first training recording beside the stepping the GA
    generates from D^0 on the iCub; then the mimesis loop's first and last accepted
    motions (knees limited, chapter 12's run)."""
    development, setup = development_study.run()
    recording = setup["train"][STEP][0]
    generated = development_study.calibration_motions()[0]
    selves = [m for m, source in zip(development.database[STEP], development.sources[STEP],
                                     strict=True) if source == "self"]
    clips = [Clip("inamura-stepping", "Stepping: the performer's first training recording "
                  "(left) and the motion the GA generates from its proto-symbol on the iCub "
                  "(right, seed 0, before any knee limit)",
                  encode_mp4(stick_figure_frames([("performer, recorded", "performer",
                                                   recording),
                                                  ("iCub, generated", "icub", generated)]),
                             WHOLE_BODY_FPS))]
    if selves:
        clips.append(Clip(
            "inamura-loop", "The mimesis loop with the knees limited to "
            f"{development_study.KNEE_LIMIT_DEG:g} deg: the first (left) and the last "
            f"(right) of the {len(selves)} motions it accepted",
            encode_mp4(stick_figure_frames([("first accepted", "icub", selves[0]),
                                            ("last accepted", "icub", selves[-1])]),
                       WHOLE_BODY_FPS)))
    return clips
