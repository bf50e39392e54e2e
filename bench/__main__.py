"""Run every ``bench/bench_*.py`` module's ``main()``, in name order."""

import importlib
import pkgutil
from pathlib import Path


def main():
    names = sorted(m.name for m in pkgutil.iter_modules([str(Path(__file__).parent)])
                   if m.name.startswith("bench_"))
    for name in names:
        print(f"== {name}")
        importlib.import_module(f"bench.{name}").main()


if __name__ == "__main__":
    main()
