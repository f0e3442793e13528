//! The environment's tables, read into a vehicle's
//! [`Environment`]: `[ground]`, `[ground_effect]`, `[drag]`, `[wind]` and
//! `[[rotor_failure]]` (their serde form is `environment_format.rs`, their
//! bounds `limits/environment.rs`, the format docs/environment.md); the
//! wind and rotor failures are read in `environment_air.rs`.
//!
//! In a world `[ground]` and `[wind]` are the world's: read once at the
//! top and copied into every vehicle's run. `[drag]`, `[ground_effect]`
//! and `[[rotor_failure]]` at the top apply to every vehicle; a
//! `[[vehicle]]`'s own `[vehicle.drag]` (...) replaces the top one for it.

use toml::Spanned;

use super::environment_format::{FileDrag, FileGround, FileGroundEffect};
use super::error::{Num, ScenarioError};
use super::file::Reader;
use super::format::{FileScenario, FileVehicle};
use super::limits;
use super::values::{Number, quote};
use crate::sim::RotorLayout;
use crate::sim::environment::contact::{GroundContact, contact_points};
use crate::sim::environment::drag::{self, Drag};
use crate::sim::environment::ground_effect::{self as ge, GroundEffect, GroundEffectModel};
use crate::sim::environment::{Environment, Ground};
use crate::sim::run::RunSpec;

/// The ground-effect laws by name, the default first.
const MODELS: [&str; 2] = ["gym", "cheeseman-bennett"];

impl Reader<'_> {
    /// The environment of the run `spec` (its params, start and step
    /// read): the file's tables, and those of its `[[vehicle]]` (`own`)
    /// where it is one of a world's.
    pub(super) fn environment(
        &self,
        file: &FileScenario,
        own: Option<&FileVehicle>,
        spec: &RunSpec,
    ) -> Result<Environment, ScenarioError> {
        let top = self.top();
        if let Some(v) = own {
            self.refuse_world_owned(v)?;
        }
        let ground = match &file.ground {
            Some(g) => Some(self.ground(&top, g, spec)?),
            None => None,
        };
        let mine = own.and_then(|v| v.ground_effect.as_ref());
        let ground_effect = match chosen(mine, file.ground_effect.as_ref(), self, &top) {
            Some((r, t)) if ground.is_none() => {
                return Err(r.invalid(
                    Some(t.span()),
                    "`ground_effect` needs a `[ground]`: each rotor's effect is a function of its hub's height above the ground's plane",
                ));
            }
            Some((r, t)) => Some(r.ground_effect(t.get_ref())?),
            None => None,
        };
        let mine = own.and_then(|v| v.drag.as_ref());
        let drag = match chosen(mine, file.drag.as_ref(), self, &top) {
            Some((r, t)) => Some(r.drag(t.get_ref())?),
            None => None,
        };
        let wind = match &file.wind {
            Some(w) => Some(top.wind(w.get_ref(), spec, ground.as_ref())?),
            None => None,
        };
        let mine = own.and_then(|v| v.rotor_failure.as_ref());
        let health = match chosen(mine, file.rotor_failure.as_ref(), self, &top) {
            Some((r, list)) => Some(r.failures(list, spec.duration)?),
            None => None,
        };
        Ok(Environment {
            ground,
            ground_effect,
            drag,
            wind,
            health,
        })
    }

    /// A `[[vehicle]]` has no ground or wind of its own: they are the world's.
    fn refuse_world_owned(&self, v: &FileVehicle) -> Result<(), ScenarioError> {
        let world_owned = [
            ("ground", v.ground.as_ref().map(Spanned::span)),
            ("wind", v.wind.as_ref().map(Spanned::span)),
        ];
        match world_owned.into_iter().find(|(_, s)| s.is_some()) {
            Some((key, span)) => Err(self.invalid(
                span,
                format!(
                    "`vehicle.{key}`: the {key} is the world's, shared by every vehicle: give one top-level `[{key}]` (a vehicle may have its own `[vehicle.drag]`, `[vehicle.ground_effect]` and `[[vehicle.rotor_failure]]`)"
                ),
            )),
            None => Ok(()),
        }
    }

    /// `[ground]`, read by `top` and checked against this vehicle's run:
    /// its contact mode resolved by the step, its start not in the ground.
    fn ground(
        &self,
        top: &Reader<'_>,
        table: &Spanned<FileGround>,
        spec: &RunSpec,
    ) -> Result<Ground, ScenarioError> {
        let g = table.get_ref();
        let height = top.scalar(&g.height, &limits::GROUND_HEIGHT)?;
        let d = GroundContact::CRAZYFLIE;
        let read = |v: &Option<Spanned<Number>>, field, default| {
            top.or_default(v.as_ref(), field, default)
        };
        let contact = GroundContact {
            stiffness: read(&g.stiffness, &limits::CONTACT_STIFFNESS, d.stiffness)?,
            damping: read(&g.damping, &limits::CONTACT_DAMPING, d.damping)?,
            friction: read(&g.friction, &limits::CONTACT_FRICTION, d.friction)?,
            slip_speed: read(&g.slip_speed, &limits::CONTACT_SLIP_SPEED, d.slip_speed)?,
        };
        let quarter = spec.params.mass / 4.0;
        let rate = limits::mode_rate(quarter, contact.stiffness, contact.damping);
        let step = spec.step();
        if rate * step > limits::MAX_CONTACT_MODE_STEP {
            let span = g.stiffness.as_ref().map_or(table.span(), Spanned::span);
            return Err(self.invalid(
                Some(span),
                format!(
                    "`ground.stiffness`: the contact, k = {} N/m and c = {} N s/m at each point carrying a quarter of the {} kg vehicle, moves at {} rad/s, too fast for the step of {} s ({} rad a step, more than the {} accepted); give a smaller dt or a softer, less damped ground",
                    Num(contact.stiffness),
                    Num(contact.damping),
                    Num(spec.params.mass),
                    Num(rate),
                    Num(step),
                    Num(rate * step),
                    Num(limits::MAX_CONTACT_MODE_STEP)
                ),
            ));
        }
        self.start_above(height, &contact, spec, g)?;
        Ok(Ground { height, contact })
    }

    /// `spec`'s start is above the file's `[ground]`, if it has one (see
    /// [`Reader::start_above`]).
    pub(super) fn ground_start(
        &self,
        file: &FileScenario,
        spec: &RunSpec,
    ) -> Result<(), ScenarioError> {
        match (&file.ground, &spec.environment.ground) {
            (Some(t), Some(g)) => self.start_above(g.height, &g.contact, spec, t.get_ref()),
            _ => Ok(()),
        }
    }

    /// The vehicle starts above the ground: no contact point deeper than
    /// one point alone would sink carrying the whole weight, `m g / k`
    /// (a drone resting on its arms sinks a quarter of that).
    fn start_above(
        &self,
        height: f64,
        contact: &GroundContact,
        spec: &RunSpec,
        g: &FileGround,
    ) -> Result<(), ScenarioError> {
        let s = &spec.initial;
        let sink = spec.params.mass * spec.params.gravity / contact.stiffness;
        let points = contact_points(&RotorLayout::of(&spec.params));
        let depths = points.map(|r| (s.position + s.rotation * r).z - height);
        let (deepest, depth) =
            depths
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |(i, d), (j, &e)| match e > d {
                    true => (j, e),
                    false => (i, d),
                });
        if depth <= sink {
            return Ok(());
        }
        let point = match deepest {
            4 => "its centre".to_string(),
            i => format!("the hub of rotor {}", i + 1),
        };
        Err(self.invalid(
            Some(g.height.span()),
            format!(
                "`ground.height`: the vehicle starts in the ground: {point} is {} m below the plane z = {} m, deeper than the {} m one contact point sinks carrying the whole weight (m g / k); start it above the ground (z < {} m, NED: up is negative) or give a larger `height`",
                Num(depth),
                Num(height),
                Num(sink),
                Num(height)
            ),
        ))
    }

    fn ground_effect(&self, t: &FileGroundEffect) -> Result<GroundEffect, ScenarioError> {
        let gym = match &t.model {
            None => true,
            Some(m) if m.get_ref() == MODELS[0] => true,
            Some(m) if m.get_ref() == MODELS[1] => false,
            Some(m) => {
                return Err(self.invalid(
                    Some(m.span()),
                    format!(
                        "`ground_effect.model`: unknown model {}; expected one of: {}",
                        quote(m.get_ref()),
                        MODELS.join(", ")
                    ),
                ));
            }
        };
        let radius = t.rotor_radius.as_ref();
        let r = self.or_default(radius, &limits::ROTOR_RADIUS, ge::CRAZYFLIE_ROTOR_RADIUS)?;
        let model = match (gym, &t.coefficient) {
            (false, Some(c)) => {
                return Err(self.invalid(
                    Some(c.span()),
                    "`ground_effect.coefficient` is the gym law's C; Cheeseman and Bennett's law has none (remove it, or give `model = \"gym\"`)",
                ));
            }
            (false, None) => GroundEffectModel::CheesemanBennett,
            (true, c) => GroundEffectModel::Gym {
                coefficient: self.or_default(
                    c.as_ref(),
                    &limits::GROUND_EFFECT_COEFFICIENT,
                    ge::GYM_COEFFICIENT,
                )?,
            },
        };
        // The defaults of `GroundEffect::gym_crazyflie` and
        // `cheeseman_bennett_crazyflie`, for this radius and coefficient.
        let clip = match (model, &t.clip_height) {
            (_, Some(h)) => self.scalar(h, &limits::CLIP_HEIGHT)?,
            (GroundEffectModel::Gym { coefficient }, None) => {
                0.25 * r * (15.0 * coefficient / 4.0).sqrt()
            }
            (GroundEffectModel::CheesemanBennett, None) => 0.5 * r,
        };
        let effect = GroundEffect::new(model, r, clip).map_err(|e| {
            let span = t.clip_height.as_ref().map(Spanned::span);
            self.invalid(span, format!("`ground_effect.clip_height`: {e}"))
        })?;
        // A clip far below the rotor's size lets the factor grow without
        // bound near the ground (1e-9 m: the drone thrown 1.7e12 m up;
        // 1e-300: an infinite factor blamed on dt).
        let most = effect.factor(0.0);
        if most.is_nan() || most > limits::MAX_GROUND_EFFECT_FACTOR {
            let span = t.clip_height.as_ref().map(Spanned::span);
            return Err(self.invalid(
                span,
                format!(
                    "`ground_effect.clip_height` {} m makes the thrust factor at the clip {}, more than the {} accepted (measured ground effect stays under 2): give a clip of at least {} m (rotor radius {} m)",
                    Num(clip),
                    Num(most),
                    Num(limits::MAX_GROUND_EFFECT_FACTOR),
                    Num(least_clip(model, r)),
                    Num(r)
                ),
            ));
        }
        Ok(effect)
    }

    fn drag(&self, t: &FileDrag) -> Result<Drag, ScenarioError> {
        let mut out = Drag::NONE;
        let explicit = t.rotor_inplane.as_ref().or(t.rotor_axial.as_ref());
        match (&t.rotor, explicit) {
            (Some(_), Some(e)) => {
                return Err(self.invalid(
                    Some(e.span()),
                    "give either `drag.rotor = true` (RotorPy's Crazyflie kd and kz) or `drag.rotor_inplane`/`drag.rotor_axial`, not both",
                ));
            }
            (Some(on), None) if *on.get_ref() => {
                out.rotor_inplane = drag::CRAZYFLIE_ROTOR_DRAG_INPLANE;
                out.rotor_axial = drag::CRAZYFLIE_ROTOR_DRAG_AXIAL;
            }
            _ => {
                let (inplane, axial) = (t.rotor_inplane.as_ref(), t.rotor_axial.as_ref());
                out.rotor_inplane = self.or_default(inplane, &limits::ROTOR_DRAG, 0.0)?;
                out.rotor_axial = self.or_default(axial, &limits::ROTOR_AXIAL_DRAG, 0.0)?;
            }
        }
        if let Some(v) = &t.body_linear {
            out.body_linear = self.vector(v, &limits::BODY_LINEAR_DRAG)?;
        }
        if let Some(v) = &t.body_quadratic {
            out.body_quadratic = self.vector(v, &limits::BODY_QUADRATIC_DRAG)?;
        }
        Ok(out)
    }
}

/// A vehicle's own table, read (and named) as the vehicle's, else the
/// file's top-level one, read as the file's.
fn chosen<'r, 'a, T>(
    own: Option<&'r T>,
    top: Option<&'r T>,
    vehicle: &'r Reader<'a>,
    file: &'r Reader<'a>,
) -> Option<(&'r Reader<'a>, &'r T)> {
    match own {
        Some(t) => Some((vehicle, t)),
        None => top.map(|t| (file, t)),
    }
}

#[cfg(test)]
#[path = "environment_tests.rs"]
mod tests;

/// The lowest clip at which `model`'s factor, for rotor radius `r`, is
/// [`limits::MAX_GROUND_EFFECT_FACTOR`], m (rounded up a little, so that
/// the value the message suggests is accepted).
fn least_clip(model: GroundEffectModel, r: f64) -> f64 {
    let k = limits::MAX_GROUND_EFFECT_FACTOR;
    // rho = r / (4 h) at factor k: gym 1 + C rho^2 = k, C&B 1/(1 - rho^2) = k.
    let rho = match model {
        GroundEffectModel::Gym { coefficient } => ((k - 1.0) / coefficient).sqrt(),
        GroundEffectModel::CheesemanBennett => (1.0 - 1.0 / k).sqrt(),
    };
    let h = r / (4.0 * rho);
    // Two significant digits, rounded up.
    let scale = 10f64.powf(h.log10().floor() - 1.0);
    (h / scale).ceil() * scale
}
