"""The learning step: regression of a physical effect on a mixing coefficient (Huang Sec. II-E)."""

import warnings

import numpy as np
from sklearn.linear_model import LinearRegression
from sklearn.model_selection import LeaveOneOut, cross_val_predict

from .interpolation import SUM_TOLERANCE


def second_coefficient(coefficients):
    """The coefficient c_2 of the second model from ``(n, 2)`` pairs summing to 1 or ``(n,)``."""
    coefficients = np.asarray(coefficients, dtype=float)
    if coefficients.ndim == 2 and coefficients.shape[1] == 2:
        sums = coefficients.sum(axis=1)
        bad = np.flatnonzero(np.abs(sums - 1.0) > SUM_TOLERANCE)
        if bad.size:
            raise ValueError(f"coefficient pair {bad[0]} {coefficients[bad[0]].tolist()} sums "
                             f"to {float(sums[bad[0]])!r}, not 1")
        coefficients = coefficients[:, 1]
    elif coefficients.ndim != 1:
        raise ValueError(f"coefficients must be (n, 2) pairs or (n,) values of c_2, got shape "
                         f"{coefficients.shape}")
    if not np.all(np.isfinite(coefficients)):
        raise ValueError(f"coefficients must be finite, got {coefficients.tolist()}")
    return coefficients


class EffectModel:
    """Linear regression of an effect (e.g. box size in metres) on a mixing coefficient.

    Two proto symbols are mixed with coefficients (c_1, c_2), c_1 + c_2 = 1; the
    regressor is c_2, the coefficient of the SECOND model, as plotted in Huang
    Fig. 6 and 9. Coefficients may be given as ``(n, 2)`` pairs or as ``(n,)``
    values of c_2. Queries outside the trained range of c_2 (or of the effect, for
    :meth:`inverse`) warn with a ``UserWarning``: the line is then extrapolated.

    Attributes
    ----------
    coef_, intercept_ : float
        effect = intercept_ + coef_ * c_2.
    r2_ : float
        Coefficient of determination on the training points.
    coefficient_range_, effect_range_ : tuple of float
        (min, max) of the training c_2 and effects.
    loo_predictions_ : ndarray (n,)
        Leave-one-out predictions: each point predicted by the line fitted to the others.
    loo_rmse_ : float
        Root mean square of the leave-one-out errors, in the effect's units.
    """

    def fit(self, coefficients, effects):
        """Fit on at least three (coefficient, effect) points, so that leave-one-out fits a line."""
        c2 = second_coefficient(coefficients)
        effects = np.asarray(effects, dtype=float)
        if effects.shape != c2.shape:
            raise ValueError(f"need one effect per coefficient ({c2.shape[0]}), got shape "
                             f"{effects.shape}")
        if not np.all(np.isfinite(effects)):
            raise ValueError(f"effects must be finite, got {effects.tolist()}")
        if len(c2) < 3:
            raise ValueError(f"EffectModel needs at least 3 points, got {len(c2)}")
        if np.ptp(c2) == 0:
            raise ValueError(f"all coefficients are equal ({c2[0]}): no slope to fit")
        X = c2[:, None]
        regression = LinearRegression().fit(X, effects)
        self.coef_ = float(regression.coef_[0])
        self.intercept_ = float(regression.intercept_)
        self.r2_ = float(regression.score(X, effects))
        self.coefficient_range_ = (float(c2.min()), float(c2.max()))
        self.effect_range_ = (float(effects.min()), float(effects.max()))
        self.loo_predictions_ = cross_val_predict(LinearRegression(), X, effects,
                                                  cv=LeaveOneOut())
        self.loo_rmse_ = float(np.sqrt(np.mean((self.loo_predictions_ - effects) ** 2)))
        return self

    def _check_fitted(self):
        if not hasattr(self, "coef_"):
            raise ValueError("this EffectModel is not fitted yet: call fit()")

    def predict(self, coefficients):
        """Predicted effects ``(n,)`` for ``(n, 2)`` pairs or ``(n,)`` values of c_2."""
        self._check_fitted()
        c2 = second_coefficient(np.atleast_1d(coefficients))
        low, high = self.coefficient_range_
        outside = c2[(c2 < low) | (c2 > high)]
        if outside.size:
            warnings.warn(f"c_2 = {outside.tolist()} outside the trained range [{low}, {high}]: "
                          "extrapolating", UserWarning, stacklevel=2)
        return self.intercept_ + self.coef_ * c2

    def inverse(self, effect):
        """Coefficient pairs ``(n, 2)`` (summing to 1) whose predicted effect is ``effect``."""
        self._check_fitted()
        effect = np.atleast_1d(np.asarray(effect, dtype=float))
        if effect.ndim != 1 or not np.all(np.isfinite(effect)):
            raise ValueError(f"effect must be finite scalars, got {effect.tolist()}")
        change = abs(self.coef_) * (self.coefficient_range_[1] - self.coefficient_range_[0])
        if change <= 1e-12 * max(abs(v) for v in self.effect_range_):
            raise ValueError(f"the fitted slope is 0 ({self.coef_:.3g}): the effect does not "
                             "depend on c_2")
        low, high = self.effect_range_
        outside = effect[(effect < low) | (effect > high)]
        if outside.size:
            warnings.warn(f"effect {outside.tolist()} outside the trained range [{low}, {high}]: "
                          "extrapolating", UserWarning, stacklevel=2)
        c2 = (effect - self.intercept_) / self.coef_
        return np.column_stack([1.0 - c2, c2])
