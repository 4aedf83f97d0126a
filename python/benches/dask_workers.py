"""Throughput of stratotether.climatology on a dask.distributed LocalCluster: 2 workers against 1
worker (one thread each, worker processes) on the same input, in alternated rounds, with the load
average before each round and the workers' CPU time (the machine may be shared: the cores the
workers obtained are CPU time over wall time). Not run in CI: a measurement, printed.

Input: the SYNTHETIC store tests/data/zarr/synthetic-v3.zarr (2 × 2 grid points, 1,484 6-hourly
profiles each, 2019-12-29 … 2021-01-08: 12 site × year units, 5,936 profiles), opened lazily by
xarray, scenario T1.

Usage: cd REPO && VENV/bin/python python/benches/dask_workers.py [ROUNDS]
"""

import os
import sys
import time

import xarray as xr
from distributed import Client, LocalCluster

import stratotether as st

STORE = "tests/data/zarr/synthetic-v3.zarr"
REGION = "41.75:42,111.75:112"


def cpu_s(client):
    """CPU seconds the workers' processes have used so far (their own and their threads')."""
    return sum(client.run(time.process_time).values())


def run(client, t1):
    wind = xr.open_zarr(STORE, consolidated=False, chunks={"time": 124})
    cpu = cpu_s(client)
    start = time.perf_counter()
    ds = st.climatology(t1, wind, client=client, region=REGION)
    return time.perf_counter() - start, cpu_s(client) - cpu, int(ds["profiles"].sum())


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    t1 = st.Scenario.load("scenarios/t1.toml")
    kw = dict(threads_per_worker=1, processes=True, dashboard_address=None)
    with LocalCluster(n_workers=1, **kw) as c1, LocalCluster(n_workers=2, **kw) as c2, Client(c1) as one, Client(c2) as two:
        for client in (one, two):
            run(client, t1)  # warm-up: imports, plans
        ratios = []
        for k in range(rounds):
            row = []
            for name, client in (("1 worker", one), ("2 workers", two)):
                load = os.getloadavg()[0]
                seconds, cpu, profiles = run(client, t1)
                row.append(seconds)
                print(f"round {k + 1} {name}: {seconds:.2f} s, {profiles / seconds:.0f} profiles/s, workers' CPU {cpu:.2f} s "
                      f"({cpu / seconds:.2f} cores obtained, {profiles / cpu:.0f} profiles per CPU-second; load average {load:.2f})")
            ratios.append(row[0] / row[1])
            print(f"round {k + 1}: 2 workers {ratios[-1]:.2f}x the throughput of 1")
        ratios.sort()
        print(f"median of {rounds} rounds: {ratios[len(ratios) // 2]:.2f}x; best {ratios[-1]:.2f}x; profiles {profiles}")


if __name__ == "__main__":
    main()
