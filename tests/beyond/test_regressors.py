from types import SimpleNamespace

import numpy as np
import pytest

from replication.beyond.regressors import RegressorResult, fit_regressor


def _runs(c2, effects):
    return [SimpleNamespace(motion=SimpleNamespace(coefficients=np.array([1 - c, c])), effect=e)
            for c, e in zip(c2, effects, strict=True)]


def test_each_regressor_is_fitted_to_the_runs_that_lifted_a_box():
    c2 = np.repeat([0.0, 0.2, 0.5, 0.8, 1.0], 2)
    effects = list(0.6 + 0.2 * c2 - 0.1 * c2**2)
    effects[3] = None
    runs = _runs(c2, effects)
    line = fit_regressor(runs, "linear")
    quadratic = fit_regressor(runs, "quadratic")
    assert len(line.loo_predictions_) == 9
    assert quadratic.loo_rmse_ == pytest.approx(0.0, abs=1e-12)
    assert line.loo_rmse_ > 1e-3


def test_success_rate_counts_the_lifted_test_runs():
    testing = tuple(SimpleNamespace(trial=SimpleNamespace(success=s)) for s in
                    (True, False, True, True))
    assert RegressorResult("size", "gp", None, testing).success_rate == 0.75


def test_too_few_lifted_runs_give_no_model():
    c2 = np.array([0.0, 0.2, 0.5, 0.8, 1.0])
    assert fit_regressor(_runs(c2, [0.7, None, None, 0.6, None]), "linear") is None
    assert fit_regressor(_runs(c2, [0.7, 0.7, None, None, None]), "quadratic") is None
    assert fit_regressor(_runs(c2, [0.7, 0.7, 0.6, None, None]), "linear") is not None
    assert np.isnan(RegressorResult("size", "gp", None, ()).success_rate)
