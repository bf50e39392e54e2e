"""Inamura et al.'s Table 1 as printed, read from ``data/paper/inamura_table1.csv``."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

PAPER_TABLE1 = Path(__file__).resolve().parents[2] / "data" / "paper" / "inamura_table1.csv"
PROTO_SYMBOLS = ("swing", "walk", "dance", "kick", "back", "crawl")
COLUMNS = ("input", "paper_label", *PROTO_SYMBOLS, "R")


@dataclass(frozen=True)
class PaperTable1:
    """Table 1: log P(O | proto-symbol) of each input (rows) under each proto-symbol, and R."""

    inputs: tuple  #: short names, as in robot.whole_body
    labels: tuple  #: the row labels as printed
    proto_symbols: tuple
    log_likelihoods: np.ndarray  #: (7, 6)
    R: np.ndarray  #: (7,), as printed

    def recomputed_R(self):
        """Best minus second-best cell of every row (Eq. 5)."""
        ordered = np.sort(self.log_likelihoods, axis=1)
        return ordered[:, -1] - ordered[:, -2]


def paper_table1(path=PAPER_TABLE1) -> PaperTable1:
    """Read and check the transcribed Table 1 (columns, numbers, R within 1 of the cells)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or tuple(rows[0]) != COLUMNS:
        raise ValueError(f"{path}: columns {list(rows[0]) if rows else []}, expected "
                         f"{list(COLUMNS)}")
    try:
        values = np.array([[float(r[c]) for c in PROTO_SYMBOLS] for r in rows])
        printed = np.array([float(r["R"]) for r in rows])
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None
    table = PaperTable1(tuple(r["input"] for r in rows), tuple(r["paper_label"] for r in rows),
                        PROTO_SYMBOLS, values, printed)
    off = np.flatnonzero(np.abs(table.recomputed_R() - printed) > 1.0)
    if off.size:
        raise ValueError(f"{path}: row {table.inputs[off[0]]!r} prints R = {printed[off[0]]}, "
                         f"its cells give {table.recomputed_R()[off[0]]}")
    return table
