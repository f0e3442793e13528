//! A world's tables: `[[vehicle]]` (each a `[vehicle]` with a
//! `name` and its own `[vehicle.initial]`, `[vehicle.rotors]` or
//! `[vehicle.controller]` + `[vehicle.reference]`), `[[load]]` and
//! `[[cable]]`, read into a [`WorldSpec`] and checked as a whole
//! (`world_checks.rs`): names, references, lengths, rigs, the run's cost.

use std::ops::Range;

use nalgebra::Vector3;
use toml::Spanned;

use super::Overrides;
use super::error::{LimitError, ScenarioError};
use super::file::{Flight, Reader, Timing};
use super::format::{FileCable, FileLoad, FileScenario, FileVehicle};
use super::limits;
use super::text;
use super::values::quote;
use crate::sim::WorldSpec;
use crate::sim::cable::Cable;
use crate::sim::run::RunSpec;
use crate::sim::world::{CableSpec, LoadSpec, MAX_CABLES, MAX_LOADS, MAX_VEHICLES, Vehicle};

/// Most names listed in an error about a name that is not there.
const MAX_NAMES_LISTED: usize = 8;

/// A load as read, before a hanging one is placed below its vehicle.
pub(super) struct ReadLoad<'f> {
    pub(super) table: &'f Spanned<FileLoad>,
    pub(super) spec: LoadSpec,
    /// `hanging = true`: placed once its first cable is known.
    pub(super) hanging: bool,
}

impl Reader<'_> {
    /// A single-vehicle file holds none of a world's tables: no `[[load]]`
    /// or `[[cable]]`, and its `[vehicle]` no name and no sub-table.
    pub(super) fn refuse_world_tables(
        &self,
        file: &FileScenario,
        params: Option<&FileVehicle>,
    ) -> Result<(), ScenarioError> {
        let world_only = [
            ("load", file.load.as_ref().map(Spanned::span)),
            ("cable", file.cable.as_ref().map(Spanned::span)),
        ];
        if let Some((key, Some(span))) = world_only.into_iter().find(|(_, s)| s.is_some()) {
            return Err(self.invalid(
                Some(span),
                format!(
                    "`{key}`: loads and cables join named vehicles: write each vehicle as a `[[vehicle]]` table with a `name` (its start, rotors or controller in `[vehicle.initial]`, `[vehicle.rotors]`, `[vehicle.controller]` after it), not the single `[vehicle]`/`[initial]` form"
                ),
            ));
        }
        let Some(p) = params else { return Ok(()) };
        if let Some(name) = &p.name {
            return Err(self.invalid(
                Some(name.span()),
                "`vehicle.name`: only a `[[vehicle]]` of a world has a name (the single `[vehicle]` is \"drone\"); write `[[vehicle]]` to name it",
            ));
        }
        let tables = [
            ("initial", p.initial.as_ref().map(Spanned::span)),
            ("rotors", p.rotors.as_ref().map(Spanned::span)),
            ("controller", p.controller.as_ref().map(Spanned::span)),
            ("reference", p.reference.as_ref().map(Spanned::span)),
            ("ground", p.ground.as_ref().map(Spanned::span)),
            ("ground_effect", p.ground_effect.as_ref().map(Spanned::span)),
            ("drag", p.drag.as_ref().map(Spanned::span)),
            ("wind", p.wind.as_ref().map(Spanned::span)),
            ("rotor_failure", p.rotor_failure.as_ref().map(Spanned::span)),
        ];
        match tables.into_iter().find(|(_, s)| s.is_some()) {
            Some((key, span)) => Err(self.invalid(
                span,
                format!(
                    "`vehicle.{key}`: a `[vehicle.{key}]` table belongs to a `[[vehicle]]` of a world; a single `[vehicle]`'s is the top-level `[{key}]`"
                ),
            )),
            None => Ok(()),
        }
    }

    /// A world: its `[[vehicle]]` tables (`list` at `list_span`), loads and
    /// cables, each checked, then the world as a whole.
    pub(super) fn world(
        &self,
        file: &FileScenario,
        list_span: Range<usize>,
        list: &[Spanned<FileVehicle>],
        timing: &Timing,
        overrides: &Overrides,
    ) -> Result<WorldSpec, ScenarioError> {
        let single_form = [
            ("initial", file.initial.as_ref().map(Spanned::span)),
            ("rotors", file.rotors.as_ref().map(Spanned::span)),
            ("controller", file.controller.as_ref().map(Spanned::span)),
            ("reference", file.reference.as_ref().map(Spanned::span)),
        ];
        if let Some((key, span)) = single_form.into_iter().find(|(_, s)| s.is_some()) {
            return Err(self.invalid(
                span,
                format!(
                    "`{key}`: a top-level `[{key}]` is the single-vehicle form and cannot be mixed with `[[vehicle]]` tables; give each vehicle its own `[vehicle.{key}]` after its `[[vehicle]]`"
                ),
            ));
        }
        self.count(list_span, "vehicle", list.len(), MAX_VEHICLES)?;
        let mut bodies: Vec<(&str, Range<usize>)> = Vec::new();
        let mut runs = Vec::with_capacity(list.len());
        for table in list {
            runs.push(self.world_vehicle(file, table, timing, overrides, &mut bodies)?);
        }
        self.one_gravity(list, &runs)?;
        let world = WorldSpec::of_runs(&runs, Vec::new(), Vec::new());
        let loads = match &file.load {
            Some(l) => {
                let entries = &l.get_ref().0;
                self.count(l.span(), "load", entries.len(), MAX_LOADS)?;
                let mut out = Vec::with_capacity(entries.len());
                for table in entries {
                    out.push(self.load(table, &mut bodies)?);
                }
                out
            }
            None => Vec::new(),
        };
        let cables = match &file.cable {
            Some(c) => {
                let entries = &c.get_ref().0;
                self.count(c.span(), "cable", entries.len(), MAX_CABLES)?;
                let mut out: Vec<(&Spanned<FileCable>, CableSpec)> =
                    Vec::with_capacity(entries.len());
                for table in entries {
                    let cable = self.cable(table, &world.vehicles, &loads, &out)?;
                    out.push((table, cable));
                }
                out
            }
            None => Vec::new(),
        };
        self.checked_world(file, list, world, loads, cables, overrides)
    }

    /// A list of 1 to `max` entries (the world's tables and the
    /// environment's schedules).
    pub(super) fn count(
        &self,
        span: Range<usize>,
        key: &str,
        n: usize,
        max: usize,
    ) -> Result<(), ScenarioError> {
        if n == 0 {
            return Err(self.invalid(
                Some(span),
                format!("`{key}` is empty; expected at least one `[[{key}]]` table"),
            ));
        }
        self.at(
            span,
            key,
            match n > max {
                true => Err(LimitError::TooMany { count: n, max }),
                false => Ok(()),
            },
        )
    }

    /// One `[[vehicle]]`: its name and its run, read and checked as a
    /// single vehicle's is, its fields named `vehicle.<field>`.
    fn world_vehicle<'f>(
        &self,
        file: &FileScenario,
        table: &'f Spanned<FileVehicle>,
        timing: &Timing,
        overrides: &Overrides,
        bodies: &mut Vec<(&'f str, Range<usize>)>,
    ) -> Result<(&'f str, RunSpec), ScenarioError> {
        let v = table.get_ref();
        let Some(name) = &v.name else {
            return Err(self.invalid(
                Some(table.span()),
                "`vehicle.name`: each `[[vehicle]]` needs a `name` (cables, labels and the CSV's `body` column name it)",
            ));
        };
        self.body_name(name, "vehicle.name", bodies)?;
        let r = self.for_vehicle(name.get_ref());
        let params = r.vehicle(Some(v))?;
        let initial = r.initial(v.initial.as_ref().map(Spanned::get_ref))?;
        let rotors = r.rotors(v.rotors.as_ref().map(Spanned::get_ref))?;
        let flight = Flight {
            rotors: v.rotors.as_ref(),
            controller: v.controller.as_ref(),
            reference: v.reference.as_ref(),
            own: Some(v),
            spin: v.spin.as_ref(),
        };
        let run = r.run_spec(file, &flight, (params, initial, rotors), timing, overrides)?;
        r.check_whole(file, flight.controller, &run, overrides)?;
        Ok((name.get_ref(), run))
    }

    /// A vehicle's or load's name: valid, and unique among the bodies.
    fn body_name<'f>(
        &self,
        name: &'f Spanned<String>,
        field: &str,
        bodies: &mut Vec<(&'f str, Range<usize>)>,
    ) -> Result<(), ScenarioError> {
        let n = name.get_ref().as_str();
        self.at(name.span(), field, text::body_name(n))?;
        if let Some((_, first)) = bodies.iter().find(|(b, _)| *b == n) {
            return Err(self.invalid(
                Some(name.span()),
                format!(
                    "`{field}`: a body named {} is already given at line {}; each vehicle and load needs a name of its own",
                    quote(n),
                    self.line(first.start)
                ),
            ));
        }
        bodies.push((n, name.span()));
        Ok(())
    }

    /// One `[[load]]`.
    fn load<'f>(
        &self,
        table: &'f Spanned<FileLoad>,
        bodies: &mut Vec<(&'f str, Range<usize>)>,
    ) -> Result<ReadLoad<'f>, ScenarioError> {
        let l = table.get_ref();
        self.body_name(&l.name, "load.name", bodies)?;
        let mass = self.scalar(&l.mass, &limits::LOAD_MASS)?;
        let radius = l.radius.as_ref();
        let radius = self.or_default(radius, &limits::LOAD_RADIUS, limits::DEFAULT_LOAD_RADIUS)?;
        let hanging = l.hanging.as_ref().is_some_and(|h| *h.get_ref());
        let mut spec = LoadSpec {
            name: l.name.get_ref().clone(),
            mass,
            radius,
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
        };
        match (hanging, &l.position, &l.velocity) {
            (true, Some(p), _) => {
                return Err(self.invalid(
                    Some(p.span()),
                    "give either `load.position` or `load.hanging = true` (at rest at its cable's length below the vehicle of its first cable), not both",
                ));
            }
            (true, None, Some(v)) => {
                return Err(self.invalid(
                    Some(v.span()),
                    "`load.velocity`: a hanging load starts with its vehicle's velocity; give `load.position` with a velocity of its own instead of `hanging = true`",
                ));
            }
            (false, None, _) => {
                return Err(self.invalid(
                    Some(l.name.span()),
                    format!(
                        "load {}: give its `position` (m, NED; and optionally `velocity`, m/s) or `hanging = true` (at rest at its cable's length below the vehicle of its first cable)",
                        quote(&spec.name)
                    ),
                ));
            }
            (true, None, None) => {}
            (false, Some(p), v) => {
                spec.position = Vector3::from(self.vector(p, &limits::LOAD_POSITION)?);
                if let Some(v) = v {
                    spec.velocity = Vector3::from(self.vector(v, &limits::LOAD_VELOCITY)?);
                }
            }
        }
        Ok(ReadLoad {
            table,
            spec,
            hanging,
        })
    }

    /// One `[[cable]]`, its vehicle and load found by name among those read.
    fn cable(
        &self,
        table: &Spanned<FileCable>,
        vehicles: &[Vehicle],
        loads: &[ReadLoad<'_>],
        earlier: &[(&Spanned<FileCable>, CableSpec)],
    ) -> Result<CableSpec, ScenarioError> {
        let c = table.get_ref();
        let vehicle_names: Vec<&str> = vehicles.iter().map(|v| v.name.as_str()).collect();
        let load_names: Vec<&str> = loads.iter().map(|l| l.spec.name.as_str()).collect();
        let vehicle = self.find(&c.vehicle, "cable.vehicle", "[[vehicle]]", &vehicle_names)?;
        let load = self.find(&c.load, "cable.load", "[[load]]", &load_names)?;
        let length = self.scalar(&c.length, &limits::CABLE_LENGTH)?;
        let law = match (&c.stiffness, &c.damping) {
            (None, Some(d)) => {
                return Err(self.invalid(
                    Some(d.span()),
                    "`cable.damping` goes with `cable.stiffness`: a cable without a stiffness is inextensible and has no damping",
                ));
            }
            (None, None) => Cable::Inextensible,
            (Some(k), d) => Cable::Elastic {
                stiffness: self.scalar(k, &limits::STIFFNESS)?,
                damping: self.or_default(d.as_ref(), &limits::DAMPING, 0.0)?,
            },
        };
        let name = match &c.name {
            Some(n) => {
                let v = n.get_ref();
                self.at(
                    n.span(),
                    "cable.name",
                    text::cable_name(v).map(|()| v.clone()),
                )?
            }
            None => format!("{}-{}", vehicle_names[vehicle], load_names[load]),
        };
        if let Some((first, _)) = earlier
            .iter()
            .find(|(_, e)| e.vehicle == vehicle && e.load == load)
        {
            return Err(self.invalid(
                Some(c.load.span()),
                format!(
                    "`cable.load`: vehicle {} and load {} are already joined by the cable at line {}; two cables may not join the same vehicle and load (both would run from the vehicle's centre to the load's, so they act as one cable: give one cable with the length and stiffness you mean)",
                    quote(vehicle_names[vehicle]),
                    quote(load_names[load]),
                    self.line(first.span().start)
                ),
            ));
        }
        let name_span = c.name.as_ref().map_or(table.span(), Spanned::span);
        if let Some((first, _)) = earlier.iter().find(|(_, e)| e.name == name) {
            return Err(self.invalid(
                Some(name_span),
                format!(
                    "`cable.name`: a cable named {} is already given at line {}; give this one a `name` of its own",
                    quote(&name),
                    self.line(first.span().start)
                ),
            ));
        }
        Ok(CableSpec {
            name,
            vehicle,
            load,
            length,
            law,
        })
    }

    /// The index of `given` among `names`, else an error listing them.
    fn find(
        &self,
        given: &Spanned<String>,
        field: &str,
        table: &str,
        names: &[&str],
    ) -> Result<usize, ScenarioError> {
        if let Some(i) = names.iter().position(|n| n == given.get_ref()) {
            return Ok(i);
        }
        let mut listed: Vec<String> = names
            .iter()
            .take(MAX_NAMES_LISTED)
            .map(|n| quote(n))
            .collect();
        if names.len() > MAX_NAMES_LISTED {
            listed.push(format!("and {} more", names.len() - MAX_NAMES_LISTED));
        }
        let known = match names.is_empty() {
            true => format!("the file has no `{table}` table"),
            false => format!("expected one of: {}", listed.join(", ")),
        };
        Err(self.invalid(
            Some(given.span()),
            format!(
                "`{field}`: no `{table}` is named {}; {known}",
                quote(given.get_ref())
            ),
        ))
    }
}
