import numpy as np
import pytest

from mimesis import LeftToRightHMM
from replication.huang.lift import (
    AVERAGINGS,
    MEASURES,
    boundary_spread,
    lift_summary,
    pure_primitives,
)


def model(stay, n_states=6):
    return LeftToRightHMM.from_parameters(np.arange(n_states, dtype=float)[:, None],
                                          np.full((n_states, 1), 1e-4), np.full(n_states, stay))


def test_the_pure_primitives_are_each_primitive_at_c_1_in_its_scenario():
    pure = {name: (scenario.name, c) for name, scenario, c in pure_primitives()}
    assert pure == {"small_box": ("size", (1.0, 0.0)), "big_box": ("size", (0.0, 1.0)),
                    "high_box": ("height", (1.0, 0.0)), "low_box": ("height", (0.0, 1.0))}


def rows_of(name, source, lifts, heights):
    return [{"primitive": name, "source": source, "seed": k, "lift_m": lift,
             "closing_height_m": height, "bottom_m": height - 0.01, "top_m": height + lift}
            for k, (lift, height) in enumerate(zip(lifts, heights, strict=True))]


def test_summary_of_known_rows():
    rows = []
    for name, _, _ in pure_primitives():
        rows += rows_of(name, "recordings", [0.04, 0.08, 0.06], [0.50, 0.60, 0.55])
        rows += rows_of(name, "paper", [0.02, 0.05, 0.07, 0.03, 0.076], [0.6] * 5)
        rows += rows_of(name, "reference C++", [0.06] * 5, [0.56] * 5)
    summary = lift_summary(rows)
    assert [(s["primitive"], s["source"]) for s in summary] == [
        (name, source) for name, _, _ in pure_primitives()
        for source in ("recordings", *AVERAGINGS)]
    recorded, paper, reference = summary[:3]
    assert recorded["n"] == 3 and recorded["lift_m_median"] == pytest.approx(0.06)
    assert (recorded["lift_m_min"], recorded["lift_m_max"]) == (0.04, 0.08)
    assert recorded["closing_height_m_median"] == pytest.approx(0.55)
    assert all(f"{m}_median" in recorded for m in MEASURES) and "within" not in recorded
    # within 25 % of 0.06 m: 0.05 and 0.07 (0.076 is 27 % above, 0.03 half)
    assert paper["within"] == 2 and paper["lift_ratio"] == pytest.approx(0.05 / 0.06)
    assert paper["height_offset_m"] == pytest.approx(0.05)
    assert reference["within"] == 5 and reference["lift_ratio"] == pytest.approx(1.0)


def test_summary_names_a_missing_source():
    rows = rows_of("small_box", "recordings", [0.05], [0.5])
    with pytest.raises(ValueError, match="no rows of small_box from 'paper'"):
        lift_summary(rows)


def test_one_frame_states_leave_together():
    # every walk is 6 frames: state 2 is left after 3 of 6 frames, 0.1 s at 30 Hz
    for paths in (1, 10):
        mean, sd = boundary_spread(model(0.0), 2, paths, seeds=(0, 1))
        assert mean == pytest.approx(0.1) and sd == pytest.approx(0.0, abs=1e-12)


def test_averaged_state_paths_step_out_of_a_state_closer_together():
    paper = boundary_spread(model(0.8), 2, 1)
    reference = boundary_spread(model(0.8), 2, AVERAGINGS["reference C++"])
    # half way through a walk of 6 x 5 frames, 0.5 s at 30 Hz
    assert paper[0] == pytest.approx(0.5, abs=0.05)
    assert reference[0] == pytest.approx(0.5, abs=0.05)
    assert reference[1] < paper[1] / 2
