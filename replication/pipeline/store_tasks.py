"""Refresh, check and prove the results store (:mod:`replication.pipeline.store`).

    python -m replication.pipeline.store_tasks write RECORDING...  # make store: rewrite it
    python -m replication.pipeline.store_tasks check RECORDING     # make test: complete, current?
    python -m replication.pipeline.store_tasks sample              # make test: a sample recomputed
    python -m replication.pipeline.store_tasks verify              # make verify: all recomputed

``RECORDING`` is a folder that a run with ``MIMESIS_RECORD`` filled (one file per
outermost cached call). ``write`` makes the store hold exactly the recorded calls: an
entry of the old store that is still asked for and intact is kept as it is; any other
is computed (through the results cache) and encoded; the array packs are made anew
from the arrays the entries refer to (a pack whose arrays did not change is the same
file). The new files are written beside the old ones (a file's name holds its hash, so
none is overwritten), then the manifest is replaced in one ``os.replace``, and only then
are the files no entry lists removed: an interrupted ``write`` leaves the previous store
as it was.

``check`` fails, naming each entry and ``make store``, when there is no store, when a
recorded call has no entry (missing), when an entry's file or packs fail their hash or
cannot be decoded (damaged), when an entry's decoded parts do not encode to its bytes
(inexact), when an entry's code key is not what the code gives now (stale: written by
other code), and when the store is over :data:`SIZE_LIMIT`; entries the recording does
not ask for are listed, not failed (``make store`` prunes them). ``sample`` recomputes
:data:`SAMPLE_TRIALS` MuJoCo trials drawn from the stored scenarios, one stored trained
model and one stored GA run, drawn afresh each run (the seed is printed), from scratch
(:func:`from_scratch`), and compares each exactly; the functions are named by strings
(:data:`SAMPLED`), so this module imports neither paper. ``verify`` recomputes every
entry from scratch, with a progress bar, and names every entry that differs.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import hashlib
import importlib
import json
import os
import random
import sys
import tempfile
import time
from pathlib import Path

from tqdm import tqdm

from replication.pipeline import cache, store
from replication.pipeline.parallel import parallel_map
from replication.pipeline.serialize import dumps, identical, loads, merge, pack

#: MuJoCo trials recomputed by ``sample`` (the issue asks for at least 20).
SAMPLE_TRIALS = 20
#: The store's size limit, bytes (the issue's 25 MB); ``write`` and ``check`` report it.
SIZE_LIMIT = 25 * 10**6
#: The functions ``sample`` reads entries of and recomputes with, ``module:qualname``.
SAMPLED = {
    "scenario": "replication.huang.experiment:run_scenario",
    "trial job": "replication.huang.experiment:trial_job",
    "trial": "robot.grasp:trial",
    "models": "replication.huang.experiment:train_models",
    "GA study": "replication.inamura.generation_study:generation_rows",
    "GA runs": "replication.inamura.generation_study:behaviour_rows",
}


def resolve(name: str):
    """The function ``module:qualname`` (a cached function's wrapper if it is one)."""
    module, _, qualname = name.partition(":")
    found = importlib.import_module(module)
    for part in qualname.split("."):
        found = getattr(found, part)
    return found


def current_key(call: dict) -> str:
    """The code key that the code gives now for a recorded ``call``'s function: if it is the
    call's own, the call's entry name (which hashes it with the arguments) is current."""
    function = resolve(call["function"])
    return cache.code_key(getattr(function, "uncached", function), call["depends"],
                          call["data"])


def cached_result(name: str, call: dict):
    """The result of entry ``name`` in the results cache (read by the entry's name, which the
    recording took from the call's own arguments), or :data:`store.MISSING`."""
    function = resolve(call["function"])
    memorized = cache.entry_of(getattr(function, "uncached", function))
    call_id = tuple(name.rsplit("/", 1))
    if call_id[0] != memorized.func_id or not memorized.store_backend.contains_item(call_id):
        return store.MISSING
    try:
        return memorized._load_item(call_id)
    except Exception:  # noqa: BLE001 (a damaged cache entry: computed instead)
        return store.MISSING


def compute_call(call: dict):
    """The result of a recorded ``call``, through the results cache (and the store if on)."""
    function = resolve(call["function"])
    if hasattr(function, "uncached"):
        return function(*call["args"], **call["kwargs"])
    job = functools.partial(function, **call["kwargs"])
    return parallel_map(job, [call["args"]], desc=call["function"], progress=False,
                        cache_depends=call["depends"], cache_data=call["data"])[0]


def recorded_calls(folders) -> dict[str, dict]:
    """The ``call`` part of every recorded call in ``folders``, by entry name."""
    calls = {}
    for folder in map(Path, folders):
        for path in sorted(folder.rglob("*.npz")):
            if not path.name.startswith("."):
                name = path.relative_to(folder).with_suffix("").as_posix()
                calls[name] = loads(path.read_bytes())["call"]
    return calls


def _write(path: Path, data: bytes) -> None:
    """``data`` into ``path`` whole (a temporary file replaced), unless it holds it already."""
    if not path.is_file() or path.read_bytes() != data:
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        temporary.write_bytes(data)
        os.replace(temporary, path)


def _listed(folder: Path, stem: str, data: bytes) -> dict:
    """``data`` written as ``<stem>.<sha256[:16]>.npz`` in ``folder``; its manifest item."""
    digest = hashlib.sha256(data).hexdigest()
    file = f"{stem}.{digest[:16]}.npz"
    _write(folder / file, data)
    return {"file": file, "sha256": digest, "bytes": len(data)}


def write(folders, folder=None, log=print) -> dict:
    """Rewrite the store in ``folder`` (default :data:`store.STORE_DIR`) to hold exactly the
    calls recorded in ``folders`` (module docstring); returns the new manifest."""
    folder = Path(folder or store.STORE_DIR)
    folder.mkdir(parents=True, exist_ok=True)
    try:
        old = store.manifest(folder)
    except store.StoreError as error:
        log(f"the old manifest is unusable ({error}): every entry is computed")
        old = {}
    entries, arrays, refs, failed = {}, {}, {}, []
    calls = recorded_calls(folders)
    for number, (name, call) in enumerate(sorted(calls.items()), 1):
        if current_key(call) != call["code"]:
            log(f"{name}: recorded by other code (the code changed since): left out; "
                f"run {store.REFRESH} again")
            continue
        data = None
        if name in old:
            try:
                stored = store.load_entry(name, folder)
                data, found = stored.data, stored.arrays
            except store.StoreError as error:
                log(f"{error}: computed again")
        if data is None:
            log(f"[{number}/{len(calls)}] {name}: from the results cache, or computed")
            result = cached_result(name, call)
            if result is store.MISSING:
                try:
                    result = compute_call(call)
                except Exception as error:  # noqa: BLE001 (named below; nothing is written)
                    failed.append(f"{name} ({call['function']}): {type(error).__name__}: "
                                  f"{error}")
                    continue
            found = {}
            data = dumps({"call": call, "result": result}, found)
        merge(arrays, found)
        refs[name] = set(found)
        entries[name] = {**_listed(folder, name, data), "function": call["function"],
                         "code": call["code"]}
    if failed:
        raise store.StoreError(f"{len(failed)} recorded call(s) failed; the store is left as it "
                               "was:\n  " + "\n  ".join(failed))
    owner = {}  # each array in the pack of the first function whose entries refer to it
    for name in sorted(entries, key=lambda n: (entries[n]["function"], n)):
        for ref in refs[name]:
            owner.setdefault(ref, entries[name]["function"])
    packs = {}
    for ref, function in owner.items():
        packs.setdefault(function, {})[ref] = arrays[ref]
    for name, entry in entries.items():
        entry["packs"] = sorted({owner[ref] for ref in refs[name]})
    listed = {"format": store.FORMAT, "entries": entries,
              "arrays": {function: _listed(folder, store.pack_stem(function), pack(members))
                         for function, members in sorted(packs.items())}}
    temporary = folder / f".{store.MANIFEST}.{os.getpid()}.tmp"
    temporary.write_text(json.dumps(listed, indent=1, sort_keys=True) + "\n")
    os.replace(temporary, folder / store.MANIFEST)
    kept = {folder / e["file"] for part in ("entries", "arrays") for e in listed[part].values()}
    for path in sorted(folder.rglob("*"), reverse=True):
        if path.is_file() and path not in kept | {folder / store.MANIFEST}:
            path.unlink()
        elif path.is_dir() and not any(path.iterdir()):
            path.rmdir()
    log(f"{folder}: {len(entries)} entries, {len(arrays)} arrays in {len(packs)} packs, "
        f"{size(listed) / 1e6:.1f} MB (limit {SIZE_LIMIT / 1e6:.0f} MB)")
    return listed


def size(listed: dict) -> int:
    """Bytes of the store whose manifest is ``listed``: its entries and array packs."""
    return sum(e["bytes"] for part in ("entries", "arrays") for e in listed[part].values())


def problems(folders, folder=None) -> tuple[list[str], list[str]]:
    """``(failures, notes)`` of the store in ``folder`` for the calls recorded in ``folders``.

    Failures, one line each: no store at all, a missing, damaged, inexact (its decoded
    parts do not encode to its bytes) or stale entry, and a store over :data:`SIZE_LIMIT`.
    Notes: entries that no call of this recording asks for (a recording of the tests and
    notebooks alone does not ask for what only ``make reproduce`` reads; ``make store``
    records both and prunes what neither asks for).
    """
    folder = Path(folder or store.STORE_DIR)
    asked = recorded_calls(folders)
    if not (folder / store.MANIFEST).is_file():
        return [f"absent: {folder} holds no results store ({store.MANIFEST} is missing), so "
                f"the {len(asked)} results the recording asks for are computed, none read"], []
    try:
        listed = store.manifest(folder)
    except store.StoreError as error:
        return [str(error)], []
    failures = [f"missing: {name} ({asked[name]['function']})"
                for name in sorted(set(asked) - set(listed))]
    notes = []
    for name in sorted(listed):
        try:
            entry = store.load_entry(name, folder)
        except store.StoreError as error:
            failures.append(f"damaged: {error}")
            continue
        call = entry.parts["call"]
        if dumps(entry.parts, {}) != entry.data:
            failures.append(f"inexact: {name} ({call['function']}): decoded and encoded again "
                            "it gives other bytes (replication.pipeline.serialize)")
        elif current_key(call) != call["code"]:
            failures.append(f"stale: {name} ({call['function']}, written by other code)")
        elif name not in asked:
            notes.append(f"not asked for by this recording: {name} ({call['function']})")
    total = size(store.read_manifest(folder))
    if total > SIZE_LIMIT:
        failures.append(f"size: {total / 1e6:.1f} MB, over the {SIZE_LIMIT / 1e6:.0f} MB "
                        "limit")
    return failures, notes


def _stored(function: str, folder=None) -> list[tuple[str, dict]]:
    """The stored ``(name, parts)`` of every entry of ``function`` (``module:qualname``)."""
    listed = store.manifest(folder)
    return [(name, store.read_entry(name, folder)) for name in sorted(listed)
            if listed[name]["function"] == function]


def samples(rng: random.Random, folder=None, n_trials=SAMPLE_TRIALS):
    """``(what, stored, recompute)`` of the sample ``sample`` checks: ``n_trials`` MuJoCo
    trials of the stored scenarios, one stored trained model, one stored GA run."""
    trial_job, trial = resolve(SAMPLED["trial job"]), resolve(SAMPLED["trial"])
    behaviour_rows = resolve(SAMPLED["GA runs"])
    trials = []  # those MuJoCo ran (a box out of reach fails without a simulation)
    for name, parts in _stored(SAMPLED["scenario"], folder):
        result = parts["result"]
        for i, run in enumerate(result.training):
            trials += [(f"{name} training[{i}] at {v:.3f} m", result.scene, run.motion, v, r)
                       for v, r in run.results.items() if r.record is not None]
        trials += [(f"{name} testing[{i}]", result.scene, run.motion, run.target, run.trial)
                   for i, run in enumerate(result.testing) if run.trial.record is not None]
    if len(trials) < n_trials:
        raise store.StoreError(f"the store holds {len(trials)} scenario trials, fewer than "
                               f"the {n_trials} to sample; run {store.REFRESH}")
    for what, scene, motion, value, stored in rng.sample(trials, n_trials):
        yield (f"trial {what}", stored,
               lambda scene=scene, motion=motion, value=value: trial(
                   *trial_job(scene, motion, value)))
    models = _stored(SAMPLED["models"], folder)
    if not models:
        raise store.StoreError(f"the store holds no trained model; run {store.REFRESH}")
    name, parts = rng.choice(models)
    call = parts["call"]
    yield (f"trained models {name}", parts["result"],
           lambda: resolve(call["function"]).uncached(*call["args"], **call["kwargs"]))
    studies = _stored(SAMPLED["GA study"], folder)
    if not studies:
        raise store.StoreError(f"the store holds no GA study; run {store.REFRESH}")
    name, parts = rng.choice(studies)
    learned, train, _, settings, _ = parts["call"]["args"]
    row = rng.choice([r for r in parts["result"] if r["method"] == "ga"])

    def ga_run():  # the study's rows of this behaviour and seed: its GA run's row among them
        rows = behaviour_rows(learned, train[row["behaviour"]], row["behaviour"],
                              (row["seed"],), settings)
        return next(r for r in rows if r["method"] == "ga")

    yield f"GA run {name} ({row['behaviour']}, seed {row['seed']})", row, ga_run


def sample(seed=None, folder=None, log=print) -> list[str]:
    """Recompute :func:`samples` (drawn with ``seed``, fresh if None) and return what differs."""
    seed = random.SystemRandom().randrange(2**32) if seed is None else seed
    log(f"store sample: seed {seed}")
    differ = []
    drawn = list(samples(random.Random(seed), folder))
    with from_scratch():
        for what, stored, recompute in drawn:
            started = time.perf_counter()
            difference = identical(stored, recompute())
            log(f"  {'same' if difference is None else 'DIFFERS'} "
                f"({time.perf_counter() - started:.1f} s): {what}")
            if difference is not None:
                differ.append(f"{what}: {difference}")
    return differ


@contextlib.contextmanager
def from_scratch():
    """Within: the store off and an empty temporary results cache (also for the sweeps'
    workers, through ``MIMESIS_STORE`` and ``MIMESIS_CACHE``), so that what is computed
    is computed, not read; both are restored after."""
    saved = {name: os.environ.get(name) for name in (store.ENV_STORE, "MIMESIS_CACHE")}
    saved_cache = cache.CACHE_DIR
    with tempfile.TemporaryDirectory(prefix="mimesis-scratch-") as scratch:
        os.environ[store.ENV_STORE] = "off"
        os.environ["MIMESIS_CACHE"] = scratch
        cache.CACHE_DIR = Path(scratch)
        try:
            yield
        finally:
            cache.CACHE_DIR = saved_cache
            for name, value in saved.items():
                if value is None:
                    os.environ.pop(name, None)
                else:
                    os.environ[name] = value


def verify(folder=None, log=print) -> list[str]:
    """Recompute every entry of the store in ``folder`` from scratch (store off, an empty
    temporary results cache, also for the sweeps' workers) and return those that differ."""
    listed = store.manifest(folder)
    differ = []
    with from_scratch():
        for name in tqdm(sorted(listed), desc="make verify", file=sys.stderr):
            parts = store.read_entry(name, folder)
            started = time.perf_counter()
            difference = identical(parts["result"], compute_call(parts["call"]))
            log(f"{'same' if difference is None else 'DIFFERS'} "
                f"({time.perf_counter() - started:.0f} s): {name}")
            if difference is not None:
                differ.append(f"{name}: {difference}")
    return differ


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m replication.pipeline.store_tasks",
                                     description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("write").add_argument("recordings", nargs="+")
    commands.add_parser("check").add_argument("recordings", nargs="+")
    commands.add_parser("sample").add_argument("--seed", type=int)
    commands.add_parser("verify")
    args = parser.parse_args(argv)
    if args.command == "write":
        try:
            write(args.recordings)
        except store.StoreError as error:
            sys.exit(f"make store: {error}")
        return
    notes = []
    try:
        if args.command == "check":
            found, notes = problems(args.recordings)
        else:
            found = sample(args.seed) if args.command == "sample" else verify()
    except store.StoreError as error:
        sys.exit(f"results store ({store.STORE_DIR}): {error}")
    for note in notes:
        print(f"results store: {note}")
    if found:
        sys.exit(f"results store ({store.STORE_DIR}): {len(found)} problem(s):\n  "
                 + "\n  ".join(found)
                 + (f"\nrun '{store.REFRESH}' to refresh it" if args.command == "check" else
                    "\nthe stored results are not what the code computes"))
    print(f"results store: {args.command} passed")


if __name__ == "__main__":
    main()
