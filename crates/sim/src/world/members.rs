//! Which bodies form a rig, and what a rig asks of its spec: the checks
//! a scenario reader makes up front ([`WorldSpec::check_rigs`]), the same
//! ones [`super::WorldSimulation`] yields as its first item, a
//! [`crate::SimError::Rig`], where they fail.

use super::{MAX_CABLES_PER_RIG, WorldSpec};
use crate::control::ControlRate;
use crate::grid::gcd;
use crate::integrator::Integrator;

/// Largest common step grid, Hz, of a rig's sample rate and controller
/// rates (their lcm): 1 MHz. Rates of 500 and 499 Hz at 60 fps would ask
/// for 7.5 MHz (a step of 0.13 us); give a rig's controllers one rate.
pub const MAX_RIG_GRID_HZ: u64 = 1_000_000;

/// The bodies of one rig: indices into the world's vehicles, loads and
/// cables, ascending. Every body of a rig is joined to every other by a
/// path of cables.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RigMembers {
    /// Vehicles, indices into [`WorldSpec::vehicles`].
    pub vehicles: Vec<usize>,
    /// Loads, indices into [`WorldSpec::loads`].
    pub loads: Vec<usize>,
    /// Cables, indices into [`WorldSpec::cables`].
    pub cables: Vec<usize>,
}

/// Why a rig cannot be stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RigError {
    /// A rig's vehicle flies an integrator other than RKMK4.
    #[error(
        "vehicle `{vehicle}` is joined by cables to other bodies and flies the `{integrator}` integrator: a rig is stepped with rkmk4 only"
    )]
    Integrator {
        /// The vehicle's name.
        vehicle: String,
        /// Its integrator.
        integrator: Integrator,
    },
    /// More cables join one rig than [`MAX_CABLES_PER_RIG`].
    #[error(
        "{count} cables join one group of bodies (the one of vehicle or load `{body}`): expected at most {MAX_CABLES_PER_RIG}"
    )]
    TooManyCables {
        /// Cables of the rig.
        count: usize,
        /// A body of the rig.
        body: String,
    },
    /// The lcm of a rig's fps and controller rates is past [`MAX_RIG_GRID_HZ`].
    #[error(
        "the controllers joined by cables to `{body}` and the frame rate need a common step grid of {hz} Hz (the lcm of {fps} fps and their rates): expected at most {MAX_RIG_GRID_HZ} Hz; give them one rate"
    )]
    Grid {
        /// A body of the rig.
        body: String,
        /// Frames per second.
        fps: u32,
        /// The lcm, Hz (saturated at `u64::MAX`).
        hz: u64,
    },
}

impl WorldSpec {
    /// The rigs: the groups of bodies that cables join, each with at
    /// least one cable, in the order of their first vehicle (then load).
    /// Vehicles in no cable are in none (they fly alone), and so are loads
    /// in no cable (a scenario reader refuses those). Cables naming a body
    /// that does not exist are ignored here (a reader refuses them too).
    pub fn rigs(&self) -> Vec<RigMembers> {
        let (nv, nl) = (self.vehicles.len(), self.loads.len());
        // Union-find over the bodies: vehicles 0..nv, then loads.
        let mut parent: Vec<usize> = (0..nv + nl).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        let valid = |c: &&super::CableSpec| c.vehicle < nv && c.load < nl;
        for cable in self.cables.iter().filter(valid) {
            let (a, b) = (
                root(&mut parent, cable.vehicle),
                root(&mut parent, nv + cable.load),
            );
            parent[a.max(b)] = a.min(b);
        }
        let mut rigs: Vec<(usize, RigMembers)> = Vec::new();
        for (c, cable) in self.cables.iter().enumerate().filter(|(_, c)| valid(c)) {
            let r = root(&mut parent, cable.vehicle);
            let at = match rigs.iter().position(|(key, _)| *key == r) {
                Some(at) => at,
                None => {
                    rigs.push((r, RigMembers::default()));
                    rigs.len() - 1
                }
            };
            let members = &mut rigs[at].1;
            members.cables.push(c);
            if !members.vehicles.contains(&cable.vehicle) {
                members.vehicles.push(cable.vehicle);
            }
            if !members.loads.contains(&cable.load) {
                members.loads.push(cable.load);
            }
        }
        rigs.sort_by_key(|(key, _)| *key);
        rigs.into_iter()
            .map(|(_, mut m)| {
                m.vehicles.sort_unstable();
                m.loads.sort_unstable();
                m
            })
            .collect()
    }

    /// The checks a rig must pass to be stepped: every vehicle of a rig
    /// flies RKMK4, a rig has at most [`MAX_CABLES_PER_RIG`] cables, and
    /// the lcm of the fps and its controllers' rates is at most
    /// [`MAX_RIG_GRID_HZ`].
    pub fn check_rigs(&self) -> Result<(), RigError> {
        for rig in self.rigs() {
            check_rig(self, &rig)?;
        }
        Ok(())
    }
}

/// The name of a body of `rig`, for messages.
fn body_name(spec: &WorldSpec, rig: &RigMembers) -> String {
    match rig.vehicles.first() {
        Some(&v) => spec.vehicles[v].name.clone(),
        None => rig
            .loads
            .first()
            .map_or_else(String::new, |&l| spec.loads[l].name.clone()),
    }
}

/// [`WorldSpec::check_rigs`] for one rig.
pub(super) fn check_rig(spec: &WorldSpec, rig: &RigMembers) -> Result<(), RigError> {
    if rig.cables.len() > MAX_CABLES_PER_RIG {
        return Err(RigError::TooManyCables {
            count: rig.cables.len(),
            body: body_name(spec, rig),
        });
    }
    let integrator = spec.timing.integrator;
    if let (Some(&v), true) = (rig.vehicles.first(), integrator != Integrator::Rkmk4) {
        let vehicle = spec.vehicles[v].name.clone();
        return Err(RigError::Integrator {
            vehicle,
            integrator,
        });
    }
    spec.rig_grid(rig).map(|_| ())
}

impl WorldSpec {
    /// A rig's step grid: the steps per sample, the step (s), and each rig
    /// vehicle's steps per controller update (in the order of
    /// `rig.vehicles`; 1 where it has no rate in Hz). With `L` the lcm of
    /// the fps and every controller rate, `n` steps of `1/(L n)` per `1/L`
    /// (the smallest `n` whose step is at most `dt`), by the rule of
    /// [`crate::run::RunSpec::steps_per_sample`] itself, applied to a
    /// spec at the rate L: a rig of one rate has the grid of its vehicles
    /// flying alone.
    pub fn rig_grid(&self, rig: &RigMembers) -> Result<(u64, f64, Vec<u64>), RigError> {
        let rate_of = |v: usize| match self.vehicles[v].controller.as_ref().map(|c| c.rate) {
            Some(ControlRate::Hz(r)) if r > 0 => Some(u64::from(r)),
            _ => None,
        };
        let controlled = rig.vehicles.iter().copied().find(|&v| rate_of(v).is_some());
        let Some(controlled) = controlled else {
            let first = self.run(rig.vehicles.first().copied().unwrap_or(0));
            let count = rig.vehicles.len();
            return Ok((first.steps_per_sample(), first.step(), vec![1; count]));
        };
        let fps = u64::from(self.timing.fps.max(1));
        let mut lcm = fps;
        for &v in &rig.vehicles {
            if let Some(r) = rate_of(v) {
                lcm = (lcm / gcd(lcm, r)).saturating_mul(r);
            }
        }
        if lcm > MAX_RIG_GRID_HZ {
            return Err(RigError::Grid {
                body: body_name(self, rig),
                fps: self.timing.fps,
                hz: lcm,
            });
        }
        let mut base = self.run(controlled);
        if let Some(c) = base.controller.as_mut() {
            c.rate = ControlRate::Hz(lcm as u32);
        }
        let n = base.steps_per_update().unwrap_or(1);
        let per_update = rig
            .vehicles
            .iter()
            .map(|&v| rate_of(v).map_or(1, |r| (lcm / r).saturating_mul(n)))
            .collect();
        Ok((base.steps_per_sample(), base.step(), per_update))
    }
}
