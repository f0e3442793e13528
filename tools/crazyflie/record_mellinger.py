"""Records the firmware's Mellinger controller (`controllerMellinger`) as
quadframe test data: crates/sim/tests/data/crazyflie/mellinger.csv (the
default gains) and mellinger-gains.csv (the gains of CHANGED below).

Each case runs a freshly initialised `controllerMellinger_t` (its default
gains, or the gains a case changes after the init) and a zeroed
`control_t` over consecutive stabilizer ticks from the case's first tick;
the controller runs on even ticks (500 Hz) and leaves the command as it
was on odd ones. The cases cover: two seconds from boot along a moving
circle (integrators, the memory of the previous body rates), 1.2 s from
boot along a faster figure eight with the yaw through +-180 deg, hover, small
and large attitude errors (to 100 deg of roll), moving setpoints with
velocity, acceleration and jerk, yaw near +-180 deg, high speed,
saturation of the moment commands, a negative thrust (the zeroed command
and the integrator reset), the yaw-rate, quaternion, manual-attitude and
fallback setpoint modes, a NaN body rate, and changed gains.

Use: PYTHONPATH=<firmware>/build python3 tools/crazyflie/record_mellinger.py \
        crates/sim/tests/data/crazyflie
"""

import math
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import cffirmware as fw  # noqa: E402
import fwrecord as r  # noqa: E402


def shortest(x):
    """The shortest decimal that reads back as the same float32 (keeps the
    CSV small; every value the bindings hold is a float32 already)."""
    if not isinstance(x, float):
        return str(x)
    if math.isnan(x) or math.isinf(x):
        return repr(x)
    want = struct.pack("f", x)
    for digits in range(1, 10):
        text = "%.*g" % (digits, x)
        if struct.pack("f", float(text)) == want:
            return text
    return repr(x)


r.fmt = shortest

G = 9.81
FULL = r.FULL_STATE


def attitude(roll, pitch, yaw):
    """State columns for roll, pitch, yaw in deg (pitch in the true sign,
    nose down positive about y left): the legacy Euler angles (pitch
    negated) and the matching quaternion."""
    w, x, y, z = r.quat_from_rpy(roll, pitch, yaw)
    return {"rpy_r": roll, "rpy_p": -pitch, "rpy_y": yaw, "q_w": w, "q_x": x, "q_y": y, "q_z": z}


def merge(*dicts):
    out = {}
    for d in dicts:
        out.update(d)
    return out


def steady(first, count, state, sensors=None, setpoint=None, modes=FULL, thrust=0.0):
    """`count` ticks from `first` with the same inputs."""
    return [r.tick(t, state, sensors, setpoint, modes, thrust) for t in range(first, first + count)]


def vec(prefix, v):
    return {prefix + a: c for a, c in zip("xyz", v)}


def gyro(v):
    return {"gyro_" + a: c for a, c in zip("xyz", v)}


def wrap(deg):
    """deg in [-180, 180)."""
    return (deg + 180.0) % 360.0 - 180.0


def boot_circle(ticks):
    """A circle of radius 0.5 m at 1 m height, one turn in 4 s, yaw turning
    with it; the state lags behind it with a wobble in attitude and rates."""
    out = []
    omega = 2 * math.pi / 4.0
    for t in range(1, ticks + 1):
        s = t / 1000.0
        a = omega * s
        sp = merge(
            vec("sp_pos_", (0.5 * math.cos(a), 0.5 * math.sin(a), 1.0)),
            vec("sp_vel_", (-0.5 * omega * math.sin(a), 0.5 * omega * math.cos(a), 0.0)),
            vec("sp_acc_", (-0.5 * omega**2 * math.cos(a), -0.5 * omega**2 * math.sin(a), 0.0)),
            vec("sp_jerk_", (0.5 * omega**3 * math.sin(a), -0.5 * omega**3 * math.cos(a), 0.0)),
            {"sp_att_y": math.degrees(a) % 360.0 - 180.0},
        )
        lag = a - 0.04
        st = merge(
            vec("pos_", (0.49 * math.cos(lag), 0.49 * math.sin(lag), 0.98 + 0.02 * math.sin(3 * s))),
            vec("vel_", (-0.49 * omega * math.sin(lag), 0.49 * omega * math.cos(lag), 0.06 * math.cos(3 * s))),
            attitude(
                1.5 * math.sin(7 * s),
                -1.0 * math.cos(5 * s),
                wrap(math.degrees(a) % 360.0 - 180.0 - 3 * math.sin(2 * s)),
            ),
        )
        se = merge(
            gyro((10 * math.cos(7 * s) + 2 * math.sin(40 * s), 5 * math.sin(5 * s), 90 - 6 * math.cos(2 * s))),
            {"acc_z": 1.0 + 0.05 * math.sin(11 * s)},
        )
        out.append(r.tick(t, st, se, sp, FULL))
    return out


def tilt_into(acc, yaw):
    """Roll and true pitch, deg, of the body whose z axis is along
    `acc + g e3` with heading `yaw` deg (the axes of paper eq. 6-8)."""
    z = (acc[0], acc[1], acc[2] + G)
    n = math.sqrt(sum(c * c for c in z))
    z = tuple(c / n for c in z)
    xc = (math.cos(math.radians(yaw)), math.sin(math.radians(yaw)), 0.0)
    y = (z[1] * xc[2] - z[2] * xc[1], z[2] * xc[0] - z[0] * xc[2], z[0] * xc[1] - z[1] * xc[0])
    n = math.sqrt(sum(c * c for c in y))
    y = tuple(c / n for c in y)
    x = (y[1] * z[2] - y[2] * z[1], y[2] * z[0] - y[0] * z[2], y[0] * z[1] - y[1] * z[0])
    return math.degrees(math.atan2(y[2], z[2])), math.degrees(math.asin(-x[2]))


def boot_eight(ticks):
    """A figure eight of 1.5 m by 0.75 m at up to 2.4 m/s, one lap in 3 s,
    with the yaw setpoint turning at 60 deg/s through +-180 deg and the
    state's yaw trailing it by a few degrees; the state lags 0.05 m behind
    and tilts into the turns, with a wobble."""
    out = []
    omega = 2 * math.pi / 3.0
    for t in range(1, ticks + 1):
        s = t / 1000.0
        a = omega * s
        pos = (1.5 * math.sin(a), 0.75 * math.sin(2 * a), 1.0 + 0.2 * math.sin(a))
        vel = (1.5 * omega * math.cos(a), 1.5 * omega * math.cos(2 * a), 0.2 * omega * math.cos(a))
        acc = (-1.5 * omega**2 * math.sin(a), -3.0 * omega**2 * math.sin(2 * a), -0.2 * omega**2 * math.sin(a))
        jerk = (-1.5 * omega**3 * math.cos(a), -6.0 * omega**3 * math.cos(2 * a), -0.2 * omega**3 * math.cos(a))
        yaw_sp = wrap(150.0 + 60.0 * s)
        sp = merge(vec("sp_pos_", pos), vec("sp_vel_", vel), vec("sp_acc_", acc), vec("sp_jerk_", jerk), {"sp_att_y": yaw_sp})
        yaw = wrap(yaw_sp - 3.0 + 2 * math.sin(5 * s))
        roll, pitch = tilt_into(tuple(0.9 * c for c in acc), yaw)
        st = merge(
            vec("pos_", (pos[0] - 0.05 * math.cos(a), pos[1] - 0.05 * math.cos(2 * a), pos[2] - 0.01)),
            vec("vel_", (0.95 * vel[0], 0.95 * vel[1], 0.9 * vel[2])),
            attitude(roll + 1.5 * math.sin(9 * s), pitch - 1.5 * math.cos(8 * s), yaw),
        )
        se = merge(
            gyro((15 * math.cos(9 * s) + 3 * math.sin(50 * s), -12 * math.sin(8 * s), 60 + 10 * math.cos(5 * s))),
            {"acc_z": 1.1},
        )
        out.append(r.tick(t, st, se, sp, FULL))
    return out


def ramp(first, count, fn, modes=FULL, thrust=0.0):
    """Ticks whose inputs `fn(k)` (k from 0) give as (state, sensors, setpoint)."""
    out = []
    for k in range(count):
        st, se, sp = fn(k)
        out.append(r.tick(first + k, st, se, sp, modes, thrust))
    return out


HOVER_SP = {"sp_pos_z": 1.0}
AT_HOVER = merge({"pos_z": 1.0}, attitude(0, 0, 0))


def cases():
    c = []
    # Two seconds from boot along a moving circle.
    c.append(boot_circle(2000))
    # A faster figure eight from boot, the yaw through +-180 deg.
    c.append(boot_eight(1200))
    # Hover at the setpoint, level and still.
    c.append(steady(1, 12, AT_HOVER, {"acc_z": 1.0}, HOVER_SP))
    # Small attitude errors, with body rates (the derivative kick at the
    # first run tick: the memory of the previous rates starts at zero).
    c.append(steady(1, 8, merge({"pos_z": 1.0}, attitude(5, -3, 10)), gyro((12, -7, 3)), merge(HOVER_SP, {"sp_att_y": 0.0})))
    c.append(steady(1, 8, merge({"pos_z": 1.02}, attitude(-1.5, 0.8, -0.5)), gyro((-2, 1, 0.5)), merge(HOVER_SP, {"sp_att_y": 1.0})))
    # Large attitude errors, to 100 deg of roll.
    for roll, pitch, yaw in ((30, 0, 0), (60, 20, -30), (100, 0, 0), (-100, 10, 45), (80, -60, 120), (0, 85, 0)):
        c.append(steady(1, 4, merge({"pos_z": 1.0}, attitude(roll, pitch, yaw)), gyro((50, -40, 20)), HOVER_SP))
    # Rolled 100 deg with the thrust still up: a setpoint asking for a
    # large sideways acceleration.
    c.append(steady(1, 6, merge({"pos_z": 1.0}, attitude(100, 0, 0)), gyro((-30, 10, 0)), merge(HOVER_SP, {"sp_acc_y": -40.0})))
    c.append(steady(1, 6, merge({"pos_z": 1.0}, attitude(-95, 15, -60)), gyro((60, 0, -10)), merge(HOVER_SP, {"sp_acc_x": 5.0, "sp_acc_y": 30.0, "sp_att_y": -50.0})))
    # Moving setpoints: velocity, acceleration and jerk, some away from the
    # state, with a yaw setpoint.
    c.append(
        steady(
            1,
            8,
            merge(vec("pos_", (0.2, -0.1, 0.8)), vec("vel_", (0.5, 0.0, 0.1)), attitude(2, 3, 15)),
            gyro((1, 2, 3)),
            merge(
                vec("sp_pos_", (0.3, 0.0, 1.0)),
                vec("sp_vel_", (1.0, -0.5, 0.2)),
                vec("sp_acc_", (2.0, 1.0, -1.0)),
                vec("sp_jerk_", (5.0, -3.0, 1.0)),
                {"sp_att_y": 20.0},
            ),
        )
    )
    c.append(
        ramp(
            1,
            40,
            lambda k: (
                merge(vec("pos_", (0.01 * k, 0.0, 1.0 - 0.002 * k)), vec("vel_", (0.5, 0.1, -0.1)), attitude(0.5 * k, -0.3 * k, 5)),
                gyro((250 * math.sin(k / 3.0), -100 * math.cos(k / 4.0), 10)),
                merge(
                    vec("sp_pos_", (0.012 * k, 0.0, 1.0)),
                    vec("sp_vel_", (0.6, 0.0, 0.0)),
                    vec("sp_acc_", (1.5 * math.sin(k / 5.0), 0.5, 0.0)),
                    vec("sp_jerk_", (0.3 * math.cos(k / 5.0), 0.0, 0.0)),
                    {"sp_att_y": 5.0 + 0.2 * k},
                ),
            ),
        )
    )
    # Yaw near +-180 deg: the error goes the short way through +-180.
    for yaw_state, yaw_sp in ((179.0, -179.0), (-179.5, 179.5), (180.0, -180.0), (-170.0, 175.0), (90.0, -90.0)):
        c.append(steady(1, 4, merge({"pos_z": 1.0}, attitude(1, -1, yaw_state)), gyro((0, 0, -30)), merge(HOVER_SP, {"sp_att_y": yaw_sp})))
    # High speed, and far from the setpoint.
    c.append(
        steady(
            1,
            6,
            merge(vec("pos_", (-3.0, 2.0, 1.5)), vec("vel_", (12.0, -8.0, 3.0)), attitude(-20, 30, 45)),
            gyro((300, -200, 100)),
            merge(vec("sp_pos_", (5.0, -4.0, 2.0)), vec("sp_vel_", (10.0, 0.0, 0.0)), {"sp_att_y": -30.0}),
        )
    )
    # Saturation of the moments (+-32000) and a thrust past full scale.
    c.append(steady(1, 4, merge({"pos_z": 1.0}, attitude(100, 0, 0)), gyro((-1500, 1200, -900)), HOVER_SP))
    c.append(steady(1, 4, merge({"pos_z": -20.0}, vec("vel_", (0, 0, -10)), attitude(0, 0, 0)), gyro((2000, 2000, 2000)), merge(HOVER_SP, {"sp_acc_z": 30.0})))
    # A negative thrust: the command zeroed and the integrators reset, then
    # a positive thrust again.
    c.append(
        steady(1, 6, merge({"pos_z": 1.5}, attitude(3, 2, 0)), gyro((5, 5, 5)), merge(HOVER_SP, {"sp_acc_z": -15.0}))
        + steady(7, 6, merge({"pos_z": 1.1}, attitude(3, 2, 0)), gyro((5, 5, 5)), HOVER_SP)
    )
    # Yaw as a rate: the desired yaw is the state's plus the rate over a step.
    c.append(
        steady(
            1,
            6,
            merge({"pos_z": 1.0}, attitude(2, 1, 170)),
            gyro((3, -4, 20)),
            merge(HOVER_SP, {"sp_rate_r": 10.0, "sp_rate_p": -20.0, "sp_rate_y": 90.0}),
            {"x": r.ABS, "y": r.ABS, "z": r.ABS, "yaw": r.VEL},
        )
    )
    # Yaw from a setpoint quaternion (yaw 150 deg, some roll and pitch in it).
    qw, qx, qy, qz = r.quat_from_rpy(10, -5, 150)
    c.append(
        steady(
            1,
            4,
            merge({"pos_z": 1.0}, attitude(0, 0, 140)),
            gyro((0, 0, 0)),
            merge(HOVER_SP, {"sp_q_w": qw, "sp_q_x": qx, "sp_q_y": qy, "sp_q_z": qz}),
            {"x": r.ABS, "y": r.ABS, "z": r.ABS, "quat": r.ABS},
        )
    )
    # Manual attitude (roll and pitch absolute, z off): the thrust is the
    # setpoint's; then a zero thrust (the command zeroed).
    manual = {"roll": r.ABS, "pitch": r.ABS, "yaw": r.ABS}
    c.append(
        steady(1, 6, merge({"pos_z": 0.5}, attitude(5, -10, 30)), gyro((10, 20, -5)), {"sp_att_r": 15.0, "sp_att_p": 10.0, "sp_att_y": 40.0, "sp_rate_r": 5.0}, manual, 38000.0)
        + steady(7, 4, merge({"pos_z": 0.5}, attitude(5, -10, 30)), gyro((10, 20, -5)), {"sp_att_r": 15.0, "sp_att_p": 10.0, "sp_att_y": 40.0}, manual, 0.0)
    )
    # Manual attitude with a yaw rate.
    c.append(steady(1, 4, merge({"pos_z": 0.5}, attitude(-20, 5, -175)), gyro((1, 2, 3)), {"sp_att_r": -25.0, "sp_att_p": -5.0, "sp_rate_y": -60.0}, {"roll": r.ABS, "pitch": r.ABS, "yaw": r.VEL}, 30000.0))
    # Any other combination of modes (x as a velocity): hover at the z
    # setpoint, keeping the state's yaw.
    c.append(
        steady(
            1,
            6,
            merge(vec("pos_", (1.0, 2.0, 0.7)), vec("vel_", (0.3, -0.2, 0.1)), attitude(8, -6, -120)),
            gyro((15, -10, 5)),
            merge(vec("sp_pos_", (0.0, 0.0, 1.0)), vec("sp_vel_", (1.0, 0.0, 0.0)), {"sp_att_y": 30.0}),
            {"x": r.VEL, "y": r.VEL, "z": r.ABS, "yaw": r.ABS},
        )
    )
    # A NaN body rate: the rate memory is NaN for a tick, the next run tick
    # skips the rate derivative.
    c.append(
        steady(1, 2, merge({"pos_z": 1.0}, attitude(4, 0, 0)), gyro((10, 10, 0)), HOVER_SP)
        + steady(3, 2, merge({"pos_z": 1.0}, attitude(4, 0, 0)), gyro((float("nan"), 10, 0)), HOVER_SP)
        + steady(5, 4, merge({"pos_z": 1.0}, attitude(4, 0, 0)), gyro((20, -10, 0)), HOVER_SP)
    )
    # Boot at an odd tick: nothing until the first even one.
    c.append(steady(7, 4, merge({"pos_z": 0.9}, attitude(2, 0, 0)), gyro((0, 0, 0)), HOVER_SP))
    return c


# Gains changed after the init, for the cases that follow the default ones.
CHANGED = {
    "mass": 0.035,
    "massThrust": 120000.0,
    "kp_xy": 0.6,
    "kd_xy": 0.3,
    "ki_xy": 0.4,
    "i_range_xy": 0.003,
    "kp_z": 2.0,
    "kd_z": 0.7,
    "ki_z": 0.5,
    "i_range_z": 0.002,
    "kR_xy": 50000.0,
    "kw_xy": 15000.0,
    "ki_m_xy": 4000.0,
    "i_range_m_xy": 0.0015,
    "kR_z": 40000.0,
    "kw_z": 9000.0,
    "ki_m_z": 3000.0,
    "i_range_m_z": 0.001,
    "kd_omega_rp": 450.0,
}


def changed_cases():
    """The same circle, shorter, and a large error, with CHANGED gains: the
    small integrator ranges are reached within a few ticks."""
    return [
        boot_circle(400),
        steady(1, 10, merge(vec("pos_", (0.5, -0.5, 0.5)), attitude(30, -20, 60)), gyro((40, 30, -20)), merge(HOVER_SP, {"sp_att_y": -40.0})),
    ]


def main():
    out_dir = sys.argv[1]

    def init(gains):
        def make():
            ctrl = fw.controllerMellinger_t()
            fw.controllerMellingerInit(ctrl)
            for name, value in gains.items():
                setattr(ctrl, name, value)
            return ctrl

        return make

    def call(ctrl, control, setpoint, sensors, state, tick):
        fw.controllerMellinger(ctrl, control, setpoint, sensors, state, tick)

    with open(os.path.join(out_dir, "mellinger.csv"), "w") as out:
        r.record(cases(), init({}), call, out)
    with open(os.path.join(out_dir, "mellinger-gains.csv"), "w") as out:
        r.record(changed_cases(), init(CHANGED), call, out)


if __name__ == "__main__":
    main()
