"""quadframe.replay: recorded trajectories from a CSV or arrays, and render drawing them."""

import numpy as np
import pytest

import quadframe
from conftest import assert_bits_equal, cli

KEYS = ["t", "position", "velocity", "body_rate", "rotation", "rotor_rpm", "thrust", "moment"]


def test_replay_of_a_simulated_run_gives_it_back_bit_for_bit():
    run = quadframe.simulate("spin")
    again = quadframe.replay(run)
    for key in KEYS:
        assert_bits_equal(again[key], run[key])


def test_replay_of_the_command_lines_csv_gives_the_simulated_poses(tmp_path):
    cli("--scenario", "spin", "--csv", str(tmp_path / "spin.csv"))
    run = quadframe.simulate("spin")
    again = quadframe.replay(tmp_path / "spin.csv")
    for key in ["t", "position", "rotation", "velocity", "body_rate"]:
        assert_bits_equal(again[key], run[key])


def enu_twin(position_ned, rotation_ned):
    """The same motion in ENU/FLU: x_ENU = (y, x, -z)_NED, R_ENU = P R_NED Q (P, Q: the swaps)."""
    p = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    q = np.diag([1.0, -1.0, -1.0])
    return position_ned @ p.T, p @ rotation_ned @ q


def test_an_enu_trajectory_and_its_ned_twin_replay_the_same():
    run = quadframe.simulate("spin", duration=1.0)
    position, rotation = enu_twin(run["position"] + [1.0, 2.0, -3.0], run["rotation"])
    ned = quadframe.replay({"t": run["t"], "position": run["position"] + [1.0, 2.0, -3.0],
                            "rotation": run["rotation"]})
    enu = quadframe.replay({"t": run["t"], "position": position, "rotation": rotation}, frame="enu")
    assert_bits_equal(enu["position"], ned["position"])
    assert_bits_equal(enu["rotation"], ned["rotation"])


def test_irregular_times_are_resampled_linearly_at_fps():
    t = np.array([0.0, 0.3, 0.35, 1.0])
    position = np.stack([2.0 * t, np.zeros(4), -t], axis=1)
    out = quadframe.replay({"t": t, "position": position}, fps=10)
    assert out["t"].shape == (11,)
    assert np.allclose(out["position"][:, 0], 2.0 * out["t"], rtol=0, atol=1e-12)
    assert np.allclose(out["rotation"], np.eye(3))


def test_a_preset_reads_another_tools_csv(tmp_path):
    path = tmp_path / "rotorpy.csv"
    rows = ["time,x,y,z,qx,qy,qz,qw"]
    for k in range(5):
        rows.append(f"{k * 0.25},{k * 0.1},0.5,1.0,0,0,0,1")
    path.write_text("\n".join(rows) + "\n")
    out = quadframe.replay(path, preset="rotorpy", fps=4)
    # ENU (x east, y north, z up) to NED: north = y, east = x, down = -z.
    assert_bits_equal(out["position"][:, 0], np.full(5, 0.5))
    assert_bits_equal(out["position"][:, 2], np.full(5, -1.0))
    assert np.allclose(out["position"][:, 1], out["t"] * 0.4, atol=1e-12)
    mapping = {"time": "time", "position": ["x", "y", "z"], "quaternion": ["qx", "qy", "qz", "qw"],
               "quaternion_order": "xyzw", "frame": "enu"}
    mapped = quadframe.replay(path, mapping=mapping, fps=4)
    for key in ["t", "position", "rotation"]:
        assert_bits_equal(mapped[key], out[key])


def test_bad_recordings_raise_scenario_errors_naming_the_place(tmp_path):
    with pytest.raises(quadframe.ScenarioError, match="pose 2"):
        quadframe.replay({"t": [0.0, 1.0, 0.5], "position": np.zeros((3, 3))})
    with pytest.raises(quadframe.ScenarioError, match="`position` has shape"):
        quadframe.replay({"t": [0.0, 1.0], "position": np.zeros((3, 3))})
    bad = tmp_path / "bad.csv"
    bad.write_text("time,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1,0,oops,0,0,0,0,1\n")
    with pytest.raises(quadframe.ScenarioError, match=r"bad\.csv:3"):
        quadframe.replay(bad, preset="rotorpy")
    with pytest.raises(quadframe.ScenarioError, match="preset"):
        quadframe.replay(bad, preset="mavlink")


def test_render_draws_a_trajectory_as_its_replay():
    run = quadframe.simulate("spin", duration=0.5, fps=8)
    frames = quadframe.render(run, size=(96, 54))
    assert frames.shape == (5, 54, 96, 4)
    assert (frames != frames[0, 0, 0]).any()
    again = quadframe.render(quadframe.replay(run), size=(96, 54))
    assert np.array_equal(frames, again)
    with pytest.raises(quadframe.ScenarioError, match="duration: applies to a scenario"):
        quadframe.render(run, size=(96, 54), duration=1.0)


def test_a_preset_replay_equals_the_command_lines_csv(tmp_path):
    from conftest import ROOT, column, read_csv

    log = ROOT / "tests" / "data" / "crazyflie-log.csv"
    cli("--replay", str(log), "--replay-preset", "crazyflie", "--fps", "10",
        "--csv", str(tmp_path / "r.csv"))
    header, rows = read_csv(tmp_path / "r.csv")
    got = quadframe.replay(log, preset="crazyflie", fps=10)
    assert_bits_equal(got["t"], column(header, rows, "t"))
    for key, names in [("position", ["x", "y", "z"]), ("velocity", ["vx", "vy", "vz"]),
                       ("body_rate", ["wx", "wy", "wz"])]:
        expected = np.stack([column(header, rows, c) for c in names], axis=1)
        assert_bits_equal(got[key], expected)
    names = ["r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"]
    expected = np.stack([column(header, rows, c) for c in names], axis=1)
    assert_bits_equal(got["rotation"].reshape(-1, 9), expected)
