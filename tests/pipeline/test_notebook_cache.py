"""The book's notebook-cache guard (replication.pipeline.notebook_cache)."""

import pytest

from replication.pipeline import notebook_cache


def test_the_notebook_cache_is_emptied_when_the_sources_change(tmp_path):
    (tmp_path / "robot").mkdir()
    (tmp_path / "robot" / "grasp.py").write_text("x = 1\n")
    (tmp_path / "requirements.txt").write_text("numpy==2.4.6\n")
    notebooks = tmp_path / "_build" / ".jupyter_cache"

    def guard():
        return notebook_cache.guard_notebook_cache(notebooks, root=tmp_path)

    assert guard(), "no stamp yet: every notebook runs"
    (notebooks / "executed").mkdir(parents=True)
    (notebooks / "global.db").write_bytes(b"")
    assert not guard(), "nothing changed: the executed notebooks are kept"
    assert (notebooks / "executed").exists()
    (tmp_path / "robot" / "grasp.py").write_text("x = 2  # edited\n")
    assert guard() and not notebooks.exists()
    notebooks.mkdir()
    assert not guard()
    (tmp_path / "robot" / "__pycache__").mkdir()
    (tmp_path / "robot" / "__pycache__" / "grasp.pyc").write_bytes(b"\0")
    assert not guard(), "byte-code is not a source"
    (tmp_path / "requirements.txt").write_text("numpy==2.5.0\n")
    assert guard()


def test_the_notebook_cache_guard_removes_only_a_notebook_cache(tmp_path, capsys):
    (tmp_path / "requirements.txt").write_text("numpy==2.4.6\n")
    thesis = tmp_path / "work" / "sub" / "thesis.tex"
    thesis.parent.mkdir(parents=True)
    thesis.write_text("years of it")
    with pytest.raises(ValueError, match=r"work is neither empty nor a jupyter-cache folder"):
        notebook_cache.guard_notebook_cache(tmp_path / "work", root=tmp_path)
    assert thesis.exists()
    (tmp_path / "work" / "global.db").write_bytes(b"")
    with pytest.raises(ValueError, match="not removed"):  # a database beside other things
        notebook_cache.guard_notebook_cache(tmp_path / "work", root=tmp_path)
    assert thesis.exists()
    with pytest.raises(SystemExit, match=r"notebook_cache: .*thesis\.tex is neither"):
        notebook_cache.main([str(thesis)])  # a file
    assert thesis.read_text() == "years of it"
    with pytest.raises(SystemExit, match="usage"):
        notebook_cache.main([])
    assert capsys.readouterr().out == ""
