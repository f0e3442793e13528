"""Records the firmware's Brescianini controller (`controller_brescianini.c`)
as quadframe test data, through its Python bindings
(`controllerBrescianiniInit`, `controllerBrescianini`).

The controller keeps its commands in function statics that its init does
not clear, so each case runs in a forked child of a process that has never
called it: every case starts from boot.

    record_brescianini.py default [DIR]   (the firmware's own build)

writes into DIR (default crates/sim/tests/data/crazyflie):

- `brescianini-boot.csv`: 2000 consecutive ticks from boot (2 s): a
  full-state setpoint flying a circle with its velocity, acceleration and
  yaw rate, the yaw through +-180 deg, and a state that lags it, tilted
  and turning; ticks 1 to 9 run before the first outer tick.
- `brescianini-cases.csv`: runs of 25 ticks from a random start tick, two
  or three outer ticks each, of one kind: hover, small and large attitude
  errors (to 100 deg of roll, upside down, and exactly upside down under a
  setpoint above), moving setpoints, yaw near +-180 deg, high speed (the
  acceleration clamps), thrust saturation (the fair reduction; and tilted
  at the setpoint's height, with nothing to scale back), the rate
  heuristic, yaw rates beyond the rate limit, z disabled for part of a run.
- `brescianini-nan.csv`: 20 ticks from boot, level and at rest below the
  setpoint: a demand straight up that the firmware turns into NaN torques
  (see `vertical_case`).

    record_brescianini.py gains [DIR]     (a build exposing the gains)

writes `brescianini-gains.csv`: a 1000-tick flight from boot and runs of
20 ticks, each with one of GAIN_SETS (case n takes set n % 4), which cover
the mixed and the reduced attitude error, rate commands beyond the limits
(a short tau_rp) and fairness values at and beyond its bounds. The
firmware keeps its `ctrlAtt` parameters (`controller_brescianini.c:54-75`)
in file statics the bindings cannot reach, so this needs a copy of the
firmware built with those seven variables made global (the `static`
dropped from their definitions) and declared `extern float` in
`controller_brescianini.h`, where SWIG gives them as `cffirmware.cvar`.

Use: PYTHONPATH=<firmware>/build python3 tools/crazyflie/record_brescianini.py default|gains [DIR]
"""

import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fwrecord as r  # noqa: E402
import record_lee as lee  # noqa: E402  (its float format and flight helpers)
import cffirmware as fw  # noqa: E402

ABS, VEL, OFF = r.ABS, r.VEL, r.OFF

# The gain sets of brescianini-gains.csv, by the firmware's variable names;
# the Rust test sets the same values (its names: coll_fairness for
# thrust_reduction_fairness).
GAIN_SETS = [
    {"tau_xy": 0.4, "zeta_xy": 0.7, "tau_z": 0.5, "zeta_z": 1.0, "tau_rp": 0.3,
     "mixing_factor": 0.5, "thrust_reduction_fairness": 0.6},
    {"mixing_factor": 0.0},
    {"mixing_factor": 0.3, "thrust_reduction_fairness": 0.0, "tau_rp": 0.05},
    {"thrust_reduction_fairness": 1.5, "tau_xy": 0.25, "zeta_z": 0.6, "mixing_factor": 1.2},
]


def init():
    fw.controllerBrescianiniInit()
    return None


def call(ctrl, control, setpoint, sensors, state, t):
    fw.controllerBrescianini(control, setpoint, sensors, state, t)


def set_gains(gains):
    for name, value in gains.items():
        setattr(fw.cvar, name, r.f32(value))


def record_isolated(cases, out, gains_of=None):
    """Writes the CSV of `cases`, each run in a forked child (with the
    gains `gains_of(n)` set there, if given)."""
    out.write(",".join(r.HEADER) + "\n")
    out.flush()
    for n, ticks in enumerate(cases):
        read_end, write_end = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(read_end)
            with os.fdopen(write_end, "w") as child_out:
                if gains_of is not None:
                    set_gains(gains_of(n))
                # Empty cases before it give this one its number.
                r.record([[]] * n + [ticks], init, call, child_out)
            os._exit(0)
        os.close(write_end)
        with os.fdopen(read_end) as child_in:
            text = child_in.read()
        _, status = os.waitpid(pid, 0)
        if status != 0:
            sys.exit(f"case {n}: the recording child failed ({status})")
        out.write(text.split("\n", 1)[1])


def boot_case(n_ticks):
    """Consecutive ticks from boot, the setpoint updated every 10 ticks."""
    ticks = []
    sp = {}
    for t in range(1, n_ticks + 1):
        time = t / 1000.0
        if t % 10 == 1:
            sp = lee.circle(time, radius=0.8, freq=0.4)
            sp["sp_att_y"] = lee.wrap180(160.0 + 60.0 * time)
            sp["sp_rate_y"] = 60.0
        st = {
            "pos_x": 0.8 * math.cos(0.8 * math.pi * time) - 0.3 * math.exp(-time),
            "pos_y": 0.8 * math.sin(0.8 * math.pi * time) + 0.05 * math.sin(9 * time),
            "pos_z": 1.0 - 0.4 * math.exp(-1.5 * time),
            "vel_x": -0.64 * math.pi * math.sin(0.8 * math.pi * time) + 0.3 * math.exp(-time),
            "vel_y": 0.64 * math.pi * math.cos(0.8 * math.pi * time),
            "vel_z": 0.6 * math.exp(-1.5 * time),
        }
        st.update(lee.attitude(
            20.0 * math.sin(2.5 * time), 12.0 * math.cos(1.7 * time),
            lee.wrap180(150.0 + 55.0 * time + 4 * math.sin(6 * time))))
        se = {
            "gyro_x": 50.0 * math.cos(2.5 * time) + 2.0,
            "gyro_y": -20.0 * math.sin(1.7 * time) - 1.0,
            "gyro_z": 55.0 + 24.0 * math.cos(6 * time),
            "acc_z": 1.0,
        }
        ticks.append(r.tick(t, state=st, sensors=se, setpoint=sp, modes=r.FULL_STATE))
    return ticks


def vertical_case():
    """Level, 0.3 m below the setpoint and at rest: the demand is straight
    up, 13.143333 m/s^2, and normalises to (0, 0, 0.99999994), which is
    3.45e-4 rad from world z, over one arc minute: its tilt axis is the
    normalised zero vector, and the firmware's torques are NaN."""
    st = {"pos_z": 0.5}
    sp = {"sp_pos_z": 0.8}
    return [r.tick(t, state=st, setpoint=sp, modes=r.FULL_STATE) for t in range(1, 21)]


def random_case(rng, kind, length):
    u = rng.uniform
    start = rng.randint(1, 100000)
    ticks = []
    for k, t in enumerate(range(start, start + length)):
        modes = dict(r.FULL_STATE)
        roll, pitch, yaw = u(-10, 10), u(-10, 10), u(-180, 180)
        st = {"pos_x": u(-1, 1), "pos_y": u(-1, 1), "pos_z": u(0, 2),
              "vel_x": u(-1, 1), "vel_y": u(-1, 1), "vel_z": u(-1, 1)}
        sp = {"sp_pos_x": st["pos_x"] + u(-0.3, 0.3), "sp_pos_y": st["pos_y"] + u(-0.3, 0.3),
              "sp_pos_z": st["pos_z"] + u(-0.3, 0.3)}
        se = {"gyro_x": u(-50, 50), "gyro_y": u(-50, 50), "gyro_z": u(-50, 50), "acc_z": 1.0}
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
        elif kind == "upside_down":
            roll, pitch = 180.0 + u(-20, 20), u(-20, 20)
        elif kind == "moving":
            sp.update({"sp_vel_" + a: u(-3, 3) for a in "xyz"})
            sp.update({"sp_acc_" + a: u(-5, 5) for a in "xyz"})
            sp["sp_rate_y"] = u(-200, 200)
        elif kind == "yaw180":
            yaw = rng.choice((-1, 1)) * u(178.0, 180.0)
            sp_yaw = -math.copysign(u(178.0, 180.0), yaw)
            sp["sp_rate_y"] = u(-30, 30)
        elif kind == "fast":
            st.update({"vel_" + a: u(-25, 25) for a in "xyz"})
            sp.update({"sp_vel_" + a: u(-25, 25) for a in "xyz"})
            sp.update({"sp_pos_" + a: st["pos_" + a] + u(-20, 20) for a in "xyz"})
        elif kind == "saturated":
            # A collective above 18 m/s^2: a steep climb, or a tilt.
            sp["sp_acc_z"] = u(0, 12)
            sp["sp_pos_z"] = st["pos_z"] + u(0, 2)
            sp["sp_acc_x"] = u(-10, 10)
            roll, pitch = u(-60, 60), u(-60, 60)
        elif kind == "tilted_at_height":
            # Tilted past 57 deg at the setpoint's height with a tiny
            # horizontal error: the collective g / R22 exceeds 18 m/s^2 and
            # the demand to scale back is under 1e-6 (m/s^2)^2 (r = 0).
            roll, pitch = rng.choice((-1, 1)) * u(60, 80), u(-5, 5)
            st.update(vel_x=0.0, vel_y=0.0, vel_z=0.0)
            sp = {"sp_pos_x": st["pos_x"] + u(-4e-5, 4e-5), "sp_pos_y": st["pos_y"],
                  "sp_pos_z": st["pos_z"]}
        elif kind == "heuristic":
            # Turning fast, to 1700 deg/s (30 rad/s), against the command.
            roll, pitch = u(-40, 40), u(-40, 40)
            se.update(gyro_x=u(-1700, 1700), gyro_y=u(-1700, 1700), gyro_z=u(-600, 600))
            sp_yaw = yaw + u(-170, 170)
        elif kind == "rate_limited":
            # Yaw rates beyond the 10 rad/s limit: the command is scaled.
            sp["sp_rate_y"] = rng.choice((-1, 1)) * u(400, 2000)
            sp_yaw = yaw + u(-180, 180)
        elif kind == "flipped":
            # Exactly upside down at the setpoint: the demand is g straight
            # up, which normalises to exactly (0, 0, 1), and the thrust must
            # turn by 180 deg.
            roll, pitch = 180.0, 0.0
            st.update(vel_x=0.0, vel_y=0.0, vel_z=0.0)
            sp = {"sp_pos_x": st["pos_x"], "sp_pos_y": st["pos_y"], "sp_pos_z": st["pos_z"]}
            se.update(gyro_x=0.0, gyro_y=0.0, gyro_z=0.0)
        elif kind == "zdisable":
            # z disabled in the first half: zero output, the loops still run.
            if k < length // 2:
                modes["z"] = OFF
        sp["sp_att_y"] = lee.wrap180(sp_yaw)
        st.update(lee.attitude(roll, pitch, yaw))
        ticks.append(r.tick(t, state=st, sensors=se, setpoint=sp, modes=modes))
    return ticks


KINDS = ("hover", "small", "large", "upside_down", "flipped", "moving", "yaw180",
         "fast", "saturated", "tilted_at_height", "heuristic", "rate_limited", "zdisable")


def main():
    what = sys.argv[1] if len(sys.argv) > 1 else "default"
    out_dir = sys.argv[2] if len(sys.argv) > 2 else "crates/sim/tests/data/crazyflie"
    if what == "default":
        with open(os.path.join(out_dir, "brescianini-boot.csv"), "w") as out:
            record_isolated([boot_case(2000)], out)
        rng = random.Random(2018)
        cases = [random_case(rng, kind, 25) for _ in range(9) for kind in KINDS]
        with open(os.path.join(out_dir, "brescianini-cases.csv"), "w") as out:
            record_isolated(cases, out)
        with open(os.path.join(out_dir, "brescianini-nan.csv"), "w") as out:
            record_isolated([vertical_case()], out)
    elif what == "gains":
        if not hasattr(getattr(fw, "cvar", None), "mixing_factor"):
            sys.exit("this build of the bindings does not expose the ctrlAtt gains")
        rng = random.Random(2013)
        # Case n (from 1) is of kind n // 4 and takes set n % 4: each kind
        # with each set.
        cases = [boot_case(1000)] + [
            random_case(rng, KINDS[(n // 4) % len(KINDS)], 20) for n in range(1, 1 + 4 * len(KINDS))
        ]
        with open(os.path.join(out_dir, "brescianini-gains.csv"), "w") as out:
            record_isolated(cases, out, lambda n: GAIN_SETS[n % len(GAIN_SETS)])
    else:
        sys.exit(f"unknown recording {what!r}: default or gains")


if __name__ == "__main__":
    main()
