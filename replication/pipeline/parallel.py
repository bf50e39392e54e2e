"""One way to run sweeps: a list of jobs over both cores or a Dask cluster.

:func:`parallel_map` runs a list of jobs over both cores (joblib's ``loky``
processes), or on a Dask cluster when a scheduler address is set
(:func:`use_scheduler`, the environment variable ``MIMESIS_SCHEDULER``, the
command line's ``--scheduler``). The cache (:mod:`replication.pipeline.cache`) is
read and written by the calling process only (the results store,
:mod:`replication.pipeline.store`, read first), so workers need no shared disk;
results come back in job order and are the same whatever the backend. One progress
bar per sweep goes to the terminal (stderr); none appears when stderr is not a
terminal (notebooks, CI logs).
"""

from __future__ import annotations

import functools
import inspect
import os
import sys
import warnings

import joblib
from tqdm import tqdm

from replication.pipeline import store as results_store
from replication.pipeline.cache import (
    MISSING,
    bound_call,
    code_key,
    entry_of,
    function_name,
    quiet_joblib,
    read_entry,
)

#: Processes of the default (loky) backend: the machine has two cores.
N_JOBS = 2
#: Seconds to wait for a Dask scheduler (connection and handshake) before giving up.
CONNECT_TIMEOUT = 10

_scheduler: str | None = os.environ.get("MIMESIS_SCHEDULER") or None
_clients: dict = {}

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
        store = entry_of(base)
        key = code_key(base, tuple(cache_depends), tuple(cache_data))
        signature = inspect.signature(base)
        calls = [bound_call(signature, (*bound, *job), keywords) for job in jobs]
        results = [None] * len(jobs)
        missing = []
        with quiet_joblib():
            names = [results_store.entry_name(store, key, *call) for call in calls]
            for i, (args, kwargs) in enumerate(calls):
                results[i] = results_store.lookup(names[i], key)  # the results store first
                if results[i] is results_store.MISSING:
                    results[i] = read_entry(store, key, args, kwargs)
                if results[i] is MISSING:
                    missing.append(i)
                else:
                    bar.update()
        computed = _run(function, [jobs[i] for i in missing], bar)
        with quiet_joblib():
            for i, result in zip(missing, computed, strict=True):
                args, kwargs = calls[i]
                results[i] = store(key, args, kwargs, lambda result=result: result)
        for name, (args, kwargs) in zip(names, calls, strict=True):  # for the results store
            results_store.record(name, function_name(base), cache_depends, cache_data, key,
                                 args, kwargs)
        return results
    finally:
        bar.close()


