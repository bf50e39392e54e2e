"""The mimesis loop of chapter 12 summarised: by stretch of loops, streaks, and the sweep.

``rows`` are :func:`replication.inamura.development_study.loop_rows` (one dict per loop,
in loop order from 0: ``accepted``, ``within_limit_fraction``, ``max_knee_deg``,
``e_theta`` (rad), ``R`` (nats), ``database_size``); ``runs`` are
:func:`replication.inamura.loop_sweep.sweep`'s rows.
"""

from __future__ import annotations

import numpy as np

from replication.inamura.development_study import target_elements

#: Loops per stretch in the chapter's table, and at each end of the run.
STRETCH = 10


def stretch_rows(rows, stretch=STRETCH) -> list[tuple]:
    """One row per ``stretch`` loops: loops, accepted, mean within-limit fraction, median
    largest knee (deg), mean E_theta (rad), mean R (nats), stepping motions in D at its end."""
    table = []
    for start in range(0, len(rows), stretch):
        chosen = [r for r in rows if r["loop"] in range(start, start + stretch)]
        table.append((f"{start}-{start + stretch - 1}", sum(r["accepted"] for r in chosen),
                      np.mean([r["within_limit_fraction"] for r in chosen]),
                      np.median([r["max_knee_deg"] for r in chosen]),
                      np.mean([r["e_theta"] for r in chosen]), np.mean([r["R"] for r in chosen]),
                      chosen[-1]["database_size"]))
    return table


def streaks(rows) -> tuple[int, int | None]:
    """``(longest run of rejected loops, first loop from which every loop accepts)``; the
    second is None when the last loop rejects."""
    run, longest = 0, 0
    for r in rows:
        run = 0 if r["accepted"] else run + 1
        longest = max(longest, run)
    first = next((r["loop"] for r in rows if all(q["accepted"] for q in rows[r["loop"]:])),
                 None)
    return longest, first


def ends(rows, key="within_limit_fraction", stretch=STRETCH) -> tuple[float, float]:
    """The mean of ``key`` over the first and over the last ``stretch`` loops."""
    values = [r[key] for r in rows]
    return np.mean(values[:stretch]), np.mean(values[-stretch:])


def judged(records, accepted: bool) -> tuple[int, float]:
    """``(count, mean E_theta in rad)`` of the loop records accepted (or rejected); NaN
    for no record."""
    values = [r.judgement.e_theta for r in records if r.accepted == accepted]
    return (len(values), float(np.mean(values)) if values else float("nan"))


def distance_to_human(elements, reference) -> np.ndarray:
    """Degrees from each stepping element (:func:`~replication.inamura.development_study.
    target_elements`) to the nearest frame of ``reference`` ``(T, 20)`` rad, over 20 joints."""
    points = target_elements(elements)
    return np.rad2deg(np.linalg.norm(points[:, None] - reference[None], axis=2).min(axis=1))


def sweep_text(runs) -> str:
    """The paragraph on the loop sweep: how the within-limit fraction and R change from the
    first loops to the last, what the loop's own proto symbols add, the databases' sizes."""
    gain = np.array([r["R_last"] - r["R_first"] for r in runs])
    self_part = np.array([r["R_last"] - r["R_observed_last"] for r in runs])
    within_gain = np.array([r["within_last"] - r["within_first"] for r in runs])
    return (
        f"Over the {len(runs)} runs: the within-limit fraction changes by "
        f"{within_gain.min():+.2f} to {within_gain.max():+.2f} (median "
        f"{np.median(within_gain):+.2f}) from the first 10 loops to the last; R by "
        f"{gain.min():+.0f} to {gain.max():+.0f} nats (median {np.median(gain):+.0f}). Of the "
        f"last 10 loops' R, the proto symbols retrained on the loop's own motions add "
        f"{self_part.min():+.0f} to {self_part.max():+.0f} nats (median "
        f"{np.median(self_part):+.0f}) over the R the same motions get from "
        f"$\\mathcal{{D}}^0$'s proto symbols, trained on observed motions only. The final "
        f"databases hold {min(r['self'] for r in runs)}-{max(r['self'] for r in runs)} self "
        f"against {runs[0]['observed']} observed stepping motions.")
