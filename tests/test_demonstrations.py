"""The body-agnostic loader of the demonstrations and its errors on bad files."""

import shutil

import numpy as np
import pytest

from mimesis.demonstrations import (
    DATA_DIR,
    JOINT_NAMES,
    PRIMITIVES,
    DemonstrationError,
    load_manifest,
    load_primitive,
    load_scenes,
    read_recording,
)

HEADER = "time," + ",".join(JOINT_NAMES)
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


@pytest.mark.parametrize("primitive", PRIMITIVES)
def test_load_primitive_gives_15_sequences_in_5_groups(primitive):
    d = load_primitive(primitive)
    assert len(d.sequences) == len(d.times) == len(d.files) == len(d.cutoffs_hz) == 15
    np.testing.assert_array_equal(d.groups, np.repeat(np.arange(1, 6), 3))
    assert d.cutoffs_hz == (1.0, 5.0, 10.0) * 5
    assert d.joint_names == JOINT_NAMES
    for seq, t, group, path in zip(d.sequences, d.times, d.groups, d.files, strict=True):
        assert seq.shape == (len(t), 8) and seq.dtype == float
        assert f"_rep{group}_" in path.name and primitive in path.name
    # The three filtered copies of one repetition share the time axis.
    for k in range(0, 15, 3):
        assert len({len(t) for t in d.times[k:k + 3]}) == 1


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


def test_round_trip_of_a_written_recording(tmp_path):
    path = _write(tmp_path, [HEADER, ROW, "0.033333," + ",".join(["-0.5"] * 8)])
    times, angles, names = read_recording(path)
    np.testing.assert_array_equal(times, [0.0, 0.033333])
    np.testing.assert_array_equal(angles[1], np.full(8, -0.5))
    assert names == JOINT_NAMES


@pytest.mark.parametrize("cell", ["nan", "inf", "abc", ""])
def test_rejects_non_numbers_naming_file_and_column(tmp_path, cell):
    bad = ROW.split(",")
    bad[3] = cell
    path = _write(tmp_path, [HEADER, ROW.replace("0.000000", "-0.1", 1), ",".join(bad)])
    with pytest.raises(DemonstrationError, match=rf"rec\.csv.*'{JOINT_NAMES[2]}'"):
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
    with pytest.raises(DemonstrationError, match=r"line 4 \(file 'small_box_rep1_lp05hz.csv'\)"):
        load_manifest(data_copy)
