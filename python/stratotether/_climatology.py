"""The launch and operability climatology (``stratotether climatology``) from Python, in-process or
mapped over a ``dask.distributed`` cluster.

The work is the engine's: its plan (``_core.ClimatologyPlan``, the command line's settings and
checks), its units (one site × one calendar year, in its fixed order), its evaluation of a unit's
profiles (the quasi-static or dynamic launch screen and the fresh-fill hold check) into a part —
the rows a part file holds — and its merge of a site's parts into the site's aggregate rows. This
module only decides where each unit's profiles come from and where it runs:

- an ``xarray.Dataset`` of ERA5 pressure levels (ARCO-ERA5 or CDS short names; lazily opened from
  Zarr or NetCDF, dask-chunked or not): each unit receives the year's slice of the grid points
  around its site and reads it there with the file readers' interpolation;
- a Dataset in ``read_wind``'s layout (``u_m_s`` over time × level): one site, the scenario's;
- paths, as ``--wind`` takes them (one Zarr store, ERA5 NetCDF/GRIB files, CSV series): opened by
  the engine's climatology source, once on the caller and once per worker process.

The units are cut into tasks of about ``profiles_per_task`` profiles: from a Dataset, a block of one
year's whole time chunks at a group of neighbouring sites whose grid points are read once for all
of them (the merge sorts a site's rows by time, so any cut gives the same aggregate); from paths, a
unit. With a client, every task reads its own block on a worker (the reads are not tasks of their
own, so a task goes to whichever worker is free), every site's merge is a task over its parts, and
only the sites' aggregate rows come back. Without, the tasks run here one after another, each on
all cores (or ``threads``).
"""

from __future__ import annotations

import os
import uuid

import numpy as np
import pandas as pd
import xarray as xr

from . import _core
from ._errors import OptionError, WindFileError
from ._scenario import Scenario
from ._units import units_of
from ._wind import contiguous, era5_fields

# The settings ``stratotether climatology`` takes, with its defaults.
_SETTINGS = {
    "window_h": 6.0,
    "percentiles": (5.0, 50.0, 95.0),
    "dynamic": False,
    "step_m": 500.0,
    "design_ksf": None,
    "safe_factor": 1.0,
    "marginal_factor": 1.2,
    "payout_rate_m_s": None,
    "max_segment_m": 1000.0,
    "nearest": False,
    "altitude_from_pressure": False,
    "member": None,
}

_LONG_NAMES = {
    "profiles": "profiles in the bucket (all years)",
    "safe_launch_fraction": "fraction of the bucket's profiles classed safe",
    "marginal_launch_fraction": "fraction of the bucket's profiles classed marginal",
    "dangerous_launch_fraction": "fraction of the bucket's profiles classed dangerous",
    "hold_fraction": "fraction of the bucket's profiles held at the target (fresh fill)",
    "days_with_window": "mean days of the month (over its years) on which a safe window of window_h starts",
    "longest_window_h": "longest safe window starting in the month, any year",
    "years": "years with profiles in the month",
}

# Each process's plans and opened sources, so that a worker builds them once, not once a unit.
_PLANS: dict = {}
_SOURCES: dict = {}


class _Job:
    """What every task needs to rebuild the plan: the scenario (pickled by its TOML text) and
    the settings. Its plan is built once per process."""

    def __init__(self, scenario: Scenario, settings: dict):
        self.scenario = scenario
        self.settings = settings

    def __reduce__(self):
        return (_Job, (self.scenario, self.settings))

    def key(self):
        return (self.scenario.toml, self.scenario.path, tuple(sorted((k, repr(v)) for k, v in self.settings.items())))

    def plan(self) -> "_core.ClimatologyPlan":
        key = self.key()
        if key not in _PLANS:
            settings = dict(self.settings, percentiles=[float(p) for p in self.settings["percentiles"]])
            _PLANS[key] = _core.ClimatologyPlan(self.scenario._core, **settings)
        return _PLANS[key]


def _settings(given: dict) -> dict:
    unknown = sorted(set(given) - set(_SETTINGS))
    if unknown:
        raise TypeError(f"climatology() got unknown setting(s) {', '.join(unknown)}; it takes {', '.join(_SETTINGS)}")
    return {**_SETTINGS, **given}


# ----------------------------------------------------------------------------------------------
# The tasks (module-level functions, so that Dask pickles them by reference).


class _Arrays:
    """A task's field arrays, read by the task itself: dask arrays computed there (on the worker,
    with the synchronous scheduler), numpy arrays as they are. Hidden from ``dask.delayed`` (which
    would make every chunk's read a task of its own): a task with no dependencies goes to whichever
    worker is free, is not pinned to the worker that happened to read its chunks, and nothing is
    moved between workers but its part."""

    __slots__ = ("arrays",)

    def __init__(self, arrays):
        self.arrays = list(arrays)

    def __reduce__(self):
        return (_Arrays, (self.arrays,))

    def load(self):
        import dask

        out = list(self.arrays)
        lazy = [k for k, a in enumerate(out) if dask.is_dask_collection(a)]
        for k, value in zip(lazy, dask.compute(*(out[k] for k in lazy), scheduler="synchronous")):
            out[k] = value
        return [None if a is None else np.asarray(a) for a in out]


def _block_from_grid(job, sites, windows, year, inputs, threads, name, times_ns, levels, lats, lons, fields):
    """One task: the profiles of ``times_ns`` (one year's, or a block of them) at each of ``sites``
    from ERA5 fields read once over the grid points of all their windows; each site is read at its
    own ``windows`` (latitude, longitude slices into those points). A part per site, in order
    (an empty part where there is no time)."""
    plan = job.plan()
    nearest, from_pressure, _ = plan.reading
    f64 = contiguous
    u, v, t, z = fields.load()  # once for all the sites
    parts = []
    for site, (lat_w, lon_w) in zip(sites, windows):
        wind = None
        if len(times_ns):
            cut = [None if a is None else f64(a[:, :, lat_w, lon_w]) for a in (u, v, t, z)]
            wind = _core.wind_from_era5_grid(
                name, f64(times_ns, np.int64), f64(levels), f64(lats[lat_w]), f64(lons[lon_w]), *cut,
                float(site[1]), float(site[2]), float(site[3]), nearest=nearest, altitude_from_pressure=from_pressure,
            )
        parts.append(plan.evaluate(site, wind, year, inputs, threads=threads))
    return tuple(parts)


def _block_from_profiles(job, site, year, inputs, threads, name, times_ns, fields):
    """One task: the profiles over (time, level) in ``read_wind``'s layout (a year's, or a block of
    them); a 1-tuple of its part."""
    wind = None
    if len(times_ns):
        altitude, u, v, t, p = fields.load()
        f64 = contiguous
        wind = _core.wind_from_profiles(name, f64(times_ns, np.int64), f64(altitude), f64(u), f64(v), f64(t), f64(p))
    return (job.plan().evaluate(site, wind, year, inputs, threads=threads),)


class _SourceSpec:
    """How to open a path source again in another process: the paths and the site selection."""

    def __init__(self, paths, region, sites):
        self.paths, self.region, self.sites = list(paths), region, sites

    def __reduce__(self):
        return (_SourceSpec, (self.paths, self.region, self.sites))

    def open(self, job: _Job) -> "_core.ClimatologySource":
        key = (job.key(), tuple(self.paths), self.region, None if self.sites is None else tuple(self.sites))
        if key not in _SOURCES:
            _SOURCES[key] = _core.ClimatologySource(self.paths, job.plan(), region=self.region, sites=self.sites)
        return _SOURCES[key]


def _unit_from_source(job, spec, site_index, year, threads):
    """One task: a unit read by the engine's climatology source (the source opened once per
    process); a 1-tuple of its part."""
    return (job.plan().evaluate_source(spec.open(job), site_index, year, threads=threads),)


def _merge_site(job, *parts):
    """A site's aggregate rows from its units' parts (the aggregate file's columns)."""
    return job.plan().merge(list(parts))


# ----------------------------------------------------------------------------------------------
# Sites and the units' inputs.


def _region_text(region):
    if isinstance(region, str):
        return region
    try:
        (lat0, lat1), (lon0, lon1) = region
    except (TypeError, ValueError):
        raise OptionError(f"region={region!r}: 'LAT0:LAT1,LON0:LON1' or ((lat0, lat1), (lon0, lon1)) in degrees") from None
    return f"{float(lat0)}:{float(lat1)},{float(lon0)}:{float(lon1)}"


def _site_list(sites, ground_m):
    """``sites=`` as (name, latitude, longitude, ground) tuples: a sites CSV path, a DataFrame with
    the file's columns, or an iterable of tuples / dicts."""
    if sites is None:
        return None
    if isinstance(sites, (str, os.PathLike)):
        return [tuple(s) for s in _core.climatology_read_sites(os.fspath(sites), float(ground_m))]
    if isinstance(sites, pd.DataFrame):
        sites = sites.to_dict("records")
    out = []
    for s in sites:
        if isinstance(s, dict):
            g = s.get("ground_altitude_m")
            s = (s["name"], s["latitude_deg"], s["longitude_deg"], ground_m if g is None or pd.isna(g) else g)
        elif len(s) == 3:
            s = (*s, ground_m)
        name, lat, lon, g = s
        out.append((str(name), float(lat), float(lon), float(g)))
    names = [s[0] for s in out]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated or not out:
        raise OptionError(f"sites=: {'site ' + repeated[0] + ' is given twice' if repeated else 'no sites'}")
    return out


def _sites(plan, region, sites, lats=None, lons=None, name="xarray.Dataset"):
    if region is not None and sites is not None:
        raise OptionError("region=, sites=: give one of them")
    if region is not None:
        if lats is None:
            raise OptionError(f"region=: {name} is one site's profiles, not a grid")
        return [tuple(s) for s in _core.climatology_region_sites(list(lats), list(lons), _region_text(region), plan.ground_altitude_m, name)]
    listed = _site_list(sites, plan.ground_altitude_m)
    if listed is not None:
        return listed
    if plan.scenario_site is None:
        raise OptionError(f"{plan.scenario_name}: the scenario has no site.latitude_deg and site.longitude_deg: pass sites= or region=")
    return [tuple(plan.scenario_site)]


def _years_of(times_ns):
    return times_ns.astype("datetime64[ns]").astype("datetime64[Y]").astype(np.int64) + 1970


def _window(axis, value, wraps):
    """Indices of ``axis`` around ``value`` covering its interpolation cell: the nearest point ± 2
    (the whole axis where a longitude window would run off an end, so that a cell across the
    0°/360° seam is kept)."""
    axis = np.asarray(axis, dtype=np.float64)
    distance = np.abs((axis - value + 180.0) % 360.0 - 180.0) if wraps else np.abs(axis - value)
    k = int(np.argmin(distance))
    lo, hi = k - 2, k + 3
    if wraps and (lo < 0 or hi > len(axis)):
        return slice(0, len(axis))
    return slice(max(lo, 0), min(hi, len(axis)))


# How many profiles a task evaluates by default: without a client, a site's year of hourly
# profiles (each task runs on all cores); on a cluster, about an eighth of a worker's share of the
# whole input (enough tasks per worker that the last one to finish leaves the others idle for
# little), at least 128 (a task costs the scheduler about a millisecond; 128 quasi-static profiles
# take about 0.2 s) and at most 8,192 (a task's part and its slice of the fields stay small).
_IN_PROCESS_PROFILES = 8784
_TASKS_PER_WORKER = 8
_TASK_PROFILES_RANGE = (128, 8192)


def _task_profiles(profiles_per_task, client, profiles):
    """The profiles a task aims at (``profiles_per_task``, or the default above)."""
    if profiles_per_task is not None:
        if isinstance(profiles_per_task, bool) or not isinstance(profiles_per_task, (int, np.integer)) or profiles_per_task < 1:
            raise OptionError(f"profiles_per_task={profiles_per_task!r}: a whole number of profiles, at least 1")
        return int(profiles_per_task)
    if client is None:
        return _IN_PROCESS_PROFILES
    workers = max(1, len(client.scheduler_info(n_workers=-1)["workers"]))
    low, high = _TASK_PROFILES_RANGE
    return int(min(high, max(low, -(-profiles // (_TASKS_PER_WORKER * workers)))))


def _time_chunk(array):
    """The length of ``array``'s chunks along its first (time) axis when they are regular (all but
    the last equal), else 1: blocks of whole chunks read every chunk once."""
    chunks = getattr(array, "chunks", None)
    if not chunks or not chunks[0]:
        return 1
    first = chunks[0]
    return int(first[0]) if all(c == first[0] for c in first[:-1]) else 1


def _blocks(span, block):
    """``span`` (a year's slice of the time axis) cut at the multiples of ``block`` (so that blocks of
    whole chunks start on a chunk): the slices, one empty slice for an empty year."""
    if span.stop <= span.start:
        return [span]
    cuts = [span.start, *range((span.start // block + 1) * block, span.stop, block), span.stop]
    return [slice(a, b) for a, b in zip(cuts, cuts[1:])]


def _groups(windows, most):
    """The sites read together: consecutive sites (at most ``most``) as long as the grid points
    around all of them are no more than their windows' points together (so one read of the
    union never reads more than a read per site). Each group: (site indices, latitude slice,
    longitude slice of the union, each site's windows into the union)."""
    def box(members):
        lat = slice(min(windows[k][0].start for k in members), max(windows[k][0].stop for k in members))
        lon = slice(min(windows[k][1].start for k in members), max(windows[k][1].stop for k in members))
        return lat, lon

    def points(lat, lon):
        return (lat.stop - lat.start) * (lon.stop - lon.start)

    groups, current = [], []
    for k in range(len(windows)):
        trial = current + [k]
        if current and (len(trial) > most or points(*box(trial)) > sum(points(*windows[j]) for j in trial)):
            groups.append(current)
            trial = [k]
        current = trial
    groups.append(current)
    out = []
    for members in groups:
        lat, lon = box(members)
        shifted = [(slice(windows[k][0].start - lat.start, windows[k][0].stop - lat.start),
                    slice(windows[k][1].start - lon.start, windows[k][1].stop - lon.start)) for k in members]
        out.append((members, lat, lon, shifted))
    return out


def _year_spans(years, first, last):
    """Each year's slice of the (sorted) time axis, empty for a year without times."""
    spans = {}
    for year in range(first, last + 1):
        index = np.nonzero(years == year)[0]
        spans[year] = slice(int(index[0]), int(index[-1]) + 1) if len(index) else slice(0, 0)
    return spans


def _grid_tasks(ds, plan, job, region, sites, threads, inputs, task_profiles):
    """The tasks over ERA5 fields: (sites, units, [(site indices, function, arguments)]). A task
    is one year's block of times at a group of sites whose grid points are read together, about
    ``task_profiles(all the profiles)`` profiles."""
    name = str(ds.attrs.get("source", inputs))
    _, _, member = plan.reading
    ds, names, dims = era5_fields(ds, name, member)
    lats, lons = ds[dims["latitude"]].values, ds[dims["longitude"]].values
    site_list = _sites(plan, region, sites, lats, lons, name)
    times = ds[dims["time"]].values.astype("datetime64[ns]").astype(np.int64)
    levels = ds[dims["level"]].values
    years = _years_of(times)
    order = (dims["time"], dims["level"], dims["latitude"], dims["longitude"])
    fields = {short: None if var is None else ds[var].transpose(*order) for short, var in names.items()}
    units = _core.climatology_units(len(site_list), int(years.min()), int(years.max()))
    spans = _year_spans(years, int(years.min()), int(years.max()))
    wrap = (lons > 180.0).any()
    windows = [(_window(lats, s[1], False), _window(lons, s[2] % 360.0 if wrap else s[2], True)) for s in site_list]
    chunk = _time_chunk(fields["u"].data)
    target = task_profiles(len(times) * len(site_list))
    tasks = []
    for members, lat_w, lon_w, shifted in _groups(windows, max(1, target // chunk)):
        block = max(1, target // (len(members) * chunk)) * chunk
        group = [site_list[k] for k in members]
        for year in sorted({y for s, y in units if s in members}):
            for span in _blocks(spans[year], block):
                cut = {dims["time"]: span, dims["latitude"]: lat_w, dims["longitude"]: lon_w}
                arrays = _Arrays(None if f is None else f.isel(cut).data for f in (fields["u"], fields["v"], fields["t"], fields["z"]))
                args = (job, group, shifted, year, inputs, threads, name, times[span], levels, lats[lat_w], lons[lon_w], arrays)
                tasks.append((members, _block_from_grid, args))
    return site_list, len(units), tasks


def _profile_tasks(ds, plan, job, region, sites, threads, inputs, task_profiles):
    """The tasks over a Dataset in ``read_wind``'s layout (one site): one year's block of about
    ``task_profiles(all the profiles)`` profiles each."""
    name = str(ds.attrs.get("source", inputs))
    site_list = _sites(plan, region, sites, name=name)
    if len(site_list) != 1:
        raise OptionError(f"{name}: one site's profiles, but {len(site_list)} sites given")
    level = [d for d in ds["u_m_s"].dims if d != "time"]
    if "time" not in ds["u_m_s"].dims or len(level) != 1:
        raise WindFileError(f"{name}: u_m_s must be over (time, one level dimension), not {ds['u_m_s'].dims}")
    grid = ds.transpose("time", level[0], ...)
    times = grid["time"].values.astype("datetime64[ns]").astype(np.int64)
    years = _years_of(times)
    units = _core.climatology_units(1, int(years.min()), int(years.max()))
    spans = _year_spans(years, int(years.min()), int(years.max()))
    chunk = _time_chunk(grid["u_m_s"].data)
    target = task_profiles(len(times))
    block = max(1, target // chunk) * chunk
    tasks = []
    for _, year in units:
        for span in _blocks(spans[year], block):
            part = grid.isel(time=span)
            arrays = _Arrays(part[v].broadcast_like(part["u_m_s"]).data if v in part else None
                             for v in ("altitude_m", "u_m_s", "v_m_s", "temperature_k", "pressure_pa"))
            args = (job, site_list[0], year, inputs, threads, name, times[span], arrays)
            tasks.append(([0], _block_from_profiles, args))
    return site_list, len(units), tasks


def _source_tasks(paths, plan, job, region, sites, threads):
    """The tasks over paths, read by the engine's source: a unit each."""
    spec = _SourceSpec([os.fspath(p) for p in paths], None if region is None else _region_text(region),
                       _site_list(sites, plan.ground_altitude_m))
    source = spec.open(job)
    site_list = [tuple(s) for s in source.sites]
    first, last = source.years
    units = _core.climatology_units(len(site_list), first, last)
    tasks = [([s], _unit_from_source, (job, spec, s, y, threads)) for s, y in units]
    return site_list, len(units), tasks


# ----------------------------------------------------------------------------------------------
# The job.


def climatology(scenario, wind, client=None, *, region=None, sites=None, threads=None, profiles_per_task=None,
                **settings) -> xr.Dataset:
    """The launch and operability climatology (``stratotether climatology``) as an
    ``xarray.Dataset`` over site × month × hour_utc, with the columns of the command line's
    Parquet aggregate as variables (``profiles``, ``safe_launch_fraction``, …, ``ksf_p5``, …,
    ``days_with_window``, ``longest_window_h``, ``years``; buckets without profiles hold 0 and
    NaN) and its key-value metadata as attributes.

    ``scenario``: a :class:`Scenario` or its path. ``wind``: an ``xarray.Dataset`` of ERA5
    pressure levels (ARCO-ERA5 names ``u_component_of_wind``, … or the short names ``u v t z``;
    lazily opened, dask-chunked or not), a Dataset in :func:`read_wind`'s layout (one site), or
    what ``--wind`` takes: a path or a list of paths (one Zarr store, ERA5 NetCDF/GRIB files, CSV
    series). ``region`` (``"LAT0:LAT1,LON0:LON1"`` or ``((lat0, lat1), (lon0, lon1))``): every grid
    point inside; ``sites``: a sites CSV path, a DataFrame or tuples ``(name, lat, lon[, ground_m])``;
    neither: the scenario's site. ``settings``: ``window_h``, ``percentiles``, ``dynamic``,
    ``step_m``, ``design_ksf``, ``safe_factor``, ``marginal_factor``, ``payout_rate_m_s``,
    ``max_segment_m``, ``nearest``, ``altitude_from_pressure``, ``member`` — the command line's
    flags and defaults.

    ``client``: a ``dask.distributed.Client``: the work is tasks on its workers, on ``threads``
    threads each (default 1: the workers' threads are the parallelism), and a merge task per site;
    ``None``: the tasks run in this process, each on ``threads`` threads (default: all cores),
    Ctrl-C raising KeyboardInterrupt after the current batch of profiles. From a Dataset, a task
    is a block of one year's times (whole chunks of the time axis) at a group of neighbouring
    sites whose grid points are read once for all of them, about ``profiles_per_task`` profiles
    (default: on a cluster about an eighth of a worker's share of the input, 128 … 8,192; in
    this process 8,784, a year of hourly profiles); from paths, a task is a unit (site × year).
    The result does not depend on the client, the number of workers, the chunking or
    ``profiles_per_task``.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.load(scenario)
    job = _Job(scenario, _settings(settings))
    plan = job.plan()
    if client is not None and threads is None:
        threads = 1
    if isinstance(wind, xr.DataArray):
        wind = wind.to_dataset()
    _task_profiles(profiles_per_task, None, 0)  # checked whatever the input
    if isinstance(wind, xr.Dataset):
        inputs = str(wind.encoding.get("source", wind.attrs.get("source", "xarray.Dataset")))
        make = _profile_tasks if "u_m_s" in wind else _grid_tasks
        site_list, units, tasks = make(wind, plan, job, region, sites, threads, inputs,
                                       lambda profiles: _task_profiles(profiles_per_task, client, profiles))
    elif isinstance(wind, (str, os.PathLike)) or (isinstance(wind, (list, tuple)) and wind):
        paths = [wind] if isinstance(wind, (str, os.PathLike)) else list(wind)
        inputs = " ".join(os.fspath(p) for p in paths)
        site_list, units, tasks = _source_tasks(paths, plan, job, region, sites, threads)
    else:
        raise TypeError(f"wind= takes an xarray.Dataset, a path or a list of paths, not {type(wind).__name__}")
    if client is None:
        parts = {}
        for members, function, args in tasks:
            for site_index, part in zip(members, function(*args)):
                parts.setdefault(site_index, []).append(part)
        rows = [_merge_site(job, *parts[s]) for s in sorted(parts)]
    else:
        rows = _on_cluster(client, job, tasks)
    return _dataset(plan, site_list, rows, inputs, units)


def _on_cluster(client, job, tasks):
    """The tasks on ``client``'s cluster, a merge task per site over its parts (each part moves
    once, from its task's worker to its site's merge); the sites' rows."""
    import dask

    run = uuid.uuid4().hex[:12]
    by_site = {}
    for k, (members, function, args) in enumerate(tasks):
        parts = dask.delayed(function, nout=len(members))(*args, dask_key_name=f"climatology-task-{run}-{k}")
        for site_index, part in zip(members, parts):
            by_site.setdefault(site_index, []).append(part)
    merges = [dask.delayed(_merge_site)(job, *by_site[s], dask_key_name=f"climatology-site-{run}-{s}") for s in sorted(by_site)]
    return client.gather(client.compute(merges))


def _dataset(plan, site_list, rows, inputs, units):
    """The sites' aggregate rows as a Dataset over site × month × hour_utc."""
    names = [s[0] for s in site_list]
    columns = list(rows[0]) if rows else []
    table = {k: np.concatenate([np.asarray(r[k]) for r in rows]) for k in columns}
    site_at = {n: k for k, n in enumerate(names)}
    shape = (len(names), 12, 24)
    index = (
        np.array([site_at[s] for s in table.get("site", [])], dtype=np.int64),
        np.asarray(table.get("month", []), dtype=np.int64) - 1,
        np.asarray(table.get("hour_utc", []), dtype=np.int64),
    )
    data = {}
    for name in columns:
        if name in ("site", "latitude_deg", "longitude_deg", "month", "hour_utc"):
            continue
        values = np.asarray(table[name])
        grid = np.zeros(shape, dtype=values.dtype) if values.dtype.kind in "iu" else np.full(shape, np.nan)
        grid[index] = values
        attrs = {"long_name": _LONG_NAMES.get(name, name.replace("_", " "))}
        # A percentile column has its quantity's units: ksf_p5 → ksf, theta_ground_deg_p5 → degree.
        base, _, suffix = name.rpartition("_p")
        unit_text = "day" if name == "days_with_window" else units_of(base if base and suffix[:1].isdigit() else name)
        if unit_text is not None and name not in ("profiles", "years"):
            attrs["units"] = unit_text
        data[name] = xr.Variable(("site", "month", "hour_utc"), grid, attrs)
    metadata = dict(plan.provenance(inputs, [("sites", str(len(names))), ("units", str(units))]))
    attrs = {"title": f"{plan.scenario_name}: launch and operability climatology", **metadata, "columns": ",".join(columns)}
    coords = {
        # Variable-length strings: Zarr v3 specifies them (fixed-length UTF-32 it does not).
        "site": ("site", np.array(names, dtype=object)),
        "month": ("month", np.arange(1, 13, dtype=np.int32)),
        "hour_utc": ("hour_utc", np.arange(24, dtype=np.int32), {"units": "h", "long_name": "hour of day, UTC"}),
        "latitude_deg": ("site", np.array([s[1] for s in site_list]), {"units": "degree_north"}),
        "longitude_deg": ("site", np.array([s[2] for s in site_list]), {"units": "degree_east"}),
        "ground_altitude_m": ("site", np.array([s[3] for s in site_list]), {"units": "m", "long_name": "winch altitude"}),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def climatology_frame(ds: xr.Dataset) -> pd.DataFrame:
    """The rows of the command line's Parquet aggregate from :func:`climatology`'s Dataset: one row
    per site × month × hour with profiles, its columns in the file's order (``.to_parquet(path)``
    writes the same table; the metadata is in ``.attrs``)."""
    frame = ds.drop_vars("ground_altitude_m").to_dataframe().reset_index()
    frame = frame[frame["profiles"] > 0].reset_index(drop=True)
    frame["site"] = frame["site"].astype(object)
    frame = frame[ds.attrs["columns"].split(",")]
    frame.attrs = {k: v for k, v in ds.attrs.items() if k.startswith("stratotether.")}
    return frame
