"""quadframe.crazyflie against the firmware's own outputs: the recordings the
Rust tests read (crates/sim/tests/data/crazyflie/, written by
tools/crazyflie/fwrecord.py from the firmware's Python bindings; a case is a
run of ticks from a fresh controller), replayed through the Python face one
tick at a time; the power stage against power.csv; and bad input refused."""

import csv
import math

import numpy as np
import pytest

import quadframe
from quadframe import crazyflie
from conftest import ROOT

DATA = ROOT / "crates/sim/tests/data/crazyflie"

# Each controller's recordings: its cases from boot and its hand-picked
# states (hover, attitude errors to 100 deg, yaw near +-180 deg, high speed,
# saturation, the ticks where only the inner loops run, the other setpoint
# modes); brescianini-nan.csv a case where the firmware's output is NaN.
RECORDINGS = {
    "pid": ["pid-boot.csv", "pid.csv"],
    "mellinger": ["mellinger.csv"],
    "lee": ["lee-boot.csv", "lee-cases.csv"],
    "brescianini": ["brescianini-boot.csv", "brescianini-cases.csv", "brescianini-nan.csv"],
    "indi": ["indi.csv"],
}

MODES = ("x", "y", "z", "roll", "pitch", "yaw", "quat")
MODE_NAMES = {0: "disable", 1: "absolute", 2: "velocity"}
FULL_STATE = {"x": 1, "y": 1, "z": 1, "roll": 0, "pitch": 0, "yaw": 1, "quat": 0}


def vec(row, prefix, axes="xyz"):
    return [float(row[prefix + a]) for a in axes]


def tick_inputs(row):
    """A recorded row as `step`'s state and setpoint dicts. A full-state
    setpoint leaves `mode` out (the default); any other names its axes."""
    state = {
        "pos": vec(row, "pos_"),
        "vel": vec(row, "vel_"),
        "rpy": vec(row, "rpy_", "rpy"),
        "quat": vec(row, "q_", "wxyz"),
        "gyro": vec(row, "gyro_"),
        "acc_sensor": vec(row, "acc_"),
        "acc": vec(row, "sacc_"),
    }
    roll, pitch, yaw = vec(row, "sp_att_", "rpy")
    setpoint = {
        "pos": vec(row, "sp_pos_"),
        "vel": vec(row, "sp_vel_"),
        "acc": vec(row, "sp_acc_"),
        "jerk": vec(row, "sp_jerk_"),
        "yaw": yaw,
        "omega": vec(row, "sp_rate_", "rpy"),
        "roll": roll,
        "pitch": pitch,
        "thrust": float(row["sp_thrust"]),
        "quat": vec(row, "sp_q_", "wxyz"),
        "velocity_body": float(row["sp_vbody"]) != 0.0,
    }
    modes = {m: int(float(row["mode_" + m])) for m in MODES}
    if modes != FULL_STATE:
        setpoint["mode"] = {m: MODE_NAMES[v] for m, v in modes.items()}
    return state, setpoint


def near(got, want):
    """Within 1e-5 relative (1e-9 absolute at zero), the firmware's float32
    roundoff; a NaN only matches a NaN."""
    if math.isnan(want) or math.isnan(got):
        return math.isnan(want) and math.isnan(got)
    return abs(got - want) <= 1e-5 * max(abs(got), abs(want)) + 1e-9


def matches(out, row):
    """Whether `step`'s result is the firmware's command in `row`: legacy
    attitude counts within one, thrusts and torques as `near`."""
    if int(float(row["out_mode"])) == 0:
        return (
            out["controlMode"] == "legacy"
            and all(abs(out[k] - int(float(row["out_" + k]))) <= 1 for k in ("roll", "pitch", "yaw"))
            and near(out["thrust"], float(row["out_thrust"]))
        )
    return (
        out["controlMode"] == "forceTorque"
        and near(out["thrustSi"], float(row["out_thrust_si"]))
        and all(near(out["torque" + a.upper()], float(row["out_t" + a])) for a in "xyz")
    )


def cases(name):
    """The recording `name`'s cases, each a list of rows."""
    out = {}
    with open(DATA / name, newline="") as f:
        for row in csv.DictReader(f):
            out.setdefault(row["case"], []).append(row)
    return list(out.values())


INPUTS = [c for c in next(csv.reader(open(DATA / "pid.csv"))) if not c.startswith(("case", "tick", "out_"))]


def finite_inputs(row):
    return all(math.isfinite(float(row[c])) for c in INPUTS)


@pytest.mark.parametrize("law", sorted(RECORDINGS))
def test_each_controller_gives_the_firmware_s_commands_tick_by_tick(law):
    ticks = 0
    for name in RECORDINGS[law]:
        for n, case in enumerate(cases(name)):
            c = crazyflie.Controller(law)
            if not all(finite_inputs(row) for row in case):
                # The recordings' cases of a NaN sensor reading: the Python
                # face refuses a non-finite input, naming it.
                state, setpoint = tick_inputs(next(r for r in case if not finite_inputs(r)))
                with pytest.raises(quadframe.InputError, match="must be finite"):
                    c.step(state, setpoint, 1)
                continue
            for row in case:
                state, setpoint = tick_inputs(row)
                out = c.step(state, setpoint, int(row["tick"]))
                assert matches(out, row), f"{law} {name} case {n} tick {row['tick']}: {out}\n{row}"
                # The motors are the power stage's for that command (where
                # it is finite: `motors` refuses a NaN command).
                if all(math.isfinite(v) for v in out.values() if isinstance(v, float)):
                    motors = crazyflie.motors(out)
                    assert out["motors_pwm"] == motors["motors_pwm"]
                    assert out["motors_pwm_batcomp"] == motors["motors_pwm_batcomp"]
                ticks += 1
    assert ticks >= 500, ticks


def power_rows():
    with open(DATA / "power.csv", newline="") as f:
        return [r for r in csv.DictReader(f) if r["mode"] in ("legacy", "force_torque")]


def test_the_motors_pwm_is_the_firmware_s_with_and_without_battery_compensation():
    rows = power_rows()
    assert len(rows) > 100
    for row in rows:
        if row["mode"] == "legacy":
            control = {"controlMode": "legacy", "thrust": float(row["thrust"])}
            control.update({k: int(row[k]) for k in ("roll", "pitch", "yaw")})
        else:
            control = {
                "controlMode": "forceTorque",
                "thrustSi": float(row["thrust_si"]),
                "torqueX": float(row["tx"]),
                "torqueY": float(row["ty"]),
                "torqueZ": float(row["tz"]),
            }
        out = crazyflie.motors(control, vbat=float(row["vbat"]))
        pwm = [int(row[f"pwm{m}"]) for m in range(1, 5)]
        assert out["motors_pwm"] == pwm, row
        assert out["motors_capped"] == (row["capped"] == "1"), row
        # Within two counts: the compensation's cube roots may differ in
        # the last bit between C libraries.
        compensated = [int(row[f"bpwm{m}"]) for m in range(1, 5)]
        assert max(abs(a - b) for a, b in zip(out["motors_pwm_batcomp"], compensated)) <= 2, row


def test_a_controller_keeps_its_memory_and_its_last_command_between_calls():
    state = {"pos": [0.0, 0.0, 0.9], "rpy": [2.0, 0.0, 0.0]}
    setpoint = {"pos": [0.0, 0.0, 1.0]}
    c = crazyflie.Controller("crazyflie-pid")
    assert c.name == "pid"
    # Nothing until the position loop's first tick (tick 10, 100 Hz).
    for tick in range(1, 10):
        out = c.step(state, setpoint, tick)
        assert (out["thrust"], out["roll"], out["motors_pwm"]) == (0.0, 0, [0, 0, 0, 0])
    first = c.step(state, setpoint, 10)
    assert first["controlMode"] == "legacy" and first["thrust"] > 30000 and first["roll"] < 0
    # The integrators carry on: the same input ten ticks on commands more thrust.
    later = [c.step(state, setpoint, t) for t in range(11, 21)][-1]
    assert later["thrust"] > first["thrust"]
    # A fresh controller starts again from boot.
    again = crazyflie.Controller("pid")
    assert [again.step(state, setpoint, t) for t in range(1, 11)][-1] == first
    # Lee runs at 500 Hz: an odd tick leaves the command as it was, whatever the state.
    lee = crazyflie.Controller("lee")
    even = lee.step({"pos": [0.0, 0.0, 0.5]}, {"pos": [0.0, 0.0, 1.0]}, 2)
    assert lee.step({"pos": [5.0, 5.0, 5.0]}, {}, 3) == even


def test_gains_set_by_keyword_are_read_back_and_change_the_command():
    c = crazyflie.Controller("pid", pos_kp=(1.0, 1.5, 2.5), thrust_base=40000)
    gains = c.gains
    assert gains["pos_kp"] == (1.0, 1.5, 2.5)
    assert gains["thrust_base"] == 40000.0
    assert set(gains) == set(crazyflie.Controller("pid").gains)
    assert crazyflie.Controller("pid").gains["thrust_base"] != 40000.0
    state, setpoint = {"pos": [0.0, 0.0, 0.9]}, {"pos": [0.0, 0.0, 1.0]}
    default = [crazyflie.Controller("pid").step(state, setpoint, t) for t in range(1, 11)][-1]
    changed = [c.step(state, setpoint, t) for t in range(1, 11)][-1]
    assert changed["thrust"] != default["thrust"]
    for law in crazyflie.NAMES:
        assert crazyflie.Controller(law).gains, law


def test_the_battery_compensation_follows_vbat():
    state, setpoint = {"pos": [0.0, 0.0, 1.0]}, {"pos": [0.0, 0.0, 1.0]}
    full = crazyflie.Controller("lee").step(state, setpoint, 2)
    low = crazyflie.Controller("lee", vbat=3.7).step(state, setpoint, 2)
    assert crazyflie.Controller("lee", vbat=3.7).vbat == pytest.approx(3.7)
    assert full["motors_pwm"] == low["motors_pwm"]
    assert all(a < b for a, b in zip(full["motors_pwm_batcomp"], low["motors_pwm_batcomp"]))
    # Under 2 V the firmware takes the battery for damaged and stops the motors.
    dead = crazyflie.Controller("lee", vbat=1.5).step(state, setpoint, 2)
    assert dead["motors_pwm_batcomp"] == [0, 0, 0, 0]


def test_the_module_is_importable_both_ways():
    import quadframe.crazyflie as by_path

    assert by_path is crazyflie is quadframe.crazyflie
    assert crazyflie.NAMES == ["pid", "mellinger", "lee", "brescianini", "indi"]
    assert repr(crazyflie.Controller("indi")) == "Controller('indi', vbat=4.2)"


def test_numpy_inputs_are_taken_as_numbers():
    c = crazyflie.Controller("mellinger")
    by_list = c.step({"pos": [0.0, 0.0, 0.9]}, {"pos": [0.0, 0.0, 1.0], "yaw": 3.0}, 2)
    d = crazyflie.Controller("mellinger")
    by_numpy = d.step(
        {"pos": np.array([0.0, 0.0, 0.9])},
        {"pos": np.array([0.0, 0.0, 1.0], dtype=np.float32), "yaw": np.float32(3.0)},
        np.int64(2),
    )
    assert by_list == by_numpy


BAD_CONTROLLERS = [
    (("geometric",), {}, "the controllers are pid, mellinger, lee, brescianini, indi"),
    ((3,), {}, "must be one of pid"),
    (("pid",), {"kp": 1.0}, 'no gain "kp"; its gains are pos_kp'),
    (("pid",), {"pos_kp": 1.0}, "gain pos_kp must be a sequence of 3 numbers"),
    (("pid",), {"pos_kp": (1.0, 2.0)}, "gain pos_kp must be a sequence of 3 numbers; got 2 values"),
    (("pid",), {"thrust_base": (1.0, 2.0, 3.0)}, "gain thrust_base must be a number"),
    (("pid",), {"thrust_base": float("nan")}, "gain thrust_base must be finite"),
    (("lee",), {"mass": float("inf")}, "gain mass must be finite"),
    (("lee",), {"mass": 1e39}, "within float32's range"),
    (("indi",), {"vbat": -1.0}, "vbat must be a voltage from 0 to 10 V"),
    (("indi",), {"vbat": float("nan")}, "vbat must be a voltage"),
    (("mellinger",), {"kp_xy": "1"}, "gain kp_xy must be a number"),
]


@pytest.mark.parametrize("args,kwargs,message", BAD_CONTROLLERS)
def test_a_bad_name_or_gain_is_refused_with_what_is_valid(args, kwargs, message):
    with pytest.raises(ValueError, match=None) as caught:
        crazyflie.Controller(*args, **kwargs)
    assert isinstance(caught.value, quadframe.InputError)
    assert message in str(caught.value), str(caught.value)


BAD_STEPS = [
    ({"pos": [1.0, 2.0]}, {}, 1, 'state["pos"] must be a sequence of 3 numbers; got 2 values'),
    ({"quat": [1.0, 0.0, 0.0]}, {}, 1, 'state["quat"] must be a sequence of 4 numbers'),
    ({"gyro": "abc"}, {}, 1, 'state["gyro"] must be a sequence of 3 numbers'),
    ({"gyro": {"x": 1, "y": 2, "z": 3}}, {}, 1, 'state["gyro"] must be a sequence of 3 numbers; got dict'),
    ({"vel": [0.0, float("nan"), 0.0]}, {}, 1, 'state["vel"] must be finite'),
    ({"position": [0.0, 0.0, 0.0]}, {}, 1, "state has no key 'position'; its keys are pos, vel"),
    ({}, {"yaw": [1.0, 2.0, 3.0]}, 1, 'setpoint["yaw"] must be a number'),
    ({}, {"omega": 1.0}, 1, 'setpoint["omega"] must be a sequence of 3 numbers'),
    ({}, {"acc": [0.0, 0.0, float("inf")]}, 1, 'setpoint["acc"] must be finite'),
    ({}, {"velocity_body": 1}, 1, 'setpoint["velocity_body"] must be a bool'),
    ({}, {"mode": "attitude"}, 1, 'setpoint["mode"] must be "full_state" or a dict'),
    ({}, {"mode": {"x": "abs"}}, 1, 'setpoint["mode"]["x"] must be "disable", "absolute" or "velocity"'),
    ({}, {"mode": {"w": "absolute"}}, 1, "setpoint[\"mode\"] has no key 'w'"),
    ({}, {}, -1, "tick must be an int from 0 to 4294967295; got -1"),
    ({}, {}, 2**32, "tick must be an int from 0 to 4294967295"),
    ({}, {}, 1.0, "tick must be an int"),
    ({}, {}, True, "tick must be an int"),
]


@pytest.mark.parametrize("state,setpoint,tick,message", BAD_STEPS)
def test_a_bad_state_setpoint_or_tick_is_refused_naming_it(state, setpoint, tick, message):
    c = crazyflie.Controller("pid")
    with pytest.raises(quadframe.InputError) as caught:
        c.step(state, setpoint, tick)
    assert isinstance(caught.value, ValueError)
    assert message in str(caught.value), str(caught.value)


def test_a_refused_step_leaves_the_controller_as_it_was():
    state, setpoint = {"pos": [0.0, 0.0, 0.9]}, {"pos": [0.0, 0.0, 1.0]}
    c, d = crazyflie.Controller("pid"), crazyflie.Controller("pid")
    for t in range(1, 15):
        with pytest.raises(ValueError):
            c.step({"pos": [0.0]}, setpoint, t)
        assert c.step(state, setpoint, t) == d.step(state, setpoint, t)


def test_inputs_that_are_no_dict_are_a_type_error():
    c = crazyflie.Controller("pid")
    with pytest.raises(TypeError):
        c.step([0.0] * 3, {}, 1)
    with pytest.raises(TypeError):
        c.step({}, None, 1)
    with pytest.raises(TypeError):
        crazyflie.motors("legacy")


def test_a_bad_command_for_the_power_stage_is_refused():
    for control, message in [
        ({"controlMode": "attitude"}, 'control["controlMode"] must be "legacy" or "forceTorque"'),
        ({"controlMode": "legacy", "thrust": 1.0, "roll": 0, "pitch": 0}, 'control has no key "yaw"'),
        (
            {"controlMode": "legacy", "thrust": 1.0, "roll": 40000, "pitch": 0, "yaw": 0},
            'control["roll"] must be an int from -32768 to 32767',
        ),
        (
            {"controlMode": "forceTorque", "thrustSi": float("nan"), "torqueX": 0, "torqueY": 0, "torqueZ": 0},
            'control["thrustSi"] must be finite',
        ),
    ]:
        with pytest.raises(quadframe.InputError) as caught:
            crazyflie.motors(control)
        assert message in str(caught.value), str(caught.value)
    with pytest.raises(quadframe.InputError, match="vbat"):
        crazyflie.motors({"controlMode": "legacy", "thrust": 1.0, "roll": 0, "pitch": 0, "yaw": 0}, vbat=11)
