"""Records a Crazyflie firmware controller's outputs as quadframe test data.

The data are numbers the firmware computed (its Python bindings,
`cffirmware`, built with `make cf2_defconfig && make bindings_python` in a
checkout of bitcraze/crazyflie-firmware); no firmware code is copied. The
tests read the CSV this writes (`crates/sim/src/control/crazyflie/recorded.rs`)
and never need the firmware.

A case is a sequence of stabilizer ticks from a freshly initialised
controller and a zeroed `control_t`, which is kept across the case's ticks
(a tick a controller skips leaves it as it was). Each tick gives the
state, sensors and setpoint in the firmware's own conventions (world z up,
body FLU, angles in deg with pitch negated, gyro in deg/s, acc in g).

Use: PYTHONPATH=<firmware>/build python3 record_<law>.py > data.csv
"""

import math
import sys

import cffirmware as fw

VEC = ("x", "y", "z")
STATE = (
    [("pos_" + a, "position", a) for a in VEC]
    + [("vel_" + a, "velocity", a) for a in VEC]
    + [("rpy_" + a, "attitude", b) for a, b in zip("rpy", ("roll", "pitch", "yaw"))]
    + [("q_" + a, "attitudeQuaternion", a) for a in "wxyz"]
    + [("sacc_" + a, "acc", a) for a in VEC]
)
SENSORS = [("gyro_" + a, "gyro", a) for a in VEC] + [("acc_" + a, "acc", a) for a in VEC]
SETPOINT = (
    [("sp_pos_" + a, "position", a) for a in VEC]
    + [("sp_vel_" + a, "velocity", a) for a in VEC]
    + [("sp_acc_" + a, "acceleration", a) for a in VEC]
    + [("sp_jerk_" + a, "jerk", a) for a in VEC]
    + [("sp_att_" + a, "attitude", b) for a, b in zip("rpy", ("roll", "pitch", "yaw"))]
    + [("sp_rate_" + a, "attitudeRate", b) for a, b in zip("rpy", ("roll", "pitch", "yaw"))]
    + [("sp_q_" + a, "attitudeQuaternion", a) for a in "wxyz"]
)
MODES = ("x", "y", "z", "roll", "pitch", "yaw", "quat")
OUTPUT = (
    ["out_mode", "out_roll", "out_pitch", "out_yaw", "out_thrust"]
    + ["out_thrust_si", "out_tx", "out_ty", "out_tz"]
)
HEADER = (
    ["case", "tick"]
    + [c for c, _, _ in STATE + SENSORS + SETPOINT]
    + ["sp_thrust", "sp_vbody"]
    + ["mode_" + m for m in MODES]
    + OUTPUT
)

ABS, VEL, OFF = fw.modeAbs, fw.modeVelocity, fw.modeDisable


def f32(x):
    """The float32 nearest x, as a Python float (what the struct will hold)."""
    import struct

    return struct.unpack("f", struct.pack("f", float(x)))[0]


def fmt(x):
    """A float32 printed so that it reads back exactly."""
    return repr(f32(x)) if isinstance(x, float) else str(x)


def quat_from_rpy(roll, pitch, yaw):
    """w, x, y, z of the body-to-world rotation for roll, pitch, yaw in deg
    (ZYX, true pitch: nose down positive about y left... as the firmware's
    `rpy2quat` takes them, with pitch in the true, not the legacy, sign)."""
    r, p, y = (math.radians(v) / 2 for v in (roll, pitch, yaw))
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def tick(t, state=None, sensors=None, setpoint=None, modes=None, thrust=0.0, vbody=False):
    """One tick of a case: dicts of column name to value (missing: 0; the
    quaternions default to identity); `modes` maps MODES to ABS/VEL/OFF."""
    return (t, state or {}, sensors or {}, setpoint or {}, modes or {}, thrust, vbody)


FULL_STATE = {"x": ABS, "y": ABS, "z": ABS, "yaw": ABS}


def _fill(obj, spec, values, quat_default):
    for col, field, comp in spec:
        default = 1.0 if (quat_default and col.endswith("q_w")) else 0.0
        setattr(getattr(obj, field), comp, f32(values.get(col, default)))


def record(cases, init, call, out=sys.stdout):
    """Writes the CSV of `cases` (a list of lists of `tick(...)`).
    `init()` makes a fresh controller and returns it (or None for one that
    lives in the firmware's statics); `call(ctrl, control, setpoint,
    sensors, state, tick)` runs one tick."""
    out.write(",".join(HEADER) + "\n")
    for n, ticks in enumerate(cases):
        ctrl = init()
        control = fw.control_t()
        for t, st, se, sp, modes, thrust, vbody in ticks:
            state, sensors, setpoint = fw.state_t(), fw.sensorData_t(), fw.setpoint_t()
            _fill(state, STATE, st, True)
            _fill(sensors, SENSORS, se, False)
            _fill(setpoint, SETPOINT, sp, True)
            setpoint.thrust = f32(thrust)
            setpoint.velocity_body = bool(vbody)
            for m in MODES:
                setattr(setpoint.mode, m, modes.get(m, OFF))
            call(ctrl, control, setpoint, sensors, state, t)
            row = [n, t]
            row += [getattr(getattr(state, f), c) for _, f, c in STATE]
            row += [getattr(getattr(sensors, f), c) for _, f, c in SENSORS]
            row += [getattr(getattr(setpoint, f), c) for _, f, c in SETPOINT]
            row += [setpoint.thrust, int(setpoint.velocity_body)]
            row += [int(getattr(setpoint.mode, m)) for m in MODES]
            # `control_t` is a union: only the fields of its mode are written.
            if control.controlMode == fw.controlModeLegacy:
                row += [0, control.roll, control.pitch, control.yaw, control.thrust, 0.0, 0.0, 0.0, 0.0]
            else:
                row += [int(control.controlMode), 0, 0, 0, 0.0]
                row += [control.thrustSi, control.torqueX, control.torqueY, control.torqueZ]
            out.write(",".join(fmt(v) for v in row) + "\n")
