"""Chapter 9's summary of the folds on folds whose R and rows are known."""

from types import SimpleNamespace

import numpy as np
import pytest

from replication.inamura.recognition import Fold
from replication.inamura.recognition_summary import (
    VARIANT_COLUMNS,
    broadest_text,
    data_rows,
    flatness,
    flatness_text,
    floor_text,
    held_out_text,
    median_R,
    overlap_text,
    own_label_shares,
    proto_symbol_rows,
    separation,
    single_use_share,
    variant_row,
)
from robot import whole_body as wb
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


class Codebook:
    """Elements tagged (behaviour, state, gaussian); a motion's frames are its labels."""

    def __init__(self, tags, variances=None):
        self.tags_ = tags
        self.variances_ = np.ones((len(tags), 2)) if variances is None else variances

    def quantize(self, motion):
        return np.asarray(motion)


def test_own_labels_and_single_use_elements():
    codebook = Codebook([("swing", 0, 0), ("walk", 0, 0), ("walk", 1, 0)])
    test = {"swing": [0, 0, 1, 0], "walk": [1, 2, 0]}
    assert own_label_shares(codebook, test, ("swing", "walk")) == pytest.approx(
        {"swing": 0.75, "walk": 2 / 3})
    assert single_use_share(codebook, test, ("swing", "walk")) == pytest.approx(1 / 3)


def test_the_broadest_element_and_its_share():
    variances = np.exp(np.array([[0.0, 0.0], [1.0, 1.0], [-1.0, 0.0]]))
    codebook = Codebook([("dance", 7, 0), ("dance", 2, 1), ("walk", 0, 0)], variances)
    text = broadest_text(codebook, [1, 1, 2, 0], n_broadest=2)
    assert text.startswith("Fold 10, elements from the known six: 75 % of the unknown motion's "
                           "frames take a dance element, 50 % the single broadest element "
                           "(the dance's state 2, Gaussian 1); 2 of the 2 broadest")
    assert "log-volume (sum of log variances) of 0.75, against 0.0" not in text
    assert "of 0.8, against 0.0 for the median element and 2.0 for the broadest." in text


def test_data_and_proto_symbol_rows():
    n = len(wb.WHOLE_BODY_JOINTS)
    rate = int(wb.SAMPLE_RATE_HZ)
    data = {"swing": [np.zeros((rate, n)), np.zeros((2 * rate, n))]}
    knee = wb.WHOLE_BODY_JOINTS.index("l_knee")
    data["swing"][1][0, knee] = -np.deg2rad(30.0)
    (row,) = data_rows(data)
    assert row[:6] == ("swing", wb.role("swing"), 2, rate / wb.SAMPLE_RATE_HZ,
                       2 * rate / wb.SAMPLE_RATE_HZ, pytest.approx(30.0))
    dhmm = SimpleNamespace(n_states=2, n_iter_=5, converged_=True, emission_floor=0.01,
                           emission_=np.array([[0.5, 0.01], [0.2, 0.0]]),
                           self_transition_=np.array([0.5, 0.75]))
    rows = proto_symbol_rows({"walk": SimpleNamespace(dhmm=dhmm)})
    assert rows == [("walk", 2, 5, "yes", 2, pytest.approx(6.0 / wb.SAMPLE_RATE_HZ))]


def test_the_overlap_and_floor_sentences(folds):
    assert "R runs from 30 to 60 nats and the known inputs' from 80 to 105: a threshold" in (
        overlap_text(folds, folds))
    shares = {b: (0.1, 0.9) for b in KNOWN} | {UNKNOWN: (0.0, 0.1)}
    text = floor_text(shares, shares, 0.5, folds)
    assert "the floor pays 90-90 % of a known input's score" in text
    assert "50 % of the shared elements" in text and "unknown R 30-60." in text
