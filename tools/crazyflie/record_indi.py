"""Records the Crazyflie firmware's INDI controller (`controllerINDI`, with
its outer INDI position loop) as quadframe test data:
`crates/sim/tests/data/crazyflie/indi.csv`.

The stock bindings do not build INDI. They were extended in a copy of the
firmware checkout (bitcraze/crazyflie-firmware at 2a18fc2, `make
cf2_defconfig` done) as follows, and nothing else was changed:

  - `bindings/setup.py`: `fw_sources` gained
        "src/modules/src/controller/controller_indi.c",
        "src/modules/src/controller/position_controller_indi.c",
    after "src/modules/src/controller/controller_lee.c";
  - `bindings/cffirmware.i`: `#include "controller_indi.h"` and
    `#include "position_controller_indi.h"` after `#include
    "controller_lee.h"` in the `%{ ... %}` block, and `%include
    "controller_indi.h"` and `%include "position_controller_indi.h"` after
    `%include "controller_lee.h"`;
  - then `make bindings_python` (swig 4, gcc -O3 on x86-64, as the stock
    bindings).

The firmware keeps INDI's state in file statics, and `controllerINDIInit`
resets only part of it (its filters and three of its rate vectors: the
previous yaw increment, the outer loop's thrust memory, the desired
attitude stay). A case here starts from boot, so each case runs in a
process of its own, which imports the bindings afresh (all statics zero)
and calls `controllerINDIInit` once, as the firmware does at boot.

For the cases with other gains than the defaults (`--gains`, written to
`indi-gains.csv`), the bindings need a way to set INDI's parameters, which
are file statics: `tools/crazyflie/indi_params.c` includes the two INDI
sources and sets a parameter by name through their own parameter tables.
It was copied to `bindings/indi_params.c` and built in their place:

  - `bindings/setup.py`: "bindings/indi_params.c" in `fw_sources` instead
    of the two INDI sources above, and "src/modules/src/controller" added
    to `include` (after "src/modules/interface/controller");
  - `bindings/cffirmware.i`: the declaration
    `int indiSetParam(const char *name, float value);` after each of the
    two `position_controller_indi.h` lines above.

The default cases record the same numbers with either build.

Use: PYTHONPATH=<that checkout>/build python3 record_indi.py > indi.csv
     PYTHONPATH=<that checkout>/build python3 record_indi.py --gains > indi-gains.csv
"""

import io
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fwrecord as r  # noqa: E402

ABS, VEL, OFF = r.ABS, r.VEL, r.OFF
ATTITUDE = {"roll": ABS, "pitch": ABS, "yaw": ABS}


def q(x):
    """x on a 1/1024 grid, so the CSV stays short and reads back exactly."""
    return round(x * 1024.0) / 1024.0


def level(z=1.0, **extra):
    """A level vehicle at rest at height z: 1 g up on the accelerometer."""
    state = {"pos_z": z}
    sensors = {"acc_z": 1.0}
    state.update({k: v for k, v in extra.items() if not k.startswith(("gyro_", "acc_"))})
    sensors.update({k: v for k, v in extra.items() if k.startswith(("gyro_", "acc_"))})
    return state, sensors


def attitude_case(n, roll=0.0, pitch=0.0, yaw=0.0, sp=(0.0, 0.0, 0.0), thrust=40000.0, modes=None,
                  rates=(0.0, 0.0, 0.0), gyro=(0.0, 0.0, 0.0)):
    """n ticks from boot of a constant state and an attitude setpoint."""
    st, se = level(rpy_r=roll, rpy_p=pitch, rpy_y=yaw, gyro_x=gyro[0], gyro_y=gyro[1], gyro_z=gyro[2])
    sp_d = {"sp_att_r": sp[0], "sp_att_p": sp[1], "sp_att_y": sp[2],
            "sp_rate_r": rates[0], "sp_rate_p": rates[1], "sp_rate_y": rates[2]}
    return [r.tick(t, st, se, sp_d, modes or ATTITUDE, thrust) for t in range(1, n + 1)]


def wobble(t, scale=1.0):
    """A state that moves smoothly: rates, angles and accelerations of a
    vehicle swaying about hover (deg, deg/s, g, m, m/s)."""
    s = t / 1000.0
    roll = scale * 8.0 * math.sin(2 * math.pi * 1.3 * s)
    pitch = scale * -6.0 * math.sin(2 * math.pi * 0.9 * s + 0.5)
    yaw = scale * 20.0 * math.sin(2 * math.pi * 0.3 * s)
    state = {
        "pos_x": q(0.2 * math.sin(2 * math.pi * 0.5 * s)),
        "pos_y": q(-0.15 * math.cos(2 * math.pi * 0.4 * s)),
        "pos_z": q(1.0 + 0.1 * math.sin(2 * math.pi * 0.7 * s)),
        "vel_x": q(0.2 * math.pi * math.cos(2 * math.pi * 0.5 * s)),
        "vel_y": q(0.12 * math.pi * math.sin(2 * math.pi * 0.4 * s)),
        "vel_z": q(0.14 * math.pi * math.cos(2 * math.pi * 0.7 * s)),
        "rpy_r": q(roll), "rpy_p": q(pitch), "rpy_y": q(yaw),
    }
    sensors = {
        "gyro_x": q(scale * 8.0 * 2 * math.pi * 1.3 * math.cos(2 * math.pi * 1.3 * s)),
        "gyro_y": q(scale * 6.0 * 2 * math.pi * 0.9 * math.cos(2 * math.pi * 0.9 * s + 0.5)),
        "gyro_z": q(scale * 20.0 * 2 * math.pi * 0.3 * math.cos(2 * math.pi * 0.3 * s)),
        "acc_x": q(0.05 * math.sin(2 * math.pi * 2.1 * s)),
        "acc_y": q(-0.04 * math.sin(2 * math.pi * 1.7 * s)),
        "acc_z": q(1.0 + 0.08 * math.sin(2 * math.pi * 1.1 * s)),
    }
    return state, sensors


def cases():
    out = []
    # 0: hover from boot, 2 s, full-state setpoint at the vehicle's position
    # while it sways: filters, the actuator model and the yaw increment's
    # memory from rest, the outer loop's thrust memory.
    c = []
    for t in range(1, 2001):
        st, se = wobble(t)
        c.append(r.tick(t, st, se, {"sp_pos_z": 1.0}, r.FULL_STATE))
    out.append(c)
    # 1: a still hover at the setpoint, 300 ticks.
    st, se = level(1.0)
    out.append([r.tick(t, st, se, {"sp_pos_z": 1.0}, r.FULL_STATE) for t in range(1, 151)])
    # 2: attitude setpoint, small errors in all three axes.
    out.append(attitude_case(200, roll=2.0, pitch=-1.5, yaw=3.0, sp=(0.0, 1.0, -2.0)))
    # 3: 100 deg of roll error: the input bound (32000) and large increments.
    out.append(attitude_case(200, roll=-60.0, sp=(40.0, 0.0, 0.0), gyro=(-30.0, 10.0, 5.0)))
    # 4: yaw near +-180: the setpoint at 179 deg, the vehicle at -179 (the
    # firmware does not wrap this error), and a setpoint past 180 (wrapped).
    out.append(attitude_case(200, yaw=-179.0, sp=(0.0, 0.0, 179.0)))
    out.append(attitude_case(200, yaw=178.0, sp=(0.0, 0.0, 541.0)))
    # 6: rate modes: roll and pitch rates, and the yaw rate integrated into
    # the yaw setpoint.
    modes = {"roll": VEL, "pitch": VEL, "yaw": VEL}
    out.append(attitude_case(300, roll=5.0, pitch=-3.0, yaw=10.0, modes=modes, rates=(30.0, -20.0, 45.0),
                             gyro=(5.0, -2.0, 1.0)))
    # 7: thrust under the threshold (300), then at zero, then above it, on
    # ticks the attitude loop skips as well (the setpoint thrust changes at
    # odd ticks).
    c = []
    for t in range(1, 401):
        thrust = 200.0 if t < 101 else (0.0 if t < 201 else (40000.0 if t < 301 else 299.0))
        st, se = level(rpy_r=3.0, rpy_p=2.0, rpy_y=30.0 + 0.05 * t, gyro_x=1.0, gyro_z=-2.0)
        c.append(r.tick(t, st, se, {"sp_att_r": 1.0, "sp_att_y": 10.0}, ATTITUDE, thrust))
    out.append(c)
    # 8: a moving position setpoint (a circle with velocity feed-forward,
    # which the absolute position mode overrides), the vehicle swaying
    # behind it.
    c = []
    for t in range(1, 401):
        s = t / 1000.0
        w = 2 * math.pi * 0.5
        st, se = wobble(t, 0.5)
        sp = {"sp_pos_x": q(0.5 * math.cos(w * s)), "sp_pos_y": q(0.5 * math.sin(w * s)), "sp_pos_z": 1.2,
              "sp_vel_x": q(-0.5 * w * math.sin(w * s)), "sp_vel_y": q(0.5 * w * math.cos(w * s)),
              "sp_att_y": q(30.0 * s)}
        c.append(r.tick(t, st, se, sp, r.FULL_STATE))
    out.append(c)
    # 9: velocity setpoints (x, y, z in velocity mode), yaw held.
    c = []
    vel_modes = {"x": VEL, "y": VEL, "z": VEL, "yaw": ABS}
    for t in range(1, 301):
        st, se = wobble(t, 0.3)
        sp = {"sp_vel_x": 0.5, "sp_vel_y": -0.25, "sp_vel_z": q(0.3 * math.sin(t / 100.0)), "sp_att_y": 5.0}
        c.append(r.tick(t, st, se, sp, vel_modes))
    out.append(c)
    # 10: a far position setpoint: the tilt clamp (10 deg) and the thrust
    # clamp at full scale (60000), then below the vehicle: at zero.
    c = []
    for t in range(1, 301):
        st, se = wobble(t, 0.2)
        target = (3.0, -2.0, 6.0) if t < 151 else (-3.0, 2.0, -5.0)
        sp = {"sp_pos_x": target[0], "sp_pos_y": target[1], "sp_pos_z": target[2]}
        c.append(r.tick(t, st, se, sp, r.FULL_STATE))
    out.append(c)
    # 11: height held by the outer loop (z absolute) with roll and pitch
    # given as angles (x, y disabled), tilted and yawed.
    c = []
    for t in range(1, 201):
        st, se = level(0.8, rpy_r=10.0, rpy_p=-5.0, rpy_y=-120.0, acc_x=0.1, acc_y=0.17, acc_z=0.97,
                       gyro_y=3.0)
        sp = {"sp_pos_z": 1.0, "sp_att_r": -5.0, "sp_att_p": 4.0, "sp_att_y": -100.0}
        c.append(r.tick(t, st, se, sp, {"z": ABS, "roll": ABS, "pitch": ABS, "yaw": ABS}))
    out.append(c)
    # 12: the yaw rate mode from a zero thrust: the yaw setpoint reset to
    # the state's yaw (in degrees) while the thrust is zero, then carried
    # on from there once it rises (at an odd tick), and zero again.
    c = []
    for t in range(1, 301):
        thrust = 0.0 if t < 51 else (35000.0 if t < 201 else 0.0)
        st, se = level(rpy_r=-2.0, rpy_p=1.0, rpy_y=q(-150.0 + 0.1 * t), gyro_z=q(100.0 * math.sin(t / 40.0)))
        sp = {"sp_att_r": 0.5, "sp_rate_y": -60.0}
        c.append(r.tick(t, st, se, sp, {"roll": ABS, "pitch": ABS, "yaw": VEL}, thrust))
    out.append(c)
    return out


# Gains other than the defaults, by the firmware's parameter names (and
# K_thr), set before `controllerINDIInit` so that its filters take the
# cutoffs, as quadframe's `set_gain` does.
ALL_GAINS = {
    "g1_p": 0.005, "g1_q": 0.006, "g1_r": 0.002, "g2": 0.00006,
    "ref_err_p": 4.0, "ref_err_q": 6.0, "ref_err_r": 3.0,
    "ref_rate_p": 20.0, "ref_rate_q": 28.0, "ref_rate_r": 15.0,
    "act_dyn_p": 0.05, "act_dyn_q": 0.02, "act_dyn_r": 0.04,
    "filt_cutoff": 12.0, "filt_cutoff_r": 5.0,
    "K_xi_x": 1.5, "K_xi_y": 0.8, "K_xi_z": 2.0,
    "K_dxi_x": 4.0, "K_dxi_y": 6.0, "K_dxi_z": 3.0,
    "pq_clamping": 20.0, "K_thr": 0.0003,
}
LIMITS = {"thrust_threshold": 30000.0, "bound_ctrl_input": 12000.0}


def gain_cases():
    """Cases with other gains: (gains, ticks)."""
    out = []
    # 0: every gain but the limits changed, a moving position setpoint.
    c = []
    for t in range(1, 401):
        s = t / 1000.0
        st, se = wobble(t, 0.7)
        sp = {"sp_pos_x": q(0.8 * math.sin(2 * math.pi * 0.4 * s)), "sp_pos_y": 0.3, "sp_pos_z": 1.5,
              "sp_att_y": q(-40.0 * s)}
        c.append(r.tick(t, st, se, sp, r.FULL_STATE))
    out.append((ALL_GAINS, c))
    # 1: the threshold and the bound changed: an attitude setpoint 60 deg
    # off in roll with a thrust that crosses 30000 up and down.
    c = []
    for t in range(1, 401):
        thrust = 35000.0 if (t // 50) % 2 == 1 else 25000.0
        st, se = level(rpy_r=-20.0, rpy_p=5.0, rpy_y=-30.0, gyro_x=q(20.0 * math.sin(t / 30.0)))
        c.append(r.tick(t, st, se, {"sp_att_r": 40.0, "sp_att_y": 20.0}, ATTITUDE, thrust))
    out.append((LIMITS, c))
    return out


def run_case(n, with_gains):
    """Runs case n in this process, from boot, and writes its rows."""
    import cffirmware as fw

    gains, ticks = gain_cases()[n] if with_gains else ({}, cases()[n])

    def init():
        for name, value in gains.items():
            assert fw.indiSetParam(name, value) == 1, name
        fw.controllerINDIInit()

    def call(ctrl, control, setpoint, sensors, state, t):
        fw.controllerINDI(control, setpoint, sensors, state, t)

    buf = io.StringIO()
    r.record([ticks], init, call, out=buf)
    rows = buf.getvalue().splitlines()[1:]
    for row in rows:
        sys.stdout.write(str(n) + row[row.index(","):] + "\n")


def main():
    if len(sys.argv) == 3 and sys.argv[1] in ("--case", "--gain-case"):
        run_case(int(sys.argv[2]), sys.argv[1] == "--gain-case")
        return
    with_gains = sys.argv[1:] == ["--gains"]
    sys.stdout.write(",".join(r.HEADER) + "\n")
    sys.stdout.flush()
    count = len(gain_cases()) if with_gains else len(cases())
    flag = "--gain-case" if with_gains else "--case"
    for n in range(count):
        subprocess.run([sys.executable, os.path.abspath(__file__), flag, str(n)], check=True)


if __name__ == "__main__":
    main()
