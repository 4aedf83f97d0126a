#!/usr/bin/env python3
"""Independent reference values for the ERA5 reader: the site's profiles computed with
netCDF4-python (the Unidata C library underneath), not with stratotether.

For every file given, every valid time and every pressure level it writes one CSV row with u, v,
t and geopotential z bilinearly interpolated to the site, and the geometric altitude the reader
documents (src/io/era5.rs): H = z / g0, h = R H / (R - H), g0 = 9.80665 m/s², R = 6371 km.
Bilinear weights are computed on each axis between the two bracketing grid values, exactly as
the reader does; packed int16 values are unpacked and masked by netCDF4 (scale_factor,
add_offset, _FillValue). Levels underground are kept: the tests drop those at or below the
site's ground as the reader does.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install netCDF4 numpy
    /tmp/venv/bin/python tools/era5_site_reference.py --lat 39.389 --lon -8.288 \
        tests/data/era5/euroc-2022-10-new-cds.nc tests/data/era5/euroc-2023-10-legacy-cds.nc \
        > tests/data/era5/euroc-site-reference.csv
"""

import argparse
import datetime as dt

import netCDF4
import numpy as np

G0 = 9.80665
R = 6_371_000.0


def weights(axis, x):
    """(index, weight) pairs of x between the two bracketing values of axis."""
    axis = np.asarray(axis, dtype=np.float64)
    for i in range(len(axis) - 1):
        a, b = axis[i], axis[i + 1]
        if min(a, b) <= x <= max(a, b) and a != b:
            f = (x - a) / (b - a)
            return [(i, 1.0 - f), (i + 1, f)]
    raise SystemExit(f"site {x} outside the axis {axis.min()}..{axis.max()}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--lat", type=float, required=True)
    p.add_argument("--lon", type=float, required=True)
    p.add_argument("files", nargs="+")
    args = p.parse_args()
    print("# Site profiles computed by tools/era5_site_reference.py with netCDF4-python", netCDF4.__version__,
          "(netCDF C", netCDF4.__netcdf4libversion__ + ")")
    print(f"# site {args.lat} N, {args.lon} E; bilinear; altitude geometric from geopotential (R = 6371 km)")
    print("# Contains modified Copernicus Climate Change Service information.")
    print("file,time,level_hpa,altitude_m,u_m_s,v_m_s,temperature_k")
    for path in args.files:
        d = netCDF4.Dataset(path)
        d.set_auto_maskandscale(True)
        tname = "valid_time" if "valid_time" in d.variables else "time"
        lname = "pressure_level" if "pressure_level" in d.variables else "level"
        times = netCDF4.num2date(d[tname][:], d[tname].units, only_use_cftime_datetimes=False,
                                 only_use_python_datetimes=True)
        levels = np.asarray(d[lname][:], dtype=np.float64)
        lons = np.asarray(d["longitude"][:], dtype=np.float64)
        lon = args.lon + 360.0 if args.lon < 0 and lons.max() > 180 else args.lon
        wi = weights(d["latitude"][:], args.lat)
        wj = weights(lons, lon)
        fields = {}
        for name in ["u", "v", "z", "t"]:
            data = np.ma.filled(d[name][:].astype(np.float64), np.nan)
            fields[name] = sum(a * b * data[:, :, i, j] for i, a in wi for j, b in wj)
        name = path.split("/")[-1]
        for ti, time in enumerate(times):
            stamp = time.replace(tzinfo=dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
            for li, level in enumerate(levels):
                h = fields["z"][ti, li] / G0
                alt = R * h / (R - h)
                print(f"{name},{stamp},{level:g},{alt:.4f},{fields['u'][ti, li]:.6f},"
                      f"{fields['v'][ti, li]:.6f},{fields['t'][ti, li]:.5f}")


if __name__ == "__main__":
    main()
