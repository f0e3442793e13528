//! What a world tells of every integration step between two output
//! samples, for what must see every step (the plots), so that an event
//! shorter than a sample interval (a touchdown, a cable's jerk) is not
//! lost between two samples. Nothing told changes the run: a world told
//! every step is the same bit for bit as one that is not.

use nalgebra::Vector3;

use super::rig::Rig;
use super::stages::Link;
use crate::cable::{Cable, Phase};
use crate::run::StepObserver;
use crate::state::StepSample;

/// A cable after one integration step between two output samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableStep {
    /// Simulated time at the end of the step, s.
    pub t: f64,
    /// The cable, its index in [`super::WorldSpec::cables`].
    pub cable: usize,
    /// Tension T at `t`, N (0 when slack), as in [`super::CableSample`].
    pub tension: f64,
    /// Taut at `t`, as in [`super::CableSample`].
    pub taut: bool,
    /// From the cable's drone to its load, `x_L - x`, m, inertial NED.
    pub offset: Vector3<f64>,
}

/// What is told of every integration step of a world between two output
/// samples (each in time order; the first vehicle's and each rig's
/// cables' are told separately, in lock step by output interval).
pub trait StepWatch {
    /// The first vehicle's state after a step (of its own grid, or of its
    /// rig's).
    fn vehicle_step(&mut self, step: &StepSample);

    /// A cable after a step of its rig.
    fn cable_step(&mut self, step: &CableStep);

    /// False where nothing is watched: then no step is told, and nothing
    /// is worked out for it.
    #[inline]
    fn watching(&self) -> bool {
        true
    }
}

/// Nothing watched: a rig stepped with it is the plain step, the branch
/// that would tell a step compiled out.
impl StepWatch for () {
    #[inline]
    fn vehicle_step(&mut self, _: &StepSample) {}

    #[inline]
    fn cable_step(&mut self, _: &CableStep) {}

    #[inline]
    fn watching(&self) -> bool {
        false
    }
}

/// [`StepWatch`] of a closure that sees the first vehicle's steps only.
pub(super) struct FirstVehicle<'a>(pub StepObserver<'a>);

impl StepWatch for FirstVehicle<'_> {
    fn vehicle_step(&mut self, step: &StepSample) {
        (self.0)(step);
    }

    fn cable_step(&mut self, _: &CableStep) {}
}

/// Taut at `distance` m between its ends: an inextensible cable held at
/// its length, or an elastic one stretched past it.
pub(super) fn taut(link: &Link, distance: f64) -> bool {
    match link.law {
        Cable::Inextensible => link.phase == Phase::Taut,
        Cable::Elastic { .. } => distance > link.length,
    }
}

impl Rig {
    /// Tell `watch` the rig after the step that ended at `t` (global step
    /// index `n` next): each cable's tension under the forcings of that
    /// step at its end, and the first vehicle of the world where it is in
    /// this rig. Only what is worked out for this is written (the
    /// tension solve's buffers, a surroundings' sample): the run goes on
    /// as if nothing were told.
    pub(super) fn tell_step<W: StepWatch + ?Sized>(&mut self, n: u64, t: f64, watch: &mut W) {
        let tensions = self.tensions_now();
        for (c, link) in self.links.iter().enumerate() {
            let (v, l) = (&self.now.vehicles[link.vehicle], &self.now.loads[link.load]);
            let r = l.position - v.position;
            let taut = taut(link, r.norm());
            watch.cable_step(&CableStep {
                t,
                cable: self.cable_index[c],
                tension: if taut { tensions[c].max(0.0) } else { 0.0 },
                taut,
                offset: r,
            });
        }
        let Some(i) = self.vehicle_index.iter().position(|&v| v == 0) else {
            return;
        };
        let state = self.now.vehicles[i];
        let environment = self.drive.surroundings[i]
            .as_mut()
            .map(|s| s.sample(t, &state));
        let (rotor_rpm, command, control) = match &self.drive.flights[i] {
            Some(flight) => {
                let (rpm, command, control) = flight.step_view(n, t, &state);
                (rpm, command, Some(control))
            }
            None => (self.drive.open[i].rpm, self.drive.open[i].wrench, None),
        };
        watch.vehicle_step(&StepSample {
            t,
            state,
            rotor_rpm,
            command,
            control,
            environment,
        });
    }
}
