#!/usr/bin/env python3
"""Download one month of ERA5 pressure-level data for a balloon site from the Copernicus CDS.

Fetches u, v, geopotential and temperature on all 37 pressure levels, at 00/06/12/18 UTC (or
hourly), as NetCDF, on a 2 x 2 grid box (0.25 deg) around the site, ready for
`stratotether wind convert` or `[wind] series = "..."` in a scenario.

Needs a CDS account and `pip install cdsapi` (see the README: the ~/.cdsapirc key and accepting the
ERA5 licence). This script is not run in CI.

Example (the paper's site and month):
    python3 tools/era5_request.py --lat 41.78 --lon 111.9 --year 2019 --month 7 -o era5-2019-07.nc
"""

import argparse
import calendar
import math
import sys

LEVELS_HPA = [
    1, 2, 3, 5, 7, 10, 20, 30, 50, 70, 100, 125, 150, 175, 200, 225, 250, 300, 350, 400, 450, 500,
    550, 600, 650, 700, 750, 775, 800, 825, 850, 875, 900, 925, 950, 975, 1000,
]
GRID_DEG = 0.25


def grid_box(lat, lon):
    """North, west, south, east of the 2 x 2 ERA5 grid cell holding the site."""
    south = math.floor(lat / GRID_DEG) * GRID_DEG
    west = math.floor(lon / GRID_DEG) * GRID_DEG
    return [south + GRID_DEG, west, south, west + GRID_DEG]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--lat", type=float, required=True, help="site latitude, degrees north")
    parser.add_argument("--lon", type=float, required=True, help="site longitude, degrees east")
    parser.add_argument("--year", type=int, required=True)
    parser.add_argument("--month", type=int, required=True)
    parser.add_argument("--hourly", action="store_true", help="all 24 hours instead of 00/06/12/18 UTC")
    parser.add_argument("-o", "--output", required=True, help="output NetCDF file")
    args = parser.parse_args()
    if not (-90 <= args.lat <= 90 and -180 <= args.lon <= 360 and 1 <= args.month <= 12):
        sys.exit("error: latitude, longitude or month out of range")
    try:
        import cdsapi
    except ImportError:
        sys.exit("error: pip install cdsapi (and put your CDS key in ~/.cdsapirc)")

    days = calendar.monthrange(args.year, args.month)[1]
    hours = range(24) if args.hourly else (0, 6, 12, 18)
    request = {
        "product_type": ["reanalysis"],
        "variable": ["u_component_of_wind", "v_component_of_wind", "geopotential", "temperature"],
        "pressure_level": [str(p) for p in LEVELS_HPA],
        "year": [str(args.year)],
        "month": [f"{args.month:02d}"],
        "day": [f"{d:02d}" for d in range(1, days + 1)],
        "time": [f"{h:02d}:00" for h in hours],
        "area": grid_box(args.lat, args.lon),
        "data_format": "netcdf",
        "download_format": "unarchived",
    }
    cdsapi.Client().retrieve("reanalysis-era5-pressure-levels", request, args.output)
    print(f"wrote {args.output}; next: stratotether wind convert {args.output} -o wind.csv "
          f"--lat {args.lat} --lon {args.lon} --ground-altitude-m <site altitude>")


if __name__ == "__main__":
    main()
