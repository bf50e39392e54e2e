"""Chapter 9's summary of the folds on folds whose R and rows are known."""

from types import SimpleNamespace

import numpy as np
import pytest

from replication.inamura.recognition import Fold
from replication.inamura.recognition_summary import (
    VARIANT_COLUMNS,
    flatness,
    flatness_text,
    held_out_text,
    median_R,
    separation,
    variant_row,
)
from robot.whole_body import KNOWN, UNKNOWN

INPUTS = KNOWN + (UNKNOWN,)


def fold(holdout, known_R, unknown_R, unknown_label=KNOWN[0]):
    n = len(INPUTS)
    log_likelihoods = -np.arange(1, n * len(KNOWN) + 1, dtype=float).reshape(n, len(KNOWN))
    return Fold(holdout, INPUTS, KNOWN, log_likelihoods, (*KNOWN, unknown_label),
                np.array([*known_R, unknown_R], dtype=float))


@pytest.fixture
def folds():
    return [fold(1, [100.0 + k for k in range(6)], 30.0),
            fold(2, [80.0 + k for k in range(6)], 60.0, KNOWN[1])]


def test_the_variant_row(folds):
    row = variant_row("v", folds)
    assert len(row) == len(VARIANT_COLUMNS)
    assert row == ("v", 100.0, 80.0, 92.5, 60.0, f"{KNOWN[0]}, {KNOWN[1]}", 40.0, 12, 12, 1, 2)
    assert separation(folds) == pytest.approx(80.0 / 60.0)
    assert median_R(folds, (UNKNOWN, KNOWN[0])) == pytest.approx([45.0, 90.0])


def test_held_out_judges_each_fold_by_the_others(folds):
    # fold 1 by fold 2's threshold 40: 6 known accepted, unknown 30 rejected; fold 2 by 50:
    # 6 known accepted, unknown 60 not rejected
    assert held_out_text({"v": folds}) == (
        "Each fold judged by the threshold of the other nine folds: v: 12 of 12 known inputs "
        "accepted, 1 of 2 unknown rejected.")


def test_flatness_is_the_spread_over_the_mean():
    assert flatness([-10.0, -12.0, -14.0]) == pytest.approx(4.0 / 12.0)
    assert flatness([-5.0, -5.0]) == 0.0


def test_the_flatness_paragraph(folds):
    paper = SimpleNamespace(inputs=INPUTS, R=np.array([*range(10, 16), 2.0]),
                            log_likelihoods=np.array([[-1.0, -1.0]] * 6 + [[-9.0, -11.0]]))
    text = flatness_text(folds, paper, folds[:1])
    unknown_row = folds[0].log_likelihoods[-1]
    assert "the threshold 40 nats" in text and "1.33 times the largest unknown R" in text
    assert "(paper: 5 times)" in text and "(paper: 0.200)" in text
    assert f"{flatness(unknown_row):.3f}-{flatness(unknown_row):.3f} over the folds" in text
    assert text.endswith("post-hoc codebook the smallest known R is 3 times the largest "
                         "unknown R.")
