//! The environment's tables as serde reads them: `[ground]`,
//! `[ground_effect]`, `[drag]`, `[wind]` (with `[[wind.point]]` and
//! `[wind.turbulence]`) and `[[rotor_failure]]`; read and checked in
//! `environment.rs`. Unknown fields are refused, each value keeps its
//! position.

use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};
use toml::Spanned;

use super::format::Vec3;
use super::values::{List, Number, Spread};

/// `[ground]`: the plane and its contact law.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of ground fields")]
pub(super) struct FileGround {
    pub(super) height: Spanned<Number>,
    pub(super) stiffness: Option<Spanned<Number>>,
    pub(super) damping: Option<Spanned<Number>>,
    pub(super) friction: Option<Spanned<Number>>,
    pub(super) slip_speed: Option<Spanned<Number>>,
}

/// `[ground_effect]`: the law and its constants.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of ground-effect fields")]
pub(super) struct FileGroundEffect {
    pub(super) model: Option<Spanned<String>>,
    pub(super) coefficient: Option<Spanned<Number>>,
    pub(super) rotor_radius: Option<Spanned<Number>>,
    pub(super) clip_height: Option<Spanned<Number>>,
}

/// `[drag]`: rotor drag and body drag.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of drag fields")]
pub(super) struct FileDrag {
    pub(super) rotor: Option<Spanned<bool>>,
    pub(super) rotor_inplane: Option<Spanned<Number>>,
    pub(super) rotor_axial: Option<Spanned<Number>>,
    pub(super) body_linear: Option<Vec3>,
    pub(super) body_quadratic: Option<Vec3>,
}

/// `[wind]`: a constant mean, or a schedule, and turbulence.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of wind fields")]
pub(super) struct FileWind {
    pub(super) velocity: Option<Vec3>,
    pub(super) point: Option<Spanned<List<Spanned<FileWindPoint>>>>,
    pub(super) turbulence: Option<Spanned<FileTurbulence>>,
}

/// A `[[wind.point]]`.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a wind point: a table with `t` and `velocity`"
)]
pub(super) struct FileWindPoint {
    pub(super) t: Spanned<Number>,
    pub(super) velocity: Vec3,
}

/// `[wind.turbulence]`: Dryden's parameters and the seed.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of turbulence fields")]
pub(super) struct FileTurbulence {
    pub(super) w20: Option<Spanned<Number>>,
    pub(super) scale_lengths: Option<Vec3>,
    pub(super) intensities: Option<Vec3>,
    pub(super) airspeed: Option<Spanned<Number>>,
    pub(super) seed: Option<Spanned<Whole>>,
}

/// A `[[rotor_failure]]`.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a rotor failure: a table with `t`, `efficiency` and, for one rotor, `rotor`"
)]
pub(super) struct FileFailure {
    pub(super) t: Spanned<Number>,
    pub(super) rotor: Option<Spanned<Whole>>,
    /// Of its `rotor`, or of rotors 1..4.
    pub(super) efficiency: Spanned<Spread<4>>,
}

/// A whole number (a seed, a rotor number), checked where it is read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Whole(pub i64);

impl<'de> Deserialize<'de> for Whole {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Whole;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a whole number (no decimal point)")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Whole, E> {
                Ok(Whole(v))
            }
            // Past i64 (a seed of 2^63 or more) is refused, not clamped:
            // clamped, every such seed gave the wind of 2^63 - 1.
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Whole, E> {
                i64::try_from(v).map(Whole).map_err(|_| too_large(v))
            }
            fn visit_i128<E: de::Error>(self, v: i128) -> Result<Whole, E> {
                i64::try_from(v).map(Whole).map_err(|_| too_large(v))
            }
            fn visit_u128<E: de::Error>(self, v: u128) -> Result<Whole, E> {
                i64::try_from(v).map(Whole).map_err(|_| too_large(v))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Whole, E> {
                if v.fract() == 0.0 && v.abs() >= 9.2e18 {
                    return Err(too_large(v));
                }
                Err(E::invalid_type(de::Unexpected::Float(v), &self))
            }
        }
        fn too_large<E: de::Error>(v: impl fmt::Display) -> E {
            E::custom(format!(
                "{v} is more than {}, the largest whole number accepted (2^63 - 1)",
                i64::MAX
            ))
        }
        d.deserialize_any(V)
    }
}
