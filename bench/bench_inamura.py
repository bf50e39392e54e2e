"""Speed of the Inamura model on the whole-body data (20 DOF, about 2 s at 50 Hz).

Targets: recognising one motion against the six proto-symbols under 5 ms;
training the six proto-symbols (motion elements of the seven observed behaviours,
then six DHMMs) under 10 s.
"""

import time
import timeit

from mimesis import recognize
from mimesis.discrete import fit_proto_symbols
from mimesis.elements import MotionElements
from replication.inamura.recognition import ELEMENT_PARAMS, N_NODES, split
from robot.whole_body import KNOWN, UNKNOWN, load_all


def main():
    data = load_all(KNOWN + (UNKNOWN,))
    train, test = split(data, 10)
    timer = timeit.default_timer
    start = timer()
    elements = MotionElements(**ELEMENT_PARAMS).fit(train)
    middle = timer()
    symbols = fit_proto_symbols(elements, {b: train[b] for b in KNOWN}, N_NODES)
    end = timer()
    print(f"training: motion elements of {len(train)} behaviours x 9 repetitions "
          f"({elements.n_elements_} elements) {middle - start:.2f} s, six {N_NODES}-node DHMMs "
          f"{end - middle:.2f} s, total {end - start:.2f} s (target < 10 s)")
    motion = test["walk"]
    best = min(timeit.repeat(lambda: recognize(motion, symbols), repeat=5, number=20)) / 20
    cpu = min(timeit.repeat(lambda: recognize(motion, symbols), repeat=5, number=20,
                            timer=time.process_time)) / 20
    print(f"recognition: one {len(motion)}-frame 20-DOF motion against six proto-symbols "
          f"{best * 1e3:.2f} ms wall, {cpu * 1e3:.2f} ms CPU (target < 5 ms)")


if __name__ == "__main__":
    main()
