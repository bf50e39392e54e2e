"""One results cache and one way to run sweeps, for the book, ``make reproduce`` and the tests.

:func:`cached` keeps a function's results on disk (``joblib.Memory`` in
:data:`CACHE_DIR`), keyed by a hash of everything that decides them: the
arguments, the function's module, the modules it declares in ``depends``
(with every project module they import, transitively), the data files it
declares, and ``requirements.txt`` (the pinned library versions). Editing
``robot/grasp.py`` therefore invalidates exactly the functions that depend on
it; the others keep their results. This module's own source is in no key.
Two processes asking for one result at once compute it once: the call holds a
lock (a file in ``CACHE_DIR/locks``) while it is looked up and computed.
``CACHE_DIR`` is ``.cache/`` in the repository, or the environment variable
``MIMESIS_CACHE`` if set and not empty (as in the Makefile; ``~`` expanded). It is
checked on first use (an error naming it if it is relative, among the repository's
sources, or not a folder this process can write), and tagged as a results cache
(``CACHEDIR.TAG`` with an id) if it is new: ``make clean``
(:func:`replication.cache_files.clean_cache`) removes only a tagged cache, and in it
only the files the cache made. A stored
result that cannot be read back is removed and computed again, with a warning.

:func:`parallel_map` runs a list of jobs over both cores (joblib's ``loky``
processes), or on a Dask cluster when a scheduler address is set
(:func:`use_scheduler`, the environment variable ``MIMESIS_SCHEDULER``, the
command line's ``--scheduler``). The cache is read and written by the calling
process only, so workers need no shared disk; results come back in job order
and are the same whatever the backend. One progress bar per sweep goes to the
terminal (stderr); none appears when stderr is not a terminal (notebooks, CI
logs).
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
import shutil
import sys
import sysconfig
import warnings
from pathlib import Path

import joblib
from tqdm import tqdm

from replication.cache_files import OLD_CACHE_TAG, cache_tag

ROOT = Path(__file__).resolve().parents[1]
#: Where results are kept; ``make clean`` removes it. Override with ``MIMESIS_CACHE``
#: (empty counts as unset; a leading ``~`` is expanded). Checked on first use
#: (:func:`check_cache_location`).
CACHE_DIR = Path(os.path.expanduser(os.environ.get("MIMESIS_CACHE") or "") or ROOT / ".cache")
#: Processes of the default (loky) backend: the machine has two cores.
N_JOBS = 2
#: Files whose content is part of every key: the pinned versions of the libraries that
#: compute. ``requirements-book.txt`` (plotly, the video encoder) only draws: no cached
#: result imports it, so it is in the notebook guard's stamp only (:data:`BOOK_SOURCES`).
ENVIRONMENT_FILES = (ROOT / "requirements.txt",)
#: Seconds to wait for a Dask scheduler (connection and handshake) before giving up.
CONNECT_TIMEOUT = 10

#: joblib's bookkeeping messages (a function's cache cleared, slow argument persistence)
#: would land in notebook outputs, which nbval compares: kept out of them.
logging.getLogger("joblib").setLevel(logging.ERROR)

_scheduler: str | None = os.environ.get("MIMESIS_SCHEDULER") or None
_clients: dict = {}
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
    versions are keyed through ``requirements.txt``. So is this module: it decides
    where results are kept and on which processes they are computed, not what
    they are (serial, loky and Dask give the same results, ``tests/test_compute.py``),
    so editing it keeps every result.
    """
    libraries = _library_dirs()
    seen: dict[str, list[Path]] = {"replication.compute": []}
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


def _hash_file(path: Path) -> str:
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
        digest.update(f"{name}={_hash_file(path)}\n".encode())
    return digest.hexdigest()


#: What every notebook's outputs may depend on besides its own cells: the library, the
#: data and the pinned environment (see :func:`guard_notebook_cache`).
BOOK_SOURCES = ("mimesis", "robot", "replication", "data", "requirements.txt",
                "requirements-book.txt", "pyproject.toml")


def sources_stamp(root=ROOT, sources=BOOK_SOURCES) -> str:
    """A hash of every file under ``sources`` (paths relative to ``root``), by content."""
    root = Path(root)
    digest = hashlib.sha256()
    for entry in sources:
        path = root / entry
        files = sorted(path.rglob("*")) if path.is_dir() else [path]
        for file in files:
            name = file.relative_to(root)
            if file.is_file() and not any(p.startswith(".") or p == "__pycache__"
                                          for p in name.parts):
                digest.update(f"{name.as_posix()}={_hash_file(file)}\n".encode())
    return digest.hexdigest()


#: What jupyter-cache keeps in its folder: its database (with SQLite's journal beside it
#: while a write is under way), the database's version and the executed notebooks.
NOTEBOOK_CACHE = ("global.db", "global.db-journal", "__version__.txt", "executed")


def _is_notebook_cache(folder: Path) -> bool:
    """Whether ``folder`` (a directory) is empty or holds a jupyter-cache and nothing else."""
    names = {p.name for p in folder.iterdir()}
    return not names or ("global.db" in names and names <= set(NOTEBOOK_CACHE))


def guard_notebook_cache(folder, root=ROOT) -> bool:
    """Empty the book's notebook cache (jupyter-cache in ``folder``) if the sources changed.

    jupyter-cache keys a notebook by its own cells only; a notebook's outputs
    also depend on the library, the data and the environment. The stamp of
    those (:func:`sources_stamp`) is kept beside the cache; when it differs,
    the cache is removed so that every notebook is executed again (reading
    unchanged heavy results from this module's cache). Returns whether it was
    emptied. A ``ValueError`` if ``folder`` exists and is neither empty nor a
    jupyter-cache folder (nothing is removed then).
    """
    folder = Path(folder)
    if folder.exists() and not (folder.is_dir() and _is_notebook_cache(folder)):
        raise ValueError(f"{folder} is neither empty nor a jupyter-cache folder (global.db, "
                         "__version__.txt, executed/): not removed")
    stamp = folder.with_name(folder.name + ".sources")
    current = sources_stamp(root)
    if stamp.is_file() and stamp.read_text() == current and folder.exists():
        return False
    shutil.rmtree(folder, ignore_errors=True)
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.write_text(current)
    return True


# -------------------------------------------------------------------------- cache


def check_cache_location(folder) -> Path:
    """``folder`` as a results cache location; a ``ValueError`` saying why if it is refused.

    Refused: a relative path (the notebooks run in ``notebooks/``, the commands in the
    repository: one setting would make two caches), and a folder inside the repository
    other than a hidden one (``.cache``): the entries (``func_code.py`` among them)
    would land among the sources, where they would change the notebooks' stamp
    (:func:`sources_stamp`) and be linted as code; also the repository itself or a
    folder holding it.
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


def _store(function):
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


#: What :func:`_read` returns for a result that is not (or no longer) stored.
_MISSING = object()


def _read(store, key, args, kwargs):
    """The stored result of this call of ``store`` (see :func:`_store`), or :data:`_MISSING`.

    An entry that cannot be read back (a truncated or garbled file) is removed, with a
    ``RuntimeWarning`` naming the function and the entry's folder, and counts as missing:
    the caller computes it again, whether it is a direct call or a job of a sweep.
    """
    if not store.check_call_in_cache(key, args, kwargs, None):
        return _MISSING
    call_id = (store.func_id, store._get_args_id(key, args, kwargs, None))
    try:
        return store._load_item(call_id)
    except Exception as error:  # noqa: BLE001 (whatever unpickling a damaged file raises)
        where = Path(store.store_backend.location, *call_id)
        warnings.warn(f"results cache: the stored result of {store.func.__module__}."
                      f"{store.func.__qualname__} in {where} is damaged ({type(error).__name__}: "
                      f"{error}); it is removed and computed again", RuntimeWarning, stacklevel=3)
        store.store_backend.clear_item(call_id)
        return _MISSING


@contextlib.contextmanager
def _quiet():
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


def _normalise(signature, args, kwargs):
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
            args, kwargs = _normalise(signature, args, kwargs)
            bound = signature.bind(*args, **kwargs).arguments
            extra = [bound[n] for n in data_args if bound.get(n) is not None]
            key = code_key(function, depends, (*data, *extra))
            with _quiet(), _computing(function, key, args, kwargs):
                store = _store(function)
                result = _read(store, key, args, kwargs)
                if result is _MISSING:
                    compute = _by_name(function)
                    result = store(key, args, kwargs, lambda: compute(*args, **kwargs))
                return result

        wrapper.uncached = function
        wrapper.depends = depends
        wrapper.data = tuple(data)
        wrapper.data_args = tuple(data_args)
        return wrapper

    return decorate


# ------------------------------------------------------------------------ backends


def use_scheduler(address: str | None) -> None:
    """Run :func:`parallel_map` on the Dask scheduler at ``address`` (``None``: local loky).

    ``address`` looks like ``tcp://10.0.0.5:8786``; it is checked on first use.
    """
    global _scheduler
    if address is not None and not isinstance(address, str):
        raise TypeError(f"a scheduler address is a string like 'tcp://host:8786'; "
                        f"got {address!r}")
    while _clients:
        _clients.popitem()[1].close()
    _scheduler = address or None


def connect():
    """The Dask client of the configured scheduler, connected now; ``None`` if none is set.

    A ``ConnectionError`` naming the address if it cannot be reached or is not a Dask
    scheduler (a bounded handshake, :func:`_handshake`), a ``ValueError`` if it is
    malformed.
    """
    return None if _scheduler is None else _client(_scheduler)


def _check_address(address: str) -> None:
    """A ``ValueError`` naming ``address`` unless distributed can connect to such an address.

    Checked before a ``Client`` is made: one that fails on its address is closed at
    exit, after a 20 s wait and an ignored ``TimeoutError``. Accepted: a protocol
    distributed knows (``tcp://``, ``tls://``, ``inproc://``, ``ucx://``, ``ws://``,
    ``wss://``) or none (``host:port`` is TCP), and a port but for ``inproc://``.
    """
    from distributed.comm.addressing import parse_address, parse_host_port
    from distributed.comm.registry import get_backend

    try:
        scheme, location = parse_address(address)
        get_backend(scheme)
        if scheme != "inproc" and not 0 < parse_host_port(location)[1] < 65536:
            raise ValueError("the port is not in 1-65535")
    except ValueError as error:
        raise ValueError(f"Dask scheduler address {address!r} is malformed: {error}; "
                         "expected e.g. 'tcp://host:8786'") from None


def _handshake(address: str, timeout: float) -> None:
    """A ``ConnectionError`` naming ``address`` unless a Dask scheduler answers there within
    ``timeout`` seconds, connection and handshake included.

    Asked before a ``Client`` is made: a ``Client`` waits without bound for the
    handshake of a server that accepts the connection but is not a scheduler (an HTTP
    server, such as the dashboard's port), and fails deep inside on one that answers
    garbage ("Unable to allocate 3.07 EiB"), then waits 20 s more when it is deleted.
    Run on a thread of its own, so that it works also where an event loop is running
    (a notebook).
    """
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    from distributed.comm import connect as open_comm

    async def identity():
        comm = await open_comm(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    async def bounded():
        return await asyncio.wait_for(identity(), timeout)

    with ThreadPoolExecutor(1) as pool:
        try:
            reply = pool.submit(asyncio.run, bounded()).result()
        except TimeoutError:
            raise ConnectionError(f"cannot reach the Dask scheduler at {address!r} (set by "
                                  f"--scheduler, MIMESIS_SCHEDULER or use_scheduler): no Dask "
                                  f"handshake within {timeout} s (is it the dashboard's port? "
                                  "the scheduler's is 8786 by default)") from None
        except OSError as error:
            raise ConnectionError(f"cannot reach the Dask scheduler at {address!r} (set by "
                                  f"--scheduler, MIMESIS_SCHEDULER or use_scheduler): "
                                  f"{error}") from None
        except Exception as error:  # noqa: BLE001 (whatever a server that is not Dask causes)
            reply = error
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        detail = ("it answered bytes that are not Dask's protocol (read as a message of an "
                  "impossible size)" if isinstance(reply, MemoryError)
                  else f"{type(reply).__name__}: {reply}" if isinstance(reply, Exception)
                  else f"it answered {reply!r:.80}")
        raise ConnectionError(f"the server at {address!r} (set by --scheduler, "
                              f"MIMESIS_SCHEDULER or use_scheduler) is not a Dask scheduler: "
                              f"{detail}; expected e.g. 'tcp://host:8786'")


def check_scheduler() -> None:
    """Check the configured scheduler (``MIMESIS_SCHEDULER``, :func:`use_scheduler`), if any,
    without keeping a client: its address (:func:`_check_address`) and a bounded handshake
    (:func:`_handshake`). For a process that does not run the sweeps itself (``make book``
    executes the notebooks in kernels of their own); raises as :func:`connect` does."""
    if _scheduler is not None and _scheduler not in _clients:
        _check_address(_scheduler)
        _handshake(_scheduler, CONNECT_TIMEOUT)


def check_scheduler_option(parser, address=None) -> None:
    """A command line's scheduler, checked before any computing: ``address`` (its
    ``--scheduler``, if given) is used, then the configured scheduler (or
    ``MIMESIS_SCHEDULER``) is connected to; one that is malformed, unreachable or not
    Dask is a usage error of the ``argparse`` ``parser`` (exit 2) naming it."""
    try:
        if address:
            use_scheduler(address)
        connect()
    except (ConnectionError, TypeError, ValueError) as error:
        parser.error(f"--scheduler (or MIMESIS_SCHEDULER): {error}")


def _client(address: str):
    if address not in _clients:
        from distributed import Client

        _check_address(address)
        _handshake(address, CONNECT_TIMEOUT)
        try:
            _clients[address] = Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as error:
            raise ConnectionError(
                f"cannot reach the Dask scheduler at {address!r} (set by --scheduler, "
                f"MIMESIS_SCHEDULER or use_scheduler): {error}") from None
    return _clients[address]


def _progress(total, desc):
    return tqdm(total=total, desc=desc, leave=False, file=sys.stderr,
                disable=total == 0 or not sys.stderr.isatty())


def _run(function, jobs, bar):
    """``[function(*job) for job in jobs]`` on the configured backend, in job order."""
    if not jobs:
        return []
    if _scheduler is not None:
        client = _client(_scheduler)
        context = joblib.parallel_config(backend="dask", client=client)
        n_jobs = -1
    elif N_JOBS == 1 or len(jobs) == 1:
        context, n_jobs = joblib.parallel_config(backend="sequential"), 1
    else:
        context, n_jobs = joblib.parallel_config(backend="loky"), N_JOBS
    results = []
    with context, warnings.catch_warnings():
        # loky replaces a worker that left (idle timeout, or its memory check) and says so
        # from its own thread, into whichever notebook cell runs; the results are unchanged.
        warnings.filterwarnings("ignore", message="A worker stopped while some jobs were given")
        for result in joblib.Parallel(n_jobs=n_jobs, return_as="generator")(
                joblib.delayed(function)(*job) for job in jobs):
            results.append(result)
            bar.update()
    return results


def parallel_map(function, jobs, *, desc: str, cache_depends=None, cache_data=(),
                 progress=True) -> list:
    """``[function(*job) for job in jobs]`` over both cores or a Dask cluster; job order kept.

    ``function`` must be a top-level (picklable) function, or a
    :func:`functools.partial` of one, and each job a tuple of its positional
    arguments. With ``cache_depends`` (a tuple of module
    names, as for :func:`cached`; ``()`` for the function's own module only)
    each job's result is kept in the cache and only missing jobs run;
    ``cache_data`` lists data files read, as ``cached(data=...)``. ``desc``
    names the sweep's progress bar (``progress=False``: none). A :func:`cached`
    function is cached per job under its own ``depends`` and ``data``.
    """
    jobs = [tuple(job) for job in jobs]
    if hasattr(function, "uncached"):  # a @cached function: its declared dependencies
        cache_depends = function.depends if cache_depends is None else cache_depends
        cache_data = cache_data or function.data
        if function.data_args:
            raise ValueError(f"parallel_map cannot key {function.__qualname__}'s data_args "
                             f"{function.data_args}; pass the data as cache_data")
        function = function.uncached
    bar = _progress(len(jobs) if progress else 0, desc)
    try:
        if cache_depends is None:
            return _run(function, jobs, bar)
        base, bound, keywords = function, (), {}
        if isinstance(function, functools.partial):  # keyed as a call of the function itself
            base, bound, keywords = function.func, function.args, function.keywords
        store = _store(base)
        key = code_key(base, tuple(cache_depends), tuple(cache_data))
        signature = inspect.signature(base)
        calls = [_normalise(signature, (*bound, *job), keywords) for job in jobs]
        results = [None] * len(jobs)
        missing = []
        with _quiet():
            for i, (args, kwargs) in enumerate(calls):
                results[i] = _read(store, key, args, kwargs)
                if results[i] is _MISSING:
                    missing.append(i)
                else:
                    bar.update()
        computed = _run(function, [jobs[i] for i in missing], bar)
        with _quiet():
            for i, result in zip(missing, computed, strict=True):
                args, kwargs = calls[i]
                results[i] = store(key, args, kwargs, lambda result=result: result)
        return results
    finally:
        bar.close()


def main(argv=None) -> None:
    """``python -m replication.compute guard-notebook-cache FOLDER`` (``make book``)."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] != "guard-notebook-cache":
        sys.exit("usage: python -m replication.compute guard-notebook-cache FOLDER")
    try:
        emptied = guard_notebook_cache(argv[1])
    except (OSError, ValueError) as error:
        sys.exit(f"replication.compute guard-notebook-cache: {error}")
    if emptied:
        print(f"{argv[1]}: sources changed (or no cache yet): every notebook runs")


if __name__ == "__main__":
    main()
