//! The figures of the environment, each only where its part is
//! on: the height of the centre of mass above the ground (with the
//! ground's contact force), the wind at the body, and each rotor's
//! efficiency. Filled sample by sample from plain data, like the other
//! time series; in a world they show its first vehicle.

use super::Figures;
use super::draw::{Guide, Panel};
use super::series::Series;
use crate::sim::environment::EnvironmentSample;
use crate::sim::run::RunSpec;

/// File stems of the environment's figures, in the order they are written:
/// `height` where a ground is on, `wind` where wind is, `efficiency` where
/// a schedule of rotor efficiencies is.
pub const ENVIRONMENT_FIGURES: [&str; 3] = ["height", "wind", "efficiency"];

/// Which of the environment's figures a run draws: plain data, filled
/// where the run's plot setup is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnvironmentSetup {
    /// A ground is on: the `height` figure.
    pub ground: bool,
    /// Wind is on: the `wind` figure.
    pub wind: bool,
    /// A schedule of rotor efficiencies is on: the `efficiency` figure.
    pub health: bool,
}

impl EnvironmentSetup {
    /// The figures of a run of `spec`, if it draws any.
    pub fn of(spec: &RunSpec) -> Option<Self> {
        let e = &spec.environment;
        let setup = EnvironmentSetup {
            ground: e.ground.is_some(),
            wind: e.wind.is_some(),
            health: e.health.is_some(),
        };
        (setup.ground || setup.wind || setup.health).then_some(setup)
    }

    /// What is not drawn, and why (for the report): the figures whose
    /// part is off, where another part is on.
    pub fn skipped(&self) -> Vec<String> {
        let [height, wind, efficiency] = ENVIRONMENT_FIGURES;
        let mut skipped = Vec::new();
        if !self.ground {
            skipped.push(format!("{height}: not drawn, the run has no ground"));
        }
        if !self.wind {
            skipped.push(format!("{wind}: not drawn, the run is in still air"));
        }
        if !self.health {
            skipped.push(format!(
                "{efficiency}: not drawn, the run has no rotor failure or degradation"
            ));
        }
        skipped
    }
}

/// Rotor labels, as in the `rotors` figure.
const ROTORS: [&str; 4] = [
    "η1 front-right",
    "η2 front-left",
    "η3 rear-left",
    "η4 rear-right",
];

/// The environment's figures' series while samples come in.
pub(super) struct EnvironmentSeries {
    setup: EnvironmentSetup,
    height: Vec<Series>,
    contact: Vec<Series>,
    wind: Vec<Series>,
    efficiency: Vec<Series>,
}

impl EnvironmentSeries {
    /// Ready for a run of `samples` output samples.
    pub(super) fn new(setup: EnvironmentSetup, samples: u64) -> Self {
        let series = |labels: &[&str]| Series::each(labels, samples);
        EnvironmentSeries {
            setup,
            height: series(&["h = z_ground − z"]),
            contact: series(&["F_up = −F_d (contact)"]),
            wind: series(&["w_n (north)", "w_e (east)", "w_d (down)"]),
            efficiency: series(&ROTORS),
        }
    }

    /// Take the environment at `t` (of a sample or of a step).
    pub(super) fn push(&mut self, t: f64, e: &EnvironmentSample) {
        if let Some(h) = e.height {
            self.height[0].push(t, h);
        }
        self.contact[0].push(t, -e.contact_force.z);
        for (series, w) in self.wind.iter_mut().zip(e.wind.iter()) {
            series.push(t, *w);
        }
        for (series, eta) in self.efficiency.iter_mut().zip(e.efficiency) {
            series.push(t, eta);
        }
    }

    /// Add the figures whose part is on to `figures`.
    pub(super) fn figures(self, figures: &mut Figures) {
        let [height, wind, efficiency] = ENVIRONMENT_FIGURES;
        if self.setup.ground {
            let mut panel = Panel::new("height above the ground h (m)", false);
            panel.guides = vec![Guide::new("ground", 0.0)];
            figures.add(
                height,
                "Height above the ground",
                vec![
                    (panel, self.height),
                    (Panel::new("contact force, upward (N)", false), self.contact),
                ],
                &["h: the centre of mass's height above the ground plane (NED: h = z_ground − z); the rotor hubs touch it a little lower. F_up: the ground's contact forces summed, upward."],
            );
        }
        if self.setup.wind {
            figures.add(
                wind,
                "Wind at the body",
                vec![(Panel::new("wind w (m/s, inertial NED)", false), self.wind)],
                &["The air's velocity at the centre of mass: the mean wind, plus Dryden turbulence where it is on."],
            );
        }
        if self.setup.health {
            let mut panel = Panel::new("rotor efficiency η (1 healthy, 0 lost)", false);
            panel.guides = vec![Guide::new("healthy", 1.0), Guide::new("lost", 0.0)];
            figures.add(
                efficiency,
                "Rotor efficiency",
                vec![(panel, self.efficiency)],
                &["η scales each rotor's thrust and moment; the schedule's steps take effect at their times."],
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plots::{SeriesSetup, TIME_SERIES_FIGURES, TimeSeries};
    use crate::scenario::Scenario;
    use crate::sim::Simulation;
    use crate::sim::environment::{
        EnvironmentSample, Ground, Wind, contact::GroundContact, failure::RotorHealth,
        wind::MeanWind,
    };

    /// The figures written for a short hover with `environment`, each
    /// sample given an environment record by hand.
    fn figures_of(environment: crate::sim::environment::Environment) -> Vec<String> {
        let hover = Scenario::built_in("hover").unwrap().unwrap();
        let mut spec = hover.spec().clone();
        spec.duration = 0.5;
        spec.environment = environment;
        let mut plots = TimeSeries::new(SeriesSetup::of("hover", &spec));
        for sample in Simulation::new(&spec).take(20) {
            let mut sample = sample.unwrap();
            let t = sample.t;
            sample.environment = Some(EnvironmentSample {
                wind: nalgebra::Vector3::new(3.0, -t, 0.1 * t.sin()),
                efficiency: [1.0, if t < 0.1 { 1.0 } else { 0.0 }, 0.5, 1.0],
                height: Some(1.0 - t),
                ..EnvironmentSample::CALM
            });
            plots.push(&sample);
        }
        let dir = tempfile::tempdir().unwrap();
        let report = plots.write(dir.path(), "480x320".parse().unwrap()).unwrap();
        assert!(report.dropped.is_empty(), "{:?}", report.dropped);
        let mut stems = Vec::new();
        for file in &report.files {
            let bytes = std::fs::read(file).unwrap();
            if file.extension().is_some_and(|e| e == "png") {
                let image = image::load_from_memory(&bytes).unwrap();
                assert_eq!((image.width(), image.height()), (480, 320));
                stems.push(file.file_stem().unwrap().to_string_lossy().into_owned());
            } else {
                assert!(String::from_utf8(bytes).unwrap().contains("<svg"));
            }
        }
        stems
    }

    #[test]
    fn each_environment_figure_is_drawn_only_where_its_part_is_on_and_decodes() {
        use crate::sim::environment::Environment;
        let ground = Some(Ground {
            height: 1.0,
            contact: GroundContact::CRAZYFLIE,
        });
        let wind = Some(Wind {
            mean: MeanWind::Constant(nalgebra::Vector3::new(3.0, 0.0, 0.0)),
            turbulence: None,
        });
        let health = Some(RotorHealth::rotor_lost_at(2, 0.1).unwrap());
        let extra =
            |stems: Vec<String>| -> Vec<String> { stems[TIME_SERIES_FIGURES.len() - 1..].to_vec() };
        let all = Environment {
            ground,
            wind: wind.clone(),
            health: health.clone(),
            ..Environment::default()
        };
        assert_eq!(extra(figures_of(all)), ENVIRONMENT_FIGURES);
        let only_wind = Environment {
            wind,
            ..Environment::default()
        };
        assert_eq!(extra(figures_of(only_wind)), ["wind"]);
        let only_health = Environment {
            health,
            ..Environment::default()
        };
        assert_eq!(extra(figures_of(only_health)), ["efficiency"]);
        // Off: the time-series figures and no others (hover has no drift
        // figure).
        let off = figures_of(Environment::default());
        assert_eq!(off, TIME_SERIES_FIGURES[..TIME_SERIES_FIGURES.len() - 1]);
    }
}
