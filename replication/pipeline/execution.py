"""Execute the book's chapters two at a time, before Jupyter Book renders them.

Jupyter Book 1.x executes its notebooks one after another, and on this kind of
machine (two cores) most chapters keep one core busy at most: the Inamura chapters'
hidden Markov models and genetic algorithms run in one process, and so does
everything the Huang chapters compute between their MuJoCo sweeps.
:func:`execute_book` executes every notebook of the book's table of contents that
its notebook cache (the jupyter-cache folder named in ``_config.yml``) does not hold
yet, ``workers`` at a time, and stores each executed notebook in that cache the way
myst-nb's ``cache`` mode does (the same ``single_nb_execution`` call, the same
working folder, the same hash of the code cells and kernel). The
``jupyter-book build`` that follows finds every notebook cached and only renders it;
a notebook this step did not execute (none, unless it failed) is executed by the
build as before.

Chapters read each other's heavy results from the results cache
(:mod:`replication.pipeline.cache`); a result that two chapters ask for at once is
computed by one of them while the other waits for it (its lock), never twice. The
later chapters hold the long computations (they build on what the earlier ones
learn), so notebooks start last chapter first: the short first chapters then fill
the cores at the end instead of a long chapter running alone.

    python -m replication.pipeline.execution book        # as `make book` does
"""

from __future__ import annotations

import multiprocessing
import re
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

import nbformat
import yaml

from replication.pipeline.parallel import check_scheduler

#: Notebooks executed at once: the machine has two cores.
WORKERS = 2


def _settings(path: Path) -> dict:
    """The mapping YAML file ``path`` holds; a ``ValueError`` naming it if it holds none."""
    try:
        settings = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ValueError(f"{path} is not valid YAML: {error}") from None
    if not isinstance(settings, dict):
        raise ValueError(f"{path} holds no settings (a YAML mapping); got {settings!r}")
    return settings


def book_notebooks(book) -> list[Path]:
    """The notebooks of ``book``'s ``_toc.yml`` (root first, then each chapter), in order."""
    book = Path(book)
    toc = _settings(book / "_toc.yml")
    try:
        files = [toc["root"], *(entry["file"] for entry in toc.get("chapters") or ())]
    except (KeyError, TypeError):
        raise ValueError(f"{book / '_toc.yml'} needs a root and chapters (a list of file: "
                         f"entries); got {toc!r}") from None
    paths = [book / f"{name}.ipynb" for name in files]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        raise FileNotFoundError(f"{book / '_toc.yml'} names notebooks that do not exist: "
                                f"{', '.join(missing)}")
    return paths


def execution_config(book) -> dict:
    """The ``execute`` section of ``book``'s ``_config.yml``, checked for ``cache`` mode."""
    path = Path(book) / "_config.yml"
    config = _settings(path).get("execute")
    if (not isinstance(config, dict) or config.get("execute_notebooks") != "cache"
            or not config.get("cache")):
        raise ValueError(f"{path}: execute.execute_notebooks must be 'cache' with an "
                         "execute.cache folder for the book to use the notebooks executed "
                         f"here; got execute: {config!r}")
    return config


def _execute(path: str, timeout, allow_errors: bool):
    """Execute one notebook in its own folder (worker process): ``(notebook, seconds, error)``."""
    from jupyter_cache.executors.utils import single_nb_execution

    notebook = nbformat.read(path, as_version=4)
    result = single_nb_execution(notebook, cwd=str(Path(path).parent), timeout=timeout,
                                 allow_errors=allow_errors, meta_override=True)
    error = None if result.err is None else re.sub(r"\x1b\[[0-9;]*m", "", result.exc_string)
    return result.nb, result.time, error


def execute_book(book, workers: int = WORKERS, log=None) -> list[Path]:
    """Execute and cache every notebook of ``book`` its notebook cache lacks; returns them.

    Raises ``RuntimeError`` naming the notebook and its traceback if one fails
    (the notebooks already executed stay cached).
    """
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn

    log = log or (lambda line: print(line, flush=True))

    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive integer; got {workers!r}")
    book = Path(book)
    config = execution_config(book)
    cache = get_cache(config["cache"])
    pending = []
    for path in book_notebooks(book):
        try:
            cache.match_cache_notebook(nbformat.read(path, as_version=4))
        except KeyError:
            pending.append(path)
    todo = list(reversed(pending))
    started = time.monotonic()
    context = multiprocessing.get_context("spawn")  # no fork of the open cache database
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        running = {}
        while todo or running:
            while todo and len(running) < workers:
                path = todo.pop(0)
                future = pool.submit(_execute, str(path), config.get("timeout", 30),
                                     bool(config.get("allow_errors", False)))
                running[future] = path
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                path = running.pop(future)
                notebook, seconds, error = future.result()
                if error is not None:
                    for other in running:
                        other.cancel()
                    raise RuntimeError(f"executing {path} failed:\n{error}")
                record = cache.add_nb_to_project(str(path))
                cache.cache_notebook_bundle(
                    CacheBundleIn(notebook, record.uri, data={"execution_seconds": seconds}),
                    check_validity=False, overwrite=True)
                log(f"executed {path.name} in {seconds:.1f} s")
    if pending:
        log(f"{len(pending)} notebooks executed in {time.monotonic() - started:.0f} s, "
            f"{workers} at a time")
    return pending


def main(argv=None) -> None:
    """``python -m replication.pipeline.execution BOOK_FOLDER``: :func:`execute_book`, errors
    as messages."""
    argv = sys.argv[1:] if argv is None else argv
    usage = "usage: python -m replication.pipeline.execution BOOK_FOLDER"
    if argv in (["-h"], ["--help"]):
        print(usage)
        return
    if len(argv) != 1:
        sys.exit(usage)
    try:  # the notebooks' sweeps connect to it: checked before any of them runs
        check_scheduler()
    except (ConnectionError, ValueError) as error:
        print(f"replication.pipeline.execution: MIMESIS_SCHEDULER: {error}", file=sys.stderr)
        sys.exit(2)
    try:
        execute_book(argv[0])
    except (RuntimeError, ValueError, OSError) as error:
        sys.exit(f"replication.pipeline.execution: {error}")


if __name__ == "__main__":
    main()
