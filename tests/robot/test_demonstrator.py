"""The synthetic demonstrations: reproducible, physically where they claim to be."""

import json
import re

import numpy as np
import pytest

from robot import demonstrator as dem
from robot import whole_body as wb
from robot.demonstrations import DATA_DIR, load_manifest, load_scenes, read_recording
from robot.human import CHEST_FRONT, PSI_POSE, load_human, shoulder_points
from robot.kinematics import ARM_JOINTS, Body


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp("demonstrations")
    return out, dem.generate(out)


@pytest.fixture(scope="module")
def human():
    return load_human()


@pytest.fixture(scope="module")
def scenes():
    return json.loads((DATA_DIR / "scenes.json").read_text())


#: How far a regenerated recording may be from the committed one: one unit of the files'
#: sixth and last decimal. The generator's least squares and filters run on the machine's
#: BLAS, whose kernels differ between processors in the last bits; on this project's CI
#: machine (AMD EPYC) 10 of the 80 recordings made on the machine that committed them
#: differ in one sixth decimal somewhere, by exactly that unit.
LAST_DIGIT = 1e-6


def test_committed_files_equal_what_the_generator_makes(regenerated):
    out, _ = regenerated
    committed = sorted(p.name for p in DATA_DIR.iterdir())
    assert sorted(p.name for p in out.iterdir()) == committed
    for name in committed:
        made, kept = (out / name).read_bytes(), (DATA_DIR / name).read_bytes()
        if made == kept:
            continue
        # Not byte-equal: a recording whose header and times are the same and whose angles
        # differ by at most one unit of the last decimal; the manifest and scenes are exact.
        assert name.endswith(".csv") and name != "manifest.csv", name
        made_lines, kept_lines = made.decode().splitlines(), kept.decode().splitlines()
        assert made_lines[0] == kept_lines[0] and len(made_lines) == len(kept_lines), name
        made_values = np.array([line.split(",") for line in made_lines[1:]], dtype=float)
        kept_values = np.array([line.split(",") for line in kept_lines[1:]], dtype=float)
        np.testing.assert_array_equal(made_values[:, 0], kept_values[:, 0], err_msg=name)
        assert np.abs(made_values - kept_values).max() <= LAST_DIGIT * 1.01, name


def test_manifest_lists_15_training_sequences_and_5_raw_per_primitive():
    entries = load_manifest()
    assert len(entries) == 4 * 5 * 4
    for primitive in dem.PRIMITIVES:
        mine = [e for e in entries if e.primitive == primitive]
        training = [e for e in mine if e.training]
        assert len(training) == 15
        assert sorted({e.cutoff_hz for e in training}) == [1.0, 5.0, 10.0]
        assert all(e.cutoff_hz is None for e in mine if not e.training)
        for e in mine:
            assert e.seed == dem.repetition_seed(primitive, e.repetition)
            assert e.generator_version == dem.GENERATOR_VERSION
    assert len({e.seed for e in entries}) == 20  # one seed per repetition


def test_file_columns_are_the_arm_joints():
    times, angles = read_recording(DATA_DIR / "small_box_rep1_lp05hz.csv")
    np.testing.assert_allclose(np.diff(times), 1 / dem.SAMPLE_RATE_HZ, atol=2e-6)
    assert angles.shape == (len(times), 8)


def test_palms_sit_on_the_box_faces_at_the_grasp(regenerated, scenes, human):
    # Independent of the generator's scene entries: FK of the clean angles with the
    # lean stated in the committed scenes.json, against the box stated there.
    _, made = regenerated
    for primitive, scene in scenes["primitives"].items():
        size = np.array(scene["box_size_m"])
        # Nominal: shoulders, chest front, 20 cm gap, stand radius, all along -x.
        centre_x = (shoulder_points(human)[0, 0] - CHEST_FRONT - scene["distance_m"]
                    - scene["stand_radius_m"])
        for rep in scene["repetitions"]:
            demo = made[primitive][rep["repetition"] - 1]
            assert demo.repetition == rep["repetition"]
            leaning = Body(human.model, human.base_height,
                           {"torso_pitch": rep["torso_pitch_rad"]})
            centre = np.array(rep["box_centre_m"])
            assert centre[2] == pytest.approx(scene["stand_height_m"] + size[2] / 2)
            assert abs(centre[0] - centre_x) <= dem.STANCE_JITTER + 1e-3
            for instant, depth in (("contact", 0.0), ("squeeze", scene["squeeze_depth_m"])):
                frame = round(rep["instants_s"][instant] * dem.SAMPLE_RATE_HZ)
                palms = leaning.palm_positions(demo.angles[frame])[0] - centre
                for side, sign in ((0, -1), (1, 1)):
                    face = sign * (size[1] / 2 - depth)
                    assert abs(palms[side, 1] - face) < 0.01, (primitive, rep, instant)
                    assert (np.abs(palms[side, [0, 2]]) < size[[0, 2]] / 2).all()


def test_stand_and_distance_are_the_papers(scenes):
    small, low, high = (scenes["primitives"][p] for p in ("small_box", "low_box", "high_box"))
    assert small["stand_height_m"] == 0.84 and small["distance_m"] == 0.20
    assert small["box_size_m"] == [0.15, 0.20, 0.10]
    assert scenes["primitives"]["big_box"]["box_size_m"] == [0.20, 0.40, 0.15]
    assert low["stand_height_m"] == 0.70 and high["stand_height_m"] == 1.50


def test_scenes_record_the_humans_limits_rounded_inwards(human):
    limits = load_scenes()["joint_limits_rad"]
    assert list(limits) == list(ARM_JOINTS)
    lower, upper = np.array(list(limits.values())).T
    assert (lower >= human.lower).all() and (upper <= human.upper).all()
    np.testing.assert_allclose(lower, human.lower, atol=1e-6)
    np.testing.assert_allclose(upper, human.upper, atol=1e-6)


def test_joint_limits_hold_in_every_file(human):
    for entry in load_manifest():
        times, angles = read_recording(DATA_DIR / entry.file)
        assert human.limit_violations(angles, times) == [], entry.file


def test_clean_motions_start_in_psi_hold_at_the_end_and_keep_limits(regenerated, human):
    _, made = regenerated
    for demos in made.values():
        for demo in demos:
            np.testing.assert_array_equal(demo.angles[0], PSI_POSE)
            assert demo.torso_pitch[0] == 0.0
            assert human.limit_violations(demo.angles, demo.times) == []
            hold = demo.times >= demo.instants["lift_end"]
            assert demo.times[-1] - demo.instants["lift_end"] >= 0.5
            assert np.ptp(demo.angles[hold], axis=0).max() < 1e-12
            keys = ("approach", "contact", "squeeze", "lift_end", "end")
            order = [demo.instants[k] for k in keys]
            assert order == sorted(order) and order[-1] == pytest.approx(demo.times[-1])


def test_recordings_start_near_psi():
    # Noise of 2 deg (white) on top of the Psi pose: within 5 sigma of it.
    for entry in load_manifest():
        _, angles = read_recording(DATA_DIR / entry.file)
        assert np.abs(angles[0] - PSI_POSE).max() < 5 * dem.WHITE_NOISE, entry.file


def test_durations_box_motions_3_to_5_s_high_box_shorter(regenerated):
    _, made = regenerated
    length = {p: [d.times[-1] for d in demos] for p, demos in made.items()}
    for p in ("small_box", "big_box", "low_box"):
        assert all(3.0 <= t <= 5.0 for t in length[p]), p
    assert max(length["high_box"]) < min(length["low_box"])


def test_big_box_arms_open_before_closing(regenerated, human):
    _, made = regenerated
    for demo in made["big_box"]:
        separation = np.ptp(dem.palm_positions(demo, human)[:, :, 1], axis=1)
        contact = dem.frame_of(demo, "contact")
        assert separation[:contact].max() > separation[contact] + 0.2
    for demo in made["small_box"]:
        separation = np.ptp(dem.palm_positions(demo, human)[:, :, 1], axis=1)
        contact = dem.frame_of(demo, "contact")
        # Straight to the box: never wider than the pre-grasp gap of 5 cm a side.
        reach = slice(dem.frame_of(demo, "contact") // 2, contact)
        assert separation[reach].max() < separation[contact] + 0.1 + 2 * dem.VIA_JITTER


def test_repetitions_differ_and_are_seeded(human):
    a = dem.demonstrate("high_box", 1, human)
    b = dem.demonstrate("high_box", 1, human)
    c = dem.demonstrate("high_box", 2, human)
    np.testing.assert_array_equal(a.angles, b.angles)
    assert a.angles.shape != c.angles.shape or not np.allclose(a.angles, c.angles)
    assert not np.allclose(a.box_centre, c.box_centre)


def test_noise_model_magnitudes():
    rng = np.random.default_rng(0)
    noise = dem.kinect_noise((20000, 8), rng)
    white = np.diff(noise, axis=0).std() / np.sqrt(2)  # differencing removes the drift
    assert white == pytest.approx(np.hypot(dem.WHITE_NOISE, dem.DRIFT_STEP / np.sqrt(2)),
                                  rel=0.02)


def test_generator_raises_when_a_palm_misses_its_face(human):
    demo = dem.demonstrate("high_box", 1, human)
    demo.box_centre = demo.box_centre + [0.0, 0.05, 0.0]
    with pytest.raises(RuntimeError, match="off the box faces"):
        dem.check_contacts(demo, human)


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="'medium_box'"):
        dem.demonstrate("medium_box", 1)
    with pytest.raises(ValueError, match="repetition"):
        dem.demonstrate("small_box", 6)


def test_book_figures_are_built():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from robot import drawing

    fig = drawing.key_frames("high_box")
    assert len(fig.axes) == len(drawing.KEY_INSTANTS)
    fig = drawing.joint_trajectories()
    assert [len(ax.lines) for ax in fig.axes] == [5 * 4 + 5] * 2  # 4 joints + contact line
    fig = drawing.filter_effect()
    assert len(fig.axes[0].lines) == 5  # clean, raw and three filtered copies
    plt.close("all")


def test_via_path_passes_the_knots_at_rest():
    knots = np.array([[0.0, 1.0], [1.0, -1.0], [3.0, -1.0]])
    path = dem.via_path(knots, [10, 4])
    assert path.shape == (15, 2)
    np.testing.assert_array_equal(path[[0, 10, 14]], knots)
    velocity = np.diff(path[:11, 0])
    assert (velocity > 0).all()
    np.testing.assert_allclose(velocity, velocity[::-1], atol=1e-12)  # symmetric bell
    np.testing.assert_allclose(path[10:, 1], -1.0)
    np.testing.assert_allclose(dem.minimum_jerk(np.array([0.0, 0.5, 1.0])), [0.0, 0.5, 1.0])


def test_peak_angles_are_the_clean_motions_maxima(regenerated, human):
    _, made = regenerated
    peaks = dem.peak_angles("high_box", ("l_elbow", "r_elbow"), human)
    expected = [d.angles[:, [3, 7]].max() for d in made["high_box"]]
    np.testing.assert_array_equal(peaks, expected)
    assert (peaks < human.upper[3]).all()


@pytest.mark.parametrize("primitive", ["medium_box", None, 1])
def test_an_unknown_primitive_is_named_with_the_known_ones(primitive):
    with pytest.raises(ValueError, match=rf"unknown primitive {primitive!r}; expected one of "
                                         r"\('small_box', 'big_box', 'low_box', 'high_box'\)"):
        dem.demonstrate(primitive, 1)


@pytest.mark.parametrize("repetition", [0, 6, -1, 2.5, "2", True, np.nan, None])
def test_a_repetition_that_is_not_1_to_5_is_named(repetition):
    with pytest.raises(ValueError, match=rf"repetition must be an integer in 1\.\.5; got "
                                         rf"{re.escape(repr(repetition))}$"):
        dem.demonstrate("small_box", repetition)
    with pytest.raises(ValueError, match="repetition must be an integer"):
        dem.repetition_seed("small_box", repetition)


@pytest.mark.parametrize("module", [dem, wb], ids=["demonstrator", "whole_body"])
@pytest.mark.parametrize("under", ["", "new"], ids=["a file", "under a file"])
def test_an_out_folder_that_cannot_be_written_is_a_usage_error(tmp_path, capsys, module, under):
    taken = tmp_path / "taken"
    taken.write_text("x")
    out = taken / under if under else taken
    with pytest.raises(SystemExit) as exit:
        module.main(["--out", str(out)])
    assert exit.value.code == 2
    err = capsys.readouterr().err.splitlines()[-1]
    assert err.endswith(f"output folder {out} " + (
        f"cannot be created: {taken} is not a folder" if under else "exists and is not a folder"))
    with pytest.raises(ValueError, match=f"output folder {re.escape(str(out))}"):
        module.generate(out)


@pytest.mark.parametrize("failure", ["interrupt", "write"])
@pytest.mark.parametrize("module", [dem, wb], ids=["demonstrator", "whole_body"])
def test_a_failed_generation_leaves_the_previous_files_byte_for_byte(tmp_path, monkeypatch,
                                                                     module, failure):
    if module is dem:  # a small set: two repetitions of one primitive
        monkeypatch.setattr(dem, "PRIMITIVES", dem.PRIMITIVES[:1])
        monkeypatch.setattr(dem, "N_REPETITIONS", 2)
    out = tmp_path / "data"
    out.mkdir()
    previous = {"manifest.csv": b"file\nold.csv\n", "old.csv": b"time\n0\n", "scenes.json": b"{}"}
    for name, data in previous.items():
        (out / name).write_bytes(data)
    calls = []
    if failure == "interrupt":  # Ctrl-C while the second repetition is recorded
        record = module.record

        def interrupted(*args):
            calls.append(1)
            if len(calls) == 2:
                raise KeyboardInterrupt
            return record(*args)

        monkeypatch.setattr(module, "record", interrupted)
    else:  # the third file's write fails, after two have been written
        text = module.recording_text

        def unwritable(*args):
            calls.append(1)
            return text(*args) + ("\udc80" if len(calls) == 3 else "")

        monkeypatch.setattr(module, "recording_text", unwritable)
    with pytest.raises(KeyboardInterrupt if failure == "interrupt" else UnicodeEncodeError):
        module.generate(out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == previous
