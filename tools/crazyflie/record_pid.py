"""Records the firmware's cascaded PID controller (`controllerPid`) as
quadframe test data: `pid.csv` (the cf2 defaults) and `pid-gains.csv`
(gains set in the firmware before its first tick).

Each case runs in a fresh Python process: the controller lives in the
firmware's statics (its last setpoint modes, the attitude loops'
initialised flag, the attitude to fly), which `controllerPidInit` does not
clear, so only a new process gives a freshly booted controller.

The states are scripted motions (sums of sines, steps and ramps), smooth
within a case so that the derivative, integral and filter terms see a
changing signal; the gyro is the rate of the scripted attitude. Values are
rounded to a few decimals before they are handed over, so the CSV stays
small; every number is written in the fewest digits that read back as the
same float32.

The firmware's bindings expose no parameters; `pid-gains.csv` sets the
gains in the loaded library's memory (ctypes): the attitude and rate PID
objects are exported symbols; the position controller's struct is a
local symbol, found with `nm`. Its roll/pitch limits, velocity limits
and yaw-delta limit are compiled in as constants in the bindings and cannot
be set this way.

Use (from the repository root):
  PYTHONPATH=<firmware>/build python3 tools/crazyflie/record_pid.py crates/sim/tests/data/crazyflie
"""

import ctypes
import math
import os
import struct
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fwrecord as r  # noqa: E402

fw = r.fw
ABS, VEL, OFF = r.ABS, r.VEL, r.OFF
FULL = r.FULL_STATE


def shortest(x):
    """The fewest digits that read back as the float32 of x."""
    if not isinstance(x, float):
        return str(x)
    want = struct.pack("f", x)
    for digits in range(1, 10):
        text = "%.*g" % (digits, x)
        if struct.pack("f", float(text)) == want:
            return text
    return repr(x)


r.fmt = shortest


def q(x, places=5):
    return round(x, places)


def wrap180(a):
    while a > 180.0:
        a -= 360.0
    while a <= -180.0:
        a += 360.0
    return a


def motion(t, pos, vel, rpy, rates, sp=None, modes=FULL, thrust=0.0, vbody=False, acc_z=1.0):
    """One tick: position (m), velocity (m/s), roll/pitch/yaw (deg, legacy
    pitch sign) and their rates (deg/s, roll/pitch/yaw order; the gyro is
    written body FLU, so the legacy pitch rate is negated into gyro y)."""
    state = {}
    for axis, p, v in zip("xyz", pos, vel):
        state["pos_" + axis] = q(p)
        state["vel_" + axis] = q(v)
    roll, pitch, yaw = (q(a, 4) for a in rpy)
    state.update(rpy_r=roll, rpy_p=pitch, rpy_y=yaw)
    for c, v in zip("wxyz", r.quat_from_rpy(roll, -pitch, yaw)):
        state["q_" + c] = q(v, 6)
    sensors = {
        "gyro_x": q(rates[0], 3),
        "gyro_y": q(-rates[1], 3),
        "gyro_z": q(rates[2], 3),
        "acc_z": acc_z,
    }
    return r.tick(t, state=state, sensors=sensors, setpoint=sp or {}, modes=modes, thrust=thrust, vbody=vbody)


def sine(amplitude, hz, phase, t):
    """a sin(2 pi f t + phase) and its rate."""
    w = 2 * math.pi * hz
    return amplitude * math.sin(w * t + phase), amplitude * w * math.cos(w * t + phase)


def hover_motion(t, z0=1.0, z_offset=-0.1, yaw_amplitude=10.0):
    """A hover near (0, 0, z0) that starts z_offset away and settles, with a
    small sway in position and attitude."""
    x, vx = sine(0.02, 0.7, 0.0, t)
    y, vy = sine(-0.015, 0.5, 1.0, t)
    zs, vzs = sine(0.03, 0.4, 0.3, t)
    settle = math.exp(-t / 0.5)
    z = z0 + z_offset * settle + zs
    vz = -z_offset / 0.5 * settle + vzs
    roll, droll = sine(3.0, 1.3, 0.0, t)
    pitch, dpitch = sine(2.0, 0.9, 0.5, t)
    yaw, dyaw = sine(yaw_amplitude, 0.2, 0.0, t)
    return (x, y, z), (vx, vy, vz), (roll, pitch, yaw), (droll, dpitch, dyaw)


def case_hover():
    """2.2 s from boot, hovering about the setpoint 1 m up."""
    ticks = []
    for t in range(1, 2201):
        ticks.append(motion(t, *hover_motion(t / 1000.0), sp={"sp_pos_z": 1.0}))
    return ticks


def case_first_ticks():
    """Ticks 1..30, tilted and turning: nothing until the first position
    tick (10), then the attitude loops alone on the even ticks between."""
    ticks = []
    for t in range(1, 31):
        s = t / 1000.0
        ticks.append(
            motion(
                t,
                (0.1, -0.2, 0.8 + 0.5 * s),
                (0.5, 0.2, 0.5),
                (4.0 + 200 * s, -3.0 + 100 * s, 20.0),
                (200.0, 100.0, 0.0),
                sp={"sp_pos_x": 0.3, "sp_pos_z": 1.0, "sp_att_y": 25.0},
            )
        )
    return ticks


def case_odd_start():
    """A run that starts at tick 501 (odd: no loop runs) and hovers with a
    setpoint yaw of 40 deg."""
    ticks = []
    for t in range(501, 761):
        pos, vel, rpy, rates = hover_motion((t - 500) / 1000.0, z_offset=0.05)
        ticks.append(motion(t, pos, vel, rpy, rates, sp={"sp_pos_z": 1.0, "sp_att_y": 40.0}))
    return ticks


def case_moving_setpoint():
    """A setpoint on a 0.5 m circle at 0.4 Hz with its velocity and
    acceleration, the vehicle trailing it, yawing steadily (the position
    error in the yaw-aligned frame)."""
    ticks = []
    w = 2 * math.pi * 0.4
    radius = 0.5
    for t in range(1, 901):
        s = t / 1000.0
        ang = w * s
        sp = {
            "sp_pos_x": q(radius * math.cos(ang)),
            "sp_pos_y": q(radius * math.sin(ang)),
            "sp_pos_z": 1.0,
            "sp_vel_x": q(-radius * w * math.sin(ang)),
            "sp_vel_y": q(radius * w * math.cos(ang)),
            "sp_acc_x": q(-radius * w * w * math.cos(ang)),
            "sp_acc_y": q(-radius * w * w * math.sin(ang)),
            "sp_att_y": q(30.0 + 40.0 * s, 3),
        }
        lag = ang - 0.4
        pos = (0.9 * radius * math.cos(lag), 0.9 * radius * math.sin(lag), 0.95 + 0.05 * s)
        vel = (-0.9 * radius * w * math.sin(lag), 0.9 * radius * w * math.cos(lag), 0.05)
        roll, droll = sine(8.0, 0.4, 0.0, s)
        pitch, dpitch = sine(-8.0, 0.4, 1.2, s)
        yaw, dyaw = 25.0 + 40.0 * s, 40.0
        ticks.append(motion(t, pos, vel, (roll, pitch, yaw), (droll, dpitch, dyaw), sp=sp))
    return ticks


def case_large_attitude():
    """Roll swept to +-100 deg and pitch to +-40 deg at rates of hundreds of
    deg/s: attitude errors far past the tilt limit, commands saturated at
    +-32767."""
    ticks = []
    for t in range(1, 501):
        s = t / 1000.0
        roll, droll = sine(100.0, 0.8, 0.0, s)
        pitch, dpitch = sine(40.0, 0.5, 0.0, s)
        yaw, dyaw = sine(30.0, 0.3, 0.0, s)
        pos, vel, _, _ = hover_motion(s)
        ticks.append(motion(t, pos, vel, (roll, pitch, yaw), (droll, dpitch, dyaw), sp={"sp_pos_z": 1.0}))
    return ticks


def case_small_attitude():
    """Small attitude errors: a hover at the setpoint, rolled and pitched by
    a degree or two, with the attitude integrators building up."""
    ticks = []
    for t in range(1, 401):
        s = t / 1000.0
        roll, droll = sine(1.5, 2.0, 0.0, s)
        pitch, dpitch = sine(-1.0, 1.5, 0.7, s)
        yaw, dyaw = sine(0.5, 1.0, 0.0, s)
        ticks.append(
            motion(t, (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (roll + 1.0, pitch, yaw), (droll, dpitch, dyaw), sp={"sp_pos_z": 1.0})
        )
    return ticks


def case_yaw_wrap():
    """The estimated yaw swinging across +-180 deg and the setpoint yaw
    switching between 178 and -178 deg: the error and the derivative
    wrapped on both sides."""
    ticks = []
    for t in range(1, 601):
        s = t / 1000.0
        swing, dswing = sine(6.0, 1.0, 0.0, s)
        yaw = wrap180(180.0 + swing)
        sp_yaw = 178.0 if (t // 100) % 2 == 0 else -178.0
        pos, vel, rpy, rates = hover_motion(s)
        ticks.append(
            motion(
                t,
                (pos[0] + 0.2, pos[1], pos[2]),
                vel,
                (rpy[0], rpy[1], yaw),
                (rates[0], rates[1], dswing),
                sp={"sp_pos_z": 1.0, "sp_att_y": sp_yaw},
            )
        )
    return ticks


def case_high_speed():
    """Flying fast (6 m/s) 10 m from the setpoint, the setpoint first far
    above, then far below: velocity setpoints at their limits, roll and
    pitch at the tilt limits, thrust at 65535 and then at the minimum."""
    ticks = []
    for t in range(1, 701):
        s = t / 1000.0
        vel = (6.0 * min(1.0, s / 0.2), -4.0, 3.0 * math.sin(2 * math.pi * s))
        pos = (-10.0 + 6.0 * s, 8.0 - 4.0 * s, 2.0 + 0.5 * (1 - math.cos(2 * math.pi * s)) / (2 * math.pi))
        roll, droll = sine(15.0, 1.0, 0.0, s)
        pitch, dpitch = sine(-15.0, 1.0, 0.0, s)
        sp_z = 20.0 if t <= 350 else -10.0
        ticks.append(
            motion(t, pos, vel, (roll, pitch, 60.0), (droll, dpitch, 0.0), sp={"sp_pos_z": sp_z, "sp_att_y": 60.0})
        )
    return ticks


VEL_XYZ = {"x": VEL, "y": VEL, "z": VEL, "yaw": VEL}
ATTITUDE = {"roll": ABS, "pitch": ABS, "yaw": VEL}
RATE = {"roll": VEL, "pitch": VEL, "yaw": ABS}


def case_mode_changes():
    """One run through every setpoint mode the PID branches on, each change
    resetting the loops: full state; velocity in x, y, z with a yaw rate
    (world, then body velocities); x absolute with y disabled; attitude with
    a manual thrust; roll and pitch rates; a zero thrust, then thrust in the same
    modes; full state again."""
    ticks = []
    for t in range(1, 1501):
        s = t / 1000.0
        pos, vel, rpy, rates = hover_motion(s, z_offset=0.0)
        sp, modes, thrust, vbody = {"sp_pos_z": 1.0}, FULL, 0.0, False
        if 300 < t <= 550:
            sp = {"sp_vel_x": 0.5, "sp_vel_y": -0.3, "sp_vel_z": 0.2, "sp_rate_y": 30.0}
            modes = VEL_XYZ
        elif 550 < t <= 700:
            sp = {"sp_vel_x": 0.4, "sp_vel_y": 0.2, "sp_vel_z": -0.1, "sp_rate_y": -45.0}
            modes, vbody = VEL_XYZ, True
        elif 700 < t <= 800:
            sp = {"sp_pos_x": 0.5, "sp_pos_z": 1.0, "sp_att_r": 3.0, "sp_att_p": -2.0, "sp_att_y": 10.0}
            modes = {"x": ABS, "z": ABS, "yaw": ABS}
        elif 800 < t <= 1000:
            sp = {"sp_att_r": 5.0, "sp_att_p": -3.0, "sp_rate_y": 20.0}
            modes, thrust = ATTITUDE, 38000.0
        elif 1000 < t <= 1200:
            sp = {"sp_rate_r": 20.0, "sp_rate_p": -15.0, "sp_att_y": -30.0}
            modes, thrust = RATE, 40000.0
        elif 1200 < t <= 1300:
            # No thrust, then thrust again in the same modes: the yaw to fly
            # restarts from the estimate.
            sp = {"sp_att_r": 5.0, "sp_rate_y": 20.0}
            modes, thrust = ATTITUDE, (0.0 if t <= 1250 else 37000.0)
        ticks.append(motion(t, pos, vel, rpy, rates, sp=sp, modes=modes, thrust=thrust, vbody=vbody))
    return ticks


def case_quaternion_yaw():
    """The yaw to fly from the setpoint's quaternion (quaternion mode, yaw
    disabled), turning through 180 deg."""
    ticks = []
    for t in range(1, 301):
        s = t / 1000.0
        sp_yaw = 160.0 + 100.0 * s
        w, x, y, z = r.quat_from_rpy(0.0, 0.0, sp_yaw)
        sp = {"sp_pos_z": 1.0, "sp_q_w": q(w, 6), "sp_q_x": q(x, 6), "sp_q_y": q(y, 6), "sp_q_z": q(z, 6)}
        pos, vel, rpy, rates = hover_motion(s)
        yaw = wrap180(150.0 + 100.0 * s)
        ticks.append(
            motion(t, pos, vel, (rpy[0], rpy[1], yaw), (rates[0], rates[1], 100.0), sp=sp, modes={"x": ABS, "y": ABS, "z": ABS, "quat": ABS})
        )
    return ticks


def case_gains():
    """1 s from boot with gains set (`GAINS` below) and the attitude and
    rate loops' derivative filters on: a hover that settles, velocity mode,
    and the hover again (each change a reset of every loop, and of the
    position and velocity loops' filters only)."""
    ticks = []
    for t in range(1, 1001):
        s = t / 1000.0
        pos, vel, rpy, rates = hover_motion(s, z_offset=-0.2)
        sp, modes = {"sp_pos_x": 0.1, "sp_pos_z": 1.0, "sp_att_y": 5.0}, FULL
        if 500 < t <= 700:
            sp, modes = {"sp_vel_x": 0.3, "sp_vel_z": 0.1, "sp_rate_y": 10.0}, VEL_XYZ
        ticks.append(motion(t, pos, vel, rpy, rates, sp=sp, modes=modes))
    return ticks


DEFAULT_CASES = [
    case_hover,
    case_first_ticks,
    case_odd_start,
    case_small_attitude,
    case_moving_setpoint,
    case_large_attitude,
    case_yaw_wrap,
    case_high_speed,
    case_mode_changes,
    case_quaternion_yaw,
]
GAIN_CASES = [case_gains]

# The gains `pid-gains.csv` sets, by the names of quadframe's `GAINS`:
# (firmware object, field, value).
GAINS = [
    ("pidRoll", "kp", 7.0),  # att_kp roll
    ("pidPitch", "ki", 2.0),  # att_ki pitch
    ("pidYaw", "kd", 0.2),  # att_kd yaw
    ("pidRollRate", "kd", 3.0),  # rate_kd roll
    ("pidYawRate", "ki", 20.0),  # rate_ki yaw
    ("pidRollRate", "iLimit", 10.0),  # rate_i_limit roll
    ("this.VX", "kp", 20.0),  # vel_kp x
    ("this.VX", "kd", 0.1),  # vel_kd x
    ("this.VZ", "kd", 0.5),  # vel_kd z
    ("this.Z", "kd", 0.2),  # pos_kd z
    ("this.X", "ki", 0.3),  # pos_ki x
    ("this.X", "iLimit", 0.05),  # pos_i_limit x
    ("this.Z", "kff", 0.1),  # pos_kff z
    ("this", "thrustBase", 38000),  # thrust_base
    ("this", "thrustMin", 15000),  # thrust_min
]
# The attitude and rate loops' derivative filters on (att_filter_enable,
# rate_filter_enable), with these cutoffs, Hz (att_filter_cutoff,
# rate_filter_cutoff).
FILTER_CUTOFFS = (
    ("pidRoll", 12.0),
    ("pidPitch", 12.0),
    ("pidYaw", 12.0),
    ("pidRollRate", 30.0),
    ("pidPitchRate", 25.0),
    ("pidYawRate", 40.0),
)


class Lpf2pData(ctypes.Structure):
    _fields_ = [(n, ctypes.c_float) for n in ("a1", "a2", "b0", "b1", "b2", "delay1", "delay2")]


class PidObject(ctypes.Structure):
    _fields_ = [
        (n, ctypes.c_float)
        for n in (
            "desired", "error", "prevMeasured", "integ", "deriv", "kp", "ki", "kd", "kff",
            "outP", "outI", "outD", "outFF", "iLimit", "outputLimit", "dt",
        )
    ] + [("dFilter", Lpf2pData), ("enableDFilter", ctypes.c_bool)]


class PidAxis(ctypes.Structure):
    _fields_ = [("pid", PidObject), ("previousMode", ctypes.c_int), ("setpoint", ctypes.c_float), ("output", ctypes.c_float)]


class PositionController(ctypes.Structure):
    _fields_ = [(n, PidAxis) for n in ("VX", "VY", "VZ", "X", "Y", "Z")] + [
        ("thrustBase", ctypes.c_uint16),
        ("thrustMin", ctypes.c_uint16),
    ]


def set_gains():
    """Writes GAINS into the loaded firmware, after `controllerPidInit`
    (which sets the integral limits)."""
    import _cffirmware

    lib = ctypes.CDLL(_cffirmware.__file__)
    symbols = {}
    for line in subprocess.run(["nm", _cffirmware.__file__], capture_output=True, text=True, check=True).stdout.splitlines():
        parts = line.split()
        if len(parts) == 3:
            symbols[parts[2]] = int(parts[0], 16)
    base = ctypes.addressof(PidObject.in_dll(lib, "pidRoll")) - symbols["pidRoll"]
    position = PositionController.from_address(base + symbols["this"])
    assert position.VZ.pid.kp == 25.0 and position.thrustBase == 36000, "the position controller's layout"
    for obj, field, value in GAINS:
        if obj == "this":
            setattr(position, field, value)
        elif obj.startswith("this."):
            setattr(getattr(position, obj[5:]).pid, field, value)
        else:
            setattr(PidObject.in_dll(lib, obj), field, value)
    for obj, cutoff in FILTER_CUTOFFS:
        pid = PidObject.in_dll(lib, obj)
        pid.enableDFilter = True
        lib.lpf2pInit(ctypes.byref(pid.dFilter), ctypes.c_float(500.0), ctypes.c_float(cutoff))


def run_case(name, with_gains):
    def init():
        fw.controllerPidInit()
        if with_gains:
            set_gains()

    def call(ctrl, control, setpoint, sensors, state, tick):
        fw.controllerPid(control, setpoint, sensors, state, tick)

    r.record([globals()[name]()], init, call)


def write(path, cases, with_gains):
    with open(path, "w") as out:
        for n, case in enumerate(cases):
            args = [sys.executable, os.path.abspath(__file__), "--case", case.__name__]
            if with_gains:
                args.append("--gains")
            lines = subprocess.run(args, capture_output=True, text=True, check=True).stdout.splitlines()
            if n == 0:
                out.write(lines[0] + "\n")
            for line in lines[1:]:
                out.write(str(n) + line[line.index(","):] + "\n")


def main():
    if sys.argv[1:2] == ["--case"]:
        run_case(sys.argv[2], "--gains" in sys.argv)
        return
    folder = sys.argv[1]
    write(os.path.join(folder, "pid.csv"), DEFAULT_CASES, False)
    write(os.path.join(folder, "pid-gains.csv"), GAIN_CASES, True)


if __name__ == "__main__":
    main()
