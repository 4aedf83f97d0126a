"""Scenarios: loading, overrides, pickling, and the errors with the CLI's messages."""

import multiprocessing
import pickle

import pytest

import stratotether as st

from conftest import REPO, run_cli


def test_a_scenario_loads_with_its_name_and_site():
    t1 = st.Scenario.load("scenarios/t1.toml")
    assert t1.name == "T1"
    assert t1.path == "scenarios/t1.toml"
    latitude, longitude, ground_m = t1.site
    assert ground_m == 1440.0
    assert latitude is not None and longitude is not None


def test_from_toml_equals_load():
    text = (REPO / "scenarios" / "t1.toml").read_text()
    assert st.Scenario.from_toml(text, "scenarios/t1.toml").toml == st.Scenario.load("scenarios/t1.toml").toml


def test_overrides_as_keywords_and_as_a_dict_change_the_key():
    t1 = st.Scenario.load("scenarios/t1.toml")
    lower = t1.with_overrides(mission__target_altitude_m=29000.0)
    also = t1.with_overrides({"mission.target_altitude_m": 29000.0})
    assert lower.toml == also.toml
    assert "target_altitude_m = 29000.0" in lower.toml
    assert "target_altitude_m = 30000.0" in t1.toml, "the original is unchanged"


def test_an_override_out_of_range_is_a_scenario_error_naming_the_key():
    t1 = st.Scenario.load("scenarios/t1.toml")
    with pytest.raises(st.ScenarioError, match=r"`tether.diameter_mm` = -3 is not valid") as info:
        t1.with_overrides(tether__diameter_mm=-3.0)
    assert isinstance(info.value, ValueError)


def test_an_unknown_override_key_is_refused():
    with pytest.raises(st.ScenarioError, match="unknown field `volume_m4`"):
        st.Scenario.load("scenarios/t1.toml").with_overrides(top_balloon__volume_m4=1.0)


def test_a_scenario_pickles_by_its_toml_text():
    t1 = st.Scenario.load("scenarios/t1.toml").with_overrides(mission__target_altitude_m=29500.0)
    back = pickle.loads(pickle.dumps(t1))
    assert back == t1
    assert back.toml == t1.toml and back.path == t1.path


def _held_in_worker(scenario):
    return int(scenario.replay(end="2019-07-02T00:00Z").attrs["held"])


def test_a_pickled_scenario_runs_in_another_process():
    t1 = st.Scenario.load("scenarios/t1.toml")
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        assert pool.apply(_held_in_worker, (t1,)) == 5


def test_a_missing_file_raises_the_clis_message():
    code, _, stderr = run_cli("replay", "scenarios/does-not-exist.toml", check=False)
    assert code == 2
    with pytest.raises(st.ScenarioError) as info:
        st.Scenario.load("scenarios/does-not-exist.toml")
    assert f"error: {info.value}" == stderr.strip()


def test_a_syntax_error_names_the_line():
    with pytest.raises(st.ScenarioError, match="line 2"):
        st.Scenario.from_toml('name = "x"\n[site\n', "bad.toml")


def test_every_error_is_a_stratotether_error():
    for cls in (st.ScenarioError, st.WindFileError, st.OptionError, st.OutputError, st.RunError):
        assert issubclass(cls, st.StratotetherError)
    assert issubclass(st.OutputError, OSError) and issubclass(st.RunError, RuntimeError)
