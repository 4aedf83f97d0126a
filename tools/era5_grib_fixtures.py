#!/usr/bin/env python3
"""Small GRIB1 and GRIB2 fixtures written by ecCodes from the real ERA5 NetCDF data, for the
tests of the pure-Rust GRIB reader (src/io/grib.rs).

From tests/data/era5/euroc-2022-10-new-cds.nc it takes the first TIMES valid times, all 37
levels, u v z t on the 2 x 2 grid cell around the EuRoC site (39.5-39.25 N, 8.5-8.25 W), and
writes them with the PyPI `eccodes` wheel (it bundles the ECMWF library):
- euroc-sample.grib1: GRIB edition 1, ECMWF table 128 (u 131, v 132, z 129, t 130), isobaric
  levels in hPa, simple packing at 16 bits like ERA5, the messages in a shuffled order, with a
  relative-humidity (157) message the reader must skip;
- euroc-sample.grib2: the same messages converted to edition 2 by ecCodes (edition = 2);
- euroc-sample-decoded.nc: the values ecCodes decodes from the GRIB1 file, as a new-CDS-layout
  NetCDF-4 file (float64), so that the tests compare the GRIB path with the NetCDF path on the
  very same data.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install eccodes netCDF4 numpy
    /tmp/venv/bin/python tools/era5_grib_fixtures.py tests/data/era5
"""

import random
import sys

import eccodes
import netCDF4
import numpy as np

TIMES = 4
PARAMS = {"u": 131, "v": 132, "z": 129, "t": 130}


def main():
    out = sys.argv[1]
    src = netCDF4.Dataset(f"{out}/euroc-2022-10-new-cds.nc")
    lats = np.asarray(src["latitude"][:], dtype=np.float64)
    lons = np.asarray(src["longitude"][:], dtype=np.float64)
    ilat = [int(np.argmin(abs(lats - x))) for x in (39.5, 39.25)]
    ilon = [int(np.argmin(abs(lons - x))) for x in (-8.5, -8.25)]
    times = netCDF4.num2date(src["valid_time"][:TIMES], src["valid_time"].units,
                             only_use_cftime_datetimes=False, only_use_python_datetimes=True)
    levels = [int(l) for l in src["pressure_level"][:]]
    jobs = [(ti, li, name) for ti in range(TIMES) for li in range(len(levels)) for name in PARAMS]
    jobs.append((0, levels.index(500), "r"))
    random.Random(12).shuffle(jobs)
    decoded = {name: np.full((TIMES, len(levels), 2, 2), np.nan) for name in PARAMS}
    with open(f"{out}/euroc-sample.grib1", "wb") as g1, open(f"{out}/euroc-sample.grib2", "wb") as g2:
        for ti, li, name in jobs:
            h = eccodes.codes_grib_new_from_samples("regular_ll_pl_grib1")
            eccodes.codes_set(h, "centre", 98)
            eccodes.codes_set(h, "table2Version", 128)
            eccodes.codes_set(h, "indicatorOfParameter", PARAMS.get(name, 157))
            eccodes.codes_set(h, "indicatorOfTypeOfLevel", 100)
            eccodes.codes_set(h, "level", levels[li])
            t = times[ti]
            eccodes.codes_set(h, "dataDate", int(t.strftime("%Y%m%d")))
            eccodes.codes_set(h, "dataTime", int(t.strftime("%H%M")))
            eccodes.codes_set(h, "stepRange", "0")
            for key, value in [("Ni", 2), ("Nj", 2),
                               ("latitudeOfFirstGridPointInDegrees", 39.5),
                               ("longitudeOfFirstGridPointInDegrees", -8.5),
                               ("latitudeOfLastGridPointInDegrees", 39.25),
                               ("longitudeOfLastGridPointInDegrees", -8.25),
                               ("iDirectionIncrementInDegrees", 0.25),
                               ("jDirectionIncrementInDegrees", 0.25)]:
                eccodes.codes_set(h, key, value)
            eccodes.codes_set(h, "bitsPerValue", 16)
            var = "t" if name == "r" else name
            field = np.asarray(src[var][ti, li][np.ix_(ilat, ilon)], dtype=np.float64)
            if name == "r":
                field = field * 0.0 + 50.0
            eccodes.codes_set_values(h, field.ravel())
            eccodes.codes_write(h, g1)
            values = eccodes.codes_get_values(h)
            if name in PARAMS:
                decoded[name][ti, li] = values.reshape(2, 2)
            h2 = eccodes.codes_clone(h)
            eccodes.codes_set(h2, "edition", 2)
            values2 = eccodes.codes_get_values(h2)
            assert np.array_equal(values, values2), "GRIB2 conversion changed the decoded values"
            eccodes.codes_write(h2, g2)
            eccodes.codes_release(h)
            eccodes.codes_release(h2)
    nc = netCDF4.Dataset(f"{out}/euroc-sample-decoded.nc", "w", format="NETCDF4")
    nc.history = f"tools/era5_grib_fixtures.py: values decoded by ecCodes {eccodes.codes_get_api_version()} from euroc-sample.grib1"
    nc.createDimension("valid_time", TIMES)
    nc.createDimension("pressure_level", len(levels))
    nc.createDimension("latitude", 2)
    nc.createDimension("longitude", 2)
    v = nc.createVariable("valid_time", "i8", ("valid_time",))
    v.units = "seconds since 1970-01-01"
    v[:] = src["valid_time"][:TIMES]
    v = nc.createVariable("pressure_level", "f8", ("pressure_level",))
    v.units = "hPa"
    v[:] = levels
    v = nc.createVariable("latitude", "f8", ("latitude",))
    v[:] = lats[ilat]
    v = nc.createVariable("longitude", "f8", ("longitude",))
    v[:] = lons[ilon]
    units = {"u": "m s**-1", "v": "m s**-1", "z": "m**2 s**-2", "t": "K"}
    for name in PARAMS:
        v = nc.createVariable(name, "f8", ("valid_time", "pressure_level", "latitude", "longitude"))
        v.units = units[name]
        v[:] = decoded[name]
    nc.close()
    print(f"wrote {len(jobs)} messages per edition with ecCodes {eccodes.codes_get_api_version()}")


if __name__ == "__main__":
    main()
