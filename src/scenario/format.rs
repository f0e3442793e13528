//! The scenario file's tables as serde reads them: every field optional
//! but `duration`, unknown fields refused, each value with its position.

use serde::Deserialize;
use toml::Spanned;

use super::values::{Array, List, Number, WholeFps};

pub(super) type Vec3 = Spanned<Array<Number, 3>>;
pub(super) type Rpm = Spanned<Array<Number, 4>>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of scenario fields")]
pub(super) struct FileScenario {
    pub(super) name: Option<Spanned<String>>,
    pub(super) description: Option<Spanned<String>>,
    pub(super) duration: Spanned<Number>,
    pub(super) dt: Option<Spanned<Number>>,
    pub(super) fps: Option<Spanned<WholeFps>>,
    pub(super) integrator: Option<Spanned<String>>,
    pub(super) vehicle: Option<FileVehicle>,
    pub(super) initial: Option<FileInitial>,
    pub(super) rotors: Option<FileRotors>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of vehicle parameters")]
pub(super) struct FileVehicle {
    pub(super) mass: Option<Spanned<Number>>,
    pub(super) arm_length: Option<Spanned<Number>>,
    pub(super) inertia: Option<Vec3>,
    pub(super) thrust_coefficient: Option<Spanned<Number>>,
    pub(super) moment_coefficient: Option<Spanned<Number>>,
    pub(super) gravity: Option<Spanned<Number>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of initial state fields")]
pub(super) struct FileInitial {
    pub(super) position: Option<Vec3>,
    pub(super) velocity: Option<Vec3>,
    pub(super) rotation: Option<Spanned<Array<Array<Number, 3>, 3>>>,
    pub(super) euler_deg: Option<Vec3>,
    pub(super) angular_velocity: Option<Vec3>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of rotor fields")]
pub(super) struct FileRotors {
    pub(super) rpm: Option<Rpm>,
    pub(super) schedule: Option<Spanned<List<FileSchedulePoint>>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a schedule point: a table with `t` and `rpm`"
)]
pub(super) struct FileSchedulePoint {
    pub(super) t: Spanned<Number>,
    pub(super) rpm: Rpm,
}
