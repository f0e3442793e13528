//! Reference trajectories for the controller, each evaluated exactly (in
//! closed form) with its derivatives up to snap, as the flat outputs the
//! geometric controller's feedforward needs. Waypoints and sampled paths
//! are a [`Spline`] (a seventh-order polynomial per leg, C3 at the knots:
//! see [`super::spline`]).

use std::f64::consts::TAU;

use nalgebra::Vector3;

use super::geometric::Flat;
use super::spline::Spline;

/// How the desired heading moves along a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum YawLaw {
    /// A constant heading, rad, from north towards east.
    Fixed(f64),
    /// The nose along the horizontal velocity: `psi = atan2(vy, vx)`, with
    /// its rate and acceleration from the path's derivatives. Where the
    /// horizontal speed is zero the heading is undefined; there it is 0 and
    /// still (the built-in paths never stop).
    Tangent,
}

/// A reference trajectory: a function of time to a [`Flat`] sample.
/// Dimensions (radius, period) must be positive and finite; that is
/// checked where scenarios are read. Not `Copy`: a spline holds its knots.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// Hold a position (m, inertial NED) and a heading (rad).
    Setpoint {
        /// Position, m, inertial NED.
        position: Vector3<f64>,
        /// Heading, rad, from north towards east.
        yaw: f64,
    },
    /// A horizontal circle, `x = c + r (cos phi, sin phi)`, `phi = 2 pi t / period`,
    /// flown from north towards east (clockwise seen from above), at t = 0
    /// due north of the centre.
    Circle {
        /// Centre (north, east), m.
        centre: [f64; 2],
        /// Radius r, m.
        radius: f64,
        /// Time for one lap, s.
        period: f64,
        /// Height of the plane as its z coordinate, m, NED (down positive:
        /// -1 is 1 m above the origin).
        z: f64,
        /// Heading law.
        yaw: YawLaw,
    },
    /// A Lissajous figure eight of ratio 1:2,
    /// `x = c + (a sin(w t), b sin(2 w t))`, `w = 2 pi / period`: one loop
    /// to each side (east and west of the north axis, lobes along north),
    /// through the centre at t = 0 heading north.
    FigureEight {
        /// Centre (north, east), m.
        centre: [f64; 2],
        /// Half-length a along north, m.
        half_length: f64,
        /// Half-width b along east, m.
        half_width: f64,
        /// Time for the whole eight, s.
        period: f64,
        /// Height of the plane as its z coordinate, m, NED.
        z: f64,
        /// Heading law.
        yaw: YawLaw,
    },
    /// A C3 path through timed knots (waypoints or user-given samples),
    /// holding the first knot before it and the last after it.
    Spline(Spline),
}

impl Reference {
    /// The time span of a spline (first and last knot times, s); `None` for
    /// the others, which are defined for all time.
    pub fn span(&self) -> Option<(f64, f64)> {
        match self {
            Reference::Spline(spline) => Some(spline.span()),
            _ => None,
        }
    }

    /// The reference and its derivatives up to snap at time `t`, s.
    pub fn at(&self, t: f64) -> Flat {
        match *self {
            Reference::Setpoint { position, yaw } => Flat::hold(position, yaw),
            Reference::Circle {
                centre,
                radius,
                period,
                z,
                yaw,
            } => {
                let w = TAU / period;
                // cos(w t) = sin(w t + pi/2): the north component.
                // One sin_cos for both components (cos(w t) is the north one).
                let (sin, cos) = (w * t).sin_cos();
                let north = harmonic_cos(radius, w, sin, cos);
                let east = harmonic_sin(radius, w, sin, cos);
                planar(centre, z, north, east, yaw)
            }
            Reference::FigureEight {
                centre,
                half_length,
                half_width,
                period,
                z,
                yaw,
            } => {
                let w = TAU / period;
                let (sin, cos) = (w * t).sin_cos();
                let north = harmonic_sin(half_length, w, sin, cos);
                let (sin2, cos2) = (2.0 * w * t).sin_cos();
                let east = harmonic_sin(half_width, 2.0 * w, sin2, cos2);
                planar(centre, z, north, east, yaw)
            }
            Reference::Spline(ref spline) => spline.at(t),
        }
    }
}

/// `a sin(w t)` and its first four derivatives, from `s = sin(w t)` and
/// `c = cos(w t)`.
fn harmonic_sin(a: f64, w: f64, s: f64, c: f64) -> [f64; 5] {
    let w2 = w * w;
    [
        a * s,
        a * w * c,
        -a * w2 * s,
        -a * w2 * w * c,
        a * w2 * w2 * s,
    ]
}

/// `a cos(w t)` and its first four derivatives, from `s = sin(w t)` and
/// `c = cos(w t)`.
fn harmonic_cos(a: f64, w: f64, s: f64, c: f64) -> [f64; 5] {
    let w2 = w * w;
    [
        a * c,
        -a * w * s,
        -a * w2 * c,
        a * w2 * w * s,
        a * w2 * w2 * c,
    ]
}

/// A path in the horizontal plane at height `z` from its north and east
/// components (each with four derivatives), and the heading law.
fn planar(centre: [f64; 2], z: f64, north: [f64; 5], east: [f64; 5], yaw: YawLaw) -> Flat {
    let d = |k: usize| Vector3::new(north[k], east[k], 0.0);
    let (v, a, j) = (d(1), d(2), d(3));
    let (psi, psi_dot, psi_ddot) = match yaw {
        YawLaw::Fixed(psi) => (psi, 0.0, 0.0),
        YawLaw::Tangent => tangent_yaw(&v, &a, &j),
    };
    Flat {
        position: Vector3::new(centre[0] + north[0], centre[1] + east[0], z),
        velocity: v,
        acceleration: a,
        jerk: j,
        snap: d(4),
        yaw: psi,
        yaw_rate: psi_dot,
        yaw_acceleration: psi_ddot,
    }
}

/// `psi = atan2(vy, vx)`, `psi' = (vx ay - vy ax)/q`,
/// `psi'' = (vx jy - vy jx)/q - psi' q'/q`, with `q = vx^2 + vy^2` and
/// `q' = 2 (vx ax + vy ay)`.
fn tangent_yaw(v: &Vector3<f64>, a: &Vector3<f64>, j: &Vector3<f64>) -> (f64, f64, f64) {
    let q = v.x * v.x + v.y * v.y;
    if q == 0.0 || !q.is_finite() {
        return (0.0, 0.0, 0.0);
    }
    let rate = (v.x * a.y - v.y * a.x) / q;
    let q_dot = 2.0 * (v.x * a.x + v.y * a.y);
    let acceleration = (v.x * j.y - v.y * j.x) / q - rate * q_dot / q;
    (v.y.atan2(v.x), rate, acceleration)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn references() -> [Reference; 4] {
        [
            Reference::Circle {
                centre: [0.3, -0.2],
                radius: 1.0,
                period: 4.0,
                z: -1.0,
                yaw: YawLaw::Tangent,
            },
            Reference::Circle {
                centre: [0.0, 0.0],
                radius: 0.5,
                period: 3.0,
                z: -0.5,
                yaw: YawLaw::Fixed(0.4),
            },
            Reference::FigureEight {
                centre: [0.0, 1.0],
                half_length: 1.0,
                half_width: 0.5,
                period: 6.0,
                z: -1.0,
                yaw: YawLaw::Tangent,
            },
            Reference::FigureEight {
                centre: [0.0, 0.0],
                half_length: 0.8,
                half_width: 0.8,
                period: 5.0,
                z: -2.0,
                yaw: YawLaw::Fixed(-1.0),
            },
        ]
    }

    /// Wraps an angle difference into (-pi, pi], for the tangent heading's
    /// jump at +-pi.
    fn wrap(a: f64) -> f64 {
        (a + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI
    }

    #[test]
    fn each_derivative_of_circle_and_figure_eight_is_the_central_difference_of_the_one_below() {
        // Central differences at step d err by d^2/6 times the next derivative
        // (at most (2 pi/3)^5 ~ 40 in these units, 160 for the 1:2 component
        // of the eight), 7e-9 at d = 1e-5, plus roundoff eps |y| / d ~ 1e-10:
        // 1e-7 is a safe bound that a wrong sign or factor (order 1) cannot meet.
        let d = 1e-5;
        for reference in references() {
            for k in 0..40 {
                let t = 0.173 * k as f64;
                let (lo, hi, mid) = (reference.at(t - d), reference.at(t + d), reference.at(t));
                let diff = |a: Vector3<f64>, b: Vector3<f64>| (b - a) / (2.0 * d);
                let pairs = [
                    (diff(lo.position, hi.position), mid.velocity),
                    (diff(lo.velocity, hi.velocity), mid.acceleration),
                    (diff(lo.acceleration, hi.acceleration), mid.jerk),
                    (diff(lo.jerk, hi.jerk), mid.snap),
                ];
                for (n, (numeric, exact)) in pairs.iter().enumerate() {
                    let err = (numeric - exact).norm();
                    assert!(
                        err < 1e-7,
                        "{reference:?} t {t} derivative {}: {err}",
                        n + 1
                    );
                }
                let yaw_rate = wrap(hi.yaw - lo.yaw) / (2.0 * d);
                let yaw_acceleration = (hi.yaw_rate - lo.yaw_rate) / (2.0 * d);
                assert!(
                    (yaw_rate - mid.yaw_rate).abs() < 1e-7,
                    "{reference:?} t {t}"
                );
                assert!(
                    (yaw_acceleration - mid.yaw_acceleration).abs() < 1e-7,
                    "{reference:?} t {t}: {yaw_acceleration} vs {}",
                    mid.yaw_acceleration
                );
            }
        }
    }

    #[test]
    fn circle_is_on_its_radius_and_tangent_heading_turns_at_the_lap_rate() {
        let [reference, ..] = references();
        for k in 0..20 {
            let flat = reference.at(0.31 * k as f64);
            let offset = flat.position - Vector3::new(0.3, -0.2, -1.0);
            assert!((offset.norm() - 1.0).abs() < 1e-15);
            assert!((flat.yaw_rate - TAU / 4.0).abs() < 1e-14);
            assert!(flat.yaw_acceleration.abs() < 1e-13);
        }
    }

    #[test]
    fn spline_reference_is_its_spline_over_its_span_and_the_others_have_none() {
        use crate::control::spline::{Knot, Spline};
        let knot = |t: f64, north: f64| Knot {
            t,
            position: Vector3::new(north, 0.0, -1.0),
            yaw: 0.1 * t,
        };
        let spline = Spline::through(&[knot(1.0, 0.0), knot(2.0, 1.0), knot(4.0, 0.5)])
            .expect("valid knots");
        let reference = Reference::Spline(spline.clone());
        assert_eq!(reference.span(), Some((1.0, 4.0)));
        for t in [0.0, 1.0, 1.7, 2.0, 3.1, 4.0, 5.0] {
            assert_eq!(reference.at(t), spline.at(t), "t {t}");
        }
        for other in references() {
            assert_eq!(other.span(), None);
        }
    }

    #[test]
    fn setpoint_is_still() {
        let position = Vector3::new(1.0, 2.0, -3.0);
        let flat = Reference::Setpoint { position, yaw: 0.5 }.at(7.0);
        assert_eq!(flat, Flat::hold(position, 0.5));
    }
}
