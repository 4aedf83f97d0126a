"""The 40-year hourly SYNTHETIC series of tools/time-climatology-40y.sh as a Zarr v3 store (one grid
point, 744 hours a chunk), for the Zarr reading benchmark (STRATOTETHER_ZARR_40Y). Not run in CI.

Usage: cd WORK (holding wind-40y-synthetic.csv) && /tmp/clim-venv/bin/python TOOLS/climatology_40y_zarr.py
"""
import os
import sys, numpy as np, pandas as pd, xarray as xr
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from climatology_zarr_fixtures import us1976_pressure_pa, time_chunked, G0, R_EARTH
df = pd.read_csv("wind-40y-synthetic.csv", comment="#", usecols=["time", "altitude_m", "u_m_s", "v_m_s"])
alts = np.sort(df["altitude_m"].unique()); nl = len(alts)
times = pd.DatetimeIndex(pd.to_datetime(df["time"].iloc[::nl])).tz_localize(None)
shape = (len(times), nl, 1, 1)
u = df["u_m_s"].to_numpy().reshape(shape); v = df["v_m_s"].to_numpy().reshape(shape)
z = np.broadcast_to((G0 * R_EARTH * alts / (R_EARTH + alts))[None, :, None, None], shape).copy()
dims = ("time", "level", "latitude", "longitude")
ds = xr.Dataset({"u_component_of_wind": (dims, u), "v_component_of_wind": (dims, v), "geopotential": (dims, z)},
    coords={"time": times, "level": ("level", [us1976_pressure_pa(h) / 100 for h in alts], {"units": "millibars"}),
            "latitude": [41.78], "longitude": [111.9]}, attrs={"synthetic": "SYNTHETIC 40-year hourly series"})
ds.to_zarr("wind-40y-synthetic.zarr", zarr_format=3, encoding=time_chunked(ds, 744), consolidated=False)
print(ds)
