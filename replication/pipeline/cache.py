"""The results cache: a function's results kept on disk, once per key and arguments.

:func:`cached` keeps a function's results in :data:`CACHE_DIR` (``joblib.Memory``),
keyed by :func:`replication.pipeline.keys.code_key` and the arguments. Two processes
asking for one result at once compute it once: the call holds a lock (a file in
``CACHE_DIR/locks``) while it is looked up and computed. ``CACHE_DIR`` is ``.cache/``
in the repository, or the environment variable ``MIMESIS_CACHE`` if set and not empty
(as in the Makefile; ``~`` expanded). It is checked on first use (an error naming it if
it is relative, among the repository's sources, or not a folder this process can
write), and tagged as a results cache (``CACHEDIR.TAG`` with an id) if it is new:
``make clean`` (:func:`replication.pipeline.cache_files.clean_cache`) removes only a
tagged cache, and in it only the files the cache made. A stored result that cannot be
read back is removed and computed again, with a warning.
"""

from __future__ import annotations

import contextlib
import fcntl
import functools
import importlib
import inspect
import logging
import os
import sys
import warnings
from pathlib import Path

import joblib

from replication.pipeline.cache_files import OLD_CACHE_TAG, cache_tag
from replication.pipeline.keys import ROOT, code_key

#: Where results are kept; ``make clean`` removes it. Override with ``MIMESIS_CACHE``
#: (empty counts as unset; a leading ``~`` is expanded). Checked on first use
#: (:func:`check_cache_location`).
CACHE_DIR = Path(os.path.expanduser(os.environ.get("MIMESIS_CACHE") or "") or ROOT / ".cache")

#: joblib's bookkeeping messages (a function's cache cleared, slow argument persistence)
#: would land in notebook outputs, which nbval compares: kept out of them.
logging.getLogger("joblib").setLevel(logging.ERROR)

_checked_caches: set = set()

def check_cache_location(folder) -> Path:
    """``folder`` as a results cache location; a ``ValueError`` saying why if it is refused.

    Refused: a relative path (the notebooks run in ``notebooks/``, the commands in the
    repository: one setting would make two caches), and a folder inside the repository
    other than a hidden one (``.cache``): the entries (``func_code.py`` among them)
    would land among the sources, where they would change the notebooks' stamp
    (:func:`replication.pipeline.notebook_cache.sources_stamp`) and be linted as code;
    also the repository itself or a folder holding it.
    """
    folder = Path(folder)
    where = f"the results cache {folder} (MIMESIS_CACHE, or .cache/ when unset)"
    if not folder.is_absolute():
        raise ValueError(f"{where} is a relative path: the notebooks run in notebooks/ and the "
                         "commands in the repository, so it would be two caches; give an "
                         f"absolute path (e.g. {ROOT / '.cache'})")
    resolved, root = folder.resolve(), ROOT.resolve()
    if root.is_relative_to(resolved):
        raise ValueError(f"{where} is the repository or holds it: its entries would land "
                         f"among the sources; use {ROOT / '.cache'} or a folder outside")
    if resolved.is_relative_to(root) and not resolved.relative_to(root).parts[0].startswith("."):
        raise ValueError(f"{where} is inside the repository's sources "
                         f"({resolved.relative_to(root).parts[0]}/): its entries would land "
                         f"among them; use {ROOT / '.cache'} or a folder outside")
    return folder


def _cache_dir() -> Path:
    """:data:`CACHE_DIR`, checked on its first use: created (and tagged) if missing or empty.

    A ``ValueError`` if its location is refused (:func:`check_cache_location`); an
    ``OSError`` naming it (and ``MIMESIS_CACHE``) if it is not a folder this process
    can write: a file, a read-only place, a path that cannot be created. The tag of
    an older cache of this module (without an id) is replaced by one with an id.
    """
    folder = Path(CACHE_DIR)
    if folder not in _checked_caches:
        check_cache_location(folder)
        try:
            new = not folder.exists() or not any(folder.iterdir())
            folder.mkdir(parents=True, exist_ok=True)
            if not os.access(folder, os.W_OK | os.X_OK):
                raise PermissionError("not writable")
            tag = folder / "CACHEDIR.TAG"
            if new or (tag.is_file() and tag.read_text(errors="replace") == OLD_CACHE_TAG):
                tag.write_text(cache_tag())
        except OSError as error:
            raise OSError(f"the results cache {folder} (MIMESIS_CACHE, or .cache/ when unset) "
                          f"is not a folder this process can write: {error}") from None
        _checked_caches.add(folder)
    return folder


def _module_name(function) -> str:
    """The importable name of ``function``'s module, also when that module runs as
    ``python -m name`` (where it is ``__main__``): the command line and the book then
    share one entry."""
    if function.__module__ == "__main__":
        spec = getattr(sys.modules["__main__"], "__spec__", None)
        if spec is not None and spec.name:
            return spec.name
    return function.__module__


def _by_name(function):
    """``function``, or, when its module runs as ``python -m name`` (``__main__``), the same
    function of the module imported by that name. Its result then holds that module's
    classes, which any other process (a notebook, another command) can read back; a
    ``__main__`` class exists in this process only, and the entry would read as damaged."""
    name = _module_name(function)
    if function.__module__ != "__main__" or name == "__main__":
        return function
    named = importlib.import_module(name)
    for part in function.__qualname__.split("."):
        named = getattr(named, part)
    return getattr(named, "uncached", named)


def entry_of(function):
    """The joblib-memoized entry of ``function`` in the current :data:`CACHE_DIR`.

    Its key is (code key, arguments); the ``compute`` thunk is not hashed and
    runs only on a miss, so the same entry serves direct calls and sweeps.
    """
    def entry(code, args, kwargs, compute):
        return compute()

    entry.__module__ = _module_name(function)
    entry.__name__ = function.__name__
    entry.__qualname__ = function.__qualname__
    return joblib.Memory(_cache_dir(), verbose=0).cache(entry, ignore=["compute"])


#: What :func:`read_entry` returns for a result that is not (or no longer) stored.
MISSING = object()


def read_entry(store, key, args, kwargs):
    """The stored result of this call of ``store`` (see :func:`entry_of`), or :data:`MISSING`.

    An entry that cannot be read back (a truncated or garbled file) is removed, with a
    ``RuntimeWarning`` naming the function and the entry's folder, and counts as missing:
    the caller computes it again, whether it is a direct call or a job of a sweep.
    """
    if not store.check_call_in_cache(key, args, kwargs, None):
        return MISSING
    call_id = (store.func_id, store._get_args_id(key, args, kwargs, None))
    try:
        return store._load_item(call_id)
    except Exception as error:  # noqa: BLE001 (whatever unpickling a damaged file raises)
        where = Path(store.store_backend.location, *call_id)
        warnings.warn(f"results cache: the stored result of {store.func.__module__}."
                      f"{store.func.__qualname__} in {where} is damaged ({type(error).__name__}: "
                      f"{error}); it is removed and computed again", RuntimeWarning, stacklevel=3)
        store.store_backend.clear_item(call_id)
        return MISSING


@contextlib.contextmanager
def quiet_joblib():
    """No joblib warnings about its own bookkeeping (the function's own warnings pass)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=joblib.memory.JobLibCollisionWarning)
        warnings.filterwarnings("ignore", message="Persisting input arguments")
        yield


@contextlib.contextmanager
def _computing(function, key, args, kwargs):
    """Hold this call's lock in :data:`CACHE_DIR` while it is looked up and computed.

    Two processes that ask for the same result at once (two chapters executed side
    by side) compute it once: the second waits, then reads it. Locks are taken
    outer call first, and cached functions call each other without cycles, so
    nested locks cannot deadlock.
    """
    call = joblib.hash((_module_name(function), function.__qualname__, key, args, kwargs))
    path = _cache_dir() / "locks" / f"{call}.lock"
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as handle:
        locked = True
        try:
            fcntl.flock(handle, fcntl.LOCK_EX)
        except OSError as error:  # a file system without locks: at worst computed twice
            warnings.warn(f"results cache {CACHE_DIR}: cannot lock ({error}); two processes "
                          "asking for one result at once may both compute it", RuntimeWarning,
                          stacklevel=3)
            locked = False
        try:
            yield
        finally:
            if locked:
                fcntl.flock(handle, fcntl.LOCK_UN)


def bound_call(signature, args, kwargs):
    bound = signature.bind(*args, **kwargs)
    bound.apply_defaults()
    return bound.args, bound.kwargs


def cached(*, depends: tuple[str, ...] = (), data=(), data_args: tuple[str, ...] = ()):
    """Decorator: keep the function's results in :data:`CACHE_DIR` (see the module docstring).

    ``depends``: modules or packages whose source (and the project modules they
    import) the results depend on, e.g. ``("robot.grasp",)``; the function's own
    module is always included. ``data``: files or folders read, hashed by
    content. ``data_args``: names of arguments that hold a path to data read
    (hashed by content when not ``None``). The wrapped function keeps its
    signature; ``function.uncached`` is the original.
    """
    depends = tuple(depends)

    def decorate(function):
        signature = inspect.signature(function)
        for name in data_args:
            if name not in signature.parameters:
                raise ValueError(f"cached(data_args=...): {function.__qualname__} has no "
                                 f"argument {name!r}")

        @functools.wraps(function)
        def wrapper(*args, **kwargs):
            args, kwargs = bound_call(signature, args, kwargs)
            bound = signature.bind(*args, **kwargs).arguments
            extra = [bound[n] for n in data_args if bound.get(n) is not None]
            key = code_key(function, depends, (*data, *extra))
            with quiet_joblib(), _computing(function, key, args, kwargs):
                store = entry_of(function)
                result = read_entry(store, key, args, kwargs)
                if result is MISSING:
                    compute = _by_name(function)
                    result = store(key, args, kwargs, lambda: compute(*args, **kwargs))
                return result

        wrapper.uncached = function
        wrapper.depends = depends
        wrapper.data = tuple(data)
        wrapper.data_args = tuple(data_args)
        return wrapper

    return decorate


