"""What chapter 13 reads from the sessions and the four-way grid (replication.beyond.summary),
on small hand-built sessions, tests and a space whose coordinates are known."""

from types import SimpleNamespace

import numpy as np
import pytest

from replication.beyond import summary
from replication.beyond.four_way import CORNERS


class Space:
    """A fitted space stand-in: ``locate`` is the coefficients times known coordinates."""

    coordinates_ = np.arange(12.0).reshape(4, 3)

    def locate(self, coefficients):
        return np.asarray(coefficients) @ self.coordinates_


def test_a_mixture_of_two_primitives_sits_on_their_segment_in_the_four_way_space():
    space = Space()
    low, high = (space.coordinates_[CORNERS.index(n)] for n in ("low_box", "high_box"))
    point = summary.space_point(space, ("high_box", "low_box"), (0.25, 0.75))
    np.testing.assert_allclose(point, 0.25 * high + 0.75 * low)
    # past a primitive: on the line extended
    np.testing.assert_allclose(summary.space_point(space, ("high_box", "low_box"), (-0.5, 1.5)),
                               -0.5 * high + 1.5 * low)
    with pytest.raises(ValueError, match="'tall_box' is not a primitive of the four-way"):
        summary.space_point(space, ("tall_box", "low_box"), (0.5, 0.5))


def _attempt(k, coefficients, success):
    return SimpleNamespace(attempt=k, coefficients=np.array(coefficients),
                           trial=SimpleNamespace(success=success))


def _session(name, attempts, test="nominal"):
    return SimpleNamespace(name=name, effect_model="fk", success_test=test,
                           space=SimpleNamespace(names=("small_box", "big_box")),
                           attempts=tuple(attempts))


def test_the_sessions_sentence_counts_the_last_attempts_that_lift():
    sessions = {"a": _session("bigger", [_attempt(1, (0.5, 0.5), False),
                                         _attempt(2, (-0.1, 1.1), True)]),
                "b": _session("smaller", [_attempt(1, (0.5, 0.5), True),
                                          _attempt(2, (0.8, 0.2), False)]),
                "c": _session("none", [])}
    assert summary.sessions_text(sessions) == (
        "1 of 3 sessions lift the box: 'bigger' with fk steps (nominal) at attempt 2, "
        "c = (-0.100, 1.100), past the demonstrated primitive.")
    path = summary.session_path(Space(), sessions["a"])
    assert path.shape == (2, 3)
    np.testing.assert_allclose(path[0], summary.space_point(Space(), ("small_box", "big_box"),
                                                            (0.5, 0.5)))


def test_the_variants_lines_count_what_still_lifts():
    ok, no = SimpleNamespace(success=True), SimpleNamespace(success=False)
    lines = summary.variants_lines({("bigger", "fk", "nominal"): [("stiff", ok), ("soft", no)],
                                    ("higher", "fk", "tilt x 1.5"): [("stiff", no)]})
    assert lines == ["bigger, fk steps, nominal: the lifting attempt also lifts under 1 of 2 "
                     "variants (stiff)",
                     "higher, fk steps, tilt x 1.5: the lifting attempt also lifts under 0 of "
                     "1 variants (none)"]


def test_tests_are_grouped_by_their_target_box_in_first_seen_order():
    tests = [SimpleNamespace(target=np.array([0.1, 0.7]), regressor=r) for r in ("linear", "gp")]
    tests += [SimpleNamespace(target=np.array([0.1 + 1e-9, 0.8]), regressor="linear")]
    grouped = summary.tests_by_target(tests)
    assert list(grouped) == [(0.1, 0.7), (0.1, 0.8)]
    assert list(grouped[(0.1, 0.7)]) == ["linear", "gp"]
    assert grouped[(0.1, 0.7)]["gp"] is tests[1]


def test_the_mixture_points_of_a_scenario_are_its_distinct_mixtures():
    run = lambda c: SimpleNamespace(motion=SimpleNamespace(coefficients=np.array(c)))  # noqa: E731
    result = SimpleNamespace(scenario=SimpleNamespace(primitives=("high_box", "low_box")),
                             training=[run((1.0, 0.0)), run((1.0, 0.0)), run((0.5, 0.5))],
                             testing=[run((0.3 + 1e-9, 0.7)), run((0.3, 0.7))])
    train, test = summary.mixture_points(Space(), result)
    assert train.shape == (2, 3) and test.shape == (1, 3)
    no_tests = SimpleNamespace(**{**vars(result), "testing": []})
    assert summary.mixture_points(Space(), no_tests)[1].shape == (0, 3)
