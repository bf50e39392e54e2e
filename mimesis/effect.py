"""The learning step: regression of physical effects on mixing coefficients (Huang Sec. II-E).

The paper fits "first order linear regression" of one effect (box size or
height) on the coefficient c_2 of two mixed proto symbols, and expects that
"higher order or nonlinear regression may need to be employed" for more
complex primitives (Sec. IV). :class:`EffectModel` does both: the regression
runs on the parameters of a family of mixtures (:mod:`mimesis.family`; the
paper's segment t = c_2 by default, or the bilinear square over four proto
symbols), with one or more effects as outputs, and the inverse returns the
coefficients whose predicted effect is a target.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.optimize import least_squares
from sklearn.base import BaseEstimator, RegressorMixin, clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
from sklearn.linear_model import LinearRegression
from sklearn.model_selection import LeaveOneOut, cross_val_predict
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import PolynomialFeatures
from sklearn.utils.validation import check_is_fitted

from .checks import real_array
from .family import Segment

#: The regressors :class:`EffectModel` knows, by name.
REGRESSORS = ("linear", "quadratic", "gp")
#: Grid points per family parameter of the numeric inverse's starting search.
INVERSE_GRID = {1: 201, 2: 41}
#: A target the inverse misses by more than this fraction of the trained effect range warns.
INVERSE_TOLERANCE = 0.01


def _regression(name, n_parameters, random_state):
    """A fresh scikit-learn regressor of ``n_parameters`` inputs named ``name``."""
    if name == "linear":
        return LinearRegression()
    if name == "quadratic":
        return make_pipeline(PolynomialFeatures(2, include_bias=False), LinearRegression())
    # Signal variance, one length scale per parameter (in coefficient units) and a noise
    # floor: the effects are measured on a 5 mm grid, so they carry rounding noise.
    kernel = (ConstantKernel(1.0, (1e-2, 1e2))
              * RBF(np.full(n_parameters, 0.5), (0.05, 20.0))
              + WhiteKernel(1e-3, (1e-6, 1.0)))
    return GaussianProcessRegressor(kernel, normalize_y=True, n_restarts_optimizer=3,
                                    random_state=random_state)


def min_points(name, n_parameters):
    """Fewest training points for which every leave-one-out fit of ``name`` is determined."""
    if name == "quadratic":
        return (n_parameters + 1) * (n_parameters + 2) // 2 + 1
    if name == "linear":
        return n_parameters + 2
    return 3


class EffectModel(RegressorMixin, BaseEstimator):
    """Regression of effects (e.g. box width, height in metres) on mixing coefficients.

    Parameters
    ----------
    regressor : {"linear", "quadratic", "gp"}
        "linear" is the paper's first-order regression (Sec. II-E); "quadratic"
        adds the squares and products of the family parameters; "gp" is a
        Gaussian process (constant x RBF + white noise, normalised outputs),
        which also gives a predictive standard deviation.
    family : Segment, BilinearSquare or None
        The family of mixtures the coefficients belong to (:mod:`mimesis.family`);
        ``None`` is the paper's :class:`~mimesis.family.Segment` of two proto symbols.
    random_state : int
        Seed of the Gaussian process's optimizer restarts.

    Coefficients are always 2-D: ``(n, m)`` rows, one coefficient per proto symbol,
    or, for two proto symbols, ``(n, 1)`` values of c_2, the coefficient of the
    SECOND model (as plotted in Huang Fig. 6 and 9). A 1-D array is refused: ``[0.3,
    0.7]`` could be one pair or two values of c_2. Queries outside the trained
    range of the family parameters (or of the effects, for :meth:`inverse`) warn
    with a ``UserWarning``: the model is then extrapolated.

    Attributes
    ----------
    family_ : the family used
    n_outputs_ : int
        Number of effects; outputs are ``(n,)`` for one, ``(n, k)`` for k.
    coef_, intercept_ : float or ndarray
        The linear regressor's effect = intercept_ + coef_ . t (floats for one
        parameter and one effect; only when ``regressor="linear"``).
    r2_ : float
        Coefficient of determination on the training points (averaged over outputs).
    coefficient_range_ : tuple of float or ndarray (d, 2)
        (min, max) of the training c_2 for the segment, per parameter otherwise.
    effect_range_ : tuple of float or ndarray (k, 2)
        (min, max) of the training effects, per output for several.
    loo_predictions_ : ndarray (n,) or (n, k)
        Leave-one-out predictions: each point predicted by the model fitted to the others.
    loo_rmse_ : float or ndarray (k,)
        Root mean square of the leave-one-out errors, in the effects' units.
    n_convergence_warnings_ : int
        Gaussian-process fits (of the full fit and the leave-one-out refits) whose
        hyperparameter search stopped at a bound (scikit-learn's ``ConvergenceWarning``).
    """

    def __init__(self, regressor="linear", family=None, random_state=0):
        self.regressor = regressor
        self.family = family
        self.random_state = random_state

    # -- input checks --------------------------------------------------------------------

    def _to_parameters(self, coefficients, family):
        c = real_array(coefficients, "coefficients")
        if c.ndim != 2:
            hint = (" or (n, 1) values of c_2" if isinstance(family, Segment) else "")
            raise ValueError(f"coefficients must be 2-D: (n, {family.n_models}) rows{hint}; got "
                             f"{c.tolist()} of shape {c.shape} (use [[c_1, c_2]] for one pair)")
        if isinstance(family, Segment) and c.shape[1] == 1:
            if not np.all(np.isfinite(c)):
                raise ValueError(f"coefficients must be finite, got {c.ravel().tolist()}")
            return c
        return family.parameters(c)

    def _check_effects(self, effects, n):
        effects = real_array(effects, "effects")
        if effects.ndim not in (1, 2) or effects.shape[0] != n:
            raise ValueError(f"need one effect per coefficient row ({n}), got shape "
                             f"{effects.shape}")
        if not np.all(np.isfinite(effects)):
            raise ValueError(f"effects must be finite, got {effects.tolist()}")
        return effects[:, 0] if effects.ndim == 2 and effects.shape[1] == 1 else effects

    @staticmethod
    def _ranges(values):
        return np.column_stack([values.min(axis=0), values.max(axis=0)])

    # -- fitting -------------------------------------------------------------------------

    def fit(self, coefficients, effects):
        """Fit on 2-D coefficients (class docstring) and ``(n,)`` or ``(n, k)`` effects.

        An ``(n, 1)`` column is one effect, as ``(n,)``.
        """
        if self.regressor not in REGRESSORS:
            raise ValueError(f"unknown regressor {self.regressor!r}; choose one of {REGRESSORS}")
        family = Segment() if self.family is None else self.family
        if isinstance(family, type) or not all(
                hasattr(family, a) for a in ("coefficients", "parameters", "n_parameters")):
            raise ValueError(f"family must be a mimesis.family family, got {family!r}")
        t = self._to_parameters(coefficients, family)
        effects = self._check_effects(effects, len(t))
        needed = min_points(self.regressor, family.n_parameters)
        if len(t) < needed:
            raise ValueError(f"a {self.regressor} EffectModel over {family.n_parameters} "
                             f"parameter(s) needs at least {needed} points, got {len(t)}")
        spread = np.ptp(t, axis=0)
        if np.any(spread == 0):
            k = int(np.flatnonzero(spread == 0)[0])
            raise ValueError(f"all coefficients give parameter {k} the same value "
                             f"({t[0, k]}): no slope to fit")
        self.family_ = family
        self.n_outputs_ = 1 if effects.ndim == 1 else effects.shape[1]
        regression = _regression(self.regressor, family.n_parameters, self.random_state)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ConvergenceWarning)
            self.regression_ = clone(regression).fit(t, effects)
            self.loo_predictions_ = cross_val_predict(regression, t, effects, cv=LeaveOneOut())
        self.n_convergence_warnings_ = sum(issubclass(w.category, ConvergenceWarning)
                                           for w in caught)
        for w in caught:
            if not issubclass(w.category, ConvergenceWarning):
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        self.r2_ = float(self.regression_.score(t, effects))
        errors = (self.loo_predictions_ - effects) ** 2
        self.loo_rmse_ = np.sqrt(errors.mean(axis=0))
        self.parameter_ranges_ = self._ranges(t)
        self.effect_ranges_ = self._ranges(effects.reshape(len(t), -1))
        single = family.n_parameters == 1
        self.coefficient_range_ = (tuple(map(float, self.parameter_ranges_[0])) if single
                                   else self.parameter_ranges_)
        self.effect_range_ = (tuple(map(float, self.effect_ranges_[0])) if self.n_outputs_ == 1
                              else self.effect_ranges_)
        if self.n_outputs_ == 1:
            self.loo_rmse_ = float(self.loo_rmse_)
        if self.regressor == "linear":
            coef, intercept = self.regression_.coef_, self.regression_.intercept_
            if single and self.n_outputs_ == 1:
                coef, intercept = float(np.ravel(coef)[0]), float(intercept)
            self.coef_, self.intercept_ = coef, intercept
        return self

    # -- queries -------------------------------------------------------------------------

    def _warn_outside(self, t):
        low, high = self.parameter_ranges_[:, 0], self.parameter_ranges_[:, 1]
        outside = np.any((t < low - 1e-12) | (t > high + 1e-12), axis=1)
        if outside.any():
            if isinstance(self.family_, Segment):
                what = f"c_2 = {t[outside, 0].tolist()}"
                where = f"[{low[0]}, {high[0]}]"
            else:
                what = f"parameters {t[outside].tolist()}"
                where = f"{self.parameter_ranges_.tolist()}"
            warnings.warn(f"{what} outside the trained range {where}: extrapolating",
                          UserWarning, stacklevel=3)

    def predict(self, coefficients, return_std=False):
        """Predicted effects ``(n,)`` (or ``(n, k)``) for 2-D coefficients (class docstring).

        With ``return_std=True`` (Gaussian process only) also the predictive
        standard deviation of each effect, same shape.
        """
        check_is_fitted(self, "regression_")
        t = self._to_parameters(coefficients, self.family_)
        self._warn_outside(t)
        return self.predict_parameters(t, return_std)

    def predict_parameters(self, t, return_std=False):
        """Predicted effects at ``(n, d)`` family parameters, unchecked and without warnings.

        For callers that search the family themselves (the inverse, instructions).
        """
        if not return_std:
            return self.regression_.predict(t)
        if self.regressor != "gp":
            raise ValueError(f"return_std needs regressor='gp'; this model is {self.regressor!r}")
        return self.regression_.predict(t, return_std=True)

    def _targets(self, effect):
        effect = real_array(effect, "effect")
        k = self.n_outputs_
        if k == 1:
            effect = np.atleast_1d(effect)
            shape_ok = effect.ndim == 1
        else:
            effect = effect[None] if effect.shape == (k,) else effect
            shape_ok = effect.ndim == 2 and effect.shape[1] == k
        if not shape_ok or not np.all(np.isfinite(effect)):
            raise ValueError(f"effect must be finite targets of {k} value(s) each, got "
                             f"{effect.tolist()}")
        low, high = self.effect_ranges_[:, 0], self.effect_ranges_[:, 1]
        values = effect.reshape(len(effect), k)
        slack = 1e-9 * np.maximum(high - low, 1e-12)
        outside = np.any((values < low - slack) | (values > high + slack), axis=1)
        if outside.any():
            where = (f"[{low[0]}, {high[0]}]" if k == 1 else f"{self.effect_ranges_.tolist()}")
            warnings.warn(f"effect {effect[outside].tolist()} outside the trained range {where}: "
                          "extrapolating", UserWarning, stacklevel=3)
        return effect

    def inverse(self, effect):
        """Coefficient rows ``(n, m)`` (summing to 1) whose predicted effect is ``effect``.

        ``effect``: a scalar or ``(n,)`` targets for one effect, ``(k,)`` or
        ``(n, k)`` for k. The paper's line (linear, one parameter, one effect) is
        inverted in closed form and may extrapolate. Any other model is inverted
        numerically inside the trained parameter range: the best point of a grid
        (:data:`INVERSE_GRID`) refined by bounded least squares; a target it
        misses by more than :data:`INVERSE_TOLERANCE` of the trained effect range
        warns, naming the nearest prediction.
        """
        check_is_fitted(self, "regression_")
        effect = self._targets(effect)
        if self.regressor == "linear" and self.family_.n_parameters == 1 and self.n_outputs_ == 1:
            change = abs(self.coef_) * np.ptp(self.parameter_ranges_[0])
            if change <= 1e-12 * np.abs(self.effect_ranges_[0]).max():
                raise ValueError(f"the fitted slope is 0 ({self.coef_:.3g}): the effect does "
                                 "not depend on c_2")
            t = ((effect - self.intercept_) / self.coef_)[:, None]
            return self.family_.coefficients(t)
        return self.family_.coefficients(np.array([self._solve(e) for e in effect]))

    def _solve(self, target):
        """Family parameters ``(d,)`` inside the trained range whose prediction is ``target``."""
        low, high = self.parameter_ranges_[:, 0], self.parameter_ranges_[:, 1]
        scale = np.maximum(np.ptp(self.effect_ranges_, axis=1), 1e-12)
        axes = [np.linspace(lo, hi, INVERSE_GRID[len(low)]) for lo, hi in zip(low, high,
                                                                              strict=True)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(low))

        def residual(t):
            predicted = self.predict_parameters(np.atleast_2d(t)).reshape(-1, self.n_outputs_)
            return (predicted - target) / scale

        start = grid[np.argmin((residual(grid) ** 2).sum(axis=1))]
        if np.any(high > low):
            fitted = least_squares(lambda t: residual(t).ravel(), start, bounds=(low, high + 1e-15),
                                   xtol=1e-12, ftol=1e-12).x
        else:
            fitted = start
        miss = np.abs(residual(fitted)).max()
        if miss > INVERSE_TOLERANCE:
            nearest = self.predict_parameters(fitted[None]).ravel().tolist()
            warnings.warn(f"effect {np.ravel(target).tolist()} is not reached inside the trained "
                          f"range: the nearest prediction is {nearest} at parameters "
                          f"{fitted.tolist()}", UserWarning, stacklevel=3)
        return fitted
