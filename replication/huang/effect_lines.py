"""The line learned in a scenario and the paper's own, summarised in centimetres.

The rows of ``effect_lines.csv`` (Fig. 6 / 9): effect = a + b c_second over every
seed's points, beside the same line fitted to the paper's Table I (or III).
"""

from __future__ import annotations

from replication.huang.experiment import ScenarioResult
from replication.huang.paper import paper_effect, paper_table
from replication.huang.scenarios import SCENARIOS

CM = 100.0  #: centimetres per metre


def effect_summary(result: ScenarioResult) -> dict:
    """The learned line (Fig. 6 / 9) over every seed's points: effect = a + b c_second, in cm."""
    return _line_summary(result.scenario.name, f"c_{result.scenario.primitives[1]}",
                         result.effect, CM)


def paper_effect_summary(scenario_name: str) -> dict:
    """The same line fitted to the paper's Table I (or III), as :func:`effect_summary`."""
    number = SCENARIOS[scenario_name].tables[0]
    return _line_summary(scenario_name, f"c_{paper_table(number).labels[1]}",
                         paper_effect(number), 1.0)


def _line_summary(name, regressor, effect, to_cm):
    if effect is None:
        return {"scenario": name, "regressor": regressor, "points": 0, "intercept_cm": None,
                "slope_cm": None, "r2": None, "loo_rmse_cm": None}
    return {
        "scenario": name,
        "regressor": regressor,
        "points": len(effect.loo_predictions_),
        "intercept_cm": round(effect.intercept_ * to_cm, 2),
        "slope_cm": round(effect.coef_ * to_cm, 2),
        "r2": round(effect.r2_, 4),
        "loo_rmse_cm": round(effect.loo_rmse_ * to_cm, 2),
    }
