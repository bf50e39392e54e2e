"""Speed of the demonstration generator and of the loader."""

import tempfile
import time

import numpy as np

from robot import demonstrator
from robot.demonstrations import PRIMITIVES, load_primitive
from robot.human import load_human


def main():
    body = load_human()
    for primitive in PRIMITIVES:
        start = time.perf_counter()
        demos = [demonstrator.demonstrate(primitive, r, body) for r in range(1, 6)]
        elapsed = time.perf_counter() - start
        print(f"demonstrate {primitive:9s}: {elapsed / 5 * 1e3:7.1f} ms a repetition "
              f"(trunk lean {np.rad2deg(np.mean([d.lean for d in demos])):4.1f} deg on average)")
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        demonstrator.generate(out)
        print(f"generate all 80 files : {time.perf_counter() - start:7.2f} s")
    start = time.perf_counter()
    for primitive in PRIMITIVES:
        load_primitive(primitive)
    print(f"load 4 x 15 sequences : {(time.perf_counter() - start) * 1e3:7.1f} ms")


if __name__ == "__main__":
    main()
