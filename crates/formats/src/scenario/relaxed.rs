//! The `[relaxed_hover]` table: a single vehicle started in the exact
//! relaxed hover on three rotors ([`RelaxedHover`]), which sets its start
//! state, its constant rotor speeds and the lost rotor's health
//! (efficiency 0 from t = 0). docs/relaxed-hover.md describes it.
//!
//! ```toml
//! [relaxed_hover]
//! lost_rotor = 2         # 1..4
//! ratio = 1.97           # opposite rotor's thrust / each beside it's (default)
//! position = [0, 0, -1]  # start of the centre of mass, m, NED (default origin)
//! max_rpm = 21720        # top rotor speed (default 1.5 x hover)
//! ```

use nalgebra::Vector3;
use serde::Deserialize;
use toml::Spanned;

use super::error::ScenarioError;
use super::file::Reader;
use super::format::{FileScenario, Vec3, Vehicles};
use super::limits;
use super::values::Number;
use crate::sim::WorldSpec;
use crate::sim::environment::relaxed::{DEFAULT_RATIO, RelaxedHover};

/// `[relaxed_hover]` as read.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of relaxed hover fields")]
pub(super) struct FileRelaxedHover {
    pub(super) lost_rotor: Spanned<Number>,
    pub(super) ratio: Option<Spanned<Number>>,
    pub(super) position: Option<Vec3>,
    pub(super) max_rpm: Option<Spanned<Number>>,
}

impl Reader<'_> {
    /// Where the file has a `[relaxed_hover]`: its single vehicle started
    /// in that steady state. Refused in a world, and together with the
    /// tables it replaces or a closed loop, naming both.
    pub(super) fn relaxed_hover(
        &self,
        file: &FileScenario,
        world: &mut WorldSpec,
    ) -> Result<(), ScenarioError> {
        let Some(table) = &file.relaxed_hover else {
            return Ok(());
        };
        let line = self.line(table.span().start);
        let here = format!("`[relaxed_hover]` (line {line})");
        if let Some(list) = file
            .vehicle
            .as_ref()
            .filter(|v| matches!(v.get_ref(), Vehicles::World(_)))
        {
            return Err(self.invalid(
                Some(list.span()),
                format!(
                    "`vehicle`: {here} starts the single vehicle of a file, not the `[[vehicle]]` tables of a world"
                ),
            ));
        }
        let others = [
            ("initial", file.initial.as_ref().map(Spanned::span)),
            ("rotors", file.rotors.as_ref().map(Spanned::span)),
            ("controller", file.controller.as_ref().map(Spanned::span)),
            ("reference", file.reference.as_ref().map(Spanned::span)),
            (
                "rotor_failure",
                file.rotor_failure.as_ref().map(Spanned::span),
            ),
        ];
        if let Some((key, span)) = others.into_iter().find(|(_, s)| s.is_some()) {
            return Err(self.invalid(
                span,
                format!(
                    "`{key}`: {here} sets the start, the constant rotor speeds and no controller itself (its start position is `relaxed_hover.position`); remove `[{key}]` or `[relaxed_hover]`"
                ),
            ));
        }
        let t = table.get_ref();
        let lost = t.lost_rotor.get_ref().0;
        if ![1.0, 2.0, 3.0, 4.0].contains(&lost) {
            return Err(self.invalid(
                Some(t.lost_rotor.span()),
                format!(
                    "`relaxed_hover.lost_rotor` must be a rotor number, 1, 2, 3 or 4, got {}",
                    limits::Num(lost)
                ),
            ));
        }
        let ratio = self.or_default(t.ratio.as_ref(), &limits::RELAXED_RATIO, DEFAULT_RATIO)?;
        let position = match &t.position {
            Some(v) => self.vector(v, &limits::RELAXED_POSITION)?,
            None => [0.0; 3],
        };
        let params = world.params(0);
        if params.gravity == 0.0 {
            return Err(self.invalid(
                Some(table.span()),
                format!(
                    "{here}: `gravity` is 0, so nothing weighs on the rotors and there is no hover to relax; give a positive `gravity` or remove `[relaxed_hover]`"
                ),
            ));
        }
        let solved = match &t.max_rpm {
            Some(v) => {
                let max = self.scalar(v, &limits::RELAXED_MAX_RPM)?;
                RelaxedHover::solve_within(&params, lost as usize, ratio, max)
            }
            None => RelaxedHover::solve(&params, lost as usize, ratio),
        };
        let blame = t.ratio.as_ref().map_or(table.span(), Spanned::span);
        let hover =
            solved.map_err(|e| self.invalid(Some(blame), format!("`relaxed_hover`: {e}")))?;
        let fastest = hover.rpm.iter().copied().fold(0.0, f64::max);
        if fastest > limits::RPM.bound.max {
            return Err(self.invalid(
                Some(table.span()),
                format!(
                    "{here}: the relaxed hover of this vehicle ({} kg) needs a rotor at {} rpm, past the {} rpm a rotor speed may take ({}); lighten the vehicle or give it stronger rotors (`thrust_coefficient`)",
                    limits::Num(params.mass),
                    limits::Num(fastest),
                    limits::Num(limits::RPM.bound.max),
                    limits::RPM.bound.why
                ),
            ));
        }
        let vehicle = &mut world.vehicles[0];
        vehicle.initial = hover.state_at(Vector3::from(position));
        vehicle.rotors = crate::sim::RotorCommand::Constant(hover.rpm);
        vehicle.health = Some(hover.health());
        Ok(())
    }
}
