"""A scenario and the jobs it runs, returning xarray and pandas objects.

Every job calls the engine's plan for it (``stratotether::plan``): the same options, checks,
messages and numbers as the command line, whose ``--format json`` output each result carries
(``.attrs["report"]``). Long calls release the GIL, so threads run in parallel; ``threads=N``
limits a call to N cores (``None``: all); Ctrl-C stops a replay after its current batch.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pandas as pd
import xarray as xr

from . import _core
from ._results import Equilibrium, Report, Simulation
from ._units import units_of
from ._wind import as_wind


def _toml_literal(value) -> str:
    """``value`` as TOML text."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        value = float(value)
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, (str, os.PathLike)):
        return json.dumps(os.fspath(value))
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_literal(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as a TOML value")


def _ns(time):
    """A time (str, datetime, numpy or pandas) as UTC nanoseconds, or None."""
    if time is None:
        return None
    stamp = pd.Timestamp(time)
    if stamp.tzinfo is not None:
        stamp = stamp.tz_convert("UTC").tz_localize(None)
    return int(stamp.value)


def _times(values):
    """RFC 3339 UTC strings as datetime64[ns]."""
    return pd.to_datetime(pd.Series(values), utc=True).dt.tz_localize(None).to_numpy(dtype="datetime64[ns]")


def _variable(name, values, long_names):
    if isinstance(values, np.ndarray):
        data = values
    elif all(v is None or isinstance(v, bool) for v in values) and any(v is not None for v in values):
        data = np.array(values, dtype=bool if None not in values else object)
    else:
        data = np.array(values, dtype=object)
    attrs = {}
    units = units_of(name)
    if units is not None and data.dtype.kind == "f":
        attrs["units"] = units
    if long_names.get(name):
        attrs["long_name"] = long_names[name]
    return xr.Variable(("time",), data, attrs)


def _replay_dataset(report: dict, columns: dict) -> xr.Dataset:
    long_names = _core.replay_fields()
    time = _times(columns.pop("time", []))
    data = {name: _variable(name, values, long_names) for name, values in columns.items()}
    attrs = {
        "title": f"stratotether replay of {report['scenario']}",
        "scenario": report["scenario"],
        "wind": report["wind"],
        "wind_sha256": report["wind_sha256"],
        "notices": "; ".join(report["notices"]),
        "instants": report["instants"],
        "held": report["held"],
        "failed": report["failed"],
        "interrupted": int(report["interrupted"]),
        "solves": report["solves"],
        "report": json.dumps(report),
        "source": f"stratotether {_core.__version__}",
    }
    return xr.Dataset(data, coords={"time": ("time", time, {"long_name": "valid time of the wind profile (UTC)"})}, attrs=attrs)


def _spread_dataset(report: dict) -> xr.Dataset:
    """The ensemble replay's per-instant spread (min / median / max over the members that held)."""
    spread = report["ensemble"]["spread"]
    time = _times([s["time"] for s in spread])
    data = {
        "members": xr.Variable(("time",), np.array([s["members"] for s in spread])),
        "held": xr.Variable(("time",), np.array([s["held"] for s in spread]), {"long_name": "members that held"}),
    }
    for quantity in ("max_tension_kgf", "ksf", "theta_ground_deg", "middle_altitude_m"):
        for stat in ("min", "median", "max"):
            name = f"{quantity}_{stat}"
            values = [np.nan if s[quantity] is None else s[quantity][stat] for s in spread]
            data[name] = xr.Variable(("time",), np.array(values, dtype=float), {"units": units_of(quantity) or "1"})
    attrs = {
        "scenario": report["scenario"],
        "wind": report["wind"],
        "notices": "; ".join(report["notices"]),
        "members": np.array(report["ensemble"]["members"]),
        "report": json.dumps(report),
    }
    return xr.Dataset(data, coords={"time": ("time", time)}, attrs=attrs)


def _frame(rows: list, time_key="time") -> pd.DataFrame:
    frame = pd.DataFrame(rows)
    if time_key in frame:
        frame.index = pd.DatetimeIndex(_times(frame.pop(time_key)), name="time")
    return frame


class Scenario:
    """A validated scenario: a site, a tether, balloons, the wind it flies, the event thresholds.

    Load one with :meth:`load` or :meth:`from_toml`; change keys with :meth:`with_overrides`. A
    scenario pickles by its TOML text and path, so it travels to worker processes.
    """

    def __init__(self, core: "_core.Scenario"):
        self._core = core

    @classmethod
    def load(cls, path) -> "Scenario":
        """Reads and validates the scenario file at ``path``."""
        return cls(_core.Scenario.load(os.fspath(path)))

    @classmethod
    def from_toml(cls, text: str, path=None) -> "Scenario":
        """Validates scenario TOML ``text``; ``path`` names it in messages and anchors its
        relative paths (the envelope and series files)."""
        return cls(_core.Scenario.from_toml(text, None if path is None else os.fspath(path)))

    def with_overrides(self, keys: dict | None = None, /, **kwargs) -> "Scenario":
        """The scenario with keys set: ``{"mission.target_altitude_m": 29000.0}``, or as keyword
        arguments with ``__`` for the dot (``mission__target_altitude_m=29000.0``)."""
        pairs = dict(keys or {})
        pairs.update({k.replace("__", "."): v for k, v in kwargs.items()})
        return Scenario(self._core.with_overrides([(k, _toml_literal(v)) for k, v in pairs.items()]))

    @property
    def toml(self) -> str:
        """The scenario's TOML text."""
        return self._core.toml

    @property
    def path(self) -> str:
        """The file it came from."""
        return os.fspath(self._core.path)

    @property
    def name(self) -> str:
        """Its short name."""
        return self._core.name

    def __reduce__(self):
        return (Scenario.from_toml, (self.toml, self.path))

    def __eq__(self, other):
        return isinstance(other, Scenario) and (self.toml, self.path) == (other.toml, other.path)

    def __hash__(self):
        return hash((self.toml, self.path))

    def __repr__(self):
        return f"Scenario({self.name!r}, path={self.path!r})"

    @property
    def site(self):
        """(latitude °N, longitude °E, ground altitude m) of the winch; the position is ``None``
        when the scenario gives none."""
        return self._core.site

    def _wind(self, wind, member=None, nearest=False, altitude_from_pressure=False):
        latitude, longitude, ground_m = self.site
        site = None if latitude is None or longitude is None else (latitude, longitude, ground_m)
        return as_wind(wind, site=site, member=member, nearest=nearest, altitude_from_pressure=altitude_from_pressure)

    def replay(
        self,
        wind=None,
        leak=True,
        mcap=None,
        csv=None,
        start=None,
        end=None,
        theta_warning_deg=None,
        member=None,
        members=None,
        nearest=False,
        altitude_from_pressure=False,
        threads=None,
    ) -> xr.Dataset:
        """Replays the fixed system through a wind series (``stratotether replay``).

        ``wind``: ``None`` (the scenario's series), a path, or an ``xarray.Dataset``. Returns a
        Dataset over ``time`` with every field of the replay's instants (the CLI's JSON
        ``instants``; the balloons' gas state flattened as ``top_balloon_helium_kg``, …), CF
        ``units`` and ``long_name``; failed instants are NaN with ``status`` ``"failed"`` and their
        ``failure_reason``. The provenance, notices and summary are in ``.attrs`` (``report``: the
        CLI's JSON summary). ``members="all"`` replays every ensemble member and returns the
        per-instant spread instead.
        """
        ensemble = _members(members)
        wind = self._wind(wind, member, nearest, altitude_from_pressure)
        report, columns = _core.replay(
            self._core,
            wind,
            leak=leak,
            mcap=None if mcap is None else os.fspath(mcap),
            csv=None if csv is None else os.fspath(csv),
            start_ns=_ns(start),
            end_ns=_ns(end),
            theta_warning_deg=theta_warning_deg,
            nearest=nearest,
            altitude_from_pressure=altitude_from_pressure,
            member=member,
            members=ensemble,
            threads=threads,
        )
        report = json.loads(report)
        if ensemble:
            return _spread_dataset(report)
        return _replay_dataset(report, columns)

    def launch(
        self,
        wind=None,
        dynamic=False,
        members=None,
        start=None,
        end=None,
        step_m=500.0,
        design_ksf=None,
        safe_factor=1.0,
        marginal_factor=1.2,
        payout_rate_m_s=None,
        max_segment_m=1000.0,
        steady_wind=False,
        payout_schedule=None,
        optimize_payout=False,
        optimize_max_rate_m_s=10.0,
        turbulence=None,
        turbulence_seeds=None,
        turbulence_percentile=None,
        member=None,
        nearest=False,
        altitude_from_pressure=False,
        threads=None,
    ) -> pd.DataFrame:
        """Screens launch windows (``stratotether launch``): every profile's lift-off, classed
        ``safe`` / ``marginal`` / ``dangerous`` against F_break/K_SF_design and the scenario's
        ``[launch]`` wind limits.

        Returns a DataFrame indexed by valid time, one row per profile (``class``,
        ``class_reason``, ``max_tension_kgf``, ``ratio_to_allowable``, …, the CLI's JSON
        ``instants``); ``.attrs["windows"]`` lists the launch windows (runs of safe profiles,
        longest first) and ``.attrs["summary"]`` the rest of the summary. ``dynamic=True`` flies
        every lift-off in time and classes it by its dynamic peak, with the CLI's options:
        ``steady_wind`` (hold each launch profile), ``payout_schedule="8000:3,15000:6,30000:5"``,
        ``optimize_payout`` (each lift-off's schedule of least peak, up to
        ``optimize_max_rate_m_s``; the ``payout_schedule`` column flies it again),
        ``turbulence="moderate"`` (or a probability of exceedance) with ``turbulence_seeds`` and
        ``turbulence_percentile`` (columns ``turbulent_p50_kgf``, ``turbulent_p95_kgf``).
        ``members="all"``: one row per profile with the counts of members in each class and the
        safe fraction.
        """
        ensemble = _members(members)
        report = json.loads(
            _core.launch(
                self._core,
                self._wind(wind, member, nearest, altitude_from_pressure),
                start_ns=_ns(start),
                end_ns=_ns(end),
                nearest=nearest,
                altitude_from_pressure=altitude_from_pressure,
                member=member,
                members=ensemble,
                step_m=step_m,
                design_ksf=design_ksf,
                safe_factor=safe_factor,
                marginal_factor=marginal_factor,
                dynamic=dynamic,
                payout_rate_m_s=payout_rate_m_s,
                max_segment_m=max_segment_m,
                steady_wind=steady_wind,
                payout_schedule=payout_schedule,
                optimize_max_rate_m_s=optimize_max_rate_m_s if optimize_payout else None,
                turbulence=None if turbulence is None else str(turbulence),
                turbulence_seeds=turbulence_seeds,
                turbulence_percentile=turbulence_percentile,
                threads=threads,
            )
        )
        if ensemble:
            frame = _frame(report.pop("profiles"))
            frame.attrs["summary"] = report
            return frame
        frame = _frame(report["instants"])
        summary = report["summary"]
        frame.attrs["windows"] = summary.pop("windows")
        frame.attrs["summary"] = summary
        return frame


    def solve(self, envelope="max", wind=None, time=None, elastic=False, envelope_file=None) -> Equilibrium:
        """One static equilibrium (``stratotether solve``): the winch holds the top balloon at the
        target altitude in an envelope level (``"max"``, ``"p90"`` or a scale factor such as
        ``0.85``), or in a wind profile: ``wind=`` a Dataset at one time (or a path or Dataset
        with ``time=``). A scenario with only a ``[design]`` is designed first."""
        if wind is not None:
            wind = self._wind(wind)
            if isinstance(wind, str):
                wind = _core.read_wind(wind, *self.site[:2], ground_altitude_m=self.site[2])
        report, nodes = _core.solve(
            self._core,
            envelope=str(envelope),
            wind=wind,
            time_ns=_ns(time),
            elastic=elastic,
            envelope_file=None if envelope_file is None else os.fspath(envelope_file),
        )
        return Equilibrium(json.loads(report), nodes)

    def design(self, ksf=None, max_ksf=False, envelope="max", envelope_file=None) -> Report:
        """Sizes the balloons by the constant-K_SF method (``stratotether design``): for the
        scenario's ``design.safety_factor`` or ``ksf=``; ``max_ksf=True`` finds the K_SF whose
        design has θ(h_gnd) at ``design.max_ksf_ground_angle_deg``. ``status`` is ``"ok"`` or
        ``"infeasible"`` (``reason`` says why)."""
        return Report(
            json.loads(
                _core.design(
                    self._core,
                    ksf=ksf,
                    max_ksf=max_ksf,
                    envelope=str(envelope),
                    envelope_file=None if envelope_file is None else os.fspath(envelope_file),
                )
            )
        )

    def sweep(self, param, values=None, stage="design", direction="actual", diameters_mm=(), envelope_file=None) -> pd.DataFrame:
        """A sensitivity sweep (``stratotether sweep``) of ``param`` (``diameter``, ``ksf``,
        ``cn``, ``cbd``, ``cbl``, ``altitude``) over ``values`` (default: the paper's), at the
        design stage (the design re-run) or the flight stage (the fixed system re-solved). One
        row per point; infeasible points carry their reason. ``direction``: ``"actual"`` or a
        constant wind direction in degrees."""
        report = json.loads(
            _core.sweep(
                self._core,
                param,
                values=None if values is None else [float(v) for v in values],
                stage=stage,
                direction=None if direction == "actual" else float(direction),
                diameters_mm=[float(d) for d in diameters_mm],
                envelope_file=None if envelope_file is None else os.fspath(envelope_file),
            )
        )
        frame = pd.DataFrame(report.pop("points"))
        frame.attrs.update(report)
        return frame

    def simulate(
        self,
        envelope="max",
        to_envelope=None,
        wind=None,
        at=None,
        to_at=None,
        change_at_s=10.0,
        change_over_s=60.0,
        gust=None,
        duration_s=600.0,
        segments=100,
        time_step_s=None,
        payout_m=0.0,
        winch_rate_m_s=2.0,
        winch_acceleration_m_s2=0.1,
        every_s=1.0,
        envelope_file=None,
    ) -> Simulation:
        """The tether dynamics in time (``stratotether simulate``): the system released at rest
        from its elastic static solution in ``envelope`` (or the profile of the file ``wind`` at
        ``at``), while the wind changes to ``to_envelope`` (``to_at``) or a 1-cosine ``gust``
        (``"AMPLITUDE_M_S,DURATION_S,BOTTOM_M,TOP_M[,START_S[,FROM_DEG]]"``) passes."""
        report, failure, motion = _core.simulate(
            self._core,
            envelope=str(envelope),
            to_envelope=None if to_envelope is None else str(to_envelope),
            wind=None if wind is None else os.fspath(wind),
            at_ns=_ns(at),
            to_at_ns=_ns(to_at),
            change_at_s=change_at_s,
            change_over_s=change_over_s,
            gust=gust,
            duration_s=duration_s,
            segments=segments,
            time_step_s=time_step_s,
            payout_m=payout_m,
            winch_rate_m_s=winch_rate_m_s,
            winch_acceleration_m_s2=winch_acceleration_m_s2,
            every_s=every_s,
            envelope_file=None if envelope_file is None else os.fspath(envelope_file),
        )
        return Simulation(None if report is None else json.loads(report), failure, motion)


def _members(members):
    if members is None:
        return False
    if members == "all":
        return True
    raise ValueError(f"members={members!r}: only 'all' (every member) or None")
