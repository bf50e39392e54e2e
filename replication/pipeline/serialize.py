"""A portable, exact encoding of the project's results: JSON for the structure, ``.npy`` for arrays.

:func:`encode` turns a value into a JSON tree and its arrays, each named by the SHA-256
of its ``.npy`` bytes (:func:`array_name`; content-addressed: equal arrays are one,
wherever they occur);
:func:`decode` reverses it exactly (:func:`identical` holds). :func:`dumps` packs named
parts into the bytes of an ``.npz`` file, one member ``PART.json`` (UTF-8 JSON as
``uint8``) per part and the arrays as members ``array.<name>``, or, given a dict
``arrays``, puts the arrays there instead (the results store keeps them once for all its
entries, :func:`pack`). Every file is readable with ``numpy.load(...,
allow_pickle=False)``; the same value always gives the same bytes (members in a fixed
order, fixed time stamps), so a file's hash says whether its content changed.

Only these types are encoded, any other is refused by name (no pickles, nothing that
runs code on decoding):

- ``None``, ``bool``, ``int``, ``float`` (nan and infinities included), ``str``, ``bytes``;
- ``list``, ``tuple``, ``dict`` (any encodable keys, order kept);
- numpy arrays of numbers, booleans or fixed-width strings (not ``object``), their memory
  layout kept (a strided view, e.g. columns of a wider array, as a view of the memory it
  spans: the cache's argument hash, :func:`joblib.hash`, sees the strides), numpy scalars,
  ``numpy.random.RandomState`` (by its state);
- dataclasses (by their fields) and plain objects (by their ``__dict__``; no
  ``__slots__``) of the modules under :data:`PACKAGES`: the project's results and models,
  and scikit-learn's and hmmlearn's estimators, kept as their parameter arrays.

An object reached twice (a list, dict, tuple or object held in two places) decodes as one
object held in both: the sharing pickle sees, and so the results cache's argument hash.

Decoding makes objects without calling their constructors (``__new__``, then the
fields), so it neither validates nor refits; a class is looked up by its module and
name, and refused unless it is of :data:`PACKAGES`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import io
import json
import math
import struct
import zipfile

import numpy as np

#: The packages whose classes may be encoded and decoded.
PACKAGES = ("mimesis", "robot", "replication", "sklearn", "hmmlearn")
#: numpy dtype kinds stored as arrays: booleans, integers, floats, complex, strings.
ARRAY_KINDS = "biufcSU"
#: Hex digits of an array's SHA-256 that name it (80 bits: a collision among a store's
#: arrays is as good as impossible, and :func:`merge` would refuse one): short names keep
#: the store's many small arrays small.
NAME_DIGITS = 20
#: Zip members' time stamp (the earliest a zip can hold): the bytes do not depend on when.
_STAMP = (1980, 1, 1, 0, 0, 0)


class EncodingError(TypeError):
    """A value of a type this module does not encode, named with where it sits."""


def _class_name(cls) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


def _allowed(module: str) -> bool:
    return module.split(".")[0] in PACKAGES


def _find_class(name: str):
    """The class ``module:qualname``; a ``ValueError`` naming it if it is not allowed or gone."""
    module, _, qualname = name.partition(":")
    if not _allowed(module) or not qualname:
        raise ValueError(f"refused to decode class {name!r}: only classes of {PACKAGES}")
    try:
        found = importlib.import_module(module)
        for part in qualname.split("."):
            found = getattr(found, part)
    except (ImportError, AttributeError) as error:
        raise ValueError(f"cannot decode class {name!r}: {error}") from None
    if not isinstance(found, type):
        raise ValueError(f"cannot decode {name!r}: not a class")
    return found


def encode(value) -> tuple[object, dict[str, np.ndarray]]:
    """``(tree, arrays)``: ``value`` as a JSON-serialisable tree whose arrays are referred to
    by the names of ``arrays`` (:func:`array_name`): arrays of equal dtype, layout and bytes
    are stored once (and decode to one array). An :class:`EncodingError` names the first
    value of another type and its place (e.g. ``value.training[3].motion``)."""
    arrays: dict[str, np.ndarray] = {}
    counts, labels = _shared(value), {}

    def array(a: np.ndarray, where: str) -> str:
        if a.dtype.kind not in ARRAY_KINDS:
            raise EncodingError(f"{where}: a numpy array of dtype {a.dtype} is not encoded "
                                f"(only kinds {ARRAY_KINDS!r}, no objects)")
        ref = array_name(a)
        merge(arrays, {ref: a})
        return ref

    def walk(x, where):
        if not _memoized(x) or counts.get(id(x), 0) < 2:
            return plain(x, where)
        if id(x) in labels:
            return {"$": "ref", "id": labels[id(x)]}
        labels[id(x)] = len(labels)
        tree = plain(x, where)
        tree = {"$": "list", "items": tree} if type(x) is list else tree
        return {**tree, "id": labels[id(x)]}

    def plain(x, where):
        if x is None or isinstance(x, (bool, str)) or type(x) is int:
            return x
        if type(x) is float:
            return x if math.isfinite(x) else {"$": "float", "v": repr(x)}
        if type(x) is list:
            return [walk(v, f"{where}[{i}]") for i, v in enumerate(x)]
        if type(x) is tuple:
            return {"$": "tuple", "items": [walk(v, f"{where}[{i}]") for i, v in enumerate(x)]}
        if type(x) is dict:
            return {"$": "dict", "items": [[walk(k, f"{where} key {k!r}"),
                                            walk(v, f"{where}[{k!r}]")] for k, v in x.items()]}
        if type(x) is bytes:
            return {"$": "bytes", "ref": array(np.frombuffer(x, dtype=np.uint8), where)}
        if type(x) is np.ndarray:
            if x.flags.c_contiguous or x.flags.f_contiguous or not _plain_strides(x):
                return {"$": "array", "ref": array(x, where)}
            span = (sum(s * (n - 1) for s, n in zip(x.strides, x.shape, strict=True))
                    // x.itemsize + 1)
            memory = np.lib.stride_tricks.as_strided(x, (span,), (x.itemsize,))
            return {"$": "view", "ref": array(memory.copy(), where), "shape": list(x.shape),
                    "strides": list(x.strides)}
        if isinstance(x, np.generic):
            return {"$": "scalar", "ref": array(np.asarray(x), where)}
        if type(x) is np.random.RandomState:
            return {"$": "RandomState", "state": walk(x.get_state(legacy=True), where)}
        cls = type(x)
        if not _allowed(cls.__module__):
            raise EncodingError(f"{where}: a {_class_name(cls)} is not encoded (only the types "
                                f"listed in replication.pipeline.serialize; classes of "
                                f"{PACKAGES})")
        if dataclasses.is_dataclass(x):
            return {"$": "dataclass", "type": _class_name(cls),
                    "fields": {f.name: walk(getattr(x, f.name), f"{where}.{f.name}")
                               for f in dataclasses.fields(x)}}
        if hasattr(cls, "__slots__") or not hasattr(x, "__dict__"):
            raise EncodingError(f"{where}: a {_class_name(cls)} has no plain __dict__ "
                                "(slots?): not encoded")
        return {"$": "object", "type": _class_name(cls),
                "state": {k: walk(v, f"{where}.{k}") for k, v in vars(x).items()}}

    return walk(value, "value"), arrays


def _memoized(x) -> bool:
    """Whether pickle (so :func:`joblib.hash`, the cache's argument hash) keeps ``x``'s
    identity: every value but numbers, strings, bytes, arrays, numpy scalars and ``()``."""
    return not (x is None or isinstance(x, (bool, int, float, str, bytes, np.ndarray,
                                            np.generic)) or (type(x) is tuple and not x))


def _children(x):
    if isinstance(x, (list, tuple)):
        return x
    if isinstance(x, dict):
        return [*x.keys(), *x.values()]
    if dataclasses.is_dataclass(x):
        return [getattr(x, f.name) for f in dataclasses.fields(x)]
    return list(vars(x).values()) if hasattr(x, "__dict__") else []


def _shared(value) -> dict[int, int]:
    """How often each object of ``value`` whose identity pickle keeps (:func:`_memoized`) is
    reached: :func:`encode` keeps the sharing of those reached more than once (e.g. one set
    of motion elements held by every proto symbol), so that a decoded value hashes as the
    original did."""
    counts: dict[int, int] = {}
    keep, pending = [], [value]
    while pending:
        x = pending.pop()
        if not _memoized(x):
            continue
        counts[id(x)] = counts.get(id(x), 0) + 1
        keep.append(x)
        if counts[id(x)] == 1:
            pending.extend(_children(x))
    return counts


def _plain_strides(a: np.ndarray) -> bool:
    """Whether ``a``'s strides are positive multiples of its item size (a view that
    :func:`encode` keeps as a view of the memory it spans)."""
    return a.size > 0 and all(s > 0 and s % a.itemsize == 0 for s in a.strides)


def decode(tree, arrays):
    """The value :func:`encode` gave ``(tree, arrays)`` for (``arrays``: any object whose
    ``get(name)`` gives the array or ``None``); a ``ValueError`` naming what is
    malformed (an unknown tag, a missing array, a class that is refused or whose fields
    changed)."""
    memo = {}

    def walk(x):
        if x is None or isinstance(x, (bool, int, float, str)):
            return x
        if isinstance(x, list):
            return [walk(v) for v in x]
        if not isinstance(x, dict) or "$" not in x:
            raise ValueError(f"malformed encoded value {str(x)[:80]!r}")
        if x["$"] == "ref":
            if x.get("id") not in memo:
                raise ValueError(f"encoded value refers to an unknown object {x.get('id')!r}")
            return memo[x["id"]]
        if "id" in x:
            memo[x["id"]] = value = node(x)
            return value
        return node(x)

    def node(x):
        tag = x["$"]
        if tag == "list":
            return [walk(v) for v in x["items"]]
        if tag == "float":
            return float(x["v"])
        if tag == "tuple":
            return tuple(walk(v) for v in x["items"])
        if tag == "dict":
            return {walk(k): walk(v) for k, v in x["items"]}
        if tag in ("array", "bytes", "scalar", "view"):
            a = arrays.get(x["ref"])
            if a is None:
                raise ValueError(f"encoded value refers to a missing array {x['ref']!r}")
            if tag == "view":
                return np.lib.stride_tricks.as_strided(a, tuple(x["shape"]), tuple(x["strides"]))
            return a.tobytes() if tag == "bytes" else a[()] if tag == "scalar" else a
        if tag == "RandomState":
            state = np.random.RandomState()
            state.set_state(walk(x["state"]))
            return state
        if tag in ("dataclass", "object"):
            cls = _find_class(x["type"])
            values = {k: walk(v) for k, v in x["fields" if tag == "dataclass" else "state"].items()}
            obj = cls.__new__(cls)
            if tag == "dataclass":
                names = {f.name for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(
                    cls) else None
                if names != set(values):
                    raise ValueError(f"cannot decode {x['type']}: its fields are now "
                                     f"{sorted(names or ())}, the entry has {sorted(values)}")
                for name, v in values.items():
                    object.__setattr__(obj, name, v)
            else:
                obj.__dict__.update(values)
            return obj
        raise ValueError(f"unknown tag {tag!r} in an encoded value")

    return walk(tree)


def array_name(array: np.ndarray) -> str:
    """The name of ``array`` in an encoding: the first :data:`NAME_DIGITS` hex digits of the
    SHA-256 of its ``.npy`` bytes (:func:`npy`)."""
    return hashlib.sha256(npy(array)).hexdigest()[:NAME_DIGITS]


def merge(arrays: dict, found: dict) -> None:
    """Add the named arrays ``found`` to ``arrays``; an :class:`EncodingError` if a name is
    already there for other bytes (two arrays whose names collide: never silently one)."""
    for ref, a in found.items():
        held = arrays.setdefault(ref, a)
        if held is not a and npy(held) != npy(a):
            raise EncodingError(f"two different arrays have the name {ref} (the first "
                                f"{NAME_DIGITS} hex digits of their SHA-256)")


def npy(array: np.ndarray) -> bytes:
    """The ``.npy`` bytes of ``array`` (no pickles): what its name in :func:`encode` hashes."""
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, np.asanyarray(array), allow_pickle=False)
    return buffer.getvalue()


def pack(members: dict[str, np.ndarray]) -> bytes:
    """The ``.npz`` bytes holding ``members`` (name: array), sorted by name, deflated, with
    fixed time stamps: the same members always give the same bytes."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for member in sorted(members):
            info = zipfile.ZipInfo(f"{member}.npy", date_time=_STAMP)
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, npy(members[member]))
    return buffer.getvalue()


def unpack(data: bytes, names=None) -> dict[str, np.ndarray]:
    """The members of ``.npz`` bytes (read with ``allow_pickle=False``), or those of them
    named in ``names`` (only those are decompressed); a ``ValueError`` if ``data`` is not
    such a file."""
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            return {name: npz[name] for name in npz.files if names is None or name in names}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        raise ValueError(f"not an encoded .npz file: {type(error).__name__}: {error}") from None


#: The prefix of an array's member in a file of :func:`dumps`: ``array.<name>``.
ARRAY_MEMBER = "array."


def dumps(parts: dict[str, object], arrays: dict[str, np.ndarray] | None = None) -> bytes:
    """The ``.npz`` bytes of the named ``parts`` (module docstring), the same every time: the
    arrays as members of the file, or, if a dict ``arrays`` is given, added to it instead."""
    members, inline = {}, {} if arrays is None else arrays
    for name, value in parts.items():
        tree, found = encode(value)
        text = json.dumps(tree, separators=(",", ":"), allow_nan=False).encode()
        members[f"{name}.json"] = np.frombuffer(text, dtype=np.uint8)
        merge(inline, found)
    if arrays is None:
        members.update({f"{ARRAY_MEMBER}{ref}": a for ref, a in inline.items()})
    return pack(members)


def loads(data: bytes, arrays=None) -> dict[str, object]:
    """The parts :func:`dumps` packed into ``data``, their arrays read from the file or, for
    those it does not hold, from the mapping ``arrays`` (sha256: array); a ``ValueError``
    if it is not such a file or an array is missing."""
    members = unpack(data)
    found = {m[len(ARRAY_MEMBER):]: a for m, a in members.items() if m.startswith(ARRAY_MEMBER)}
    if arrays is not None:
        found = _Chain(found, arrays)
    parts = {}
    for member in members:
        if member.endswith(".json"):
            name = member[: -len(".json")]
            try:
                tree = json.loads(members[member].tobytes().decode())
            except (UnicodeDecodeError, json.JSONDecodeError) as error:
                raise ValueError(f"part {name!r} is not JSON: {error}") from None
            parts[name] = decode(tree, found)
    return parts


def references(data: bytes) -> set[str]:
    """The names of the arrays that the parts in ``data`` (:func:`dumps`) refer to."""
    refs = set()

    def walk(x):
        if isinstance(x, list):
            for v in x:
                walk(v)
        elif isinstance(x, dict):
            if x.get("$") in ("array", "bytes", "scalar", "view"):
                refs.add(x["ref"])
            for v in x.values():
                walk(v)

    for member, a in unpack(data).items():
        if member.endswith(".json"):
            walk(json.loads(a.tobytes().decode()))
    return refs


class _Chain:
    """The arrays of a file, then those of a mapping (:func:`loads`): ``get`` as a dict's."""

    def __init__(self, first: dict, second):
        self.first, self.second = first, second

    def get(self, ref):
        found = self.first.get(ref)
        return self.second.get(ref) if found is None else found


def _float_bits(x: float) -> bytes:
    return struct.pack("<d", x)


def identical(a, b, where="value") -> str | None:
    """``None`` if ``a`` and ``b`` are the same exactly (types, array dtypes, shapes and
    bytes, float bits), else where and how they first differ."""
    if type(a) is not type(b):
        return f"{where}: {type(a).__name__} != {type(b).__name__}"
    if type(a) is float:
        return None if _float_bits(a) == _float_bits(b) or (a != a and b != b) else \
            f"{where}: {a!r} != {b!r}"
    if isinstance(a, np.ndarray):
        if a.dtype != b.dtype or a.shape != b.shape:
            return f"{where}: array {a.dtype}{a.shape} != {b.dtype}{b.shape}"
        if np.ascontiguousarray(a).tobytes() != np.ascontiguousarray(b).tobytes():
            return f"{where}: arrays differ at {np.argwhere(a != b)[:1].tolist() or 'nan bits'}"
        return None
    if isinstance(a, np.generic):
        return identical(np.asarray(a), np.asarray(b), where)
    if isinstance(a, (list, tuple)):
        if len(a) != len(b):
            return f"{where}: length {len(a)} != {len(b)}"
        return next((d for i, (x, y) in enumerate(zip(a, b, strict=True))
                     if (d := identical(x, y, f"{where}[{i}]"))), None)
    if isinstance(a, dict):
        if list(a) != list(b):
            return f"{where}: keys {list(a)[:5]}... != {list(b)[:5]}..."
        return next((d for k in a if (d := identical(a[k], b[k], f"{where}[{k!r}]"))), None)
    if isinstance(a, np.random.RandomState):
        return identical(a.get_state(legacy=True), b.get_state(legacy=True), f"{where}.state")
    if dataclasses.is_dataclass(a):
        return next((d for f in dataclasses.fields(a) if (d := identical(
            getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}"))), None)
    if hasattr(a, "__dict__") and not isinstance(a, type):
        return identical(vars(a), vars(b), where)
    return None if a == b else f"{where}: {a!r} != {b!r}"
