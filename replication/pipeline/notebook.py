"""Small helpers every chapter notebook uses: a fixed style, an order guard, tables.

The notebooks are stored executed and checked by ``pytest --nbval`` in strict mode, so
their outputs must be the same on every run: ``set_style`` fixes the figure and number
formats, and ``markdown_table`` rounds every number to a fixed number of decimals.
``require`` makes a notebook run out of order fail at once with a clear message.

Store a notebook executed, top to bottom, without per-cell timestamps (so that a re-run
that changes nothing changes no byte)::

    .venv/bin/python -m replication.pipeline.notebook notebooks/02_demonstration.ipynb
"""

from __future__ import annotations

import ast
import builtins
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


def _names(source: str) -> tuple[set[str], set[str], set[str], set[str]]:
    """``(stored, loaded, imported, required)`` names of one code cell (magics skipped)."""
    code = "\n".join(line for line in source.splitlines()
                     if not line.lstrip().startswith(("%", "!")))
    stored, loaded, imported, required = set(), set(), set(), set()
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.Name):
            (loaded if isinstance(node.ctx, ast.Load) else stored).add(node.id)
        elif isinstance(node, ast.FunctionDef | ast.ClassDef):
            stored.add(node.name)
        elif isinstance(node, ast.arg):
            stored.add(node.arg)
        elif isinstance(node, ast.Import | ast.ImportFrom):
            imported.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, ast.Call) and getattr(node.func, "id", None) == "require":
            required.update(a.value for a in node.args[1:] if isinstance(a, ast.Constant))
    return stored, loaded, imported, required


def unguarded_names(sources: Sequence[str]) -> list[tuple[int, list[str]]]:
    """The code cells that use an earlier cell's variable without ``require``-ing it.

    ``sources`` are a notebook's code cells in order. Returns ``(cell index, names)``
    for each cell that reads a name assigned only in earlier cells (imports and
    builtins aside) and does not name it in a ``require`` call.
    """
    earlier, imports, found = set(), set(), []
    for index, source in enumerate(sources):
        stored, loaded, imported, required = _names(source)
        imports |= imported
        missing = ((loaded - stored - imports - set(dir(builtins))) & earlier) - required
        if missing:
            found.append((index, sorted(missing)))
        earlier |= stored
    return found


def set_style() -> None:
    """Fix the figure size, resolution and fonts and numpy's print format for every chapter;
    in a notebook, figures are shown as PNG at twice their pixels (sharp on any screen, the
    same size on the page)."""
    from IPython import get_ipython

    if get_ipython() is not None:
        from matplotlib_inline.backend_inline import set_matplotlib_formats

        set_matplotlib_formats("retina")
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


def span(values, fmt: str = ".1f", unit: str = "", start: str = "") -> str:
    """The range of ``values`` for prose, each end formatted with ``fmt``, then ``unit``:
    "3.2 to 15.1 cm", or "14.0 cm" when both ends print alike (never "14.0 to 14.0").
    With ``start`` ("from"), "from 3.2 to 15.1 cm" and "at 14.0 cm only". A ValueError
    for no values."""
    values = [float(v) for v in values]
    if not values:
        raise ValueError("span of no values")
    low, high = (f"{v + 0.0:{fmt}}" for v in (min(values), max(values)))
    if low == high:
        return f"at {low}{unit} only" if start else f"{low}{unit}"
    return f"{start + ' ' if start else ''}{low} to {high}{unit}"


def execute_in_place(path: str | Path, timeout: int = 1800) -> None:
    """Run a notebook top to bottom in its own directory and store it with its outputs.

    ``timeout`` is the longest a cell may take, in seconds. A ``ValueError`` naming
    ``path`` if it holds no notebook; a notebook whose execution fails is left as it was.
    """
    import nbformat
    from nbclient import NotebookClient

    path = Path(path)
    try:
        notebook = nbformat.read(path, as_version=4)
    except (ValueError, TypeError, AttributeError, nbformat.ValidationError) as error:
        # not text, not JSON, or JSON of another shape than a notebook's
        raise ValueError(f"{path} is not a Jupyter notebook: {error}") from None
    for cell in notebook.cells:
        cell.metadata.pop("execution", None)
    NotebookClient(
        notebook, timeout=timeout, record_timing=False,
        resources={"metadata": {"path": str(path.parent)}},
    ).execute()
    nbformat.write(notebook, path)


def main(argv=None) -> None:
    """``python -m replication.pipeline.notebook NOTEBOOK...``: :func:`execute_in_place` on each in
    turn.

    Stops at the first that cannot be read or executed, naming it (it is left as it was).
    """
    argv = sys.argv[1:] if argv is None else argv
    usage = "usage: python -m replication.pipeline.notebook NOTEBOOK.ipynb [NOTEBOOK.ipynb ...]"
    if argv in (["-h"], ["--help"]):
        print(usage)
        return
    if not argv:
        sys.exit(usage)
    from nbclient.exceptions import CellExecutionError

    for name in argv:
        try:
            execute_in_place(name)
        except (OSError, ValueError, CellExecutionError) as error:
            sys.exit(f"replication.pipeline.notebook: {name} not executed: {error}")
        print(f"executed and stored: {name}")


if __name__ == "__main__":
    main()
