//! The figures of a world of several bodies: each cable's
//! tension, each load's swing from the vertical per cable, and the drift
//! of the world's energy and momenta where the physics conserves them.
//! Filled sample by sample from plain data, like the other time series.

use super::Figures;
use super::control::Held;
use super::draw::{Guide, Panel};
use super::series::Series;
use crate::sim::cable::Cable;
use crate::sim::dynamics::Model;
use crate::sim::world::{CableStep, energy};
use crate::sim::{WorldSample, WorldSpec};

/// File stems of the world figures, in the order they are written.
pub const WORLD_FIGURES: [&str; 3] = ["tension", "swing", "world-drift"];

/// What the world's figures need to know: the world itself, and which of
/// its energy and momenta the physics holds constant.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldSetup {
    /// The world.
    pub world: WorldSpec,
    /// Energy is conserved: every rotor off for the whole run (no
    /// controller) and no elastic cable damped. A slack-to-taut jerk of an
    /// inextensible cable still takes its share (noted on the figure).
    pub energy: bool,
    /// Linear and angular momentum are conserved: every rotor off, and
    /// gravity off.
    pub momentum: bool,
}

impl WorldSetup {
    /// The setup of `world`, or `None` for a single drone (which has only
    /// the time-series figures of its one vehicle).
    pub fn of(world: &WorldSpec) -> Option<Self> {
        if world.is_single() {
            return None;
        }
        let rotors_off = rotors_off(world);
        let undamped = world.cables.iter().all(|c| match c.law {
            Cable::Inextensible => true,
            Cable::Elastic { damping, .. } => damping == 0.0,
        });
        Some(WorldSetup {
            world: world.clone(),
            energy: rotors_off && undamped,
            momentum: rotors_off && world.gravity == 0.0,
        })
    }

    /// Why a figure is not drawn, for the run's report.
    pub(super) fn skipped(&self) -> Vec<String> {
        let mut skipped = Vec::new();
        if self.world.cables.is_empty() {
            skipped.push("tension, swing: not drawn, the world has no cables".to_string());
        }
        if !self.energy && !self.momentum {
            let why = if rotors_off(&self.world) {
                "an elastic cable is damped and gravity acts"
            } else {
                "a rotor turns or a controller flies"
            };
            skipped.push(format!(
                "world-drift: not drawn, {why}, so neither energy nor momentum is conserved"
            ));
        }
        skipped
    }
}

/// The world's conserved quantities at t = 0, and the scales their drift
/// is measured against.
#[derive(Debug, Clone, Copy)]
struct Start {
    energy: f64,
    momentum: nalgebra::Vector3<f64>,
    angular: nalgebra::Vector3<f64>,
    /// Sums of the magnitudes of the terms of each, at t = 0.
    scales: [f64; 3],
}

/// The world figures' series while samples come in.
pub(super) struct WorldSeries {
    setup: WorldSetup,
    models: Vec<Model>,
    tension: Vec<Series>,
    swing: Vec<Series>,
    slack: Vec<Held>,
    drift_energy: Vec<Series>,
    drift_momentum: Vec<Series>,
    /// The largest drift of each of `drift_energy`, then `drift_momentum`.
    largest: Vec<f64>,
    start: Option<Start>,
    was_taut: Vec<Option<bool>>,
    jerks: u64,
    first_jerk: Option<f64>,
    /// Energy the jerks took up to the last sample, J.
    energy_lost: f64,
}

impl WorldSeries {
    /// Ready for a run of `samples` output samples at `fps`.
    pub(super) fn new(setup: WorldSetup, samples: u64, fps: u32) -> Self {
        let cables = &setup.world.cables;
        let per_cable = |label: &dyn Fn(&str) -> String| -> Vec<Series> {
            cables
                .iter()
                .map(|c| Series::new(label(&c.name), samples))
                .collect()
        };
        let tension = per_cable(&|n| format!("T {n}"));
        let swing = per_cable(&|n| format!("φ {n}"));
        let models = setup
            .world
            .vehicles
            .iter()
            .map(|v| Model::new(v.params))
            .collect();
        let series = |on: bool, labels: &[&str]| match on {
            true => Series::each(labels, samples),
            false => Vec::new(),
        };
        WorldSeries {
            models,
            tension,
            swing,
            slack: cables.iter().map(|_| Held::new(samples, fps)).collect(),
            drift_energy: series(setup.energy, &["energy |E − E₀| / ΣE₀"]),
            drift_momentum: series(
                setup.momentum,
                &["momentum |p − p₀| / Σp₀", "angular momentum |L − L₀| / ΣL₀"],
            ),
            largest: vec![0.0; usize::from(setup.energy) + 2 * usize::from(setup.momentum)],
            start: None,
            was_taut: vec![None; cables.len()],
            jerks: 0,
            first_jerk: None,
            energy_lost: 0.0,
            setup,
        }
    }

    /// Take one sample of the world.
    pub(super) fn push(&mut self, sample: &WorldSample) {
        let t = sample.t;
        for k in 0..self.setup.world.cables.len() {
            let cable = &self.setup.world.cables[k];
            let (Some(vehicle), Some(load), Some(state)) = (
                sample.vehicles.get(cable.vehicle),
                sample.loads.get(cable.load),
                sample.cables.get(k),
            ) else {
                continue;
            };
            let offset = load.position - vehicle.state.position;
            self.push_cable(k, t, state.tension, state.taut, &offset, Some(sample.index));
        }
        if !(self.setup.energy || self.setup.momentum) {
            return;
        }
        let world = &self.setup.world;
        // What the jerks took is counted back in: E plus it holds.
        let e = energy::energy(world, sample) + sample.energy_lost;
        self.energy_lost = sample.energy_lost;
        let p = energy::momentum(world, sample);
        let l = energy::angular_momentum(world, sample);
        let start = *self.start.get_or_insert_with(|| Start {
            energy: e,
            momentum: p,
            angular: l,
            scales: scales(world, &self.models, sample),
        });
        let relative = |drift: f64, scale: f64| if scale > 0.0 { drift / scale } else { drift };
        let mut drifts = [0.0; 3];
        let mut n = 0;
        if self.setup.energy {
            drifts[0] = relative((e - start.energy).abs(), start.scales[0]);
            n = 1;
        }
        if self.setup.momentum {
            drifts[n] = relative((p - start.momentum).norm(), start.scales[1]);
            drifts[n + 1] = relative((l - start.angular).norm(), start.scales[2]);
        }
        let series = self.drift_energy.iter_mut().chain(&mut self.drift_momentum);
        for ((s, largest), &d) in series.zip(&mut self.largest).zip(&drifts) {
            s.push(t, d);
            if d.is_finite() && d > *largest {
                *largest = d;
            }
        }
    }

    /// Take one cable after an integration step between two samples, so
    /// that a jerk shorter than a sample interval is in the tension
    /// figure (its slack marks the stretch of the nearest sample, not
    /// counted as a sample).
    pub(super) fn push_cable_step(&mut self, step: &CableStep) {
        let k = step.cable;
        if k < self.tension.len() {
            self.push_cable(k, step.t, step.tension, step.taut, &step.offset, None);
        }
    }

    /// Cable `k` at `t`: its tension, N, whether taut, and the offset from
    /// its drone to its load, m; `index` of a sample (`None` for a step).
    fn push_cable(
        &mut self,
        k: usize,
        t: f64,
        tension: f64,
        taut: bool,
        offset: &nalgebra::Vector3<f64>,
        index: Option<u64>,
    ) {
        self.tension[k].push(t, tension);
        self.swing[k].push(t, swing_angle(offset).to_degrees());
        if !taut {
            self.slack[k].push_at(index, t);
        }
        let inextensible = self.setup.world.cables[k].law == Cable::Inextensible;
        if inextensible && self.was_taut[k] == Some(false) && taut {
            self.jerks += 1;
            self.first_jerk.get_or_insert(t);
        }
        self.was_taut[k] = Some(taut);
    }

    /// The largest drift of each quantity of `world-drift`, where drawn.
    pub(super) fn drifts(&self) -> Vec<super::Drift> {
        let series = self.drift_energy.iter().chain(&self.drift_momentum);
        series
            .zip(&self.largest)
            .map(|(s, &largest)| super::Drift {
                quantity: s.label.clone(),
                largest,
            })
            .collect()
    }

    /// Add the figures to `figures`.
    pub(super) fn figures(self, figures: &mut Figures) {
        let [tension, swing, drift] = WORLD_FIGURES;
        let world = &self.setup.world;
        if !world.cables.is_empty() {
            let mut panel = Panel::new("cable tension T (N)", false);
            panel.guides = weight_guides(world);
            let slack = Held::mark_panel(&self.slack, &mut panel, |k| world.cables[k].name.clone());
            let slack_note = if slack.is_empty() {
                "Every cable was taut at every sample and step.".to_string()
            } else {
                format!(
                    "Bars on top (first cable on top): where the cable was slack, at a sample or a step between (samples slack: {}).",
                    slack.join(", ")
                )
            };
            figures.add(
                tension,
                "Cable tension",
                vec![(panel, self.tension)],
                &[&slack_note],
            );
            figures.add(
                swing,
                "Swing of each load from the vertical",
                vec![(
                    Panel::new("swing angle φ between q and e3 (deg)", false),
                    self.swing,
                )],
                &["φ = ∠(q, e3), q = (x_L − x)/|x_L − x| from the cable's drone to its load: 0° hanging straight down, 90° level with the drone."],
            );
        }
        if self.setup.energy || self.setup.momentum {
            let mut panels = Vec::new();
            if self.setup.energy {
                panels.push((Panel::new("relative energy drift", true), self.drift_energy));
            }
            if self.setup.momentum {
                panels.push((
                    Panel::new("relative momentum drift", true),
                    self.drift_momentum,
                ));
            }
            let mut notes = vec![
                "Each drift is relative to the sum of the magnitudes of its terms at t = 0 (absolute where that is 0):".to_string(),
                "ΣE₀ of every kinetic, rotational, |m g z| and elastic energy; Σp₀ = Σ m|v|; ΣL₀ = Σ m|x × v| + |R J ω|.".to_string(),
            ];
            if self.setup.energy && (self.jerks > 0 || self.energy_lost > 0.0) {
                notes.push(format!(
                    "E counts back what the slack-to-taut jerks took, μ (q·(v_L − v))²/2 each: {:.6e} J in all ({} seen between samples, the first by t = {:.4} s).",
                    self.energy_lost,
                    self.jerks,
                    self.first_jerk.unwrap_or_default()
                ));
            }
            if !self.setup.momentum {
                notes.push(
                    "Momentum is not drawn: gravity acts, so linear and angular momentum change."
                        .to_string(),
                );
            } else if !self.setup.energy {
                notes.push(
                    "Energy is not drawn: a damped elastic cable takes energy out.".to_string(),
                );
            }
            let notes: Vec<&str> = notes.iter().map(String::as_str).collect();
            figures.add(drift, "Drift of the world's invariants", panels, &notes);
        }
    }
}

/// True when no vehicle has a controller and every rotor speed it is ever
/// given is 0: no thrust and no torque at any time.
fn rotors_off(world: &WorldSpec) -> bool {
    world
        .vehicles
        .iter()
        .all(|v| v.controller.is_none() && v.rotors.all_speeds().iter().all(|&w| w == 0.0))
}

/// The angle of `r` from e3 (down), rad, in [0, pi]: `atan2(|r x e3|, r . e3)`,
/// accurate near 0 and pi, where `acos` is not.
pub fn swing_angle(r: &nalgebra::Vector3<f64>) -> f64 {
    r.x.hypot(r.y).atan2(r.z)
}

/// Dashed lines at the weight `mL g` of each load that hangs from one
/// cable only: its tension hanging at rest.
fn weight_guides(world: &WorldSpec) -> Vec<Guide> {
    let g = world.gravity;
    if g == 0.0 {
        return Vec::new();
    }
    world
        .loads
        .iter()
        .enumerate()
        .filter(|(k, _)| world.cables.iter().filter(|c| c.load == *k).count() == 1)
        .map(|(_, load)| {
            let weight = load.mass * g;
            Guide::new(format!("{} weight mL g = {weight:.4} N", load.name), weight)
        })
        .collect()
}

/// The sums of the magnitudes of the terms of the energy, the momentum and
/// the angular momentum of `sample`.
fn scales(world: &WorldSpec, models: &[Model], sample: &WorldSample) -> [f64; 3] {
    let g = world.gravity;
    let mut sums = [0.0; 3];
    for ((vehicle, model), s) in world.vehicles.iter().zip(models).zip(&sample.vehicles) {
        let (m, x, v) = (vehicle.params.mass, s.state.position, s.state.velocity);
        sums[0] +=
            0.5 * m * v.norm_squared() + model.rotational_energy(&s.state) + (m * g * x.z).abs();
        sums[1] += m * v.norm();
        sums[2] += m * x.cross(&v).norm() + model.angular_momentum(&s.state).norm();
    }
    for (load, s) in world.loads.iter().zip(&sample.loads) {
        let (m, x, v) = (load.mass, s.position, s.velocity);
        sums[0] += 0.5 * m * v.norm_squared() + (m * g * x.z).abs();
        sums[1] += m * v.norm();
        sums[2] += m * x.cross(&v).norm();
    }
    for cable in &world.cables {
        if let (Cable::Elastic { stiffness, .. }, Some(vehicle), Some(load)) = (
            cable.law,
            sample.vehicles.get(cable.vehicle),
            sample.loads.get(cable.load),
        ) {
            let stretch = ((load.position - vehicle.state.position).norm() - cable.length).max(0.0);
            sums[0] += 0.5 * stiffness * stretch * stretch;
        }
    }
    sums
}

#[cfg(test)]
#[path = "world_tests.rs"]
mod tests;
