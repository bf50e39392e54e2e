"""Tables I-IV as rows: our values beside the paper's, for the book and for CSV files.

One function turns a :class:`~replication.experiments.ScenarioResult` into the
rows of the paper's training or testing table; the notebooks show those rows as
Markdown and :func:`write_csv` writes the same rows to ``data/results/``. Lengths
are in centimetres, as in the paper.
"""

from __future__ import annotations

import csv
from functools import partial
from pathlib import Path

import numpy as np

from mimesis import EffectModel
from replication.experiments import (
    SCENARIOS,
    TRIAL_SETTINGS,
    ScenarioResult,
    fk_value,
    measured,
)
from replication.paper import paper_table
from robot.grasp import Box, check_placement, run_trial

CM = 100.0  #: centimetres per metre


def _cm(value):
    return None if value is None else round(float(value) * CM, 1)


def _interval(confirmation):
    if confirmation is None or confirmation.interval is None:
        return "none"
    lo, hi = confirmation.interval
    return f"{lo * CM:.1f}-{hi * CM:.1f}"


def _mixture(primitives, coefficients):
    """The table columns of a mixture: one rounded coefficient per primitive."""
    return {f"c_{name}": round(float(c), 3) for name, c in zip(primitives, coefficients,
                                                             strict=True)}


def _excursions(motion):
    """The joint-limit excursions of a generated motion (clipped in MuJoCo), or "none"."""
    return "; ".join(str(v) for v in motion.violations) or "none"


def _trials(row):
    searches = [c for c in (row.size, row.height) if c is not None]
    return sum(c.trials for c in searches), sum(c.blind_trials for c in searches)


def training_rows(result: ScenarioResult) -> list[dict]:
    """Table I (size) or III (height): one dict per training mixture."""
    paper = paper_table(result.scenario.tables[0])
    rows = []
    for row, paper_value in zip(result.training, paper.values_cm, strict=True):
        trials, blind = _trials(row)
        entry = {
            **_mixture(result.scenario.primitives, row.motion.coefficients),
            "fk_estimate_cm": _cm(fk_value(result.scenario.quantity, row.estimate)),
            "width_interval_cm": _interval(row.size),
        }
        if result.scenario.quantity == "height":
            entry["height_interval_cm"] = _interval(row.height)
        entry.update({
            "ours_cm": _cm(measured(row)),
            "paper_cm": float(paper_value),
            "trials": trials,
            "blind_trials": blind,
            "limit_excursions": _excursions(row.motion),
        })
        rows.append(entry)
    return rows


def testing_rows(result: ScenarioResult) -> list[dict]:
    """Table II (size) or IV (height): one dict per untrained target."""
    first, second = result.scenario.primitives
    paper = paper_table(result.scenario.tables[1])
    rows = []
    for row, paper_c in zip(result.testing, paper.coefficients, strict=True):
        trials, blind = _trials(row)
        trial = row.trial
        rows.append({
            "paper_target_cm": _cm(row.paper_target),
            "target_cm": _cm(row.target),
            **_mixture((first, second), row.motion.coefficients),
            f"paper_c_{first}": float(paper_c[0]),
            f"paper_c_{second}": float(paper_c[1]),
            "fk_estimate_cm": _cm(fk_value(result.scenario.quantity, row.estimate)),
            "outcome": "no width held" if trial is None else trial.reason,
            "lift_cm": None if trial is None or not np.isfinite(trial.lift) else _cm(trial.lift),
            "interval_cm": _interval(row.size if result.scenario.quantity == "size"
                                     else row.height),
            "trials": trials + (trial is not None),
            "blind_trials": blind,
            "limit_excursions": _excursions(row.motion),
        })
    return rows


def effect_summary(result: ScenarioResult) -> dict:
    """The learned line (Fig. 6 / 9): effect = intercept + slope * c_second, in cm."""
    return _line_summary(result.scenario.name, f"c_{result.scenario.primitives[1]}",
                         result.effect, CM)


def paper_effect_summary(scenario_name: str) -> dict:
    """The same line fitted to the paper's Table I (or III), as :func:`effect_summary`."""
    training = paper_table(SCENARIOS[scenario_name].tables[0])
    effect = EffectModel().fit(training.coefficients, training.values_cm)
    return _line_summary(scenario_name, f"c_{training.labels[1]}", effect, 1.0)


def _line_summary(name, regressor, effect: EffectModel, to_cm):
    return {
        "scenario": name,
        "regressor": regressor,
        "intercept_cm": round(effect.intercept_ * to_cm, 2),
        "slope_cm": round(effect.coef_ * to_cm, 2),
        "r2": round(effect.r2_, 4),
        "loo_rmse_cm": round(effect.loo_rmse_ * to_cm, 2),
    }


def write_csv(path, rows: list[dict]) -> Path:
    """Write ``rows`` (dicts with the same keys) to ``path`` as CSV; returns the path."""
    if not rows:
        raise ValueError(f"no rows to write to {path}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return path


def paper_self_check(scenario_name: str) -> list[dict]:
    """The paper checked against itself: its testing table recomputed from its training table.

    The same :class:`~mimesis.EffectModel` the pipeline uses is fitted to the
    paper's Table I (or III); its inverse query gives the coefficients for the
    paper's Table II (or IV) targets, beside the coefficients the paper printed.
    """
    scenario = SCENARIOS[scenario_name]
    training, testing = (paper_table(n) for n in scenario.tables)
    effect = EffectModel().fit(training.coefficients, training.values_cm)
    first, second = training.labels
    rows = []
    for target, printed, recomputed in zip(testing.values_cm, testing.coefficients,
                                           effect.inverse(testing.values_cm), strict=True):
        rows.append({
            "target_cm": float(target),
            f"paper_c_{first}": float(printed[0]),
            f"paper_c_{second}": float(printed[1]),
            "paper_sum": round(float(printed.sum()), 3),
            f"refit_c_{first}": round(float(recomputed[0]), 3),
            f"refit_c_{second}": round(float(recomputed[1]), 3),
            f"difference_c_{second}": round(float(printed[1] - recomputed[1]), 3),
        })
    return rows


def width_scan(row, widths, pool=None) -> list:
    """The blind alternative to the search: one trial of a row's motion at every width (m).

    The box is centred at the row's FK ``estimate.box_centre`` with the trial settings
    of the experiments; returns one :class:`~robot.grasp.TrialResult` per width. Widths
    that cannot be placed there raise (see :func:`robot.grasp.check_placement`). Shows
    whether the widths a motion lifts form one interval, as the search assumes.
    """
    widths = np.asarray(widths, dtype=float)
    centre = np.asarray(row.estimate.box_centre, dtype=float)
    boxes = [Box.of_width(w) for w in widths]
    for box in boxes:
        check_placement(box, centre)
    trial = partial(run_trial, settings=TRIAL_SETTINGS)
    args = ([row.motion.trajectory] * len(boxes), [row.motion.times] * len(boxes), boxes,
            [centre] * len(boxes))
    return list(map(trial, *args) if pool is None else pool.map(trial, *args))


def success_runs(values, results) -> list[tuple[float, float]]:
    """The maximal runs of consecutive successes: ``(first, last)`` values of each run.

    ``values`` are sorted grid values and ``results`` their trial results; one run means
    the successes form one interval.
    """
    runs = []
    start = None
    for k, (value, result) in enumerate(zip(values, results, strict=True)):
        if result.success and start is None:
            start = value
        if start is not None and (not result.success or k == len(values) - 1):
            runs.append((float(start), float(value if result.success else values[k - 1])))
            start = None
    return runs


def scenario_facts(result: ScenarioResult) -> dict:
    """The numbers chapter 8's summary states about one scenario (lengths in cm).

    ``held``: training motions with a confirmed effect, of ``n_training``;
    ``monotone``: the confirmed effects change monotonically with c_2 (held rows only);
    ``lifted``: test motions that lifted their target box, of ``n_testing``;
    ``fk_shortfall_cm``: mean of confirmed minus FK estimate over the held training rows;
    ``test_error_cm``: largest |confirmed - target| over the test rows with a confirmation.
    """
    quantity = result.scenario.quantity
    held = [r for r in result.training if measured(r) is not None]
    c2 = np.array([r.motion.coefficients[1] for r in held])
    effect = np.array([measured(r) for r in held])[np.argsort(c2)]
    steps = np.diff(effect)
    fk = np.array([fk_value(quantity, r.estimate) for r in held])
    confirmed_tests = [(measured(r), r.target) for r in result.testing if measured(r) is not None]
    return {
        "scenario": result.scenario.name,
        "n_training": len(result.training),
        "held": len(held),
        "monotone": bool(np.all(steps >= 0) or np.all(steps <= 0)),
        "n_testing": len(result.testing),
        "lifted": sum(r.trial is not None and r.trial.success for r in result.testing),
        "fk_shortfall_cm": round(float(np.mean(np.array([measured(r) for r in held]) - fk))
                                 * CM, 1),
        "test_error_cm": (None if not confirmed_tests else
                          round(max(abs(m - t) for m, t in confirmed_tests) * CM, 1)),
    }
