import re

import numpy as np
import pytest

from robot.checks import check_number, is_number


@pytest.mark.parametrize("value, bounds", [
    (0.5, {}), (-3, {}), (np.float32(2.5), {"above": 0}), (np.int64(0), {"at_least": 0}),
    (0.0, {"at_least": 0, "below": 1}), (2.0, {"at_least": 1, "integer": True}),
    (np.array(0.2), {"above": 0, "scalar_arrays": True}), (2**31 - 1, {"at_most": 2**31 - 1}),
])
def test_accepts_a_number_in_range_and_returns_it(value, bounds):
    assert is_number(value, **bounds)
    assert check_number("x", value, **bounds) is value


@pytest.mark.parametrize("value, bounds", [
    (True, {}), (False, {"at_least": 0}), ("0.3", {}), (None, {}), (1 + 0j, {}),
    (np.nan, {}), (np.inf, {}), (-np.inf, {"at_most": 0}), (np.array(0.2), {}),
    (np.array([0.2]), {"scalar_arrays": True}), (np.array("1"), {"scalar_arrays": True}),
    (0, {"above": 0}), (-0.1, {"at_least": 0}), (1.0, {"below": 1}), (2.5, {"integer": True}),
    (0.5, {"at_least": 1}), (2**31, {"at_most": 2**31 - 1}), (10**400, {"at_most": 1}),
])
def test_rejects_anything_else_naming_it_and_the_value(value, bounds):
    assert not is_number(value, **bounds)
    with pytest.raises(ValueError, match=rf"^Box\.x must be .*; got {re.escape(repr(value))}$"):
        check_number("Box.x", value, **bounds)


@pytest.mark.parametrize("bounds, expected", [
    ({}, "a finite number"),
    ({"above": 0}, "a positive finite number"),
    ({"at_least": 0}, "a non-negative finite number"),
    ({"at_least": 0, "integer": True, "at_most": 9}, "a non-negative integer at most 9"),
    ({"at_least": 1, "integer": True}, "an integer at least 1"),
    ({"above": -1, "below": 1}, "a finite number above -1 below 1"),
    ({"above": 0, "expected": "positive metres"}, "positive metres"),
])
def test_the_message_says_what_the_value_must_be(bounds, expected):
    with pytest.raises(ValueError, match=rf"^y must be {expected}; got nan$"):
        check_number("y", float("nan"), **bounds)
