//! Bad `[controller]` and `[vehicle] spin` input for each firmware law
//! (`crazyflie-*`): refused with the file, line and field, read through
//! the library, and for one case per law through the real binary (exit 2,
//! nothing written).

use crate::common;

use common::{accepted, refused_parse, refused_scenario};

/// A firmware law flying a hover 1 m up: line 5 is its `type`, line 6 the
/// key a case adds (`LINE`).
const BASE: &str = "duration = 0.2\n\
[vehicle]\n\
spin = \"crazyflie\"\n\
[controller]\n\
type = \"LAW\"\n\
LINE\n\
[reference]\n\
type = \"setpoint\"\n\
position = [0, 0, -1]\n";

/// Each law with a three-axis gain (its own, or the stabilizer's
/// `gyro_bias` where all its gains are one number) and one of its one-axis
/// gains.
const LAWS: [(&str, &str, &str); 5] = [
    ("crazyflie-pid", "pos_kp", "roll_limit"),
    ("crazyflie-mellinger", "gyro_bias", "kp_xy"),
    ("crazyflie-lee", "kpos_p", "mass"),
    ("crazyflie-brescianini", "gyro_bias", "tau_xy"),
    ("crazyflie-indi", "g1", "g2"),
];

/// The file for `law` with `line` in its `[controller]` table (line 6).
fn with(law: &str, line: &str) -> String {
    BASE.replace("LAW", law).replace("LINE", line)
}

#[test]
fn each_firmware_law_takes_its_own_gains_and_settings() {
    // The base the bad cases edit is good, for every law, with a gain of
    // each shape and a setting.
    for (law, _, one) in LAWS {
        accepted(&with(law, "rate = 1000"));
        accepted(&with(law, "gyro_cutoff = 40\nbattery_voltage = 3.9"));
        let own = one;
        let scenario = accepted(&with(law, &format!("{own} = 0.5")));
        assert_eq!(scenario.spec().controller.unwrap().law.name(), law);
    }
    accepted(&with("crazyflie-pid", "pos_kp = [2, 2, 1.5]"));
}

#[test]
fn an_unknown_gain_is_named_with_the_laws_fields() {
    for (law, _, _) in LAWS {
        refused_parse(
            &with(law, "kq = 1"),
            &[
                "bad.toml:6:",
                "`controller.kq`",
                "unknown field",
                law,
                "gyro_cutoff",
            ],
        );
        // Another law's gain is unknown to this one.
        let foreign = if law == "crazyflie-pid" {
            "kp_xy"
        } else {
            "vel_kp"
        };
        refused_parse(
            &with(law, &format!("{foreign} = 1")),
            &["bad.toml:6:", &format!("`controller.{foreign}`"), law],
        );
    }
}

#[test]
fn a_gain_of_the_wrong_shape_is_refused() {
    for (law, three, one) in LAWS {
        refused_parse(
            &with(law, &format!("{three} = [1, 2]")),
            &[
                "bad.toml:6:",
                &format!("`controller.{three}`"),
                "a number or an array of 3 numbers",
                "an array of 2 entries",
            ],
        );
        refused_parse(
            &with(law, &format!("{one} = [1, 2, 3]")),
            &[
                "bad.toml:6:",
                &format!("`controller.{one}`"),
                "expected a number",
                "an array of 3 entries",
            ],
        );
        refused_parse(
            &with(law, &format!("{one} = \"fast\"")),
            &["bad.toml:6:", &format!("`controller.{one}`"), "a string"],
        );
        refused_parse(
            &with(law, "gyro_bias = [1, 2, \"x\"]"),
            &["bad.toml:6:", "`controller.gyro_bias`", "not a number"],
        );
    }
}

#[test]
fn a_gain_or_setting_that_is_not_finite_is_refused() {
    for (law, three, one) in LAWS {
        for line in [
            format!("{one} = nan"),
            format!("{one} = inf"),
            format!("{three} = [1, -inf, 1]"),
            "acc_noise = nan".to_string(),
        ] {
            let field = line.split(' ').next().unwrap();
            refused_parse(
                &with(law, &line),
                &["bad.toml:6:", &format!("`controller.{field}`"), "finite"],
            );
        }
    }
}

#[test]
fn a_setting_out_of_its_bound_is_refused() {
    for (law, _, _) in LAWS {
        for (line, field, needle) in [
            (
                "gyro_cutoff = 600",
                "gyro_cutoff",
                "more than the 499 Hz accepted",
            ),
            ("acc_cutoff = -1", "acc_cutoff", "must not be negative"),
            ("battery_voltage = 6", "battery_voltage", "5 V"),
            ("pwm_max = 70000", "pwm_max", "65535"),
            ("gyro_noise = -0.1", "gyro_noise", "must not be negative"),
            ("acc_bias = [0, 0, 200]", "acc_bias", "axis"),
        ] {
            refused_parse(
                &with(law, line),
                &["bad.toml:6:", &format!("`controller.{field}`"), needle],
            );
        }
    }
}

#[test]
fn a_rate_other_than_the_main_loops_is_refused() {
    for (law, _, _) in LAWS {
        for rate in ["500", "999", "2000", "\"continuous\""] {
            refused_parse(
                &with(law, &format!("rate = {rate}")),
                &[
                    "bad.toml:6:8",
                    "`controller.rate`",
                    law,
                    "runs at 1000 Hz only",
                ],
            );
        }
    }
}

#[test]
fn a_firmware_law_on_rotors_of_the_reports_spin_or_an_unknown_spin_is_refused() {
    for (law, _, _) in LAWS {
        let file = with(law, "");
        refused_parse(
            &file.replace("spin = \"crazyflie\"", "spin = \"report\""),
            &["bad.toml:3:8", "`vehicle.spin`", law, "\"crazyflie\""],
        );
        refused_parse(
            &file.replace("spin = \"crazyflie\"", "spin = \"ccw\""),
            &[
                "bad.toml:3:8",
                "`vehicle.spin`",
                "unknown rotor spin \"ccw\"",
            ],
        );
        // Left out, the spin is the law's.
        accepted(&file.replace("spin = \"crazyflie\"\n", ""));
    }
}

#[test]
fn the_binary_exits_2_on_bad_firmware_input_and_writes_nothing() {
    // One case of each kind, spread over the five laws, through the real
    // binary with an output asked for.
    let cases: [(String, &[&str]); 7] = [
        (
            with("crazyflie-pid", "pos_kq = 1"),
            &["bad.toml:6:", "`controller.pos_kq`", "crazyflie-pid"],
        ),
        (
            with("crazyflie-mellinger", "kp_xy = [1, 2, 3]"),
            &["bad.toml:6:", "`controller.kp_xy`", "an array of 3 entries"],
        ),
        (
            with("crazyflie-lee", "kpos_p = [1, nan, 1]"),
            &["bad.toml:6:", "`controller.kpos_p`", "finite"],
        ),
        (
            with("crazyflie-brescianini", "gyro_cutoff = 600"),
            &["bad.toml:6:", "`controller.gyro_cutoff`", "499 Hz"],
        ),
        (
            with("crazyflie-indi", "rate = 500"),
            &["bad.toml:6:8", "`controller.rate`", "crazyflie-indi"],
        ),
        (
            with("crazyflie-pid", "").replace("spin = \"crazyflie\"", "spin = \"report\""),
            &["bad.toml:3:8", "`vehicle.spin`", "crazyflie-pid"],
        ),
        (
            with("crazyflie-lee", "").replace("spin = \"crazyflie\"", "spin = \"cw\""),
            &["bad.toml:3:8", "`vehicle.spin`", "\"cw\""],
        ),
    ];
    for (body, needles) in &cases {
        refused_scenario(body, &["--csv", "out.csv"], needles);
    }
}
