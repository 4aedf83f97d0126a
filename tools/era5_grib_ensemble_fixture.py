#!/usr/bin/env python3
"""GRIB1 and GRIB2 ensemble fixtures written by ecCodes, for the tests of the pure-Rust GRIB
reader's ensemble members (src/io/grib.rs).

From tests/data/era5/euroc-ensemble.nc (3 members on the 2 x 2 cell around the EuRoC site: member 0
real ERA5 data, members 1 and 2 SYNTHETIC u +/- 1 m/s perturbations, see
tools/era5_variant_fixtures.py) it writes, with the PyPI `eccodes` wheel (it bundles the ECMWF
library):
- euroc-ensemble.grib1: GRIB edition 1 as ERA5's ensemble (EDA) comes from the CDS: ECMWF local
  definition 1 (marsClass ea, marsType an, stream enda) carrying the member as `number`
  (perturbationNumber, octet 50), numberOfForecastsInEnsemble 3; 16-bit simple packing; the
  messages shuffled;
- euroc-ensemble.grib2: GRIB edition 2 with product template 4.1 (individual ensemble forecast)
  and the same `perturbationNumber`;
- euroc-ensemble-grib-decoded.nc: the values ecCodes decodes from the GRIB1 file (float64), in the
  ensemble NetCDF layout of euroc-ensemble.nc, so that the tests compare the GRIB members with the
  NetCDF path on the very same values.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install eccodes netCDF4 numpy
    /tmp/venv/bin/python tools/era5_grib_ensemble_fixture.py tests/data/era5
"""

import random
import sys

import eccodes
import netCDF4
import numpy as np

PARAMS = {"u": 131, "v": 132, "z": 129, "t": 130}
GRIB2_PARAMS = {"u": (2, 2), "v": (2, 3), "z": (3, 4), "t": (0, 0)}
GRID = [("Ni", 2), ("Nj", 2),
        ("latitudeOfFirstGridPointInDegrees", 39.5), ("longitudeOfFirstGridPointInDegrees", -8.5),
        ("latitudeOfLastGridPointInDegrees", 39.25), ("longitudeOfLastGridPointInDegrees", -8.25),
        ("iDirectionIncrementInDegrees", 0.25), ("jDirectionIncrementInDegrees", 0.25)]


def grib1(field, name, level, when, member, members):
    h = eccodes.codes_grib_new_from_samples("regular_ll_pl_grib1")
    eccodes.codes_set(h, "centre", 98)
    eccodes.codes_set(h, "setLocalDefinition", 1)
    eccodes.codes_set(h, "localDefinitionNumber", 1)
    eccodes.codes_set(h, "marsClass", "ea")
    eccodes.codes_set(h, "marsType", "an")
    eccodes.codes_set(h, "marsStream", "enda")
    eccodes.codes_set(h, "number", member)
    eccodes.codes_set(h, "numberOfForecastsInEnsemble", members)
    eccodes.codes_set(h, "table2Version", 128)
    eccodes.codes_set(h, "indicatorOfParameter", PARAMS[name])
    eccodes.codes_set(h, "indicatorOfTypeOfLevel", 100)
    eccodes.codes_set(h, "level", level)
    eccodes.codes_set(h, "dataDate", int(when.strftime("%Y%m%d")))
    eccodes.codes_set(h, "dataTime", int(when.strftime("%H%M")))
    eccodes.codes_set(h, "stepRange", "0")
    for key, value in GRID:
        eccodes.codes_set(h, key, value)
    eccodes.codes_set(h, "bitsPerValue", 16)
    eccodes.codes_set_values(h, field.ravel())
    return h


def grib2(field, name, level, when, member, members):
    h = eccodes.codes_grib_new_from_samples("regular_ll_pl_grib2")
    eccodes.codes_set(h, "centre", 98)
    eccodes.codes_set(h, "productDefinitionTemplateNumber", 1)
    eccodes.codes_set(h, "typeOfEnsembleForecast", 255)
    eccodes.codes_set(h, "perturbationNumber", member)
    eccodes.codes_set(h, "numberOfForecastsInEnsemble", members)
    eccodes.codes_set(h, "discipline", 0)
    category, number = GRIB2_PARAMS[name]
    eccodes.codes_set(h, "parameterCategory", category)
    eccodes.codes_set(h, "parameterNumber", number)
    eccodes.codes_set(h, "typeOfFirstFixedSurface", 100)
    eccodes.codes_set(h, "scaleFactorOfFirstFixedSurface", 0)
    eccodes.codes_set(h, "scaledValueOfFirstFixedSurface", level * 100)
    eccodes.codes_set(h, "dataDate", int(when.strftime("%Y%m%d")))
    eccodes.codes_set(h, "dataTime", int(when.strftime("%H%M")))
    eccodes.codes_set(h, "forecastTime", 0)
    for key, value in GRID:
        eccodes.codes_set(h, key, value)
    eccodes.codes_set(h, "bitsPerValue", 16)
    eccodes.codes_set_values(h, field.ravel())
    return h


def main():
    out = sys.argv[1]
    src = netCDF4.Dataset(f"{out}/euroc-ensemble.nc")
    times = netCDF4.num2date(src["valid_time"][:], src["valid_time"].units,
                             only_use_cftime_datetimes=False, only_use_python_datetimes=True)
    levels = [int(l) for l in src["pressure_level"][:]]
    members = [int(m) for m in src["number"][:]]
    shape = (len(times), len(members), len(levels), 2, 2)
    decoded = {name: np.full(shape, np.nan) for name in PARAMS}
    jobs = [(ti, mi, li, name) for ti in range(len(times)) for mi in range(len(members))
            for li in range(len(levels)) for name in PARAMS]
    random.Random(7).shuffle(jobs)
    with open(f"{out}/euroc-ensemble.grib1", "wb") as g1, open(f"{out}/euroc-ensemble.grib2", "wb") as g2:
        for ti, mi, li, name in jobs:
            field = np.asarray(src[name][ti, mi, li], dtype=np.float64)
            args = (field, name, levels[li], times[ti], members[mi], len(members))
            h1 = grib1(*args)
            assert eccodes.codes_get(h1, "number") == members[mi]
            eccodes.codes_write(h1, g1)
            values = eccodes.codes_get_values(h1)
            decoded[name][ti, mi, li] = values.reshape(2, 2)
            h2 = grib2(*args)
            assert eccodes.codes_get(h2, "perturbationNumber") == members[mi]
            assert eccodes.codes_get(h2, "paramId") == PARAMS[name], (name, eccodes.codes_get(h2, "paramId"))
            assert np.array_equal(eccodes.codes_get_values(h2), values), "GRIB2 decodes differently"
            eccodes.codes_write(h2, g2)
            eccodes.codes_release(h1)
            eccodes.codes_release(h2)

    nc = netCDF4.Dataset(f"{out}/euroc-ensemble-grib-decoded.nc", "w", format="NETCDF4")
    nc.history = (f"tools/era5_grib_ensemble_fixture.py: values decoded by ecCodes "
                  f"{eccodes.codes_get_api_version()} from euroc-ensemble.grib1 (members 1, 2 SYNTHETIC)")
    for d, n in [("valid_time", len(times)), ("number", len(members)), ("pressure_level", len(levels)),
                 ("latitude", 2), ("longitude", 2)]:
        nc.createDimension(d, n)
    v = nc.createVariable("valid_time", "i8", ("valid_time",))
    v.units = "seconds since 1970-01-01"
    v[:] = src["valid_time"][:]
    nc.createVariable("number", "i8", ("number",))[:] = members
    v = nc.createVariable("pressure_level", "f8", ("pressure_level",))
    v.units = "hPa"
    v[:] = levels
    nc.createVariable("latitude", "f8", ("latitude",))[:] = src["latitude"][:]
    nc.createVariable("longitude", "f8", ("longitude",))[:] = src["longitude"][:]
    for name in PARAMS:
        v = nc.createVariable(name, "f8", ("valid_time", "number", "pressure_level", "latitude", "longitude"))
        v.units = src[name].units
        v[:] = decoded[name]
    nc.close()
    print(f"wrote {len(jobs)} messages per edition with ecCodes {eccodes.codes_get_api_version()}")


if __name__ == "__main__":
    main()
