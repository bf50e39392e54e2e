"""The results cache: a clean run, a run with nothing changed, a run after editing robot/grasp.py.

Targets (issue 9): a clean ``make book`` under 5 minutes; a second ``make book``
with nothing changed under 60 s; after a one-line change of ``robot/grasp.py``
only the MuJoCo work reruns (no model is retrained). Each stage runs in a
temporary copy of the repository with its own, initially empty cache, so the
working tree and its ``.cache/`` are never touched; the edited copy shares the
cache of the first two runs. Figures are wall times on this machine: any other
load inflates them.

``python -m bench.bench_cache`` times ``jupyter-book build`` (the book) and
``python -m replication reproduce --no-renders``; ``--quick`` times only the latter.
"""

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
#: Target of a second book build with nothing changed, seconds.
SECOND_BOOK_TARGET = 60
#: Target of a clean book build, seconds.
CLEAN_BOOK_TARGET = 300


def copy_repository(destination: Path) -> Path:
    """The tracked and untracked-but-not-ignored files of this working tree, copied."""
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT,
                            capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, listed):
        source = ROOT / name
        if source.is_file() and not source.is_symlink():
            (destination / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, destination / name)
        elif source.is_symlink():
            (destination / name).parent.mkdir(parents=True, exist_ok=True)
            (destination / name).symlink_to(os.readlink(source))
    return destination


def cache_entries(cache: Path) -> dict[str, int]:
    """Stored results per cached function (joblib keeps one folder per call)."""
    counts = {}
    for metadata in cache.rglob("metadata.json"):
        function = metadata.parent.parent.relative_to(cache).as_posix()
        counts[function] = counts.get(function, 0) + 1
    return counts


def timed(commands, cwd: Path, cache: Path) -> float:
    """Seconds to run ``commands`` (lists of arguments) one after the other in ``cwd``."""
    env = {**os.environ, "MIMESIS_CACHE": str(cache), "PYTHONPATH": str(cwd)}
    env.pop("MIMESIS_SCHEDULER", None)
    start = time.perf_counter()
    for command in commands:
        subprocess.run(command, cwd=cwd, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def stages(work: Path, commands, label):
    """Clean, unchanged and grasp.py-edited runs of ``commands``; prints their figures."""
    cache = work / "cache"
    first = copy_repository(work / "first")
    clean = timed(commands, first, cache)
    before = cache_entries(cache)
    again = timed(commands, first, cache)
    unchanged = cache_entries(cache)
    edited = copy_repository(work / "edited")
    grasp = edited / "robot" / "grasp.py"
    grasp.write_text(grasp.read_text() + "# one line changed (bench_cache)\n")
    after_edit = timed(commands, edited, cache)
    rerun = {name: n - unchanged.get(name, 0) for name, n in cache_entries(cache).items()
             if n > unchanged.get(name, 0)}
    print(f"{label}: clean {clean:.0f} s ({sum(before.values())} results cached); "
          f"nothing changed {again:.0f} s ({sum(unchanged.values()) - sum(before.values())} "
          f"recomputed); after a one-line edit of robot/grasp.py {after_edit:.0f} s")
    print(f"  recomputed after the edit: {rerun or 'nothing'}")
    return clean, again, rerun


def main(book=True):
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    reproduce = [sys.executable, "-m", "replication", "reproduce", "--no-renders", "--out",
                 "results"]
    with tempfile.TemporaryDirectory(prefix="bench-cache-") as work:
        stages(Path(work), [reproduce], "python -m replication reproduce --no-renders")
    if book:  # what `make book` runs
        commands = [[sys.executable, "-m", "replication.pipeline.notebook_cache",
                     "book/_build/.jupyter_cache"],
                    [str(BIN / "jupyter-book"), "build", "--all", "-W", "-n", "--keep-going",
                     "book"]]
        with tempfile.TemporaryDirectory(prefix="bench-cache-book-") as work:
            clean, again, rerun = stages(Path(work), commands, "make book")
        print(f"book: clean {clean:.0f} s (target < {CLEAN_BOOK_TARGET} s), second "
              f"{again:.0f} s (target < {SECOND_BOOK_TARGET} s); only MuJoCo trials rerun "
              f"after the edit: {all('trial' in name for name in rerun)}")


if __name__ == "__main__":
    main(book="--quick" not in sys.argv[1:])
