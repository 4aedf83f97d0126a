"""Zarr fixtures of the climatology tests (output committed in tests/data/zarr/, not run in CI).

1. `euroc-era5-v2.zarr`, `euroc-era5-v3.zarr`: the two real CDS downloads of tests/data/era5
   (October 2022, new CDS layout; October 2023, legacy layout, int16 unpacked by xarray)
   concatenated in time on the 3 x 3 grid points 39.25-39.75 N, 8.75-8.25 W, with ARCO-ERA5
   names (u_component_of_wind, v_component_of_wind, temperature, geopotential; dims time, level,
   latitude, longitude), float32, chunked 8 time steps at a time, written by xarray as Zarr v2
   and v3.
2. `synthetic-v3.zarr`: SYNTHETIC, a multi-year store over 2 x 2 grid points made from
   `stratotether wind synth` series (one seed per point), levels at the US-1976 pressure of the
   synthetic altitudes, geopotential from those altitudes (float64, so that the altitudes read
   back as written), no temperature. Marked SYNTHETIC in its attributes.

Usage (needs network once, for pip):
    python3 -m venv /tmp/clim-venv && /tmp/clim-venv/bin/pip install xarray zarr netCDF4 pandas numpy
    cargo build --release
    /tmp/clim-venv/bin/python tools/climatology_zarr_fixtures.py target/release/stratotether tests/data
"""

import math
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

ARCO = {"u": "u_component_of_wind", "v": "v_component_of_wind", "t": "temperature", "z": "geopotential"}
G0, R_EARTH = 9.80665, 6_371_000.0


def cds(path):
    ds = xr.open_dataset(path, engine="netcdf4")
    ds = ds.rename({k: v for k, v in {"valid_time": "time", "pressure_level": "level"}.items() if k in ds.dims})
    ds = ds[["u", "v", "t", "z"]].drop_vars([c for c in ("number", "expver") if c in ds.coords])
    if "expver" in ds.dims:
        ds = ds.isel(expver=0)
    ds = ds.sel(latitude=[39.75, 39.5, 39.25], longitude=[-8.75, -8.5, -8.25])
    return ds.sortby("level", ascending=False)


def real(data):
    era5 = data / "era5"
    ds = xr.concat([cds(era5 / "euroc-2022-10-new-cds.nc"), cds(era5 / "euroc-2023-10-legacy-cds.nc")], dim="time")
    ds = ds.rename(ARCO).astype("float32")
    for name in ds.variables:
        ds[name].encoding = {}
    ds["level"].attrs = {"units": "millibars", "long_name": "pressure_level"}
    ds.attrs = {
        "title": "ERA5 pressure levels at the EuRoC site, October 2022 and October 2023 (real CDS downloads)",
        "source": "tests/data/era5/euroc-2022-10-new-cds.nc, tests/data/era5/euroc-2023-10-legacy-cds.nc",
        "licence": "Contains modified Copernicus Climate Change Service information (2022, 2023)",
    }
    for fmt in (2, 3):
        out = data / "zarr" / f"euroc-era5-v{fmt}.zarr"
        shutil.rmtree(out, ignore_errors=True)
        ds.to_zarr(out, zarr_format=fmt, encoding=time_chunked(ds, 8), consolidated=False)


def time_chunked(ds, steps):
    """Encodings: CF hours for time, each data variable chunked `steps` time steps at a time."""
    encoding = {"time": {"units": "hours since 1970-01-01", "dtype": "int64"}}
    for name, var in ds.data_vars.items():
        encoding[name] = {"chunks": (steps,) + var.shape[1:]}
    return encoding


def us1976_pressure_pa(h):
    """US-1976 pressure, Pa, at geometric altitude h (m), below 47 km."""
    hg = R_EARTH * h / (R_EARTH + h)
    layers = [(0.0, 288.15, -0.0065, 101325.0), (11000.0, 216.65, 0.0, 22632.06), (20000.0, 216.65, 0.001, 5474.889),
              (32000.0, 228.65, 0.0028, 868.0187)]
    base, t0, lapse, p0 = [l for l in layers if hg >= l[0]][-1]
    if lapse == 0.0:
        return p0 * math.exp(-G0 * 0.0289644 / (8.31432 * t0) * (hg - base))
    return p0 * (t0 / (t0 + lapse * (hg - base))) ** (G0 * 0.0289644 / (8.31432 * lapse))


def synthetic(binary, data):
    out = data / "zarr" / "synthetic-v3.zarr"
    shutil.rmtree(out, ignore_errors=True)
    synthetic_store(binary, out, "2019-12-29T00:00Z", 1484, "6h", [42.0, 41.75], [111.75, 112.0], 124)


def synthetic_store(binary, out, start, count, every, lats, lons, chunk):
    """A SYNTHETIC store over the grid points `lats` x `lons`, `count` profiles every `every` from
    `start` (`stratotether wind synth`, seed 100, 101, ... per point in row-major order), `chunk`
    time steps a chunk, written to `out` (also the benchmark input of
    python/benches/dask_workers.py)."""
    envelope = Path(__file__).resolve().parent.parent / "scenarios/wind/siziwangqi-2019-07-envelope.csv"
    points = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k, (la, lo) in enumerate([(la, lo) for la in lats for lo in lons]):
            csv = Path(tmp) / f"p{k}.csv"
            subprocess.run([str(binary), "wind", "synth", str(envelope), "--start", start, "--count", str(count),
                            "--every", every, "--seed", str(100 + k), "-o", str(csv)], check=True, capture_output=True)
            points[(la, lo)] = pd.read_csv(csv, comment="#", parse_dates=["time"])
    first = next(iter(points.values()))
    altitudes = np.sort(first["altitude_m"].unique())
    times = pd.DatetimeIndex(first["time"].unique()).tz_localize(None)
    shape = (len(times), len(altitudes), len(lats), len(lons))
    u, v = np.empty(shape), np.empty(shape)
    for (la, lo), df in points.items():
        i, j = lats.index(la), lons.index(lo)
        u[:, :, i, j] = df["u_m_s"].to_numpy().reshape(len(times), len(altitudes))
        v[:, :, i, j] = df["v_m_s"].to_numpy().reshape(len(times), len(altitudes))
    levels = np.array([us1976_pressure_pa(h) / 100.0 for h in altitudes])
    z = G0 * R_EARTH * altitudes / (R_EARTH + altitudes)
    z = np.broadcast_to(z[None, :, None, None], shape).copy()
    dims = ("time", "level", "latitude", "longitude")
    ds = xr.Dataset(
        {"u_component_of_wind": (dims, u), "v_component_of_wind": (dims, v), "geopotential": (dims, z)},
        coords={"time": times, "level": ("level", levels, {"units": "millibars"}), "latitude": lats, "longitude": lons},
        attrs={"title": f"SYNTHETIC multi-year wind (stratotether wind synth, seeds 100-{99 + len(points)}), not ERA5 data",
               "synthetic": "SYNTHETIC: generated from the reconstructed Siziwangqi envelope; not measurements"},
    )
    ds.to_zarr(out, zarr_format=3, encoding=time_chunked(ds, chunk), consolidated=False)


if __name__ == "__main__":
    binary, data = sys.argv[1], Path(sys.argv[2])
    (data / "zarr").mkdir(exist_ok=True)
    real(data)
    synthetic(binary, data)
