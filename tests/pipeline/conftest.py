"""Fixtures of the pipeline tests: an empty cache of each test's own, importable modules."""

import importlib
import sys

import pytest
from cache_jobs import CALLS

from replication.pipeline import cache as results_cache
from replication.pipeline.parallel import use_scheduler


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache of this test's own, and no scheduler."""
    monkeypatch.setattr(results_cache, "CACHE_DIR", tmp_path / "cache")
    CALLS.clear()
    yield tmp_path / "cache"
    use_scheduler(None)


@pytest.fixture
def modules(tmp_path, monkeypatch):
    """Write importable modules into a folder on sys.path; returns write(name, source)."""
    folder = tmp_path / "modules"
    folder.mkdir()
    monkeypatch.syspath_prepend(str(folder))

    def write(name, source):
        (folder / f"{name}.py").write_text(source)
        importlib.invalidate_caches()
        sys.modules.pop(name, None)

    return write
