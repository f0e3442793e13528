//! Whether a closed loop kept its vehicle: per controlled vehicle, the
//! largest position error |x - xd| and tilt from level over the run, and
//! the verdict at its end, so that a run that dropped the drone or left it
//! upside down does not exit 0 with only a summary about rotor limits.
//!
//! A vehicle is **lost** when the run lasted at least [`SETTLE_S`] and, at
//! its end, the position error is more than [`LOST_ERROR_M`] and
//! - it is upside down (tilted more than [`LOST_TILT_DEG`] from level), or
//! - the error grew by more than [`LOST_ERROR_M`] since t = 0 (it went
//!   away from its reference), or
//! - the error is still at least [`STUCK_FRACTION`] of what it was at
//!   t = 0 (it never went toward it).
//!
//! A lost vehicle's run writes every output whole and then exits 1
//! (docs/files.md). A shorter run (a setpoint 1 m off or a tumble being
//! recovered, cut by `--end 0.5`) is not judged: the vehicle may be on its
//! way.

use crate::sim::WorldSample;

/// Tilt from level past which a vehicle at the end of its run is lost:
/// upside down, deg.
pub const LOST_TILT_DEG: f64 = 90.0;

/// Position error at the end of a run under which a vehicle is never
/// lost, and the growth of the error since t = 0 past which it is, m.
pub const LOST_ERROR_M: f64 = 0.5;

/// Shortest run whose vehicles are judged, s.
pub const SETTLE_S: f64 = 2.0;

/// Share of the error at t = 0 still there at the end that counts as
/// never having gone toward the reference.
pub const STUCK_FRACTION: f64 = 0.9;

/// One controlled vehicle's flight so far.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Flight {
    /// Index of the vehicle in the world.
    pub vehicle: usize,
    /// |x - xd| at t = 0, m.
    pub first_error: f64,
    /// |x - xd| at the last sample, m.
    pub last_error: f64,
    /// Largest |x - xd| over the samples, m.
    pub max_error: f64,
    /// Tilt from level at the last sample, deg.
    pub last_tilt_deg: f64,
    /// Largest tilt from level over the samples, deg.
    pub max_tilt_deg: f64,
    /// Time of the last sample, s.
    pub t: f64,
}

impl Flight {
    /// Why the vehicle is lost at the end, or `None` where it is not.
    pub fn lost(&self) -> Option<String> {
        if self.t < SETTLE_S || self.last_error <= LOST_ERROR_M {
            return None;
        }
        let off = format!(
            "{:.3} m from its reference at t = {:.3} s ({:.3} m at t = 0)",
            self.last_error, self.t, self.first_error
        );
        if self.last_tilt_deg > LOST_TILT_DEG {
            return Some(format!(
                "ends upside down ({:.0} deg from level), {off}",
                self.last_tilt_deg
            ));
        }
        if self.last_error > self.first_error + LOST_ERROR_M {
            return Some(format!("went away from its reference: {off}"));
        }
        if self.last_error >= STUCK_FRACTION * self.first_error {
            return Some(format!("never went toward its reference: {off}"));
        }
        None
    }
}

/// The flights of a world's controlled vehicles, fed every sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FlightWatch {
    flights: Vec<Flight>,
    started: bool,
}

impl FlightWatch {
    /// Take in one sample (a few flops per vehicle).
    pub fn push(&mut self, sample: &WorldSample) {
        if !self.started {
            self.started = true;
            for (i, v) in sample.vehicles.iter().enumerate() {
                if let Some(c) = v.control {
                    let e = c.position_error.norm();
                    self.flights.push(Flight {
                        vehicle: i,
                        first_error: e,
                        ..Flight::default()
                    });
                }
            }
        }
        for flight in &mut self.flights {
            let v = &sample.vehicles[flight.vehicle];
            let Some(c) = v.control else { continue };
            let error = c.position_error.norm();
            let tilt = v.state.rotation[(2, 2)]
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees();
            flight.last_error = error;
            flight.max_error = flight.max_error.max(error);
            flight.last_tilt_deg = tilt;
            flight.max_tilt_deg = flight.max_tilt_deg.max(tilt);
            flight.t = sample.t;
        }
    }

    /// Each controlled vehicle's flight.
    pub fn flights(&self) -> &[Flight] {
        &self.flights
    }

    /// `name: why` for each lost vehicle, `names` giving the vehicles'.
    pub fn lost(&self, names: &[&str]) -> Vec<String> {
        self.flights
            .iter()
            .filter_map(|f| {
                f.lost()
                    .map(|why| format!("{} {why}", names.get(f.vehicle).unwrap_or(&"vehicle")))
            })
            .collect()
    }
}
