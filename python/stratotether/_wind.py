"""Wind series as xarray Datasets, both ways.

``read_wind`` reads a file with the command line's own reader and returns a Dataset over
(time, level): ``altitude_m``, ``u_m_s``, ``v_m_s``, ``temperature_k``, ``pressure_pa``, NaN
where a profile has fewer levels. Any ``wind=`` argument takes such a Dataset back, or a
Dataset of ERA5 pressure levels as xarray opens a CDS file (``u``, ``v``, ``t``, ``z`` over time,
pressure level, latitude, longitude; the ARCO-ERA5 long names too), which is read at the
scenario's site by the file reader's own interpolation.
"""

from __future__ import annotations

import os

import numpy as np
import xarray as xr

from . import _core
from ._errors import WindFileError
from ._units import units_of

_VARIABLES = ("altitude_m", "u_m_s", "v_m_s", "temperature_k", "pressure_pa")
_LONG_NAMES = {
    "altitude_m": "geometric altitude above mean sea level",
    "u_m_s": "eastward wind",
    "v_m_s": "northward wind",
    "temperature_k": "air temperature",
    "pressure_pa": "air pressure",
}
# ERA5 names: the CDS short names, then the ARCO-ERA5 (Zarr) long names.
_ERA5 = {
    "u": ("u", "u_component_of_wind"),
    "v": ("v", "v_component_of_wind"),
    "t": ("t", "temperature"),
    "z": ("z", "geopotential"),
}
_DIMS = {
    "time": ("valid_time", "time"),
    "level": ("pressure_level", "level", "isobaricInhPa"),
    "latitude": ("latitude", "lat"),
    "longitude": ("longitude", "lon"),
}


def contiguous(values, dtype=np.float64):
    """``values`` as a C-contiguous, aligned array of ``dtype`` (``None`` stays ``None``): what the
    engine reads without copying. Arrays received over a network (a Dask worker's) may be
    unaligned, so ``np.ascontiguousarray`` alone is not enough."""
    if values is None:
        return None
    return np.require(values, dtype=dtype, requirements=["C_CONTIGUOUS", "ALIGNED"])


def _dataset(wind: "_core.Wind") -> xr.Dataset:
    arrays = wind.arrays()
    time = arrays["time"].astype("datetime64[ns]")
    data = {}
    for name in _VARIABLES:
        values = arrays[name]
        if values is None:
            continue
        data[name] = xr.Variable(("time", "level"), values, {"units": units_of(name), "long_name": _LONG_NAMES[name]})
    notices = wind.notices
    attrs = {"source": arrays["name"], "notices": "; ".join(notices)}
    return xr.Dataset(data, coords={"time": ("time", time)}, attrs=attrs)


def read_wind(
    path,
    lat=None,
    lon=None,
    ground_altitude_m=0.0,
    member=None,
    nearest=False,
    altitude_from_pressure=False,
) -> xr.Dataset:
    """The wind series in ``path`` (series CSV, ERA5 NetCDF or GRIB, recognised by content) as a
    Dataset over (time, level). A gridded file is read at ``lat``, ``lon`` (degrees) keeping the
    levels above ``ground_altitude_m``, interpolated bilinearly unless ``nearest``; ``member`` picks
    an ensemble member. The same reader, checks and notices as ``stratotether replay --wind``."""
    wind = _core.read_wind(
        os.fspath(path),
        latitude=lat,
        longitude=lon,
        ground_altitude_m=float(ground_altitude_m),
        member=member,
        nearest=nearest,
        altitude_from_pressure=altitude_from_pressure,
    )
    return _dataset(wind)


def _first(ds, names, what):
    for name in names:
        if name in ds.variables or name in ds.dims:
            return name
    raise WindFileError(f"xarray.Dataset: no {what} (looked for {', '.join(names)})")


def _from_profiles(ds: xr.Dataset, name: str) -> "_core.Wind":
    missing = [v for v in ("altitude_m", "u_m_s", "v_m_s") if v not in ds]
    if missing:
        raise WindFileError(f"{name}: missing variable(s) {', '.join(missing)}")
    level = [d for d in ds["u_m_s"].dims if d != "time"]
    if "time" not in ds["u_m_s"].dims or len(level) != 1:
        raise WindFileError(f"{name}: u_m_s must be over (time, one altitude or level dimension), not {ds['u_m_s'].dims}")
    grid = ds.transpose("time", level[0], ...)

    def field(var):
        if var not in grid:
            return None
        return contiguous(grid[var].broadcast_like(grid["u_m_s"]).values)

    notices = [n for n in ds.attrs.get("notices", "").split("; ") if n]
    return _core.wind_from_profiles(
        name,
        contiguous(grid["time"].values.astype("datetime64[ns]").astype(np.int64), np.int64),
        field("altitude_m"),
        field("u_m_s"),
        field("v_m_s"),
        field("temperature_k"),
        field("pressure_pa"),
        notices,
    )


def era5_fields(ds: xr.Dataset, name: str, member=None):
    """ERA5 pressure levels of ``ds`` ready to read: the Dataset with one ensemble member picked
    and ERA5T folded in, the variables found (``u``, ``v``, ``t``, ``z`` → their names here, ``t``
    and ``z`` ``None`` when absent) and the dimensions (``time``, ``level``, ``latitude``,
    ``longitude`` → their names here)."""
    names = {short: _first(ds, long, f"`{short}`") if short in "uv" else next((n for n in long if n in ds), None) for short, long in _ERA5.items()}
    dims = {key: _first(ds, options, f"{key} dimension") for key, options in _DIMS.items()}
    if "number" in ds[names["u"]].dims:
        members = ds["number"].values.tolist()
        if member is None and len(members) > 1:
            raise WindFileError(f"{name}: the Dataset holds ensemble members {members}: pass member=N")
        ds = ds.sel(number=member if member is not None else members[0])
    elif member is not None:
        raise WindFileError(f"{name}: member={member}, but the Dataset holds no ensemble members (no `number` dimension)")
    if "expver" in ds.dims:
        # Final ERA5 (expver 1) first, then ERA5T (5), as the file reader combines them.
        order = sorted(ds["expver"].values.tolist(), key=lambda e: 0 if str(e).lstrip("0") == "1" else 1)
        parts = [ds.sel(expver=e) for e in order]
        ds = parts[0]
        for part in parts[1:]:
            ds = ds.combine_first(part)
    return ds, names, dims


def _from_era5(ds: xr.Dataset, name: str, site, member, nearest, altitude_from_pressure) -> "_core.Wind":
    if site is None:
        raise WindFileError(f"{name}: ERA5 fields are read at a site: the scenario needs [site] latitude_deg and longitude_deg")
    ds, names, dims = era5_fields(ds, name, member)
    order = (dims["time"], dims["level"], dims["latitude"], dims["longitude"])

    def field(short):
        var = names[short]
        if var is None:
            return None
        return contiguous(ds[var].transpose(*order).values)

    latitude, longitude, ground_m = site
    return _core.wind_from_era5_grid(
        name,
        contiguous(ds[dims["time"]].values.astype("datetime64[ns]").astype(np.int64), np.int64),
        contiguous(ds[dims["level"]].values),
        contiguous(ds[dims["latitude"]].values),
        contiguous(ds[dims["longitude"]].values),
        field("u"),
        field("v"),
        field("t"),
        field("z"),
        float(latitude),
        float(longitude),
        float(ground_m),
        nearest=nearest,
        altitude_from_pressure=altitude_from_pressure,
    )


def as_wind(wind, site=None, member=None, nearest=False, altitude_from_pressure=False):
    """What a ``wind=`` argument becomes: ``None`` (the scenario's series), a path, or an engine
    series built from a Dataset (``read_wind``'s layout, or ERA5 fields read at ``site`` =
    (latitude, longitude, ground altitude))."""
    if wind is None or isinstance(wind, _core.Wind):
        return wind
    if isinstance(wind, (str, os.PathLike)):
        return os.fspath(wind)
    if isinstance(wind, xr.DataArray):
        wind = wind.to_dataset()
    if not isinstance(wind, xr.Dataset):
        raise TypeError(f"wind= takes None, a path or an xarray.Dataset, not {type(wind).__name__}")
    name = str(wind.attrs.get("source", "xarray.Dataset"))
    if "u_m_s" in wind:
        return _from_profiles(wind, name)
    return _from_era5(wind, name, site, member, nearest, altitude_from_pressure)
