"""The results cache: a function's results kept on disk, once per key and arguments.

:func:`cached` keeps a function's results in :data:`CACHE_DIR` (``joblib.Memory``),
keyed by a hash of everything that decides them (:func:`code_key`): the arguments,
the function's source and its module, the modules it declares in ``depends`` (with
every project module they import, transitively: :func:`project_sources`), the data
files it declares, and ``requirements.txt`` (the pinned library versions). Editing
``robot/grasp.py`` therefore invalidates exactly the functions that depend on it;
the others keep their results. Files are named relative to the repository, so a
clone elsewhere gets the same keys. The machinery (:data:`MACHINERY`: this module and
the parallel runner) is in no key: it decides where results are kept and on which
processes they are computed, not what they are.

Two processes asking for one result at once compute it once: the call holds a lock
(a file in ``CACHE_DIR/locks``) while it is looked up and computed. ``CACHE_DIR`` is
``.cache/`` in the repository, or the environment variable ``MIMESIS_CACHE`` if set and
not empty (as in the Makefile; ``~`` expanded). It is checked on first use (an error
naming it if it is relative, among the repository's sources, or not a folder this
process can write), and tagged as a results cache (``CACHEDIR.TAG`` with an id) if it
is new: ``make clean`` (:func:`replication.pipeline.cache_files.clean_cache`) removes
only a tagged cache, and in it only the files the cache made. A stored result that
cannot be read back is removed and computed again, with a warning.

A result that the committed results store holds (:mod:`replication.pipeline.store`) is
read from it before this cache, and the outermost calls are recorded for it when
``MIMESIS_RECORD`` is set.
"""


from __future__ import annotations

import ast
import contextlib
import fcntl
import functools
import hashlib
import importlib
import importlib.util
import inspect
import logging
import os
import sys
import sysconfig
import warnings
from pathlib import Path

import joblib

from replication.pipeline import store as results_store
from replication.pipeline.cache_files import OLD_CACHE_TAG, cache_tag

ROOT = Path(__file__).resolve().parents[2]
#: Files whose content is part of every key: the pinned versions of the libraries that
#: compute. ``requirements-book.txt`` (plotly, the video encoder) only draws: no cached
#: result imports it, so it is in the notebook guard's stamp only
#: (:data:`replication.pipeline.notebook_cache.BOOK_SOURCES`).
ENVIRONMENT_FILES = (ROOT / "requirements.txt",)
#: The modules that decide where results are kept and on which processes they are
#: computed (serial, loky and Dask give the same results, ``tests/pipeline/``), and the
#: results store read before the cache: in no key.
MACHINERY = ("replication.pipeline.cache", "replication.pipeline.parallel",
             "replication.pipeline.store", "replication.pipeline.serialize")

#: Where results are kept; ``make clean`` removes it. Override with ``MIMESIS_CACHE``
#: (empty counts as unset; a leading ``~`` is expanded). Checked on first use
#: (:func:`check_cache_location`).
CACHE_DIR = Path(os.path.expanduser(os.environ.get("MIMESIS_CACHE") or "") or ROOT / ".cache")

#: joblib's bookkeeping messages (a function's cache cleared, slow argument persistence)
#: would land in notebook outputs, which nbval compares: kept out of them.
logging.getLogger("joblib").setLevel(logging.ERROR)

_file_hashes: dict = {}
_checked_caches: set = set()


# --------------------------------------------------------------------------- keys


def _library_dirs():
    paths = sysconfig.get_paths()
    return {Path(paths[k]).resolve() for k in ("stdlib", "platstdlib", "purelib", "platlib")}


def _module_files(name: str) -> list[Path]:
    """The source files of module (or package) ``name``; a clear error if there is none."""
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError) as error:
        raise ValueError(f"cached(depends=...): cannot find module {name!r}: {error}") from None
    if spec is None or spec.origin is None or not spec.origin.endswith(".py"):
        raise ValueError(f"cached(depends=...): {name!r} is not a Python source module")
    if spec.submodule_search_locations:  # a package: every module in it
        return sorted(p for d in spec.submodule_search_locations for p in Path(d).rglob("*.py"))
    return [Path(spec.origin)]


def _imported(path: Path, package: str) -> frozenset[str]:
    """Names of the modules ``path`` imports (absolute; ``from a import b`` yields a and a.b)."""
    stat = path.stat()
    return _parse_imports(path, stat.st_mtime_ns, stat.st_size, package)


@functools.lru_cache(maxsize=1024)
def _parse_imports(path: Path, mtime_ns: int, size: int, package: str) -> frozenset[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parts, base] if base else parts)
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return frozenset(names)


def project_sources(modules) -> list[Path]:
    """The source files of ``modules`` and of every non-library module they import, transitively.

    Library modules (standard library, site-packages) are left out: their
    versions are keyed through ``requirements.txt``. So is the :data:`MACHINERY`:
    editing it keeps every result.
    """
    libraries = _library_dirs()
    seen: dict[str, list[Path]] = {name: [] for name in MACHINERY}
    pending = list(modules)
    while pending:
        name = pending.pop()
        if name in seen or not name:
            continue
        if name in modules:
            files = _module_files(name)
        else:
            try:
                spec = importlib.util.find_spec(name)
            except (ImportError, ValueError):
                spec = None
            if spec is None or not (spec.origin or "").endswith(".py"):
                seen[name] = []
                continue
            origin = Path(spec.origin).resolve()
            if any(origin.is_relative_to(d) for d in libraries):
                seen[name] = []
                continue
            files = [origin]
        seen[name] = files
        for path in files:
            package = name if path.name == "__init__.py" else name.rpartition(".")[0]
            pending.extend(n for n in _imported(path, package) if n not in seen)
    return sorted({p.resolve() for files in seen.values() for p in files})


def hash_file(path: Path) -> str:
    stat = path.stat()
    key = (str(path), stat.st_mtime_ns, stat.st_size)
    if key not in _file_hashes:
        _file_hashes[key] = hashlib.sha256(path.read_bytes()).hexdigest()
    return _file_hashes[key]


def _data_files(path) -> list[Path]:
    path = Path(path)
    path = (path if path.is_absolute() else ROOT / path).resolve()
    if path.is_dir():  # hidden files (an interrupted writer's .NAME.PID.tmp) are no data
        return sorted(p for p in path.rglob("*") if p.is_file()
                      and not any(n.startswith(".") for n in p.relative_to(path).parts))
    if not path.is_file():
        raise FileNotFoundError(f"cached(data=...): {path} does not exist (the data a result "
                                "is computed from; data/README.md names the commands that "
                                "regenerate them)")
    return [path]


def code_key(function, depends=(), data=()) -> str:
    """The hash of everything but the arguments that decides ``function``'s results.

    ``depends`` names modules (or packages); ``data`` holds files or folders
    (relative to the repository or absolute), hashed by content.
    """
    files = {Path(inspect.getsourcefile(function)).resolve(), *project_sources(tuple(depends)),
             *ENVIRONMENT_FILES}
    digest = hashlib.sha256(inspect.getsource(function).encode())
    paths = [*sorted(files), *(p for entry in data for p in _data_files(entry))]
    for path in paths:  # named relative to the repository: keys do not depend on the clone's place
        name = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
        digest.update(f"{name}={hash_file(path)}\n".encode())
    return digest.hexdigest()


# -------------------------------------------------------------------------- cache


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


def function_name(function) -> str:
    """``"module:qualname"`` of ``function``, its module named as :func:`_module_name` does."""
    return f"{_module_name(function)}:{function.__qualname__}"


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
    return pinned(joblib.Memory(_cache_dir(), verbose=0).cache(entry, ignore=["compute"]))


#: The code joblib records for every entry (its ``func_code.py``), the same in every version
#: of this module: see :func:`pinned`.
ENTRY_CODE = ("def entry(code, args, kwargs, compute):  # keyed by code_key\n", None, 1)


def pinned(memorized):
    """``memorized`` (a ``joblib.MemorizedFunc`` of an ``entry``) with joblib's own check of
    the function's code turned off: joblib empties a function's whole folder when the source
    it recorded differs from the caller's, and the caller's ``entry`` is this module's, so two
    versions of this module (two work trees, or an edit) sharing one cache would empty each
    other's folders. What decides a result is in its key (:func:`code_key`), so every version
    records the same :data:`ENTRY_CODE` (a private attribute of the pinned joblib)."""
    memorized._func_code_info = ENTRY_CODE
    return memorized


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
                # the results store first; an outermost call that returns is recorded for it
                name = results_store.entry_name(store, key, args, kwargs)
                result = results_store.lookup(name, key)
                if result is results_store.MISSING:
                    with results_store.nested():
                        result = read_entry(store, key, args, kwargs)
                        if result is MISSING:
                            compute = _by_name(function)
                            result = store(key, args, kwargs, lambda: compute(*args, **kwargs))
                if not extra:  # a call reading data passed by path is not recorded
                    results_store.record(name, function_name(function), depends, data, key,
                                         args, kwargs)
                return result

        wrapper.uncached = function
        wrapper.depends = depends
        wrapper.data = tuple(data)
        wrapper.data_args = tuple(data_args)
        return wrapper

    return decorate


