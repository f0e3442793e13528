//! Outputs of the firmware's own controllers, recorded through its Python
//! bindings (`tools/crazyflie/fwrecord.py`), read back for the tests: each
//! case is a run of ticks from a fresh controller, and each of this
//! project's controllers must give the same commands to float32 roundoff.

use nalgebra::Quaternion;

use super::{AxisMode, Control, Firmware, FwState, Modes, Sensors, Setpoint, Vec3};

/// One recorded tick: what the controller was given and what it wrote.
#[derive(Debug, Clone)]
pub(crate) struct Tick {
    /// Stabilizer tick.
    pub tick: u32,
    /// The state estimate.
    pub state: FwState,
    /// The sensor readings.
    pub sensors: Sensors,
    /// The setpoint.
    pub setpoint: Setpoint,
    /// The firmware's `control_t` after the call.
    pub expected: Control,
}

/// The cases of a recording, each a run of ticks from a fresh controller.
pub(crate) fn cases(text: &str) -> Vec<Vec<Tick>> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().expect("a header row").clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("recording has no column {name}"))
    };
    let mut out: Vec<Vec<Tick>> = Vec::new();
    let mut last_case = None;
    for (line, record) in reader.records().enumerate() {
        let record = record.expect("a well-formed row");
        let num = |name: &str| -> f32 {
            let text = &record[col(name)];
            text.parse()
                .unwrap_or_else(|_| panic!("row {}: {name} = {text:?} is no number", line + 2))
        };
        let v3 = |prefix: &str, axes: [&str; 3]| {
            Vec3::new(
                num(&format!("{prefix}{}", axes[0])),
                num(&format!("{prefix}{}", axes[1])),
                num(&format!("{prefix}{}", axes[2])),
            )
        };
        let quat = |prefix: &str| {
            Quaternion::new(
                num(&format!("{prefix}w")),
                num(&format!("{prefix}x")),
                num(&format!("{prefix}y")),
                num(&format!("{prefix}z")),
            )
        };
        let mode = |name: &str| match num(&format!("mode_{name}")) as i32 {
            0 => AxisMode::Disable,
            1 => AxisMode::Absolute,
            2 => AxisMode::Velocity,
            other => panic!("row {}: mode_{name} = {other}", line + 2),
        };
        const XYZ: [&str; 3] = ["x", "y", "z"];
        const RPY: [&str; 3] = ["r", "p", "y"];
        let tick = Tick {
            tick: num("tick") as u32,
            state: FwState {
                position: v3("pos_", XYZ),
                velocity: v3("vel_", XYZ),
                attitude: v3("rpy_", RPY),
                quaternion: quat("q_"),
                acc: v3("sacc_", XYZ),
            },
            sensors: Sensors {
                gyro: v3("gyro_", XYZ),
                acc: v3("acc_", XYZ),
            },
            setpoint: Setpoint {
                attitude: v3("sp_att_", RPY),
                attitude_rate: v3("sp_rate_", RPY),
                quaternion: quat("sp_q_"),
                thrust: num("sp_thrust"),
                position: v3("sp_pos_", XYZ),
                velocity: v3("sp_vel_", XYZ),
                acceleration: v3("sp_acc_", XYZ),
                jerk: v3("sp_jerk_", XYZ),
                velocity_body: num("sp_vbody") != 0.0,
                mode: Modes {
                    x: mode("x"),
                    y: mode("y"),
                    z: mode("z"),
                    roll: mode("roll"),
                    pitch: mode("pitch"),
                    yaw: mode("yaw"),
                    quat: mode("quat"),
                },
            },
            expected: match num("out_mode") as i32 {
                0 => Control::Legacy {
                    roll: num("out_roll") as i16,
                    pitch: num("out_pitch") as i16,
                    yaw: num("out_yaw") as i16,
                    thrust: num("out_thrust"),
                },
                1 => Control::ForceTorque {
                    thrust_si: num("out_thrust_si"),
                    torque: v3("out_t", XYZ),
                },
                other => panic!("row {}: out_mode = {other}", line + 2),
            },
        };
        let case = num("case") as u32;
        if last_case != Some(case) {
            out.push(Vec::new());
            last_case = Some(case);
        }
        out.last_mut().expect("a case").push(tick);
    }
    out
}

/// Whether `got` is `want` to float32 roundoff: legacy attitude commands
/// within one count, thrusts and torques within 1e-5 relative (with a
/// floor of 1e-9 in their unit for values at zero).
pub(crate) fn close(got: &Control, want: &Control) -> bool {
    let near = |a: f32, b: f32| (a - b).abs() <= 1e-5 * a.abs().max(b.abs()) + 1e-9;
    match (got, want) {
        (
            Control::Legacy {
                roll,
                pitch,
                yaw,
                thrust,
            },
            Control::Legacy {
                roll: r,
                pitch: p,
                yaw: y,
                thrust: t,
            },
        ) => {
            let count = |a: i16, b: i16| (i32::from(a) - i32::from(b)).abs() <= 1;
            count(*roll, *r) && count(*pitch, *p) && count(*yaw, *y) && near(*thrust, *t)
        }
        (
            Control::ForceTorque { thrust_si, torque },
            Control::ForceTorque {
                thrust_si: t,
                torque: q,
            },
        ) => near(*thrust_si, *t) && (0..3).all(|i| near(torque[i], q[i])),
        _ => false,
    }
}

/// Runs every case of `text` through a fresh `F` and panics at the first
/// tick whose command differs from the firmware's, naming the case and
/// tick. Returns the number of ticks checked.
pub(crate) fn check<F: Firmware>(text: &str) -> usize {
    let mut checked = 0;
    for (n, case) in cases(text).iter().enumerate() {
        let mut law = F::new();
        let mut control = Control::default();
        for t in case {
            law.step(&mut control, &t.setpoint, &t.sensors, &t.state, t.tick);
            assert!(
                close(&control, &t.expected),
                "{}: case {n}, tick {}: got {control:?}, the firmware wrote {:?}\n  state {:?}\n  sensors {:?}\n  setpoint {:?}",
                F::NAME,
                t.tick,
                t.expected,
                t.state,
                t.sensors,
                t.setpoint
            );
            checked += 1;
        }
    }
    checked
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Twelve ticks of the firmware's PID from boot, 0.1 m below a
    /// full-state setpoint and rolled 2 deg: nothing until the first
    /// position tick (10), then a thrust and a roll command.
    const BOOT: &str = include_str!("../../../tests/data/crazyflie/pid-boot.csv");

    #[test]
    fn a_recording_reads_back_as_cases_of_ticks_with_the_firmware_s_commands() {
        let cases = cases(BOOT);
        assert_eq!(cases.len(), 1);
        let ticks = &cases[0];
        assert_eq!(
            ticks.iter().map(|t| t.tick).collect::<Vec<_>>(),
            (1..=12).collect::<Vec<_>>()
        );
        let first = &ticks[0];
        assert_eq!(first.state.position, Vec3::new(0.0, 0.0, 0.9));
        assert_eq!(first.state.attitude, Vec3::new(2.0, 0.0, 0.0));
        assert_eq!(first.state.quaternion, Quaternion::new(1.0, 0.0, 0.0, 0.0));
        assert_eq!(first.setpoint.position, Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(first.setpoint.mode, Modes::FULL_STATE);
        assert_eq!(first.expected, Control::default());
        let want = Control::Legacy {
            roll: -3015,
            pitch: 0,
            yaw: 0,
            thrust: 41_042.58,
        };
        assert_eq!(ticks[9].expected, want);
        // Within a count and 1e-5 relative; not two counts, nor another mode.
        let near = Control::Legacy {
            roll: -3014,
            pitch: 1,
            yaw: -1,
            thrust: 41_042.58 * (1.0 + 5e-6),
        };
        assert!(close(&near, &want));
        let off = Control::Legacy {
            roll: -3013,
            pitch: 0,
            yaw: 0,
            thrust: 41_042.58,
        };
        assert!(!close(&off, &want));
        let other = Control::ForceTorque {
            thrust_si: 0.0,
            torque: Vec3::zeros(),
        };
        assert!(!close(&other, &Control::default()));
    }
}
