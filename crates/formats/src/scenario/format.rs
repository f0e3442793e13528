//! The scenario file's tables as serde reads them: every field optional
//! but `duration`, unknown fields refused, each value with its position.

use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use toml::Spanned;

use super::environment_format::{FileDrag, FileFailure, FileGround, FileGroundEffect, FileWind};
use super::values::{Array, List, Number, RateValue, Rows, Spread, WholeFps};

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
    /// `[vehicle]` (one vehicle) or `[[vehicle]]` tables (a world).
    pub(super) vehicle: Option<Spanned<Vehicles>>,
    pub(super) initial: Option<Spanned<FileInitial>>,
    pub(super) rotors: Option<Spanned<FileRotors>>,
    pub(super) controller: Option<Spanned<FileController>>,
    pub(super) reference: Option<Spanned<FileReference>>,
    pub(super) load: Option<Spanned<List<Spanned<FileLoad>>>>,
    pub(super) cable: Option<Spanned<List<Spanned<FileCable>>>>,
    /// The environment: `[ground]` and `[wind]` are a world's,
    /// the others every vehicle's unless it gives its own.
    pub(super) ground: Option<Spanned<FileGround>>,
    pub(super) ground_effect: Option<Spanned<FileGroundEffect>>,
    pub(super) drag: Option<Spanned<FileDrag>>,
    pub(super) wind: Option<Spanned<FileWind>>,
    pub(super) rotor_failure: Option<Spanned<List<Spanned<FileFailure>>>>,
    pub(super) relaxed_hover: Option<Spanned<super::relaxed::FileRelaxedHover>>,
}

/// A vehicle: the single `[vehicle]` table of a one-vehicle file (parameters
/// only; its name and sub-tables are refused where it is read), or one
/// `[[vehicle]]` of a world, with its name and its own sub-tables.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of vehicle parameters")]
pub(super) struct FileVehicle {
    pub(super) name: Option<Spanned<String>>,
    pub(super) mass: Option<Spanned<Number>>,
    pub(super) arm_length: Option<Spanned<Number>>,
    pub(super) inertia: Option<Vec3>,
    pub(super) thrust_coefficient: Option<Spanned<Number>>,
    pub(super) moment_coefficient: Option<Spanned<Number>>,
    pub(super) gravity: Option<Spanned<Number>>,
    pub(super) spin: Option<Spanned<String>>,
    pub(super) initial: Option<Spanned<FileInitial>>,
    pub(super) rotors: Option<Spanned<FileRotors>>,
    pub(super) controller: Option<Spanned<FileController>>,
    pub(super) reference: Option<Spanned<FileReference>>,
    /// A `[[vehicle]]`'s own environment tables (`ground` and `wind`
    /// only to be refused: they are the world's).
    pub(super) ground: Option<Spanned<FileGround>>,
    pub(super) ground_effect: Option<Spanned<FileGroundEffect>>,
    pub(super) drag: Option<Spanned<FileDrag>>,
    pub(super) wind: Option<Spanned<FileWind>>,
    pub(super) rotor_failure: Option<Spanned<List<Spanned<FileFailure>>>>,
}

/// A `[[load]]`: a point mass hung from one or more cables.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of load fields")]
pub(super) struct FileLoad {
    pub(super) name: Spanned<String>,
    pub(super) mass: Spanned<Number>,
    pub(super) radius: Option<Spanned<Number>>,
    pub(super) position: Option<Vec3>,
    pub(super) velocity: Option<Vec3>,
    pub(super) hanging: Option<Spanned<bool>>,
}

/// A `[[cable]]` from a vehicle to a load.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of cable fields")]
pub(super) struct FileCable {
    pub(super) name: Option<Spanned<String>>,
    pub(super) vehicle: Spanned<String>,
    pub(super) load: Spanned<String>,
    pub(super) length: Spanned<Number>,
    pub(super) stiffness: Option<Spanned<Number>>,
    pub(super) damping: Option<Spanned<Number>>,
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

/// The `[controller]` table: the fields every law has, the geometric
/// law's gains, and every other key with its value, for the law named by
/// `type` to take as its own gains and settings (checked where the table
/// is read, against that law's list).
#[derive(Debug)]
pub(super) struct FileController {
    pub(super) kind: Spanned<String>,
    pub(super) rate: Option<Spanned<RateValue>>,
    pub(super) kx: Option<Spanned<Spread<3>>>,
    pub(super) kv: Option<Spanned<Spread<3>>>,
    pub(super) kr: Option<Spanned<Spread<3>>>,
    pub(super) kw: Option<Spanned<Spread<3>>>,
    pub(super) min_rpm: Option<Spanned<Number>>,
    pub(super) max_rpm: Option<Spanned<Number>>,
    pub(super) motor_time_constant: Option<Spanned<Number>>,
    pub(super) initial_rpm: Option<Rpm>,
    /// The law's own keys, in the order the TOML reader gives them.
    pub(super) law_keys: Vec<(String, Spanned<toml::Value>)>,
}

impl FileController {
    /// The keys every `[controller]` table takes, whatever its law.
    pub(super) const COMMON: [&'static str; 6] = [
        "type",
        "rate",
        "min_rpm",
        "max_rpm",
        "motor_time_constant",
        "initial_rpm",
    ];
}

impl<'de> Deserialize<'de> for FileController {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = FileController;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table of controller fields")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<FileController, A::Error> {
                let mut c = FileController {
                    kind: Spanned::new(0..0, String::new()),
                    rate: None,
                    kx: None,
                    kv: None,
                    kr: None,
                    kw: None,
                    min_rpm: None,
                    max_rpm: None,
                    motor_time_constant: None,
                    initial_rpm: None,
                    law_keys: Vec::new(),
                };
                let mut kind = None;
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "type" => kind = Some(map.next_value()?),
                        "rate" => c.rate = Some(map.next_value()?),
                        "kx" => c.kx = Some(map.next_value()?),
                        "kv" => c.kv = Some(map.next_value()?),
                        "kr" => c.kr = Some(map.next_value()?),
                        "kw" => c.kw = Some(map.next_value()?),
                        "min_rpm" => c.min_rpm = Some(map.next_value()?),
                        "max_rpm" => c.max_rpm = Some(map.next_value()?),
                        "motor_time_constant" => c.motor_time_constant = Some(map.next_value()?),
                        "initial_rpm" => c.initial_rpm = Some(map.next_value()?),
                        _ => {
                            let value = map.next_value()?;
                            c.law_keys.push((key, value));
                        }
                    }
                }
                c.kind = kind.ok_or_else(|| de::Error::missing_field("type"))?;
                Ok(c)
            }
        }
        d.deserialize_map(V)
    }
}

/// Every reference type's fields; which of them a type takes is checked
/// where the table is read.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table of reference fields")]
pub(super) struct FileReference {
    #[serde(rename = "type")]
    pub(super) kind: Spanned<String>,
    pub(super) position: Option<Vec3>,
    pub(super) yaw_deg: Option<Spanned<Number>>,
    pub(super) yaw: Option<Spanned<String>>,
    pub(super) centre: Option<Spanned<Array<Number, 2>>>,
    pub(super) radius: Option<Spanned<Number>>,
    pub(super) half_length: Option<Spanned<Number>>,
    pub(super) half_width: Option<Spanned<Number>>,
    pub(super) period: Option<Spanned<Number>>,
    pub(super) altitude: Option<Spanned<Number>>,
    pub(super) waypoint: Option<Spanned<List<FileWaypoint>>>,
    pub(super) samples: Option<Spanned<Rows<5>>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a waypoint: a table with `t`, `position` and optionally `yaw_deg`"
)]
pub(super) struct FileWaypoint {
    pub(super) t: Spanned<Number>,
    pub(super) position: Vec3,
    pub(super) yaw_deg: Option<Spanned<Number>>,
}

/// The `vehicle` key: one `[vehicle]` table or `[[vehicle]]` tables.
#[derive(Debug)]
pub(super) enum Vehicles {
    /// `[vehicle]`: a file's single vehicle.
    Single(Box<FileVehicle>),
    /// `[[vehicle]]`: the vehicles of a world, in the order of the file.
    World(Vec<Spanned<FileVehicle>>),
}

impl<'de> Deserialize<'de> for Vehicles {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Vehicles;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table of vehicle parameters (`[vehicle]`) or `[[vehicle]]` tables")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Vehicles, A::Error> {
                let single = FileVehicle::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(Vehicles::Single(Box::new(single)))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vehicles, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element::<Spanned<FileVehicle>>()? {
                    out.push(v);
                }
                Ok(Vehicles::World(out))
            }
        }
        d.deserialize_any(V)
    }
}
