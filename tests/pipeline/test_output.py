"""Results written whole or not at all: one CSV, and a set of files."""

import os
import shutil
import subprocess

import pytest

from replication.pipeline.output import check_out_dir, csv_writer, write_csv, write_results
from robot import files


class Unprintable:
    def __str__(self):
        raise RuntimeError("cannot format this value")


def test_a_csv_that_fails_midway_leaves_the_previous_file_and_no_temporary(tmp_path):
    path = write_csv(tmp_path / "t.csv", [{"a": 1, "b": 2}])
    before = path.read_bytes()
    rows = [{"a": k, "b": k} for k in range(1000)] + [{"a": Unprintable(), "b": 0}]
    with pytest.raises(RuntimeError, match="cannot format"):
        write_csv(path, rows)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]


def test_a_csv_round_trips_its_rows(tmp_path):
    path = write_csv(tmp_path / "sub" / "t.csv", [{"x": 0.5, "y": "a"}, {"x": 2, "y": "b"}])
    assert path.read_text() == "x,y\n0.5,a\n2,b\n"


def test_a_set_with_one_failing_file_writes_none_of_it(tmp_path):
    out = tmp_path / "results"
    write_results(out, {"one.csv": csv_writer([{"v": 1}]), "two.csv": csv_writer([{"v": 2}])})
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(RuntimeError, match="cannot format"):
        write_results(out, {"one.csv": csv_writer([{"v": 10}]),
                            "two.csv": csv_writer([{"v": Unprintable()}])})
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["results"]


@pytest.fixture
def immutable(monkeypatch):
    """make(path): ``path`` cannot be renamed or removed: ``chattr +i`` where this process may
    set it (root on ext4, say; undone after the test), else a rename refused as for one."""
    made = []

    def make(path):
        if shutil.which("chattr") and subprocess.run(
                ["chattr", "+i", str(path)], capture_output=True).returncode == 0:
            made.append(path)
            return
        rename = os.rename

        def refuse(source, target, *args, **kwargs):
            if os.fspath(source) == os.fspath(path):
                raise PermissionError(1, "Operation not permitted")
            return rename(source, target, *args, **kwargs)

        monkeypatch.setattr(os, "rename", refuse)

    yield make
    for path in made:
        subprocess.run(["chattr", "-i", str(path)], check=True)


def test_a_set_with_an_immutable_file_in_the_middle_replaces_none(tmp_path, immutable):
    out = tmp_path / "results"
    old = {f"table{k}.csv": csv_writer([{"v": k}]) for k in (1, 2, 3, 4)}
    write_results(out, old)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    immutable(out / "table3.csv")
    with pytest.raises(PermissionError, match=r"cannot replace .*table3\.csv: .*no file of the "
                                              r"set was replaced"):
        write_results(out, {f"table{k}.csv": csv_writer([{"v": 10 * k}]) for k in (1, 2, 3, 4)})
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["results"]


def test_a_dataset_with_an_immutable_file_in_the_middle_replaces_none(tmp_path, immutable):
    texts = {f"rec{k}.csv": f"time\n{k}\n" for k in range(5)} | {"manifest.csv": "name\n"}
    files.write_files(tmp_path, texts)
    immutable(tmp_path / "rec2.csv")
    with pytest.raises(PermissionError, match=r"cannot replace .*rec2\.csv"):
        files.write_files(tmp_path, {name: text + "new\n" for name, text in texts.items()})
    assert {p.name: p.read_text() for p in tmp_path.iterdir()} == texts


def test_a_target_that_is_a_folder_is_refused_before_anything_moves(tmp_path):
    out = tmp_path / "results"
    write_results(out, {"a.csv": csv_writer([{"v": 1}])})
    (out / "b.csv").mkdir()
    with pytest.raises(IsADirectoryError, match=r"b\.csv is a folder"):
        write_results(out, {"a.csv": csv_writer([{"v": 2}]), "b.csv": csv_writer([{"v": 2}])})
    assert (out / "a.csv").read_text() == "v\n1\n"


@pytest.mark.parametrize("empty", ["", "  "])
def test_an_empty_folder_name_is_refused(empty, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match=r"results folder .* is empty; name a folder"):
        check_out_dir(empty)
    with pytest.raises(ValueError, match=r"output folder .* is empty; name a folder"):
        files.check_out_dir(empty)
    assert list(tmp_path.iterdir()) == []


def test_the_litter_of_interrupted_writes_is_removed_at_the_next(tmp_path):
    gone = _dead_pid()
    out = tmp_path / "results"
    (tmp_path / f".results.new-{gone}-abc123").mkdir(parents=True)
    (tmp_path / f".results.new-{gone}-abc123" / "table1.csv").write_text("half")
    live = tmp_path / f".results.new-{os.getppid()}-def456"  # a writer still running: kept
    live.mkdir()
    write_results(out, {"a.csv": csv_writer([{"v": 1}])})
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["results", live.name])

    data = tmp_path / "data"
    data.mkdir()
    (data / f".walk_1.csv.{gone}.tmp").write_text("half")
    (data / "notes.tmp").write_text("mine")
    files.write_files(data, {"walk_1.csv": "time\n"})
    assert sorted(p.name for p in data.iterdir()) == ["notes.tmp", "walk_1.csv"]


def _dead_pid():
    """The id of a process that has exited (and been reaped)."""
    child = subprocess.Popen(["true"])
    child.wait()
    return child.pid
