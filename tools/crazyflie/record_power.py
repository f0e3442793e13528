"""Records the Crazyflie firmware's power distribution as quadframe test data.

The numbers come from the firmware itself: `powerDistribution` and
`powerDistributionCap` through its Python bindings (`cffirmware`, built with
`make cf2_defconfig && make bindings_python`), and its battery compensation
(`motorsCompensateBatteryVoltage`, `drivers/src/motors.c`, which the
bindings do not wrap) compiled at record time from the checkout named by
`CF_FIRMWARE` (default /work/cf) into a temporary shared library. No
firmware code is copied into quadframe: the tests read only the CSV this
writes (`crates/sim/src/control/crazyflie/power_tests.rs`).

Each row is one control_t through the firmware's motor path:
`powerDistribution` -> uncapped counts u1..u4; `powerDistributionCap` of
those -> pwm1..pwm4 and `capped`; the compensation of u1..u4 at `vbat` ->
b1..b4, and `powerDistributionCap` of those -> bpwm1..bpwm4 and `bcapped`.
Rows of mode `cap` give u1..u4 directly (no control_t).

Use: PYTHONPATH=/work/cf/build python3 record_power.py > power.csv
"""

import ctypes
import os
import random
import re
import struct
import subprocess
import sys
import tempfile

import cffirmware as fw

FIRMWARE = os.environ.get("CF_FIRMWARE", "/work/cf")


def f32(x):
    """The float32 nearest x, as a Python float."""
    return struct.unpack("f", struct.pack("f", float(x)))[0]


def fmt(x):
    return repr(f32(x)) if isinstance(x, float) else str(x)


def compensation():
    """The firmware's `motorsCompensateBatteryVoltage`, compiled from its own
    source with the cf2 platform's configuration, as a ctypes function
    (thrust counts, supply voltage) -> float."""
    src = open(os.path.join(FIRMWARE, "src/drivers/src/motors.c")).read()
    start = src.index("float motorsCompensateBatteryVoltage(uint32_t id, float iThrust, float supplyVoltage)\n{")
    end = re.compile(r"^}\n", re.M).search(src, start).end()
    harness = (
        '#include "autoconf.h"\n'
        "#include <math.h>\n#include <stdint.h>\n"
        "#define ASSERT(e) ((void)0)\n#define NBR_OF_MOTORS 4\n"
        '#include "platform_defaults.h"\n' + src[start:end]
    )
    tmp = tempfile.mkdtemp()
    c, so = os.path.join(tmp, "comp.c"), os.path.join(tmp, "comp.so")
    open(c, "w").write(harness)
    subprocess.run(
        [
            "gcc", "-O2", "-shared", "-fPIC", "-o", so, c, "-lm",
            "-I" + os.path.join(FIRMWARE, "build/include/generated"),
            "-I" + os.path.join(FIRMWARE, "src/platform/interface"),
        ],
        check=True,
    )
    lib = ctypes.CDLL(so)
    f = lib.motorsCompensateBatteryVoltage
    f.restype = ctypes.c_float
    f.argtypes = [ctypes.c_uint32, ctypes.c_float, ctypes.c_float]
    return f


COMPENSATE = compensation()

HEADER = (
    ["mode", "thrust", "roll", "pitch", "yaw", "thrust_si", "tx", "ty", "tz", "vbat"]
    + ["u%d" % i for i in range(1, 5)]
    + ["pwm%d" % i for i in range(1, 5)]
    + ["capped"]
    + ["b%d" % i for i in range(1, 5)]
    + ["bpwm%d" % i for i in range(1, 5)]
    + ["bcapped"]
)


def through(u, vbat):
    """The cap of u, the compensation of u at vbat and its cap, as columns."""
    unc = fw.motors_thrust_uncapped_t()
    unc.motors.m1, unc.motors.m2, unc.motors.m3, unc.motors.m4 = u
    pwm = fw.motors_thrust_pwm_t()
    capped = fw.powerDistributionCap(unc, pwm)
    row = list(u) + [pwm.motors.m1, pwm.motors.m2, pwm.motors.m3, pwm.motors.m4, int(capped)]
    # As the stabilizer stores it: a float assigned to an int32_t.
    b = [int(COMPENSATE(i, float(x), f32(vbat))) for i, x in enumerate(u)]
    bunc = fw.motors_thrust_uncapped_t()
    bunc.motors.m1, bunc.motors.m2, bunc.motors.m3, bunc.motors.m4 = b
    bpwm = fw.motors_thrust_pwm_t()
    bcapped = fw.powerDistributionCap(bunc, bpwm)
    row += b + [bpwm.motors.m1, bpwm.motors.m2, bpwm.motors.m3, bpwm.motors.m4, int(bcapped)]
    return row


def legacy(thrust, roll, pitch, yaw, vbat):
    c = fw.control_t()
    c.controlMode = fw.controlModeLegacy
    c.thrust, c.roll, c.pitch, c.yaw = f32(thrust), roll, pitch, yaw
    unc = fw.motors_thrust_uncapped_t()
    fw.powerDistribution(c, unc)
    u = (unc.motors.m1, unc.motors.m2, unc.motors.m3, unc.motors.m4)
    return ["legacy", c.thrust, roll, pitch, yaw, 0.0, 0.0, 0.0, 0.0, f32(vbat)] + through(u, vbat)


def force_torque(thrust_si, tx, ty, tz, vbat):
    c = fw.control_t()
    c.controlMode = fw.controlModeForceTorque
    c.thrustSi, c.torqueX, c.torqueY, c.torqueZ = f32(thrust_si), f32(tx), f32(ty), f32(tz)
    unc = fw.motors_thrust_uncapped_t()
    fw.powerDistribution(c, unc)
    u = (unc.motors.m1, unc.motors.m2, unc.motors.m3, unc.motors.m4)
    row = ["force_torque", 0.0, 0, 0, 0, c.thrustSi, c.torqueX, c.torqueY, c.torqueZ, f32(vbat)]
    return row + through(u, vbat)


def cap(u, vbat):
    return ["cap", 0.0, 0, 0, 0, 0.0, 0.0, 0.0, 0.0, f32(vbat)] + through(u, vbat)


def main():
    rng = random.Random(23)
    rows = []
    # Legacy: hover, each axis alone (odd and negative commands: the halving
    # truncates toward zero), the int16 extremes, zero thrust (negative
    # motors), full thrust with attitude (capping).
    for args in [
        (36000.0, 0, 0, 0),
        (36000.0, 1001, 0, 0),
        (36000.0, -1001, 0, 0),
        (36000.0, 0, 777, 0),
        (36000.0, 0, -777, 0),
        (36000.0, 0, 0, 5000),
        (36000.0, 0, 0, -5000),
        (0.0, 0, 0, 0),
        (0.0, 3001, -2001, 1001),
        (65535.0, 0, 0, 0),
        (65535.0, 2000, 0, 0),
        (60000.0, 32767, 32767, 32767),
        (60000.0, -32768, -32768, -32768),
        (20000.0, 32767, -32768, 0),
        (12345.678, 101, -303, 55),
        (64000.5, 3001, 1999, -2500),
    ]:
        for vbat in (4.2, 3.7):
            rows.append(legacy(*args, vbat))
    for _ in range(60):
        rows.append(
            legacy(
                rng.uniform(0, 65535),
                rng.randint(-12000, 12000),
                rng.randint(-12000, 12000),
                rng.randint(-12000, 12000),
                rng.choice((4.2, 4.0, 3.7, 3.3, 3.0)),
            )
        )
    # Force/torque: hover of a 29 g vehicle, each axis alone, negative
    # forces (clipped to zero), past full scale (capped), below the thrust
    # curve's minimum (compensated to zero).
    for args in [
        (0.2845, 0.0, 0.0, 0.0),
        (0.2845, 1e-3, 0.0, 0.0),
        (0.2845, -1e-3, 0.0, 0.0),
        (0.2845, 0.0, 1e-3, 0.0),
        (0.2845, 0.0, -1e-3, 0.0),
        (0.2845, 0.0, 0.0, 1e-4),
        (0.2845, 0.0, 0.0, -1e-4),
        (0.0, 0.0, 0.0, 0.0),
        (0.02, 2e-3, -1e-3, 5e-5),
        (0.48, 0.0, 0.0, 0.0),
        (0.46, 2e-3, 1e-3, 0.0),
        (0.7, 0.0, 0.0, 0.0),
        (0.04, 0.0, 0.0, 0.0),
        (0.3, 5e-3, 5e-3, 5e-4),
    ]:
        for vbat in (4.2, 3.7):
            rows.append(force_torque(*args, vbat))
    for _ in range(60):
        rows.append(
            force_torque(
                rng.uniform(0, 0.5),
                rng.uniform(-4e-3, 4e-3),
                rng.uniform(-4e-3, 4e-3),
                rng.uniform(-4e-4, 4e-4),
                rng.choice((4.2, 4.0, 3.7, 3.3, 3.0, 2.5)),
            )
        )
    # The cap alone: none over, one over, all over, negatives, the battery
    # below 2 V (the compensation stops the motors).
    for u, vbat in [
        ((0, 0, 0, 0), 4.2),
        ((65535, 65535, 65535, 65535), 4.2),
        ((65536, 100, 0, -5), 4.2),
        ((70000, 66000, 65000, 10000), 4.2),
        ((-1, -70000, 3, 65535), 4.2),
        ((120000, 130000, 125000, 140000), 3.8),
        ((40000, 40000, 40000, 40000), 1.9),
        ((40000, 40000, 40000, 40000), 2.0),
        ((6000, 7000, 7100, 7200), 4.2),
    ]:
        rows.append(cap(u, vbat))
    out = sys.stdout
    out.write(",".join(HEADER) + "\n")
    for row in rows:
        out.write(",".join(fmt(v) for v in row) + "\n")


if __name__ == "__main__":
    main()
