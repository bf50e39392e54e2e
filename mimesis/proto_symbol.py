"""The proto-symbol space: HMMs placed as points by multidimensional scaling (Huang 2013 Eq. 4)."""

import numpy as np
from scipy.optimize import least_squares
from sklearn.base import BaseEstimator
from sklearn.manifold import MDS
from sklearn.utils.validation import check_is_fitted

from .checks import check_positive_integer
from .distance import distance_matrix, hmm_distance
from .interpolation import check_coefficients


class ProtoSymbolSpace(BaseEstimator):
    """Place HMMs as points whose Euclidean distances match their Eq. 3 distances.

    Metric MDS (SMACOF, ``sklearn.manifold.MDS`` on the precomputed distance
    matrix, started from classical MDS) minimises the squared mismatch between
    the HMM distances DB_ij and the Euclidean distances d_ij of the points; Huang
    Eq. 4 writes the criterion without the square, which we read as a typo.

    Parameters
    ----------
    n_components : int or None
        Dimension of the space, 1 to M - 1; default M - 1, in which M points can
        always be placed exactly (four need three, Huang Sec. III). More
        dimensions than M - 1 would carry nothing and raise ``ValueError`` in
        :meth:`fit`.
    random_state : int
        Seed passed to MDS.

    :meth:`fit` takes the anchors: ``models``, a sequence of fitted
    LeftToRightHMM (M >= 2, all with the same number of states and dimensions,
    no two at Eq. 3 distance 0: identical anchors would be one point, and a
    mixture of them ambiguous, so ``ValueError`` names the pair), and
    ``labels``, one hashable label per model.

    Attributes
    ----------
    models_ : list
        The anchors, in the order of ``labels_``.
    labels_ : list
        Their labels.
    distances_ : ndarray (M, M)
        Eq. 3 distances between the anchors.
    coordinates_ : ndarray (M, n_components)
        The proto symbols, in the order of ``labels``.
    points_ : dict
        Label -> ``(n_components,)`` coordinates.
    raw_stress_ : float
        sklearn's raw stress: half the sum over all ordered pairs of
        (DB_ij - d_ij)^2, i.e. the sum over unordered pairs.
    stress1_ : float
        Kruskal's normalised stress-1, sqrt(sum (DB_ij - d_ij)^2 / sum d_ij^2) over
        pairs (what sklearn returns with ``normalized_stress=True``): 0 is a
        perfect fit, 0.05 good, 0.2 poor.
    """

    def __init__(self, n_components=None, random_state=0):
        self.n_components = n_components
        self.random_state = random_state

    def fit(self, models, labels):
        """Place ``models`` (labelled ``labels``) by metric MDS on their Eq. 3 distances."""
        models, labels = list(models), list(labels)
        if len(models) < 2:
            raise ValueError(f"a proto-symbol space needs at least 2 models, got {len(models)}")
        if len(labels) != len(models):
            raise ValueError(f"got {len(labels)} labels for {len(models)} models")
        if len(set(labels)) != len(labels):
            raise ValueError(f"labels must be distinct, got {labels}")
        n_components = len(models) - 1 if self.n_components is None else self.n_components
        check_positive_integer("n_components", n_components)
        if n_components > len(models) - 1:
            raise ValueError(
                f"n_components = {n_components} exceeds M - 1 = {len(models) - 1}: "
                f"{len(models)} models span at most {len(models) - 1} dimensions"
            )
        distances = distance_matrix(models)
        same = np.argwhere(np.triu(distances == 0, k=1))
        if len(same):
            i, j = same[0]
            raise ValueError(
                f"models {labels[i]!r} and {labels[j]!r} are at Eq. 3 distance 0 "
                "(identical proto symbols): they would be one point of the space"
            )
        mds = MDS(n_components=n_components, metric_mds=True, metric="precomputed",
                  init="classical_mds", n_init=1, max_iter=3000, eps=1e-12,
                  normalized_stress=False, random_state=self.random_state)
        coordinates = mds.fit_transform(distances)
        upper = np.triu_indices(len(models), k=1)
        fitted = np.linalg.norm(coordinates[:, None] - coordinates[None], axis=-1)
        residual = distances[upper] - fitted[upper]
        self.models_, self.labels_ = models, labels
        self.distances_, self.coordinates_ = distances, coordinates
        self.raw_stress_ = float(mds.stress_)
        self.stress1_ = float(np.sqrt((residual**2).sum() / (fitted[upper] ** 2).sum()))
        self.points_ = dict(zip(labels, coordinates, strict=True))
        return self

    def locate(self, coefficients):
        """The point of the proto symbol interpolated with ``coefficients`` (one per anchor).

        The same linear combination of the anchors' coordinates as
        :func:`~mimesis.interpolation.interpolate` makes of their parameters.
        """
        check_is_fitted(self, "coordinates_")
        coefficients = check_coefficients(coefficients, len(self.models_))
        return coefficients @ self.coordinates_

    def embed(self, model):
        """Place any HMM by least squares on its Eq. 3 distances to the anchors.

        Minimises sum_j (||x - y_j|| - DB(model, anchor_j))^2 over x with
        ``scipy.optimize.least_squares``, started from the anchors' centroid
        weighted by inverse distance. Returns ``(n_components,)`` coordinates.
        """
        check_is_fitted(self, "coordinates_")
        targets = np.array([hmm_distance(model, anchor) for anchor in self.models_])
        if np.any(targets == 0):
            return self.coordinates_[np.argmin(targets)].copy()
        weights = 1.0 / targets
        start = weights @ self.coordinates_ / weights.sum()

        def residuals(x):
            return np.linalg.norm(self.coordinates_ - x, axis=1) - targets

        return least_squares(residuals, start, xtol=1e-12, ftol=1e-12).x
