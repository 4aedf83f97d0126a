#!/usr/bin/env python3
"""Small NetCDF variants of the real EuRoC ERA5 data, in the shapes users download, for the
reader's tests: each is cut from tests/data/era5/euroc-2022-10-new-cds.nc with netCDF4-python
(first 3 valid times, all 37 levels), values copied unchanged.

- euroc-wind-only.nc: u v z, no temperature (new CDS layout, 2 x 2 cell around the site);
- euroc-no-z.nc: u v t, no geopotential;
- euroc-uv-only.nc: u v only;
- euroc-1x1.nc: the single grid point 39.5 N, 8.25 W (a CDS area request around the site);
- euroc-ensemble.nc: a `number` dimension of 3 "members" (valid_time, number, pressure_level,
  latitude, longitude); member 0 is the data, members 1 and 2 add +1 and -1 m/s to u (labelled
  SYNTHETIC perturbations in the file's history: not ERA5 EDA values);
- euroc-cfgrib.nc: the layout cfgrib/xarray writes from GRIB: `time` (seconds since 1970) x
  `step` (hours, 0 and 1: the second and first valid times swapped into a 2 x 2 grid with
  `valid_time(time, step)`), `isobaricInhPa` descending.

    /tmp/venv/bin/python tools/era5_variant_fixtures.py tests/data/era5
"""

import sys

import netCDF4
import numpy as np

N = 3
UNITS = {"u": "m s**-1", "v": "m s**-1", "z": "m**2 s**-2", "t": "K"}


def base(src, path, names, ilat, ilon, extra_history=""):
    nc = netCDF4.Dataset(path, "w", format="NETCDF4")
    nc.history = "tools/era5_variant_fixtures.py: cut from euroc-2022-10-new-cds.nc" + extra_history
    nc.createDimension("valid_time", N)
    nc.createDimension("pressure_level", 37)
    nc.createDimension("latitude", len(ilat))
    nc.createDimension("longitude", len(ilon))
    v = nc.createVariable("valid_time", "i8", ("valid_time",))
    v.units = "seconds since 1970-01-01"
    v[:] = src["valid_time"][:N]
    v = nc.createVariable("pressure_level", "f8", ("pressure_level",))
    v.units = "hPa"
    v[:] = src["pressure_level"][:]
    nc.createVariable("latitude", "f8", ("latitude",))[:] = src["latitude"][ilat]
    nc.createVariable("longitude", "f8", ("longitude",))[:] = src["longitude"][ilon]
    for name in names:
        v = nc.createVariable(name, "f4", ("valid_time", "pressure_level", "latitude", "longitude"))
        v.units = UNITS[name]
        v[:] = src[name][:N][:, :, ilat][:, :, :, ilon]
    nc.close()


def main():
    out = sys.argv[1]
    src = netCDF4.Dataset(f"{out}/euroc-2022-10-new-cds.nc")
    cell_lat, cell_lon = [2, 3], [1, 2]  # 39.5, 39.25 N; 8.75... see below
    lats = list(src["latitude"][:])
    lons = list(src["longitude"][:])
    cell_lat = [lats.index(39.5), lats.index(39.25)]
    cell_lon = [lons.index(-8.5), lons.index(-8.25)]
    base(src, f"{out}/euroc-wind-only.nc", ["u", "v", "z"], cell_lat, cell_lon)
    base(src, f"{out}/euroc-no-z.nc", ["u", "v", "t"], cell_lat, cell_lon)
    base(src, f"{out}/euroc-uv-only.nc", ["u", "v"], cell_lat, cell_lon)
    base(src, f"{out}/euroc-1x1.nc", ["u", "v", "z", "t"], [lats.index(39.5)], [lons.index(-8.25)])

    nc = netCDF4.Dataset(f"{out}/euroc-ensemble.nc", "w", format="NETCDF4")
    nc.history = ("tools/era5_variant_fixtures.py: member 0 cut from euroc-2022-10-new-cds.nc; members 1, 2 are "
                  "SYNTHETIC perturbations (u + 1, u - 1 m/s), not ERA5 EDA values")
    for d, n in [("valid_time", N), ("number", 3), ("pressure_level", 37), ("latitude", 2), ("longitude", 2)]:
        nc.createDimension(d, n)
    v = nc.createVariable("valid_time", "i8", ("valid_time",))
    v.units = "seconds since 1970-01-01"
    v[:] = src["valid_time"][:N]
    nc.createVariable("number", "i8", ("number",))[:] = [0, 1, 2]
    v = nc.createVariable("pressure_level", "f8", ("pressure_level",))
    v.units = "hPa"
    v[:] = src["pressure_level"][:]
    nc.createVariable("latitude", "f8", ("latitude",))[:] = src["latitude"][cell_lat]
    nc.createVariable("longitude", "f8", ("longitude",))[:] = src["longitude"][cell_lon]
    for name in ["u", "v", "z", "t"]:
        v = nc.createVariable(name, "f4", ("valid_time", "number", "pressure_level", "latitude", "longitude"))
        v.units = UNITS[name]
        data = np.asarray(src[name][:N][:, :, cell_lat][:, :, :, cell_lon], dtype=np.float32)
        for m, du in enumerate([0.0, 1.0, -1.0]):
            v[:, m] = data + (np.float32(du) if name == "u" else np.float32(0.0))
    nc.close()

    nc = netCDF4.Dataset(f"{out}/euroc-cfgrib.nc", "w", format="NETCDF4")
    nc.history = "tools/era5_variant_fixtures.py: the first 4 valid times of euroc-2022-10-new-cds.nc in cfgrib's layout"
    nc.createDimension("time", 2)
    nc.createDimension("step", 2)
    nc.createDimension("isobaricInhPa", 37)
    nc.createDimension("latitude", 2)
    nc.createDimension("longitude", 2)
    vt = np.asarray(src["valid_time"][:4], dtype=np.int64)
    # time 0 = vt[0] (steps 0 h, 1 h -> vt[0], vt[1]); time 1 = vt[2] (-> vt[2], vt[3]).
    v = nc.createVariable("time", "i8", ("time",))
    v.units = "seconds since 1970-01-01"
    v.calendar = "proleptic_gregorian"
    v[:] = [vt[0], vt[2]]
    v = nc.createVariable("step", "f8", ("step",))
    v.units = "hours"
    v[:] = [0.0, (vt[1] - vt[0]) / 3600.0]
    v = nc.createVariable("valid_time", "i8", ("time", "step"))
    v.units = "seconds since 1970-01-01"
    v[:] = [[vt[0], vt[1]], [vt[2], vt[3]]]
    v = nc.createVariable("isobaricInhPa", "f8", ("isobaricInhPa",))
    v.units = "hPa"
    v[:] = src["pressure_level"][:]
    nc.createVariable("latitude", "f8", ("latitude",))[:] = src["latitude"][cell_lat]
    nc.createVariable("longitude", "f8", ("longitude",))[:] = src["longitude"][cell_lon]
    for name in ["u", "v", "z", "t"]:
        v = nc.createVariable(name, "f4", ("time", "step", "isobaricInhPa", "latitude", "longitude"))
        v.units = UNITS[name]
        data = np.asarray(src[name][:4][:, :, cell_lat][:, :, :, cell_lon], dtype=np.float32)
        v[:] = data.reshape(2, 2, 37, 2, 2)
    nc.close()
    print("wrote the variants")


if __name__ == "__main__":
    main()
