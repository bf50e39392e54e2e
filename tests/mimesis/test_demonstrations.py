"""The demonstrations loader: the committed set loads; every bad file is named with its cause."""

import json
import re
import shutil
from functools import partial

import numpy as np
import pytest

from mimesis import demonstrations as loader
from mimesis.demonstrations import DemonstrationError, check_recording
from robot.demonstrations import (
    DATA_DIR,
    PRIMITIVES,
    load_manifest,
    load_primitive,
    load_scenes,
    read_recording,
)
from robot.kinematics import ARM_JOINTS

HEADER = "time," + ",".join(ARM_JOINTS)
ROW = "0.000000," + ",".join(["0.100000"] * 8)


def _write(tmp_path, lines, name="rec.csv"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def data_copy(tmp_path):
    out = tmp_path / "demonstrations"
    shutil.copytree(DATA_DIR, out)
    return out


def _edit_lines(path, edit):
    lines = path.read_text().splitlines()
    path.write_text("\n".join(edit(lines)) + "\n")


def _edit_angles(path, edit):
    """Rewrite a recording's angle columns as ``edit(angles)``, keeping its header and times."""
    times, angles = read_recording(path)
    angles = edit(angles)
    lines = [HEADER] + [f"{t:.6f}," + ",".join(f"{a:.6f}" for a in row)
                        for t, row in zip(times, angles, strict=True)]
    path.write_text("\n".join(lines) + "\n")


def _manifest_row(data_copy, file, edit):
    def apply(lines):
        return [edit(line) if line.startswith(file + ",") else line for line in lines]
    _edit_lines(data_copy / "manifest.csv", apply)


@pytest.mark.parametrize("primitive", PRIMITIVES)
def test_load_primitive_gives_15_sequences_in_5_groups(primitive):
    d = load_primitive(primitive)
    assert len(d.sequences) == len(d.times) == len(d.files) == len(d.cutoffs_hz) == 15
    np.testing.assert_array_equal(d.groups, np.repeat(np.arange(1, 6), 3))
    assert d.cutoffs_hz == (1.0, 5.0, 10.0) * 5
    assert d.joint_names == ARM_JOINTS
    for seq, t, group, path in zip(d.sequences, d.times, d.groups, d.files, strict=True):
        assert seq.shape == (len(t), 8) and seq.dtype == float
        assert f"_rep{group}_" in path.name and path.name.startswith(primitive)
    # The three filtered copies of one repetition share the time axis.
    for k in range(0, 15, 3):
        assert len({len(t) for t in d.times[k:k + 3]}) == 1


def test_frame_counts_are_the_scene_durations():
    scenes = load_scenes()
    for primitive in PRIMITIVES:
        d = load_primitive(primitive)
        reps = {r["repetition"]: r for r in scenes["primitives"][primitive]["repetitions"]}
        for t, group in zip(d.times, d.groups, strict=True):
            assert len(t) == round(reps[group]["duration_s"] * 30) + 1
            assert t[-1] == pytest.approx(reps[group]["duration_s"], abs=1e-6)


def test_include_raw_adds_the_unfiltered_recordings():
    d = load_primitive("low_box", include_raw=True)
    assert len(d.sequences) == 20
    assert d.cutoffs_hz[:4] == (None, 1.0, 5.0, 10.0)


def test_sequences_fit_the_hmm_api():
    from mimesis import LeftToRightHMM

    d = load_primitive("high_box")
    model = LeftToRightHMM(n_states=4, random_state=0, n_iter=5).fit(d.sequences)
    assert np.isfinite(model.score(d.sequences[0]))


def test_scenes_cover_every_primitive():
    scenes = load_scenes()
    assert set(scenes["primitives"]) == set(PRIMITIVES)
    for scene in scenes["primitives"].values():
        assert len(scene["repetitions"]) == 5
        assert set(scene["repetitions"][0]["instants_s"]) == {
            "approach", "contact", "squeeze", "lift_start", "lift_end", "end"}


def test_the_generic_loader_takes_any_joint_names(tmp_path):
    names = ("a", "b")
    path = _write(tmp_path, ["time,a,b", "0,0.5,-0.5", "0.5,0.25,0"])
    times, angles = loader.read_recording(path, names)
    np.testing.assert_array_equal(times, [0.0, 0.5])
    np.testing.assert_array_equal(angles, [[0.5, -0.5], [0.25, 0.0]])
    check_recording(path, times, angles, names, np.array([0.0, -1.0]), np.array([1.0, 0.0]),
                    0.5, 2.0)
    with pytest.raises(DemonstrationError, match=r"rec\.csv: column 'b', line 2: -0\.5"):
        check_recording(path, times, angles, names, np.array([0.0, 0.0]),
                        np.array([1.0, 1.0]), 0.5, 2.0)


def test_round_trip_of_a_written_recording(tmp_path):
    path = _write(tmp_path, [HEADER, ROW, "0.033333," + ",".join(["-0.5"] * 8)])
    times, angles = read_recording(path)
    np.testing.assert_array_equal(times, [0.0, 0.033333])
    np.testing.assert_array_equal(angles[1], np.full(8, -0.5))


@pytest.mark.parametrize("cell", ["nan", "inf", "abc", ""])
def test_rejects_non_numbers_naming_file_and_column(tmp_path, cell):
    bad = ROW.split(",")
    bad[3] = cell
    path = _write(tmp_path, [HEADER, ROW.replace("0.000000", "-0.1", 1), ",".join(bad)])
    with pytest.raises(DemonstrationError, match=rf"rec\.csv.*'{ARM_JOINTS[2]}'"):
        read_recording(path)


def test_rejects_a_missing_column(tmp_path):
    header = HEADER.replace(",r_elbow", "")
    path = _write(tmp_path, [header, ROW.rsplit(",", 1)[0]])
    with pytest.raises(DemonstrationError, match=r"rec\.csv.*missing column\(s\) \['r_elbow'\]"):
        read_recording(path)


def test_rejects_an_extra_column(tmp_path):
    path = _write(tmp_path, [HEADER + ",l_wrist_pitch", ROW + ",0.0"])
    with pytest.raises(DemonstrationError,
                       match=r"rec\.csv.*unexpected column\(s\) \['l_wrist_pitch'\]"):
        read_recording(path)


def test_rejects_the_wrong_number_of_joints(tmp_path):
    path = _write(tmp_path, [HEADER, ROW + ",0.2"])
    with pytest.raises(DemonstrationError, match=r"rec\.csv: line 2 has 10 fields, expected 9"):
        read_recording(path)
    path = _write(tmp_path, ["time,j1,j2,j3,j4,j5,j6", "0,1,2,3,4,5,6"])
    with pytest.raises(DemonstrationError, match=r"rec\.csv.*6 joint columns instead of 8"):
        read_recording(path)


@pytest.mark.parametrize("second", ["0.000000", "-0.033333"])
def test_rejects_a_non_increasing_time_column(tmp_path, second):
    path = _write(tmp_path, [HEADER, ROW, ROW.replace("0.000000", second, 1)])
    with pytest.raises(DemonstrationError, match=r"rec\.csv: column 'time' does not strictly"):
        read_recording(path)


def test_rejects_an_empty_file_and_a_header_alone(tmp_path):
    with pytest.raises(DemonstrationError, match="rec.csv: empty"):
        read_recording(_write(tmp_path, []))
    with pytest.raises(DemonstrationError, match="rec.csv: no samples"):
        read_recording(_write(tmp_path, [HEADER]))


def test_a_recording_that_is_not_utf8_is_named(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_bytes((HEADER + "\n").encode() + b"0.0,\xff\xfe" + b",0" * 7 + b"\n")
    with pytest.raises(DemonstrationError, match=r"rec\.csv: not UTF-8 text"):
        read_recording(path)


def test_a_manifest_or_scene_file_that_does_not_decode_is_named(data_copy):
    scenes = data_copy / "scenes.json"
    scenes.write_text(scenes.read_text()[:-10])
    with pytest.raises(DemonstrationError, match=r"scenes\.json: not valid JSON"):
        load_primitive("small_box", data_copy)
    scenes.write_bytes(b"\xff\xfe{}")
    with pytest.raises(DemonstrationError, match=r"scenes\.json: not UTF-8"):
        load_scenes(data_copy)
    (data_copy / "manifest.csv").write_bytes(b"file,\xe9\n")
    with pytest.raises(DemonstrationError, match=r"manifest\.csv: not UTF-8"):
        load_manifest(data_copy)


def test_a_recording_cut_at_a_line_end_is_rejected(data_copy):
    # 63 of its 127 frames, cut cleanly after a line: every line still parses.
    path = data_copy / "small_box_rep1_lp05hz.csv"
    _edit_lines(path, lambda lines: lines[:64])
    with pytest.raises(DemonstrationError,
                       match=r"small_box_rep1_lp05hz\.csv: 63 frames ending at 2\.066667 s, "
                             r"but its scene lasts 4\.2 s \(127 frames at 30 Hz\): cut short"):
        load_primitive("small_box", data_copy)


@pytest.mark.parametrize("primitive, file, edit, column", [
    ("big_box", "big_box_rep2_lp10hz.csv", np.rad2deg, r"\w+"),  # a file in degrees
    ("low_box", "low_box_rep3_lp01hz.csv",  # pitch and roll swapped under a correct header
     lambda a: a[:, [1, 0, 2, 3, 4, 5, 6, 7]], "l_shoulder_(pitch|roll)"),
    # the arms mirrored (each side's angles as the other's, abduction then a negative roll):
    # both rolls abduct (>= 0) in every grasp, so the roll's sign catches it. Exchanging the
    # columns alone leaves a bimanual grasp that is left-right symmetric as it was.
    ("small_box", "small_box_rep1_lp05hz.csv",
     lambda a: a[:, [4, 5, 6, 7, 0, 1, 2, 3]] * [1, -1, 1, 1, 1, -1, 1, 1], "[lr]_shoulder_roll"),
])
def test_angles_outside_the_joint_limits_are_rejected(data_copy, primitive, file, edit, column):
    _edit_angles(data_copy / file, edit)
    with pytest.raises(DemonstrationError,
                       match=re.escape(file) + rf": column '{column}', line \d+: .* rad "
                                               r"is outside the joint's limits"):
        load_primitive(primitive, data_copy)


def test_times_off_the_sample_grid_are_rejected(data_copy):
    path = data_copy / "high_box_rep1_lp05hz.csv"

    def shift(lines):
        t, rest = lines[10].split(",", 1)
        lines[10] = f"{float(t) + 0.01:.6f},{rest}"
        return lines
    _edit_lines(path, shift)
    with pytest.raises(DemonstrationError,
                       match=r"high_box_rep1_lp05hz\.csv: line 11 has time 0\.31.*30 Hz grid"):
        load_primitive("high_box", data_copy)


@pytest.mark.parametrize("file, old, new, primitive, message", [
    # A big-box file labelled small_box.
    ("big_box_rep1_lp05hz.csv", ",big_box,", ",small_box,", "small_box",
     r"line \d+: file 'big_box_rep1_lp05hz\.csv' is labelled primitive 'small_box'"),
    ("small_box_rep2_lp01hz.csv", ",2015,", ",2014,", "small_box",
     r"small_box_rep2_lp01hz\.csv has seed 2014 in the manifest, but scenes\.json gives "
     r"'small_box' repetition 2 seed 2015"),
])
def test_a_manifest_row_that_contradicts_its_file_is_rejected(data_copy, file, old, new,
                                                               primitive, message):
    _manifest_row(data_copy, file, lambda line: line.replace(old, new))
    with pytest.raises(DemonstrationError, match=message):
        load_primitive(primitive, data_copy)


def test_another_repetitions_recording_under_a_files_name_is_rejected(data_copy):
    # Right name and manifest row, wrong content: a big-box take copied over a small-box file.
    shutil.copy(data_copy / "big_box_rep1_lp05hz.csv", data_copy / "small_box_rep1_lp05hz.csv")
    with pytest.raises(DemonstrationError,
                       match=r"small_box_rep1_lp05hz\.csv: 131 frames .* lasts 4\.2 s"):
        load_primitive("small_box", data_copy)


def test_a_repetition_missing_from_the_scene_file_is_rejected(data_copy):
    scenes = json.loads((data_copy / "scenes.json").read_text())
    scenes["primitives"]["low_box"]["repetitions"].pop()
    (data_copy / "scenes.json").write_text(json.dumps(scenes))
    with pytest.raises(DemonstrationError, match=r"low_box_rep5_lp01hz\.csv is repetition 5"):
        load_primitive("low_box", data_copy)


def test_a_scene_entry_without_a_duration_is_named(data_copy):
    scenes = json.loads((data_copy / "scenes.json").read_text())
    del scenes["primitives"]["big_box"]["repetitions"][2]["duration_s"]
    (data_copy / "scenes.json").write_text(json.dumps(scenes))
    with pytest.raises(DemonstrationError, match=r"scenes\.json: the entry of 'big_box' lacks "
                                                 r"'duration_s' \(needed to check big_box_rep3"):
        load_primitive("big_box", data_copy)


def test_a_duplicate_manifest_row_is_rejected(data_copy):
    def duplicate(lines):
        return lines + [next(line for line in lines if line.startswith("high_box_rep2_lp05hz"))]
    _edit_lines(data_copy / "manifest.csv", duplicate)
    with pytest.raises(DemonstrationError,
                       match=r"line 82: file 'high_box_rep2_lp05hz\.csv' is listed twice "
                             r"\(first on line \d+\)"):
        load_manifest(data_copy)


def test_two_files_for_one_repetition_and_cut_off_are_rejected(data_copy):
    shutil.copy(data_copy / "high_box_rep2_lp05hz.csv", data_copy / "high_box_rep2_copy.csv")

    def add(lines):
        row = next(line for line in lines if line.startswith("high_box_rep2_lp05hz"))
        return lines + [row.replace("high_box_rep2_lp05hz.csv", "high_box_rep2_copy.csv")]
    _edit_lines(data_copy / "manifest.csv", add)
    with pytest.raises(DemonstrationError,
                       match=r"high_box_rep2_lp05hz\.csv and high_box_rep2_copy\.csv are both "
                             r"repetition 2 of 'high_box' at cut-off 5\.0 Hz"):
        load_primitive("high_box", data_copy)


@pytest.mark.parametrize("path", ["../small_box_rep1_lp05hz.csv", "/etc/small_box_x.csv",
                                  "small_box_sub/rep1.csv", ""])
def test_a_path_outside_the_data_folder_is_rejected(data_copy, path):
    _manifest_row(data_copy, "small_box_rep1_lp05hz.csv",
                  lambda line: line.replace("small_box_rep1_lp05hz.csv", path, 1))
    with pytest.raises(DemonstrationError, match=r"line 4 \(file '.*'\): column 'file' has"):
        load_manifest(data_copy)


def test_a_symlink_out_of_the_data_folder_is_rejected(data_copy, tmp_path):
    target = data_copy / "small_box_rep1_lp05hz.csv"
    outside = tmp_path / "elsewhere.csv"
    shutil.move(target, outside)
    target.symlink_to(outside)
    with pytest.raises(DemonstrationError, match=r"small_box_rep1_lp05hz\.csv resolves to .*"
                                                 r"elsewhere\.csv, outside"):
        load_primitive("small_box", data_copy)


@pytest.mark.parametrize("column, row, value, load", [
    *(("cutoff_hz", ",{},1,2014,", v, load_manifest)
      for v in ["nan", "-5", "0", "inf", "five"]),
    *(("training", ",5,{},2014,", v, partial(load_primitive, "small_box"))
      for v in ["yes", "2", "", "true"]),
])
def test_a_bad_manifest_value_is_named_with_its_line_and_column(data_copy, column, row, value,
                                                                load):
    """A cut-off must be a positive number or empty; training must be 0 or 1."""
    _manifest_row(data_copy, "small_box_rep1_lp05hz.csv",
                  lambda line: line.replace(",5,1,2014,", row.format(value)))
    with pytest.raises(DemonstrationError,
                       match=rf"line 4 \(file 'small_box_rep1_lp05hz\.csv'\): column '{column}' "
                             rf"has '{value}'"):
        load(data_copy)


@pytest.mark.parametrize("names", [None, "a", 5])
def test_joint_names_that_are_not_a_sequence_of_names_are_named(tmp_path, names):
    path = _write(tmp_path, ["time,a", "0,0.5"])
    with pytest.raises(TypeError, match=rf"joint_names must be a sequence of joint names, got "
                                        rf"{names!r}"):
        loader.read_recording(path, names)
    with pytest.raises(TypeError, match="joint_names"):
        loader.load_primitive("small_box", DATA_DIR, names)




def test_missing_joint_limits_are_named(data_copy):
    scenes = json.loads((data_copy / "scenes.json").read_text())
    del scenes["joint_limits_rad"]["r_elbow"]
    (data_copy / "scenes.json").write_text(json.dumps(scenes))
    with pytest.raises(DemonstrationError,
                       match=r"scenes\.json: no joint limits for \['r_elbow'\]"):
        load_primitive("small_box", data_copy)


@pytest.mark.parametrize("limits", [[-1.0, 0.0, 1.0], "wide", [0.0, None]])
def test_malformed_joint_limits_are_named(data_copy, limits):
    scenes = json.loads((data_copy / "scenes.json").read_text())
    scenes["joint_limits_rad"]["r_elbow"] = limits
    (data_copy / "scenes.json").write_text(json.dumps(scenes))
    with pytest.raises(DemonstrationError,
                       match=r"scenes\.json: joint 'r_elbow' has limits .*, expected \[lower, "):
        load_primitive("small_box", data_copy)


def test_a_recording_without_manifest_entry_is_named(data_copy):
    shutil.copy(data_copy / "small_box_rep1_raw.csv", data_copy / "stray_take.csv")
    with pytest.raises(DemonstrationError, match=r"without a manifest entry: \['stray_take.csv'\]"):
        load_manifest(data_copy)


def test_a_missing_recording_names_the_path_and_the_command(data_copy):
    (data_copy / "big_box_rep3_lp05hz.csv").unlink()
    with pytest.raises(FileNotFoundError,
                       match=r"big_box_rep3_lp05hz\.csv.*python -m robot\.demonstrator"):
        load_primitive("big_box", data_copy)


def test_a_bad_file_in_the_data_is_named_by_the_loader(data_copy):
    path = data_copy / "small_box_rep2_lp10hz.csv"
    lines = path.read_text().splitlines()
    lines[5] = lines[5].replace(lines[5].split(",")[4], "nan")
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(DemonstrationError, match=r"small_box_rep2_lp10hz\.csv: column 'l_elbow'"):
        load_primitive("small_box", data_copy)


def test_missing_data_dir_and_manifest_name_the_command(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"nowhere.*python -m robot\.demonstrator"):
        load_primitive("small_box", tmp_path / "nowhere")
    with pytest.raises(FileNotFoundError, match=r"manifest\.csv.*python -m robot\.demonstrator"):
        load_manifest(tmp_path)


def test_unknown_primitive_is_named():
    with pytest.raises(ValueError, match="'tiny_box'"):
        load_primitive("tiny_box")


def test_a_malformed_manifest_row_names_the_file(data_copy):
    manifest = data_copy / "manifest.csv"
    lines = manifest.read_text().splitlines()
    lines[3] = lines[3].replace(",2014,", ",,")
    manifest.write_text("\n".join(lines) + "\n")
    with pytest.raises(DemonstrationError,
                       match=r"line 4 \(file 'small_box_rep1_lp05hz.csv'\): column 'seed' has ''"):
        load_manifest(data_copy)


def test_a_recording_in_degrees_is_named_with_file_joint_and_value(tmp_path):
    from robot.human import PSI_POSE

    rows = [f"{k / 30:.6f}," + ",".join(f"{a:.6f}" for a in np.rad2deg(PSI_POSE)) for k in range(3)]
    with pytest.raises(DemonstrationError, match=r"rec\.csv: l_shoulder_pitch = -95\.0 rad at "
                                                 r"frame 0 .*looks like degrees"):
        read_recording(_write(tmp_path, [HEADER] + rows))


def test_a_recording_of_one_frame_is_named(tmp_path):
    with pytest.raises(DemonstrationError,
                       match=r"rec\.csv: 1 frame\(s\); a recording needs at least 2"):
        read_recording(_write(tmp_path, [HEADER, ROW]))
