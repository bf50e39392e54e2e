"""The proto-symbol space: HMMs placed as points by multidimensional scaling (Huang 2013 Eq. 4)."""

import numpy as np
from scipy.optimize import least_squares
from sklearn.manifold import MDS

from .distance import distance_matrix, hmm_distance
from .hmm import check_positive_integer
from .interpolation import check_coefficients


class ProtoSymbolSpace:
    """Place HMMs as points whose Euclidean distances match their Eq. 3 distances.

    Metric MDS (SMACOF, ``sklearn.manifold.MDS`` on the precomputed distance
    matrix, started from classical MDS) minimises the squared mismatch between
    the HMM distances DB_ij and the Euclidean distances d_ij of the points; Huang
    Eq. 4 writes the criterion without the square, which we read as a typo.

    Parameters
    ----------
    models : sequence of fitted LeftToRightHMM
        The anchors, M >= 2, all with the same number of states and dimensions,
        no two at Eq. 3 distance 0 (identical anchors would be one point, and a
        mixture of them ambiguous: ``ValueError`` names the pair).
    labels : sequence
        One hashable label per model.
    n_components : int or None
        Dimension of the space, 1 to M - 1; default M - 1, in which M points can
        always be placed exactly (four need three, Huang Sec. III). More
        dimensions than M - 1 would carry nothing and raise ``ValueError``.
    random_state : int
        Seed passed to MDS.

    Attributes
    ----------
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

    def __init__(self, models, labels, n_components=None, random_state=0):
        self.models = list(models)
        self.labels = list(labels)
        if len(self.models) < 2:
            raise ValueError(f"a proto-symbol space needs at least 2 models, got "
                             f"{len(self.models)}")
        if len(self.labels) != len(self.models):
            raise ValueError(f"got {len(self.labels)} labels for {len(self.models)} models")
        if len(set(self.labels)) != len(self.labels):
            raise ValueError(f"labels must be distinct, got {self.labels}")
        self.n_components = len(self.models) - 1 if n_components is None else n_components
        check_positive_integer("n_components", self.n_components)
        if self.n_components > len(self.models) - 1:
            raise ValueError(
                f"n_components = {self.n_components} exceeds M - 1 = {len(self.models) - 1}: "
                f"{len(self.models)} models span at most {len(self.models) - 1} dimensions"
            )
        self.random_state = random_state
        self.distances_ = distance_matrix(self.models)
        same = np.argwhere(np.triu(self.distances_ == 0, k=1))
        if len(same):
            i, j = same[0]
            raise ValueError(
                f"models {self.labels[i]!r} and {self.labels[j]!r} are at Eq. 3 distance 0 "
                "(identical proto symbols): they would be one point of the space"
            )
        mds = MDS(n_components=self.n_components, metric_mds=True, metric="precomputed",
                  init="classical_mds", n_init=1, max_iter=3000, eps=1e-12,
                  normalized_stress=False, random_state=random_state)
        self.coordinates_ = mds.fit_transform(self.distances_)
        self.raw_stress_ = float(mds.stress_)
        upper = np.triu_indices(len(self.models), k=1)
        fitted = np.linalg.norm(self.coordinates_[:, None] - self.coordinates_[None], axis=-1)
        residual = self.distances_[upper] - fitted[upper]
        self.stress1_ = float(np.sqrt((residual**2).sum() / (fitted[upper] ** 2).sum()))
        self.points_ = dict(zip(self.labels, self.coordinates_, strict=True))

    def locate(self, coefficients):
        """The point of the proto symbol interpolated with ``coefficients`` (one per anchor).

        The same linear combination of the anchors' coordinates as
        :func:`~mimesis.interpolation.interpolate` makes of their parameters.
        """
        coefficients = check_coefficients(coefficients, len(self.models))
        return coefficients @ self.coordinates_

    def embed(self, model):
        """Place any HMM by least squares on its Eq. 3 distances to the anchors.

        Minimises sum_j (||x - y_j|| - DB(model, anchor_j))^2 over x with
        ``scipy.optimize.least_squares``, started from the anchors' centroid
        weighted by inverse distance. Returns ``(n_components,)`` coordinates.
        """
        targets = np.array([hmm_distance(model, anchor) for anchor in self.models])
        if np.any(targets == 0):
            return self.coordinates_[np.argmin(targets)].copy()
        weights = 1.0 / targets
        start = weights @ self.coordinates_ / weights.sum()

        def residuals(x):
            return np.linalg.norm(self.coordinates_ - x, axis=1) - targets

        return least_squares(residuals, start, xtol=1e-12, ftol=1e-12).x
