"""The results cache (replication.pipeline.cache): keys, entries, locks, its folder, make clean."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cache_jobs import CALLS, power

from replication.pipeline import cache as results_cache
from replication.pipeline import cache_files, parallel
from replication.pipeline.cache import cached
from replication.pipeline.parallel import parallel_map


def test_module_edit_recomputes_only_what_depends_on_it(cache, modules):
    modules("h9dep_a", "import h9dep_c\nA = 1\n")
    modules("h9dep_b", "B = 1\n")
    modules("h9dep_c", "C = 1\n")
    depends_on_a = cached(depends=("h9dep_a",))(power)
    depends_on_b = cached(depends=("h9dep_b",))(power)

    first = depends_on_a(3)
    depends_on_b(3)
    assert CALLS == [(3, 2), (3, 2)]
    again = depends_on_a(3, exponent=2)  # same call, spelled differently: a hit
    assert CALLS == [(3, 2), (3, 2)]
    assert again.keys() == first.keys() and again["value"] == 9
    np.testing.assert_array_equal(again["array"], first["array"])

    modules("h9dep_b", "B = 2  # edited\n")
    depends_on_a(3)
    assert len(CALLS) == 2, "an unrelated module's edit must not invalidate"
    depends_on_b(3)
    assert len(CALLS) == 3

    modules("h9dep_c", "C = 22  # imported by h9dep_a\n")
    depends_on_a(3)
    assert len(CALLS) == 4, "an edit of a module that a dependency imports must invalidate"

    depends_on_a(4)
    assert CALLS[-1] == (4, 2)


def test_data_file_edit_recomputes(cache, tmp_path):
    table = tmp_path / "table.csv"
    table.write_text("a,b\n1,2\n")
    reads = cached(data=(table,))(power)
    reads(2)
    reads(2)
    assert len(CALLS) == 1
    table.write_text("a,b\n1,3\n")
    reads(2)
    assert len(CALLS) == 2


def test_a_hidden_temporary_file_beside_the_data_is_no_part_of_the_key(cache, tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    (data / "walk_1.csv").write_text("time\n0\n")
    key = results_cache.code_key(power, (), (data,))
    (data / ".walk_1.csv.12345.tmp").write_text("half a recording")
    assert results_cache.code_key(power, (), (data,)) == key
    (data / "walk_2.csv").write_text("time\n0\n")
    assert results_cache.code_key(power, (), (data,)) != key


def test_unknown_dependency_is_named(cache):
    with pytest.raises(ValueError, match="h9_no_such_module"):
        cached(depends=("h9_no_such_module",))(power)(2)


def _damage(cache, how):
    """Truncate or garble every stored result under ``cache``; returns how many."""
    outputs = sorted(cache.rglob("output.pkl"))
    for path in outputs:
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2] if how == "truncated" else bytes(
            b ^ 0x5A for b in data))
    return len(outputs)


@pytest.mark.parametrize("how", ["truncated", "garbled"])
@pytest.mark.parametrize("read", ["direct", "sweep"])
def test_a_damaged_entry_is_named_and_computed_again(cache, how, read, monkeypatch):
    monkeypatch.setattr(parallel, "N_JOBS", 1)  # the calls are counted in this process
    direct = cached()(power)
    jobs = [(2, 3), (5, 1)]
    assert [r["value"] for r in parallel_map(direct, jobs, desc="sweep")] == [8, 5]
    assert _damage(cache, how) == 2
    CALLS.clear()
    damaged = r"stored result of .*power in .*power/[0-9a-f]+ is damaged.*computed again"
    with pytest.warns(RuntimeWarning, match=damaged):
        if read == "direct":
            got = [direct(*job)["value"] for job in jobs]
        else:
            got = [r["value"] for r in parallel_map(direct, jobs, desc="sweep")]
    assert got == [8, 5] and CALLS == jobs
    CALLS.clear()
    assert [r["value"] for r in parallel_map(direct, jobs, desc="sweep")] == [8, 5]
    assert direct(2, 3)["value"] == 8 and CALLS == [], "the recomputed entries are stored"


def test_an_edit_of_grasp_py_invalidates_the_trials_and_not_the_training(monkeypatch):
    from replication.huang.experiment import train_models
    from robot.grasp import run_trial

    def both():
        return (results_cache.code_key(run_trial, ("robot.grasp",)),
                results_cache.code_key(train_models.uncached, train_models.depends,
                                       train_models.data))

    before = both()
    real = results_cache.hash_file

    def edited(path):  # as if one line of robot/grasp.py had changed
        return real(path) + ("edited" if path.name == "grasp.py" else "")

    monkeypatch.setattr(results_cache, "hash_file", edited)
    after = both()
    assert after[0] != before[0], "the MuJoCo trials must rerun"
    assert after[1] == before[1], "the trained models must be kept"


def test_a_result_computed_under_python_m_is_read_by_other_processes(tmp_path):
    # A module run as `python -m study` makes a dataclass; another process importing the
    # module by name reads the stored result back: it holds study.Result, not
    # __main__.Result (which only the first process had: the entry read as damaged).
    folder = tmp_path / "modules"
    folder.mkdir()
    (folder / "study.py").write_text(
        "from dataclasses import dataclass\n"
        "from replication.pipeline.cache import cached\n\n\n"
        "@dataclass(frozen=True)\nclass Result:\n    value: int\n\n\n"
        "@cached()\ndef run(n):\n    print('computed')\n    return Result(n * n)\n\n\n"
        "if __name__ == '__main__':\n    print(run(7))\n")
    env = {**os.environ, "MIMESIS_CACHE": str(tmp_path / "cache"),
           "PYTHONPATH": os.pathsep.join([str(folder), str(results_cache.ROOT)])}
    first = subprocess.run([sys.executable, "-m", "study"], env=env, capture_output=True,
                           text=True, check=True, cwd=folder)
    assert first.stdout.splitlines() == ["computed", "Result(value=49)"]
    second = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-c",
                             "import study; print(type(study.run(7)).__module__)"],
                            env=env, capture_output=True, text=True, cwd=tmp_path)
    assert second.returncode == 0, second.stderr
    assert second.stdout.splitlines() == ["study"]  # read, not computed again


def test_an_empty_mimesis_cache_means_the_default_one():
    env = {**os.environ, "MIMESIS_CACHE": "", "PYTHONPATH": str(results_cache.ROOT)}
    run = subprocess.run([sys.executable, "-c", "from replication.pipeline import cache; "
                          "print(cache.CACHE_DIR)"], env=env, capture_output=True, text=True,
                         check=True)
    assert run.stdout.strip() == str(results_cache.ROOT / ".cache")


@pytest.mark.parametrize("where", ["file", "file/cache"])
def test_a_cache_that_cannot_be_written_is_named_before_anything_runs(tmp_path, monkeypatch,
                                                                     where):
    (tmp_path / "file").write_text("not a folder")
    monkeypatch.setattr(results_cache, "CACHE_DIR", tmp_path / where)
    CALLS.clear()
    message = rf"results cache {re.escape(str(tmp_path / where))} \(MIMESIS_CACHE.*\) is not"
    with pytest.raises(OSError, match=message):
        cached()(power)(2)
    with pytest.raises(OSError, match=message):
        parallel_map(power, [(1, 1)], desc="sweep", cache_depends=())
    assert CALLS == []
    assert (tmp_path / "file").read_text() == "not a folder"


def test_a_new_cache_is_tagged_as_one(cache):
    cached()(power)(2)
    tag = (cache / "CACHEDIR.TAG").read_text()
    assert tag.startswith("Signature: 8a477f597d28d172789f06886806bc55\n")
    assert cache_files.is_cache_tag(tag) and tag != cache_files.cache_tag(), "an id of its own"
    assert not cache_files.is_cache_tag(cache_files.CACHE_TAG_HEAD), "the head alone is no tag"


def test_an_older_cache_s_tag_gets_an_id(cache):
    cache.mkdir()
    (cache / "CACHEDIR.TAG").write_text(cache_files.OLD_CACHE_TAG)
    (cache / "locks").mkdir()
    cached()(power)(2)
    assert cache_files.is_cache_tag((cache / "CACHEDIR.TAG").read_text())


@pytest.mark.parametrize("where, reason", [
    ("relative/cache", "is a relative path"),
    ("~root-is-not-expanded-here/x", "is a relative path"),
    (".", "is the repository or holds it"),
    ("..", "is the repository or holds it"),
    ("replication/cache", r"inside the repository's sources \(replication/\)"),
    ("data", r"inside the repository's sources \(data/\)"),
])
def test_a_cache_among_the_sources_or_relative_is_refused(monkeypatch, where, reason):
    folder = Path(where) if where.startswith(("relative", "~")) else results_cache.ROOT / where
    monkeypatch.setattr(results_cache, "CACHE_DIR", folder)
    CALLS.clear()
    with pytest.raises(ValueError, match=rf"results cache .* {reason}"):
        cached()(power)(2)
    assert CALLS == [] and not (results_cache.ROOT / "replication" / "cache").exists()
    results_cache.check_cache_location(results_cache.ROOT / ".cache")  # the default: accepted


def test_a_cache_under_home_is_expanded(tmp_path):
    env = {**os.environ, "MIMESIS_CACHE": "~/x", "HOME": str(tmp_path),
           "PYTHONPATH": str(results_cache.ROOT)}
    run = subprocess.run([sys.executable, "-c", "from replication.pipeline import cache; "
                          "print(cache.CACHE_DIR)"], env=env, capture_output=True, text=True,
                         check=True)
    assert run.stdout.strip() == str(tmp_path / "x")


def _clean(folder, cache=None):
    """``make clean`` run in ``folder`` (never in the repository) with ``MIMESIS_CACHE``."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("MAKE", "MFLAGS"))}
    env.pop("MIMESIS_CACHE", None)
    if cache is not None:
        env["MIMESIS_CACHE"] = str(cache)
    return subprocess.run(["make", "-s", "-C", str(folder), "-f",
                           str(results_cache.ROOT / "Makefile"),
                           f"PYTHON={sys.executable}", "clean"], env=env, capture_output=True,
                          text=True)


def test_make_clean_needs_nothing_but_the_standard_library():
    code = ("import sys, replication.pipeline.cache_files; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('joblib', 'numpy', 'tqdm', 'distributed')))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(results_cache.ROOT)}, check=True)
    assert run.stdout.strip() == "[]"


@pytest.mark.skipif(shutil.which("make") is None, reason="no make")
def test_make_clean_removes_what_the_cache_made_and_nothing_else(tmp_path, monkeypatch):
    assert _clean(tmp_path).returncode == 0, "a fresh clone: nothing to remove"
    (tmp_path / "book" / "_build").mkdir(parents=True)
    home = tmp_path / "home"  # a folder once used as the cache: joblib's files beside others
    (home / "locks").mkdir(parents=True)
    (home / ".gitignore").write_text("# Created by joblib automatically.\n*\n")
    (home / "thesis.tex").write_text("years of it")
    copied = tmp_path / "copied tag"  # the tag's text without an id of the cache's
    copied.mkdir()
    (copied / "CACHEDIR.TAG").write_text(cache_files.OLD_CACHE_TAG)
    (copied / "notes.txt").write_text("mine")
    (tmp_path / "my").mkdir()
    for folder in (home, copied, home / "thesis.tex"):
        run = _clean(tmp_path, folder)
        assert run.returncode != 0
        assert f"make clean: {folder} (MIMESIS_CACHE" in run.stderr
        assert "nothing removed" in run.stderr
    assert (home / "thesis.tex").exists() and (copied / "notes.txt").exists()
    assert (home / "locks").is_dir() and (copied / "CACHEDIR.TAG").exists()
    assert (tmp_path / "my").exists() and (tmp_path / "book" / "_build").exists()

    tagged = tmp_path / "a cache;echo INJECT"
    monkeypatch.setattr(results_cache, "CACHE_DIR", tagged)
    cached()(power)(2)  # a cache as this module makes it
    mixed = tmp_path / "mixed"  # a cache with a user's tree in it
    shutil.copytree(tagged, mixed)
    (mixed / "src" / "project").mkdir(parents=True)
    (mixed / "src" / "project" / "main.c").write_text("int main(void) { return 0; }\n")
    run = _clean(tmp_path, mixed)
    assert run.returncode == 0, run.stderr
    assert f"kept {mixed / 'src' / 'project' / 'main.c'}: not made by" in run.stdout
    assert "CACHEDIR.TAG, cache_jobs, locks" in run.stdout, "what it removes is listed"
    assert sorted(str(p.relative_to(mixed)) for p in mixed.rglob("*")) == [
        "src", "src/project", "src/project/main.c"]
    (tmp_path / "book" / "_build").mkdir(parents=True, exist_ok=True)
    run = _clean(tmp_path, tagged)
    assert run.returncode == 0 and "INJECT" not in run.stdout.splitlines(), run.stderr
    assert not tagged.exists()
    assert (tmp_path / "my").exists() and not (tmp_path / "book" / "_build").exists()


SLOW_CALL = """
import time
from pathlib import Path

from replication.pipeline import cache


@cache.cached()
def slow(value, log):
    with open(log, "a") as handle:
        handle.write(f"{value}\\n")
    time.sleep(1.0)
    return value * 2


def call(cache_dir, log):
    cache.CACHE_DIR = Path(cache_dir)
    return slow(21, log)
"""


def test_two_processes_asking_for_one_result_at_once_compute_it_once(tmp_path, modules):
    # Two chapters executed side by side (replication.pipeline.execution) ask for the same heavy
    # result: the second waits on the first's lock and reads what it stored.
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    modules("h9lock", SLOW_CALL)
    log = tmp_path / "computed.txt"
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(2, mp_context=context) as pool:
        futures = [pool.submit(_call_slow, str(tmp_path / "cache"), str(log), str(tmp_path))
                   for _ in range(2)]
        assert [f.result() for f in futures] == [42, 42]
    assert log.read_text() == "21\n"
    assert list((tmp_path / "cache" / "locks").glob("*.lock"))


def _call_slow(cache_dir, log, folder):
    sys.path.insert(0, str(Path(folder) / "modules"))
    import h9lock

    return h9lock.call(cache_dir, log)


def test_a_cache_on_a_file_system_without_locks_still_computes(cache, monkeypatch):
    def refuse(handle, operation):
        raise OSError(38, "Function not implemented")

    monkeypatch.setattr(results_cache.fcntl, "flock", refuse)
    with pytest.warns(RuntimeWarning, match=r"cannot lock .*Function not implemented.* may "
                                            r"both compute it"):
        assert cached()(power)(4)["value"] == 16
    assert CALLS == [(4, 2)]


def test_the_machinery_is_part_of_no_key():
    # the cache and the runner decide where and how results are computed, not what they are.
    sources = results_cache.project_sources(("replication.huang.experiment",))
    names = {p.relative_to(results_cache.ROOT).as_posix() for p in sources}
    assert {"replication/huang/experiment.py", "robot/grasp.py", "mimesis/hmm.py"} <= names
    assert not {f"{m.replace('.', '/')}.py" for m in results_cache.MACHINERY} & names


def test_a_module_run_as_a_command_shares_its_results_with_importers(tmp_path, modules,
                                                                     monkeypatch):
    # `python -m replication.inamura.development_study` computes what chapter 12 reads.
    import os
    import subprocess

    modules("h9main", "from replication.pipeline import cache\n\n\n"
                      "@cache.cached()\n"
                      "def answer(log):\n"
                      "    open(log, 'a').write('computed\\n')\n"
                      "    return 42\n\n\n"
                      "if __name__ == '__main__':\n"
                      "    import sys\n"
                      "    print(answer(sys.argv[1]))\n")
    log, cache_dir, folder = tmp_path / "log.txt", tmp_path / "cache", tmp_path / "modules"
    env = {**os.environ, "MIMESIS_CACHE": str(cache_dir),
           "PYTHONPATH": os.pathsep.join([str(folder), str(results_cache.ROOT)])}
    run = subprocess.run([sys.executable, "-m", "h9main", str(log)], env=env, cwd=folder,
                         capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "42"
    import h9main

    monkeypatch.setattr(results_cache, "CACHE_DIR", cache_dir)
    assert h9main.answer(str(log)) == 42
    assert log.read_text() == "computed\n"  # the import read what the command computed


def _other_version_of_entry_of(pin):
    """``entry_of`` as another version of the cache module would build it: the same entry
    name, but its ``entry`` defined on another line, with other source text."""
    import joblib

    def entry_of(function):
        def entry(code, args, kwargs, compute):  # another version's line and text
            result = compute()
            return result

        entry.__module__ = results_cache._module_name(function)
        entry.__name__, entry.__qualname__ = function.__name__, function.__qualname__
        memorized = joblib.Memory(results_cache._cache_dir(), verbose=0).cache(
            entry, ignore=["compute"])
        return results_cache.pinned(memorized) if pin else memorized

    return entry_of


@pytest.mark.parametrize("pin", [True, False], ids=["pinned", "joblib's own check"])
def test_two_versions_of_the_cache_module_keep_each_other_s_entries(cache, monkeypatch, pin):
    # Two work trees (or an edit of this module) share one cache: joblib empties a function's
    # folder when the entry's recorded source differs; pinned, the key alone decides.
    direct = cached()(power)
    direct(2, 3)
    assert CALLS == [(2, 3)]
    with monkeypatch.context() as patch:
        patch.setattr(results_cache, "entry_of", _other_version_of_entry_of(pin))
        direct(2, 3)
    assert CALLS == ([(2, 3)] if pin else [(2, 3), (2, 3)])
    direct(2, 3)  # and back: this version reads what the other left
    assert CALLS == ([(2, 3)] if pin else [(2, 3), (2, 3), (2, 3)])
