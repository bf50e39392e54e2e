"""The notebook helpers: the order guard and the Markdown tables."""

from pathlib import Path

import nbformat
import numpy as np
import pytest

from replication.pipeline.notebook import (
    NotebookOrderError,
    execute_in_place,
    main,
    markdown_table,
    require,
    unguarded_names,
)

NOTEBOOKS = sorted(Path(__file__).resolve().parents[2].glob("notebooks/[0-9]*.ipynb"))


def test_require_names_what_is_missing():
    require({"a": 1, "b": 2}, "a", "b")
    with pytest.raises(NotebookOrderError, match=r"^c, d not defined: run the notebook"):
        require({"a": 1}, "a", "c", "d")


def test_unguarded_names_finds_an_earlier_cells_variable_used_without_require():
    cells = ["%matplotlib inline\nimport numpy as np\nx = np.ones(3)\ndef f(a):\n    return a",
             "require(globals(), 'x', 'f')\ny = f(x) + np.pi + len(x)",
             "z = [k for k in y]\nprint(x, z)",
             "x = 2\nprint(x, y)"]
    assert unguarded_names(cells) == [(2, ["x", "y"]), (3, ["y"])]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_cell_requires_the_variables_of_earlier_cells(path):
    sources = [c.source for c in nbformat.read(path, as_version=4).cells
               if c.cell_type == "code"]
    assert unguarded_names(sources) == []


def test_markdown_table_rounds_and_keeps_integers():
    table = markdown_table(["c", "cm"], [(np.float64(0.125), np.int64(43)), (-0.001, 7.0)])
    assert table.splitlines() == ["| c | cm |", "|---|---|", "| 0.12 | 43 |", "| 0.00 | 7.00 |"]


def test_markdown_table_rejects_a_short_row():
    with pytest.raises(ValueError, match=r"row 1 has 1 cells, the header 2: \['x'\]"):
        markdown_table(["a", "b"], [(1, 2), ("x",)])


def test_markdown_table_rounds_each_column_its_own_way():
    table = markdown_table(["c", "cm"], [(0.456, 43.0)], decimals=[1, 0])
    assert table.splitlines()[2] == "| 0.5 | 43 |"
    with pytest.raises(ValueError, match=r"decimals \[1\] has not one entry per column"):
        markdown_table(["c", "cm"], [(0.456, 43.0)], decimals=[1])


def test_execute_in_place_stores_outputs_without_timestamps(tmp_path):
    stamp = {"execution": {"iopub.status.busy": "2026-01-01T00:00:00Z"}}
    notebook = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_code_cell("x = 6 * 7", metadata=stamp),
        nbformat.v4.new_code_cell("print(x)"),
    ])
    path = tmp_path / "answer.ipynb"
    nbformat.write(notebook, path)
    execute_in_place(path)
    cells = nbformat.read(path, as_version=4).cells
    assert [c.execution_count for c in cells] == [1, 2]
    assert cells[1].outputs[0].text == "42\n"
    assert all("execution" not in c.metadata for c in cells)


def test_the_command_line_names_what_is_wrong(tmp_path, capsys):
    main(["-h"])
    usage = "usage: python -m replication.pipeline.notebook NOTEBOOK"
    assert capsys.readouterr().out.startswith(usage)
    with pytest.raises(SystemExit, match="^usage: "):
        main([])
    with pytest.raises(SystemExit, match=r"missing.ipynb not executed: .*No such file"):
        main([str(tmp_path / "missing.ipynb")])
    for name, text in [("text.ipynb", "nb\n"), ("other.ipynb", '{"not": "a notebook"}'),
                       ("list.ipynb", "[1]")]:
        (tmp_path / name).write_text(text)
        with pytest.raises(ValueError, match=rf"{name} is not a Jupyter notebook: "):
            execute_in_place(tmp_path / name)
        with pytest.raises(SystemExit, match=rf"{name} not executed: .*{name} is not a Jupyter"):
            main([str(tmp_path / name)])
        assert (tmp_path / name).read_text() == text
    assert capsys.readouterr().out == ""


def test_a_notebook_that_fails_is_named_and_left_as_it_was(tmp_path):
    path = tmp_path / "fails.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 / 0")]), path)
    stored = path.read_text()
    with pytest.raises(SystemExit, match=r"(?s)fails.ipynb not executed: .*ZeroDivisionError"):
        main([str(path)])
    assert path.read_text() == stored


def test_a_span_never_repeats_one_value_as_a_range():
    from replication.pipeline.notebook import span

    assert span([15.1, 3.2, 7.0], unit=" cm") == "3.2 to 15.1 cm"
    assert span([14.0, 14.04], unit=" cm") == "14.0 cm"  # both ends print alike
    assert span([3.2, 15.1], unit=" cm", start="from") == "from 3.2 to 15.1 cm"
    assert span([0.0, 0.0], start="from") == "at 0.0 only"
    assert span([-0.0, 0.0], "+.1f") == "+0.0"
    with pytest.raises(ValueError, match="span of no values"):
        span([])
