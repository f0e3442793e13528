//! One case: the base scenario's TOML document with the case's values set,
//! serialised and read back by the scenario reader (so checked exactly like
//! a file), run without rendering, and measured.

use std::ops::ControlFlow;
use std::path::Path;

use toml::{Table, Value};

use super::SweepError;
use super::file::{Sweep, Written};
use super::path::FieldPath;
use crate::output::csv::CsvWriter;
use crate::pipeline::{CsvSink, Sink, drive};
use crate::scenario::{Overrides, Scenario, ScenarioError};
use crate::sim::{SimError, State, WorldSample, WorldSimulation};

/// How a case ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// It ran to its end.
    Ok,
    /// Its state went non-finite.
    NonFinite,
    /// The scenario refused one of its values.
    Invalid,
    /// Its controller could not fly the vehicle.
    Controller,
}

impl Status {
    /// As the table writes it.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::NonFinite => "non-finite",
            Status::Invalid => "invalid",
            Status::Controller => "controller",
        }
    }
}

/// What a case's run measured (of its first vehicle, where a world has
/// several).
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// Time of the last finite sample, s.
    pub t_end: f64,
    /// State at that sample.
    pub last: State,
    /// Largest angle between the body's e3 and the inertial e3 over the
    /// samples, degrees (0 level, 180 upside down).
    pub max_tilt_deg: f64,
    /// Largest `|x - xd|` over the samples, m, where a controller flies.
    pub max_position_error: Option<f64>,
    /// Time the state went non-finite, s.
    pub non_finite_t: Option<f64>,
    /// Largest relative rotational energy drift, where conserved.
    pub energy_drift: Option<f64>,
    /// Largest relative angular momentum drift, where conserved.
    pub momentum_drift: Option<f64>,
    /// Longest time any one rotor was held at a speed limit, s, where a
    /// controller flies.
    pub saturated_time: Option<f64>,
    /// Integration steps taken.
    pub steps: u64,
}

/// A finished case: its row's content.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseOutcome {
    /// Index of the case, from 0.
    pub index: usize,
    /// Its values, one per param.
    pub values: Vec<Value>,
    /// How it ended.
    pub status: Status,
    /// Why it failed; empty for `ok`.
    pub reason: String,
    /// What the run measured; `None` where it never ran.
    pub metrics: Option<Metrics>,
}

/// The base scenario's document with `[set]` applied: what every case
/// starts from.
#[derive(Debug, Clone)]
pub struct Base {
    doc: Table,
}

/// A scenario error as one line without its origin (which is the
/// generated text's, not the user's).
fn reason(e: &ScenarioError) -> String {
    match e {
        ScenarioError::Field { field, problem, .. } => format!("`{field}` {problem}"),
        ScenarioError::Invalid { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

impl Base {
    /// Apply `[set]` and check it, and check one value of each kind of
    /// every param: a path the scenario lacks, a wrong type, a set value
    /// out of range are refused here, before any case runs, at their
    /// place in the sweep file.
    pub fn new(sweep: &Sweep) -> Result<Base, SweepError> {
        let text = &sweep.base.text;
        let mut doc: Table = text
            .parse()
            .map_err(|e: toml::de::Error| SweepError::Invalid {
                origin: crate::scenario::Origin::File {
                    path: sweep.base.label.clone(),
                    position: None,
                },
                message: e.message().to_string(),
            })?;
        let invalid = |at: &std::ops::Range<usize>, message: String| SweepError::Invalid {
            origin: sweep.origin(at),
            message,
        };
        for (path, w) in &sweep.set {
            path.set(&mut doc, w.value.clone())
                .map_err(|why| invalid(&w.at, format!("`set` `{}`: {why}", path.text)))?;
        }
        let base = Base { doc };
        if let Err(e) = base.scenario(sweep, &[]) {
            let blamed = sweep
                .set
                .iter()
                .find(|(p, _)| error_names(&e, p))
                .or(sweep.set.first());
            let at = blamed.map_or(0..0, |(_, w)| w.at.clone());
            return Err(invalid(
                &at,
                format!("`set` makes the base scenario invalid: {}", reason(&e)),
            ));
        }
        for (n, param) in sweep.params.iter().enumerate() {
            for w in sweep.plan.samples(n) {
                let mut doc = base.doc.clone();
                param
                    .path
                    .set(&mut doc, w.value.clone())
                    .map_err(|why| invalid(&param.at, format!("`{}`: {why}", param.path.text)))?;
                let probe = Base { doc };
                // A value out of range, or at odds with another field, fails
                // its own cases (recorded in the table); a path or a type the
                // format refuses fails them all.
                if let Err(e @ ScenarioError::Invalid { .. }) = probe.scenario(sweep, &[])
                    && is_format_error(&reason(&e))
                {
                    let why = reason(&e);
                    // An unknown field is the path's fault, a type the value's.
                    let at = if why.contains("unknown field") {
                        &param.at
                    } else {
                        &w.at
                    };
                    let message = if why.contains(&format!("`{}`", param.path.field_name())) {
                        why
                    } else {
                        format!("field `{}`: {why}", param.path.text)
                    };
                    return Err(invalid(at, message));
                }
            }
        }
        Ok(base)
    }

    /// The scenario of a case with `values` (one per param), and its text.
    fn scenario_text(&self, sweep: &Sweep, values: &[Written]) -> Result<String, String> {
        let mut doc = self.doc.clone();
        for (param, w) in sweep.params.iter().zip(values) {
            param
                .path
                .set(&mut doc, w.value.clone())
                .map_err(|why| format!("`{}`: {why}", param.path.text))?;
        }
        toml::to_string(&doc).map_err(|e| format!("cannot write the case's scenario: {e}"))
    }

    fn scenario(&self, sweep: &Sweep, values: &[Written]) -> Result<Scenario, ScenarioError> {
        let text = self
            .scenario_text(sweep, values)
            .map_err(|message| ScenarioError::Invalid {
                origin: crate::scenario::Origin::File {
                    path: sweep.path.clone(),
                    position: None,
                },
                message,
            })?;
        Scenario::parse_with(
            &sweep.base.label,
            &text,
            &sweep.base.stem,
            &Overrides::default(),
        )
    }

    /// Case `index`: its scenario and text, or the outcome of a case the
    /// scenario refuses (naming the case, the field and where the value
    /// was written).
    pub fn case(
        &self,
        sweep: &Sweep,
        index: usize,
    ) -> Result<(Scenario, String), Box<CaseOutcome>> {
        let values = sweep.plan.case(index);
        let refused = |reason: String| {
            Box::new(CaseOutcome {
                index,
                values: values.iter().map(|w| w.value.clone()).collect(),
                status: Status::Invalid,
                reason,
                metrics: None,
            })
        };
        let text = self
            .scenario_text(sweep, &values)
            .map_err(|why| refused(format!("case {index}: {why}")))?;
        match Scenario::parse_with(
            &sweep.base.label,
            &text,
            &sweep.base.stem,
            &Overrides::default(),
        ) {
            Ok(s) => Ok((s, text)),
            Err(e) => {
                let blamed = sweep
                    .params
                    .iter()
                    .zip(&values)
                    .find(|(p, _)| error_names(&e, &p.path));
                let place = match blamed {
                    Some((_, w)) => format!(" (value at {})", sweep.origin(&w.at)),
                    None => String::new(),
                };
                Err(refused(format!("case {index}: {}{place}", reason(&e))))
            }
        }
    }
}

/// Whether a scenario reader's message is about the file's form (an
/// unknown field, a value of the wrong type, a missing field), not about a
/// value: the serde layer's messages, in the scenario's words
/// ("expected a number, found the string ...").
fn is_format_error(message: &str) -> bool {
    message.contains("unknown field")
        || message.contains("missing field")
        || message.contains("invalid type")
        || (message.contains("expected ") && message.contains(", found "))
}

/// Whether `e` is about the field `path` sets.
fn error_names(e: &ScenarioError, path: &FieldPath) -> bool {
    let name = path.field_name();
    match e {
        ScenarioError::Field { field, .. } => {
            *field == name || field.starts_with(&format!("{name}."))
        }
        ScenarioError::Invalid { message, .. } => message.contains(&format!("`{name}`")),
        _ => false,
    }
}

/// Run case `index` of `scenario`, writing its trajectory to `csv` where
/// given, and handing its samples to `riders` too (a still's poses);
/// `None` where a stop signal ended it (it has no row then).
pub fn run_case(
    index: usize,
    values: Vec<Value>,
    scenario: &Scenario,
    csv: Option<&Path>,
    riders: &mut [&mut dyn Sink],
) -> Result<Option<CaseOutcome>, SweepError> {
    let mut writer = csv
        .map(|path| CsvWriter::create(path, &scenario.world))
        .transpose()?
        .map(|writer| CsvSink::new(writer, scenario.world.sample_count()));
    let mut last: Option<(f64, State)> = None;
    let mut max_tilt: f64 = 0.0;
    let mut max_error: Option<f64> = None;
    let mut measure = |world: &WorldSample| {
        let sample = world.first();
        let r33 = sample.state.rotation[(2, 2)].clamp(-1.0, 1.0);
        max_tilt = max_tilt.max(r33.acos().to_degrees());
        if let Some(c) = sample.control {
            let e = c.position_error.norm();
            max_error = Some(max_error.map_or(e, |m: f64| m.max(e)));
        }
        last = Some((sample.t, sample.state));
        ControlFlow::Continue(())
    };
    let mut sinks: Vec<&mut dyn Sink> = vec![&mut writer, &mut measure];
    sinks.extend(riders.iter_mut().map(|r| &mut **r as &mut dyn Sink));
    let stop = crate::stop::flag();
    let end = drive(WorldSimulation::new(&scenario.world), &mut sinks, stop);
    if end.interrupted || (end.failure.is_none() && crate::stop::requested()) {
        return Ok(None);
    }
    if let Some(w) = writer {
        w.finish()?;
    }
    let (status, reason) = match &end.failure {
        None => (Status::Ok, String::new()),
        Some(e @ SimError::NonFinite { .. }) => (Status::NonFinite, e.to_string()),
        Some(e @ SimError::Controller(_)) => (Status::Controller, e.to_string()),
        Some(e @ (SimError::Rig(_) | SimError::Environment(_))) => (Status::Invalid, e.to_string()),
    };
    let stats = end.stats;
    let metrics = last.map(|(t_end, last)| Metrics {
        t_end,
        last,
        max_tilt_deg: max_tilt,
        max_position_error: max_error,
        non_finite_t: match end.failure {
            Some(SimError::NonFinite { t }) => Some(t),
            _ => None,
        },
        energy_drift: stats.energy_drift,
        momentum_drift: stats.momentum_drift,
        saturated_time: stats
            .control
            .map(|c| c.saturated_time.iter().copied().fold(0.0, f64::max)),
        steps: stats.steps,
    });
    Ok(Some(CaseOutcome {
        index,
        values,
        status,
        reason,
        metrics,
    }))
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;

    #[test]
    fn a_non_finite_run_is_recorded_with_its_time() {
        // No file reaches this (the reader bounds the rates): a body rate
        // whose gyroscopic term overflows makes the state non-finite.
        let mut scenario = Scenario::built_in("tumble").unwrap().unwrap();
        scenario.world.vehicles[0].initial.body_rate = Vector3::new(1e200, 2e200, 3e200);
        let outcome = run_case(4, vec![Value::Float(1.0)], &scenario, None, &mut [])
            .unwrap()
            .unwrap();
        assert_eq!(outcome.status, Status::NonFinite);
        assert!(outcome.reason.contains("non-finite"), "{}", outcome.reason);
        let m = outcome.metrics.unwrap();
        let fps = f64::from(scenario.spec().fps);
        assert_eq!(m.non_finite_t, Some(1.0 / fps));
        assert_eq!(m.t_end, 0.0);
    }

    #[test]
    fn every_built_in_scenario_reads_back_the_same_through_a_case() {
        // A case is the base's TOML re-serialised: with nothing varied it
        // must be the very scenario the file gives.
        for name in Scenario::built_in_names() {
            let text = format!(
                "scenario = \"{name}\"\n[cases]\nfields = [\"name\"]\nrows = [[\"{name}\"]]\n"
            );
            let sweep = Sweep::parse("test.toml", &text, "test", None).unwrap();
            let base = Base::new(&sweep).unwrap();
            let (scenario, _) = base.case(&sweep, 0).unwrap();
            assert_eq!(
                scenario,
                Scenario::built_in(name).unwrap().unwrap(),
                "{name}"
            );
        }
    }
}
