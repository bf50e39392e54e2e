"""Chapter 11's summary of the GA study on rows whose medians and shares are known."""

import pytest

from replication.inamura.ga_summary import (
    BEHAVIOUR_COLUMNS,
    ablation_table,
    ablation_texts,
    above_averaging,
    behaviour_table,
    median_of,
    per_behaviour,
    study_text,
)

BEHAVIOURS = ("walk", "kick")


def row(behaviour, method, seed, log_p, **extra):
    return {"behaviour": behaviour, "method": method, "seed": seed, "log_likelihood": log_p,
            "fitness": log_p, "gap_to_dp": log_p + 10.0, "gap_to_bound": 5.0,
            "e_theta": 0.1 * seed, "generations": 100 + seed, **extra}


@pytest.fixture
def rows():
    out = []
    for b in BEHAVIOURS:
        for seed in range(3):
            out += [row(b, "averaging", seed, -100.0), row(b, "dp", seed, -20.0),
                    row(b, "ga", seed, -50.0 + seed), row(b, "ga_long", seed, -40.0)]
    out[-2] = row("kick", "ga", 2, -150.0)  # one GA run below averaging
    return out


def test_medians_per_behaviour_and_method(rows):
    assert median_of(rows, "ga", "log_likelihood", ("walk",)) == -49.0
    assert median_of(rows, "ga", "log_likelihood") == -49.5  # of -50 -49 -48 -50 -49 -150
    table = behaviour_table(rows, BEHAVIOURS)
    assert [t[0] for t in table] == list(BEHAVIOURS)
    assert len(table[0]) == 1 + len(BEHAVIOUR_COLUMNS)
    assert table[0][1:3] == (-49.0, -39.0)
    with pytest.raises(ValueError, match="'ga_no_exit'"):
        median_of(rows, "ga_no_exit", "gap_to_dp")


def test_the_share_above_averaging_pairs_behaviour_and_seed(rows):
    assert above_averaging(rows, rows, "ga") == pytest.approx(5 / 6)
    assert above_averaging(rows, rows, "ga_long") == 1.0
    assert "GA above averaging in log P: 83% of the behaviour-seed pairs" in study_text(rows)
    assert "the long GA stopped after 100-102 generations" in study_text(rows)


def test_the_ablation_table_and_sentences(rows):
    runs = rows + [row(b, "ga_no_exit", s, -60.0, fitness=-55.0 - s) for b in BEHAVIOURS
                   for s in range(3)]
    table = ablation_table(rows, runs, ["ga", "ga_no_exit"])
    assert table[1] == ("ga_no_exit", -60.0, -50.0, 0.1, 101.0, 100.0)
    assert per_behaviour(runs, ["ga", "ga_no_exit"], behaviours=BEHAVIOURS) == [
        ("walk", -39.0, -50.0), ("kick", -40.0, -50.0)]
    below, no_exit = ablation_texts(runs, ["ga", "ga_no_exit"])
    assert below.startswith("12 of 12 runs")
    assert "by 3.0-5.0 nats over the 6 runs" in no_exit
