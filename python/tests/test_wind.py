"""Wind series: read by the CLI's reader into a Dataset, and a Dataset opened by the user from
ERA5 with xarray equal to the reader's reading of the same file."""

import numpy as np
import pytest
import xarray as xr

import stratotether as st

from conftest import run_cli

EUROC = (39.389, -8.288, 100.0)
ERA5_FILES = ["tests/data/era5/euroc-2022-10-new-cds.nc", "tests/data/era5/euroc-2023-10-legacy-cds.nc"]


def test_a_series_csv_reads_as_time_by_level():
    ds = st.read_wind("scenarios/wind/siziwangqi-2019-07-synthetic.csv")
    assert ds.sizes["time"] == 124
    assert set(ds.data_vars) >= {"altitude_m", "u_m_s", "v_m_s"}
    assert ds["u_m_s"].attrs["units"] == "m s-1"
    assert "synthetic" in ds.attrs["notices"]


def test_the_csv_values_are_the_files():
    ds = st.read_wind("scenarios/wind/siziwangqi-2019-07-synthetic.csv")
    first_rows = []
    with open("scenarios/wind/siziwangqi-2019-07-synthetic.csv") as f:
        lines = [l for l in f if not l.startswith("#")]
    header = lines[0].strip().split(",")
    for line in lines[1:4]:
        first_rows.append(dict(zip(header, line.strip().split(","))))
    for k, row in enumerate(first_rows):
        assert float(row["altitude_m"]) == float(ds["altitude_m"][0, k])
        assert float(row["u_m_s"]) == float(ds["u_m_s"][0, k])


@pytest.mark.parametrize("path", ERA5_FILES)
def test_an_era5_file_reads_at_the_site(path):
    lat, lon, ground = EUROC
    ds = st.read_wind(path, lat=lat, lon=lon, ground_altitude_m=ground)
    assert ds.sizes["time"] > 0
    assert float(np.nanmin(ds["altitude_m"].values)) > ground
    assert "temperature_k" in ds and "pressure_pa" in ds


@pytest.mark.parametrize("path", ERA5_FILES)
def test_a_dataset_opened_with_xarray_equals_the_readers_reading(path):
    lat, lon, ground = EUROC
    ours = st.read_wind(path, lat=lat, lon=lon, ground_altitude_m=ground)
    euroc = st.Scenario.load("scenarios/euroc.toml")
    with xr.open_dataset(path) as opened:
        theirs = euroc.replay(wind=opened)
    by_file = euroc.replay(wind=path)
    np.testing.assert_array_equal(theirs["max_tension_kgf"].values, by_file["max_tension_kgf"].values)
    np.testing.assert_array_equal(theirs["middle_altitude_m"].values, by_file["middle_altitude_m"].values)
    np.testing.assert_array_equal(theirs["time"].values, ours["time"].values)


def test_the_euroc_replay_over_real_era5_equals_the_clis(tmp_path):
    euroc = st.Scenario.load("scenarios/euroc.toml")
    ds = euroc.replay()
    _, cli, _ = run_cli("replay", "scenarios/euroc.toml", "-o", tmp_path / "e.mcap")
    assert ds.sizes["time"] == len(cli["instants"])
    cli_ksf = [np.nan if i["ksf"] is None else i["ksf"] for i in cli["instants"]]
    np.testing.assert_array_equal(ds["ksf"].values, np.array(cli_ksf))


def test_a_file_that_is_not_wind_raises_the_clis_message():
    code, _, stderr = run_cli("wind", "info", "README.md", check=False)
    with pytest.raises(st.WindFileError) as info:
        st.read_wind("README.md")
    assert code == 2
    assert str(info.value) in stderr


def test_an_era5_dataset_needs_a_site_and_its_variables():
    euroc_text = open("scenarios/euroc.toml").read()
    nowhere = st.Scenario.from_toml(
        "\n".join(l for l in euroc_text.splitlines() if not l.startswith(("latitude_deg", "longitude_deg"))),
        "scenarios/euroc.toml",
    )
    with xr.open_dataset(ERA5_FILES[0]) as opened:
        with pytest.raises(st.WindFileError, match="read at a site"):
            nowhere.replay(wind=opened)
        with pytest.raises(st.WindFileError, match="no `u`"):
            st.Scenario.load("scenarios/euroc.toml").replay(wind=opened.drop_vars("u"))


def test_a_dataset_with_unsorted_altitudes_is_refused():
    ds = st.read_wind("scenarios/wind/siziwangqi-2019-07-synthetic.csv").isel(time=slice(0, 2))
    ds["altitude_m"][0, 1] = ds["altitude_m"][0, 0] - 1.0
    with pytest.raises(st.WindFileError, match="profile at 2019-07-01T00:00Z"):
        st.Scenario.load("scenarios/t1.toml").replay(wind=ds)
