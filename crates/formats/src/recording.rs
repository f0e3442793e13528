//! A recorded motion: poses at known times, from a file or from
//! arrays, that a world yields in place of stepping a vehicle (a
//! [`Prescribed`] motion). Poses are given in quadframe's convention
//! (inertial NED, body FRD, `R` body to inertial); the reader converts
//! other conventions before they get here.
//!
//! At an output time `t = k / fps` the recording gives the pose at `t`:
//! exactly the recorded one where `t` is a recorded time, else linear in
//! position and along the shortest rotation (slerp) in attitude between the
//! two recorded poses either side. Velocity and body rate are recorded
//! ones where given ([`Extras`]), interpolated linearly; else those of the
//! interpolation itself (constant over each interval: the chord's velocity
//! and the slerp's body rate). Rotor speeds and the commanded wrench are
//! recorded ones where given, else zero.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use crate::sim::dynamics::Wrench;
use crate::sim::environment::EnvironmentSample;
use crate::sim::state::{Sample, State};
use crate::sim::world::Prescribed;

/// What a quadframe CSV records beyond the pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extras {
    /// Velocity, m/s, inertial NED.
    pub velocity: Vector3<f64>,
    /// Body angular velocity, rad/s, body frame.
    pub body_rate: Vector3<f64>,
    /// Rotor speeds, rpm (zero where the file has none).
    pub rotor_rpm: [f64; 4],
    /// Commanded thrust and moment (zero where the file has none).
    pub command: Wrench,
}

/// Which groups of quadframe's environment columns a recording carries
/// (the groups of `output::csv::EnvironmentColumns`, in the same order).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RecordedGroups {
    /// The wind at the body.
    pub wind: bool,
    /// Each rotor's efficiency.
    pub efficiency: bool,
    /// Each rotor's ground-effect factor.
    pub ground_effect: bool,
    /// The ground's contact force and the height above it.
    pub ground: bool,
}

/// The environment a quadframe CSV recorded, one sample per pose (fields
/// of a group not recorded hold [`EnvironmentSample::CALM`]'s values).
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedEnvironment {
    /// The groups recorded.
    pub groups: RecordedGroups,
    /// One per pose.
    pub samples: Vec<EnvironmentSample>,
}

/// A recording that cannot be used: what is wrong, at which pose (0-based).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordingError {
    /// Fewer than two poses.
    #[error("a recording needs at least two poses, got {0}")]
    TooFew(usize),
    /// The arrays are not all of one length.
    #[error("{what} has {got} entries, but there are {expected} times")]
    Length {
        /// Which array.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of times.
        expected: usize,
    },
    /// A time that is not after the one before it, or the first not 0.
    #[error("pose {index}: time {t} s is not after the previous one, {previous} s")]
    Time {
        /// Which pose.
        index: usize,
        /// Its time, s.
        t: f64,
        /// The time before it, s.
        previous: f64,
    },
    /// A non-finite number.
    #[error("pose {0}: a value is not a finite number")]
    NotFinite(usize),
    /// A rotation matrix that is not proper orthonormal.
    #[error(
        "pose {index}: the rotation is not orthonormal with determinant +1 (max |R^T R - I| = {error:e})"
    )]
    NotRotation {
        /// Which pose.
        index: usize,
        /// `max |R^T R - I|`, or infinity for a determinant below zero.
        error: f64,
    },
}

/// How far from orthonormal a recorded rotation may be, `max |R^T R - I|`
/// (the reader orthonormalises anything farther than 1e-9 before it
/// gets here).
pub const RECORDING_ROTATION_TOLERANCE: f64 = 1e-6;

/// A recorded motion of one vehicle: times from 0 (s, strictly
/// increasing), positions (m, NED), rotations (body FRD to NED) and,
/// optionally, the rest of the state.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    times: Vec<f64>,
    positions: Vec<Vector3<f64>>,
    rotations: Vec<Matrix3<f64>>,
    extras: Option<Vec<Extras>>,
    /// The reference position xd of each pose, m, NED (a closed-loop
    /// run's CSV records it).
    references: Option<Vec<Vector3<f64>>>,
    environment: Option<RecordedEnvironment>,
}

/// Where a time falls in a recording: the interval `[i, i + 1]`, the pose
/// at exactly that time if there is one, and the fraction `u` of the
/// interval.
struct Place {
    i: usize,
    exact: Option<usize>,
    u: f64,
}

impl Recording {
    /// A recording of these poses; `times[0]` must be 0 and the times
    /// strictly increasing, every value finite, every rotation proper.
    pub fn new(
        times: Vec<f64>,
        positions: Vec<Vector3<f64>>,
        rotations: Vec<Matrix3<f64>>,
        extras: Option<Vec<Extras>>,
    ) -> Result<Self, RecordingError> {
        let n = times.len();
        if n < 2 {
            return Err(RecordingError::TooFew(n));
        }
        let length = |what, got| {
            (got != n).then_some(RecordingError::Length {
                what,
                got,
                expected: n,
            })
        };
        if let Some(e) = length("positions", positions.len())
            .or_else(|| length("rotations", rotations.len()))
            .or_else(|| extras.as_ref().and_then(|x| length("extras", x.len())))
        {
            return Err(e);
        }
        let mut previous = f64::NEG_INFINITY;
        for (index, &t) in times.iter().enumerate() {
            let first_ok = index > 0 || t == 0.0;
            let increasing = t > previous;
            if !increasing || !first_ok {
                return Err(RecordingError::Time { index, t, previous });
            }
            previous = t;
            let finite = t.is_finite()
                && positions[index].iter().all(|v| v.is_finite())
                && rotations[index].iter().all(|v| v.is_finite())
                && extras.as_ref().is_none_or(|x| extras_finite(&x[index]));
            if !finite {
                return Err(RecordingError::NotFinite(index));
            }
            let r = &rotations[index];
            let error = if r.determinant() > 0.0 {
                (r.transpose() * r - Matrix3::identity()).amax()
            } else {
                f64::INFINITY
            };
            let proper = error <= RECORDING_ROTATION_TOLERANCE;
            if !proper {
                return Err(RecordingError::NotRotation { index, error });
            }
        }
        Ok(Recording {
            times,
            positions,
            rotations,
            extras,
            references: None,
            environment: None,
        })
    }

    /// This recording with a reference position per pose (m, NED), which
    /// [`Recording::reference`] yields.
    pub fn with_references(
        mut self,
        references: Vec<Vector3<f64>>,
    ) -> Result<Self, RecordingError> {
        self.check_length("references", references.len())?;
        if let Some(index) = references
            .iter()
            .position(|r| !r.iter().all(|v| v.is_finite()))
        {
            return Err(RecordingError::NotFinite(index));
        }
        self.references = Some(references);
        Ok(self)
    }

    /// This recording with the environment of each pose, which its
    /// samples carry.
    pub fn with_environment(
        mut self,
        environment: RecordedEnvironment,
    ) -> Result<Self, RecordingError> {
        self.check_length("environment", environment.samples.len())?;
        if let Some(index) = environment
            .samples
            .iter()
            .position(|e| !environment_finite(e))
        {
            return Err(RecordingError::NotFinite(index));
        }
        self.environment = Some(environment);
        Ok(self)
    }

    fn check_length(&self, what: &'static str, got: usize) -> Result<(), RecordingError> {
        let expected = self.times.len();
        match got == expected {
            true => Ok(()),
            false => Err(RecordingError::Length {
                what,
                got,
                expected,
            }),
        }
    }

    /// The environment groups recorded, if any.
    pub fn environment_groups(&self) -> Option<RecordedGroups> {
        self.environment.as_ref().map(|e| e.groups)
    }

    /// True where a reference position is recorded.
    pub fn has_references(&self) -> bool {
        self.references.is_some()
    }

    /// The recorded reference positions, one per pose, where recorded.
    pub fn references(&self) -> Option<&[Vector3<f64>]> {
        self.references.as_deref()
    }

    /// The reference position at time `t` (clamped to the recording),
    /// where recorded: the recorded one at a recorded time, else linear
    /// between the two either side. `cursor` as in [`Recording::sample`].
    pub fn reference(&self, t: f64, cursor: &mut usize) -> Option<Vector3<f64>> {
        let references = self.references.as_ref()?;
        let place = self.locate(t, cursor);
        Some(match place.exact {
            Some(j) => references[j],
            None => {
                let (a, b) = (references[place.i], references[place.i + 1]);
                a + (b - a) * place.u
            }
        })
    }

    /// Where `t` (clamped to the recording) falls, searching forward from
    /// `cursor`.
    fn locate(&self, t: f64, cursor: &mut usize) -> Place {
        let n = self.times.len();
        let t = t.clamp(0.0, self.duration());
        if *cursor >= n || self.times[*cursor] > t {
            *cursor = 0;
        }
        // Bounded by the number of poses.
        while *cursor + 1 < n && self.times[*cursor + 1] <= t {
            *cursor += 1;
        }
        let i = (*cursor).min(n - 2);
        let exact = (self.times[*cursor] == t).then_some(*cursor);
        let u = match exact {
            Some(j) => (j - i) as f64,
            None => (t - self.times[i]) / (self.times[i + 1] - self.times[i]),
        };
        Place { i, exact, u }
    }

    /// Number of recorded poses.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Never true (a recording has at least two poses); for clippy's sake.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Time of the last pose, s (the first is at 0).
    pub fn duration(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The recorded times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// True where velocity, body rate, rotor speeds and command are
    /// recorded, not derived.
    pub fn has_extras(&self) -> bool {
        self.extras.is_some()
    }

    /// The state at the first pose.
    pub fn first_state(&self) -> State {
        self.sample(0, 0.0, &mut 0).state
    }
}

impl Prescribed for Recording {
    /// Sample `index` at time `t` (clamped to the recording), searching
    /// forward from `cursor` (the index of the pose at or before the last
    /// time asked; start it at 0, ask in increasing time).
    fn sample(&self, index: u64, t: f64, cursor: &mut usize) -> Sample {
        let Place { i, exact, u } = self.locate(t, cursor);
        let h = self.times[i + 1] - self.times[i];
        // The interval's own motion: the chord and the slerp's rotation.
        let relative = self.rotations[i].transpose() * self.rotations[i + 1];
        let mut q =
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(relative));
        if q.w < 0.0 {
            q = UnitQuaternion::new_unchecked(-q.into_inner());
        }
        let phi = q.scaled_axis();
        let (position, rotation) = match exact {
            Some(j) => (self.positions[j], self.rotations[j]),
            None => {
                let p = self.positions[i] + (self.positions[i + 1] - self.positions[i]) * u;
                let r = self.rotations[i] * Rotation3::new(phi * u).into_inner();
                (p, r)
            }
        };
        let (velocity, body_rate, rotor_rpm, command) = match &self.extras {
            Some(extras) => {
                let e = match exact {
                    Some(j) => extras[j],
                    None => lerp_extras(&extras[i], &extras[i + 1], u),
                };
                (e.velocity, e.body_rate, e.rotor_rpm, e.command)
            }
            None => (
                (self.positions[i + 1] - self.positions[i]) / h,
                phi / h,
                [0.0; 4],
                Wrench::ZERO,
            ),
        };
        let environment = self.environment.as_ref().map(|e| match exact {
            Some(j) => e.samples[j],
            None => lerp_environment(&e.samples[i], &e.samples[i + 1], u),
        });
        Sample {
            index,
            t,
            state: State {
                position,
                velocity,
                rotation,
                body_rate,
            },
            rotor_rpm,
            command,
            control: None,
            environment,
        }
    }
}

fn environment_finite(e: &EnvironmentSample) -> bool {
    e.wind.iter().all(|v| v.is_finite())
        && e.efficiency.iter().all(|v| v.is_finite())
        && e.ground_effect.iter().all(|v| v.is_finite())
        && e.contact_force.iter().all(|v| v.is_finite())
        && e.height.is_none_or(f64::is_finite)
}

fn lerp_environment(a: &EnvironmentSample, b: &EnvironmentSample, u: f64) -> EnvironmentSample {
    let lerp = |x: f64, y: f64| x + (y - x) * u;
    EnvironmentSample {
        wind: a.wind + (b.wind - a.wind) * u,
        efficiency: std::array::from_fn(|k| lerp(a.efficiency[k], b.efficiency[k])),
        ground_effect: std::array::from_fn(|k| lerp(a.ground_effect[k], b.ground_effect[k])),
        contact_force: a.contact_force + (b.contact_force - a.contact_force) * u,
        height: a.height.zip(b.height).map(|(x, y)| lerp(x, y)),
    }
}

fn extras_finite(e: &Extras) -> bool {
    e.velocity.iter().all(|v| v.is_finite())
        && e.body_rate.iter().all(|v| v.is_finite())
        && e.rotor_rpm.iter().all(|v| v.is_finite())
        && e.command.thrust_total.is_finite()
        && e.command.torque.iter().all(|v| v.is_finite())
}

fn lerp_extras(a: &Extras, b: &Extras, u: f64) -> Extras {
    let lerp = |x: f64, y: f64| x + (y - x) * u;
    Extras {
        velocity: a.velocity + (b.velocity - a.velocity) * u,
        body_rate: a.body_rate + (b.body_rate - a.body_rate) * u,
        rotor_rpm: std::array::from_fn(|k| lerp(a.rotor_rpm[k], b.rotor_rpm[k])),
        command: Wrench {
            thrust_total: lerp(a.command.thrust_total, b.command.thrust_total),
            torque: a.command.torque + (b.command.torque - a.command.torque) * u,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(times: &[f64]) -> Recording {
        let positions = times
            .iter()
            .map(|&t| Vector3::new(2.0 * t, -t, 0.5 * t))
            .collect();
        let rotations = times
            .iter()
            .map(|&t| Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3 * t).into_inner())
            .collect();
        Recording::new(times.to_vec(), positions, rotations, None).unwrap()
    }

    #[test]
    fn a_linear_motion_at_irregular_times_interpolates_exactly() {
        let recording = line(&[0.0, 0.013, 0.05, 0.051, 0.2, 0.31]);
        let mut cursor = 0;
        for k in 0..=18u32 {
            let t = f64::from(k) / 60.0;
            let s = recording.sample(u64::from(k), t, &mut cursor);
            let want = Vector3::new(2.0 * t, -t, 0.5 * t);
            assert!(
                (s.state.position - want).amax() < 1e-15,
                "{k}: {}",
                s.state.position
            );
            let yaw = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3 * t).into_inner();
            assert!((s.state.rotation - yaw).amax() < 1e-14, "{k}");
            assert!((s.state.velocity - Vector3::new(2.0, -1.0, 0.5)).amax() < 1e-12);
            assert!((s.state.body_rate - Vector3::new(0.0, 0.0, 0.3)).amax() < 1e-12);
            assert_eq!(s.rotor_rpm, [0.0; 4]);
        }
    }

    #[test]
    fn a_recorded_time_gives_the_recorded_pose_bit_for_bit() {
        let recording = line(&[0.0, 0.1, 0.25]);
        let s = recording.sample(1, 0.1, &mut 0);
        assert_eq!(s.state.position, Vector3::new(0.2, -0.1, 0.05));
        assert_eq!(s.state.rotation, recording.rotations[1]);
        let last = recording.sample(2, 0.25, &mut 0);
        assert_eq!(last.state.position, recording.positions[2]);
    }

    #[test]
    fn times_going_backwards_are_refused_with_their_index() {
        let r = Matrix3::identity();
        let e = Recording::new(
            vec![0.0, 0.2, 0.1],
            vec![Vector3::zeros(); 3],
            vec![r; 3],
            None,
        );
        assert!(
            matches!(e, Err(RecordingError::Time { index: 2, .. })),
            "{e:?}"
        );
        let e = Recording::new(
            vec![0.0, 0.2],
            vec![Vector3::zeros(); 2],
            vec![r * 2.0; 2],
            None,
        );
        assert!(
            matches!(e, Err(RecordingError::NotRotation { index: 0, .. })),
            "{e:?}"
        );
    }
}
