"""Throughput of stratotether.climatology on a dask.distributed LocalCluster: 2 workers against 1
worker (one thread each, worker processes) on the same input, in alternated rounds, with the load
average before each round, the cores the workers obtained (their CPU time over the wall time), the
CPU time of this process (the client and the LocalCluster's scheduler), the cores the machine's
other processes took meanwhile, and where the workers' time went (the task stream: evaluating,
reading the store, moving data, idle). One cluster at a time, started and warmed up before its
run. Each round also measures the machine's ceiling for two single-threaded workers without Dask:
one process over the 4 sites alone against two processes at once over 2 sites each (the same
engine calls, no scheduler, no client). Not run in CI: a measurement, printed.

Input: a SYNTHETIC Zarr v3 store written into a temporary directory before the rounds (and deleted
after) by the fixtures' helper (tools/climatology_zarr_fixtures.py: `stratotether wind synth`
series, one seed per grid point, 124 time steps a chunk): 2 × 2 grid points, 6-hourly profiles over
10 years from 2010 (4 sites, 40 site × year units, 58,432 profiles; `--quick`: 2 years, 11,680
profiles), scenario T1, the quasi-static screen. A round waits (up to 4 × 30 s) for the load
average to fall below 1.5, and says when it did not.

Usage: cd REPO && VENV/bin/python python/benches/dask_workers.py [--quick] [ROUNDS]
(the command line at $STRATOTETHER_BIN or target/release/stratotether writes the series)
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil
import xarray as xr
from distributed import Client, LocalCluster, get_task_stream

import stratotether as st

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
from climatology_zarr_fixtures import synthetic_store  # noqa: E402

REGION = "41.75:42,111.75:112"
LOAD_BELOW, WAITS, WAIT_S = 1.5, 4, 30.0
QUIET_CORES = 0.2  # a round whose two runs had the machine to themselves


def cpu_s(client):
    """CPU seconds the workers' processes have used so far (their own and their threads')."""
    return sum(client.run(time.process_time).values())


def settle():
    """The load average once it is below LOAD_BELOW (or after WAITS waits), and whether it was."""
    for _ in range(WAITS):
        if os.getloadavg()[0] < LOAD_BELOW:
            break
        time.sleep(WAIT_S)
    load = os.getloadavg()[0]
    return load, load < LOAD_BELOW


def where(stream, workers, wall):
    """The task stream summed: evaluating (the climatology's tasks), reading the store (the array
    tasks), moving data between workers, merging, and the workers' idle time over the wall."""
    totals = {"evaluate": 0.0, "read": 0.0, "merge": 0.0, "transfer": 0.0}
    tasks = 0
    for record in stream:
        key = record["key"] if isinstance(record["key"], str) else record["key"][0]
        kind = "evaluate" if key.startswith(("climatology-task", "climatology-unit")) else "merge" if key.startswith("climatology-site") else "read"
        tasks += kind == "evaluate"
        for s in record["startstops"]:
            totals["transfer" if s["action"] == "transfer" else kind] += s["stop"] - s["start"]
    busy = sum(totals.values())
    return (f"{tasks} tasks; evaluate {totals['evaluate']:.2f} s, read {totals['read']:.2f} s, "
            f"merge {totals['merge']:.2f} s, transfer {totals['transfer']:.2f} s, "
            f"idle {max(0.0, workers * wall - busy):.2f} worker-s")


def machine_busy_s():
    """CPU seconds the whole machine has been busy (every process, every core)."""
    t = psutil.cpu_times()
    return sum(t) - t.idle - getattr(t, "iowait", 0.0)


def run(client, t1, store, workers):
    wind = xr.open_zarr(store, consolidated=False, chunks={"time": 124})
    cpu, here, busy = cpu_s(client), time.process_time(), machine_busy_s()
    start = time.perf_counter()
    with get_task_stream(client) as stream:
        ds = st.climatology(t1, wind, client=client, region=REGION)
    seconds = time.perf_counter() - start
    cpu, here, busy = cpu_s(client) - cpu, time.process_time() - here, machine_busy_s() - busy
    # What the other processes of the machine (other engineers' builds) used meanwhile.
    others = max(0.0, busy - cpu - here)
    return seconds, cpu, here, others, int(ds["profiles"].sum()), where(stream.data, workers, seconds)


SITES = [("42.000N_111.750E", 42.0, 111.75), ("42.000N_112.000E", 42.0, 112.0),
         ("41.750N_111.750E", 41.75, 111.75), ("41.750N_112.000E", 41.75, 112.0)]


def child(store, start_at, first, last):
    """One single-threaded process without Dask: sites first … last-1 of the store, started at the
    epoch time ``start_at``; prints its wall and CPU seconds."""
    t1 = st.Scenario.load(REPO / "scenarios/t1.toml")
    wind = xr.open_zarr(store, consolidated=False, chunks={"time": 124})
    time.sleep(max(0.0, start_at - time.time()))
    cpu, start = time.process_time(), time.perf_counter()
    st.climatology(t1, wind, sites=SITES[first:last], threads=1)
    print(time.perf_counter() - start, time.process_time() - cpu)


def without_dask(store):
    """The ceiling of two single-threaded workers on this machine, without Dask: one process over
    the 4 sites alone, against two processes at once over 2 sites each (wall, CPU seconds)."""
    def processes(ranges):
        start_at = time.time() + 3.0  # every child imported and opened before the clock starts
        children = [subprocess.Popen([sys.executable, __file__, "--child", str(store), str(start_at), str(a), str(b)],
                                     stdout=subprocess.PIPE, text=True) for a, b in ranges]
        times = [tuple(map(float, c.communicate()[0].split()[-2:])) for c in children]
        return max(t[0] for t in times), sum(t[1] for t in times)
    return processes([(0, 4)]), processes([(0, 2), (2, 4)])


def main():
    if sys.argv[1:2] == ["--child"]:
        store, start_at, first, last = sys.argv[2:6]
        return child(store, float(start_at), int(first), int(last))
    args = [a for a in sys.argv[1:] if a != "--quick"]
    years = 2 if "--quick" in sys.argv[1:] else 10
    rounds = int(args[0]) if args else 3
    binary = os.environ.get("STRATOTETHER_BIN", str(REPO / "target/release/stratotether"))
    t1 = st.Scenario.load(REPO / "scenarios/t1.toml")
    kw = dict(threads_per_worker=1, processes=True, dashboard_address=None)
    with tempfile.TemporaryDirectory() as tmp:
        store = Path(tmp) / "synthetic-bench.zarr"
        count = int((xr.date_range("2010-01-01", f"{2010 + years}-01-01", freq="6h").size) - 1)
        synthetic_store(binary, store, "2010-01-01T00:00Z", count, "6h", [42.0, 41.75], [111.75, 112.0], 124)
        print(f"SYNTHETIC store {store}: 2 x 2 grid points, {count} 6-hourly profiles each ({years} years)")
        ratios, ceilings, quiet = [], [], []
        for k in range(rounds):
            row, busy = [], []
            for workers in (1, 2):
                # One cluster at a time: an idle cluster's heartbeats would take CPU from the other.
                with LocalCluster(n_workers=workers, **kw) as cluster, Client(cluster) as client:
                    warm = xr.open_zarr(store, consolidated=False, chunks={"time": 124}).isel(time=slice(0, 248))
                    st.climatology(t1, warm, client=client, region=REGION)  # warm-up: imports, plans
                    load, settled = settle()
                    seconds, cpu, here, others, profiles, spent = run(client, t1, store, workers)
                row.append(seconds)
                busy.append(others / seconds)
                print(f"round {k + 1} {workers} worker(s): {seconds:.2f} s, {profiles / seconds:.0f} profiles/s, "
                      f"workers' CPU {cpu:.2f} s ({cpu / seconds:.2f} cores obtained, {profiles / cpu:.0f} profiles "
                      f"per CPU-second), client + scheduler CPU {here:.2f} s, other processes {others / seconds:.2f} cores; "
                      f"load average {load:.2f} before"
                      f"{'' if settled else ' (did not fall below 1.5)'}\n    {spent}", flush=True)
            ratios.append(row[0] / row[1])
            if max(busy) < QUIET_CORES:
                quiet.append(ratios[-1])
            print(f"round {k + 1}: 2 workers {ratios[-1]:.2f}x the throughput of 1", flush=True)
            load, _ = settle()
            (one_s, one_cpu), (two_s, two_cpu) = without_dask(store)
            ceilings.append(one_s / two_s)
            print(f"round {k + 1} without Dask: 1 process {one_s:.2f} s ({one_cpu:.2f} s CPU), 2 processes at once "
                  f"{two_s:.2f} s ({two_cpu:.2f} s CPU): {ceilings[-1]:.2f}x; load average {load:.2f} before", flush=True)
        ratios.sort()
        ceilings.sort()
        print(f"median of {rounds} rounds: {ratios[len(ratios) // 2]:.2f}x (range {ratios[0]:.2f}-{ratios[-1]:.2f}x); "
              f"without Dask {ceilings[len(ceilings) // 2]:.2f}x ({ceilings[0]:.2f}-{ceilings[-1]:.2f}x); profiles {profiles}")
        quiet.sort()
        print(f"rounds where other processes took < {QUIET_CORES} cores during both runs: {len(quiet)}"
              + (f", median {quiet[len(quiet) // 2]:.2f}x ({quiet[0]:.2f}-{quiet[-1]:.2f}x)" if quiet else ""))


if __name__ == "__main__":
    main()
