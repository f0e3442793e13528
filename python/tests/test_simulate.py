"""quadframe.simulate against the command line's --csv, bit for bit, and
the ways a scenario may be given."""

import subprocess
import sys
import tomllib

import numpy as np
import pytest

import quadframe
from conftest import ROOT, assert_bits_equal, cli, column, read_csv

SINGLE = {
    "position": ["x", "y", "z"],
    "velocity": ["vx", "vy", "vz"],
    "body_rate": ["wx", "wy", "wz"],
    "rotation": ["r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"],
    "rotor_rpm": ["rpm1", "rpm2", "rpm3", "rpm4"],
    "thrust": ["thrust"],
    "moment": ["mx", "my", "mz"],
}


def assert_vehicle_matches(got, header, rows, controlled):
    n = len(rows)
    assert_bits_equal(got["t"], column(header, rows, "t"))
    for key, names in SINGLE.items():
        expected = np.stack([column(header, rows, c) for c in names], axis=1)
        assert_bits_equal(got[key].reshape(n, -1), expected)
    assert got["rotation"].shape == (n, 3, 3)
    reference = np.stack([column(header, rows, c) for c in ["xd", "yd", "zd"]], axis=1)
    if controlled:
        assert_bits_equal(got["reference"], reference)
    else:
        assert "reference" not in got
        assert not reference.any()


def test_spin_equals_the_command_lines_csv_bit_for_bit(tmp_path):
    cli("--scenario", "spin", "--csv", str(tmp_path / "spin.csv"))
    header, rows = read_csv(tmp_path / "spin.csv")
    got = quadframe.simulate("spin")
    assert got["t"].shape == (len(rows),)
    assert got["position"].shape == (len(rows), 3)
    assert_vehicle_matches(got, header, rows, controlled=False)


def test_a_controlled_run_with_overrides_equals_the_csv(tmp_path):
    flags = ["--duration", "1.5", "--fps", "50", "--integrator", "lgvi"]
    cli("--scenario", "circle", *flags, "--csv", str(tmp_path / "c.csv"))
    header, rows = read_csv(tmp_path / "c.csv")
    got = quadframe.simulate("circle", duration=1.5, fps=50, integrator="lgvi")
    assert_vehicle_matches(got, header, rows, controlled=True)


def test_a_world_gives_a_dict_per_body_equal_to_the_long_csv(tmp_path):
    cli("--scenario", "pair", "--duration", "0.5", "--csv", str(tmp_path / "w.csv"))
    header, rows = read_csv(tmp_path / "w.csv")
    got = quadframe.simulate("pair", duration=0.5)
    names = {(r[1], r[2]) for r in rows}
    assert {n for n, k in names if k == "vehicle"} == set(got["vehicles"])
    assert {n for n, k in names if k == "load"} == set(got["loads"])
    assert {n for n, k in names if k == "cable"} == set(got["cables"])
    for name, vehicle in got["vehicles"].items():
        mine = [r for r in rows if r[1] == name]
        controlled = "reference" in vehicle
        assert_vehicle_matches(vehicle, header, mine, controlled)
    for name, load in got["loads"].items():
        mine = [r for r in rows if r[1] == name]
        expected = np.stack([column(header, mine, c) for c in ["x", "y", "z"]], axis=1)
        assert_bits_equal(load["position"], expected)
    for name, cable in got["cables"].items():
        mine = [r for r in rows if r[1] == name]
        assert_bits_equal(cable["tension"], column(header, mine, "tension"))
        assert (cable["taut"] == (column(header, mine, "taut") == 1)).all()
    assert_bits_equal(got["t"], np.unique(column(header, rows, "t")))


def test_a_dict_a_toml_string_and_the_file_give_the_same_run():
    path = ROOT / "scenarios" / "hover.toml"
    text = path.read_text()
    from_file = quadframe.simulate(str(path), duration=1.0)
    from_path = quadframe.simulate(path, duration=1.0)
    from_text = quadframe.simulate(text, duration=1.0)
    from_dict = quadframe.simulate(tomllib.loads(text), duration=1.0)
    for other in (from_path, from_text, from_dict):
        assert set(other) == set(from_file)
        for key in from_file:
            assert_bits_equal(other[key], from_file[key])


def test_list_scenarios_names_the_built_ins_with_descriptions():
    listed = cli("--list-scenarios").stdout.splitlines()
    names = [line.split()[0] for line in listed]
    got = quadframe.list_scenarios()
    assert [name for name, _ in got] == names
    for (name, description), line in zip(got, listed):
        assert description and line.split(None, 1)[1].strip() == description


def test_the_one_line_check_of_the_issue_works():
    code = "import quadframe; print(quadframe.simulate('spin')['t'].shape)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "(241,)"
