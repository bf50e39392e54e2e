"""What chapter 13 reads from the instruction sessions and the four-way grid.

Pure functions of what :mod:`replication.beyond.instructions` and
:mod:`replication.beyond.four_way` compute: the point of a mixture in the proto-symbol
space of all four primitives, the sessions' summary and the variants' counts, and the
four-way tests grouped by target box. None of them is cached or in a cached result's key.
"""

from __future__ import annotations

import warnings

import numpy as np

from replication.beyond.four_way import CORNERS


def space_point(space, primitives, coefficients) -> np.ndarray:
    """The point (3,) in ``space`` (a :class:`~mimesis.ProtoSymbolSpace` fitted on the four
    :data:`~replication.beyond.four_way.CORNERS`, in that order) of a mixture of some of
    them: ``coefficients`` (one per name of ``primitives``), zero for the others. Mixtures
    past a primitive (a negative coefficient) are placed as the line extends, silently."""
    full = np.zeros(len(CORNERS))
    for name, c in zip(primitives, coefficients, strict=True):
        if name not in CORNERS:
            raise ValueError(f"{name!r} is not a primitive of the four-way space {CORNERS}")
        full[CORNERS.index(name)] = c
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return space.locate(full)


def mixture_points(space, result) -> tuple[np.ndarray, np.ndarray]:
    """The distinct training and testing mixtures of a scenario's
    :class:`~replication.huang.experiment.ScenarioResult` as points of ``space``:
    ``(n_train, 3)`` and ``(n_test, 3)`` arrays (testing mixtures rounded to 6 decimals)."""
    primitives = result.scenario.primitives
    train = [space_point(space, primitives, c)
             for c in dict.fromkeys(tuple(r.motion.coefficients) for r in result.training)]
    test = [space_point(space, primitives, c) for c in dict.fromkeys(
        tuple(np.round(r.motion.coefficients, 6)) for r in result.testing)]
    return np.array(train).reshape(-1, 3), np.array(test).reshape(-1, 3)


def session_path(space, session) -> np.ndarray:
    """The points (n_attempts, 3) of a session's attempts in ``space``, in order."""
    return np.array([space_point(space, session.space.names, a.coefficients)
                     for a in session.attempts]).reshape(-1, 3)


def sessions_text(sessions) -> str:
    """The sentence on which sessions (``{key: Session}``) lift their box, and where."""
    lifted = [s for s in sessions.values() if s.attempts and s.attempts[-1].trial.success]
    ends = []
    for s in lifted:
        last = s.attempts[-1]
        mixture = ", ".join(f"{x:.3f}" for x in last.coefficients)
        ends.append(f"'{s.name}' with {s.effect_model} steps ({s.success_test}) at attempt "
                    f"{last.attempt}, c = ({mixture})"
                    + (", past the demonstrated primitive" if last.coefficients.min() < 0
                       else ""))
    return f"{len(lifted)} of {len(sessions)} sessions lift the box: " + "; ".join(ends) + "."


def variants_lines(variants) -> list[str]:
    """One line per lifting session of ``variants`` (``{(session, effect model, test):
    [(variant name, TrialResult), ...]}``): under how many physics variants it still lifts."""
    lines = []
    for key, results in variants.items():
        held = [name for name, r in results if r.success]
        lines.append(f"{key[0]}, {key[1]} steps, {key[2]}: the lifting attempt also lifts "
                     f"under {len(held)} of {len(results)} variants "
                     f"({', '.join(held) or 'none'})")
    return lines


def tests_by_target(tests) -> dict:
    """The four-way test trials grouped by target box: ``{(width, height) rounded to 6
    decimals (m): {regressor: BoxTrial}}``, in the order the targets first appear."""
    grouped: dict = {}
    for t in tests:
        grouped.setdefault(tuple(np.round(t.target, 6)), {})[t.regressor] = t
    return grouped
