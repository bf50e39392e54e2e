"""Speed of the Mimesis Model library at the paper's sizes (10 states, 8 joint angles).

Targets: fitting 15 sequences of about 100 frames under 0.2 s (issue 8); ``score`` of a
100-frame sequence under 1 ms; ``generate`` with 30 samples under 10 ms.
"""

import timeit

import numpy as np

from mimesis import LeftToRightHMM, distance_matrix, generate
from mimesis.demonstrations import load_primitive

N_STATES, N_DOF = 10, 8


def _best_seconds(func, repeat, number=1):
    return min(timeit.repeat(func, repeat=repeat, number=number)) / number


def _random_model(rng):
    return LeftToRightHMM.from_parameters(rng.normal(0, 0.5, (N_STATES, N_DOF)),
                                          rng.uniform(1e-3, 1e-2, (N_STATES, N_DOF)),
                                          np.full(N_STATES, 0.9))


def main():
    rng = np.random.default_rng(0)
    truth = _random_model(rng)
    sequences = truth.sample(15, random_state=1)
    frames = [len(s) for s in sequences]
    model = LeftToRightHMM(n_states=N_STATES)
    fit = _best_seconds(lambda: model.fit(sequences), repeat=3)
    print(f"fit: 15 sequences of {np.mean(frames):.0f} frames on average ({min(frames)}-"
          f"{max(frames)}) x {N_DOF} DOF, {N_STATES} states: {fit:.3f} s, "
          f"{model.n_iter_} EM iterations (target < 0.2 s)")
    sequence = np.concatenate(sequences)[:100]
    score = _best_seconds(lambda: model.score(sequence), repeat=5, number=200)
    print(f"score: one 100-frame sequence, {N_STATES} states x {N_DOF} DOF: "
          f"{score * 1e3:.3f} ms (target < 1 ms)")
    for primitive in ("small_box", "high_box"):
        demonstrations = load_primitive(primitive).sequences
        fit = _best_seconds(lambda d=demonstrations: model.fit(d), repeat=3)
        print(f"fit: the {primitive} demonstrations, {len(demonstrations)} x "
              f"{np.mean([len(s) for s in demonstrations]):.0f} frames: {fit:.3f} s, "
              f"{model.n_iter_} EM iterations")
    gen = _best_seconds(lambda: generate(model, n_samples=30, random_state=2), repeat=5,
                        number=20)
    print(f"generate: 30 samples, {N_STATES} states x {N_DOF} DOF: {gen * 1e3:.2f} ms "
          "(target < 10 ms)")
    for n_models in (4, 40):
        models = [_random_model(rng) for _ in range(n_models)]
        dist = _best_seconds(lambda models=models: distance_matrix(models), repeat=5, number=20)
        print(f"distance_matrix: {n_models} models: {dist * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
