"""The transcribed paper tables: known values, the paper's oddities, validation."""

import shutil

import numpy as np
import pytest

from replication.huang.paper import PAPER_TABLES, paper_effect, paper_table, read_paper_tables


def test_table_one_as_printed():
    table = paper_table(1)
    assert table.name == "Table I"
    assert (table.role, table.quantity, table.labels) == ("training", "box_size", ("small", "big"))
    np.testing.assert_array_equal(table.coefficients[:, 0], [0, 0.2, 0.5, 0.8, 1])
    np.testing.assert_array_equal(table.values_cm, [43, 39, 35, 28, 25])


def test_height_tables_print_high_before_low():
    assert paper_table(3).labels == paper_table(4).labels == ("high", "low")
    np.testing.assert_array_equal(paper_table(3).values_cm, [49, 53, 58, 62, 64])
    np.testing.assert_array_equal(paper_table(4).values_cm, [50, 55, 60, 63])
    assert paper_table(4).role == "testing"


def test_only_table_two_rows_30_and_40_cm_do_not_sum_to_one():
    tables = read_paper_tables()
    for number, table in tables.items():
        off = ~np.isclose(table.coefficient_sums(), 1.0)
        expected = np.isin(table.values_cm, [30, 40]) if number == 2 else np.zeros_like(off)
        np.testing.assert_array_equal(off, expected)
    np.testing.assert_allclose(tables[2].coefficient_sums()[[1, 3]], [0.99, 0.90])


def test_unknown_table_number_is_named():
    with pytest.raises(ValueError, match="not 5"):
        paper_table(5)


def test_missing_file_is_named(tmp_path):
    missing = tmp_path / "nowhere.csv"
    with pytest.raises(FileNotFoundError, match="nowhere.csv"):
        read_paper_tables(missing)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("I,training,box_size,small,big,0.2,0.8,39", "V,training,box_size,small,big,0.2,0.8,39",
         "unknown table 'V'"),
        ("I,training,box_size,small,big,0.2,0.8,39", "I,testing,box_size,small,big,0.2,0.8,39",
         "role 'training', not 'testing'"),
        ("I,training,box_size,small,big,0.2,0.8,39", "I,training,box_size,small,big,1.2,0.8,39",
         "coefficient_first 1.2 is outside"),
        ("I,training,box_size,small,big,0.2,0.8,39", "I,training,box_size,small,big,0.2,0.8,-39",
         "value_cm -39.0 must be positive"),
        ("I,training,box_size,small,big,0.2,0.8,39", "I,training,box_size,small,big,0.2,x,39",
         "coefficient_second 'x' is not a number"),
        ("I,training,box_size,small,big,0.2,0.8,39", "I,training,box_size,big,small,0.2,0.8,39",
         "Table I mixes labels"),
        ("table,role", "Table,role", "header"),
    ],
)
def test_bad_rows_are_named(tmp_path, old, new, message):
    bad = tmp_path / "tables.csv"
    text = PAPER_TABLES.read_text()
    assert old in text
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(ValueError, match=message):
        read_paper_tables(bad)


def test_round_trip_of_a_copy(tmp_path):
    copy = tmp_path / "copy.csv"
    shutil.copy(PAPER_TABLES, copy)
    for number, table in read_paper_tables(copy).items():
        np.testing.assert_array_equal(table.values_cm, paper_table(number).values_cm)


def test_paper_effect_is_the_least_squares_line_of_a_training_table():
    for number in (1, 3):
        table = paper_table(number)
        slope, intercept = np.polyfit(table.coefficients[:, 1], table.values_cm, 1)
        effect = paper_effect(number)
        assert effect.coef_ == pytest.approx(slope) and effect.intercept_ == pytest.approx(
            intercept)
    with pytest.raises(ValueError, match="Table II is a testing table"):
        paper_effect(2)
