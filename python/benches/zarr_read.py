"""What the Dask climatology's reading costs per profile: a site's 40-year hourly series read from a
Zarr store the way each unit reads it (xarray opens the store lazily; per year the slice of the
grid points around the site is loaded and read at the site by the engine's ERA5 grid reader).
Not run in CI: a measurement, printed.

Input: the SYNTHETIC 40-year hourly store of tools/climatology_40y_zarr.py (one grid point, 26
levels, 744-hour zstd chunks, 350,640 profiles).

Usage: cd REPO && VENV/bin/python python/benches/zarr_read.py STORE
"""

import sys
import time

import numpy as np
import xarray as xr

from stratotether import _core
from stratotether._climatology import _years_of
from stratotether._wind import contiguous


def main():
    store = sys.argv[1]
    cpu, start = time.process_time(), time.perf_counter()
    ds = xr.open_zarr(store, consolidated=False)
    times = ds["time"].values.astype("datetime64[ns]").astype(np.int64)
    years = _years_of(times)
    lats, lons, levels = ds["latitude"].values, ds["longitude"].values, ds["level"].values
    order = ("time", "level", "latitude", "longitude")
    profiles = 0
    for year in np.unique(years):
        index = np.nonzero(years == year)[0]
        part = ds.isel(time=slice(int(index[0]), int(index[-1]) + 1))
        u, v, z = (contiguous(part[name].transpose(*order).values) for name in
                   ("u_component_of_wind", "v_component_of_wind", "geopotential"))
        wind = _core.wind_from_era5_grid("store", contiguous(times[index], np.int64), contiguous(levels),
                                         contiguous(lats), contiguous(lons), u, v, None, z,
                                         float(lats[0]), float(lons[0]), 1440.0)
        profiles += len(wind)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    print(f"{profiles} profiles in {wall:.2f} s wall, {cpu:.2f} s CPU: {1e6 * wall / profiles:.1f} µs wall, "
          f"{1e6 * cpu / profiles:.1f} µs CPU per profile")


if __name__ == "__main__":
    main()
