"""The work runs with the GIL released, and Ctrl-C stops a batch."""

import signal
import subprocess
import sys
import threading
import time

import pytest

import cutsim

BUNNY = "objects/bunny.obj"


def timed(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def test_two_threads_take_about_the_time_of_one(at_root):
    # The robot stage of one object runs on one core, so two objects on two threads overlap
    # only if the GIL is released while they run. Held, the GIL would make it 2.0x; released,
    # 1.0x on two free cores (their parallel parts share the pool, so a little more). A shared
    # machine may take a core away for a while: the least of three runs, twice.
    def two_threads():
        threads = [threading.Thread(target=cutsim.evaluate, args=(BUNNY,)) for _ in range(2)]
        [t.start() for t in threads]
        [t.join() for t in threads]

    cutsim.evaluate(BUNNY)
    ratios = []
    for _ in range(2):
        # The least of three of each: what the work takes when nothing else interrupts it.
        one = min(timed(lambda: cutsim.evaluate(BUNNY)) for _ in range(3))
        both = min(timed(two_threads) for _ in range(3))
        ratios.append(both / one)
        if ratios[-1] < 1.5:
            return
    pytest.fail(f"two threads took {', '.join(f'{r:.2f}' for r in ratios)} times one thread's time")


def test_python_runs_while_a_cut_is_under_way():
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=7)
    cutsim.cut(m.vertices, m.faces)
    seen = []
    done = threading.Event()

    def count():
        while not done.is_set():
            seen.append(time.perf_counter())

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.05)
    start = time.perf_counter()
    cutsim.cut(m.vertices, m.faces)
    end = time.perf_counter()
    done.set()
    counter.join()
    # With the GIL held the counter would stand still for the whole call; released, it runs
    # throughout, its longest pause a few switch intervals (5 ms each).
    inside = [start] + [t for t in seen if start < t < end] + [end]
    longest = max(b - a for a, b in zip(inside, inside[1:]))
    assert end - start > 0.02, "the cut is long enough to tell"
    assert longest < 0.5 * (end - start), f"the counter paused {longest * 1e3:.1f} ms of a {(end - start) * 1e3:.1f} ms cut"


def test_ctrl_c_interrupts_a_long_evaluate_many(at_root):
    # Python leaves SIGINT ignored when it starts ignored, as in a job a non-interactive shell
    # ran in the background (`cmd &`); a terminal's Ctrl-C reaches Python's own handler.
    script = (
        "import signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "import cutsim; cutsim.evaluate_many(['objects'] * 1, jobs=1, progress=False)"
    )
    child = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)
    assert child.poll() is None, "the batch over objects/ takes longer than 3 s"
    sent = time.perf_counter()
    child.send_signal(signal.SIGINT)
    _, stderr = child.communicate(timeout=30)
    waited = time.perf_counter() - sent
    assert "KeyboardInterrupt" in stderr
    assert child.returncode != 0
    assert waited < 2.0, f"stopped {waited:.2f} s after Ctrl-C"
