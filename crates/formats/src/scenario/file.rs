//! The scenario file format (TOML) and its validation.
//!
//! Every field is read with its position in the file, so that a value out
//! of range is reported at its own line and column; the command-line
//! overrides are applied and checked here too, so that the whole run can
//! be checked once, naming whichever value makes it unrunnable.
//!
//! Files: `vehicle.rs` (a vehicle's parameters, start and rotors),
//! `control.rs` and `reference.rs` (its closed loop), `world.rs` (the
//! `[[vehicle]]`, `[[load]]` and `[[cable]]` tables of a world).

use std::ops::Range;

use toml::Spanned;

use super::control::IntegratorFrom;
use super::error::{LimitError, Origin, ScenarioError};
use super::format::{
    FileController, FileReference, FileRotors, FileScenario, FileVehicle, Vehicles,
};
use super::limits::{self, Field};
use super::text::line_column;
use super::values::{Array, Number, quote};
use super::{Overrides, Scenario, keys, text};
use crate::sim::{Integrator, RotorCommand, State, VehicleParams, WorldSpec, run::RunSpec};

/// The tables of a vehicle's own under a `[[vehicle]]` of a world: their
/// fields are named `vehicle.<field>` in its errors.
const VEHICLE_TABLES: [&str; 7] = [
    "initial.",
    "rotors.",
    "controller.",
    "reference.",
    "drag.",
    "ground_effect.",
    "rotor_failure.",
];

/// Reads and checks scenario text. `path` names it in errors.
pub(super) struct Reader<'a> {
    path: &'a str,
    text: &'a str,
    /// The `[[vehicle]]` being read, by name, if any.
    vehicle: Option<String>,
}

/// The tables one vehicle's run is read from: the top-level ones of a
/// single-vehicle file, or a `[[vehicle]]`'s own.
pub(super) struct Flight<'f> {
    pub(super) rotors: Option<&'f Spanned<FileRotors>>,
    pub(super) controller: Option<&'f Spanned<FileController>>,
    pub(super) reference: Option<&'f Spanned<FileReference>>,
    /// The `[[vehicle]]` of a world (its own environment tables), if any.
    pub(super) own: Option<&'f FileVehicle>,
    /// The vehicle's `spin` key, if it gives one.
    pub(super) spin: Option<&'f Spanned<String>>,
}

/// What every vehicle of a run shares, as read (before the overrides).
pub(super) struct Timing {
    pub(super) duration: f64,
    pub(super) dt: f64,
    pub(super) fps: u32,
    pub(super) integrator: Integrator,
}

impl<'a> Reader<'a> {
    pub(super) fn new(path: &'a str, text: &'a str) -> Self {
        Reader {
            path,
            text,
            vehicle: None,
        }
    }

    /// A reader of the same text for the `[[vehicle]]` named `name`.
    pub(super) fn for_vehicle(&self, name: &str) -> Reader<'a> {
        Reader {
            path: self.path,
            text: self.text,
            vehicle: Some(name.to_string()),
        }
    }

    /// A reader of the same text for its top-level tables.
    pub(super) fn top(&self) -> Reader<'a> {
        Reader::new(self.path, self.text)
    }

    /// 1-based line of byte `offset`.
    pub(super) fn line(&self, offset: usize) -> usize {
        line_column(self.text, offset).0
    }

    pub(super) fn invalid(
        &self,
        span: Option<Range<usize>>,
        message: impl Into<String>,
    ) -> ScenarioError {
        let message = match &self.vehicle {
            Some(name) => format!("vehicle {}: {}", quote(name), message.into()),
            None => message.into(),
        };
        ScenarioError::Invalid {
            origin: Origin::in_text(self.path, self.text, span),
            message,
        }
    }

    /// `result` for field `field` at `span`.
    pub(super) fn at<T>(
        &self,
        span: Range<usize>,
        field: &str,
        result: Result<T, LimitError>,
    ) -> Result<T, ScenarioError> {
        let field = match self.vehicle {
            Some(_) if VEHICLE_TABLES.iter().any(|t| field.starts_with(t)) => {
                format!("vehicle.{field}")
            }
            _ => field.to_string(),
        };
        result.map_err(|problem| ScenarioError::Field {
            origin: Origin::in_text(self.path, self.text, Some(span)),
            field,
            problem: Box::new(problem),
        })
    }

    /// The number `value` of `field`, checked against its bound.
    pub(super) fn scalar(
        &self,
        value: &Spanned<Number>,
        field: &Field,
    ) -> Result<f64, ScenarioError> {
        let v = value.get_ref().0;
        self.at(value.span(), field.name, field.bound.check(v).map(|()| v))
    }

    /// The numbers `value` of `field`, each checked against its bound.
    pub(super) fn vector<const N: usize>(
        &self,
        value: &Spanned<Array<Number, N>>,
        field: &Field,
    ) -> Result<[f64; N], ScenarioError> {
        let v = value.get_ref().values();
        self.at(value.span(), field.name, field.check(&v).map(|()| v))
    }

    /// The number `value` of `field` where given, else `default`.
    pub(super) fn or_default(
        &self,
        value: Option<&Spanned<Number>>,
        field: &Field,
        default: f64,
    ) -> Result<f64, ScenarioError> {
        value.map_or(Ok(default), |v| self.scalar(v, field))
    }

    pub(super) fn read(
        &self,
        fallback_name: &str,
        overrides: &Overrides,
    ) -> Result<Scenario, ScenarioError> {
        let file: FileScenario = toml::from_str(self.text).map_err(|e| {
            match (keys::toml_problem(self.text, &e), e.span()) {
                ((Some(f), message), span) => self.invalid(span, format!("`{f}`: {message}")),
                // The parser names no key in this one.
                ((None, message), Some(span)) if message == "duplicate key" => {
                    let key = self.text.get(span.clone()).unwrap_or_default();
                    if key.trim() == "vehicle" {
                        return self.invalid(
                            Some(span),
                            "`vehicle`: a file gives either one `[vehicle]` table (a single vehicle, with the top-level `[initial]`, `[rotors]` or `[controller]`) or `[[vehicle]]` tables (a world of named vehicles), not both",
                        );
                    }
                    self.invalid(Some(span), format!("duplicate key `{}`", keys::capped(key)))
                }
                ((None, message), span) => self.invalid(span, message),
            }
        })?;

        let name = match &file.name {
            Some(n) => {
                let v = n.get_ref();
                self.at(n.span(), "name", text::name(v).map(|()| v.clone()))?
            }
            None => text::name_from_stem(fallback_name),
        };
        let description = match &file.description {
            Some(d) => {
                let v = d.get_ref();
                self.at(
                    d.span(),
                    "description",
                    text::description(v).map(|()| v.clone()),
                )?
            }
            None => String::new(),
        };
        let timing = self.timing(&file)?;
        let mut world = match file.vehicle.as_ref().map(|v| (v, v.get_ref())) {
            Some((list, Vehicles::World(vehicles))) => {
                let timing = self.overridden(&file, timing, overrides)?;
                self.world(&file, list.span(), vehicles, &timing, overrides)?
            }
            Some((_, Vehicles::Single(params))) => {
                self.single(&file, Some(params), timing, overrides)?
            }
            None => self.single(&file, None, timing, overrides)?,
        };
        self.relaxed_hover(&file, &mut world)?;
        // The relaxed hover sets the start: it too must be above the ground.
        self.ground_start(&file, &world.run(0))?;
        Ok(Scenario {
            name,
            description,
            world,
            recording: None,
        })
    }

    /// The file's `duration`, `dt`, `fps` and `integrator`.
    fn timing(&self, file: &FileScenario) -> Result<Timing, ScenarioError> {
        let duration = self.scalar(&file.duration, &limits::DURATION)?;
        let dt = self.or_default(file.dt.as_ref(), &limits::DT, limits::DEFAULT_DT)?;
        let fps = match &file.fps {
            Some(v) => self.at(v.span(), "fps", limits::fps(v.get_ref().0))?,
            None => limits::DEFAULT_FPS,
        };
        let integrator = match &file.integrator {
            Some(v) => v
                .get_ref()
                .parse::<Integrator>()
                .map_err(|_| self.unknown_integrator(v))?,
            None => Integrator::default(),
        };
        Ok(Timing {
            duration,
            dt,
            fps,
            integrator,
        })
    }

    /// `timing` with the command line's overrides applied and checked,
    /// the duration a whole number of output intervals.
    pub(super) fn overridden(
        &self,
        file: &FileScenario,
        mut timing: Timing,
        overrides: &Overrides,
    ) -> Result<Timing, ScenarioError> {
        if let Some(v) = overrides.duration {
            let checked = limits::DURATION.bound.check(v).map(|()| v);
            timing.duration = from_flag("--duration", "duration", checked)?;
        }
        if let Some(v) = overrides.dt {
            timing.dt = from_flag("--dt", "dt", limits::DT.bound.check(v).map(|()| v))?;
        }
        if let Some(v) = overrides.fps {
            timing.fps = from_flag("--fps", "fps", limits::fps(v))?;
        }
        if let Some(v) = overrides.integrator {
            timing.integrator = v;
        }
        if let Err(message) = super::limits::whole_frames(timing.duration, timing.fps) {
            // Blamed on the value given last: a flag, else the file's duration.
            return Err(match (overrides.duration, overrides.fps) {
                (Some(_), _) => ScenarioError::flag("--duration", message),
                (None, Some(_)) => ScenarioError::flag("--fps", message),
                (None, None) => self.invalid(Some(file.duration.span()), message),
            });
        }
        Ok(timing)
    }

    /// A single-vehicle file: one `[vehicle]` table.
    fn single(
        &self,
        file: &FileScenario,
        params: Option<&FileVehicle>,
        timing: Timing,
        overrides: &Overrides,
    ) -> Result<WorldSpec, ScenarioError> {
        self.refuse_world_tables(file, params)?;
        let vehicle_params = self.vehicle(params)?;
        let initial = self.initial(file.initial.as_ref().map(Spanned::get_ref))?;
        let rotors = self.rotors(file.rotors.as_ref().map(Spanned::get_ref))?;
        let timing = self.overridden(file, timing, overrides)?;
        let flight = Flight {
            rotors: file.rotors.as_ref(),
            controller: file.controller.as_ref(),
            reference: file.reference.as_ref(),
            own: None,
            spin: params.and_then(|v| v.spin.as_ref()),
        };
        let open = (vehicle_params, initial, rotors);
        let spec = self.run_spec(file, &flight, open, &timing, overrides)?;
        self.check_whole(file, flight.controller, &spec, overrides)?;
        Ok(WorldSpec::single("drone", spec))
    }

    /// One vehicle's run, from its parameters, start and rotors as read
    /// (`open`) and its closed loop, if any, read from `flight`.
    pub(super) fn run_spec(
        &self,
        file: &FileScenario,
        flight: &Flight<'_>,
        (mut params, initial, rotors): (VehicleParams, State, RotorCommand),
        timing: &Timing,
        overrides: &Overrides,
    ) -> Result<RunSpec, ScenarioError> {
        let integrator_from = match overrides.integrator {
            Some(_) => IntegratorFrom::Flag,
            None => IntegratorFrom::File(file.integrator.as_ref()),
        };
        let controller = self.closed_loop(
            flight,
            &params,
            timing.integrator,
            integrator_from,
            timing.duration,
        )?;
        if let Some(closed) = &controller {
            self.take_law_spin(flight, closed, &mut params)?;
        }
        let mut spec = RunSpec {
            params,
            initial,
            rotors,
            integrator: timing.integrator,
            duration: timing.duration,
            dt: timing.dt,
            fps: timing.fps,
            controller,
            environment: Default::default(),
        };
        spec.environment = self.environment(file, flight.own, &spec)?;
        Ok(spec)
    }

    /// A law with a mixer of its own (a Crazyflie firmware controller)
    /// flies rotors that turn as it assumes: the vehicle takes that spin
    /// unless its `spin` key says otherwise, which is refused (the law's
    /// yaw loop would turn the vehicle the wrong way).
    fn take_law_spin(
        &self,
        flight: &Flight<'_>,
        closed: &crate::sim::control::ClosedLoop,
        params: &mut VehicleParams,
    ) -> Result<(), ScenarioError> {
        let Some(needed) = closed.law.spin() else {
            return Ok(());
        };
        if let Some(given) = flight.spin
            && params.spin != needed
        {
            return Err(self.invalid(
                Some(given.span()),
                format!(
                    "`vehicle.spin`: the {} controller mixes for rotors that turn as the Crazyflie's (spin = \"{}\"); with spin = \"{}\" its yaw commands would turn the vehicle the wrong way. Remove the key or set it to \"{}\"",
                    closed.law.name(),
                    needed.name(),
                    params.spin.name(),
                    needed.name()
                ),
            ));
        }
        params.spin = needed;
        Ok(())
    }

    /// The whole run of one vehicle, blamed on its controller's rate where
    /// that is what makes it too long, else on the value the user gave
    /// last.
    pub(super) fn check_whole(
        &self,
        file: &FileScenario,
        controller: Option<&Spanned<FileController>>,
        spec: &RunSpec,
        overrides: &Overrides,
    ) -> Result<(), ScenarioError> {
        let whole = limits::run_length(spec, overrides.allow_long_run);
        self.check_rate_grid(controller, spec, overrides, &whole)?;
        self.blame_timing(file, overrides, whole)
    }

    /// `whole`, a check of the whole run, blamed on the timing value the
    /// user gave last: a flag, else the file's `dt`, else its `duration`.
    pub(super) fn blame_timing(
        &self,
        file: &FileScenario,
        overrides: &Overrides,
        whole: Result<(), LimitError>,
    ) -> Result<(), ScenarioError> {
        match (overrides.dt, overrides.duration, &file.dt) {
            (Some(_), _, _) => from_flag("--dt", "dt", whole),
            (None, Some(_), _) => from_flag("--duration", "duration", whole),
            (None, None, Some(v)) => self.at(v.span(), "dt", whole),
            (None, None, None) => self.at(file.duration.span(), "duration", whole),
        }
    }

    /// The integrator's own message quotes all it was given; this one
    /// quotes a bounded piece.
    fn unknown_integrator(&self, given: &Spanned<String>) -> ScenarioError {
        let names: Vec<&str> = Integrator::ALL.iter().map(|i| i.name()).collect();
        self.invalid(
            Some(given.span()),
            format!(
                "`integrator`: unknown integrator {}; expected one of: {}",
                quote(given.get_ref()),
                names.join(", ")
            ),
        )
    }
}

/// `result` for the flag `flag` that overrides `field`.
fn from_flag<T>(
    flag: &'static str,
    field: &str,
    result: Result<T, LimitError>,
) -> Result<T, ScenarioError> {
    result.map_err(|problem| ScenarioError::Field {
        origin: Origin::Flag(flag),
        field: field.to_string(),
        problem: Box::new(problem),
    })
}
