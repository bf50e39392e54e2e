"""Small helpers every chapter notebook uses: a fixed style, an order guard, tables.

The notebooks are stored executed and checked by ``pytest --nbval`` in strict mode, so
their outputs must be the same on every run: ``set_style`` fixes the figure and number
formats, and ``markdown_table`` rounds every number to a fixed number of decimals.
``require`` makes a notebook run out of order fail at once with a clear message.

Store a notebook executed, top to bottom, without per-cell timestamps (so that a re-run
that changes nothing changes no byte)::

    .venv/bin/python -m replication.notebook notebooks/02_demonstration.ipynb
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from numbers import Integral, Real
from pathlib import Path

import matplotlib as mpl
import numpy as np


class NotebookOrderError(RuntimeError):
    """A notebook cell ran before the earlier cells that define what it needs."""


def require(namespace: Mapping[str, object], *names: str) -> None:
    """Fail at once if an earlier cell that defines ``names`` has not run.

    Call it at the top of a cell as ``require(globals(), "tables", "space")``.
    """
    missing = [name for name in names if name not in namespace]
    if missing:
        raise NotebookOrderError(
            f"{', '.join(missing)} not defined: run the notebook's cells in order from the "
            "top (Kernel > Restart & Run All)"
        )


def set_style() -> None:
    """Fix the figure size, resolution and fonts and numpy's print format for every chapter."""
    mpl.rcParams.update(
        {
            "figure.figsize": (6.4, 4.0),
            "figure.dpi": 100,
            "savefig.dpi": 100,
            "font.size": 10,
            "axes.grid": True,
            "grid.alpha": 0.3,
        }
    )
    np.set_printoptions(precision=4, suppress=True)


def markdown_table(
    header: Sequence[str], rows: Sequence[Sequence[object]], decimals: int | Sequence[int] = 2
) -> str:
    """A Markdown table: one row per entry of ``rows``, floats rounded to ``decimals``.

    ``decimals`` is one number for every column or one per column.

    Shown in a notebook with ``IPython.display.Markdown`` (the book renders it as a table
    because ``nb_render_markdown_format`` is ``myst``).
    """
    if isinstance(decimals, Integral):
        decimals = [decimals] * len(header)
    if len(decimals) != len(header):
        raise ValueError(f"decimals {list(decimals)} has not one entry per column of {header}")
    for number, row in enumerate(rows):
        if len(row) != len(header):
            raise ValueError(
                f"row {number} has {len(row)} cells, the header {len(header)}: {list(row)}"
            )
    lines = [
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
        *("| " + " | ".join(map(_cell, row, decimals)) + " |" for row in rows),
    ]
    return "\n".join(lines)


def _cell(value: object, decimals: int) -> str:
    """One table cell: integers as they are, other reals with fixed rounding."""
    if isinstance(value, bool | Integral):
        return str(value)
    if isinstance(value, Real):
        return f"{round(float(value), decimals) + 0.0:.{decimals}f}"  # + 0.0: no "-0.00"
    return str(value)


def execute_in_place(path: str | Path, timeout: int = 1800) -> None:
    """Run a notebook top to bottom in its own directory and store it with its outputs.

    ``timeout`` is the longest a cell may take, in seconds.
    """
    import nbformat
    from nbclient import NotebookClient

    path = Path(path)
    notebook = nbformat.read(path, as_version=4)
    for cell in notebook.cells:
        cell.metadata.pop("execution", None)
    NotebookClient(
        notebook, timeout=timeout, record_timing=False,
        resources={"metadata": {"path": str(path.parent)}},
    ).execute()
    nbformat.write(notebook, path)


if __name__ == "__main__":
    for name in sys.argv[1:]:
        execute_in_place(name)
        print(f"executed and stored: {name}")
