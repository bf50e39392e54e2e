"""Speed of generation by GA and of the mimesis loop (Inamura Sec. 3.3, 4.2, 5.2-5.3).

Prints how many of the chromosomes a search evaluates reach the forward pass (the
others were seen before: :func:`mimesis.genetic.memoised_fitness`).

Targets: one GA generation of a 2 s, 20-DOF motion (the stepping proto symbol of the
whole-body data: l = 104 frames at 50 Hz, 10 nodes, 168 elements) under 1 s on one
core (the paper: about 1 s for its whole generation on a 1 GHz Pentium III); the exact
best path under 50 ms; the 80-loop experiment of Chapter 12 under 2 minutes.
"""

import tempfile
import time
import timeit
from pathlib import Path

from mimesis import genetic
from mimesis.genetic import GeneticSettings, best_path, genetic_search
from replication.inamura import development_study
from replication.inamura.generation_study import learn, load_split, motion_length
from replication.pipeline import cache
from robot.whole_body import STEP


def _best_seconds(func, repeat, number=1):
    return min(timeit.repeat(func, repeat=repeat, number=number)) / number


def main():
    train, _ = load_split()
    dhmm = learn(train).proto_symbols[STEP].dhmm
    a, b, length = dhmm.self_transition_, dhmm.emission_, motion_length(train[STEP])
    settings = GeneticSettings()
    one = GeneticSettings(n_generations=1)
    full = _best_seconds(lambda: genetic_search(a, b, length, settings, random_state=0), 3)
    start = _best_seconds(lambda: genetic_search(a, b, length, one, random_state=0), 5)
    generations = len(genetic_search(a, b, length, settings, random_state=0).history) - 1
    per_generation = (full - start) / max(generations - 1, 1)
    print(f"GA: l = {length}, {len(a)} nodes, {b.shape[1]} elements, population "
          f"{settings.population_size}: {per_generation * 1e3:.1f} ms a generation (target < 1 s), "
          f"{full:.2f} s for the run of {generations} generations")
    computed, forward = [], genetic.population_log_likelihood
    genetic.population_log_likelihood = lambda *args: computed.append(len(args[2])) or forward(
        *args)
    try:  # count the chromosomes the memoised fitness passes to the forward pass
        genetic_search(a, b, length, settings, random_state=0)
    finally:
        genetic.population_log_likelihood = forward
    evaluated = (generations + 1) * settings.population_size
    print(f"GA fitness: forward passes over {sum(computed)} of the {evaluated} chromosomes "
          f"evaluated ({sum(computed) / evaluated:.0%}; the others were seen before)")
    dp = _best_seconds(lambda: best_path(a, b, length), 5, number=10)
    print(f"best path (DP): {dp * 1e3:.2f} ms (target < 50 ms)")
    kept = cache.CACHE_DIR
    with tempfile.TemporaryDirectory(prefix="bench-loop-") as empty:
        cache.CACHE_DIR = Path(empty)  # D^0's models, the calibration and the loop computed
        try:
            begin = time.perf_counter()
            development, _ = development_study.run()
            loop = time.perf_counter() - begin
        finally:
            cache.CACHE_DIR = kept
    print(f"mimesis loop: {development_study.N_LOOPS} loops in {loop:.0f} s, set-up and "
          f"calibration included (target < 120 s); {development.outcome}")
