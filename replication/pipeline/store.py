"""The committed results store: the heavy results the book, ``make reproduce`` and the tests
read, in ``data/store/``, keyed as the results cache keys them.

An entry is one call of a cached function (:func:`replication.pipeline.cache.cached`, or a
job of a cached :func:`~replication.pipeline.parallel.parallel_map`). Its name is the
cache's own: ``<module path>/<function>/<argument hash>``, the hash of (code key,
arguments) that joblib computes, so a changed source, dependency, data file or pin gives
a new name and an entry of other code is never read. Its file, ``<name>.<sha256[:16]>.npz``,
holds two parts as JSON (:mod:`replication.pipeline.serialize`, no pickles): ``call`` (the
function ``module:qualname``, its ``depends`` and ``data``, the code key, the arguments)
and ``result``. Their arrays are kept once for the whole store, content-addressed: an
array is named by the SHA-256 of its ``.npy`` bytes and lies in one pack, an ``.npz`` of
one member per array: the pack of the first function (by ``module:qualname``) whose
entries refer to it, ``arrays/<module path>/<function>.<sha256[:16]>.npz``. So the motion
data that many entries take as arguments, or that many results hold, is stored once, and
a refresh that changes one function's results rewrites that function's pack, not the
others'. ``MANIFEST.json`` lists every entry (with the packs its arrays lie in) and every
pack, each with the SHA-256 of its file's bytes:

    {"format": 2,
     "entries": {"<name>": {"file": ..., "sha256": ..., "bytes": ..., "packs": [...],
                            "function": "module:qualname", "code": ...}},
     "arrays": {"module:qualname": {"file": ..., "sha256": ..., "bytes": ...}}}

The cache asks :func:`lookup` before its own folder; a hit returns the decoded result, so
a fresh clone computes nothing that is stored. An entry whose file or packs are missing,
or whose bytes do not match the manifest's hash (truncated, corrupted, edited by hand), is
never used: a warning names it and ``make store``, and the call computes as if nothing
were stored. ``MIMESIS_STORE=off`` skips the store (``make verify`` recomputes with it off).

Which entries the book needs is recorded, not listed by hand: with ``MIMESIS_RECORD``
set to a folder, every outermost cached call (one not made inside another cached call
of the same process) of a project function is written there as its ``call`` part
(:func:`record`). ``make store`` records the notebooks, ``make reproduce``'s commands
and the tests, and rewrites the store from the recording
(:mod:`replication.pipeline.store_tasks`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

from replication.pipeline.serialize import dumps, loads, references, unpack

ROOT = Path(__file__).resolve().parents[2]
#: Where the store is, in the repository.
STORE_DIR = ROOT / "data" / "store"
MANIFEST = "MANIFEST.json"
#: The manifest's format; a manifest of another format is ignored whole, with a warning.
FORMAT = 2
#: ``MIMESIS_STORE=off``: the store is not read.
ENV_STORE = "MIMESIS_STORE"
#: ``MIMESIS_RECORD=<folder>``: the outermost cached calls are recorded there.
ENV_RECORD = "MIMESIS_RECORD"
#: The packages whose cached functions are stored (not the tests' own toy functions).
PACKAGES = ("mimesis", "robot", "replication")
#: Cached functions computed live by every build, never stored: the MuJoCo renders, a few
#: seconds each, whose pictures would take a fifth of the store's size limit (4.7 MB).
LIVE = ("robot.render:render_keyframes",)
#: The command that refreshes the store, named by every message about it.
REFRESH = "make store"

MISSING = object()
_depth = 0
_manifests: dict = {}
_warned: set = set()


class StoreError(RuntimeError):
    """An entry that cannot be used (missing file, wrong hash, undecodable), named."""


def enabled() -> bool:
    """Whether the store is read (``MIMESIS_STORE`` is not ``off``)."""
    return os.environ.get(ENV_STORE, "").lower() != "off"


def entry_name(memorized, key, args, kwargs) -> str:
    """The name of the entry of this call: the cache's folder of it under its root, e.g.
    ``replication/huang/experiment/run_scenario/773afb3d...``. ``memorized`` is the joblib
    function :func:`replication.pipeline.cache.entry_of` makes, ``key`` the call's code key."""
    return f"{memorized.func_id}/{memorized._get_args_id(key, args, kwargs, None)}"


def read_manifest(folder=None) -> dict:
    """The manifest of the store in ``folder`` (default :data:`STORE_DIR`): ``{"entries":
    ..., "arrays": ...}``, both empty if it has none. One that is not JSON of this
    :data:`FORMAT` is a :class:`StoreError` naming it (read once per change of the file)."""
    path = Path(folder or STORE_DIR) / MANIFEST
    try:
        stat = path.stat()
    except FileNotFoundError:
        return {"entries": {}, "arrays": {}}
    stamp = (str(path), stat.st_mtime_ns, stat.st_size)
    if stamp not in _manifests:
        try:
            content = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
            raise StoreError(f"{path} is not a store manifest ({error}); run {REFRESH}") from None
        if not isinstance(content, dict) or content.get("format") != FORMAT or not all(
                isinstance(content.get(k), dict) for k in ("entries", "arrays")):
            raise StoreError(f"{path} is not a store manifest of format {FORMAT} (written by "
                             f"other code?); run {REFRESH}")
        _manifests.clear()
        _manifests[stamp] = {"entries": content["entries"], "arrays": content["arrays"]}
    return _manifests[stamp]


def pack_stem(function: str) -> str:
    """Where the array pack of ``function`` (``module:qualname``) lies in the store, without
    its hash: ``arrays/<module path>/<qualname>``."""
    module, _, qualname = function.partition(":")
    return f"arrays/{module.replace('.', '/')}/{qualname}"


def manifest(folder=None) -> dict:
    """The entries of the store in ``folder`` by name (:func:`read_manifest`)."""
    return read_manifest(folder)["entries"]


def _checked(folder: Path, listed: dict, what: str) -> bytes:
    """The bytes of the file ``listed`` (a manifest item) names, checked against its hash;
    a :class:`StoreError` naming ``what`` if it cannot be read or does not match."""
    path = folder / listed["file"]
    try:
        data = path.read_bytes()
    except OSError as error:
        raise StoreError(f"{what}: its file {path} cannot be read ({error}); "
                         f"run {REFRESH}") from None
    digest = hashlib.sha256(data).hexdigest()
    if digest != listed["sha256"]:
        raise StoreError(f"{what}: {path} does not match its hash in the manifest "
                         f"({len(data)} bytes, sha256 {digest[:12]}..., manifest "
                         f"{listed['sha256'][:12]}...: truncated, corrupted or edited); "
                         f"run {REFRESH}")
    return data


@dataclass(frozen=True)
class Entry:
    """One stored entry read back: its file's ``data``, the ``arrays`` it refers to (by
    SHA-256) and its decoded ``parts`` (``call``, ``result``)."""

    data: bytes
    arrays: dict
    parts: dict


def load_entry(name, folder=None) -> Entry:
    """Entry ``name`` and its arrays, every file checked against the manifest's hash; a
    :class:`StoreError` naming the entry and :data:`REFRESH` if it is not listed, a file is
    missing, its bytes (truncated, corrupted, edited) do not match, or it cannot be decoded."""
    folder = Path(folder or STORE_DIR)
    listed = read_manifest(folder)
    if name not in listed["entries"]:
        raise StoreError(f"store entry {name} is not in {folder / MANIFEST}")
    data = _checked(folder, listed["entries"][name], f"store entry {name}")
    try:
        refs = references(data)
    except (TypeError, ValueError, KeyError) as error:
        raise StoreError(f"store entry {name} cannot be decoded ({error}); "
                         f"run {REFRESH}") from None
    arrays = {}
    for function in listed["entries"][name].get("packs", ()):
        pack = listed["arrays"].get(function)
        if pack is None:
            raise StoreError(f"store entry {name}: its array pack {function} is not in the "
                             f"manifest; run {REFRESH}")
        arrays.update(unpack(_checked(folder, pack, f"store entry {name}'s array pack "
                                                    f"{function}"), refs - arrays.keys()))
    if missing := refs - arrays.keys():
        raise StoreError(f"store entry {name}: {len(missing)} of its arrays (e.g. "
                         f"{min(missing)[:12]}...) are in none of its packs; run {REFRESH}")
    try:
        return Entry(data, arrays, loads(data, arrays))
    except (TypeError, ValueError) as error:
        raise StoreError(f"store entry {name} cannot be decoded ({error}); "
                         f"run {REFRESH}") from None


def read_entry(name, folder=None) -> dict:
    """The parts (``call``, ``result``) of entry ``name`` (:func:`load_entry`)."""
    return load_entry(name, folder).parts


def lookup(name, key):
    """The stored result of entry ``name`` (:func:`entry_name`) of a call with code key
    ``key``, or :data:`MISSING`: not stored, store off, or the entry unusable (then a
    ``RuntimeWarning`` names it and :data:`REFRESH`, once per process)."""
    if not enabled():
        return MISSING
    try:
        if name not in manifest():
            return MISSING
        parts = read_entry(name)
        if parts["call"]["code"] != key:
            raise StoreError(f"store entry {name} was written by other code; run {REFRESH}")
        return parts["result"]
    except StoreError as error:
        if str(error) not in _warned:
            _warned.add(str(error))
            warnings.warn(f"results store: {error}; it is computed instead", RuntimeWarning,
                          stacklevel=3)
        return MISSING


def portable(path) -> str:
    """``path`` as an entry names it: relative to the repository (POSIX) when inside it, so
    that a clone elsewhere reads the same data (the results cache resolves it there)."""
    path = Path(path)
    if path.is_absolute() and path.resolve().is_relative_to(ROOT):
        return path.resolve().relative_to(ROOT).as_posix()
    return str(path)


def call_part(function, depends, data, key, args, kwargs) -> dict:
    """What an entry's ``call`` part holds, enough to compute it again: ``function``
    (``"module:qualname"``), its ``depends`` and ``data`` (:func:`portable`), the code
    ``key``, the arguments."""
    return {"function": function, "depends": tuple(depends),
            "data": tuple(portable(d) for d in data), "code": key, "args": tuple(args),
            "kwargs": dict(kwargs)}


def record(name, function, depends, data, key, args, kwargs) -> None:
    """Record this call as ``<MIMESIS_RECORD>/<name>.npz`` (its ``call`` part with its arrays,
    written whole, once) if recording is on and it is an outermost call (:func:`nested`) of a
    function ``"module:qualname"`` of :data:`PACKAGES` and not :data:`LIVE`."""
    folder = os.environ.get(ENV_RECORD)
    if (not folder or _depth or function.split(".")[0].split(":")[0] not in PACKAGES
            or function in LIVE):
        return
    path = Path(folder) / f"{name}.npz"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        temporary.write_bytes(dumps({"call": call_part(function, depends, data, key, args,
                                                       kwargs)}))
        os.replace(temporary, path)


@contextlib.contextmanager
def nested():
    """Around a cached call's computation: the cached calls it makes are not outermost."""
    global _depth
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1
