//! The time-series figures of one run (position, velocity, body rates,
//! attitude, rotor speeds, orthogonality of R, the drift of the
//! torque-free invariants, the closed-loop figures of `control.rs` where a
//! controller flies the run, and the environment's of `environment.rs`
//! where its parts are on), filled sample by sample from plain
//! data. In a world of several bodies these figures show its first
//! vehicle, and the world's own figures (`world.rs`) follow them.

use std::path::Path;

use super::control::{CONTROL_FIGURES, ControlSeries, ControlSetup, ROTORS};
use super::draw::Panel;
use super::environment::{EnvironmentSeries, EnvironmentSetup};
use super::series::{Series, Unwrap};
use super::world::{WorldSeries, WorldSetup};
use super::{Figures, OutputError, PlotError, PlotReport, PlotSize};
use crate::sim::dynamics::Model;
use crate::sim::run::RunSpec;
use crate::sim::world::CableStep;
use crate::sim::{
    Integrator, Invariants, Sample, SimError, State, StepSample, VehicleParams, WorldSample,
    WorldSpec, so3,
};

/// One figure's quantities while samples come in.
struct Group {
    stem: &'static str,
    quantity: &'static str,
    y_label: &'static str,
    log: bool,
    series: Vec<Series>,
}

impl Group {
    fn new(
        stem: &'static str,
        quantity: &'static str,
        y_label: &'static str,
        log: bool,
        labels: &[&str],
        expected: u64,
    ) -> Self {
        Group {
            stem,
            quantity,
            y_label,
            log,
            series: Series::each(labels, expected),
        }
    }

    fn push(&mut self, t: f64, values: &[f64]) {
        for (series, &v) in self.series.iter_mut().zip(values) {
            series.push(t, v);
        }
    }
}

/// What the time-series figures are of: plain data about the run.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesSetup {
    /// Scenario name, for the titles.
    pub scenario: String,
    /// Integrator, for the titles.
    pub integrator: Integrator,
    /// Integration step used, s.
    pub step: f64,
    /// Output samples the run will give.
    pub samples: u64,
    /// Output samples per second of simulated time.
    pub fps: u32,
    /// The vehicle.
    pub params: VehicleParams,
    /// The invariants at t = 0 where the run is torque-free and spinning:
    /// then the drift figure is drawn.
    pub invariants: Option<Invariants>,
    /// The controller, where one flies the run: then the closed-loop
    /// figures are drawn.
    pub control: Option<ControlSetup>,
    /// The parts of the environment with figures that are on, where any
    /// is: then the environment's figures are drawn.
    pub environment: Option<EnvironmentSetup>,
    /// The world, where it is not a single drone: then the per-vehicle
    /// figures name the vehicle they show (the first), and the world's
    /// figures follow them.
    pub world: Option<WorldSetup>,
}

impl SeriesSetup {
    /// The setup of a run of `spec` named `scenario`.
    pub fn of(scenario: &str, spec: &RunSpec) -> Self {
        SeriesSetup {
            scenario: scenario.to_string(),
            integrator: spec.integrator,
            step: spec.step(),
            samples: spec.sample_count(),
            fps: spec.fps,
            params: spec.params,
            invariants: Invariants::of(spec, &Model::new(spec.params)),
            control: ControlSetup::of(spec),
            environment: EnvironmentSetup::of(spec),
            world: None,
        }
    }

    /// The setup of a run of `world` named `scenario`: its first vehicle's
    /// figures, and the world's where it is not a single drone (a single
    /// drone's setup is [`SeriesSetup::of`] its run).
    pub fn of_world(scenario: &str, world: &WorldSpec) -> Self {
        SeriesSetup {
            world: WorldSetup::of(world),
            ..SeriesSetup::of(scenario, &world.run(0))
        }
    }
}

/// The time-series figures of one run, filled sample by sample.
pub struct TimeSeries {
    scenario: String,
    integrator: Integrator,
    step: f64,
    t_end: f64,
    model: Model,
    invariants: Option<Invariants>,
    yaw: Unwrap,
    groups: Vec<Group>,
    control: Option<ControlSeries>,
    environment: Option<EnvironmentSeries>,
    world: Option<WorldSeries>,
    /// The name of the vehicle the per-vehicle figures show, where the
    /// world has several bodies.
    vehicle: Option<String>,
    skipped: Vec<String>,
    ended_at: Option<f64>,
    /// Why the run stopped early, for the note: "its state became
    /// non-finite", or the controller's error.
    end_reason: String,
}

impl TimeSeries {
    /// Ready to take the samples of the run `setup` describes.
    pub fn new(setup: SeriesSetup) -> Self {
        let n = setup.samples;
        let model = Model::new(setup.params);
        let invariants = setup.invariants;
        let mut groups = vec![
            Group::new(
                "position",
                "Position",
                "position (m, inertial NED)",
                false,
                &["x (north)", "y (east)", "z (down)"],
                n,
            ),
            Group::new(
                "velocity",
                "Velocity",
                "velocity (m/s, inertial NED)",
                false,
                &["vx (north)", "vy (east)", "vz (down)"],
                n,
            ),
            Group::new(
                "body-rate",
                "Body rates",
                "body angular velocity ω (rad/s, body frame)",
                false,
                &["ω1 (nose)", "ω2 (starboard)", "ω3 (down)"],
                n,
            ),
            Group::new(
                "attitude",
                "Attitude",
                "ZYX Euler angles (deg)",
                false,
                &["roll φ", "pitch θ", "yaw ψ (unwrapped)"],
                n,
            ),
            Group::new(
                "rotors",
                "Rotor speeds",
                "rotor speed Ω (rpm)",
                false,
                &ROTORS,
                n,
            ),
            Group::new(
                "orthogonality",
                "Orthogonality of R",
                "largest entry of |RᵀR − I|",
                true,
                &["|RᵀR − I|"],
                n,
            ),
        ];
        if invariants.is_some() {
            groups.push(Group::new(
                "drift",
                "Drift of the torque-free invariants",
                "relative drift",
                true,
                &["energy |E − E₀| / E₀", "momentum |L − L₀| / |L₀|"],
                n,
            ));
        }
        TimeSeries {
            scenario: setup.scenario,
            integrator: setup.integrator,
            step: setup.step,
            t_end: (n.saturating_sub(1)) as f64 / f64::from(setup.fps),
            model,
            invariants,
            yaw: Unwrap::default(),
            groups,
            control: setup.control.map(|c| ControlSeries::new(c, n, setup.fps)),
            vehicle: setup
                .world
                .as_ref()
                .map(|w| w.world.vehicles[0].name.clone()),
            skipped: setup
                .world
                .as_ref()
                .map_or_else(Vec::new, WorldSetup::skipped)
                .into_iter()
                .chain(setup.environment.iter().flat_map(EnvironmentSetup::skipped))
                .collect(),
            environment: setup.environment.map(|e| EnvironmentSeries::new(e, n)),
            world: setup.world.map(|w| WorldSeries::new(w, n, setup.fps)),
            ended_at: None,
            end_reason: String::new(),
        }
    }

    /// Take one sample. Any of its values may be non-finite: those are
    /// left out of their lines and reported.
    pub fn push(&mut self, sample: &Sample) {
        self.take(&sample.step(), Some(sample.index));
    }

    /// Take one integration step between two samples (the first
    /// vehicle's; see [`crate::sim::WorldSimulation::next_watched`]): its
    /// state, its rotor speeds, its controller's figures and its
    /// environment go into their lines, so that no event between two
    /// samples is lost.
    pub fn push_step(&mut self, step: &StepSample) {
        self.take(step, None);
    }

    /// Take sample `index`, or (`index` `None`) a step between two.
    fn take(&mut self, step: &StepSample, index: Option<u64>) {
        self.push_state(step.t, &step.state, &step.rotor_rpm);
        if let Some(control) = self.control.as_mut() {
            control.push(step, index);
        }
        if let (Some(environment), Some(e)) = (self.environment.as_mut(), &step.environment) {
            environment.push(step.t, e);
        }
    }

    /// Take one cable of the world after an integration step between two
    /// samples, into the world's figures (tension, swing).
    pub fn push_cable_step(&mut self, step: &CableStep) {
        if let Some(world) = self.world.as_mut() {
            world.push_cable_step(step);
        }
    }

    /// The state's lines at `t`, and the rotors' at `rpm`.
    fn push_state(&mut self, t: f64, s: &State, rpm: &[f64; 4]) {
        let [roll, pitch, yaw] = so3::to_euler_zyx(&s.rotation);
        let yaw = self.yaw.next(yaw);
        let drift = self.invariants.map(|inv| inv.drift(&self.model, s));
        let values: [Option<&[f64]>; 6] = [
            Some(s.position.as_slice()),
            Some(s.velocity.as_slice()),
            Some(s.body_rate.as_slice()),
            Some(&[roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()]),
            Some(rpm.as_slice()),
            Some(&[s.orthogonality_error()]),
        ];
        for (group, v) in self.groups.iter_mut().zip(values) {
            if let Some(v) = v {
                group.push(t, v);
            }
        }
        if let (Some((energy, momentum)), Some(group)) = (drift, self.groups.get_mut(6)) {
            group.push(t, &[energy, momentum]);
        }
    }

    /// Take one sample of the world: its first vehicle's, and the
    /// world's figures' (where the setup has a world).
    pub fn push_world(&mut self, sample: &WorldSample) {
        self.push(sample.first());
        if let Some(world) = self.world.as_mut() {
            world.push(sample);
        }
    }

    /// Note that the run stopped with `error` (the figures then end at its
    /// last finite sample and say so).
    pub fn end_early(&mut self, error: &SimError) {
        self.ended_at = Some(error.time());
        self.end_reason = match error {
            SimError::NonFinite { .. } => "its state became non-finite".to_string(),
            SimError::Controller(e) => format!("its controller could not fly it ({e})"),
            SimError::Rig(e) => format!("its cables could not be stepped ({e})"),
            SimError::Environment(e) => format!("its environment could not be set up ({e})"),
        };
    }

    /// Write every figure into `dir` (created if missing).
    pub fn write(self, dir: &Path, size: PlotSize) -> Result<PlotReport, PlotError> {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::new(dir, e))?;
        let mut report = PlotReport {
            ended_at: self.ended_at,
            ..PlotReport::default()
        };
        if self.invariants.is_none() {
            report.skipped.push(
                "drift: not drawn, the run is not torque-free and spinning, so energy and angular momentum are not invariants"
                    .to_string(),
            );
        }
        if self.control.is_none() {
            report.skipped.push(format!(
                "{}: not drawn, no controller flies the run",
                CONTROL_FIGURES.join(", ")
            ));
        }
        let mut common_notes = Vec::new();
        if let Some(t) = self.ended_at {
            common_notes.push(format!(
                "The run stopped at t = {t:.4} s: {}. Lines end at the last finite sample.",
                self.end_reason
            ));
        }
        let timing = format!("({}, h = {:.3e} s)", self.integrator, self.step);
        let world_suffix = format!("{} {timing}", self.scenario);
        let suffix = match &self.vehicle {
            None => world_suffix.clone(),
            Some(name) => format!("{}, vehicle {name} {timing}", self.scenario),
        };
        if let Some(world) = &self.world {
            report.drifts = world.drifts();
        }
        let mut figures = Figures::new(&suffix, &common_notes, self.t_end, &mut report.dropped);
        for group in self.groups {
            let panel = Panel::new(group.y_label, group.log);
            figures.add(group.stem, group.quantity, vec![(panel, group.series)], &[]);
        }
        if let Some(control) = self.control {
            control.figures(&mut figures);
        }
        if let Some(environment) = self.environment {
            environment.figures(&mut figures);
        }
        if let Some(world) = self.world {
            figures.title_suffix = &world_suffix;
            world.figures(&mut figures);
        }
        let figures = figures.made;
        report.skipped.extend(self.skipped);
        for mut figure in figures {
            figure.add_automatic_notes();
            report.files.extend(figure.write(dir, size)?);
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plots::{Dropped, TIME_SERIES_FIGURES};
    use crate::scenario::Scenario;
    use crate::sim::Simulation;

    #[test]
    fn nan_values_are_dropped_and_reported_not_plotted() {
        let scenario = Scenario::built_in("spin").unwrap().unwrap();
        let mut plots = TimeSeries::new(SeriesSetup::of(&scenario.name, &scenario.spec()));
        let samples: Vec<Sample> = Simulation::new(&scenario.spec())
            .take(10)
            .map(Result::unwrap)
            .collect();
        for (k, sample) in samples.iter().enumerate() {
            let mut sample = *sample;
            if k >= 6 {
                sample.state.position.x = f64::NAN;
            }
            plots.push(&sample);
        }
        let dir = tempfile::tempdir().unwrap();
        let report = plots.write(dir.path(), "320x240".parse().unwrap()).unwrap();
        assert_eq!(
            report.dropped,
            vec![Dropped {
                figure: "position".into(),
                quantity: "x (north)".into(),
                count: 4,
                first_t: samples[6].t,
            }]
        );
        assert_eq!(report.files.len(), 2 * TIME_SERIES_FIGURES.len());
    }
}
