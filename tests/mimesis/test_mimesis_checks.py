"""Complex input is refused by name at every public entry point of mimesis/ that takes arrays
(numpy would drop the imaginary part with only a warning)."""

import warnings

import numpy as np
import pytest

from mimesis import EffectModel, LeftToRightHMM, bhattacharyya, interpolate
from mimesis.checks import real_array
from mimesis.development import JointLimit
from mimesis.discrete import check_proto_symbol
from mimesis.filtering import lowpass
from mimesis.left_to_right import log_likelihood
from mimesis.model_selection import one_se_rule

Z = np.array([[0.1, 0.2], [0.3 + 1e-9j, 0.4]])  # one tiny imaginary part is enough


def model(mean=0.0):
    return LeftToRightHMM.from_parameters(np.full((2, 2), mean), np.ones((2, 2)), [0.5, 0.5])


@pytest.mark.parametrize("call, name", [
    (lambda: LeftToRightHMM(n_states=1).fit([Z]), "sequence 0"),
    (lambda: model().score(Z), "sequence"),
    (lambda: LeftToRightHMM.from_parameters(Z, np.ones((2, 2)), [0.5, 0.5]), "means"),
    (lambda: bhattacharyya(Z[1], [1.0, 1.0], [0.0, 0.0], [1.0, 1.0]), "mean_p"),
    (lambda: interpolate([model(), model(1.0)], [0.5 + 1j, 0.5]), "coefficients"),
    (lambda: EffectModel().fit(np.c_[[0.0, 0.5, 1.0], [1.0, 0.5, 0.0]], [1, 2, 3j]),
     "effects"),
    (lambda: lowpass(Z, 1.0, 30.0), "x"),
    (lambda: log_likelihood(Z, [0.5, 0.5]), "log_b"),
    (lambda: check_proto_symbol([0.5 + 0j], [[1.0]]), "self_transition"),
    (lambda: JointLimit([0j], [1.0]), "lower"),
    (lambda: one_se_rule([1, 2], [0.0, 1j], [0.1, 0.1]), "mean"),
])
def test_complex_input_is_refused_naming_the_argument(call, name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning on the way to the error
        with pytest.raises(ValueError, match=name):
            call()


def test_real_array_is_asarray_float_on_real_input():
    for value in ([1, 2], [[0.5]], np.arange(3, dtype=np.float32), 7, np.array(True)):
        expected = np.asarray(value, dtype=float)
        got = real_array(value, "x")
        assert got.dtype == float and np.array_equal(got, expected)
    same = np.zeros((2, 2))
    assert real_array(same, "x") is same  # no copy of a float array


def test_real_array_names_the_argument_and_the_first_value():
    with pytest.raises(ValueError, match=r"^x must be real numbers, got a complex array: "
                                         r"\(3\+2j\) at index \(1, 0\)$"):
        real_array([[1, 2], [3 + 2j, 4]], "x")
    with pytest.raises(ValueError, match=r"^x must be real numbers, got a complex array: "
                                         r"2j at index \(\)$"):
        real_array(2j, "x")
    for zero_imaginary in (np.zeros(0, dtype=complex), [1 + 0j]):  # refused all the same
        with pytest.raises(ValueError, match=r"^x must be real numbers, got a complex array "
                                             r"\(complex128, imaginary parts all zero\)$"):
            real_array(zero_imaginary, "x")
