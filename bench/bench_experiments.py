"""The MuJoCo work of chapters 6-8, computed from scratch: trials and wall time per part.

Target: everything chapters 6-8 compute (both scenarios over every seed, the success
maps, the robustness re-runs; the threshold study only re-judges) in at most about
3 minutes on 2 cores, so that a clean book build stays under 5 minutes. Runs into an
empty temporary cache, so nothing is read from earlier runs.
"""

import os
import tempfile
import time


def main():
    with tempfile.TemporaryDirectory() as folder:
        os.environ["MIMESIS_CACHE"] = folder
        from replication.pipeline import cache

        cache.CACHE_DIR = cache.Path(folder)
        from replication.huang import experiment as ex
        from replication.huang import robustness as rb
        from replication.huang import scenarios as sc

        print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
        total = time.perf_counter()
        for name in sc.SCENARIOS:
            start = time.perf_counter()
            result = ex.run_scenario(name)
            trials = sum(r.trials for r in result.training) + len(result.testing)
            blind = sum(r.blind_trials for r in result.training) + len(result.testing)
            print(f"{name}: {trials} trials ({blind} blind) over {len(result.seeds)} seeds in "
                  f"{time.perf_counter() - start:.1f} s")
            start = time.perf_counter()
            cells = ex.success_map(name)
            print(f"{name} success map: {len(cells)} trials in "
                  f"{time.perf_counter() - start:.1f} s")
            start = time.perf_counter()
            robust = rb.robustness(name)
            print(f"{name} robustness: {len(robust)} trials in "
                  f"{time.perf_counter() - start:.1f} s")
        print(f"chapters 6-8, all MuJoCo work: {time.perf_counter() - total:.1f} s "
              "(target about 180 s on 2 cores)")


if __name__ == "__main__":
    main()
