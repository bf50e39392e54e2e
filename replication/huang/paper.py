"""The paper's Tables I-IV, read from the one transcribed file under ``data/paper/``.

These numbers are Huang, Bryson & Inamura's (ROBIO 2013), as printed; the book shows
them only as a comparison column beside the values the pipeline computes. See
``data/paper/README.md`` for the file's columns and the paper's own oddities (Table II's
coefficients for 30 cm and 40 cm do not sum to 1; Tables III-IV order the columns
(high, low) while Tables I-II order them (small, big)).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mimesis import EffectModel

PAPER_TABLES = Path(__file__).resolve().parents[2] / "data" / "paper" / "huang2013_tables.csv"
"""The transcribed file of the paper's Tables I-IV."""

COLUMNS = (
    "table",
    "role",
    "quantity",
    "first_label",
    "second_label",
    "coefficient_first",
    "coefficient_second",
    "value_cm",
)
ROMAN = {1: "I", 2: "II", 3: "III", 4: "IV"}
ROLES = {1: "training", 2: "testing", 3: "training", 4: "testing"}
QUANTITIES = {1: "box_size", 2: "box_size", 3: "box_height", 4: "box_height"}


@dataclass(frozen=True)
class PaperTable:
    """One of the paper's tables.

    Attributes
    ----------
    number : int
        The table's number, 1-4 (the paper prints I-IV).
    role : str
        ``"training"`` (coefficients set, outcome measured: Tables I, III) or
        ``"testing"`` (outcome given, coefficients predicted: Tables II, IV).
    quantity : str
        ``"box_size"`` (Tables I, II) or ``"box_height"`` (Tables III, IV).
    labels : tuple of str
        The demonstrations the two coefficient columns weigh, in the paper's order.
    coefficients : ndarray of shape (n_rows, 2)
        The mixing coefficients c_j (Eq. 6, 10, 11), one row per table row.
    values_cm : ndarray of shape (n_rows,)
        The box size or height of each row, in centimetres.
    """

    number: int
    role: str
    quantity: str
    labels: tuple[str, str]
    coefficients: np.ndarray
    values_cm: np.ndarray

    @property
    def name(self) -> str:
        """The paper's name for the table, e.g. ``"Table III"``."""
        return f"Table {ROMAN[self.number]}"

    def coefficient_sums(self) -> np.ndarray:
        """Sum of each row's coefficients, shape (n_rows,); the paper says they sum to 1."""
        return self.coefficients.sum(axis=1)


def read_paper_tables(path: str | Path = PAPER_TABLES) -> dict[int, PaperTable]:
    """Read and validate the transcribed file; return Tables 1-4 keyed by number.

    Raises ``FileNotFoundError`` naming the file if it is missing and ``ValueError``
    naming the file, line and value for a wrong header, an unknown table, a row whose
    role, quantity or labels contradict its table, or a coefficient outside [0, 1] or a
    non-positive size or height.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"the paper's transcribed tables are missing: {path}")
    with path.open(newline="") as stream:
        reader = csv.DictReader(stream)
        if tuple(reader.fieldnames or ()) != COLUMNS:
            raise ValueError(f"{path}: header {reader.fieldnames} is not {list(COLUMNS)}")
        rows: dict[int, list[dict[str, str]]] = {n: [] for n in ROMAN}
        for line, row in enumerate(reader, start=2):
            rows[_check_row(row, path, line)].append(row)
    tables = {}
    for number, table_rows in rows.items():
        if not table_rows:
            raise ValueError(f"{path}: no rows for Table {ROMAN[number]}")
        first = table_rows[0]
        labels = {(r["first_label"], r["second_label"]) for r in table_rows}
        if len(labels) != 1:
            raise ValueError(f"{path}: Table {ROMAN[number]} mixes labels {sorted(labels)}")
        tables[number] = PaperTable(
            number=number,
            role=ROLES[number],
            quantity=QUANTITIES[number],
            labels=(first["first_label"], first["second_label"]),
            coefficients=np.array(
                [[float(r[f"coefficient_{c}"]) for c in ("first", "second")] for r in table_rows]
            ),
            values_cm=np.array([float(r["value_cm"]) for r in table_rows]),
        )
    for size, height in ((1, 2), (3, 4)):
        if tables[size].labels != tables[height].labels:
            raise ValueError(
                f"{path}: Tables {ROMAN[size]} and {ROMAN[height]} weigh different "
                f"demonstrations: {tables[size].labels} and {tables[height].labels}"
            )
    return tables


def paper_table(number: int, path: str | Path = PAPER_TABLES) -> PaperTable:
    """The paper's Table ``number`` (1-4, for I-IV), read from the transcribed file."""
    if number not in ROMAN:
        raise ValueError(f"the paper has Tables 1-4 (I-IV), not {number!r}")
    return read_paper_tables(path)[number]


def paper_effect(number: int, path: str | Path = PAPER_TABLES):
    """The paper's regression (Sec. II-E) fitted to its training Table ``number`` (1 or 3).

    The one place the paper's line is computed: a :class:`~mimesis.EffectModel` of the
    printed values (centimetres) on the printed second coefficient. The book's Fig. 6 / 9,
    the line summaries and the paper's self-check all use it.
    """
    table = paper_table(number, path)
    if table.role != "training":
        raise ValueError(f"{table.name} is a testing table; the paper fitted its line to "
                         "Table I or III")
    return EffectModel().fit(table.coefficients, table.values_cm)


def _check_row(row: dict[str, str], path: Path, line: int) -> int:
    """Validate one CSV row; return its table number."""
    where = f"{path}, line {line}"
    numbers = {roman: number for number, roman in ROMAN.items()}
    if row["table"] not in numbers:
        raise ValueError(f"{where}: unknown table {row['table']!r} (expected I, II, III or IV)")
    number = numbers[row["table"]]
    for column, expected in (("role", ROLES[number]), ("quantity", QUANTITIES[number])):
        if row[column] != expected:
            raise ValueError(f"{where}: Table {row['table']} has {column} {expected!r}, "
                             f"not {row[column]!r}")
    for column in ("coefficient_first", "coefficient_second", "value_cm"):
        try:
            value = float(row[column])
        except (TypeError, ValueError):
            raise ValueError(f"{where}: {column} {row[column]!r} is not a number") from None
        if column == "value_cm" and not 0 < value < np.inf:
            raise ValueError(f"{where}: value_cm {value!r} must be positive and finite")
        if column != "value_cm" and not 0 <= value <= 1:
            raise ValueError(f"{where}: {column} {value!r} is outside [0, 1]")
    return number
