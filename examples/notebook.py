"""A notebook's worth of stratotether from Python (run: `python examples/notebook.py [DIR]` in
the repository, after `pip install ./python`; with matplotlib it writes DIR/t1-tension.png).

The bundled month is SYNTHETIC (generated from the paper's envelope), not ECMWF data.
"""

import pathlib
import sys

import stratotether as st

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")

t1 = st.Scenario.load("scenarios/t1.toml")

# The month in flight, as an xarray.Dataset over time.
month = t1.replay()
print(month[["max_tension_kgf", "ksf", "theta_ground_deg", "middle_altitude_m"]].to_dataframe().describe())
print("notices:", month.attrs["notices"])

# Launch windows, as a pandas.DataFrame, one row per profile.
screen = t1.launch()
print(screen["class"].value_counts())
print("longest window:", screen.attrs["windows"][0])

# A what-if: the same system with a 400,000 m³ top balloon.
small = t1.with_overrides(top_balloon__volume_m3=400_000.0)
held = (small.replay()["status"] == "ok").sum().item()
print(f"with a 400,000 m³ top balloon: {held} of {month.sizes['time']} instants held")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
if plt is not None:
    fig, ax = plt.subplots(figsize=(8, 3))
    month["max_tension_kgf"].plot(ax=ax)
    ax.set_title("T1 over the bundled (synthetic) month: max tension")
    fig.tight_layout()
    fig.savefig(out / "t1-tension.png", dpi=100)
    print("wrote", out / "t1-tension.png")
