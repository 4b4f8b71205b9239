"""Two Python threads calling roasweep.roa against one, in the same run (the GIL
is released inside the C++). Prints each round and the median ratio two / one; below 1.5
means the calls ran in parallel.

Usage: PYTHONPATH=build/release/python /usr/bin/python3 bench/python_threads.py [ROUNDS] [MEDIUM]
"""
import statistics
import sys
import threading
import time

import roasweep


def main(rounds=5, medium="olive_oil"):
    def one():
        roasweep.roa(medium=medium)  # beta optimised: ~0.1 s of C++

    one()  # first-call costs (data files, the model) outside the timed rounds
    ratios = []
    for k in range(rounds):
        t = time.perf_counter()
        one()
        t1 = time.perf_counter() - t
        th = [threading.Thread(target=one) for _ in range(2)]
        t = time.perf_counter()
        for x in th:
            x.start()
        for x in th:
            x.join()
        t2 = time.perf_counter() - t
        ratios.append(t2 / t1)
        print(f"round {k + 1}: one call {t1:.3f} s, two threads {t2:.3f} s, ratio {t2 / t1:.2f}")
    print(f"median ratio two threads / one call: {statistics.median(ratios):.2f} (1.0: fully parallel, 2.0: serial)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5, sys.argv[2] if len(sys.argv) > 2 else "olive_oil")
