"""Exact collision filtering (:func:`robot.scene.filter_collisions`), checked over every
MuJoCo trial of the book, and what it saves.

``python -m bench.collision_filter`` (about 20-40 min on both cores; one heavy run at a time):

1. **Every trial.** The computations of the book and of ``make reproduce`` that run MuJoCo
   trials (for both scenarios: the controls, ``run_scenario``, ``success_map``,
   ``robustness``, ``scene_sensitivity``, ``compare_regressors``; the instruction sessions,
   their physics variants and the four-way grids) run with their own cached results
   bypassed, so every trial job they ask for passes through
   :func:`replication.pipeline.parallel.parallel_map` and is recorded. The trials themselves run
   as the book runs them, through the cached :func:`robot.grasp.trial` (in the filtered
   scene: read from the results cache, or computed and stored there).
2. **Both scenes.** Each distinct job is simulated again in one worker in the filtered and
   in the unfiltered scene (``collisions="all"``), in alternating order, and the two
   :class:`~robot.grasp.TrialResult` are compared field by field, bit for bit: outcome,
   every judged measure and every array of the record. The filtered one is also compared
   with what the cached trial function returned in step 1.
3. **Speed.** Per trial: CPU seconds of the whole trial (``time.process_time``) and wall
   seconds of ``mj_step`` and of its collision detection (MuJoCo's own timers), both scenes.

Writes ``bench/collision_filter.json`` (counts, the trials and fields that differ, the
times) and ``bench/collision_filter.csv`` (one row per trial), and draws
``bench/collision_filter.png``. ``--limit N`` compares only every k-th of the jobs (N of
them) after step 1.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import functools
import hashlib
import inspect
import json
import math
import pickle
import struct
import sys
import time
from pathlib import Path

import joblib
import mujoco
import numpy as np

import replication.pipeline.cache as cache
import replication.pipeline.parallel as parallel

HERE = Path(__file__).resolve().parent
GRASP = (cache.ROOT / "robot" / "grasp.py").resolve()
COLLISIONS = ("filtered", "all")
#: Chunks of the comparison, each an even spread of the jobs, written as they finish.
CHUNKS = 10


# ------------------------------------------------------------------- comparing results


def _leaves(obj, prefix=""):
    """``(name, canonical bytes)`` of every leaf of ``obj`` (dataclasses, tuples, arrays)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from _leaves(getattr(obj, f.name), f"{prefix}{f.name}.")
    elif isinstance(obj, (tuple, list)):
        yield prefix + "len", str(len(obj)).encode()
        for k, item in enumerate(obj):
            yield from _leaves(item, f"{prefix}{k}.")
    elif isinstance(obj, np.ndarray):
        yield prefix.rstrip("."), f"{obj.dtype.str}{obj.shape}".encode() + obj.tobytes()
    elif isinstance(obj, (float, np.floating)):
        yield prefix.rstrip("."), struct.pack("<d", float(obj))
    else:
        yield prefix.rstrip("."), repr(obj).encode()


def fingerprint(result) -> str:
    """A hash of every bit of a :class:`~robot.grasp.TrialResult` (record included)."""
    digest = hashlib.sha256()
    for name, data in _leaves(result):
        digest.update(name.encode() + b"=" + data + b"\n")
    return digest.hexdigest()


def differing_fields(a, b) -> list[str]:
    """The leaves (``reason``, ``record.force``, ...) in which two results differ in any bit."""
    left, right = dict(_leaves(a)), dict(_leaves(b))
    return sorted(k for k in left.keys() | right.keys() if left.get(k) != right.get(k))


# ------------------------------------------------------------- re-simulating one job


def _run(job, collisions):
    """``(result or None, CPU s, mj_step wall s, collision wall s, steps)`` of one job in
    the scene with ``collisions``; None when :func:`robot.grasp.trial` simulates nothing
    (the box out of reach)."""
    from robot.grasp import check_placement, run_trial, scene_for

    trajectory, times, box, centre, stand, settings = job
    try:
        check_placement(box, centre)
    except ValueError:
        return None, 0.0, 0.0, 0.0, 0
    scene = scene_for(settings.physics, collisions=collisions)
    start = time.process_time()
    result = run_trial(trajectory, times, box, centre, stand=stand, settings=settings,
                       scene=scene)
    cpu = time.process_time() - start
    timer = scene.data.timer  # reset by the trial's mj_resetData: this trial's steps only
    return (result, cpu, timer[mujoco.mjtTimer.mjTIMER_STEP].duration,
            timer[mujoco.mjtTimer.mjTIMER_POS_COLLISION].duration,
            int(timer[mujoco.mjtTimer.mjTIMER_STEP].number))


def compare_job(index, job) -> dict:
    """Job ``index`` simulated in both scenes (order alternating with the index): whether
    every bit agrees, which fields differ, the filtered result's fingerprint, the times."""
    order = COLLISIONS if index % 2 == 0 else COLLISIONS[::-1]
    runs = {c: _run(job, c) for c in order}
    filtered, unfiltered = runs["filtered"][0], runs["all"][0]
    if filtered is None or unfiltered is None:
        fields = [] if filtered is unfiltered else ["simulated"]
    else:
        fields = differing_fields(filtered, unfiltered)
    return {"index": index, "result": filtered, "simulated": filtered is not None,
            "identical": not fields,
            "fields": fields, "fingerprint": None if filtered is None else fingerprint(filtered),
            "reason_filtered": None if filtered is None else filtered.reason,
            "reason_all": None if unfiltered is None else unfiltered.reason,
            **{f"{name}_{c}": value for c, (_, *times) in runs.items()
               for name, value in zip(("cpu", "step", "collision", "steps"), times,
                                      strict=True)}}


# ----------------------------------------------------------- enumerating the trials


def book_trials() -> tuple[list[tuple], list[str], list]:
    """Every distinct trial job of the book and ``make reproduce`` (module docstring, step 1):
    ``(jobs, the computation that first asked for each, the cached trial results)``.

    Must run before any ``replication`` module but the pipeline is imported:
    it wraps ``cached`` (for the functions whose sources include ``robot/grasp.py``: their
    results are computed again, memoised in this process only) and ``parallel_map``.
    """
    real_cached, real_map = cache.cached, parallel.parallel_map
    memo, jobs, asked, results = {}, {}, [], []
    current = ["?"]

    def bypassing(*, depends=(), data=(), data_args=()):
        decorate = real_cached(depends=depends, data=data, data_args=data_args)

        def wrap(function):
            if GRASP not in cache.project_sources((function.__module__, *depends)):
                return decorate(function)

            @functools.wraps(function)
            def wrapper(*args, **kwargs):
                key = joblib.hash((function.__module__, function.__qualname__, args, kwargs))
                if key not in memo:
                    memo[key] = function(*args, **kwargs)
                return memo[key]

            wrapper.uncached, wrapper.depends = function, depends
            wrapper.data, wrapper.data_args = tuple(data), tuple(data_args)
            return wrapper

        return wrap

    def recording(function, batch, **kwargs):
        out = real_map(function, batch, **kwargs)
        if getattr(function, "__module__", None) == "robot.grasp" and \
                function.__qualname__ == "trial":
            for job, result in zip(batch, out, strict=True):
                key = fingerprint(tuple(job))
                if key not in jobs:
                    jobs[key] = tuple(job)
                    asked.append(current[0])
                    results.append(result)
        return out

    if "replication.huang.experiment" in sys.modules:
        raise RuntimeError("book_trials must run before replication.huang is imported")
    cache.cached, parallel.parallel_map = bypassing, recording
    try:
        from replication.beyond import four_way, instructions, regressors
        from replication.huang import experiment
        from replication.huang.controls import controls
        from replication.huang.robustness import robustness
        from replication.huang.scene_sensitivity import scene_sensitivity

        for name in ("size", "height"):
            for function in (controls, experiment.run_scenario, experiment.success_map,
                             robustness, scene_sensitivity, regressors.compare_regressors):
                current[0] = f"{function.__name__}({name})"
                function(name)
        for function in (instructions.run_sessions, instructions.lifting_attempts_under_variants,
                         four_way.run_four_way):
            current[0] = function.__name__
            function()
    finally:
        cache.cached, parallel.parallel_map = real_cached, real_map
    return list(jobs.values()), asked, results


# ------------------------------------------------------------------------- report


def summary(rows, asked, cached_prints, wall) -> dict:
    """The JSON summary of :func:`compare_job` rows."""
    simulated = [r for r in rows if r["simulated"]]
    differ = [r for r in rows if not r["identical"]]
    total = {f"{name}_{c}": math.fsum(r[f"{name}_{c}"] for r in simulated)
             for name in ("cpu", "step", "collision") for c in COLLISIONS}
    n = max(len(simulated), 1)
    return {
        "trials": len(rows), "simulated": len(simulated),
        "not_simulated_out_of_reach": len(rows) - len(simulated),
        "identical": len(rows) - len(differ), "different": len(differ),
        "differences": [{"index": r["index"], "asked_by": asked[r["index"]],
                         "fields": r["fields"], "reason_filtered": r["reason_filtered"],
                         "reason_all": r["reason_all"]} for r in differ],
        "cached_trial_equals_filtered": None if cached_prints is None else sum(
            p == r["fingerprint"] for p, r in zip(cached_prints, rows, strict=True)),
        "trials_by_computation": {a: [asked[r["index"]] for r in rows].count(a)
                                  for a in dict.fromkeys(asked)},
        "steps": sum(r["steps_filtered"] for r in simulated),
        "seconds": {k: round(v, 3) for k, v in total.items()},
        "cpu_per_trial_ms": {c: round(1e3 * total[f"cpu_{c}"] / n, 2) for c in COLLISIONS},
        "speedup_cpu": round(total["cpu_all"] / total["cpu_filtered"], 3),
        "speedup_mj_step": round(total["step_all"] / total["step_filtered"], 3),
        "collision_share_of_step": {c: round(total[f"collision_{c}"] / total[f"step_{c}"], 3)
                                    for c in COLLISIONS},
        "comparison_wall_s": round(wall, 1),
    }


def figure(rows, path):
    """Per-trial CPU time filtered against unfiltered, and the histogram of their ratio."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sim = [r for r in rows if r["simulated"]]
    full = np.array([r["cpu_all"] for r in sim]) * 1e3
    cut = np.array([r["cpu_filtered"] for r in sim]) * 1e3
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    left.scatter(full, cut, s=3, alpha=0.4)
    top = float(max(full.max(), cut.max()))
    left.plot([0, top], [0, top], "k--", lw=0.8, label="equal")
    left.set(xlabel="unfiltered scene, CPU ms per trial", ylabel="filtered scene, CPU ms",
             title=f"{len(sim)} simulated trials of the book")
    left.legend()
    right.hist(full / cut, bins=60)
    right.axvline(full.sum() / cut.sum(), color="k", ls="--",
                  label=f"total: {full.sum() / cut.sum():.2f}x")
    right.set(xlabel="speed-up (unfiltered / filtered CPU time)", ylabel="trials")
    right.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Software": None})


def store(rows, jobs):
    """Keep each filtered result in the results cache as the cached :func:`robot.grasp.trial`
    of its job would (the results cache's entry for that call)."""
    from replication.huang.experiment import TRIAL_DEPENDS
    from robot.grasp import trial

    entry = cache.entry_of(trial)
    key = cache.code_key(trial, TRIAL_DEPENDS)
    signature = inspect.signature(trial)
    for r in rows:
        args, kwargs = cache.bound_call(signature, jobs[r["index"]], {})
        if r["result"] is not None:
            entry(key, args, kwargs, lambda result=r["result"]: result)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m bench.collision_filter")
    parser.add_argument("--limit", type=int, help="compare only N of the jobs, evenly spread")
    parser.add_argument("--out", default=HERE / "collision_filter", type=Path,
                        help="output path without suffix (.json, .csv, .png)")
    parser.add_argument("--save-jobs", type=Path,
                        help="write the enumerated jobs (pickle, outside the repository) and stop")
    parser.add_argument("--jobs", type=Path,
                        help="read the jobs a --save-jobs run wrote instead of enumerating")
    parser.add_argument("--store", action="store_true",
                        help="keep the filtered results in the results cache (with --jobs)")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    if args.jobs:
        with open(args.jobs, "rb") as handle:
            jobs, asked = pickle.load(handle)
        cached = None
    else:
        jobs, asked, cached = book_trials()
        print(f"{len(jobs)} distinct trial jobs in {time.perf_counter() - start:.0f} s",
              file=sys.stderr)
    if args.save_jobs:
        with open(args.save_jobs, "wb") as handle:
            pickle.dump((jobs, asked), handle)
        return
    picked = range(len(jobs))
    if args.limit:
        picked = np.unique(np.linspace(0, len(jobs) - 1, args.limit).round().astype(int))
    start = time.perf_counter()
    rows = []
    picked = np.asarray(picked)
    for k in range(CHUNKS):  # evenly spread chunks; each chunk's rows appended to .jsonl
        chunk = picked[k::CHUNKS]
        done = parallel.parallel_map(compare_job, [(int(i), jobs[i]) for i in chunk],
                                    desc=f"both scenes {k + 1}/{CHUNKS}")
        rows += done
        with open(args.out.with_suffix(".partial.jsonl"), "a" if k else "w") as handle:
            for r in done:
                handle.write(json.dumps({n: v for n, v in r.items() if n != "result"}) + "\n")
    rows.sort(key=lambda r: r["index"])
    wall = time.perf_counter() - start
    if args.store and cached is None:
        store(rows, jobs)
    prints = None if cached is None else [
        fingerprint(cached[r["index"]]) if r["simulated"] else
        None if cached[r["index"]].reason == "out of reach" else "simulated" for r in rows]
    result = summary(rows, asked, prints, wall)
    args.out.with_suffix(".json").write_text(json.dumps(result, indent=1) + "\n")
    with open(args.out.with_suffix(".csv"), "w", newline="") as handle:
        columns = ["index", "asked_by", "simulated", "identical", "reason_filtered",
                   *(f"{n}_{c}" for n in ("steps", "cpu", "step", "collision")
                     for c in COLLISIONS)]
        writer = csv.DictWriter(handle, columns, extrasaction="ignore")
        writer.writeheader()
        for r in rows:
            writer.writerow({**{k: (f"{v:.6f}" if isinstance(v, float) else v)
                                for k, v in r.items()}, "asked_by": asked[r["index"]]})
    figure(rows, args.out.with_suffix(".png"))
    print(json.dumps({k: v for k, v in result.items() if k != "trials_by_computation"},
                     indent=1))


if __name__ == "__main__":
    main()
