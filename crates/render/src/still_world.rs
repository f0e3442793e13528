//! The still's part of a world of several bodies: the other drones'
//! poses and paths, the loads at the pose times and their paths, the
//! cables at the pose times, placed (and moved apart in time with the
//! first drone where the vehicles stay in place), framed, and named in
//! the legend. A single drone's [`StillWorld`] is empty and adds nothing.

use nalgebra::Vector3;

use super::{PoseSample, Spread};
use crate::scene::{BodyTrace, CableMark, LoadMark, catenary};
use crate::{PoseMark, TracePoint};

/// A drone after the first, over the run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StillBody {
    /// Its name (its label).
    pub name: String,
    /// Its samples at the pose times (those of [`StillInput::poses`](super::StillInput::poses)).
    pub poses: Vec<PoseSample>,
    /// Its whole path, oldest first.
    pub path: Vec<TracePoint>,
}

/// A load over the run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StillLoad {
    /// Radius it is drawn with, m.
    pub radius: f64,
    /// Its centre at the pose times, NED, m.
    pub positions: Vec<Vector3<f64>>,
    /// Its whole path, oldest first.
    pub path: Vec<TracePoint>,
}

/// What a still shows of a world beyond its first drone; empty (the
/// default) for a single drone.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StillWorld {
    /// The names of the bodies: the vehicles (the first included), then
    /// the loads (the legend names them by colour).
    pub names: Vec<String>,
    /// The vehicles after the first.
    pub vehicles: Vec<StillBody>,
    /// The loads.
    pub loads: Vec<StillLoad>,
    /// The cables at each pose time (outer: the poses, in order).
    pub cables: Vec<Vec<CableMark>>,
    /// Top of the tension scale, N, where the world has cables.
    pub tension_max: Option<f64>,
    /// The reference paths of the vehicles after the first (empty for
    /// one without a controller): drawn dashed as the first's.
    pub references: Vec<Vec<TracePoint>>,
}

impl StillWorld {
    /// True for a single drone: nothing beyond the first vehicle.
    pub fn is_empty(&self) -> bool {
        self.vehicles.is_empty() && self.loads.is_empty() && self.tension_max.is_none()
    }

    /// The positions the picture must frame beyond the first drone's:
    /// the other vehicles' paths and poses (`vehicles`), or those and the
    /// loads' and the slack cables' lowest points too.
    pub(super) fn points(&self, vehicles_only: bool) -> Vec<Vector3<f64>> {
        let mut points: Vec<Vector3<f64>> = Vec::new();
        for body in &self.vehicles {
            points.extend(body.path.iter().map(|p| p.position));
            points.extend(body.poses.iter().map(|p| p.position));
        }
        for path in &self.references {
            points.extend(path.iter().map(|p| p.position));
        }
        if vehicles_only {
            return points;
        }
        for load in &self.loads {
            points.extend(load.path.iter().map(|p| p.position));
            points.extend(load.positions.iter().copied());
        }
        points.extend(self.slack_lows());
        points
    }

    /// The lowest point of each slack cable's hanging curve.
    fn slack_lows(&self) -> impl Iterator<Item = Vector3<f64>> + '_ {
        self.cables
            .iter()
            .flatten()
            .filter(|c| !c.taut)
            .filter_map(|c| Some(catenary(c.from, c.to, c.length)?.lowest()))
    }

    /// Move everything apart in time as the first drone's poses were
    /// (`times`: the pose times).
    pub(super) fn spread(&mut self, spread: &Spread, times: &[f64]) {
        for body in &mut self.vehicles {
            body.path
                .iter_mut()
                .for_each(|p| p.position = spread.apply(p.position, p.t));
            body.poses
                .iter_mut()
                .for_each(|p| p.position = spread.apply(p.position, p.t));
        }
        for path in &mut self.references {
            path.iter_mut()
                .for_each(|p| p.position = spread.apply(p.position, p.t));
        }
        for load in &mut self.loads {
            load.path
                .iter_mut()
                .for_each(|p| p.position = spread.apply(p.position, p.t));
            for (p, &t) in load.positions.iter_mut().zip(times) {
                *p = spread.apply(*p, t);
            }
        }
        for (cables, &t) in self.cables.iter_mut().zip(times) {
            for cable in cables {
                cable.from = spread.apply(cable.from, t);
                cable.to = spread.apply(cable.to, t);
            }
        }
    }

    /// The spheres the fit camera frames beyond the first drone's: every
    /// 64th point of each path, the poses (`reach`: the triads' reach),
    /// the loads with their drawn radius (times `scale`, the drone's
    /// drawing factor), the slack cables' lowest points.
    pub(super) fn spheres(&self, reach: f64, scale: f64) -> Vec<(Vector3<f64>, f64)> {
        let mut spheres = Vec::new();
        let sampled = |path: &[TracePoint], r: f64, out: &mut Vec<(Vector3<f64>, f64)>| {
            let every = (path.len() / 64).max(1);
            out.extend(path.iter().step_by(every).map(|p| (p.position, r)));
        };
        for body in &self.vehicles {
            sampled(&body.path, reach, &mut spheres);
            spheres.extend(body.poses.iter().map(|p| (p.position, reach)));
        }
        for path in &self.references {
            sampled(path, reach, &mut spheres);
        }
        for load in &self.loads {
            let r = (load.radius * scale).max(0.0);
            sampled(&load.path, r, &mut spheres);
            spheres.extend(load.positions.iter().map(|&p| (p, r)));
        }
        spheres.extend(self.slack_lows().map(|p| (p, 0.0)));
        spheres
    }

    /// The marks: the other drones' poses (faint as `alpha`, in their
    /// colours, the last one of each labelled with its name), their and
    /// the loads' paths, the loads at the pose times, the cables.
    pub(super) fn marks(
        &self,
        alpha: f32,
    ) -> (Vec<PoseMark>, Vec<BodyTrace>, Vec<LoadMark>, Vec<CableMark>) {
        let mut poses = Vec::new();
        let mut traces = Vec::new();
        for (i, body) in self.vehicles.iter().enumerate() {
            let colour = i + 1;
            let last = body.poses.len().saturating_sub(1);
            poses.extend(body.poses.iter().enumerate().map(|(k, s)| PoseMark {
                desired_rotation: s.desired_rotation,
                saturated: s.saturated,
                label: (k == last).then(|| body.name.clone()),
                colour: Some(colour),
                ..PoseMark::new(s.position, s.rotation, alpha)
            }));
            traces.push(BodyTrace {
                points: body.path.clone(),
                colour,
            });
        }
        let first_load = self.vehicles.len() + 1;
        let mut loads = Vec::new();
        for (j, load) in self.loads.iter().enumerate() {
            let colour = first_load + j;
            loads.extend(load.positions.iter().map(|&position| LoadMark {
                position,
                radius: load.radius,
                colour,
            }));
            traces.push(BodyTrace {
                points: load.path.clone(),
                colour,
            });
        }
        let cables = self.cables.iter().flatten().copied().collect();
        (poses, traces, loads, cables)
    }
}
