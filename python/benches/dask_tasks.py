"""Where a 2-worker Dask climatology's time goes, task by task: the phases on the client (building
the tasks, the cluster's run, the Dataset), the task stream summed by task prefix (compute and
transfer seconds) and each evaluating task's start, end and worker. Not run in CI: a measurement,
printed.

Usage: cd REPO && VENV/bin/python python/benches/dask_tasks.py [WORKERS [STORE]]
(default 2 workers, the SYNTHETIC store tests/data/zarr/synthetic-v3.zarr, region 2 x 2 points)
"""

import collections
import os
import sys
import time

import xarray as xr
from distributed import Client, LocalCluster, get_task_stream
import stratotether as st
from stratotether import _climatology as C

STORE = sys.argv[2] if len(sys.argv) > 2 else "tests/data/zarr/synthetic-v3.zarr"
REGION = "41.75:42,111.75:112"


def main():
    t1 = st.Scenario.load("scenarios/t1.toml")
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    kw = dict(threads_per_worker=1, processes=True, dashboard_address=None)
    with LocalCluster(n_workers=n, **kw) as c, Client(c) as client:
        wind = xr.open_zarr(STORE, consolidated=False, chunks={"time": 124})
        st.climatology(t1, wind, client=client, region=REGION)
        for r in range(2):
            wind = xr.open_zarr(STORE, consolidated=False, chunks={"time": 124})
            # The phases: building the tasks, the cluster's run, the Dataset.
            orig = C._on_cluster
            marks = {}
            def timed(client, job, tasks):
                marks["built"] = time.perf_counter()
                out = orig(client, job, tasks)
                marks["gathered"] = time.perf_counter()
                return out
            C._on_cluster = timed
            t0 = time.perf_counter()
            with get_task_stream(client) as ts:
                ds = st.climatology(t1, wind, client=client, region=REGION)
            t_end = time.perf_counter()
            C._on_cluster = orig
            print(f"round {r}: total {t_end-t0:.2f}s build {marks['built']-t0:.2f}s cluster {marks['gathered']-marks['built']:.2f}s dataset {t_end-marks['gathered']:.3f}s load {os.getloadavg()[0]:.2f}")
            data = ts.data
            by = collections.defaultdict(lambda: [0, 0.0, 0.0, 0.0, 0.0])
            start = min(s["start"] for d in data for s in d["startstops"])
            stop = max(s["stop"] for d in data for s in d["startstops"])
            per_worker = collections.defaultdict(float)
            for d in data:
                prefix = d["key"] if isinstance(d["key"], str) else d["key"][0]
                prefix = prefix.split("-")[0] if not prefix.startswith("climatology") else "-".join(prefix.split("-")[:2])
                by[prefix][0] += 1
                for s in d["startstops"]:
                    dur = s["stop"] - s["start"]
                    col = {"compute": 1, "transfer": 2, "disk-read": 3, "deserialize": 4}.get(s["action"], 4)
                    by[prefix][col] += dur
                    if s["action"] == "compute":
                        per_worker[d["worker"]] += dur
            print(f"  task span {stop-start:.2f}s; compute per worker " + ", ".join(f"{v:.2f}" for v in per_worker.values()))
            for k, (cnt, comp, tr, dr, other) in sorted(by.items(), key=lambda kv: -kv[1][1]):
                print(f"  {k:28s} n={cnt:4d} compute {comp:6.2f}s transfer {tr:5.2f}s other {other:5.2f}s")
            units = sorted(((d["key"], s["start"]-start, s["stop"]-start, d["worker"][-5:]) for d in data for s in d["startstops"] if str(d["key"]).startswith(("climatology-task", "climatology-unit")) and s["action"]=="compute"), key=lambda x: x[1])
            for k, a, b, w in units:
                print(f"    {k.split('-',3)[-1]:14s} {a:6.2f} {b:6.2f} {b-a:5.2f} {w}")


if __name__ == "__main__":
    main()
