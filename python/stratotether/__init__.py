"""stratotether: tandem ultra-high-altitude tethered balloons from Python.

The Rust engine of the ``stratotether`` command line, with its results as xarray Datasets and
pandas DataFrames::

    import stratotether as st

    t1 = st.Scenario.load("scenarios/t1.toml")
    month = t1.replay()                      # xarray.Dataset over time
    month["max_tension_kgf"].plot()
    screen = t1.launch()                     # pandas.DataFrame, one row per profile
    screen["class"].value_counts()

Every job is the command line's (same checks, messages and numbers); see docs/guide/python.md.
"""

from ._core import __version__
from ._climatology import climatology, climatology_frame
from ._errors import OptionError, OutputError, RunError, ScenarioError, StratotetherError, WindFileError
from ._results import Equilibrium, Report, Simulation
from ._scenario import Scenario
from ._wind import read_wind

__all__ = [
    "Equilibrium",
    "OptionError",
    "OutputError",
    "Report",
    "RunError",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "StratotetherError",
    "WindFileError",
    "__version__",
    "climatology",
    "climatology_frame",
    "read_wind",
]
