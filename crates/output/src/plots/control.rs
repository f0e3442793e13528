//! The figures of a closed-loop run: the position tracking error and the
//! attitude error (log axes), the rotor speeds against their limits with
//! the spans a rotor was held at one, and the commanded thrust and moment.
//! Filled sample by sample from plain data, like the other time series.

use super::draw::{Guide, Panel, Span};
use super::series::Series;
use super::{Figures, MAX_POINTS_PER_SERIES};
use crate::sim::StepSample;
use crate::sim::control::mixer::RotorLimits;
use crate::sim::run::RunSpec;

/// File stems of the closed-loop figures, in the order they are written.
pub const CONTROL_FIGURES: [&str; 4] = [
    "tracking-error",
    "attitude-error",
    "rotor-limits",
    "thrust-moment",
];

/// What the closed-loop figures need to know of the controller: plain
/// data, filled where the run's plot setup is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlSetup {
    /// The rotor speed limits the mixer keeps to, rpm.
    pub limits: RotorLimits,
}

impl ControlSetup {
    /// The setup of the controller flying `spec`, if one does.
    pub fn of(spec: &RunSpec) -> Option<Self> {
        spec.controller
            .as_ref()
            .map(|c| ControlSetup { limits: c.limits })
    }
}

/// Rotor labels, in the `rotors` figure and the closed-loop ones.
pub(super) const ROTORS: [&str; 4] = [
    "Ω1 front-right",
    "Ω2 front-left",
    "Ω3 rear-left",
    "Ω4 rear-right",
];

/// Which stretches of a run of output samples at `fps` a rotor was held
/// at a limit (or a cable was slack, `world.rs`): the run cut into at
/// most [`MAX_POINTS_PER_SERIES`] buckets of consecutive samples, each
/// marked if any of its samples was held, so memory stays flat.
#[derive(Debug, Clone)]
pub(super) struct Held {
    bucket_len: u64,
    buckets: Vec<bool>,
    fps: u32,
    last_index: u64,
    /// How many samples were marked.
    pub(super) samples: u64,
}

impl Held {
    pub(super) fn new(samples: u64, fps: u32) -> Self {
        let bucket_len = samples.div_ceil(MAX_POINTS_PER_SERIES).max(1);
        Held {
            bucket_len,
            buckets: vec![false; samples.div_ceil(bucket_len) as usize],
            fps,
            last_index: samples.saturating_sub(1),
            samples: 0,
        }
    }

    /// Mark sample `index` and count it.
    pub(super) fn push(&mut self, index: u64) {
        self.mark(index);
        self.samples += 1;
    }

    /// Mark the sample `index` and count it, or, for an integration step
    /// between two samples (`None`), mark the stretch of the sample
    /// nearest to its time `t`, s, without counting it.
    pub(super) fn push_at(&mut self, index: Option<u64>, t: f64) {
        match index {
            Some(k) => self.push(k),
            None => self.mark((t * f64::from(self.fps)).round().max(0.0) as u64),
        }
    }

    /// Mark the stretch of sample `index` without counting it.
    fn mark(&mut self, index: u64) {
        if let Some(b) = self.buckets.get_mut((index / self.bucket_len) as usize) {
            *b = true;
        }
    }

    /// Put the marked stretches of each of `held` (series `i` for the
    /// `i`th) on `panel`, and give `name(i) count` for each that has any.
    pub(super) fn mark_panel(
        held: &[Held],
        panel: &mut Panel,
        name: impl Fn(usize) -> String,
    ) -> Vec<String> {
        let mut counts = Vec::new();
        for (i, held) in held.iter().enumerate() {
            panel.spans.extend(held.spans(i));
            if held.buckets.contains(&true) {
                counts.push(format!("{} {}", name(i), held.samples));
            }
        }
        counts
    }

    /// The marked stretches, s: from half a sample interval before the
    /// first sample of a run of marked buckets to half one after its last.
    fn spans(&self, series: usize) -> Vec<Span> {
        let (fps, last_index) = (self.fps, self.last_index);
        let t = |k: u64| k as f64 / f64::from(fps);
        let half = 0.5 / f64::from(fps);
        let mut spans = Vec::new();
        let mut start = None;
        for (b, &marked) in self.buckets.iter().chain([&false]).enumerate() {
            let b = b as u64;
            match (marked, start) {
                (true, None) => start = Some(b),
                (false, Some(first)) => {
                    let last = (b * self.bucket_len).min(last_index + 1) - 1;
                    spans.push(Span {
                        series,
                        from: t(first * self.bucket_len) - half,
                        to: t(last) + half,
                    });
                    start = None;
                }
                _ => {}
            }
        }
        spans
    }
}

/// The closed-loop figures' series while samples come in.
pub(super) struct ControlSeries {
    limits: RotorLimits,
    tracking: Vec<Series>,
    attitude: Vec<Series>,
    rotors: Vec<Series>,
    thrust: Vec<Series>,
    moment: Vec<Series>,
    held: [Held; 4],
}

impl ControlSeries {
    /// Ready for a run of `samples` output samples at `fps`.
    pub(super) fn new(setup: ControlSetup, samples: u64, fps: u32) -> Self {
        let series = |labels: &[&str]| Series::each(labels, samples);
        ControlSeries {
            limits: setup.limits,
            tracking: series(&["|eₓ| = |x − x_d|"]),
            attitude: series(&["|e_R|", "Ψ = tr(I − R_dᵀR)/2"]),
            rotors: series(&ROTORS),
            thrust: series(&["f (thrust)"]),
            moment: series(&["M1 (roll)", "M2 (pitch)", "M3 (yaw)"]),
            held: std::array::from_fn(|_| Held::new(samples, fps)),
        }
    }

    /// Take what sample `index` shows, or (`index` `None`) one
    /// integration step between two samples, so that a spike shorter than
    /// a sample interval (a rotor saturating between two samples) is in
    /// every closed-loop figure; a rotor held at a limit at a step marks
    /// the stretch of the nearest sample, but is not counted as a sample
    /// held. One without a controller's record (`control` `None`) adds
    /// only its rotor speeds and command.
    pub(super) fn push(&mut self, shown: &StepSample, index: Option<u64>) {
        let t = shown.t;
        for (series, &rpm) in self.rotors.iter_mut().zip(&shown.rotor_rpm) {
            series.push(t, rpm);
        }
        self.thrust[0].push(t, shown.command.thrust_total);
        for (series, m) in self.moment.iter_mut().zip(shown.command.torque.iter()) {
            series.push(t, *m);
        }
        let Some(control) = &shown.control else {
            return;
        };
        self.tracking[0].push(t, control.position_error.norm());
        self.attitude[0].push(t, control.attitude_error.norm());
        let relative = control.desired_rotation.transpose() * shown.state.rotation;
        self.attitude[1].push(t, 0.5 * (3.0 - relative.trace()));
        for (held, saturated) in self.held.iter_mut().zip(control.saturated) {
            if saturated {
                held.push_at(index, t);
            }
        }
    }

    /// Add the four figures to `figures`.
    pub(super) fn figures(self, figures: &mut Figures) {
        let [tracking, attitude, rotors, thrust_moment] = CONTROL_FIGURES;
        figures.add(
            tracking,
            "Position tracking error",
            vec![(
                Panel::new("position error |x − x_d| (m)", true),
                self.tracking,
            )],
            &[],
        );
        figures.add(
            attitude,
            "Attitude error",
            vec![(
                Panel::new("attitude error (dimensionless)", true),
                self.attitude,
            )],
            &["e_R = vee(R_dᵀR − RᵀR_d)/2, so |e_R| = |sin θ| for the angle θ between R and R_d (small again near 180°); Ψ = 1 − cos θ grows all the way to 180°."],
        );

        let limits = self.limits;
        let mut panel = Panel::new("rotor speed Ω (rpm)", false);
        panel.guides = vec![
            Guide::new(format!("min {} rpm", limits.min_rpm), limits.min_rpm),
            Guide::new(format!("max {} rpm", limits.max_rpm), limits.max_rpm),
        ];
        let held = Held::mark_panel(&self.held, &mut panel, |i| format!("Ω{}", i + 1));
        let held_note = if held.is_empty() {
            "No rotor was held at a limit at any sample or step.".to_string()
        } else {
            format!(
                "Bars on top (Ω1 first): where the command held the rotor at a limit, at a sample or a step between (samples held: {}).",
                held.join(", ")
            )
        };
        figures.add(
            rotors,
            "Rotor speeds against their limits",
            vec![(panel, self.rotors)],
            &[&held_note],
        );

        figures.add(
            thrust_moment,
            "Commanded thrust and moment",
            vec![
                (Panel::new("thrust f (N)", false), self.thrust),
                (Panel::new("moment M (N m, body)", false), self.moment),
            ],
            &["The controller's command (f, M), held between its updates; the rotors give it where none is held at a limit."],
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_stretches_are_runs_of_samples_widened_by_half_an_interval() {
        let mut held = Held::new(10, 10);
        for k in [2, 3, 4, 9] {
            held.push(k);
        }
        let spans = held.spans(1);
        assert_eq!(spans.len(), 2, "{spans:?}");
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(
            close(spans[0].from, 0.15) && close(spans[0].to, 0.45),
            "{spans:?}"
        );
        assert!(
            close(spans[1].from, 0.85) && close(spans[1].to, 0.95),
            "{spans:?}"
        );
        assert!(spans.iter().all(|s| s.series == 1));
        assert_eq!(held.samples, 4);
    }

    #[test]
    fn a_long_run_keeps_at_most_the_bucket_limit() {
        let n = 100_000;
        let mut held = Held::new(n, 60);
        assert!(held.buckets.len() as u64 <= MAX_POINTS_PER_SERIES);
        for k in (0..n).filter(|k| k % 3 == 0) {
            held.push(k);
        }
        // Every bucket has a held sample: one stretch over the whole run.
        let spans = held.spans(0);
        assert_eq!(spans.len(), 1);
        assert!((spans[0].to - ((n - 1) as f64 + 0.5) / 60.0).abs() < 1e-9);
        // An index past the run is ignored, not a panic.
        held.push(n + 5);
    }
}

#[cfg(test)]
mod step_tests {
    use super::*;
    use crate::scenario::Scenario;
    use crate::sim::world::{CableStep, StepWatch};

    /// The slowest and the fastest speed of each rotor, rpm.
    #[derive(Debug, Clone, Copy)]
    struct Range([(f64, f64); 4]);

    impl Range {
        const EMPTY: Range = Range([(f64::INFINITY, f64::NEG_INFINITY); 4]);

        fn add(&mut self, rpm: &[f64; 4]) {
            for ((low, high), &w) in self.0.iter_mut().zip(rpm) {
                (*low, *high) = (low.min(w), high.max(w));
            }
        }
    }

    /// Feeds the first vehicle's steps to the closed-loop figures, as the
    /// pipeline does, and keeps each rotor's range over the steps on its own.
    struct Feed<'a> {
        series: &'a mut ControlSeries,
        range: Range,
    }

    impl StepWatch for Feed<'_> {
        fn vehicle_step(&mut self, step: &StepSample) {
            self.range.add(&step.rotor_rpm);
            self.series.push(step, None);
        }

        fn cable_step(&mut self, _: &CableStep) {}
    }

    #[test]
    fn a_closed_loop_rotor_spike_between_two_samples_is_in_the_rotor_figures() {
        // slung-jerk's cable comes taut between two samples: the
        // controller's answer (500 Hz) spins the front rotors up to
        // 21,524 rpm for less than a sample interval, where the samples
        // (60 Hz) see at most 20,987 rpm.
        let scenario = Scenario::built_in("slung-jerk").unwrap().unwrap();
        let mut world = scenario.world.clone();
        world.timing.duration = 1.0;
        let run = &world.run(0);
        let setup = ControlSetup::of(run).unwrap();
        let mut series = ControlSeries::new(setup, run.sample_count(), run.fps);
        let mut simulation = crate::sim::WorldSimulation::new(&world);
        let (mut steps, mut samples) = (Range::EMPTY, Range::EMPTY);
        let mut sample_count = 0;
        loop {
            let mut feed = Feed {
                series: &mut series,
                range: steps,
            };
            let next = simulation.next_watched(&mut feed);
            steps = feed.range;
            let Some(sample) = next else { break };
            let sample = sample.unwrap();
            samples.add(&sample.first().rotor_rpm);
            series.push(&sample.first().step(), Some(sample.first().index));
            sample_count += 1;
        }
        // Every figure takes every step of the rig's grid (1500 Hz, 25 a
        // sample): the errors and the command as well as the rotors.
        let told = sample_count + 24 * (sample_count - 1);
        for s in [&series.tracking[0], &series.attitude[0], &series.thrust[0]] {
            assert_eq!(s.decimation().1, told, "{}", s.label);
        }
        for s in series.moment.iter().chain(&series.rotors) {
            assert_eq!(s.decimation().1, told, "{}", s.label);
        }
        assert!(
            steps.0[0].1 > samples.0[0].1 + 300.0,
            "steps {steps:?}, samples {samples:?}"
        );
        for (i, rotor) in series.rotors.into_iter().enumerate() {
            let (_, points) = rotor.finish();
            let low = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let high = points.iter().map(|p| p.1).fold(0.0, f64::max);
            let (true_low, true_high) = (
                steps.0[i].0.min(samples.0[i].0),
                steps.0[i].1.max(samples.0[i].1),
            );
            assert!(
                (high - true_high).abs() <= 1e-9 * true_high
                    && (low - true_low).abs() <= 1e-9 * true_low,
                "Ω{}: figure {low}..{high}, steps {true_low}..{true_high}",
                i + 1
            );
        }
    }
}
