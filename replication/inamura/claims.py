"""The Inamura paper's claims, judged by rules fixed before the runs: ``claims.csv``.

Each claim is judged per *case* (a fold, a run, a behaviour and seed); the
verdict is ``holds (k of n)`` when every case passes, ``does not hold (k of n)``
otherwise, and ``not testable: <why>`` when the results it needs were not
computed. The rules below were written (with this docstring) before any of the
numbers they judge were computed; the thresholds are those of the design aid's
acceptance checks (``inamura-spec.md`` Sec. 9), themselves fixed before the
first chapter ran, and none was changed after. (Issue 25, which asked for this table,
had already quoted some earlier numbers: the known-only codebook's unknown R, the
nodes' Spearman rho on the post-hoc codebook, the GA's gaps; the rules are the design
aid's, not fitted to them.)

1. **Every known behaviour is recognised** (Sec. 5.1). A fold passes when each of
   its six known held-out inputs is labelled as itself. Per codebook.
2. **The unknown's R is below a tenth of every known R, and its row is flat**
   (Table 1: 11 against 1374-3485, the row within 5 %). A fold passes when the
   unknown input's R < min(known R of the fold) / 10 *and* its six scores have
   (max - min) / |mean| <= 0.1. Per codebook.
3. **E_theta decreases with the nodes, with a drop near 25** (Sec. 5.4, Fig. 8).
   Per generator and data: passes when Spearman's rho between N and E_theta (every
   N and seed) is <= -0.7 *and* the largest fall of the seed-mean curve between
   consecutive N ends at 23 <= N <= 27 (the paper's 24 -> 25, within two nodes).
   One case per (generator, data).
4. **GA generation beats averaging in log P** (Sec. 3.3). A (behaviour, seed)
   pair passes when the GA's forward log P(O) exceeds that of the averaged
   motion's labels for the same behaviour and seed; the claim holds when at least
   80 % of the pairs pass (so this one is ``holds (k of n)`` also for k < n).
   Per GA variant (as built, and each ablation of ``ga_ablation.csv``).
5. **After the loop more generated frames are inside the knee limit, while
   held-out recognition holds** (Sec. 5.3). A loop run passes when the mean
   within-limit fraction of its last 10 loops exceeds that of its first 10 *and*
   every held-out human recording is recognised as its own behaviour by the
   models after the loop. Per run (seed, V_th).
6. **Area B gains elements** (Fig. 6 -> 7). A run passes when, on both legs,
   area B holds more of the stepping elements after the loop than at t = 0.

The ``ours`` column states what was measured, with the numbers the verdict
reads. The chapters' prose is built from these rows.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

from replication.inamura.command import RESULTS_DIR
from replication.inamura.nodes import nodes_rows
from replication.inamura.results import all_folds
from replication.pipeline.output import check_out_dir, csv_writer, write_results
from robot.whole_body import KNOWN, UNKNOWN, load_all

#: Claim 2's bounds: R ratio and flatness.
R_RATIO = 10.0
FLATNESS = 0.1
#: Claim 3's bounds.
RHO_MAX = -0.7
DROP_WINDOW = (23, 27)
#: Claim 4's share of pairs.
GA_SHARE = 0.8
#: Claim 5's blocks of loops.
LOOP_BLOCK = 10
#: What the codebooks are called in ``claims.csv``.
CODEBOOK_NAMES = {"known": "per-behaviour codebook (headline)",
                  "shared": "shared codebook (one CHMM over D)",
                  "observed": "post-hoc codebook (unknown's elements included)"}
#: The files of the other studies the claims read, from the same folder.
STUDY_FILES = ("generation.csv", "ga_ablation.csv", "development_runs.csv")


def verdict(passed, total, share=1.0):
    """``holds (k of n)`` if k >= ``share`` x n, else ``does not hold (k of n)``."""
    if total == 0:
        raise ValueError("a verdict needs at least one case")
    word = "holds" if passed >= share * total - 1e-12 else "does not hold"
    return f"{word} ({passed} of {total})"


def not_testable(reason):
    return f"not testable: {reason}"


def _row(scenario, claim, ours, judged):
    return {"scenario": scenario, "claim": claim, "ours": ours, "verdict": judged}


def recognised(folds):
    """``(passed folds, folds, known inputs right, known inputs)`` of claim 1."""
    hits = [[label == b for b, label in zip(f.inputs, f.labels, strict=True) if b in KNOWN]
            for f in folds]
    return sum(all(h) for h in hits), len(folds), sum(map(sum, hits)), sum(map(len, hits))


def unknown_row(fold):
    """``(R ratio, flatness)`` of a fold's unknown input: min known R / its R, and
    (max - min) / |mean| of its scores (ratio inf when its R is 0)."""
    k = fold.inputs.index(UNKNOWN)
    known = np.array([r for b, r in zip(fold.inputs, fold.R, strict=True) if b in KNOWN])
    row = fold.log_likelihoods[k]
    ratio = np.inf if fold.R[k] == 0 else known.min() / fold.R[k]
    return float(ratio), float(np.ptp(row) / abs(row.mean()))


def unknown_passes(fold):
    ratio, flat = unknown_row(fold)
    return ratio > R_RATIO and flat <= FLATNESS


def nodes_trend(rows):
    """``(rho, N ending the largest fall of the seed-mean curve, seed means {N: E})``."""
    nodes = np.array([r["nodes"] for r in rows])
    errors = np.array([r["e_theta"] for r in rows], dtype=float)
    grid = np.unique(nodes)
    if len(grid) < 3:
        raise ValueError(f"the nodes trend needs at least 3 node counts, got {grid.tolist()}")
    mean = np.array([errors[nodes == n].mean() for n in grid])
    steps = np.diff(mean)
    return (float(spearmanr(nodes, errors).statistic), int(grid[int(np.argmin(steps)) + 1]),
            dict(zip(grid.tolist(), mean.tolist(), strict=True)))


def nodes_passes(rho, drop_at):
    return rho <= RHO_MAX and DROP_WINDOW[0] <= drop_at <= DROP_WINDOW[1]


def ga_pairs(rows, method="ga", against="averaging"):
    """``(pairs where method's log P > against's, pairs)`` over (behaviour, seed)."""
    other = {(r["behaviour"], str(r["seed"])): float(r["log_likelihood"])
             for r in rows if r["method"] == against}
    mine = [(float(r["log_likelihood"]), other[(r["behaviour"], str(r["seed"]))])
            for r in rows if r["method"] == method
            and (r["behaviour"], str(r["seed"])) in other]
    return sum(a > b for a, b in mine), len(mine)


def loop_passes(run):
    """Claim 5 for one row of ``development_runs.csv``."""
    return (float(run["within_last"]) > float(run["within_first"])
            and int(run["held_out_recognised"]) == int(run["held_out"]))


def area_passes(run):
    """Claim 6 for one row of ``development_runs.csv``."""
    return all(int(run[f"area_b_end_{s}"]) > int(run[f"area_b_start_{s}"]) for s in "lr")


def _recognition_rows(folds_by_codebook):
    rows = []
    for codebook, folds in folds_by_codebook.items():
        name = CODEBOOK_NAMES[codebook]
        passed, n, right, known = recognised(folds)
        rows.append(_row(name, "every known behaviour is recognised",
                         f"{right} of {known} known held-out inputs recognised over {n} folds",
                         verdict(passed, n)))
        cases = [unknown_row(f) for f in folds]
        labels = sorted({f.labels[f.inputs.index(UNKNOWN)] for f in folds})
        rows.append(_row(
            name, "the unknown's R is below a tenth of every known R, and its row is flat",
            f"min known R / unknown R {min(c[0] for c in cases):.1f}-"
            f"{max(c[0] for c in cases):.1f} (needs > {R_RATIO:g}), flatness "
            f"{min(c[1] for c in cases):.3f}-{max(c[1] for c in cases):.3f} (needs <= "
            f"{FLATNESS:g}); unknown taken for {', '.join(labels)}",
            verdict(sum(unknown_passes(f) for f in folds), len(folds))))
    return rows


def _nodes_rows(nodes):
    rows = []
    cases = sorted({(r["generator"], r["data"]) for r in nodes})
    for generator, data in cases:
        chosen = [r for r in nodes if (r["generator"], r["data"]) == (generator, data)]
        rho, drop_at, mean = nodes_trend(chosen)
        rows.append(_row(f"nodes, {generator}, {data} recordings",
                         "E_theta decreases with the nodes, with a drop near 25",
                         f"Spearman rho {rho:.2f} (needs <= {RHO_MAX:g}); largest fall of the "
                         f"seed mean ends at N = {drop_at} (needs {DROP_WINDOW[0]}-"
                         f"{DROP_WINDOW[1]}); mean E_theta {mean[min(mean)]:.3f} rad at "
                         f"{min(mean)} nodes, {mean[max(mean)]:.3f} at {max(mean)}",
                         verdict(int(nodes_passes(rho, drop_at)), 1)))
    return rows


def _ga_rows(generation, ablation):
    claim = "GA generation beats averaging in log P"
    if generation is None:
        return [_row("GA as built", claim, "", not_testable("generation.csv not computed"))]
    k, n = ga_pairs(generation)
    rows = [_row("GA as built", claim, f"GA above averaging in {k} of {n} (behaviour, seed) "
                 f"pairs (needs {100 * GA_SHARE:.0f} %)", verdict(k, n, GA_SHARE))]
    if ablation is None:
        return rows + [_row("GA ablations", claim, "",
                            not_testable("ga_ablation.csv not computed"))]
    averaging = [r for r in generation if r["method"] == "averaging"]
    for variant in dict.fromkeys(r["method"] for r in ablation):
        k, n = ga_pairs(ablation + averaging, method=variant)
        rows.append(_row(f"GA ablation: {variant}", claim,
                         f"above averaging in {k} of {n} pairs", verdict(k, n, GA_SHARE)))
    return rows


def _loop_rows(runs):
    claims = ("after the loop, more generated frames are inside the knee limit while held-out "
              "recognition holds", "area B gains elements")
    if runs is None:
        return [_row("mimesis loop", c, "", not_testable("development_runs.csv not computed"))
                for c in claims]
    scenario = (f"mimesis loop, {len(runs)} runs (seeds "
                f"{', '.join(sorted({r['seed'] for r in runs}, key=int))}; V_th "
                f"{', '.join(sorted({r['v_threshold'] for r in runs}, key=float))})")
    within = ", ".join(f"{float(r['within_first']):.2f} -> {float(r['within_last']):.2f}"
                       for r in runs)
    held = ", ".join(f"{r['held_out_recognised']}/{r['held_out']}" for r in runs)
    areas = ", ".join(f"l {r['area_b_start_l']}->{r['area_b_end_l']} r {r['area_b_start_r']}->"
                      f"{r['area_b_end_r']}" for r in runs)
    return [_row(scenario, claims[0], f"within-limit fraction, first {LOOP_BLOCK} -> last "
                 f"{LOOP_BLOCK} loops: {within}; held-out recordings recognised: {held}",
                 verdict(sum(map(loop_passes, runs)), len(runs))),
            _row(scenario, claims[1], f"stepping elements in area B, t = 0 -> after: {areas}",
                 verdict(sum(map(area_passes, runs)), len(runs)))]


def claim_rows(folds_by_codebook, nodes, studies):
    """The rows of ``claims.csv``: ``scenario, claim, ours, verdict``.

    ``folds_by_codebook``: ``{codebook: [Fold]}`` of the discrete variants;
    ``nodes``: the rows of ``nodes.csv``; ``studies``: ``{file name: rows or None}``
    for :data:`STUDY_FILES` (:func:`read_study_files`).
    """
    return (_recognition_rows(folds_by_codebook) + _nodes_rows(nodes)
            + _ga_rows(studies.get("generation.csv"), studies.get("ga_ablation.csv"))
            + _loop_rows(studies.get("development_runs.csv")))


def read_study_files(folder):
    """``{name: rows (dicts of strings) or None if absent}`` for :data:`STUDY_FILES`."""
    out = {}
    for name in STUDY_FILES:
        path = Path(folder) / name
        if path.exists():
            with open(path, newline="") as f:
                out[name] = list(csv.DictReader(f))
        else:
            out[name] = None
    return out


def compute(out_dir=RESULTS_DIR, data=None):
    """The rows of ``claims.csv`` from the (cached) folds and nodes studies and the study
    files in ``out_dir``."""
    data = load_all(KNOWN + (UNKNOWN,)) if data is None else data
    folds = {codebook: fs for (model, codebook), fs in all_folds(data).items()
             if model == "discrete"}
    return claim_rows(folds, nodes_rows(data), read_study_files(out_dir))


def write(out_dir=RESULTS_DIR):
    """Write ``claims.csv`` under ``out_dir`` (after the files it reads); returns its path."""
    out_dir = check_out_dir(out_dir)
    path, = write_results(out_dir, {"claims.csv": csv_writer(compute(out_dir))})
    return path


def read_claims(folder=RESULTS_DIR):
    """The rows of ``claims.csv`` in ``folder`` (dicts of strings), for the chapters."""
    with open(Path(folder) / "claims.csv", newline="") as f:
        return list(csv.DictReader(f))


def floor_summary(folds):
    """``{input: (own, others)}``: the median over folds of the floor's share of the input's
    score under its own proto-symbol (the best one for the unknown input) and under the
    others (median over them), from ``Fold.floor_shares``."""
    out = {}
    for k, b in enumerate(folds[0].inputs):
        own, others = [], []
        for f in folds:
            j = (f.proto_symbols.index(b) if b in f.proto_symbols
                 else int(np.argmax(f.log_likelihoods[k])))
            own.append(f.floor_shares[k, j])
            others.append(np.median(np.delete(f.floor_shares[k], j)))
        out[b] = (float(np.median(own)), float(np.median(others)))
    return out
