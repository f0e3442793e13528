"""Records the firmware's Lee controller (`controller_lee.c`) as quadframe
test data, through its Python bindings (`controllerLee_t`,
`controllerLeeInit`, `controllerLee`).

Writes three recordings into the folder given as the first argument
(default: crates/sim/tests/data/crazyflie):

- `lee-boot.csv`: 2000 consecutive ticks from boot (2 s) with the default
  gains: a full-state setpoint flying a circle with its velocity,
  acceleration, jerk and yaw rate, the yaw wrapping through +-180 deg, and
  a state that lags it, tilted and turning (the attitude integral grows
  through the whole run).
- `lee-gains.csv`: 1000 ticks from boot with every gain changed from its
  default (see GAINS; the position integral and both error clamps act).
- `lee-cases.csv`: short runs of 12 ticks from a random start tick (odd
  ticks: the 500 Hz gate skips them), each of one kind: hover, small and
  large attitude errors (to 100 deg of roll), moving setpoints, yaw near
  +-180 deg, high speed and clamped errors, thrust below zero (the
  integrals reset), the attitude modes (thrust from the setpoint; below
  1000 with z disabled: zero output and reset; zero thrust with z as a
  rate), a desired force along the heading, yaw rate mode, quaternion
  mode, no yaw mode.

Floats are written in their shortest float32 form, which reads back as the
same float32, to keep the files small.

Use: PYTHONPATH=<firmware>/build python3 tools/crazyflie/record_lee.py [DIR]
"""

import math
import os
import random
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fwrecord as r  # noqa: E402
import cffirmware as fw  # noqa: E402


def short(x):
    """A float32 in its shortest round-trip form; other values as they are."""
    return str(np.float32(x)) if isinstance(x, float) else str(x)


r.fmt = short

ABS, VEL, OFF = r.ABS, r.VEL, r.OFF

# The gains of lee-gains.csv; the Rust test sets the same values.
GAINS = {
    "KR": (0.009, 0.006, 0.01),
    "Komega": (0.0013, 0.001, 0.0025),
    "KI": (0.05, 0.02, 0.04),
    "J": (18e-6, 15e-6, 31e-6),
    "Kpos_P": (6.0, 8.0, 9.0),
    "Kpos_D": (3.5, 4.5, 5.0),
    "Kpos_I": (0.5, 0.7, 1.2),
}
SCALARS = {"Kpos_P_limit": 0.3, "Kpos_D_limit": 0.4, "Kpos_I_limit": 0.1, "mass": 0.034}


def init_default():
    ctrl = fw.controllerLee_t()
    fw.controllerLeeInit(ctrl)
    return ctrl


def init_gains():
    ctrl = init_default()
    for name, v in GAINS.items():
        vec = getattr(ctrl, name)
        vec.x, vec.y, vec.z = (r.f32(a) for a in v)
    for name, v in SCALARS.items():
        setattr(ctrl, name, r.f32(v))
    return ctrl


def call(ctrl, control, setpoint, sensors, state, t):
    fw.controllerLee(ctrl, control, setpoint, sensors, state, t)


def attitude(roll, pitch, yaw):
    """State columns of an attitude: rpy in the legacy sign (pitch negated)
    and the quaternion of the true angles."""
    qw, qx, qy, qz = r.quat_from_rpy(roll, pitch, yaw)
    return {"rpy_r": roll, "rpy_p": -pitch, "rpy_y": yaw, "q_w": qw, "q_x": qx, "q_y": qy, "q_z": qz}


def wrap180(deg):
    return (deg + 180.0) % 360.0 - 180.0


def circle(time, radius=0.5, freq=0.5, height=1.0):
    """Position, velocity, acceleration and jerk of a circle, each a dict of
    setpoint columns."""
    w = 2 * math.pi * freq
    c, s = math.cos(w * time), math.sin(w * time)
    return {
        "sp_pos_x": radius * c, "sp_pos_y": radius * s, "sp_pos_z": height,
        "sp_vel_x": -radius * w * s, "sp_vel_y": radius * w * c,
        "sp_acc_x": -radius * w * w * c, "sp_acc_y": -radius * w * w * s,
        "sp_jerk_x": radius * w ** 3 * s, "sp_jerk_y": -radius * w ** 3 * c,
    }


def boot_case(n_ticks):
    """Consecutive ticks from boot: the setpoint is updated every 10 ticks
    (the high-level commander's 100 Hz), the state every tick."""
    ticks = []
    sp = {}
    for t in range(1, n_ticks + 1):
        time = t / 1000.0
        if t % 10 == 1:
            sp = circle(time)
            yaw_rate = 90.0
            sp["sp_att_y"] = wrap180(150.0 + yaw_rate * time)
            sp["sp_rate_y"] = yaw_rate
        st = {
            "pos_x": 0.5 * math.cos(math.pi * time) - 0.2 * math.exp(-time),
            "pos_y": 0.5 * math.sin(math.pi * time) + 0.05 * math.sin(7 * time),
            "pos_z": 1.0 - 0.3 * math.exp(-2 * time),
            "vel_x": -0.5 * math.pi * math.sin(math.pi * time) + 0.1,
            "vel_y": 0.5 * math.pi * math.cos(math.pi * time),
            "vel_z": 0.6 * math.exp(-2 * time),
        }
        st.update(attitude(
            15.0 * math.sin(3 * time), 10.0 * math.cos(2 * time),
            wrap180(140.0 + 85.0 * time + 5 * math.sin(5 * time))))
        se = {
            "gyro_x": 45.0 * math.cos(3 * time) + 3.0,
            "gyro_y": -20.0 * math.sin(2 * time) - 2.0,
            "gyro_z": 85.0 + 25.0 * math.cos(5 * time),
            "acc_z": 1.0,
        }
        ticks.append(r.tick(t, state=st, sensors=se, setpoint=sp, modes=r.FULL_STATE))
    return ticks


def random_case(rng, kind):
    u = rng.uniform
    start = rng.randint(1, 100000)
    ticks = []
    modes = dict(r.FULL_STATE)
    thrust = 0.0
    for t in range(start, start + 12):
        roll, pitch, yaw = u(-10, 10), u(-10, 10), u(-180, 180)
        st = {"pos_x": u(-1, 1), "pos_y": u(-1, 1), "pos_z": u(0, 2),
              "vel_x": u(-1, 1), "vel_y": u(-1, 1), "vel_z": u(-1, 1)}
        sp = {"sp_pos_x": st["pos_x"] + u(-0.3, 0.3), "sp_pos_y": st["pos_y"] + u(-0.3, 0.3),
              "sp_pos_z": st["pos_z"] + u(-0.3, 0.3)}
        se = {"gyro_x": u(-50, 50), "gyro_y": u(-50, 50), "gyro_z": u(-50, 50),
              "acc_z": 1.0}
        sp_yaw = yaw + u(-20, 20)
        if kind == "hover":
            roll, pitch = u(-1, 1), u(-1, 1)
            sp = {"sp_pos_x": st["pos_x"], "sp_pos_y": st["pos_y"], "sp_pos_z": st["pos_z"]}
            st.update(vel_x=0.0, vel_y=0.0, vel_z=0.0)
            se.update(gyro_x=u(-1, 1), gyro_y=u(-1, 1), gyro_z=u(-1, 1))
            sp_yaw = yaw
        elif kind == "large":
            roll, pitch = u(-100, 100), u(-80, 80)
            se.update(gyro_x=u(-500, 500), gyro_y=u(-500, 500), gyro_z=u(-300, 300))
            sp_yaw = u(-180, 180)
        elif kind == "moving":
            sp.update({"sp_vel_" + a: u(-3, 3) for a in "xyz"})
            sp.update({"sp_acc_" + a: u(-5, 5) for a in "xyz"})
            sp.update({"sp_jerk_" + a: u(-20, 20) for a in "xyz"})
            sp["sp_rate_y"] = u(-200, 200)
        elif kind == "yaw180":
            yaw = rng.choice((-1, 1)) * u(178.0, 180.0)
            sp_yaw = -math.copysign(u(178.0, 180.0), yaw)
            sp["sp_rate_y"] = u(-30, 30)
        elif kind == "fast":
            st.update({"vel_" + a: u(-25, 25) for a in "xyz"})
            sp.update({"sp_vel_" + a: u(-25, 25) for a in "xyz"})
            # Errors beyond the 100 m clamps on some axes.
            sp.update({"sp_pos_" + a: st["pos_" + a] + u(-200, 200) for a in "xyz"})
            sp.update({"sp_vel_" + a: st["vel_" + a] + u(-150, 150) for a in "xy"})
        elif kind == "falling":
            # Far above the setpoint and asked to fall: the collective
            # thrust goes below 0.01 N (the integrals reset) or below zero.
            sp["sp_pos_z"] = st["pos_z"] - u(0.5, 3)
            sp["sp_acc_z"] = -u(0, 15)
            sp["sp_jerk_" + rng.choice("xyz")] = u(-10, 10)
            roll, pitch = u(-30, 30), u(-30, 30)
        elif kind == "attitude":
            modes = {"z": rng.choice((OFF, OFF, VEL)), "roll": ABS, "pitch": ABS,
                     "yaw": rng.choice((ABS, VEL))}
            thrust = rng.choice((u(0, 999), u(1000, 65535), u(10000, 50000)))
            sp = {"sp_att_r": u(-30, 30), "sp_att_p": u(-30, 30), "sp_rate_y": u(-90, 90),
                  "sp_jerk_x": u(-5, 5)}
        elif kind == "zero_thrust":
            # An attitude setpoint with z given as a rate and no thrust:
            # zero thrust, so the jerk's feed-forward is skipped.
            modes = {"z": VEL, "roll": ABS, "pitch": ABS, "yaw": ABS}
            thrust = 0.0
            sp = {"sp_att_r": u(-30, 30), "sp_att_p": u(-30, 30),
                  "sp_jerk_x": u(-5, 5), "sp_jerk_y": u(-5, 5)}
        elif kind == "sideways":
            # At the setpoint, asked to accelerate along the desired yaw and
            # fall at g: the desired force is horizontal along the heading,
            # so body z and the heading are parallel (y falls back to e2).
            heading = rng.choice((0.0, 90.0))
            sp = {"sp_pos_x": st["pos_x"], "sp_pos_y": st["pos_y"], "sp_pos_z": st["pos_z"],
                  "sp_acc_x": 5.0 if heading == 0.0 else 0.0,
                  "sp_acc_y": 5.0 if heading == 90.0 else 0.0, "sp_acc_z": -9.81}
            st.update(vel_x=0.0, vel_y=0.0, vel_z=0.0)
            sp_yaw = heading
            yaw = heading
            roll, pitch = 0.0, 30.0
        elif kind == "yawrate":
            modes = {"x": ABS, "y": ABS, "z": ABS, "yaw": VEL}
            sp["sp_rate_y"] = u(-300, 300)
        elif kind == "quat":
            modes = {"x": ABS, "y": ABS, "z": ABS, "quat": ABS}
            qw, qx, qy, qz = r.quat_from_rpy(u(-20, 20), u(-20, 20), u(-180, 180))
            sp.update(sp_q_w=qw, sp_q_x=qx, sp_q_y=qy, sp_q_z=qz)
        elif kind == "noyaw":
            modes = {"x": ABS, "y": OFF, "z": OFF}
        if kind not in ("attitude", "zero_thrust"):
            sp["sp_att_y"] = wrap180(sp_yaw)
        st.update(attitude(roll, pitch, yaw))
        ticks.append(r.tick(t, state=st, sensors=se, setpoint=sp, modes=modes, thrust=thrust))
    return ticks


KINDS = ("hover", "small", "large", "moving", "yaw180", "fast", "falling",
         "attitude", "zero_thrust", "sideways", "yawrate", "quat", "noyaw")


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else "crates/sim/tests/data/crazyflie"
    with open(os.path.join(out_dir, "lee-boot.csv"), "w") as out:
        r.record([boot_case(2000)], init_default, call, out)
    with open(os.path.join(out_dir, "lee-gains.csv"), "w") as out:
        r.record([boot_case(1000)], init_gains, call, out)
    rng = random.Random(23)
    cases = [random_case(rng, kind) for _ in range(14) for kind in KINDS]
    with open(os.path.join(out_dir, "lee-cases.csv"), "w") as out:
        r.record(cases, init_default, call, out)


if __name__ == "__main__":
    main()
