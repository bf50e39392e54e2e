"""The store's encoding (replication.pipeline.serialize): exact round trips, refusals by name."""

import hashlib
import io
import re
from dataclasses import dataclass

import joblib
import numpy as np
import pytest

from mimesis import EffectModel, LeftToRightHMM
from replication.pipeline.serialize import (
    NAME_DIGITS,
    EncodingError,
    array_name,
    decode,
    dumps,
    encode,
    identical,
    loads,
    npy,
    pack,
    references,
    unpack,
)
from robot.grasp import Box, TrialSettings, failure


def round_trip(value):
    back = loads(dumps({"v": value}))["v"]
    assert identical(value, back) is None, identical(value, back)
    assert dumps({"v": back}) == dumps({"v": value}), "the bytes must not change"
    return back


@pytest.mark.parametrize("value", [
    None, True, False, 0, -7, 2**80, 1.5, -0.0, float("nan"), float("inf"), -float("inf"),
    "", "é ✓", b"\x00\xffpng",
    [1, [2.5, "a"]], (), (1, (2, None)), {"a": 1, "b": [1, 2]},
    {0.125: "float key", (1, "t"): "tuple key", None: 3, 2: 4},
    np.arange(6.0).reshape(2, 3), np.array([], dtype=np.int64), np.array(3.5),
    np.array([True, False]), np.arange(4, dtype=np.uint8), np.array(["ab", "c"]),
    np.array([1 + 2j]), np.asfortranarray(np.arange(6.0).reshape(2, 3)),
    np.array([np.nan, -0.0, np.inf]),
    np.float64(0.1), np.int64(-3), np.bool_(True), np.float32(1.25),
])
def test_every_builtin_and_numpy_type_round_trips_exactly(value):
    back = round_trip(value)
    assert type(back) is type(value)


def test_strided_views_keep_their_layout_and_so_their_cache_hash():
    # the cache names a call by joblib.hash of its arguments, which sees an array's strides:
    # columns of a wider array (as the whole-body recordings are) must decode as such
    wide = np.arange(42.0).reshape(6, 7)
    for view in (wide[:, 1:5], wide[::2], wide.T, [wide[:, :3], wide[:, 3:]]):
        back = round_trip(view)
        assert joblib.hash(back) == joblib.hash(view)


def test_equal_arrays_are_stored_once():
    a = np.arange(1000.0)
    tree, arrays = encode({"x": a, "y": (a, a.copy()), "z": a.astype(np.float32)})
    assert len(arrays) == 2, "a and its copy once, the float32 copy apart"
    back = decode(tree, arrays)
    assert back["x"] is back["y"][0]


def test_the_projects_dataclasses_and_models_round_trip_exactly():
    rng = np.random.default_rng(0)
    sequences = [np.cumsum(rng.normal(size=(30, 2)), axis=0) for _ in range(4)]
    hmm = LeftToRightHMM(3, random_state=0).fit(sequences)
    effect = EffectModel().fit(np.array([[1.0, 0.0], [0.5, 0.5], [0.0, 1.0]]),
                               np.array([0.1, 0.2, 0.35]))
    value = {"hmm": hmm, "effect": effect, "box": Box(size=(0.1, 0.2, 0.3)),
             "settings": TrialSettings(), "trial": failure("out of reach"),
             "state": np.random.RandomState(3)}
    back = round_trip(value)
    assert back["hmm"].score(sequences[0]) == hmm.score(sequences[0])
    assert np.array_equal(back["effect"].predict([[0.3, 0.7]]), effect.predict([[0.3, 0.7]]))
    assert back["state"].random() == np.random.RandomState(3).random()


def test_a_file_is_a_plain_npz_without_pickles():
    a = np.arange(3)
    data = dumps({"result": {"a": a, "b": (1.5, "x")}})
    ref = hashlib.sha256(npy(a)).hexdigest()[:NAME_DIGITS]
    with np.load(io.BytesIO(data), allow_pickle=False) as npz:
        assert sorted(npz.files) == [f"array.{ref}", "result.json"]
        assert npz[f"array.{ref}"].tolist() == [0, 1, 2]
    assert references(data) == {ref}


def test_arrays_given_a_dict_are_kept_there_once_by_content_not_in_the_file():
    # the results store keeps each array once for all its entries: two values holding equal
    # arrays (the same motion data as two calls' arguments) refer to one
    shared, arrays = np.linspace(0, 1, 500), {}
    first = dumps({"call": {"x": shared, "k": 1}}, arrays)
    second = dumps({"call": {"x": shared.copy(), "k": 2}}, arrays)
    assert list(arrays) == [array_name(shared)] == [hashlib.sha256(npy(shared)).hexdigest()[:20]]
    assert references(first) == references(second) == set(arrays)
    with np.load(io.BytesIO(first), allow_pickle=False) as npz:
        assert npz.files == ["call.json"], "no array in the file"
    back = loads(second, arrays)["call"]
    assert identical(back, {"x": shared, "k": 2}) is None
    with pytest.raises(ValueError, match="missing array"):
        loads(second)


def test_a_pack_holds_its_members_by_name_and_gives_the_same_bytes():
    members = {"b": np.arange(4.0), "a": np.array(["x"])}
    data = pack(members)
    assert data == pack(dict(reversed(members.items())))
    back = unpack(data)
    assert list(back) == ["a", "b"] and identical(back, {"a": members["a"], "b": members["b"]}) \
        is None
    assert list(unpack(data, {"b", "c"})) == ["b"], "only the members asked for"
    with pytest.raises(ValueError, match="not an encoded .npz"):
        unpack(data[: len(data) // 2])


def test_the_same_value_gives_the_same_bytes():
    value = {"x": np.linspace(0, 1, 50), "t": failure("unstable")}
    assert dumps({"v": value}) == dumps({"v": value})


@dataclass
class Local:  # a class of the tests, not of the project's packages
    x: int


@pytest.mark.parametrize("value, where", [
    ([1, {"k": print}], "value[1]['k']"),
    ({1, 2}, "value"),
    ((np.array([object()], dtype=object),), "value[0]"),
    ({"a": Local(1)}, "value['a']"),
])
def test_other_types_are_refused_naming_where(value, where):
    with pytest.raises(EncodingError, match=rf"^{re.escape(where)}:"):
        encode(value)


def test_decoding_refuses_classes_outside_the_project_and_changed_fields():
    with pytest.raises(ValueError, match="refused to decode class 'os:system'"):
        decode({"$": "object", "type": "os:system", "state": {}}, {})
    with pytest.raises(ValueError, match=r"robot.grasp:Box: its fields are now"):
        decode({"$": "dataclass", "type": "robot.grasp:Box", "fields": {"size": 1}}, {})
    with pytest.raises(ValueError, match="missing array '7'"):
        decode({"$": "array", "ref": "7"}, {})
    with pytest.raises(ValueError, match="not an encoded .npz"):
        loads(b"PK\x03\x04 truncated")


@pytest.mark.parametrize("a, b", [
    (0.0, -0.0), (1, 1.0), ((1,), [1]), (np.arange(3), np.arange(3.0)),
    (np.zeros(3), np.zeros((1, 3))), (np.array([1.0, 2.0]), np.array([1.0, 2.0000001])),
    ({"a": 1, "b": 2}, {"b": 2, "a": 1}), (failure("unstable"), failure("out of reach")),
])
def test_identical_tells_apart_what_differs_in_type_order_or_bits(a, b):
    assert identical(a, b) is not None
    assert identical(a, a) is None


def test_shared_objects_stay_shared_so_the_cache_hash_is_kept():
    # one set of motion elements held by every proto symbol: pickle (joblib.hash, the
    # cache's argument hash) sees that sharing, so the decoded value must keep it
    inner = {"k": [1.5, np.arange(3)]}
    value = {"a": inner, "b": (inner, [inner]), "c": Box(size=(0.1, 0.2, 0.3))}
    value["d"] = value["c"]
    back = round_trip(value)
    assert back["a"] is back["b"][0] is back["b"][1][0] and back["c"] is back["d"]
    assert joblib.hash(back) == joblib.hash(value)
    with pytest.raises(ValueError, match="unknown object 3"):
        decode({"$": "ref", "id": 3}, {})


def test_two_arrays_whose_names_collide_are_refused_not_merged(monkeypatch):
    from replication.pipeline import serialize

    monkeypatch.setattr(serialize, "NAME_DIGITS", 1)  # 16 names: collisions are certain
    values = [np.array([float(k)]) for k in range(17)]
    with pytest.raises(EncodingError, match=r"two different arrays have the name [0-9a-f]"):
        encode(values)
    arrays = {}
    with pytest.raises(EncodingError, match="two different arrays"):
        for v in values:
            dumps({"v": v}, arrays)
