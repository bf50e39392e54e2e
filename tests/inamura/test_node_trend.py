"""The E_theta-against-N summary of chapter 10 on rows whose answer is known."""

import numpy as np
import pytest

from replication.inamura.node_trend import BUMP, node_trend, trend_text

NODES = tuple(range(BUMP - 2, BUMP + 4))
SEEDS = (0, 1, 2)


def rows(error):
    return [{"nodes": n, "seed": s, "e_theta": error(n, s)} for n in NODES for s in SEEDS]


def test_a_falling_curve_with_a_constant_seed_offset():
    trend = node_trend(rows(lambda n, s: 1.0 / n + 0.01 * s), NODES, SEEDS)
    assert trend.mean == pytest.approx({n: 1.0 / n + 0.01 for n in NODES})
    assert trend.sd == pytest.approx({n: 0.01 for n in NODES})  # std of 0, .01, .02, ddof 1
    assert trend.spread == pytest.approx(0.01)
    assert trend.rho < 0
    assert trend.n_lower == len(NODES) - 1 and trend.rises == [0, 0, 0]
    first = NODES[0]
    assert trend.largest_drop == pytest.approx((1 / first - 1 / (first + 1), first, first + 1))
    assert trend.lowest == NODES[-1]
    assert trend.n_small_steps == sum(1 / n - 1 / (n + 1) < 0.01 for n in NODES[:-1])


def test_rank_correlation_is_the_correlation_of_the_ranks():
    rng = np.random.default_rng(0)
    noise = {(n, s): rng.normal() for n in NODES for s in SEEDS}
    data = rows(lambda n, s: noise[n, s])
    ranks = np.argsort(np.argsort([r["e_theta"] for r in data]))
    nodes = np.array([r["nodes"] for r in data])
    node_ranks = np.array([np.mean(np.flatnonzero(np.sort(nodes) == n)) for n in nodes])
    assert node_trend(data, NODES, SEEDS).rho == pytest.approx(
        np.corrcoef(node_ranks, ranks)[0, 1])


def test_the_bump_and_one_seeds_rises():
    nodes = tuple(range(BUMP - 2, BUMP + 4))

    def error(n, s):
        return 1.0 - 0.01 * n + (0.05 if n == BUMP + 1 else 0.0) + (0.02 * (n % 2) if s else 0)

    trend = node_trend([{"nodes": n, "seed": s, "e_theta": error(n, s)} for n in nodes
                        for s in SEEDS], nodes, SEEDS)
    assert trend.bump == pytest.approx(0.04 + 0.02 * 2 / 3 * ((BUMP + 1) % 2 - BUMP % 2))
    assert trend.rises[0] == 1  # seed 0: the bump only
    assert trend.below == pytest.approx(np.mean([error(n, s) for n in nodes if n <= BUMP
                                                 for s in SEEDS]))
    assert "From 24 to 25 nodes the mean changes by" in trend_text(trend)[0]


def test_a_missing_row_or_bump_is_named():
    data = rows(lambda n, s: 1.0 / n)
    with pytest.raises(ValueError, match=rf"\({NODES[0]}, 0\)"):
        node_trend(data[1:], NODES, SEEDS)
    with pytest.raises(ValueError, match="must hold the paper's bump"):
        node_trend(data, NODES[:2], SEEDS)
