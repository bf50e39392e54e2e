"""Results written whole or not at all: one CSV, and a set of files."""

import pytest

from replication.output import csv_writer, write_csv, write_results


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
