"""Refusals raise exceptions with the command line's messages."""

import pytest

import quadframe
from conftest import cli_error


def test_an_unknown_name_raises_scenario_error_with_the_cli_message(tmp_path):
    with pytest.raises(quadframe.ScenarioError) as raised:
        quadframe.simulate("no-such-scenario")
    out = str(tmp_path / "x.csv")
    message, code = cli_error("--scenario", "no-such-scenario", "--csv", out)
    assert code == 2
    assert str(raised.value) == message
    assert isinstance(raised.value, ValueError)
    assert "hover" in message


def test_bad_toml_raises_with_the_file_line_and_column_of_the_cli(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\nduration = "long"\n')
    with pytest.raises(quadframe.ScenarioError) as raised:
        quadframe.simulate(str(bad))
    message, code = cli_error("--scenario", str(bad), "--csv", str(tmp_path / "x.csv"))
    assert code == 2
    assert str(raised.value) == message
    assert f"{bad}:2:" in message


def test_bad_toml_text_is_named_string_in_the_message():
    with pytest.raises(quadframe.ScenarioError) as raised:
        quadframe.simulate('name = "bad"\nduration = "long"\n')
    assert str(raised.value).startswith("<string>:2:")
    assert "duration" in str(raised.value)


def test_a_bad_dict_value_names_the_field():
    with pytest.raises(quadframe.ScenarioError) as raised:
        quadframe.simulate({"name": "d", "duration": -1.0})
    assert str(raised.value).startswith("<dict>:")
    assert "duration" in str(raised.value)
    with pytest.raises(quadframe.ScenarioError, match="initial.position.*no TOML form"):
        quadframe.simulate({"initial": {"position": object()}})


def test_a_bad_override_raises_the_flags_message(tmp_path):
    with pytest.raises(quadframe.ScenarioError) as raised:
        quadframe.simulate("spin", duration=-1.0)
    message, _ = cli_error("--scenario", "spin", "--duration", "-1", "--csv", str(tmp_path / "x.csv"))
    assert str(raised.value) == message
    with pytest.raises(quadframe.ScenarioError, match="unknown integrator `euler`"):
        quadframe.simulate("spin", integrator="euler")


def test_a_trajectory_over_max_bytes_is_refused():
    with pytest.raises(quadframe.InputError, match="max_bytes=1000"):
        quadframe.simulate("spin", max_bytes=1000)


def test_a_scenario_of_another_type_is_a_type_error():
    with pytest.raises(TypeError, match="got int"):
        quadframe.simulate(3)
