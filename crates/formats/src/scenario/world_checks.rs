//! The checks of a world as a whole, once its vehicles, loads and cables
//! are read: one gravity, every load on a cable, hanging loads placed, no
//! inextensible cable stretched at the start, elastic cables the step can
//! follow, rigs within their bounds, loads the rotors can lift, and the
//! run's cost in body-steps.

use toml::Spanned;

use super::Overrides;
use super::control::significant;
use super::error::{Num, ScenarioError};
use super::file::Reader;
use super::format::{FileCable, FileScenario, FileVehicle};
use super::limits;
use super::values::quote;
use super::world::ReadLoad;
use crate::sim::WorldSpec;
use crate::sim::cable::Cable;
use crate::sim::run::RunSpec;
use crate::sim::world::{CableSpec, LoadSpec, RigError};

impl Reader<'_> {
    /// `world` (its vehicles read from `list`) with `loads` and `cables`
    /// (read from the file's tables), checked as a whole.
    pub(super) fn checked_world(
        &self,
        file: &FileScenario,
        list: &[Spanned<FileVehicle>],
        mut world: WorldSpec,
        loads: Vec<ReadLoad<'_>>,
        cables: Vec<(&Spanned<FileCable>, CableSpec)>,
        overrides: &Overrides,
    ) -> Result<WorldSpec, ScenarioError> {
        let mut specs: Vec<LoadSpec> = Vec::with_capacity(loads.len());
        for (j, load) in loads.iter().enumerate() {
            let Some((_, first)) = cables.iter().find(|(_, c)| c.load == j) else {
                return Err(self.invalid(
                    Some(load.table.get_ref().name.span()),
                    format!(
                        "load {} hangs from no cable; add a `[[cable]]` with `load = {}` and the vehicle that carries it",
                        quote(&load.spec.name),
                        quote(&load.spec.name)
                    ),
                ));
            };
            let mut spec = load.spec.clone();
            if load.hanging {
                // At rest where its first cable alone holds its weight.
                let start = &world.vehicles[first.vehicle].initial;
                let g = world.gravity;
                let stretch = match first.law {
                    Cable::Inextensible => 0.0,
                    Cable::Elastic { stiffness, .. } => spec.mass * g / stiffness,
                };
                // Only the down component moves: `e3 * inf` would make the
                // others NaN (0 * inf) where a soft cable's stretch overflows.
                let below = first.length + stretch;
                spec.position = start.position;
                spec.position.z += below;
                spec.velocity = start.velocity;
                let within = limits::LOAD_POSITION.check(spec.position.as_slice());
                if let (Err(e), Some(h)) = (within, &load.table.get_ref().hanging) {
                    return Err(self.invalid(
                        Some(h.span()),
                        format!(
                            "`load.hanging`: load {} would hang {} m below its vehicle (the cable's length and its static stretch mL g / k), at {}: its position {e}; stiffen the cable (`cable.stiffness`) or shorten it",
                            quote(&spec.name),
                            Num(first.length + stretch),
                            vector(&spec.position)
                        ),
                    ));
                }
            }
            specs.push(spec);
        }
        for (table, cable) in &cables {
            self.cable_start(table, cable, &world, &specs)?;
        }
        world.loads = specs;
        world.cables = cables.iter().map(|(_, c)| c.clone()).collect();
        self.rig_cables(&world, &cables)?;
        self.lift(list, &world, &cables)?;
        self.rig_rules(file, list, &world, overrides)?;
        let whole = limits::world_length(&world, overrides.allow_long_run);
        self.blame_timing(file, overrides, whole)?;
        Ok(world)
    }

    /// Every `[[vehicle]]` (`list`, read into `runs`) gives the first
    /// one's gravity, the world's: a vehicle table may name a `gravity`,
    /// but a world has one.
    pub(super) fn one_gravity(
        &self,
        list: &[Spanned<FileVehicle>],
        runs: &[(&str, RunSpec)],
    ) -> Result<(), ScenarioError> {
        let g = runs[0].1.params.gravity;
        for (table, (name, run)) in list.iter().zip(runs).skip(1) {
            if run.params.gravity == g {
                continue;
            }
            let span = table
                .get_ref()
                .gravity
                .as_ref()
                .map_or(table.span(), Spanned::span);
            return Err(self.invalid(
                Some(span),
                format!(
                    "`vehicle.gravity`: vehicle {} has {} m/s^2 but vehicle {} has {} m/s^2; every vehicle of a world falls in the same gravity",
                    quote(name),
                    Num(run.params.gravity),
                    quote(runs[0].0),
                    Num(g)
                ),
            ));
        }
        Ok(())
    }

    /// At t = 0 a cable's load is off its vehicle's centre, and an
    /// inextensible cable is not stretched past its length; an elastic
    /// cable's own mode is slow enough for the step.
    fn cable_start(
        &self,
        table: &Spanned<FileCable>,
        cable: &CableSpec,
        world: &WorldSpec,
        loads: &[LoadSpec],
    ) -> Result<(), ScenarioError> {
        let c = table.get_ref();
        let vehicle = &world.vehicles[cable.vehicle];
        let load = &loads[cable.load];
        let (x, xl) = (vehicle.initial.position, load.position);
        let distance = (xl - x).norm();
        let l = cable.length;
        let at = format!(
            "cable {} (vehicle {}, load {})",
            quote(&cable.name),
            quote(&vehicle.name),
            quote(&load.name)
        );
        if distance < limits::MIN_LOAD_DISTANCE * l {
            return Err(self.invalid(
                Some(table.span()),
                format!(
                    "{at}: the load starts {} m from the vehicle's centre, closer than {} of the cable's {} m length (there the cable has no direction); place the load apart from its vehicle",
                    Num(distance),
                    Num(limits::MIN_LOAD_DISTANCE),
                    Num(l)
                ),
            ));
        }
        // Roundoff of the positions themselves, besides the tolerance.
        let slack = limits::STRETCH_TOLERANCE * l + 4.0 * f64::EPSILON * (x.norm() + xl.norm());
        if cable.law == Cable::Inextensible && distance > l + slack {
            return Err(self.invalid(
                Some(c.length.span()),
                format!(
                    "`cable.length`: {at} is {} m long, but its vehicle at {} and its load at {} start {} m apart: an inextensible cable cannot stretch; start the load within {} m of the vehicle, or give the cable a `stiffness`",
                    Num(l),
                    vector(&x),
                    vector(&xl),
                    Num(distance),
                    Num(l)
                ),
            ));
        }
        if let Cable::Elastic { stiffness, damping } = cable.law {
            let mu = crate::sim::cable::reduced_mass(vehicle.params.mass, load.mass);
            let disc = damping * damping - 4.0 * stiffness * mu;
            let rate = match disc >= 0.0 {
                true => (damping + disc.sqrt()) / (2.0 * mu),
                false => (stiffness / mu).sqrt(),
            };
            let step = world.run(cable.vehicle).step();
            if rate * step > limits::MAX_CABLE_MODE_STEP {
                let span = c.stiffness.as_ref().map_or(table.span(), Spanned::span);
                return Err(self.invalid(
                    Some(span),
                    format!(
                        "`cable.stiffness`: {at}, k = {} N/m and c = {} N s/m between {} kg and {} kg (reduced mass {} kg), moves at {} rad/s, too fast for the step of {} s ({} rad a step, more than the {} accepted); give a smaller dt, a softer or less damped cable, or heavier bodies",
                        Num(stiffness),
                        Num(damping),
                        Num(vehicle.params.mass),
                        Num(load.mass),
                        significant(mu),
                        significant(rate),
                        significant(step),
                        significant(rate * step),
                        Num(limits::MAX_CABLE_MODE_STEP)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Rigs (vehicles and loads joined by cables, stepped together): each
    /// of at most [`limits::MAX_CABLES_PER_RIG`] cables, named at the
    /// first cable past it in the file (the physics' own checks follow,
    /// `rig_rules`).
    fn rig_cables(
        &self,
        world: &WorldSpec,
        cables: &[(&Spanned<FileCable>, CableSpec)],
    ) -> Result<(), ScenarioError> {
        let rigs = world.rigs();
        let past = rigs
            .iter()
            .filter_map(|r| r.cables.get(limits::MAX_CABLES_PER_RIG));
        let Some(&c) = past.min() else {
            return Ok(());
        };
        Err(self.invalid(
            Some(cables[c].0.span()),
            format!(
                "`cable`: cable {} makes a rig (vehicles and loads joined by cables) of more than the {} cables whose tensions are solved together; split the rig",
                quote(&cables[c].1.name),
                limits::MAX_CABLES_PER_RIG
            ),
        ))
    }

    /// What the physics asks of a rig ([`WorldSpec::check_rigs`]): its
    /// vehicles on rkmk4 (named at `integrator` or `--integrator`), and a
    /// common step grid of its controllers' rates and the fps of at most
    /// [`crate::sim::world::MAX_RIG_GRID_HZ`] (named at a rate).
    fn rig_rules(
        &self,
        file: &FileScenario,
        list: &[Spanned<FileVehicle>],
        world: &WorldSpec,
        overrides: &Overrides,
    ) -> Result<(), ScenarioError> {
        let Err(problem) = world.check_rigs() else {
            return Ok(());
        };
        let message = problem.to_string();
        let span = match &problem {
            RigError::Integrator { .. } => match (overrides.integrator, &file.integrator) {
                (Some(_), _) | (None, None) => {
                    return Err(ScenarioError::flag("--integrator", message));
                }
                (None, Some(given)) => {
                    return Err(
                        self.invalid(Some(given.span()), format!("`integrator`: {message}"))
                    );
                }
            },
            RigError::TooManyCables { .. } | RigError::Grid { .. } => {
                let body = match &problem {
                    RigError::TooManyCables { body, .. } | RigError::Grid { body, .. } => body,
                    RigError::Integrator { vehicle, .. } => vehicle,
                };
                let rig = world.rigs().into_iter().find(|r| {
                    r.vehicles.iter().any(|&v| world.vehicles[v].name == *body)
                        || r.loads.iter().any(|&l| world.loads[l].name == *body)
                });
                // The last rate given in the rig, else its last controller.
                let tables = rig
                    .iter()
                    .flat_map(|r| r.vehicles.iter().rev())
                    .map(|&v| list[v].get_ref());
                let rate = tables.clone().find_map(|t| {
                    t.controller
                        .as_ref()
                        .and_then(|c| c.get_ref().rate.as_ref().map(Spanned::span))
                });
                let controller = tables
                    .clone()
                    .find_map(|t| t.controller.as_ref().map(Spanned::span));
                match (rate, controller) {
                    (Some(r), _) => (r, format!("`vehicle.controller.rate`: {message}")),
                    (None, Some(c)) => (c, format!("`vehicle.controller`: {message}")),
                    (None, None) => (list[0].span(), message),
                }
            }
        };
        Err(self.invalid(Some(span.0), span.1))
    }

    /// A closed-loop vehicle's rotors hold it and the pull of the loads it
    /// carries in hover: each cable's pull is its share of its load's
    /// weight at t = 0, the tension of the taut cables meeting at the load
    /// in static equilibrium ([`super::load_share`]), along the cable.
    fn lift(
        &self,
        list: &[Spanned<FileVehicle>],
        world: &WorldSpec,
        cables: &[(&Spanned<FileCable>, CableSpec)],
    ) -> Result<(), ScenarioError> {
        let pulls = super::load_share::cable_pulls(world, cables);
        for (i, v) in world.vehicles.iter().enumerate() {
            let (Some(closed), Some(span)) = (
                &v.controller,
                list[i].get_ref().controller.as_ref().map(Spanned::span),
            ) else {
                continue;
            };
            let pull: nalgebra::Vector3<f64> = cables
                .iter()
                .zip(&pulls)
                .filter(|((_, c), _)| c.vehicle == i)
                .map(|(_, p)| p)
                .sum();
            // A vehicle too heavy for its own rotors is the vehicle check's.
            if pull == nalgebra::Vector3::zeros() {
                continue;
            }
            let p = &world.params(i);
            // The rotors balance the vehicle's weight and the cables' pull.
            let need = (nalgebra::Vector3::z() * (p.mass * p.gravity) + pull).norm();
            let max = closed.limits.max_rpm;
            let available = 4.0 * p.thrust_coefficient * max * max;
            if need > available {
                return Err(self.invalid(
                    Some(span),
                    format!(
                        "vehicle {}: hovering with its {} kg against the {} N its cables pull with at t = 0 (its share of the load's weight, from the cables' directions) takes {} N of thrust, more than the {} N its rotors give at `controller.max_rpm` = {} rpm; lighten the load, or hang it so that the other cables take more of it",
                        quote(&v.name),
                        Num(p.mass),
                        Num(pull.norm()),
                        Num(need),
                        Num(available),
                        Num(max)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// `[n, e, d]`, m.
fn vector(v: &nalgebra::Vector3<f64>) -> String {
    format!("[{}, {}, {}] m", Num(v.x), Num(v.y), Num(v.z))
}
