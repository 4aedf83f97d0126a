"""Long calls release the GIL (threads run in parallel) and honour Ctrl-C between batches."""

import signal
import subprocess
import threading
import time

import pytest

import stratotether as st

from conftest import cli_binary, REPO


@pytest.fixture(scope="module")
def long_series(tmp_path_factory):
    """A SYNTHETIC hourly series of 6,000 profiles from the bundled envelope (`wind synth`)."""
    path = tmp_path_factory.mktemp("wind") / "synthetic-hourly.csv"
    subprocess.run(
        [str(cli_binary()), "wind", "synth", "scenarios/wind/siziwangqi-2019-07-envelope.csv",
         "--start", "2019-01-01T00:00Z", "--count", "6000", "--every", "1h", "-o", str(path)],
        cwd=REPO, check=True, capture_output=True,
    )
    return path


def _screen(t1, wind, end):
    t1.launch(wind=wind, end=end, threads=1)


def _timed(run):
    """(wall seconds, CPU seconds of every thread of this process) of `run()`."""
    wall, cpu = time.perf_counter(), time.process_time()
    run()
    return time.perf_counter() - wall, time.process_time() - cpu


def test_two_threads_on_two_cores_run_about_twice_as_fast(t1, long_series):
    """Two screens on two threads do about twice the work of one in the same time: the GIL is
    released for the whole call. Needs two free cores (CI's machine): on a machine shared with
    other sessions the kernel's per-session share caps this process whatever its threads (both
    the throughput and the CPU per second, printed, then stay near 1)."""
    wind = st.read_wind(long_series).isel(time=slice(0, 400))
    _screen(t1, wind, None)  # warm up (first call loads the series)

    def two_threads():
        workers = [threading.Thread(target=_screen, args=(t1, wind, None)) for _ in range(2)]
        for w in workers:
            w.start()
        for w in workers:
            w.join()

    best_concurrency, best_speedup = 0.0, 0.0
    for _ in range(3):  # a shared machine: the best of three rounds
        serial_wall, serial_cpu = _timed(lambda: (_screen(t1, wind, None), _screen(t1, wind, None)))
        parallel_wall, parallel_cpu = _timed(two_threads)
        best_concurrency = max(best_concurrency, (parallel_cpu / parallel_wall) / (serial_cpu / serial_wall))
        best_speedup = max(best_speedup, serial_wall / parallel_wall)
        if best_concurrency >= 1.6 and best_speedup >= 1.6:
            break
    print(f"two threads: {best_speedup:.2f}× the throughput of one, {best_concurrency:.2f}× its CPU per second")
    assert best_speedup >= 1.6, f"two threads did {best_speedup:.2f}× the work of one in the same time"


def _ticks(seconds, during=None):
    """How often a Python thread wakes from a 1 ms sleep in `seconds`, or while `during` runs."""
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.perf_counter()
    if during is None:
        time.sleep(seconds)
    else:
        during()
    elapsed = time.perf_counter() - start
    done.set()
    counter.join()
    return len([t for t in ticks if start <= t <= start + elapsed]) / elapsed


def test_python_keeps_running_while_a_replay_runs(t1, long_series):
    idle = _ticks(0.5)
    busy = _ticks(None, lambda: t1.replay(wind=long_series, end="2019-02-15"))
    # Holding the GIL would stop the counter (a rate near zero).
    assert busy > 0.3 * idle, f"{busy:.0f} wake-ups/s during the replay, {idle:.0f} idle"


def test_ctrl_c_stops_a_replay_between_batches(t1, long_series, sigint_raises):
    full_start = time.perf_counter()
    t1.replay(wind=long_series)
    full = time.perf_counter() - full_start
    timer = threading.Timer(0.1 * full, lambda: signal.pthread_kill(threading.main_thread().ident, signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        t1.replay(wind=long_series)
    stopped = time.perf_counter() - start
    timer.cancel()
    assert stopped < 0.6 * full, f"stopped after {stopped:.2f} s of a {full:.2f} s replay"


def test_threads_zero_is_refused(t1):
    with pytest.raises(st.OptionError, match="threads 0"):
        t1.replay(end="2019-07-01T06:00Z", threads=0)
