"""The climatology from Python: on a real dask.distributed LocalCluster (two worker processes, real
scheduler, pickling) and in-process, from a Dataset opened lazily by xarray and from paths, equal
value for value to the command line's Parquet aggregate on the same input."""

import pickle

import numpy as np
import pandas as pd
import pytest
import xarray as xr

import stratotether as st
from stratotether import _core

from conftest import REPO, run_cli

REAL = REPO / "tests/data/zarr/euroc-era5-v3.zarr"  # two real CDS months, 3 × 3 grid points
SYNTHETIC = REPO / "tests/data/zarr/synthetic-v3.zarr"  # SYNTHETIC, 2 × 2 points, 2019-12 … 2021-01
MONTH = REPO / "scenarios/wind/siziwangqi-2019-07-synthetic.csv"  # SYNTHETIC, one site
EUROC_REGION = "39.25:39.75,-8.75:-8.25"


def cli_aggregate(tmp_path, name, *args):
    """The CLI's aggregate Parquet of `climatology scenarios/t1.toml ARGS`, read with pandas."""
    out = tmp_path / f"{name}.parquet"
    code, report, err = run_cli("climatology", "scenarios/t1.toml", *args, "-o", out, "--parts", tmp_path / f"{name}.parts")
    assert code == 0, err
    return pd.read_parquet(out), report


def assert_same_table(frame, cli):
    """Every column and row equal, floats exactly (NaN where the file has null)."""
    assert list(frame.columns) == list(cli.columns)
    assert len(frame) == len(cli) > 0
    for name in cli.columns:
        a, b = frame[name].to_numpy(), cli[name].to_numpy()
        if name == "site":
            assert [str(x) for x in a] == [str(x) for x in b]
        elif np.asarray(b).dtype.kind == "f":
            np.testing.assert_array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), err_msg=name)
        else:
            assert np.array_equal(np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)), name


@pytest.fixture(scope="module")
def cluster_client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            yield client


@pytest.fixture(scope="module")
def euroc_cli(tmp_path_factory):
    return cli_aggregate(tmp_path_factory.mktemp("euroc"), "euroc", "--wind", REAL, "--region", EUROC_REGION)


def test_on_a_local_cluster_the_lazy_zarr_dataset_gives_the_clis_parquet(t1, cluster_client, euroc_cli):
    cli, report = euroc_cli
    assert (report["sites"], report["units"]) == (9, 18)
    wind = xr.open_zarr(REAL, consolidated=False, chunks={"time": 8})
    assert wind["u_component_of_wind"].chunks is not None  # dask-backed: read on the workers
    ds = st.climatology(t1, wind, client=cluster_client, region=EUROC_REGION)
    assert dict(ds.sizes) == {"site": 9, "month": 12, "hour_utc": 24}
    assert_same_table(st.climatology_frame(ds), cli)
    assert ds.attrs["stratotether.plan"] == report["plan"]
    # Both workers took units.
    assert len(cluster_client.scheduler_info()["workers"]) == 2


def test_the_plan_and_provenance_are_the_clis(t1, euroc_cli, tmp_path):
    import pyarrow.parquet as pq

    out = tmp_path / "a.parquet"
    run_cli("climatology", "scenarios/t1.toml", "--wind", REAL, "--region", EUROC_REGION, "-o", out)
    meta = {k.decode(): v.decode() for k, v in pq.read_schema(out).metadata.items() if k.startswith(b"stratotether.")}
    plan = _core.ClimatologyPlan(t1._core)
    assert meta["stratotether.plan"] == plan.fingerprint
    ds = st.climatology(t1, REAL, region=EUROC_REGION)
    for key in ("plan", "scenario", "window_h", "percentiles", "dynamic", "step_m", "sites", "units"):
        assert ds.attrs[f"stratotether.{key}"] == meta[f"stratotether.{key}"], key


def test_in_process_from_paths_and_from_an_eager_dataset_equal_the_cli(t1, euroc_cli):
    cli, _ = euroc_cli
    from_path = st.climatology(t1, REAL, region=EUROC_REGION)
    assert_same_table(st.climatology_frame(from_path), cli)
    eager = xr.open_zarr(REAL, consolidated=False, chunks=None).load()
    from_memory = st.climatology(t1, eager, region=EUROC_REGION, threads=1)
    xr.testing.assert_identical(from_memory.drop_attrs(), from_path.drop_attrs())


def test_the_result_does_not_depend_on_the_chunking_or_the_cluster(t1, cluster_client):
    sites = [("p0-synthetic", 42.0, 111.75, 1439.0), ("p3-synthetic", 41.75, 112.0, 1439.0)]
    a = st.climatology(t1, xr.open_zarr(SYNTHETIC, consolidated=False, chunks={"time": 124}), sites=sites)
    b = st.climatology(t1, xr.open_zarr(SYNTHETIC, consolidated=False, chunks={"time": 372}), client=cluster_client, sites=sites)
    xr.testing.assert_identical(a, b)
    assert int(a["profiles"].sum()) == 2 * 1484
    assert set(a["years"].values.ravel()) >= {1, 2}


def test_the_result_does_not_depend_on_the_profiles_per_task(t1, cluster_client):
    from stratotether import _climatology

    wind = xr.open_zarr(SYNTHETIC, consolidated=False, chunks={"time": 124})
    region = "41.75:42,111.75:112"
    whole = st.climatology(t1, wind, region=region, profiles_per_task=10**9)  # a task a year, all 4 sites
    assert int(whole["profiles"].sum()) == 4 * 1484
    # The four grid points are read together (one group); 50 profiles a task: one chunk (124
    # times) at one site a task, cut at the years' ends.
    _, units, tasks = _climatology._grid_tasks(wind, _core.ClimatologyPlan(t1._core), None, region, None, 1, "x", lambda n: 50)
    assert units == 12 and len(tasks) == 4 * (12 + 2)
    _, _, tasks = _climatology._grid_tasks(wind, _core.ClimatologyPlan(t1._core), None, region, None, 1, "x", lambda n: 10**9)
    assert len(tasks) == 3 and all(members == [0, 1, 2, 3] for members, _, _ in tasks)
    for n in (50, 3000):
        small = st.climatology(t1, wind, client=cluster_client, region=region, profiles_per_task=n)
        xr.testing.assert_identical(small, whole)
    xr.testing.assert_identical(st.climatology(t1, wind, region=region, profiles_per_task=300, threads=1), whole)
    for bad in (0, -3, 2.5, True):
        with pytest.raises(st.OptionError, match="profiles_per_task"):
            st.climatology(t1, wind, region=region, profiles_per_task=bad)


def test_the_synthetic_store_from_its_path_equals_the_cli(t1, tmp_path):
    sites = tmp_path / "sites.csv"
    sites.write_text("name,latitude_deg,longitude_deg,ground_altitude_m\np1-synthetic,42.0,112.0,1439\n")
    cli, report = cli_aggregate(tmp_path, "synthetic", "--wind", SYNTHETIC, "--sites", sites, "--window-h", "12",
                                "--percentiles", "10,90")
    assert report["units"] == 3
    ds = st.climatology(t1, SYNTHETIC, sites=sites, window_h=12, percentiles=[10, 90])
    frame = st.climatology_frame(ds)
    assert "ksf_p10" in frame and "ksf_p50" not in frame
    assert_same_table(frame, cli)


def test_a_csv_series_and_its_dataset_equal_the_cli(t1, tmp_path):
    cli, _ = cli_aggregate(tmp_path, "month", "--wind", MONTH)
    assert_same_table(st.climatology_frame(st.climatology(t1, MONTH)), cli)
    assert_same_table(st.climatology_frame(st.climatology("scenarios/t1.toml", st.read_wind(MONTH))), cli)


def test_the_dataset_writes_to_zarr_and_converts_to_pandas_and_parquet(t1, tmp_path):
    ds = st.climatology(t1, MONTH)
    assert ds["safe_launch_fraction"].attrs["units"] == "1"
    assert ds["theta_ground_deg_p5"].attrs["units"] == "degree" and ds["ksf_p50"].attrs["units"] == "1"
    assert (ds["days_with_window"].attrs["units"], ds["longest_window_h"].attrs["units"]) == ("day", "h")
    july = ds.sel(month=7)
    assert int(july["profiles"].sum()) == 124 and int(ds.sel(month=6)["profiles"].sum()) == 0
    assert np.isnan(float(ds["hold_fraction"].isel(site=0).sel(month=6, hour_utc=0)))
    ds.to_zarr(tmp_path / "clim.zarr", zarr_format=3, consolidated=False)
    back = xr.open_zarr(tmp_path / "clim.zarr", consolidated=False).load()
    xr.testing.assert_identical(back, ds)
    frame = st.climatology_frame(ds)
    frame.to_parquet(tmp_path / "clim.parquet")
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "clim.parquet"), frame, check_dtype=False)


def test_a_part_pickles_as_its_table_and_merges_as_before(t1):
    plan = _core.ClimatologyPlan(t1._core)
    wind = _core.read_wind(str(MONTH))
    site = ("Siziwangqi", 41.78, 111.9, 1440.0)
    part = plan.evaluate(site, wind, 2019, "month", threads=1)
    assert (len(part), part.year, part.site) == (124, 2019, site)
    again = pickle.loads(pickle.dumps(part))
    assert again.metadata == part.metadata
    for name, values in part.columns().items():
        np.testing.assert_array_equal(np.asarray(again.columns()[name]), np.asarray(values), err_msg=name)
    merged = plan.merge([again])
    assert list(merged["month"]) == [7] * 4 and int(np.sum(merged["profiles"])) == 124
    # A year without profiles is an empty part; another plan's part is refused.
    assert len(plan.evaluate(site, wind, 2020, "month")) == 0
    other = _core.ClimatologyPlan(t1._core, window_h=3.0)
    with pytest.raises(st.RunError, match="a part of plan"):
        other.merge([part])


def test_bad_settings_and_inputs_raise_the_clis_errors(t1):
    with pytest.raises(st.OptionError, match="`window_h \\(h\\)` = 0 is not valid"):
        st.climatology(t1, MONTH, window_h=0)
    with pytest.raises(TypeError, match="unknown setting"):
        st.climatology(t1, MONTH, windows_h=6)
    with pytest.raises(st.OptionError, match="region=: .* not a grid"):
        st.climatology(t1, st.read_wind(MONTH), region="41:42,111:112")
    with pytest.raises(st.WindFileError, match="--region needs gridded input"):
        st.climatology(t1, MONTH, region="41:42,111:112")
    with pytest.raises(st.WindFileError, match="no grid point inside the region"):
        st.climatology(t1, REAL, region="10:11,0:1")
    with pytest.raises(st.OptionError, match="given twice"):
        st.climatology(t1, REAL, sites=[("a", 39.5, -8.5), ("a", 39.25, -8.5)])


def test_ctrl_c_stops_an_in_process_climatology_between_batches(t1, sigint_raises):
    import signal
    import threading
    import time

    sites = [("p0-synthetic", 42.0, 111.75, 1439.0)]
    start = time.perf_counter()
    st.climatology(t1, SYNTHETIC, sites=sites, threads=1)  # 1,484 profiles
    full = time.perf_counter() - start
    timer = threading.Timer(0.15 * full, lambda: signal.pthread_kill(threading.main_thread().ident, signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        st.climatology(t1, SYNTHETIC, sites=sites, threads=1)
    stopped = time.perf_counter() - start
    timer.cancel()
    # A batch is 512 profiles (about a third of the run): it stops after the batch in progress.
    assert stopped < 0.75 * full, f"stopped after {stopped:.2f} s of a {full:.2f} s run"
