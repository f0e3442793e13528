//! The rotor model: geometry, spin directions and commanded speeds.

use nalgebra::Vector3;

use super::params::VehicleParams;

/// Rotor positions and spin senses, fixed by the report's torque rows:
/// rotor 1 front-right, 2 front-left, 3 rear-left, 4 rear-right, each at
/// `(+-d/sqrt2, +-d/sqrt2, 0)` in the body frame; rotors 2 and 4 spin so that
/// their reaction moment is `+e3`, rotors 1 and 3 so that it is `-e3`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorLayout {
    /// Rotor hub positions r_i relative to the centre of mass, m, body frame.
    pub positions: [Vector3<f64>; 4],
    /// Sign s_i of each rotor's reaction moment along body e3.
    pub spin_signs: [f64; 4],
}

impl RotorLayout {
    /// The X layout at arm length `d`, m.
    pub fn x_layout(arm_length: f64) -> Self {
        let a = arm_length / std::f64::consts::SQRT_2;
        RotorLayout {
            positions: [
                Vector3::new(a, a, 0.0),   // 1 front-right
                Vector3::new(a, -a, 0.0),  // 2 front-left
                Vector3::new(-a, -a, 0.0), // 3 rear-left
                Vector3::new(-a, a, 0.0),  // 4 rear-right
            ],
            spin_signs: [-1.0, 1.0, -1.0, 1.0],
        }
    }

    /// Layout of the given vehicle: the X layout at its arm length, its
    /// rotors turning as its [`RotorSpin`](crate::params::RotorSpin) says.
    pub fn of(params: &VehicleParams) -> Self {
        RotorLayout {
            spin_signs: params.spin.signs(),
            ..Self::x_layout(params.arm_length)
        }
    }
}

/// One point of a rotor schedule: from time `t` on, the rotors turn at `rpm`
/// until the next point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchedulePoint {
    /// Time the speeds take effect, s.
    pub t: f64,
    /// Rotor speeds, rpm, rotors 1..4.
    pub rpm: [f64; 4],
}

/// What the rotors are told to do over the run.
#[derive(Debug, Clone, PartialEq)]
pub enum RotorCommand {
    /// Four constant speeds, rpm.
    Constant([f64; 4]),
    /// Piecewise-constant speeds: points sorted by time; before the first
    /// point its speeds hold.
    Schedule(Vec<SchedulePoint>),
}

impl RotorCommand {
    /// Speeds in force at time `t`, rpm. At a point's own time its new
    /// speeds are already in force. An empty schedule (refused where
    /// scenarios are read) is all rotors off, not a panic.
    pub fn rpm_at(&self, t: f64) -> [f64; 4] {
        match self {
            RotorCommand::Constant(rpm) => *rpm,
            RotorCommand::Schedule(points) => {
                let after = points.partition_point(|p| p.t <= t);
                points
                    .get(after.saturating_sub(1))
                    .map_or([0.0; 4], |p| p.rpm)
            }
        }
    }

    /// The first time strictly after `t` at which the speeds change, if any.
    pub fn next_change_after(&self, t: f64) -> Option<f64> {
        match self {
            RotorCommand::Constant(_) => None,
            RotorCommand::Schedule(points) => {
                let after = points.partition_point(|p| p.t <= t);
                points.get(after).map(|p| p.t)
            }
        }
    }

    /// Every speed the command ever asks for, rpm.
    pub fn all_speeds(&self) -> Vec<f64> {
        match self {
            RotorCommand::Constant(rpm) => rpm.to_vec(),
            RotorCommand::Schedule(points) => points.iter().flat_map(|p| p.rpm).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crazyflie_spun_vehicle_yaws_the_other_way_on_the_same_speeds() {
        use crate::dynamics::Wrench;
        use crate::params::RotorSpin;
        let report = VehicleParams::default();
        let crazyflie = VehicleParams {
            spin: RotorSpin::Crazyflie,
            ..report
        };
        assert_eq!(
            RotorLayout::of(&report),
            RotorLayout::x_layout(report.arm_length)
        );
        // Rotors 1 and 3 faster: the report's turn clockwise seen from
        // above, so their reaction yaws the body counter-clockwise (-e3);
        // the Crazyflie's turn the other way.
        let rpm = [15_000.0, 14_000.0, 15_000.0, 14_000.0];
        let a = Wrench::from_rotors(&report, &RotorLayout::of(&report), &rpm);
        let b = Wrench::from_rotors(&crazyflie, &RotorLayout::of(&crazyflie), &rpm);
        assert!(a.torque.z < 0.0, "{}", a.torque.z);
        assert_eq!(b.torque.z, -a.torque.z);
        assert_eq!((b.torque.x, b.torque.y), (a.torque.x, a.torque.y));
        assert_eq!(b.thrust_total, a.thrust_total);
    }

    #[test]
    fn an_empty_schedule_is_rotors_off_not_a_panic() {
        let empty = RotorCommand::Schedule(Vec::new());
        assert_eq!(empty.rpm_at(0.0), [0.0; 4]);
        assert_eq!(empty.next_change_after(0.0), None);
        assert!(empty.all_speeds().is_empty());
    }

    #[test]
    fn a_schedule_holds_its_first_speeds_before_its_first_point() {
        let points = vec![
            SchedulePoint {
                t: 0.5,
                rpm: [1.0; 4],
            },
            SchedulePoint {
                t: 1.0,
                rpm: [2.0; 4],
            },
        ];
        let s = RotorCommand::Schedule(points);
        assert_eq!(s.rpm_at(0.0), [1.0; 4]);
        assert_eq!(s.rpm_at(0.99), [1.0; 4]);
        assert_eq!(s.rpm_at(1.0), [2.0; 4]);
        assert_eq!(s.next_change_after(0.5), Some(1.0));
        assert_eq!(s.next_change_after(1.0), None);
    }
}
