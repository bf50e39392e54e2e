"""The results store (replication.pipeline.store, store_tasks): read before the cache,
recorded, rewritten whole or not at all, and bad entries caught by their hash and named."""

import hashlib
import importlib
import io
import json
import sys
import warnings
import zipfile

import numpy as np
import pytest

from replication.pipeline import cache, parallel, serialize, store, store_tasks
from replication.pipeline.serialize import dumps

TOY = '''
import numpy as np
from replication.pipeline.cache import cached
from replication.pipeline.parallel import parallel_map

CALLS = []


@cached()
def square(n):
    CALLS.append(("square", n))
    return {"n": n, "squares": np.arange(n) ** 2 + OFFSET}


@cached()
def refuse(n):
    raise ValueError(f"n must be positive, got {n}")


@cached()
def scaled(values, scale):
    CALLS.append(("scaled", scale))
    return {"scale": scale, "values": values * scale}


@cached()
def outer(n):
    CALLS.append(("outer", n))
    return [square(k)["n"] for k in range(n)]


def cube(n):
    return n ** 3


def sweep(ns):
    return parallel_map(cube, [(n,) for n in ns], desc="cubes", cache_depends=())
'''


@pytest.fixture
def toy(tmp_path, monkeypatch):
    """An importable module of cached functions, an empty cache, store and recording."""
    folder = tmp_path / "modules"
    folder.mkdir()
    monkeypatch.syspath_prepend(str(folder))
    monkeypatch.setattr(cache, "CACHE_DIR", tmp_path / "cache")
    monkeypatch.setattr(store, "STORE_DIR", tmp_path / "store")
    monkeypatch.setattr(store, "PACKAGES", (*store.PACKAGES, "toystore"))
    monkeypatch.setenv(store.ENV_RECORD, str(tmp_path / "record"))
    monkeypatch.delenv(store.ENV_STORE, raising=False)
    store._warned.clear()

    def load(offset=0):
        (folder / "toystore.py").write_text(TOY + f"\nOFFSET = {offset}\n")
        importlib.invalidate_caches()
        sys.modules.pop("toystore", None)
        return importlib.import_module("toystore")

    load.record = tmp_path / "record"
    load.store = tmp_path / "store"
    load.cache = tmp_path / "cache"
    return load


def fresh_cache(toy, monkeypatch, name="cache2"):
    monkeypatch.setattr(cache, "CACHE_DIR", toy.cache.parent / name)


def snapshot(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def build(toy, monkeypatch):
    """A store of square(3) and square(4), written from their recording; a fresh cache."""
    module = toy()
    module.square(3)
    module.square(4)
    store_tasks.write([toy.record], log=lambda *_: None)
    fresh_cache(toy, monkeypatch)
    module.CALLS.clear()
    return module


def entry_of(toy, n):
    listed = store.manifest(toy.store)
    return next(name for name in listed
                if store.read_entry(name, toy.store)["call"]["args"] == (n,))


def test_only_outermost_project_calls_are_recorded_named_as_the_cache_names_them(toy):
    module = toy()
    module.outer(3)
    recorded = sorted(p.relative_to(toy.record).as_posix() for p in toy.record.rglob("*.npz"))
    assert len(recorded) == 1 and recorded[0].startswith("toystore/outer/")
    assert (toy.cache / recorded[0].removesuffix(".npz")).is_dir(), "the cache's own name"
    calls = store_tasks.recorded_calls([toy.record])
    assert [c["args"] for c in calls.values()] == [(3,)]


def test_a_live_function_is_not_recorded(toy, monkeypatch):
    module = toy()
    monkeypatch.setattr(store, "LIVE", ("toystore:square",))
    module.square(3)
    module.outer(2)
    recorded = sorted(p.relative_to(toy.record).as_posix() for p in toy.record.rglob("*.npz"))
    assert [r.split("/")[1] for r in recorded] == ["outer"]


def test_a_call_that_raises_is_not_recorded(toy):
    module = toy()
    with pytest.raises(ValueError, match="got -1"):
        module.refuse(-1)
    with pytest.raises(TypeError):
        module.sweep(["a"])
    assert not toy.record.exists()


def test_a_stored_result_is_read_before_the_cache_and_nothing_is_computed(toy, monkeypatch):
    module = build(toy, monkeypatch)
    got = module.square(4)
    assert module.CALLS == []
    assert np.array_equal(got["squares"], np.arange(4) ** 2)
    assert store_tasks.problems([toy.record]) == ([], [])


def test_sweeps_read_the_store_job_by_job(toy, monkeypatch):
    monkeypatch.setattr(parallel, "N_JOBS", 1)  # loky's workers may predate the toy module
    module = toy()
    assert module.sweep([2, 3]) == [8, 27]
    store_tasks.write([toy.record], log=lambda *_: None)
    assert len(store.manifest()) == 2
    fresh_cache(toy, monkeypatch)
    monkeypatch.setattr(parallel, "_run",
                        lambda f, jobs, bar: [] if not jobs else pytest.fail("a job was run"))
    assert module.sweep([2, 3]) == [8, 27]


@pytest.mark.parametrize("damage", ["corrupted", "truncated", "hand-edited", "deleted"])
def test_a_damaged_entry_is_named_never_used_and_computed_instead(toy, monkeypatch, damage):
    module = build(toy, monkeypatch)
    name = entry_of(toy, 4)
    path = toy.store / store.manifest(toy.store)[name]["file"]
    data = bytearray(path.read_bytes())
    if damage == "corrupted":
        data[len(data) // 2] ^= 0xFF
        path.write_bytes(bytes(data))
    elif damage == "truncated":
        path.write_bytes(bytes(data[: len(data) // 2]))
    elif damage == "hand-edited":  # a valid file of another result, the manifest untouched
        call = store.read_entry(name, toy.store)["call"]
        path.write_bytes(dumps({"call": call, "result": {"n": 4, "squares": np.zeros(4)}}))
    else:
        path.unlink()
    with pytest.warns(RuntimeWarning, match=rf"store entry {name}.*run make store"):
        got = module.square(4)
    assert module.CALLS == [("square", 4)], "computed, not read"
    assert np.array_equal(got["squares"], np.arange(4) ** 2)
    failures, _ = store_tasks.problems([toy.record])
    assert len(failures) == 1 and failures[0].startswith("damaged:") and name in failures[0]
    module.square(3)
    assert module.CALLS == [("square", 4)], "the intact entry is still read"


@pytest.mark.parametrize("damage", ["corrupted", "truncated", "deleted"])
def test_a_damaged_array_pack_is_named_and_its_entries_computed_instead(toy, monkeypatch,
                                                                         damage):
    module = toy()
    module.square(4)
    module.scaled(np.arange(5.0), 2.0)
    store_tasks.write([toy.record], log=lambda *_: None)
    fresh_cache(toy, monkeypatch)
    module.CALLS.clear()
    listed = store.read_manifest(toy.store)
    assert sorted(listed["arrays"]) == ["toystore:scaled", "toystore:square"], "one per function"
    name = next(n for n, e in listed["entries"].items() if e["function"] == "toystore:square")
    path = toy.store / listed["arrays"]["toystore:square"]["file"]
    assert path.relative_to(toy.store).as_posix().startswith("arrays/toystore/square.")
    if damage == "deleted":
        path.unlink()
    else:
        data = bytearray(path.read_bytes())
        if damage == "corrupted":
            data[len(data) // 2] ^= 0xFF
        path.write_bytes(bytes(data if damage == "corrupted" else data[: len(data) // 2]))
    with pytest.warns(RuntimeWarning, match=rf"store entry {name}'s array pack toystore:square"
                                            ".*run make store"):
        got = module.square(4)
    assert module.CALLS == [("square", 4)], "computed, not read"
    assert np.array_equal(got["squares"], np.arange(4) ** 2)
    failures, _ = store_tasks.problems([toy.record])
    assert len(failures) == 1 and failures[0].startswith("damaged:") and name in failures[0]
    module.scaled(np.arange(5.0), 2.0)
    assert module.CALLS == [("square", 4)], "the entry whose pack is intact is still read"
    store_tasks.write([toy.record], log=lambda *_: None)
    assert store_tasks.problems([toy.record]) == ([], []), "make store repairs it"


def test_arrays_that_several_entries_hold_are_stored_once_store_wide(toy, monkeypatch):
    module = toy()
    data = np.linspace(0.0, 1.0, 2000)
    assert module.scaled(data, 2.0)["scale"] == module.scaled(data.copy(), 3.0)["scale"] - 1
    store_tasks.write([toy.record], log=lambda *_: None)
    listed = store.read_manifest(toy.store)
    entries = {n: store.load_entry(n, toy.store) for n in listed["entries"]}
    assert len(entries) == 2
    held = [set(e.arrays) for e in entries.values()]
    shared = held[0] & held[1]
    assert len(shared) == 1, "the argument, the same in both calls, and nothing else"
    in_packs = [name for prefix, item in listed["arrays"].items()
                for name in np.load(toy.store / item["file"], allow_pickle=False).files]
    assert sorted(in_packs) == sorted(held[0] | held[1]), "each array once, in one pack"
    for entry in entries.values():
        assert zipfile.ZipFile(io.BytesIO(entry.data)).namelist() == ["call.json.npy",
                                                                       "result.json.npy"]
    fresh_cache(toy, monkeypatch)
    assert np.array_equal(module.scaled(data, 3.0)["values"], data * 3.0)
    assert module.CALLS == [("scaled", 2.0), ("scaled", 3.0)], "read, not computed"


def test_the_check_names_an_absent_store_and_an_inexact_entry(toy, monkeypatch):
    module = toy()
    module.square(3)
    failures, _ = store_tasks.problems([toy.record])
    assert len(failures) == 1 and failures[0].startswith("absent:") and "1 result" in failures[0]
    store_tasks.write([toy.record], log=lambda *_: None)
    # a valid entry whose JSON is not what encoding its decoded parts gives (a hand-written
    # file with its hash put into the manifest): read, but not proven exact
    name = entry_of(toy, 3)
    manifest = json.loads((toy.store / store.MANIFEST).read_text())
    path = toy.store / manifest["entries"][name]["file"]
    members = serialize.unpack(path.read_bytes())
    tree = json.loads(members["result.json"].tobytes())
    text = json.dumps(tree, indent=2).encode()
    members["result.json"] = np.frombuffer(text, dtype=np.uint8)
    data = serialize.pack(members)
    path.write_bytes(data)
    manifest["entries"][name]["sha256"] = hashlib.sha256(data).hexdigest()
    (toy.store / store.MANIFEST).write_text(json.dumps(manifest))
    failures, _ = store_tasks.problems([toy.record])
    assert len(failures) == 1 and failures[0].startswith(f"inexact: {name}")


def test_after_a_code_change_entries_are_stale_missing_and_never_read(toy, monkeypatch):
    build(toy, monkeypatch)
    old = set(store.manifest(toy.store))
    module = toy(offset=1)  # other code: every key changes
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = module.square(4)
    assert module.CALLS == [("square", 4)]
    assert np.array_equal(got["squares"], np.arange(4) ** 2 + 1), "never the old result"
    failures, _ = store_tasks.problems([toy.record])
    assert sorted(f.split(":")[0] for f in failures) == ["missing", "stale", "stale"]
    assert all(any(n in f for f in failures) for n in old)
    store_tasks.write([toy.record], log=lambda *_: None)
    assert set(store.manifest(toy.store)).isdisjoint(old), "the stale entries are pruned"
    assert len(store.manifest(toy.store)) == 1, "square(4) of the new code (the only one "\
        "recorded by it)"


def test_a_store_of_other_code_is_ignored_entry_by_entry(toy, monkeypatch):
    module = build(toy, monkeypatch)
    name = entry_of(toy, 3)
    manifest = json.loads((toy.store / store.MANIFEST).read_text())
    manifest["entries"][name]["code"] = "0" * 64
    entry = toy.store / manifest["entries"][name]["file"]
    parts = store.read_entry(name, toy.store)
    data = dumps({"call": {**parts["call"], "code": "0" * 64}, "result": parts["result"]})
    entry.write_bytes(data)
    manifest["entries"][name]["sha256"] = hashlib.sha256(data).hexdigest()
    (toy.store / store.MANIFEST).write_text(json.dumps(manifest))
    with pytest.warns(RuntimeWarning, match=f"{name} was written by other code"):
        module.square(3)
    module.square(4)
    assert module.CALLS == [("square", 3)], "the other entry is still read"


def test_a_manifest_of_another_format_is_refused_whole(toy, monkeypatch):
    module = build(toy, monkeypatch)
    (toy.store / store.MANIFEST).write_text(json.dumps({"format": 0, "entries": {}}))
    with pytest.warns(RuntimeWarning, match=f"not a store manifest of format {store.FORMAT}"):
        module.square(3)
    assert module.CALLS == [("square", 3)]
    assert "not a store manifest" in store_tasks.problems([toy.record])[0][0]


@pytest.mark.parametrize("where", ["computing", "replacing the manifest"])
def test_an_interrupted_make_store_leaves_the_old_store_as_it_was(toy, monkeypatch, where):
    module = build(toy, monkeypatch)
    before = snapshot(toy.store)
    module.square(5)  # a new call: make store must compute it
    fresh_cache(toy, monkeypatch, "cache3")
    if where == "computing":
        monkeypatch.setattr(store_tasks, "compute_call",
                            lambda call: (_ for _ in ()).throw(KeyboardInterrupt))
    else:
        replace = store_tasks.os.replace

        def interrupted(source, target):
            if str(target).endswith(store.MANIFEST):
                raise KeyboardInterrupt
            replace(source, target)
        monkeypatch.setattr(store_tasks.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        store_tasks.write([toy.record], log=lambda *_: None)
    after = {k: v for k, v in snapshot(toy.store).items() if not k.split("/")[-1][0] == "."}
    assert {k: v for k, v in after.items() if k in before} == before
    assert set(store.manifest(toy.store)) == {entry_of(toy, 3), entry_of(toy, 4)}


def test_make_store_prunes_what_no_call_asks_for_and_keeps_intact_entries(toy, monkeypatch):
    build(toy, monkeypatch)
    keep, drop = entry_of(toy, 3), entry_of(toy, 4)
    kept_bytes = (toy.store / store.manifest(toy.store)[keep]["file"]).read_bytes()
    (toy.record / f"{drop}.npz").unlink()
    monkeypatch.setattr(store_tasks, "compute_call", lambda call: pytest.fail("recomputed"))
    store_tasks.write([toy.record], log=lambda *_: None)
    assert list(store.manifest(toy.store)) == [keep]
    assert (toy.store / store.manifest(toy.store)[keep]["file"]).read_bytes() == kept_bytes
    listed = store.read_manifest(toy.store)
    assert sorted(p.relative_to(toy.store).as_posix() for p in toy.store.rglob("*")
                  if p.is_file()) == sorted([store.MANIFEST, listed["entries"][keep]["file"],
                                             *(e["file"] for e in listed["arrays"].values())])
    assert len(listed["arrays"]) == 1, "only the pack of the kept entry's array"


def test_verify_recomputes_from_scratch_and_names_what_differs(toy, monkeypatch):
    module = build(toy, monkeypatch)
    monkeypatch.setenv("MIMESIS_CACHE", str(toy.cache))
    assert store_tasks.verify(log=lambda *_: None) == []
    assert sorted(module.CALLS) == [("square", 3), ("square", 4)], "computed, nothing read"
    toy(offset=2)  # the code now computes other results under the same names' calls
    differ = store_tasks.verify(log=lambda *_: None)
    assert len(differ) == 2 and all("['squares']" in d for d in differ)


def test_the_sample_names_what_differs_and_draws_afresh(monkeypatch):
    drawn = []

    def samples(rng, folder=None):
        drawn.append(rng.random())
        yield "trial same", (1.0, np.arange(3)), lambda: (1.0, np.arange(3))
        yield "GA run off", {"e_theta": 0.25}, lambda: {"e_theta": 0.2500001}

    monkeypatch.setattr(store_tasks, "samples", samples)
    lines = []
    differ = store_tasks.sample(log=lines.append)
    assert differ == ["GA run off: value['e_theta']: 0.25 != 0.2500001"]
    assert lines[0].startswith("store sample: seed ") and "same" in lines[1]
    store_tasks.sample(log=lines.append)
    assert drawn[0] != drawn[1], "a fresh draw each run"
    assert store_tasks.sample(seed=5, log=lines.append) == differ
    assert store_tasks.sample(seed=5, log=lines.append) and drawn[2] == drawn[3]


def test_a_store_over_its_size_limit_fails_the_check(toy, monkeypatch):
    build(toy, monkeypatch)
    monkeypatch.setattr(store_tasks, "SIZE_LIMIT", 100)
    failures, _ = store_tasks.problems([toy.record])
    assert len(failures) == 1 and failures[0].startswith("size:")


def test_a_call_names_its_data_relative_to_the_repository(tmp_path):
    """A clone elsewhere (CI's) computes the same code key from a stored call: the data
    folders inside the repository are named relative to it, others as given."""
    inside = store.ROOT / "data" / "demonstrations"
    call = store.call_part("m:f", (), (inside, tmp_path), "key", (), {})
    assert call["data"] == ("data/demonstrations", str(tmp_path))
    assert cache.code_key(square_source, (), call["data"]) == cache.code_key(
        square_source, (), (inside, tmp_path))


def square_source(n):
    return n * n
