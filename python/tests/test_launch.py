"""The launch screen as a DataFrame, equal to the CLI's JSON."""

import math

import pandas as pd
import pytest

import stratotether as st

from conftest import run_cli


def assert_rows_equal(frame, instants):
    assert len(frame) == len(instants)
    for (time, row), cli in zip(frame.iterrows(), instants):
        assert time == pd.Timestamp(cli["time"]).tz_localize(None)
        for key, value in cli.items():
            if key == "time":
                continue
            ours = row[key]
            if value is None:
                assert ours is None or (isinstance(ours, float) and math.isnan(ours)), (key, ours)
            else:
                assert ours == value, (time, key, ours, value)


@pytest.fixture(scope="module")
def screen():
    return st.Scenario.load("scenarios/t1.toml").launch()


def test_one_row_per_profile_with_its_class(screen):
    assert len(screen) == 124
    assert set(screen["class"]) <= {"safe", "marginal", "dangerous"}
    assert isinstance(screen.index, pd.DatetimeIndex)


def test_every_row_equals_the_clis_json(screen):
    _, cli, _ = run_cli("launch", "scenarios/t1.toml")
    assert_rows_equal(screen, cli["instants"])
    summary = {k: v for k, v in cli["summary"].items() if k != "windows"}
    assert screen.attrs["summary"] == summary


def test_the_windows_equal_the_clis(screen):
    _, cli, _ = run_cli("launch", "scenarios/t1.toml")
    assert screen.attrs["windows"] == cli["summary"]["windows"]
    longest = screen.attrs["windows"][0]
    safe = screen.loc[longest["start"].rstrip("Z") : longest["end"].rstrip("Z"), "class"]
    assert (safe == "safe").all() and len(safe) == longest["instants"]


def test_options_reach_the_screen():
    t2 = st.Scenario.load("scenarios/t2.toml")
    frame = t2.launch(design_ksf=2.5, step_m=250.0)
    _, cli, _ = run_cli("launch", "scenarios/t2.toml", "--design-ksf", "2.5", "--step-m", "250")
    assert_rows_equal(frame, cli["instants"])
    assert frame.attrs["summary"]["allowable_tension_kgf"] == cli["summary"]["allowable_tension_kgf"]


def test_a_bad_step_raises_the_clis_message():
    code, _, stderr = run_cli("launch", "scenarios/t1.toml", "--step-m=-1", check=False)
    with pytest.raises(st.OptionError) as info:
        st.Scenario.load("scenarios/t1.toml").launch(step_m=-1.0)
    assert code == 2 and stderr.strip() == f"error: {info.value}"


def test_the_ensemble_fractions_equal_the_clis():
    euroc = st.Scenario.load("scenarios/euroc.toml")
    wind = "tests/data/era5/euroc-ensemble.nc"
    frame = euroc.launch(wind=wind, members="all")
    _, cli, _ = run_cli("launch", "scenarios/euroc.toml", "--wind", wind, "--members", "all")
    assert list(frame["safe_fraction"]) == [p["safe_fraction"] for p in cli["profiles"]]
    assert list(frame["members"]) == [p["members"] for p in cli["profiles"]]


def test_the_dynamic_screen_equals_the_clis():
    t1 = st.Scenario.load("scenarios/t1.toml")
    frame = t1.launch(dynamic=True, start="2019-07-03T12:00Z", end="2019-07-03T18:00Z")
    _, cli, _ = run_cli("launch", "scenarios/t1.toml", "--dynamic", "--from", "2019-07-03T12:00Z", "--to", "2019-07-03T18:00Z")
    assert_rows_equal(frame, cli["instants"])
    assert frame["dynamic_duration_s"].notna().all()


def test_the_dynamic_operator_options_equal_the_clis():
    t1 = st.Scenario.load("scenarios/t1.toml")
    span = dict(start="2019-07-03T12:00Z", end="2019-07-03T12:00Z")
    flags = ["--from", "2019-07-03T12:00Z", "--to", "2019-07-03T12:00Z"]
    frame = t1.launch(dynamic=True, turbulence="light", turbulence_seeds=3, steady_wind=True, **span)
    _, cli, _ = run_cli(
        "launch", "scenarios/t1.toml", "--dynamic", *flags, "--turbulence", "light", "--turbulence-seeds", "3", "--steady-wind"
    )
    assert_rows_equal(frame, cli["instants"])
    assert frame["turbulent_p95_kgf"].iloc[0] >= frame["turbulent_p50_kgf"].iloc[0]
    assert frame.attrs["summary"]["dynamic"]["turbulence"]["seeds"] == 3
    with pytest.raises(st.OptionError, match="--payout-schedule"):
        t1.launch(dynamic=True, payout_schedule="8000:9,30000:5", **span)
