"""Long calls stop on Ctrl-C, damaged files raise, messages keep their bytes
(docs/failures.md, "Interrupts" and "Damaged files").

Sources: the latency is measured against the moment the signal was sent (CLOCK_MONOTONIC is
shared by the processes); the damaged files are mutated copies of the shipped fixture
tests/fixtures/v1_small.h5 and the blessed tests/baselines/ctest_small.h5 (pseudo-random,
fixed seed, so a failure is reproducible).
"""
import os
import random
import signal
import subprocess
import sys
import time

import pytest

import roasweep
from conftest import FIXTURES, SOURCE_DIR

CHILD = r"""
import sys, time
import roasweep
print("ready", flush=True)
try:
    roasweep.roa(beta=1e-6, analysis="basin_fraction", basin_samples=10**6)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", time.monotonic(), flush=True)
"""


def test_ctrl_c_stops_a_long_basin_fraction_within_half_a_second():
    p = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=dict(os.environ))
    assert p.stdout.readline().strip() == "ready"
    time.sleep(2.0)  # well into the 10^6 samples (about a minute of work)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    words = out.split()
    assert words[:1] == ["interrupted"], (out, err)
    latency = float(words[1]) - sent
    print(f"KeyboardInterrupt {latency:.3f} s after SIGINT")
    assert latency < 0.5, latency


def test_nul_and_control_bytes_stay_in_the_message():
    with pytest.raises(ValueError) as e:
        roasweep.roa(beta=1e-6, medium="oil\x00\nx")
    assert "oil\\x00\\nx" in str(e.value)


def test_work_above_the_limit_is_refused():
    with pytest.raises(ValueError, match="max_simulations"):
        roasweep.roa(beta=1e-6, analysis="basin_fraction", basin_samples=10**9)


def _mutate(data, other, rng):
    m = bytearray(data)
    kind = rng.randrange(5)
    if kind == 0:
        for _ in range(rng.randrange(1, 9)):
            i = rng.randrange(len(m))
            m[i] ^= 1 << rng.randrange(8)
    elif kind == 1:
        i = rng.randrange(len(m))
        for k in range(rng.randrange(1, 17)):
            if i + k < len(m):
                m[i + k] = rng.choice((0, 255, rng.randrange(256)))
    elif kind == 2:
        del m[rng.randrange(len(m)):]
    elif kind == 3:
        n, a, b = rng.randrange(1, 257), rng.randrange(len(m)), rng.randrange(len(m))
        chunk = data[a:a + n]
        m[b:b + len(chunk)] = chunk
        del m[len(data):]
    else:
        cut = rng.randrange(min(len(data), len(other)))
        m = bytearray(data[:cut] + other[cut:])
    return bytes(m)


def test_open_results_survives_damaged_files(tmp_path):
    """200 mutants (ROASWEEP_PY_FUZZ_CASES for more): each opens or raises an exception; none kills the interpreter (a crash
    of the HDF5 library happens in the checking child and is a ValueError here)."""
    a = (FIXTURES / "v1_small.h5").read_bytes()
    b = (SOURCE_DIR / "tests" / "baselines" / "ctest_small.h5").read_bytes()
    rng = random.Random(18)
    outcomes = {}
    t0 = time.monotonic()
    n = int(os.environ.get("ROASWEEP_PY_FUZZ_CASES", "200"))  # about 0.1-0.2 s each (fork + a read)
    os.environ["ROASWEEP_READ_TIME_LIMIT_S"] = "1"  # a looping mutant costs 1 s (a clean read < 0.5 s)
    for k in range(n):
        src, other = (a, b) if k % 2 else (b, a)
        path = tmp_path / f"m{k % 4}.h5"
        path.write_bytes(_mutate(src, other, rng))
        try:
            roasweep.open_results(path)
            key = "opened"
        except Exception as e:  # noqa: BLE001 - any exception is the expected outcome
            key = type(e).__name__
            if "crashed" in str(e):
                key += " (HDF5 crashed in the child)"
        outcomes[key] = outcomes.get(key, 0) + 1
    print(f"{n} mutants in {time.monotonic() - t0:.1f} s: {outcomes}")
    assert outcomes.get("opened", 0) > 0


def test_the_checking_child_reads_once_and_sends_back_its_result():
    """run_checked(from_child=True) returns what read() returned or raised in the child, and
    this process runs read() only when the child's result cannot be sent (not picklable);
    by default read() runs again here. A child killed by a signal is a ValueError, and
    read() is not run here."""
    from roasweep._h5check import run_checked
    path = FIXTURES / "v1_small.h5"
    calls = []  # appended to by read() in this process only (the child has its own copy)

    def pid():
        calls.append("pid")
        return os.getpid()

    assert run_checked(path, pid, from_child=True) != os.getpid() and calls == []
    assert run_checked(path, pid) == os.getpid() and calls == ["pid"]

    def fails():
        calls.append("fails")
        raise KeyError("no such group")

    calls.clear()
    with pytest.raises(KeyError, match="no such group"):
        run_checked(path, fails, from_child=True)
    assert calls == []

    def unpicklable():
        calls.append("unpicklable")
        return lambda: 7

    calls.clear()
    assert run_checked(path, unpicklable, from_child=True)() == 7 and calls == ["unpicklable"]

    def crashes():
        calls.append("crashes")
        os.kill(os.getpid(), signal.SIGSEGV)

    calls.clear()
    with pytest.raises(ValueError, match="crashed reading it .SIGSEGV"):
        run_checked(path, crashes, from_child=True)
    assert calls == []
