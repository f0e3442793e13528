//! The environment's tables (issue 12), read into a vehicle's
//! [`Environment`]: `[ground]`, `[ground_effect]`, `[drag]`, `[wind]` and
//! `[[rotor_failure]]` (their serde form is `environment_format.rs`, their
//! bounds `limits/environment.rs`, the format docs/environment.md).
//!
//! In a world `[ground]` and `[wind]` are the world's: read once at the
//! top and copied into every vehicle's run. `[drag]`, `[ground_effect]`
//! and `[[rotor_failure]]` at the top apply to every vehicle; a
//! `[[vehicle]]`'s own `[vehicle.drag]` (...) replaces the top one for it.

use std::ops::Range;

use toml::Spanned;

use super::environment_format::{
    Efficiency, FileDrag, FileFailure, FileGround, FileGroundEffect, FileTurbulence, FileWind,
};
use super::error::{LimitError, Num, ScenarioError};
use super::file::Reader;
use super::format::{FileScenario, FileVehicle};
use super::limits::{self, Bound};
use super::values::{List, quote};
use crate::sim::RotorLayout;
use crate::sim::environment::contact::{GroundContact, contact_points};
use crate::sim::environment::drag::{self, Drag};
use crate::sim::environment::failure::{EfficiencyPoint, RotorHealth};
use crate::sim::environment::ground_effect::{self as ge, GroundEffect, GroundEffectModel};
use crate::sim::environment::wind::{DrydenParams, MeanWind, WindPoint};
use crate::sim::environment::{Environment, Ground, Turbulence, Wind};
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
            Some((r, list)) => Some(r.failures(list)?),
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

    /// An optional number within `bound`, else `default`.
    fn or_default(
        &self,
        value: Option<&Spanned<super::values::Number>>,
        field: &str,
        bound: &Bound,
        default: f64,
    ) -> Result<f64, ScenarioError> {
        value.map_or(Ok(default), |v| self.scalar(v, field, bound))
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
        let height = top.scalar(&g.height, "ground.height", &limits::GROUND_HEIGHT)?;
        let d = GroundContact::CRAZYFLIE;
        let contact = GroundContact {
            stiffness: top.or_default(
                g.stiffness.as_ref(),
                "ground.stiffness",
                &limits::CONTACT_STIFFNESS,
                d.stiffness,
            )?,
            damping: top.or_default(
                g.damping.as_ref(),
                "ground.damping",
                &limits::CONTACT_DAMPING,
                d.damping,
            )?,
            friction: top.or_default(
                g.friction.as_ref(),
                "ground.friction",
                &limits::CONTACT_FRICTION,
                d.friction,
            )?,
            slip_speed: top.or_default(
                g.slip_speed.as_ref(),
                "ground.slip_speed",
                &limits::CONTACT_SLIP_SPEED,
                d.slip_speed,
            )?,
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
        let r = self.or_default(
            t.rotor_radius.as_ref(),
            "ground_effect.rotor_radius",
            &limits::ROTOR_RADIUS,
            ge::CRAZYFLIE_ROTOR_RADIUS,
        )?;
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
                    "ground_effect.coefficient",
                    &limits::GROUND_EFFECT_COEFFICIENT,
                    ge::GYM_COEFFICIENT,
                )?,
            },
        };
        // The defaults of `GroundEffect::gym_crazyflie` and
        // `cheeseman_bennett_crazyflie`, for this radius and coefficient.
        let clip = match (model, &t.clip_height) {
            (_, Some(h)) => self.scalar(h, "ground_effect.clip_height", &limits::CLIP_HEIGHT)?,
            (GroundEffectModel::Gym { coefficient }, None) => {
                0.25 * r * (15.0 * coefficient / 4.0).sqrt()
            }
            (GroundEffectModel::CheesemanBennett, None) => 0.5 * r,
        };
        GroundEffect::new(model, r, clip).map_err(|e| {
            let span = t.clip_height.as_ref().map(Spanned::span);
            self.invalid(span, format!("`ground_effect.clip_height`: {e}"))
        })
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
                let bound = &limits::ROTOR_DRAG;
                out.rotor_inplane = self.or_default(inplane, "drag.rotor_inplane", bound, 0.0)?;
                out.rotor_axial = self.or_default(axial, "drag.rotor_axial", bound, 0.0)?;
            }
        }
        if let Some(v) = &t.body_linear {
            out.body_linear =
                self.vector(v, "drag.body_linear", &limits::BODY_LINEAR_DRAG, "axis ")?;
        }
        if let Some(v) = &t.body_quadratic {
            out.body_quadratic = self.vector(
                v,
                "drag.body_quadratic",
                &limits::BODY_QUADRATIC_DRAG,
                "axis ",
            )?;
        }
        Ok(out)
    }

    /// `[wind]`; turbulence from `w20` at the vehicle's start height above
    /// the ground (above z = 0 without one).
    fn wind(
        &self,
        t: &FileWind,
        spec: &RunSpec,
        ground: Option<&Ground>,
    ) -> Result<Wind, ScenarioError> {
        let mean = match (&t.velocity, &t.point) {
            (Some(v), Some(_)) => {
                return Err(self.invalid(
                    Some(v.span()),
                    "give either `wind.velocity` (a constant wind) or `[[wind.point]]` entries (a schedule), not both",
                ));
            }
            (Some(v), None) => MeanWind::Constant(
                self.vector(v, "wind.velocity", &limits::WIND, "entry ")?
                    .into(),
            ),
            (None, Some(list)) => self.wind_schedule(list)?,
            (None, None) => MeanWind::Constant(nalgebra::Vector3::zeros()),
        };
        let turbulence = match &t.turbulence {
            Some(tt) => {
                let start_height = ground.map_or(0.0, |g| g.height) - spec.initial.position.z;
                Some(self.turbulence(tt, &mean, start_height)?)
            }
            None => None,
        };
        Ok(Wind { mean, turbulence })
    }

    fn wind_schedule(
        &self,
        list: &Spanned<List<Spanned<super::environment_format::FileWindPoint>>>,
    ) -> Result<MeanWind, ScenarioError> {
        let entries = &list.get_ref().0;
        self.entries(
            list.span(),
            "wind.point",
            entries.len(),
            limits::MAX_WIND_POINTS,
        )?;
        let mut points = Vec::with_capacity(entries.len());
        for (n, entry) in entries.iter().enumerate() {
            let p = entry.get_ref();
            let t = self.scalar(&p.t, "wind.point.t", &limits::WIND_T)?;
            self.after_previous(
                points.last().map(|p: &WindPoint| p.t),
                t,
                n,
                &p.t,
                "wind.point.t",
            )?;
            let velocity =
                self.vector(&p.velocity, "wind.point.velocity", &limits::WIND, "entry ")?;
            points.push(WindPoint {
                t,
                velocity: velocity.into(),
            });
        }
        MeanWind::schedule(points).map_err(|e| self.invalid(Some(list.span()), e.to_string()))
    }

    fn turbulence(
        &self,
        table: &Spanned<FileTurbulence>,
        mean: &MeanWind,
        start_height: f64,
    ) -> Result<Turbulence, ScenarioError> {
        let t = table.get_ref();
        let params = match (&t.w20, &t.scale_lengths, &t.intensities) {
            (Some(w), None, None) => {
                let w20 = self.scalar(w, "wind.turbulence.w20", &limits::W20)?;
                DrydenParams::low_altitude(start_height, w20)
            }
            (Some(w), _, _) => {
                return Err(self.invalid(
                    Some(w.span()),
                    "give either `wind.turbulence.w20` (MIL-F-8785C at low altitude) or `scale_lengths` and `intensities`, not both",
                ));
            }
            (None, Some(l), Some(i)) => DrydenParams {
                scale_lengths: self.vector(
                    l,
                    "wind.turbulence.scale_lengths",
                    &limits::SCALE_LENGTH,
                    "axis ",
                )?,
                intensities: self.vector(
                    i,
                    "wind.turbulence.intensities",
                    &limits::INTENSITY,
                    "axis ",
                )?,
            },
            _ => {
                return Err(self.invalid(
                    Some(table.span()),
                    "`wind.turbulence`: give `w20` (the wind speed at 20 ft, m/s: MIL-F-8785C's low-altitude lengths and intensities) or both `scale_lengths` and `intensities` (u, v, w)",
                ));
            }
        };
        let airspeed = match &t.airspeed {
            Some(a) => self.scalar(a, "wind.turbulence.airspeed", &limits::AIRSPEED)?,
            None => {
                let speed = mean.at(0.0).norm();
                if !limits::AIRSPEED.contains(speed) {
                    return Err(self.invalid(
                        Some(table.span()),
                        format!(
                            "`wind.turbulence.airspeed`: the Dryden filters need an airspeed V (their time constants are L / V); the mean wind at t = 0 is {} m/s, so give `airspeed` (m/s, {} to {})",
                            Num(speed),
                            Num(limits::MIN_AIRSPEED),
                            Num(limits::AIRSPEED.max)
                        ),
                    ));
                }
                speed
            }
        };
        let seed = match &t.seed {
            Some(s) if s.get_ref().0 >= 0 => s.get_ref().0 as u64,
            Some(s) => {
                return Err(self.at(
                    s.span(),
                    "wind.turbulence.seed",
                    Err(LimitError::Negative(s.get_ref().0 as f64)),
                )?);
            }
            None => 0,
        };
        Ok(Turbulence {
            params,
            airspeed,
            seed,
        })
    }

    /// `[[rotor_failure]]` entries: each sets one rotor's efficiency
    /// (`rotor`, `efficiency = e`) or all four (`efficiency = [..]`) from
    /// its time on; the others keep theirs.
    fn failures(
        &self,
        list: &Spanned<List<Spanned<FileFailure>>>,
    ) -> Result<RotorHealth, ScenarioError> {
        let entries = &list.get_ref().0;
        self.entries(
            list.span(),
            "rotor_failure",
            entries.len(),
            limits::MAX_FAILURES,
        )?;
        let mut points: Vec<EfficiencyPoint> = Vec::with_capacity(entries.len());
        let mut now = [1.0; 4];
        for (n, entry) in entries.iter().enumerate() {
            let f = entry.get_ref();
            let t = self.scalar(&f.t, "rotor_failure.t", &limits::FAILURE_T)?;
            self.after_previous(points.last().map(|p| p.t), t, n, &f.t, "rotor_failure.t")?;
            let field = "rotor_failure.efficiency";
            let span = f.efficiency.span();
            match (&f.rotor, *f.efficiency.get_ref()) {
                (Some(r), Efficiency::One(e)) => {
                    let k = r.get_ref().0;
                    if !(1..=4).contains(&k) {
                        return Err(self.invalid(
                            Some(r.span()),
                            format!(
                                "`rotor_failure.rotor` is {k}; expected a rotor number, 1 to 4"
                            ),
                        ));
                    }
                    now[k as usize - 1] =
                        self.at(span, field, limits::EFFICIENCY.check(e).map(|()| e))?;
                }
                (None, Efficiency::PerRotor(e)) => {
                    now = self.at(
                        span,
                        field,
                        limits::EFFICIENCY.check_all(&e, "rotor ").map(|()| e),
                    )?;
                }
                (Some(r), Efficiency::PerRotor(_)) => {
                    return Err(self.invalid(
                        Some(r.span()),
                        "`rotor_failure.rotor` goes with one efficiency (`efficiency = 0.0`); an array of 4 gives every rotor's, with no `rotor`",
                    ));
                }
                (None, Efficiency::One(_)) => {
                    return Err(self.invalid(
                        Some(span),
                        "`rotor_failure.efficiency`: a single efficiency needs the `rotor` it belongs to (1 to 4); or give an array of 4, rotors 1..4",
                    ));
                }
            }
            points.push(EfficiencyPoint { t, efficiency: now });
        }
        RotorHealth::new(points).map_err(|e| self.invalid(Some(list.span()), e.to_string()))
    }

    /// A list of 1 to `max` entries.
    fn entries(
        &self,
        span: std::ops::Range<usize>,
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
        let too_many = Err(LimitError::TooMany { count: n, max });
        self.at(span, key, if n > max { too_many } else { Ok(()) })
    }

    /// Entry `n`'s time `t` after the previous entry's, if any.
    fn after_previous(
        &self,
        previous: Option<f64>,
        t: f64,
        n: usize,
        at: &Spanned<super::values::Number>,
        field: &str,
    ) -> Result<(), ScenarioError> {
        match previous {
            Some(prev) if t <= prev => Err(self.invalid(
                Some(at.span()),
                format!(
                    "`{field}` of entry {} is {} s, not after the previous entry's {} s; entries must be in increasing time (give changes at one time as one entry)",
                    n + 1,
                    Num(t),
                    Num(prev)
                ),
            )),
            _ => Ok(()),
        }
    }
}

/// Where the first environment table of a vehicle is: its own (`own`, a
/// `[[vehicle]]` of a world), else the file's top-level one.
pub(super) fn first_table(file: &FileScenario, own: Option<&FileVehicle>) -> Option<Range<usize>> {
    let mine = own.and_then(|v| {
        [
            v.ground_effect.as_ref().map(Spanned::span),
            v.drag.as_ref().map(Spanned::span),
            v.rotor_failure.as_ref().map(Spanned::span),
        ]
        .into_iter()
        .flatten()
        .min_by_key(|s| s.start)
    });
    let top = [
        file.ground.as_ref().map(Spanned::span),
        file.ground_effect.as_ref().map(Spanned::span),
        file.drag.as_ref().map(Spanned::span),
        file.wind.as_ref().map(Spanned::span),
        file.rotor_failure.as_ref().map(Spanned::span),
    ]
    .into_iter()
    .flatten()
    .min_by_key(|s| s.start);
    mine.or(top)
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
