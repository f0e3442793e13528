//! Rotor failure and degradation: a schedule of per-rotor efficiency
//! `e_i` (0 = lost, 1 = healthy) that scales rotor i's thrust and its
//! reaction moment alike: `T_i = e_i c_T Omega_i^2`, `M_i = e_i c_M Omega_i^2`
//! (a damaged propeller that still turns at its commanded speed).
//!
//! The schedule is piecewise-constant: from each point's time on, its
//! efficiencies hold until the next point; before the first point every
//! rotor is healthy (unlike a rotor-speed schedule, which holds its first
//! speeds: a failure is an event, and before it nothing has failed).

use nalgebra::Vector3;

use crate::{VehicleParams, Wrench, rotors::RotorLayout};

/// Most points an efficiency schedule may have.
pub const MAX_EFFICIENCY_POINTS: usize = 10_000;

/// An efficiency schedule that is out of range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FailureError {
    /// More points than [`MAX_EFFICIENCY_POINTS`].
    #[error("rotor efficiency schedule of {0} points: expected at most {MAX_EFFICIENCY_POINTS}")]
    Length(usize),
    /// A point's time not finite, or not after the previous point's.
    #[error(
        "rotor efficiency point {index}: time {t} s must be finite and after the previous point's"
    )]
    Time {
        /// Index of the point.
        index: usize,
        /// Its time, s.
        t: f64,
    },
    /// A rotor number outside 1..4.
    #[error("rotor {0}: expected 1 to 4")]
    Rotor(usize),
    /// An efficiency outside [0, 1] or not a number.
    #[error("rotor efficiency point {index}, rotor {rotor}: {value} must lie in [0, 1]")]
    Efficiency {
        /// Index of the point.
        index: usize,
        /// Rotor number, 1..4.
        rotor: usize,
        /// The value.
        value: f64,
    },
}

/// From time `t` on, the rotors work at `efficiency` until the next point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EfficiencyPoint {
    /// Time the efficiencies take effect, s.
    pub t: f64,
    /// Efficiency of rotors 1..4, each in [0, 1].
    pub efficiency: [f64; 4],
}

/// The health of the four rotors over a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RotorHealth {
    points: Vec<EfficiencyPoint>,
}

impl RotorHealth {
    /// All rotors healthy throughout.
    pub fn healthy() -> Self {
        Self::default()
    }

    /// A checked schedule: at most [`MAX_EFFICIENCY_POINTS`] points at
    /// finite, strictly increasing times, each efficiency in [0, 1].
    pub fn new(points: Vec<EfficiencyPoint>) -> Result<Self, FailureError> {
        if points.len() > MAX_EFFICIENCY_POINTS {
            return Err(FailureError::Length(points.len()));
        }
        for (index, p) in points.iter().enumerate() {
            let after_previous = index == 0 || p.t > points[index - 1].t;
            if !(p.t.is_finite() && after_previous) {
                return Err(FailureError::Time { index, t: p.t });
            }
            for (i, &value) in p.efficiency.iter().enumerate() {
                if !(0.0..=1.0).contains(&value) {
                    return Err(FailureError::Efficiency {
                        index,
                        rotor: i + 1,
                        value,
                    });
                }
            }
        }
        Ok(RotorHealth { points })
    }

    /// Rotor `rotor` (1..4) lost from time `t` on, the others healthy.
    pub fn rotor_lost_at(rotor: usize, t: f64) -> Result<Self, FailureError> {
        let mut efficiency = [1.0; 4];
        let slot = rotor.checked_sub(1).and_then(|i| efficiency.get_mut(i));
        *slot.ok_or(FailureError::Rotor(rotor))? = 0.0;
        Self::new(vec![EfficiencyPoint { t, efficiency }])
    }

    /// Efficiencies in force at time `t` (a point's own time included).
    pub fn efficiency_at(&self, t: f64) -> [f64; 4] {
        let after = self.points.partition_point(|p| p.t <= t);
        after
            .checked_sub(1)
            .map_or([1.0; 4], |i| self.points[i].efficiency)
    }

    /// The first time strictly after `t` at which the efficiencies change:
    /// where a run would split its step.
    pub fn next_change_after(&self, t: f64) -> Option<f64> {
        let after = self.points.partition_point(|p| p.t <= t);
        self.points.get(after).map(|p| p.t)
    }
}

/// The rotor wrench with each rotor's thrust and moment scaled by its
/// efficiency: [`Wrench::from_rotors`] term for term, so all-healthy gives
/// that wrench bit for bit.
pub fn degraded_wrench(
    params: &VehicleParams,
    layout: &RotorLayout,
    rpm: &[f64; 4],
    efficiency: &[f64; 4],
) -> Wrench {
    let mut thrust_total = 0.0;
    let mut torque = Vector3::zeros();
    for i in 0..4 {
        let omega2 = rpm[i] * rpm[i];
        let thrust = params.thrust_coefficient * omega2 * efficiency[i];
        let moment = params.moment_coefficient * omega2 * efficiency[i];
        thrust_total += thrust;
        torque += layout.positions[i].cross(&Vector3::new(0.0, 0.0, -thrust));
        torque.z += layout.spin_signs[i] * moment;
    }
    Wrench {
        thrust_total,
        torque,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Model;
    use nalgebra::Matrix3;

    #[test]
    fn rotor_2_lost_in_hover_gives_the_torque_rows_angular_acceleration_and_g_over_4() {
        let p = VehicleParams::default();
        let layout = RotorLayout::of(&p);
        let model = Model::new(p);
        let hover = [p.hover_rpm(); 4];
        let health = RotorHealth::rotor_lost_at(2, 0.5).unwrap();
        assert_eq!(health.efficiency_at(0.49), [1.0; 4]);
        let eff = health.efficiency_at(0.5);
        assert_eq!(eff, [1.0, 0.0, 1.0, 1.0]);
        let wrench = degraded_wrench(&p, &layout, &hover, &eff);
        // The same as rotor 2 stopped, through the crate's own wrench.
        let stopped = Wrench::from_rotors(&p, &layout, &[hover[0], 0.0, hover[2], hover[3]]);
        assert_eq!(wrench, stopped);
        let alpha = model.angular_acceleration(&Vector3::zeros(), &wrench);
        // By hand: rotor 2 sits at (a, -a, 0), a = d/sqrt2, spin +e3. The four
        // healthy rotors cancel, so the torque is minus rotor 2's share:
        // -r_2 x (0, 0, -T) = (-a T, -a T, 0) and yaw -M, with
        // T = c_T Omega_h^2 = m g / 4, M = c_M Omega_h^2. Front-left lost:
        // rolls left (negative), pitches nose down (negative), yaws negative.
        let a = p.arm_length / 2f64.sqrt();
        let thrust = p.mass * p.gravity / 4.0;
        let moment = p.moment_coefficient * p.hover_rpm().powi(2);
        let by_hand = Vector3::new(
            -a * thrust / p.inertia[0],
            -a * thrust / p.inertia[1],
            -moment / p.inertia[2],
        );
        eprintln!(
            "rotor 2 lost in hover: angular acceleration {alpha:?} rad/s^2 (by hand {by_hand:?})"
        );
        for k in 0..3 {
            assert!(
                (alpha[k] - by_hand[k]).abs() < 1e-12 * by_hand[k].abs(),
                "{alpha} {by_hand}"
            );
        }
        assert!(
            (alpha - Vector3::new(-133.35, -129.55, -76.59)).abs().max() < 0.01,
            "{alpha}"
        );
        let accel = model.acceleration(&Matrix3::identity(), &wrench);
        assert!((accel.z - p.gravity / 4.0).abs() < 1e-14, "{accel}");
        assert_eq!((accel.x, accel.y), (0.0, 0.0));
    }

    #[test]
    fn all_healthy_is_from_rotors_bit_for_bit_and_half_efficiency_halves_the_wrench() {
        let p = VehicleParams::default();
        let layout = RotorLayout::of(&p);
        let rpm = [14_480.123, 20_001.5, 3_333.0, 21_702.0];
        assert_eq!(
            degraded_wrench(&p, &layout, &rpm, &[1.0; 4]),
            Wrench::from_rotors(&p, &layout, &rpm)
        );
        let half = degraded_wrench(&p, &layout, &rpm, &[0.5; 4]);
        let full = Wrench::from_rotors(&p, &layout, &rpm);
        assert_eq!(half.thrust_total, 0.5 * full.thrust_total);
        assert_eq!(half.torque, 0.5 * full.torque);
        assert_eq!(
            degraded_wrench(&p, &layout, &rpm, &[0.0; 4]).thrust_total,
            0.0
        );
    }

    #[test]
    fn a_schedule_is_healthy_before_its_first_point_and_steps_at_each_point() {
        let h = RotorHealth::new(vec![
            EfficiencyPoint {
                t: 1.0,
                efficiency: [1.0, 0.5, 1.0, 1.0],
            },
            EfficiencyPoint {
                t: 2.0,
                efficiency: [1.0, 0.0, 1.0, 0.25],
            },
        ])
        .unwrap();
        assert_eq!(h.efficiency_at(0.0), [1.0; 4]);
        assert_eq!(h.efficiency_at(1.0), [1.0, 0.5, 1.0, 1.0]);
        assert_eq!(h.efficiency_at(1.999), [1.0, 0.5, 1.0, 1.0]);
        assert_eq!(h.efficiency_at(2.0), [1.0, 0.0, 1.0, 0.25]);
        assert_eq!(h.next_change_after(0.0), Some(1.0));
        assert_eq!(h.next_change_after(1.0), Some(2.0));
        assert_eq!(h.next_change_after(2.0), None);
        let healthy = RotorHealth::healthy();
        assert_eq!(healthy.efficiency_at(1e9), [1.0; 4]);
        assert_eq!(healthy.next_change_after(0.0), None);
    }

    #[test]
    fn efficiencies_outside_zero_to_one_and_bad_times_are_refused() {
        let point = |t, e| EfficiencyPoint {
            t,
            efficiency: [1.0, e, 1.0, 1.0],
        };
        for e in [-0.1, 1.01, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                RotorHealth::new(vec![point(0.0, e)]),
                Err(FailureError::Efficiency {
                    index: 0,
                    rotor: 2,
                    ..
                })
            ));
        }
        assert_eq!(
            RotorHealth::new(vec![point(1.0, 1.0), point(0.5, 1.0)]),
            Err(FailureError::Time { index: 1, t: 0.5 })
        );
        assert!(RotorHealth::new(vec![point(f64::NAN, 1.0)]).is_err());
        assert_eq!(
            RotorHealth::rotor_lost_at(0, 1.0),
            Err(FailureError::Rotor(0))
        );
        assert_eq!(
            RotorHealth::rotor_lost_at(5, 1.0),
            Err(FailureError::Rotor(5))
        );
        assert!(RotorHealth::rotor_lost_at(4, f64::NAN).is_err());
        let many = vec![point(0.0, 1.0); MAX_EFFICIENCY_POINTS + 1];
        assert_eq!(
            RotorHealth::new(many),
            Err(FailureError::Length(MAX_EFFICIENCY_POINTS + 1))
        );
    }
}
