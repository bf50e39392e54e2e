import warnings
from functools import cache

import numpy as np
import pytest

from mimesis import EffectModel
from mimesis.family import BilinearSquare
from mimesis.instruction import STEPS, InstructionError, LabelledSpace, parse

C2 = np.linspace(0.0, 1.0, 6)
PAIRS = np.column_stack([1 - C2, C2])


@cache
def height_effect(regressor):
    """high_box, low_box as in Table III: the height falls from 0.95 m to 0.55 m toward low."""
    return EffectModel(regressor).fit(PAIRS, 0.95 - 0.4 * C2 + 0.04 * C2 * (1 - C2))


def height_space(regressor="linear", durations=None):
    effect = height_effect(regressor)
    return LabelledSpace(["high_box", "low_box"], {"high_box": "high", "low_box": "low"},
                         effect, ["height"], durations)


def four_way_space():
    family = BilinearSquare()
    u, v = np.meshgrid(np.linspace(0, 1, 4), np.linspace(0, 1, 4))
    t = np.column_stack([u.ravel(), v.ravel()])
    corners = np.array([[0.07, 0.68], [0.10, 0.62], [0.21, 0.68], [0.09, 0.85]])
    effects = family.coefficients(t) @ corners  # small, low, big, high at the corners
    effect = EffectModel(family=family).fit(family.coefficients(t), effects)
    names = ["small_box", "low_box", "big_box", "high_box"]
    labels = {"small_box": "small", "low_box": "low", "big_box": "big", "high_box": "high"}
    return LabelledSpace(names, labels, effect, ["width", "height"])


def test_grammar():
    assert parse("Not high enough, go higher to grasp!").moves == {"height": 1}
    assert parse("a bit lower").degree == "a bit"
    assert parse("much wider").degree == "much" and parse("much wider").moves == {"width": 1}
    assert parse("too high").moves == {"height": -1}
    assert parse("too narrow").moves == {"width": 1}
    assert parse("smaller").moves == {"width": -1}
    assert parse("bigger box and higher").moves == {"width": 1, "height": 1}
    assert parse("go higher").step == STEPS[""]


@pytest.mark.parametrize("text, match", [
    ("go sideways", r"'sideways' is a direction no effect label supports"),
    ("go left", r"'left' is a direction no effect label supports; the labels give only \["),
    ("jump higher", r"unknown word 'jump'; understood words are \[.*'higher'"),
    ("too high, go higher", r"contradicts itself on the height: 'high' and 'higher'"),
    ("a bit much higher", r"asks for both \['a bit', 'much'\] steps"),
    ("go", r"names no effect"),
    ("not higher", r"'not' must be followed by an effect word and 'enough'"),
    ("", r"empty instruction"),
    ("go 5 higher", r"unknown word '5'; understood words"),
    ("go higher 10", r"unknown word '10'"),
    ("go 3.5 cm higher", r"unknown word '3.5'"),
    ("go höher", r"unknown word 'höher'"),
])
def test_bad_instructions_say_why(text, match):
    with pytest.raises(InstructionError, match=match):
        parse(text)


@pytest.mark.parametrize("names, durations, message", [
    (["high_box", "high_box"], None, r"names must be distinct; 'high_box' is listed twice"),
    (["high_box", "low_box"], [[2.0, np.nan], [3.0, 4.0]],
     r"durations must be finite, got \[\[2.0, nan\], \[3.0, 4.0\]\]"),
    (["high_box", "low_box"], [2.0, 3.0],
     r"durations must be \(2, N\): one row per proto symbol, got shape \(2,\)"),
])
def test_bad_spaces_are_named(names, durations, message):
    labels = {"high_box": "high", "low_box": "low"}
    with pytest.raises(ValueError, match=message):
        LabelledSpace(names, labels, height_effect("linear"), ["height"], durations)


@pytest.mark.parametrize("regressor", ["linear", "quadratic", "gp"])
@pytest.mark.parametrize("text, toward, sign", [
    ("not high enough, go higher to grasp", "high_box", 1),
    ("a bit lower", "low_box", -1),
    ("much higher", "high_box", 1),
    ("go lower", "low_box", -1),
])
def test_each_instruction_moves_toward_its_proto_symbol_by_its_step(regressor, text, toward,
                                                                    sign):
    space = height_space(regressor)
    step = space.instruct(text, [0.5, 0.5])
    k = space.names.index(toward)
    assert step.toward == {"height": toward}
    assert step.after[k] > step.before[k]
    assert abs(step.after[k] - 1) < abs(step.before[k] - 1)
    change = step.predicted_after[0] - step.predicted_before[0]
    assert change == pytest.approx(sign * parse(text).step, abs=1e-6)


def test_a_bit_moves_less_than_much():
    space = height_space()
    start = np.array([0.5, 0.5])
    distances = [np.abs(space.instruct(f"{d} higher", start).after - start).sum()
                 for d in ("a bit", "", "much")]
    assert distances[0] < distances[1] < distances[2]


def test_past_the_proto_symbol_is_extrapolation_and_eq8_refuses():
    space = height_space(durations=np.array([[2.0, 3.0], [3.0, 4.0]]))
    with pytest.warns(UserWarning, match=r"'go higher' gives coefficients \[1.1.*extrapolating"), \
            pytest.warns(UserWarning, match=r"c_2 = \[-0.1.*\] outside the trained range"):
        step = space.instruct("go higher", [1.0, 0.0])
    assert step.after[0] > 1 and step.after[1] < 0
    assert step.predicted_after[0] == pytest.approx(step.predicted_before[0] + 0.05)
    tight = height_space(durations=np.array([[1.05, 3.0], [3.0, 4.0]]))
    with pytest.raises(InstructionError, match=r"stay time in state 0 is 0.\d+ frames, below 1 "
                                               r"\(Eq. 8\): refused"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            tight.instruct("much higher", [1.0, 0.0])


def test_past_the_proto_symbol_a_move_carries_on_away_from_the_opposite_one():
    # The height session's case: a plain "higher" left the mixture a little past
    # "grasp high box"; "a bit higher" must carry on upward, not turn back to the vertex.
    space = height_space()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        past = space.instruct("go higher", [1.0, 0.0]).after
        step = space.instruct("a bit higher", past)
    assert past[0] > 1 and step.after[0] > past[0]
    assert step.predicted_after[0] == pytest.approx(step.predicted_before[0] + 0.02)
    with pytest.raises(InstructionError, match=r"'higher': already 0.6 past 'high_box' in "
                                               r"the family's parameters, the most a move may "
                                               r"extrapolate \(0.5\)"):
        space.instruct("higher", [1.6, -0.6])


def test_directions_the_labels_do_not_support_raise():
    space = height_space()
    with pytest.raises(InstructionError, match=r"no proto symbol here is labelled for a width "
                                               r"change; this space understands \['down', "):
        space.instruct("much wider", [0.5, 0.5])
    flat = LabelledSpace(space.names, space.labels, EffectModel().fit(PAIRS, 0.7 - 0.04 * C2),
                         ["height"])
    with pytest.raises(InstructionError, match=r"'much lower': moving toward 'low_box' changes "
                                               r"the predicted height by at most \+2.0 cm"):
        flat.instruct("much lower", [0.0, 1.0])
    with pytest.raises(InstructionError, match=r"need 2 coefficients"):
        space.instruct("higher", [0.2, 0.3, 0.5])
    with pytest.raises(ValueError, match=r"sums to"):
        space.instruct("higher", [0.2, 0.3])


def test_four_way_moves_toward_the_named_corner():
    space = four_way_space()
    start = space.family.coefficients([[0.5, 0.5]])[0]
    for text, name, j, sign in [("go higher", "high_box", 1, 1), ("a bit smaller", "small_box",
                                                                  0, -1),
                                ("much wider", "big_box", 0, 1), ("lower", "low_box", 1, -1)]:
        if text == "much wider":  # from the middle this leaves the demonstrated square
            with pytest.warns(UserWarning, match="extrapolating beyond the demonstrated"), \
                    pytest.warns(UserWarning, match=r"parameters \[\[1.2.*outside the trained"):
                step = space.instruct(text, start)
        else:
            step = space.instruct(text, start)
        k = space.names.index(name)
        assert step.after[k] > start[k]
        change = step.predicted_after[j] - step.predicted_before[j]
        assert change == pytest.approx(sign * parse(text).step, abs=1e-6)
    both = space.instruct("bigger and higher", start)
    assert both.toward == {"width": "big_box", "height": "high_box"}
