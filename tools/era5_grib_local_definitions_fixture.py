#!/usr/bin/env python3
"""GRIB1 ensemble fixtures with the ECMWF local definitions that carry the member, written by
ecCodes from its plain `GRIB1` sample, for the tests of the GRIB reader's members (src/io/grib.rs).

A real ERA5 ensemble (EDA) GRIB1 from the CDS carries its member in local definition 36 (MARS
labelling for ERA5), not 1. From tests/data/era5/euroc-ensemble.nc (3 members on the 2 x 2 cell
around the EuRoC site: member 0 real ERA5 data, members 1 and 2 SYNTHETIC u +/- 1 m/s
perturbations, see tools/era5_variant_fixtures.py) it writes, with the PyPI `eccodes` wheel:
- euroc-ensemble-local36.grib1: every message from the `GRIB1` sample with centre 98,
  localDefinitionNumber = 36 (class ea, type an, stream enda) and `number` = the member;
  16-bit simple packing; messages shuffled;
- euroc-ensemble-localdefs.grib1: the same fields, each message with one of the local definitions
  1, 15, 26, 30 and 36 in turn (15 stores the member in two octets, the others in one);
- euroc-local36-no-wind.grib1: z and t only (one time, two levels, member 0): u and v absent;
- euroc-ensemble-local-definitions-eccodes.csv: ecCodes' own reading of the first two files,
  message by message: file, localDefinitionNumber, number, valid time, level, parameter, and the
  value at the first grid point (39.5 N, 8.5 W), so that the Rust reader is checked against it.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install eccodes netCDF4 numpy
    /tmp/venv/bin/python tools/era5_grib_local_definitions_fixture.py tests/data/era5
"""

import csv
import random
import sys

import eccodes
import netCDF4
import numpy as np

PARAMS = {"u": 131, "v": 132, "z": 129, "t": 130}
GRID = [("Ni", 2), ("Nj", 2),
        ("latitudeOfFirstGridPointInDegrees", 39.5), ("longitudeOfFirstGridPointInDegrees", -8.5),
        ("latitudeOfLastGridPointInDegrees", 39.25), ("longitudeOfLastGridPointInDegrees", -8.25),
        ("iDirectionIncrementInDegrees", 0.25), ("jDirectionIncrementInDegrees", 0.25)]
LOCAL_DEFINITIONS = [1, 15, 26, 30, 36]
KEPT_LEVELS_HPA = [1000, 850, 500, 200, 100, 50, 20, 10]


def grib1(field, name, level, when, member, local_definition):
    h = eccodes.codes_grib_new_from_samples("GRIB1")
    eccodes.codes_set(h, "centre", 98)
    eccodes.codes_set(h, "setLocalDefinition", 1)
    eccodes.codes_set(h, "localDefinitionNumber", local_definition)
    eccodes.codes_set(h, "marsClass", "ea")
    eccodes.codes_set(h, "marsType", "an")
    eccodes.codes_set(h, "marsStream", "enda")
    eccodes.codes_set(h, "number", member)
    eccodes.codes_set(h, "table2Version", 128)
    eccodes.codes_set(h, "indicatorOfParameter", PARAMS[name])
    eccodes.codes_set(h, "indicatorOfTypeOfLevel", 100)
    eccodes.codes_set(h, "level", level)
    eccodes.codes_set(h, "dataDate", int(when.strftime("%Y%m%d")))
    eccodes.codes_set(h, "dataTime", int(when.strftime("%H%M")))
    eccodes.codes_set(h, "stepRange", "0")
    eccodes.codes_set(h, "gridType", "regular_ll")
    for key, value in GRID:
        eccodes.codes_set(h, key, value)
    eccodes.codes_set(h, "bitsPerValue", 16)
    eccodes.codes_set_values(h, field.ravel())
    return h


def write(path, jobs, src, times, levels, members, local_definition, rows):
    with open(path, "wb") as out:
        for k, (ti, mi, li, name) in enumerate(jobs):
            field = np.asarray(src[name][ti, mi, li], dtype=np.float64)
            ld = local_definition(k)
            h = grib1(field, name, levels[li], times[ti], members[mi], ld)
            eccodes.codes_write(h, out)
            eccodes.codes_release(h)
    # ecCodes' own reading of what was written, message by message.
    name = path.rsplit("/", 1)[-1]
    with open(path, "rb") as f:
        while (h := eccodes.codes_grib_new_from_file(f)) is not None:
            rows.append([name, eccodes.codes_get(h, "localDefinitionNumber"), eccodes.codes_get(h, "number"),
                         f"{eccodes.codes_get(h, 'validityDate')}T{eccodes.codes_get(h, 'validityTime'):04d}",
                         eccodes.codes_get(h, "level"), eccodes.codes_get(h, "shortName"),
                         repr(float(eccodes.codes_get_values(h)[0]))])
            eccodes.codes_release(h)


def main():
    out = sys.argv[1]
    src = netCDF4.Dataset(f"{out}/euroc-ensemble.nc")
    times = netCDF4.num2date(src["valid_time"][:], src["valid_time"].units,
                             only_use_cftime_datetimes=False, only_use_python_datetimes=True)
    levels = [int(l) for l in src["pressure_level"][:]]
    members = [int(m) for m in src["number"][:]]
    # Two times and eight levels from 1000 to 10 hPa keep the files small (a solve to 30 km still
    # has its profile).
    kept = [levels.index(l) for l in KEPT_LEVELS_HPA]
    jobs = [(ti, mi, li, name) for ti in range(2) for mi in range(len(members)) for li in kept for name in PARAMS]
    random.Random(36).shuffle(jobs)
    rows = []
    write(f"{out}/euroc-ensemble-local36.grib1", jobs, src, times, levels, members, lambda k: 36, rows)
    write(f"{out}/euroc-ensemble-localdefs.grib1", jobs, src, times, levels, members,
          lambda k: LOCAL_DEFINITIONS[k % len(LOCAL_DEFINITIONS)], rows)
    no_wind = [(0, 0, li, name) for li in kept[:2] for name in ("z", "t")]
    write(f"{out}/euroc-local36-no-wind.grib1", no_wind, src, times, levels, members, lambda k: 36, [])
    with open(f"{out}/euroc-ensemble-local-definitions-eccodes.csv", "w", newline="") as f:
        f.write(f"# ecCodes {eccodes.codes_get_api_version()} reading of the GRIB1 local-definition fixtures "
                "(tools/era5_grib_local_definitions_fixture.py): the value at 39.5 N, 8.5 W\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["file", "local_definition", "number", "valid_time", "level_hpa", "short_name", "value"])
        w.writerows(rows)
    print(f"wrote {len(jobs)} messages per file, {len(rows)} rows, ecCodes {eccodes.codes_get_api_version()}")


if __name__ == "__main__":
    main()
