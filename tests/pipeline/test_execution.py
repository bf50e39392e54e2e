"""The book's notebooks executed two at a time into its notebook cache (pipeline.execution)."""

from pathlib import Path

import nbformat
import pytest
from jupyter_cache import get_cache

from replication.pipeline.execution import book_notebooks, execute_book, execution_config, main

ROOT = Path(__file__).resolve().parents[2]


def test_the_book_s_notebooks_are_those_of_its_table_of_contents_in_order():
    paths = book_notebooks(ROOT / "book")
    names = [p.stem for p in paths]
    assert names[0] == "00_front" and len(names) == len(set(names))
    assert names == sorted(names)  # chapters are numbered in reading order
    assert {p.name for p in (ROOT / "notebooks").glob("*.ipynb")} == {p.name for p in paths}
    assert execution_config(ROOT / "book")["execute_notebooks"] == "cache"


def _book(folder, cells):
    """A book in ``folder`` with one notebook per list of code-cell sources."""
    (folder / "chapters").mkdir(parents=True)
    names = [f"chapters/c{k}" for k in range(len(cells))]
    (folder / "_toc.yml").write_text(
        "format: jb-book\nroot: " + names[0] + "\nchapters:\n"
        + "".join(f"  - file: {n}\n" for n in names[1:]))
    (folder / "_config.yml").write_text(
        f"execute:\n  execute_notebooks: cache\n  cache: {folder / 'cache'}\n  timeout: 60\n")
    for name, sources in zip(names, cells, strict=True):
        notebook = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s)
                                                   for s in sources])
        notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                           "language": "python"}
        nbformat.write(notebook, folder / f"{name}.ipynb")
    return [folder / f"{n}.ipynb" for n in names]


def test_executed_notebooks_are_cached_where_the_book_build_finds_them(tmp_path):
    paths = _book(tmp_path, [["print(6 * 7)"],
                             ["import os", "print(os.path.basename(os.getcwd()))"]])
    lines = []
    assert execute_book(tmp_path, log=lines.append) == paths
    cache = get_cache(str(tmp_path / "cache"))
    for path, output in zip(paths, ["42\n", "chapters\n"], strict=True):
        record = cache.match_cache_notebook(nbformat.read(path, as_version=4))  # myst-nb's match
        executed = cache.get_cache_bundle(record.pk).nb
        assert executed.cells[-1].outputs[0]["text"] == output  # run in the notebook's folder
    assert len(lines) == 3 and lines[-1].endswith("2 at a time")
    assert execute_book(tmp_path, log=lines.append) == []  # nothing left to execute


def test_a_failing_notebook_is_named_with_its_error(tmp_path):
    _book(tmp_path, [["1 / 0"]])
    with pytest.raises(RuntimeError, match=r"(?s)executing .*c0.ipynb failed:\n.*"
                                           r"ZeroDivisionError: division by zero"):
        execute_book(tmp_path, log=lambda line: None)


def test_bad_books_and_settings_are_refused(tmp_path):
    paths = _book(tmp_path, [["pass"]])
    with pytest.raises(ValueError, match="workers must be a positive integer; got 0"):
        execute_book(tmp_path, workers=0)
    (tmp_path / "_config.yml").write_text("execute:\n  execute_notebooks: force\n")
    with pytest.raises(ValueError, match="must be 'cache' with an execute.cache folder"):
        execute_book(tmp_path)
    paths[0].unlink()
    with pytest.raises(FileNotFoundError, match="names notebooks that do not exist: .*c0"):
        book_notebooks(tmp_path)


@pytest.mark.parametrize("text, message", [
    ("", r"_config.yml holds no settings \(a YAML mapping\); got None"),
    ("execute: [1, 2]\n", r"must be 'cache' .*; got execute: \[1, 2\]"),
    ("execute: {cache: [\n", r"_config.yml is not valid YAML"),
])
def test_a_malformed_config_is_named(tmp_path, text, message):
    _book(tmp_path, [["pass"]])
    (tmp_path / "_config.yml").write_text(text)
    with pytest.raises(ValueError, match=message):
        execute_book(tmp_path)


@pytest.mark.parametrize("text", ["", "chapters:\n  - file: c0\n", "root: c0\nchapters: [c1]\n"])
def test_a_malformed_table_of_contents_is_named(tmp_path, text):
    _book(tmp_path, [["pass"]])
    (tmp_path / "_toc.yml").write_text(text)
    with pytest.raises(ValueError, match=r"_toc.yml (holds no settings|needs a root and chapters)"):
        book_notebooks(tmp_path)


def test_the_command_line_names_what_is_wrong(tmp_path, capsys):
    main(["--help"])
    usage = "usage: python -m replication.pipeline.execution BOOK"
    assert capsys.readouterr().out.startswith(usage)
    with pytest.raises(SystemExit, match="^usage: "):
        main([])
    file = tmp_path / "notes.txt"
    file.write_text("not a book")
    with pytest.raises(SystemExit,
                       match=r"replication.pipeline.execution: .*Not a directory: .*notes.txt"):
        main([str(file)])
    with pytest.raises(SystemExit, match=r"No such file or directory: .*nowhere"):
        main([str(tmp_path / "nowhere")])


def test_an_unreachable_scheduler_stops_the_book_before_any_notebook(tmp_path, monkeypatch,
                                                                     capsys):
    from replication.pipeline import execution, parallel

    monkeypatch.setattr(execution, "execute_book", lambda *a: pytest.fail("executed"))
    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT", 1)
    parallel.use_scheduler("tcp://127.0.0.1:9")
    try:
        with pytest.raises(SystemExit) as stop:
            main([str(tmp_path)])
    finally:
        parallel.use_scheduler(None)
    assert stop.value.code == 2
    assert "MIMESIS_SCHEDULER: cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'" in (
        capsys.readouterr().err)
