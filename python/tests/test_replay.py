"""The replay as an xarray Dataset: equal to the CLI's JSON, with units, attributes and NaN
where an instant cannot hold."""

import json
import math

import numpy as np
import pytest

import stratotether as st

from conftest import run_cli

SUMMARY_FILES = ("mcap", "mcap_messages", "csv")


def flat(instant, prefix=""):
    """A JSON instant's leaves, named as the Dataset's variables."""
    out = {}
    for key, value in instant.items():
        name = f"{prefix}_{key}" if prefix else key
        if isinstance(value, dict):
            out.update(flat(value, name))
        else:
            out[name] = value
    return out


def assert_equals_cli(ds, instants):
    assert ds.sizes["time"] == len(instants)
    rows = [flat(i) for i in instants]
    for name in rows[0]:
        if name == "time":
            continue
        column = ds[name].values
        for k, row in enumerate(rows):
            cli, ours = row[name], column[k]
            if cli is None:
                assert ours is None or (isinstance(ours, float) and math.isnan(ours)), (name, k, ours)
            elif isinstance(cli, bool):
                assert bool(ours) == cli, (name, k)
            elif isinstance(cli, (int, float)):
                assert float(ours) == float(cli), (name, k, ours, cli)
            else:
                assert ours == cli, (name, k)


def test_the_month_has_one_time_per_profile(t1_replay):
    assert t1_replay.sizes["time"] == 124
    assert str(t1_replay["time"].values[0]) == "2019-07-01T00:00:00.000000000"
    assert t1_replay["time"].dtype == np.dtype("datetime64[ns]")


def test_every_instant_equals_the_clis_json(tmp_path, t1_replay):
    _, cli, _ = run_cli("replay", "scenarios/t1.toml", "-o", tmp_path / "t1.mcap")
    assert_equals_cli(t1_replay, cli["instants"])


def test_the_summary_equals_the_clis(t1_replay, t1_replay_cli):
    ours = json.loads(t1_replay.attrs["report"])
    cli = {k: v for k, v in t1_replay_cli["summary"].items() if k not in SUMMARY_FILES}
    assert ours == cli
    assert t1_replay.attrs["held"] == 124 and t1_replay.attrs["failed"] == 0


def test_the_paper_month_in_numbers(t1_replay):
    # docs/model.md: the bundled synthetic month, K_SF 3.10–3.36, middle balloon 19.8–20.1 km.
    assert 3.10 < float(t1_replay["ksf"].min()) < 3.11
    assert 19_800 < float(t1_replay["middle_altitude_m"].min()) < float(t1_replay["middle_altitude_m"].max()) < 20_200


def test_cf_units_and_long_names(t1_replay):
    units = {
        "max_tension_kgf": "kgf",
        "max_tension_n": "N",
        "theta_ground_deg": "degree",
        "tether_length_m": "m",
        "payout_rate_m_per_h": "m h-1",
        "elapsed_days": "day",
        "ksf": "1",
        "top_balloon_helium_kg": "kg",
        "top_balloon_superpressure_pa": "Pa",
        "middle_balloon_gas_temperature_k": "K",
    }
    for name, expected in units.items():
        assert t1_replay[name].attrs["units"] == expected, name
    for name, variable in t1_replay.data_vars.items():
        if variable.dtype.kind == "f":
            assert variable.attrs.get("long_name"), name
    assert t1_replay["ksf"].attrs["long_name"] == "Tether safety factor."


def test_provenance_and_notices_are_attributes(t1_replay, t1_replay_cli):
    summary = t1_replay_cli["summary"]
    assert t1_replay.attrs["wind_sha256"] == summary["wind_sha256"]
    assert t1_replay.attrs["wind"] == summary["wind"]
    assert "synthetic" in t1_replay.attrs["notices"]


def test_no_leak_equals_the_clis_no_leak(tmp_path, t1):
    ds = t1.replay(leak=False, end="2019-07-10T00:00Z")
    _, cli, _ = run_cli("replay", "scenarios/t1.toml", "--no-leak", "--to", "2019-07-10T00:00Z", "-o", tmp_path / "x.mcap")
    assert_equals_cli(ds, cli["instants"])
    assert float(ds["top_balloon_leaked_kg"].max()) == 0.0


def test_a_range_equals_the_clis_range(tmp_path, t1):
    ds = t1.replay(start="2019-07-10T00:00Z", end="2019-07-15")
    _, cli, _ = run_cli(
        "replay", "scenarios/t1.toml", "--from", "2019-07-10T00:00Z", "--to", "2019-07-15T00:00Z", "-o", tmp_path / "x.mcap"
    )
    assert_equals_cli(ds, cli["instants"])
    assert ds.sizes["time"] == 21


def test_failed_instants_are_nan_with_their_reason(tmp_path):
    undersized = st.Scenario.load("scenarios/t1-undersized.toml")
    ds = undersized.replay()
    _, cli, _ = run_cli("replay", "scenarios/t1-undersized.toml", "-o", tmp_path / "u.mcap")
    assert_equals_cli(ds, cli["instants"])
    failed = ds["status"].values == "failed"
    assert failed.sum() == 3
    assert np.isnan(ds["max_tension_kgf"].values[failed]).all()
    assert set(ds["failure_reason"].values[failed]) == {f["reason"] for f in cli["summary"]["failed_instants"]}


def test_the_wind_as_a_path_or_a_dataset_gives_the_same_replay(t1, t1_replay):
    by_path = t1.replay(wind="scenarios/wind/siziwangqi-2019-07-synthetic.csv")
    dataset = st.read_wind("scenarios/wind/siziwangqi-2019-07-synthetic.csv")
    by_dataset = t1.replay(wind=dataset)
    for ds in (by_path, by_dataset):
        np.testing.assert_array_equal(ds["max_tension_kgf"].values, t1_replay["max_tension_kgf"].values)
        np.testing.assert_array_equal(ds["middle_balloon_helium_kg"].values, t1_replay["middle_balloon_helium_kg"].values)


def test_a_series_that_ends_below_the_target_is_refused_with_the_clis_message(tmp_path, t1):
    low = st.read_wind("scenarios/wind/siziwangqi-2019-07-synthetic.csv").isel(time=slice(0, 4))
    low = low.where(low["altitude_m"] < 25_000)
    with pytest.raises(st.WindFileError, match="every profile ends below the target altitude 30,000 m"):
        t1.replay(wind=low)


def test_a_range_that_selects_nothing_is_a_wind_error(t1):
    with pytest.raises(st.WindFileError, match="no profile between 2020-01-01T00:00Z and …"):
        t1.replay(start="2020-01-01")


def test_an_option_out_of_range_raises_the_clis_message(t1):
    code, _, stderr = run_cli("replay", "scenarios/t1.toml", "--theta-warning-deg", "95", check=False)
    with pytest.raises(st.OptionError) as info:
        t1.replay(theta_warning_deg=95)
    assert code == 2 and stderr.strip() == f"error: {info.value}"


def test_the_ensemble_spread_equals_the_clis(tmp_path):
    euroc = st.Scenario.load("scenarios/euroc.toml")
    wind = "tests/data/era5/euroc-ensemble.nc"
    ds = euroc.replay(wind=wind, members="all")
    _, cli, _ = run_cli("replay", "scenarios/euroc.toml", "--wind", wind, "--members", "all", "-o", tmp_path / "e.mcap")
    spread = cli["ensemble"]["spread"]
    assert ds.sizes["time"] == len(spread)
    for k, s in enumerate(spread):
        assert int(ds["held"][k]) == s["held"]
        for q in ("max_tension_kgf", "ksf", "theta_ground_deg"):
            if s[q] is not None:
                assert float(ds[f"{q}_median"][k]) == s[q]["median"]
    assert list(ds.attrs["members"]) == cli["ensemble"]["members"]


def test_the_mcap_and_csv_files_equal_the_clis(tmp_path, t1):
    """`mcap=` and `csv=` write the CLI's files, byte for byte, through the library's writers."""
    end = "2019-07-03T00:00Z"
    ds = t1.replay(end=end, mcap=tmp_path / "py.mcap", csv=tmp_path / "py.csv")
    run_cli("replay", "scenarios/t1.toml", "--to", end, "-o", tmp_path / "cli.mcap", "--csv", tmp_path / "cli.csv")
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    assert (tmp_path / "py.mcap").read_bytes() == (tmp_path / "cli.mcap").read_bytes()
    rows = (tmp_path / "py.csv").read_text().splitlines()
    assert len(rows) == 1 + ds.sizes["time"]
    # csv= alone, and an output onto an input is refused before any work.
    t1.replay(end=end, csv=tmp_path / "only.csv")
    assert (tmp_path / "only.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    with pytest.raises(st.OutputError, match="same file as input"):
        t1.replay(end=end, csv="scenarios/wind/siziwangqi-2019-07-synthetic.csv")
