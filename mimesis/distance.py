"""Distances between Gaussians and between HMMs (Huang 2013 Eq. 1-3)."""

import numpy as np

from .checks import real_array
from .hmm import check_fitted


def _as_covariance(cov, dim, name):
    cov = real_array(cov, name)
    if not np.isfinite(cov).all():
        raise ValueError(f"{name} must be finite, got {cov}")
    if cov.shape == (dim,):
        if not np.all(cov > 0):
            raise ValueError(f"{name} variances must be > 0, got {cov}")
        return np.diag(cov)
    if cov.shape != (dim, dim):
        raise ValueError(f"{name} must be ({dim},) variances or a ({dim}, {dim}) matrix, "
                         f"got shape {cov.shape}")
    sign, _ = np.linalg.slogdet(cov)
    if sign <= 0 or not np.allclose(cov, cov.T):
        raise ValueError(f"{name} must be symmetric positive definite, got {cov}")
    return cov


def bhattacharyya(mean_p, cov_p, mean_q, cov_q):
    """Bhattacharyya distance BD(p, q) between two Gaussians (Huang Eq. 1-2), in nats.

    ``mean_*`` are ``(D,)``; ``cov_*`` are ``(D, D)`` covariance matrices or ``(D,)``
    vectors of variances (a diagonal covariance). BD = -log of the integral of
    sqrt(p q): 0 for identical Gaussians, symmetric, and >= 0. Empty means, means
    or covariances that are not finite, or covariances of the wrong shape or not
    positive definite raise ``ValueError`` naming them.
    """
    mean_p = np.atleast_1d(real_array(mean_p, "mean_p"))
    mean_q = np.atleast_1d(real_array(mean_q, "mean_q"))
    if mean_p.ndim != 1 or mean_q.shape != mean_p.shape or not mean_p.size:
        raise ValueError(f"means must be two (D,) vectors of one length D >= 1, got shapes "
                         f"{mean_p.shape} and {mean_q.shape}")
    for name, mean in (("mean_p", mean_p), ("mean_q", mean_q)):
        if not np.isfinite(mean).all():
            raise ValueError(f"{name} must be finite, got {mean}")
    dim = len(mean_p)
    cov_p = _as_covariance(cov_p, dim, "cov_p")
    cov_q = _as_covariance(cov_q, dim, "cov_q")
    cov = (cov_p + cov_q) / 2.0
    diff = mean_p - mean_q
    mahalanobis = diff @ np.linalg.solve(cov, diff)
    logdet = np.linalg.slogdet(cov)[1]
    logdet_p = np.linalg.slogdet(cov_p)[1]
    logdet_q = np.linalg.slogdet(cov_q)[1]
    value = mahalanobis / 8.0 + 0.5 * (logdet - 0.5 * (logdet_p + logdet_q))
    return max(float(value), 0.0)  # >= 0 in exact arithmetic; negatives are rounding


def _diagonal_bhattacharyya(mean_p, var_p, mean_q, var_q):
    """Eq. 1 for diagonal Gaussians, over the last axis (broadcasting)."""
    var = (var_p + var_q) / 2.0
    value = (((mean_p - mean_q) ** 2 / var).sum(axis=-1) / 8.0
             + 0.5 * (np.log(var) - 0.5 * (np.log(var_p) + np.log(var_q))).sum(axis=-1))
    return np.maximum(value, 0.0)  # >= 0 in exact arithmetic; negatives are rounding


def _stack(models):
    models = list(models)
    if not models:
        raise ValueError("models is empty: need at least one LeftToRightHMM")
    for model in models:
        check_fitted(model)
    shape = models[0].means_.shape
    for j, model in enumerate(models):
        if model.means_.shape != shape:
            raise ValueError(
                f"model {j} has {model.n_states} states x {model.n_features_} dimensions, "
                f"model 0 has {shape[0]} x {shape[1]}: all models must match"
            )
    return (np.stack([m.means_ for m in models]), np.stack([m.variances_ for m in models]))


def hmm_distance(a, b):
    """Distance DB between two HMMs (Huang Eq. 3).

    The sum over index-aligned states of sqrt(BD) of their diagonal Gaussians;
    both models need the same number of states and dimensions.
    """
    means, variances = _stack([a, b])
    bd = _diagonal_bhattacharyya(means[0], variances[0], means[1], variances[1])
    return float(np.sqrt(bd).sum())


def distance_matrix(models):
    """Eq. 3 distances between all pairs of ``M`` models: a symmetric ``(M, M)`` array."""
    means, variances = _stack(models)
    bd = _diagonal_bhattacharyya(means[:, None], variances[:, None], means[None], variances[None])
    return np.sqrt(bd).sum(axis=-1)
