"""The sweep runner (replication.pipeline.parallel): every backend, the cache per job, Dask."""

import contextlib
import re
import socket
import threading

import numpy as np
import pytest
from cache_jobs import CALLS, power

from replication.pipeline import parallel
from replication.pipeline.cache import cached
from replication.pipeline.parallel import connect, parallel_map, use_scheduler


def test_parallel_map_is_the_same_on_every_backend(cache, monkeypatch):
    from distributed import LocalCluster

    jobs = [(b, e) for b in range(-3, 4) for e in (1, 2, 3)]
    expected = [power(*job) for job in jobs]
    CALLS.clear()
    monkeypatch.setattr(parallel, "N_JOBS", 1)
    serial = parallel_map(power, jobs, desc="serial")
    monkeypatch.setattr(parallel, "N_JOBS", 2)
    loky = parallel_map(power, jobs, desc="loky")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster:
        use_scheduler(cluster.scheduler_address)
        dask = parallel_map(power, jobs, desc="dask")
        use_scheduler(None)
    for results in (serial, loky, dask):
        assert [r["value"] for r in results] == [r["value"] for r in expected]
        for got, want in zip(results, expected, strict=True):
            np.testing.assert_array_equal(got["array"], want["array"])


def test_parallel_map_caches_each_job_for_direct_calls(cache, capsys):
    jobs = [(2, 3), (5, 1)]
    assert [r["value"] for r in parallel_map(power, jobs, desc="sweep", cache_depends=())] == [8, 5]
    assert CALLS == []  # computed in the worker processes
    direct = cached()(power)
    assert direct(2, 3)["value"] == 8 and direct(5, 1)["value"] == 5
    assert CALLS == [], "the sweep's results must be the direct call's cache entries"
    assert [r["value"] for r in parallel_map(direct, [(2, 3), (3, 2)], desc="sweep")] == [8, 9]
    assert capsys.readouterr().err == "", "no progress bar when stderr is not a terminal"


def test_bad_scheduler_address_is_a_clear_error(cache, monkeypatch):
    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT", 1)
    use_scheduler("tcp://127.0.0.1:9")
    with pytest.raises(ConnectionError, match=r"tcp://127\.0\.0\.1:9"):
        parallel_map(power, [(1, 1), (2, 2)], desc="unreachable")
    with pytest.raises(TypeError, match="8786"):
        use_scheduler(8786)


def _loopback_server(answer):
    """A loopback TCP server answering every connection with ``answer`` (bytes; ``None``:
    silence), on a daemon thread; returns its ``tcp://`` address."""
    import threading

    server = socket.create_server(("127.0.0.1", 0))
    held = []

    def serve():
        while True:
            connection, _ = server.accept()
            held.append(connection)
            if answer is not None:
                with contextlib.suppress(OSError):
                    connection.recv(4096)
                    connection.sendall(answer)

    threading.Thread(target=serve, daemon=True).start()
    return f"tcp://127.0.0.1:{server.getsockname()[1]}"


@pytest.mark.parametrize("answer, reason", [
    (None, r"no Dask handshake within 1 s .*dashboard"),  # accepts, then says nothing
    (b"HTTP/1.0 400 Bad request\r\n\r\n", r"no Dask handshake|is not a Dask scheduler"),
    (bytes(range(256)) * 8, r"is not a Dask scheduler"),  # garbage ("3.07 EiB")
])
def test_a_server_that_is_not_dask_is_named_within_the_timeout(cache, monkeypatch, answer,
                                                                reason):

    import distributed

    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT", 1)
    monkeypatch.setattr(distributed, "Client", lambda *a, **k: pytest.fail("a Client was made"))
    address = _loopback_server(answer)
    use_scheduler(address)
    raised = []
    asking = threading.Thread(target=lambda: raised.append(pytest.raises(ConnectionError,
                                                                         connect)))
    asking.start()
    asking.join(60)  # a bound, not a timing: the handshake gives up after CONNECT_TIMEOUT
    assert not asking.is_alive(), f"connecting to {address} hangs"
    assert raised and re.search(reason, str(raised[0].value)), raised
    assert repr(address) in str(raised[0].value)


def test_a_real_scheduler_passes_the_handshake(cache):
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster:
        parallel._handshake(cluster.scheduler_address, 5)


@pytest.mark.parametrize("address, reason", [
    ("http://127.0.0.1:8786", "unknown address scheme 'http'"),
    ("127.0.0.1", "missing port number"),
    ("tcp://127.0.0.1:port", "invalid literal"),
    ("tcp://127.0.0.1:99999", "not in 1-65535"),
])
def test_a_malformed_scheduler_address_is_refused_before_any_client(cache, monkeypatch,
                                                                    address, reason):
    # A Client that fails on its address is closed at exit: 20 s and a TimeoutError later.
    import distributed

    def no_client(*args, **kwargs):
        raise AssertionError("no Client for a malformed address")

    monkeypatch.setattr(distributed, "Client", no_client)
    use_scheduler(address)
    with pytest.raises(ValueError, match=rf"{re.escape(repr(address))} is malformed: .*{reason}"):
        connect()
    for good in ("127.0.0.1:8786", "tls://[::1]:8786", "inproc://10.0.0.5/123/1"):
        parallel._check_address(good)


def test_a_partial_shares_the_entries_of_its_function(cache):
    from functools import partial

    cubed = partial(power, exponent=3)
    assert [r["value"] for r in parallel_map(cubed, [(2,), (3,)], desc="partial",
                                             cache_depends=())] == [8, 27]
    assert cached()(power)(3, 3)["value"] == 27
    assert CALLS == [], "power(3, exponent=3) must come from the sweep's entry"
