//! The power distribution against the firmware's own outputs
//! (`tests/data/crazyflie/power.csv`, `tools/crazyflie/record_power.py`):
//! legacy and force/torque mixing, the cap, the battery compensation.

use super::*;
use crate::control::crazyflie::Vec3;

const RECORDED: &str = include_str!("../../../tests/data/crazyflie/power.csv");

/// PWM within two counts of the firmware's (the tolerance): the
/// compensation's cube roots may differ in the last bit between libms.
const PWM_COUNTS: i32 = 2;

struct Row {
    line: usize,
    control: Option<Control>,
    vbat: f32,
    uncapped: [i32; 4],
    pwm: [u16; 4],
    capped: bool,
    compensated: [i32; 4],
    compensated_pwm: [u16; 4],
    compensated_capped: bool,
}

fn rows() -> Vec<Row> {
    let mut reader = csv::Reader::from_reader(RECORDED.as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    reader
        .records()
        .enumerate()
        .map(|(i, record)| {
            let record = record.unwrap();
            let f = |name: &str| -> f32 { record[col(name)].parse().unwrap() };
            let int = |name: &str| -> i32 { record[col(name)].parse().unwrap() };
            let four = |prefix: &str| [1, 2, 3, 4].map(|m| int(&format!("{prefix}{m}")));
            let control = match &record[col("mode")] {
                "legacy" => Some(Control::Legacy {
                    roll: int("roll") as i16,
                    pitch: int("pitch") as i16,
                    yaw: int("yaw") as i16,
                    thrust: f("thrust"),
                }),
                "force_torque" => Some(Control::ForceTorque {
                    thrust_si: f("thrust_si"),
                    torque: Vec3::new(f("tx"), f("ty"), f("tz")),
                }),
                _ => None,
            };
            Row {
                line: i + 2,
                control,
                vbat: f("vbat"),
                uncapped: four("u"),
                pwm: four("pwm").map(|v| v as u16),
                capped: int("capped") == 1,
                compensated: four("b"),
                compensated_pwm: four("bpwm").map(|v| v as u16),
                compensated_capped: int("bcapped") == 1,
            }
        })
        .collect()
}

fn within(ours: [i32; 4], theirs: [i32; 4], counts: i32) -> bool {
    ours.iter()
        .zip(theirs)
        .all(|(a, b)| (a - b).abs() <= counts)
}

#[test]
fn the_mixers_give_the_firmwares_uncapped_counts_exactly() {
    let rows = rows();
    let (mut legacy, mut torque) = (0, 0);
    for row in &rows {
        let Some(control) = row.control else { continue };
        assert_eq!(
            distribute(&control),
            row.uncapped,
            "line {}: {control:?}",
            row.line
        );
        match control {
            Control::Legacy { .. } => legacy += 1,
            Control::ForceTorque { .. } => torque += 1,
        }
    }
    assert!(
        legacy >= 90 && torque >= 80,
        "{legacy} legacy, {torque} force/torque rows"
    );
}

#[test]
fn the_cap_gives_the_firmwares_pwm_and_flag_exactly() {
    let rows = rows();
    assert!(rows.iter().filter(|r| r.capped).count() >= 10);
    for row in &rows {
        assert_eq!(
            cap(row.uncapped, IDLE_THRUST),
            (row.pwm, row.capped),
            "line {}",
            row.line
        );
        assert_eq!(
            cap(row.compensated, IDLE_THRUST),
            (row.compensated_pwm, row.compensated_capped),
            "line {}",
            row.line
        );
    }
}

#[test]
fn the_battery_compensation_gives_the_firmwares_pwm_within_two_counts() {
    let mut exact = 0;
    let rows = rows();
    for row in &rows {
        let ours = compensate(row.uncapped, row.vbat);
        assert!(
            within(ours, row.compensated, PWM_COUNTS),
            "line {}: {ours:?} against {:?} at {} V",
            row.line,
            row.compensated,
            row.vbat
        );
        exact += usize::from(ours == row.compensated);
        let (pwm, capped) = cap(ours, IDLE_THRUST);
        let theirs = row.compensated_pwm.map(i32::from);
        assert!(
            within(pwm.map(i32::from), theirs, PWM_COUNTS),
            "line {}",
            row.line
        );
        assert_eq!(capped, row.compensated_capped, "line {}", row.line);
    }
    // Same libm, same order of operations: all but none differ.
    assert_eq!(exact, rows.len());
}

#[test]
fn the_cap_takes_the_excess_from_every_motor_and_keeps_the_differences() {
    let (pwm, capped) = cap([70_000, 66_000, 65_000, 10_000], 0);
    assert!(capped);
    assert_eq!(pwm, [65_535, 61_535, 60_535, 5_535]);
    // At full scale exactly nothing is taken; below 0 a motor stops.
    assert_eq!(cap([65_535, 0, -3, 12], 0), ([65_535, 0, 0, 12], false));
    // An idle thrust (a brushless build's) holds every motor above it.
    assert_eq!(
        cap([100, 5_000, -3, 40_000], 3_000),
        ([3_000, 5_000, 3_000, 40_000], false)
    );
}

#[test]
fn the_battery_filter_relaxes_from_four_point_two_volts() {
    let mut battery = BatteryFilter::default();
    assert_eq!(battery.update(4.2), 4.2);
    let mut v = 0.0;
    for _ in 0..1000 {
        v = battery.update(3.7);
    }
    // 0.99^1000 = 4.3e-5 of the 0.5 V step left.
    assert!((v - 3.7).abs() < 1e-4, "{v}");
    let mut one = BatteryFilter::default();
    assert_eq!(one.update(3.7), 4.2 + 0.01 * (3.7 - 4.2));
}

#[test]
fn the_pwm_map_is_affine_inside_its_range_and_clamped_outside() {
    let gym = PwmMap::default();
    assert_eq!(gym, PwmMap::GYM);
    assert_eq!(gym.rpm(40_000), (0.2685 * 40_000.0 + 4070.3, false));
    assert_eq!(gym.rpm(0), (0.2685 * 20_000.0 + 4070.3, true));
    assert!(gym.rpm(20_000).1);
    assert_eq!(gym.rpm(65_535), (0.2685 * 65_535.0 + 4070.3, true));
    let swarm = PwmMap::CRAZYSWARM2;
    assert_eq!(swarm.rpm(30_000), (0.326536 * 30_000.0 + 3374.95, false));
    // quadframe's hover speed at 0.027 kg, 14,480 rpm, is PWM 38,770 on gym's map.
    let hover = gym.pwm_for(14_480.0);
    assert!((hover - 38_770.0).abs() < 1.0, "{hover}");
    assert!((gym.rpm(hover.round() as u16).0 - 14_480.0).abs() < 0.2685);
}

#[test]
fn the_constants_are_the_firmwares_to_f32_precision() {
    // The cf2 platform's values as its source writes them (as f64 here,
    // each then rounded to f32 as the C compiler rounds the literal).
    assert_eq!(ARM_LENGTH, 0.046_f64 as f32);
    assert_eq!(THRUST_MAX, 0.12_f64 as f32);
    assert_eq!(THRUST2TORQUE, 0.006_992_894_899_247_056_5_f64 as f32);
    assert_eq!(THRUST_MIN, 0.012_817_578_393_224_994_f64 as f32);
    let firmware = [
        -0.024_765_379_159_584_03_f64,
        0.065_237_935_275_194_85,
        -0.026_792_504_967_750_107,
        0.006_776_789_303_971_145,
    ];
    assert_eq!(VMOTOR2THRUST, firmware.map(|c| c as f32));
}
