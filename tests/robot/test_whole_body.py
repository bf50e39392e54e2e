"""The synthetic whole-body performer: reproducible, within the iCub's limits, bad files named."""

import re
from pathlib import Path

import numpy as np
import pytest

from robot import whole_body as wb


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole_body")
    wb.generate(out)
    return out


@pytest.fixture(scope="module")
def limits():
    return wb.joint_limits()


def test_committed_files_equal_what_the_generator_makes(regenerated):
    committed = sorted(p.name for p in wb.DATA_DIR.iterdir() if p.suffix == ".csv")
    assert sorted(p.name for p in regenerated.iterdir()) == committed
    for name in committed:
        assert (regenerated / name).read_bytes() == (wb.DATA_DIR / name).read_bytes(), name


def test_manifest_and_files(limits):
    rows = wb.load_manifest()
    assert len(rows) == len(wb.ALL_BEHAVIOURS) * wb.N_REPETITIONS
    assert len({r["seed"] for r in rows}) == len(rows)
    assert {r["behaviour"] for r in rows if r["role"] == "known"} == set(wb.KNOWN)
    data = wb.load_all()
    for behaviour, sequences in data.items():
        lengths = [len(s) for s in sequences]
        # About 2 s at 50 Hz: nominal duration x U(0.85, 1.15) x U(0.9, 1.1) per segment.
        nominal = wb.key_poses(behaviour)[1].sum() * wb.SAMPLE_RATE_HZ
        assert 0.85 * 0.9 * nominal - 1 <= min(lengths)
        assert max(lengths) <= 1.15 * 1.1 * nominal + 2
        assert 1.4 <= nominal / wb.SAMPLE_RATE_HZ <= 2.6, behaviour
        for s in sequences:
            assert s.shape[1] == 20
            assert (s >= limits[0]).all() and (s <= limits[1]).all()
        # repetitions differ (variation), but not by more than the behaviour's own range
        assert not np.allclose(sequences[0][:50], sequences[1][:50], atol=np.deg2rad(1))


def test_joint_layout_and_knee_sign():
    assert len(wb.WHOLE_BODY_JOINTS) == 20
    assert sum(j.startswith(("l_shoulder", "l_elbow")) for j in wb.WHOLE_BODY_JOINTS) == 4
    assert sum(j[2:] in wb.LEG for j in wb.WHOLE_BODY_JOINTS if j[0] == "r") == 6
    step = wb.load_behaviour("step")[0]
    knee = step[:, wb.WHOLE_BODY_JOINTS.index("l_knee")]
    # negative knee = flexion; stepping lifts the knee far beyond the 40 deg of Sec. 5.3
    assert np.rad2deg(knee.min()) < -75 and np.rad2deg(knee.max()) < 4.0


def test_noise_is_what_the_readme_says():
    performance = wb.perform("walk", 3)
    recorded = wb.load_behaviour("walk")[2]
    residual = np.rad2deg(np.diff(recorded - performance.angles, axis=0))
    # white noise of 1 deg: frame-to-frame differences have std sqrt(2) deg (+ the walk)
    assert residual.std() == pytest.approx(np.sqrt(2 * 1.0 + 0.05**2), rel=0.1)


def _write(path, header, rows):
    lines = [",".join(header)] + [",".join(f"{v:.6f}" for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")


def test_bad_recordings_are_named(tmp_path, limits):
    times, angles = wb.read_recording(wb.DATA_DIR / "swing_rep01.csv")
    header = ("time",) + wb.WHOLE_BODY_JOINTS
    good = np.column_stack([times, angles])
    bad = tmp_path / "bad.csv"
    _write(bad, header[:-2], good[:, :-2])
    with pytest.raises(wb.RecordingError, match="header has 18 joint columns"):
        wb.read_recording(bad)
    degrees = good.copy()
    degrees[:, 1:] = np.rad2deg(degrees[:, 1:])
    _write(bad, header, degrees)
    with pytest.raises(wb.RecordingError, match="looks like degrees"):
        wb.read_recording(bad)
    nan = good.copy()
    nan[7, 4] = np.nan
    _write(bad, header, nan)
    with pytest.raises(wb.RecordingError, match="'l_elbow', line 9: 'nan' is not finite"):
        wb.read_recording(bad)
    _write(bad, header, good[:40])
    with pytest.raises(wb.RecordingError, match="40 frames, the manifest lists 106"):
        wb.read_recording(bad, frames=106)
    text = (wb.DATA_DIR / "swing_rep01.csv").read_text()
    bad.write_text(text[: len(text) // 2])  # cut mid-line
    with pytest.raises(wb.RecordingError, match="fields, expected 21"):
        wb.read_recording(bad)
    with pytest.raises(ValueError, match="unknown behaviour 'jump'"):
        wb.load_behaviour("jump")
    with pytest.raises(ValueError, match="repetition must be an integer in 1..10; got 11"):
        wb.perform("walk", 11)


def test_skeleton_stands_on_the_floor_and_key_frames_figure():
    import matplotlib

    matplotlib.use("Agg")
    body = wb.load_performer()
    rest = wb.rest_pose()
    upright = wb.skeleton(body, rest)
    assert upright[..., 2].min() == pytest.approx(0.0, abs=1e-12)
    assert 1.4 < upright[..., 2].max() < 1.6  # the neck joint of a 1.75 m person standing
    crawling = wb.skeleton(body, wb.key_poses("crawl")[0][0], np.deg2rad(90))
    assert crawling[..., 2].max() < 0.9  # on hands and knees
    fig = wb.key_frames_figure(("swing", "crawl"), n_keys=3, body=body)
    assert len(fig.axes) == 6
    assert fig.axes[0].get_title().startswith("swing, t = ")


def test_a_recording_of_one_frame_is_named(tmp_path):
    times, angles = wb.read_recording(wb.DATA_DIR / "swing_rep01.csv")
    bad = tmp_path / "bad.csv"
    _write(bad, ("time",) + wb.WHOLE_BODY_JOINTS, np.column_stack([times, angles])[:1])
    with pytest.raises(wb.RecordingError, match=r"bad\.csv: 1 frame\(s\); a recording needs"):
        wb.read_recording(bad)


@pytest.mark.parametrize("repetition", [True, 2.5, "1", 0])
def test_a_repetition_that_is_not_1_to_10_is_named(repetition):
    with pytest.raises(ValueError, match=rf"in 1\.\.10; got {repetition!r}$"):
        wb.perform("walk", repetition)


@pytest.fixture
def data_copy(tmp_path):
    import shutil

    return Path(shutil.copytree(wb.DATA_DIR, tmp_path / "whole_body"))


def _edit_manifest(folder, edit):
    path = folder / wb.MANIFEST
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(edit(lines)))


@pytest.mark.parametrize("edit, message", [
    (lambda lines: lines + [lines[5]], r"line 82: 'swing_rep05\.csv' is listed twice \(first on "
                                       r"line 6\)"),
    (lambda lines: lines[:5] + lines[6:],
     r"'swing' has repetitions \[1, 2, 3, 4, 6, .*missing \[5\]"),
    (lambda lines: [lines[0], lines[1].replace("swing_rep01", "../whole_body/swing_rep01"),
                    *lines[2:]], r"line 2: '\.\./whole_body/swing_rep01\.csv' \(known\) is listed"),
    (lambda lines: [lines[0], lines[1].replace(",106,", ",abc,"), *lines[2:]],
     r"line 2: frames 'abc' is not an integer >= 2"),
    (lambda lines: [lines[0], lines[1].rsplit(",", 2)[0] + "\n", *lines[2:]],
     r"line 2: 5 fields, expected 7"),
    (lambda lines: [lines[0], lines[1].replace("swing,known", "swim,known"), *lines[2:]],
     r"line 2: unknown behaviour 'swim'"),
])
def test_a_manifest_that_does_not_list_the_recordings_is_named(data_copy, edit, message):
    _edit_manifest(data_copy, edit)
    with pytest.raises(wb.RecordingError, match=rf"{re.escape(str(data_copy))}.*{message}"):
        wb.load_behaviour("swing", data_copy)


def test_a_recording_the_manifest_does_not_list_is_named(data_copy):
    (data_copy / "swing_rep11.csv").write_bytes((data_copy / "swing_rep10.csv").read_bytes())
    with pytest.raises(wb.RecordingError, match=r"without a manifest entry: \['swing_rep11"):
        wb.load_behaviour("walk", data_copy)


@pytest.mark.parametrize("name", [wb.MANIFEST, "swing_rep03.csv"])
def test_a_file_that_is_not_utf8_is_named(data_copy, name):
    path = data_copy / name
    path.write_bytes(path.read_bytes().replace(b"swing" if name == wb.MANIFEST else b"0.",
                                               b"sw\xffng", 1))
    with pytest.raises(wb.RecordingError, match=rf"{re.escape(str(path))}: not UTF-8 text"):
        wb.load_behaviour("swing", data_copy)


@pytest.mark.parametrize("behaviour", sorted(wb.SIDES))
def test_left_and_right_exchanged_under_a_correct_header_are_named(data_copy, behaviour):
    path = data_copy / wb.file_name(behaviour, 7)
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    swap = [0] + [header.index(("r" if n[0] == "l" else "l") + n[1:]) for n in header[1:]]
    mirrored = [lines[0]] + [",".join(np.array(line.split(","))[swap]) for line in lines[1:]]
    path.write_text("\n".join(mirrored) + "\n")
    with pytest.raises(wb.RecordingError, match=rf"{re.escape(str(path))}: {behaviour} is .* "
                                                r"left and right columns exchanged"):
        wb.load_behaviour(behaviour, data_copy)


def test_the_committed_recordings_pass_the_side_check():
    for behaviour in wb.SIDES:
        for r, angles in enumerate(wb.load_behaviour(behaviour), start=1):
            wb.check_sides(behaviour, angles, f"{behaviour} {r}")  # raises if exchanged
