"""The stored notebooks: executed in order, without errors, all in the book, guarded.

``pytest --nbval`` (strict, in ``make test``) re-runs the notebooks and compares their
outputs, but it silently passes a cell that was never executed; these tests close that
gap and check what nbval does not: the book's table of contents and the order guard.
"""

from pathlib import Path

import nbformat
import pytest
import yaml
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def toc_files(entries):
    """Every ``file`` named in a Jupyter Book table of contents, depth first."""
    for entry in entries:
        if "file" in entry:
            yield entry["file"]
        for key in ("chapters", "sections", "parts"):
            yield from toc_files(entry.get(key, []))


def code_cells(path):
    return [c for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"]


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 8


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_code_cell_was_executed_in_order(path):
    counts = [cell.execution_count for cell in code_cells(path)]
    assert counts, f"{path.name} has no code cell"
    assert counts == list(range(1, len(counts) + 1)), (
        f"{path.name}: execution counts {counts}; re-run it top to bottom "
        f"(.venv/bin/python -m replication.pipeline.notebook notebooks/{path.name})"
    )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_stored_error_or_machine_path(path):
    for number, cell in enumerate(code_cells(path), start=1):
        for output in cell.outputs:
            assert output.output_type != "error", f"{path.name}, code cell {number}: {output}"
            text = str(output.get("text", "")) + str(output.get("data", {}).get("text/plain", ""))
            assert str(ROOT) not in text, f"{path.name}, code cell {number} shows {ROOT}"
            assert str(Path.home()) + "/" not in text, f"{path.name}, code cell {number}"


def test_every_notebook_is_in_the_book_and_every_chapter_exists():
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    files = [toc["root"], *toc_files(toc.get("chapters", []) + toc.get("parts", []))]
    assert sorted(files) == [f"notebooks/{p.stem}" for p in NOTEBOOKS]
    assert files == sorted(files), "the chapters are not in the order of their numbers"
    assert (ROOT / "book" / "notebooks").resolve() == ROOT / "notebooks"


def test_a_cell_run_out_of_order_fails_at_once_naming_what_is_missing():
    """Chapter 1's last cell, run right after the set-up cell, skipping the cell before."""
    path = ROOT / "notebooks" / "01_introduction.ipynb"
    notebook = nbformat.read(path, as_version=4)
    first, *_, last = [c for c in notebook.cells if c.cell_type == "code"]
    notebook.cells = [first, last]
    client = NotebookClient(notebook, timeout=120, resources={"metadata": {"path": path.parent}})
    with pytest.raises(CellExecutionError, match=r"NotebookOrderError.*paper, quantity not def"):
        client.execute()


def test_nbval_sanitizers_take_linear_time_on_long_outputs():
    """Each sanitizer runs over a 100 kB output without spaces (a plotly figure's JSON is
    0.5 MB) in about the time of one scan: an unanchored ``\\S*`` pattern rescans such a
    run from every position (minutes for one figure), and replaces nothing different."""
    import configparser
    import re
    import time

    config = configparser.ConfigParser(interpolation=None)  # as nbval reads it
    config.read(Path(__file__).parent / "nbval_sanitize.cfg")
    text = '{"x":[' + "1.5," * 25_000 + '2]}'
    for section in config.sections():
        pattern = re.compile(config[section]["regex"])
        start = time.process_time()
        pattern.sub(config[section]["replace"], text)
        assert time.process_time() - start < 2.0, section
    site = re.compile(config["site_packages"]["regex"])
    assert site.sub("S/", 'File "/v/lib/site-packages/x.py" /c/site-packages/y') == \
        'File S/x.py" S/y'
