"""The key of a cached result: a hash of everything but the arguments that decides it.

:func:`code_key` hashes the function's source, its module's file, the modules it
declares in ``depends`` (with every project module they import, transitively:
:func:`project_sources`), the data files it declares, and ``requirements.txt`` (the
pinned library versions). Editing ``robot/grasp.py`` therefore invalidates exactly the
functions that depend on it. Files are named relative to the repository, so a clone
elsewhere gets the same keys. The machinery (:data:`MACHINERY`: this module, the cache
and the parallel runner) is in no key: it decides where results are kept and on which
processes they are computed, not what they are.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import inspect
import sysconfig
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: Files whose content is part of every key: the pinned versions of the libraries that
#: compute. ``requirements-book.txt`` (plotly, the video encoder) only draws: no cached
#: result imports it, so it is in the notebook guard's stamp only
#: (:data:`replication.pipeline.notebook_cache.BOOK_SOURCES`).
ENVIRONMENT_FILES = (ROOT / "requirements.txt",)
#: The modules that decide where results are kept and on which processes they are
#: computed (serial, loky and Dask give the same results, ``tests/pipeline/``): in no key.
MACHINERY = ("replication.pipeline.keys", "replication.pipeline.cache",
             "replication.pipeline.parallel")

_file_hashes: dict = {}

def _library_dirs():
    paths = sysconfig.get_paths()
    return {Path(paths[k]).resolve() for k in ("stdlib", "platstdlib", "purelib", "platlib")}


def _module_files(name: str) -> list[Path]:
    """The source files of module (or package) ``name``; a clear error if there is none."""
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError) as error:
        raise ValueError(f"cached(depends=...): cannot find module {name!r}: {error}") from None
    if spec is None or spec.origin is None or not spec.origin.endswith(".py"):
        raise ValueError(f"cached(depends=...): {name!r} is not a Python source module")
    if spec.submodule_search_locations:  # a package: every module in it
        return sorted(p for d in spec.submodule_search_locations for p in Path(d).rglob("*.py"))
    return [Path(spec.origin)]


def _imported(path: Path, package: str) -> frozenset[str]:
    """Names of the modules ``path`` imports (absolute; ``from a import b`` yields a and a.b)."""
    stat = path.stat()
    return _parse_imports(path, stat.st_mtime_ns, stat.st_size, package)


@functools.lru_cache(maxsize=1024)
def _parse_imports(path: Path, mtime_ns: int, size: int, package: str) -> frozenset[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parts, base] if base else parts)
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return frozenset(names)


def project_sources(modules) -> list[Path]:
    """The source files of ``modules`` and of every non-library module they import, transitively.

    Library modules (standard library, site-packages) are left out: their
    versions are keyed through ``requirements.txt``. So is the :data:`MACHINERY`:
    editing it keeps every result.
    """
    libraries = _library_dirs()
    seen: dict[str, list[Path]] = {name: [] for name in MACHINERY}
    pending = list(modules)
    while pending:
        name = pending.pop()
        if name in seen or not name:
            continue
        if name in modules:
            files = _module_files(name)
        else:
            try:
                spec = importlib.util.find_spec(name)
            except (ImportError, ValueError):
                spec = None
            if spec is None or not (spec.origin or "").endswith(".py"):
                seen[name] = []
                continue
            origin = Path(spec.origin).resolve()
            if any(origin.is_relative_to(d) for d in libraries):
                seen[name] = []
                continue
            files = [origin]
        seen[name] = files
        for path in files:
            package = name if path.name == "__init__.py" else name.rpartition(".")[0]
            pending.extend(n for n in _imported(path, package) if n not in seen)
    return sorted({p.resolve() for files in seen.values() for p in files})


def hash_file(path: Path) -> str:
    stat = path.stat()
    key = (str(path), stat.st_mtime_ns, stat.st_size)
    if key not in _file_hashes:
        _file_hashes[key] = hashlib.sha256(path.read_bytes()).hexdigest()
    return _file_hashes[key]


def _data_files(path) -> list[Path]:
    path = Path(path)
    path = (path if path.is_absolute() else ROOT / path).resolve()
    if path.is_dir():  # hidden files (an interrupted writer's .NAME.PID.tmp) are no data
        return sorted(p for p in path.rglob("*") if p.is_file()
                      and not any(n.startswith(".") for n in p.relative_to(path).parts))
    if not path.is_file():
        raise FileNotFoundError(f"cached(data=...): {path} does not exist (the data a result "
                                "is computed from; data/README.md names the commands that "
                                "regenerate them)")
    return [path]


def code_key(function, depends=(), data=()) -> str:
    """The hash of everything but the arguments that decides ``function``'s results.

    ``depends`` names modules (or packages); ``data`` holds files or folders
    (relative to the repository or absolute), hashed by content.
    """
    files = {Path(inspect.getsourcefile(function)).resolve(), *project_sources(tuple(depends)),
             *ENVIRONMENT_FILES}
    digest = hashlib.sha256(inspect.getsource(function).encode())
    paths = [*sorted(files), *(p for entry in data for p in _data_files(entry))]
    for path in paths:  # named relative to the repository: keys do not depend on the clone's place
        name = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
        digest.update(f"{name}={hash_file(path)}\n".encode())
    return digest.hexdigest()


