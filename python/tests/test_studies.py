"""solve, design, sweep and simulate: equal to the CLI's JSON and files."""

import math

import numpy as np
import pandas as pd
import pytest

import stratotether as st

from conftest import run_cli


def assert_report_equal(ours: dict, cli: dict):
    assert set(ours) == set(cli)
    for key, value in cli.items():
        assert ours[key] == value, key


@pytest.mark.parametrize("level", ["max", "p90", "0.85"])
def test_solve_equals_the_clis(t1, level):
    ours = t1.solve(envelope=level)
    _, cli, _ = run_cli("solve", "scenarios/t1.toml", "--envelope", level)
    assert_report_equal(ours.report, cli)
    assert ours.held and ours.ksf == cli["ksf"]


def test_the_table_2_equilibrium(t1):
    # docs/model.md §10: T1 at the maximum envelope wind.
    eq = t1.solve()
    assert eq.max_tension_kgf == pytest.approx(5209.9, abs=0.1)
    assert eq.theta_ground_deg == pytest.approx(28.73, abs=0.01)


def test_the_tether_profile_equals_the_clis_profile_csv(tmp_path, t1):
    eq = t1.solve()
    path = tmp_path / "profile.csv"
    run_cli("solve", "scenarios/t1.toml", "--profile-csv", path)
    cli = pd.read_csv(path)
    for column in ("arc_length_m", "east_m", "north_m", "altitude_m", "tension_n", "tension_up_n"):
        values = eq.profile[column].values
        np.testing.assert_array_equal(values, cli[column].values, err_msg=column)
    assert eq.profile["tension_kgf"].attrs["units"] == "kgf"
    # The global balance of the free end: the top tension is the first node's.
    assert float(eq.profile["altitude_m"][0]) > float(eq.profile["altitude_m"][-1])


def test_solve_in_a_profile_equals_the_replays_first_instant(t1):
    wind = st.read_wind("scenarios/wind/siziwangqi-2019-07-synthetic.csv")
    eq = t1.solve(wind=wind.isel(time=[0]))
    first = t1.replay(end="2019-07-01T00:00Z")
    assert eq.max_tension_kgf == float(first["max_tension_kgf"][0])
    assert eq.theta_ground_deg == float(first["theta_ground_deg"][0])
    assert eq.middle_altitude_m == float(first["middle_altitude_m"][0])
    assert eq.envelope_level.endswith("at 2019-07-01T00:00Z") and eq.envelope_scale is None


def test_solve_in_a_series_needs_a_time(t1):
    wind = st.read_wind("scenarios/wind/siziwangqi-2019-07-synthetic.csv")
    with pytest.raises(st.OptionError, match="124 profiles; pick one with time="):
        t1.solve(wind=wind)
    at = t1.solve(wind=wind, time="2019-07-10T00:00Z")
    assert at.envelope_level.endswith("at 2019-07-10T00:00Z")


def test_a_broken_tether_is_not_held(t1):
    # A 6 mm tether at the maximum wind is pulled past its breaking force.
    eq = t1.with_overrides(tether__diameter_mm=6.0).solve()
    assert not eq.held
    assert eq.failure["reason"] == "tether_breaks"


@pytest.mark.parametrize("args", [(), ("--max-ksf",), ("--ksf", "2.5")])
def test_design_equals_the_clis(args):
    t1d = st.Scenario.load("scenarios/t1-design.toml")
    kwargs = {"max_ksf": True} if args == ("--max-ksf",) else ({"ksf": 2.5} if args else {})
    ours = t1d.design(**kwargs)
    _, cli, _ = run_cli("design", "scenarios/t1-design.toml", *args)
    assert_report_equal(ours.report, cli)
    assert ours.status == "ok"


def test_design_refuses_a_ksf_at_or_below_one_with_the_clis_message():
    code, _, stderr = run_cli("design", "scenarios/t1-design.toml", "--ksf", "0.9", check=False)
    with pytest.raises(st.OptionError) as info:
        st.Scenario.load("scenarios/t1-design.toml").design(ksf=0.9)
    assert code == 2 and stderr.strip() == f"error: {info.value}"


def test_sweep_equals_the_clis(t1):
    ours = t1.sweep("cn", values=[0.9, 1.17, 1.4], stage="flight")
    _, cli, _ = run_cli("sweep", "scenarios/t1.toml", "--param", "cn", "--values", "0.9,1.17,1.4", "--stage", "flight")
    assert len(ours) == 3
    for row, point in zip(ours.to_dict("records"), cli["points"]):
        for key, value in point.items():
            ours_value = row[key]
            if value is None:
                assert ours_value is None or (isinstance(ours_value, float) and math.isnan(ours_value)), key
            else:
                assert ours_value == value, key
    assert ours.attrs["parameter"] == "cn"


def test_an_unknown_sweep_parameter_is_refused(t1):
    with pytest.raises(st.OptionError, match="not a sweep parameter"):
        t1.sweep("colour")


def test_simulate_equals_the_clis_report_and_csv(tmp_path, t1):
    args = dict(duration_s=30.0, segments=30, gust="10,20,12000,14000")
    ours = t1.simulate(**args)
    path = tmp_path / "motion.csv"
    _, cli, _ = run_cli(
        "simulate", "scenarios/t1.toml", "--duration-s", "30", "--segments", "30", "--gust", "10,20,12000,14000", "--csv", path
    )
    assert_report_equal(ours.report, cli)
    csv = pd.read_csv(path).set_index("time_s")
    pd.testing.assert_frame_equal(ours.motion, csv)
    assert ours.held and 30.0 <= ours.end["time_s"] < 30.0 + ours.time_step_s
