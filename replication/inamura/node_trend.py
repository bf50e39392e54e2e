"""How E_theta changes with the number of nodes (chapter 10, Sec. 5.4): the trend and its noise.

The rows are one study of :func:`replication.inamura.nodes.nodes_rows` (one generator, one
data split): ``{"nodes", "seed", "e_theta"}`` with E_theta in radians, every N of
``nodes`` with every seed of ``seeds``. The summary puts the paper's reading (a bump
from 24 to 25 nodes, :data:`BUMP`) beside the sampling spread over seeds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import spearmanr

from replication.inamura.nodes import NODES, SEEDS

#: The paper's bump: its Fig. 8 rises from 24 to 25 nodes ("the stochastic process of HMMs").
BUMP = 24


@dataclass(frozen=True)
class NodeTrend:
    """E_theta (rad) against N over seeds.

    ``mean`` and ``sd`` (ddof 1) by N; ``rho``: Spearman's rank correlation of N and
    E_theta over every row; ``below`` / ``above``: the mean over N < BUMP + 1 and over
    N >= BUMP + 1; ``bump``: the mean at BUMP + 1 minus that at BUMP; ``spread``: the
    median of ``sd`` over N; ``lowest``: the N of the lowest mean; ``steps``: the
    changes of the mean from each N to the next; ``rises``: per seed, how many of its
    own steps rise.
    """

    mean: dict
    sd: dict
    rho: float
    below: float
    above: float
    bump: float
    spread: float
    lowest: int
    steps: np.ndarray
    rises: list

    @property
    def n_lower(self) -> int:
        """Steps that lower the mean."""
        return int((self.steps < 0).sum())

    @property
    def largest_drop(self) -> tuple[float, int, int]:
        """``(drop, N, N + 1)``: the largest fall of the mean (rad, positive) and where."""
        k = int(np.argmin(self.steps))
        nodes = list(self.mean)
        return -self.steps.min(), nodes[k], nodes[k + 1]

    @property
    def n_small_steps(self) -> int:
        """Steps smaller in size than the median sampling spread."""
        return int((np.abs(self.steps) < self.spread).sum())


def node_trend(rows, nodes=NODES, seeds=SEEDS) -> NodeTrend:
    """The :class:`NodeTrend` of ``rows``; a ``ValueError`` naming an N or seed they lack.

    ``nodes`` must hold the paper's bump, :data:`BUMP` and the N after it.
    """
    if not {BUMP, BUMP + 1} <= set(nodes):
        raise ValueError(f"node_trend: nodes {tuple(nodes)} must hold the paper's bump, "
                         f"{BUMP} and {BUMP + 1}")
    found = {(r["nodes"], r["seed"]) for r in rows}
    missing = [(n, s) for n in nodes for s in seeds if (n, s) not in found]
    if missing:
        raise ValueError(f"node_trend: no row for (nodes, seed) {missing[:3]} "
                         f"({len(missing)} missing)")
    n_of = np.array([r["nodes"] for r in rows])
    errors = np.array([r["e_theta"] for r in rows])
    seed_of = np.array([r["seed"] for r in rows])
    mean = {int(n): errors[n_of == n].mean() for n in nodes}
    sd = {int(n): errors[n_of == n].std(ddof=1) for n in nodes}
    steps = np.diff([mean[n] for n in nodes])
    rises = [int((np.diff([errors[(n_of == n) & (seed_of == s)][0] for n in nodes]) > 0).sum())
             for s in seeds]
    return NodeTrend(mean=mean, sd=sd, rho=spearmanr(n_of, errors).statistic,
                     below=errors[n_of < BUMP + 1].mean(), above=errors[n_of >= BUMP + 1].mean(),
                     bump=mean[BUMP + 1] - mean[BUMP], spread=np.median(list(sd.values())),
                     lowest=min(mean, key=mean.get), steps=steps, rises=rises)


def trend_text(trend: NodeTrend) -> list[str]:
    """Chapter 10's three paragraphs on ``trend``, every number computed."""
    first, last = min(trend.mean), max(trend.mean)
    drop, start, end = trend.largest_drop
    n = len(trend.steps)
    return [
        f"E_theta falls from {trend.mean[first]:.3f} rad at {first} nodes to "
        f"{trend.mean[last]:.3f} rad at {last} (mean over seeds; Spearman rho between N and "
        f"E_theta {trend.rho:.2f}). Mean over N < {BUMP + 1}: {trend.below:.3f} rad, over "
        f"N >= {BUMP + 1}: {trend.above:.3f} rad. From {BUMP} to {BUMP + 1} nodes the mean "
        f"changes by {trend.bump:+.3f} rad; the sampling spread (standard deviation over "
        f"seeds) is {trend.spread:.3f} rad in the median over N. The lowest mean is at "
        f"{trend.lowest} nodes.",
        f"Of the {n} steps from N to N + 1, {trend.n_lower} lower the mean error; the largest "
        f"drop is {drop:.3f} rad, from {start} to {end} nodes. {trend.n_small_steps} of the "
        f"{n} steps are smaller than the median sampling spread.",
        f"One seed's curve alone (one run per N, as in the paper's Fig. 8) rises at "
        f"{min(trend.rises)} to {max(trend.rises)} of its {n} steps, depending on the seed.",
    ]
