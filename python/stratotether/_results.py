"""Results that are a report rather than a table: its fields as attributes, the CLI's JSON as a
dict (``.report``), and a table where the job has one (an equilibrium's tether nodes, a run's
motion)."""

from __future__ import annotations

import pandas as pd
import xarray as xr

from ._units import units_of


class Report:
    """A job's report: every field of the CLI's JSON as an attribute (``r.max_tension_kgf``) or an
    item (``r["ksf"]``); ``.report`` is the JSON object itself."""

    def __init__(self, report: dict):
        self.report = report

    def __getattr__(self, name):
        try:
            return self.report[name]
        except KeyError:
            raise AttributeError(name) from None

    def __getitem__(self, name):
        return self.report[name]

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.report))

    def __repr__(self):
        fields = ", ".join(f"{k}={v!r}" for k, v in self.report.items() if not isinstance(v, (list, dict)))
        return f"{type(self).__name__}({fields})"


class Equilibrium(Report):
    """One static equilibrium (``stratotether solve``): ``max_tension_kgf``, ``ksf``,
    ``theta_ground_deg``, ``tether_length_m``, ``middle_altitude_m``, … (``None`` where it cannot
    hold: ``status`` is then ``"failed"`` and ``failure`` says why), and ``.profile``, the tether
    over its nodes from the top balloon to the winch (None when it cannot hold)."""

    def __init__(self, report: dict, nodes):
        super().__init__(report)
        self.profile = None
        if nodes is not None:
            data = {
                name: xr.Variable(("node",), values, {"units": units_of(name)})
                for name, values in nodes.items()
                if name != "arc_length_m"
            }
            self.profile = xr.Dataset(
                data,
                coords={"arc_length_m": ("node", nodes["arc_length_m"], {"units": "m", "long_name": "tether length below the top balloon"})},
                attrs={"scenario": report["scenario"], "wind": report["envelope_level"]},
            )
            self.profile["tension_kgf"] = self.profile["tension_n"] / 9.80665
            self.profile["tension_kgf"].attrs["units"] = "kgf"

    @property
    def held(self) -> bool:
        """Whether the system holds its altitude."""
        return self.report["status"] == "ok"


class Simulation(Report):
    """A run of the tether dynamics (``stratotether simulate``): the report's end state
    (``end``), peaks (``peaks``) and quasi-static references, and ``.motion``, a DataFrame over
    simulated time (the ``--csv`` rows). ``held`` is False when the system cannot hold at the
    start wind (``failure`` says why; there is then no run)."""

    def __init__(self, report, failure, motion_csv: str):
        super().__init__(report or {})
        self.failure = failure
        self.held = report is not None
        import io

        self.motion = pd.read_csv(io.StringIO(motion_csv)).set_index("time_s") if motion_csv.strip() else pd.DataFrame()
