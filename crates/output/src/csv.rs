//! The trajectory as CSV. A single drone's run (a world that
//! [`WorldSpec::is_single`]) has one row per output sample; a world of
//! several bodies has one row per body (vehicles, then loads, then cables)
//! per sample, in long form, named in a `body` column. Where a part of the
//! environment is on, its columns follow the others
//! ([`EnvironmentColumns`]); with all of it off there are none. What each
//! column is, with its unit, is in `docs/files.md`.

use std::path::Path;
use std::sync::Arc;

use super::{AtomicFile, OutputError};
use crate::replay::{RecordedGroups, Recording};
use crate::scenario::Scenario;
use crate::sim::environment::{Environment, EnvironmentSample};
use crate::sim::{Sample, WorldSample, WorldSpec};

/// Column names of a single drone's file, in order: time, inertial
/// position and velocity, body angular velocity, R row by row; then the
/// reference position (0 where no controller flies the run), the four
/// rotor speeds, and the commanded thrust and moment.
pub const COLUMNS: [&str; 30] = [
    "t", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "r11", "r12", "r13", "r21", "r22",
    "r23", "r31", "r32", "r33", "xd", "yd", "zd", "rpm1", "rpm2", "rpm3", "rpm4", "thrust", "mx",
    "my", "mz",
];

/// The state's columns (`t` to `r33`), first in every file.
pub const STATE_COLUMNS: usize = 19;

/// Column names of a world of several bodies: `t`, the body's name and
/// kind (`vehicle`, `load`, `cable`), the single drone's columns after
/// `t`, then a cable's tension (N) and whether it is taut (1 or 0). A
/// field that does not apply to the row's kind is empty.
pub const WORLD_COLUMNS: [&str; 34] = [
    "t", "body", "kind", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "r11", "r12", "r13",
    "r21", "r22", "r23", "r31", "r32", "r33", "xd", "yd", "zd", "rpm1", "rpm2", "rpm3", "rpm4",
    "thrust", "mx", "my", "mz", "tension", "taut",
];

/// Where a column of [`COLUMNS`] is in [`WORLD_COLUMNS`]: two further on
/// (`body` and `kind` follow `t`), except `t` itself.
pub const fn world_column(single: usize) -> usize {
    if single == 0 { 0 } else { single + 2 }
}

/// Index of `tension` in [`WORLD_COLUMNS`].
pub const TENSION_COLUMN: usize = 32;

/// The value of `kind` in a vehicle's rows.
pub const KIND_VEHICLE: &str = "vehicle";
/// The value of `kind` in a load's rows.
pub const KIND_LOAD: &str = "load";
/// The value of `kind` in a cable's rows.
pub const KIND_CABLE: &str = "cable";

/// Which columns of the environment a file has, after the others: each
/// group only where its part is on (in any vehicle, for a world), so that
/// a run with the environment off has none of them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EnvironmentColumns {
    /// `wind_n`, `wind_e`, `wind_d`: the wind at the body, m/s, NED.
    pub wind: bool,
    /// `eff1` .. `eff4`: each rotor's efficiency (a health schedule is on).
    pub efficiency: bool,
    /// `ge1` .. `ge4`: each rotor's ground-effect thrust factor.
    pub ground_effect: bool,
    /// `contact_n`, `contact_e`, `contact_d` (N, NED) and `height` (m):
    /// the ground's contact force and the height above it.
    pub ground: bool,
}

/// Names of the wind columns.
pub const WIND_COLUMNS: [&str; 3] = ["wind_n", "wind_e", "wind_d"];
/// Names of the efficiency columns.
pub const EFFICIENCY_COLUMNS: [&str; 4] = ["eff1", "eff2", "eff3", "eff4"];
/// Names of the ground-effect columns.
pub const GROUND_EFFECT_COLUMNS: [&str; 4] = ["ge1", "ge2", "ge3", "ge4"];
/// Names of the ground's columns.
pub const GROUND_COLUMNS: [&str; 4] = ["contact_n", "contact_e", "contact_d", "height"];

impl EnvironmentColumns {
    /// The columns of a run in `environment`.
    pub fn of(environment: &Environment) -> Self {
        EnvironmentColumns {
            wind: environment.wind.is_some(),
            efficiency: environment.health.is_some(),
            ground_effect: environment.ground_effect.is_some(),
            ground: environment.ground.is_some(),
        }
    }

    /// The columns of `world`'s file: each group where any vehicle has
    /// its part on.
    pub fn of_world(world: &WorldSpec) -> Self {
        let each =
            (0..world.vehicles.len()).map(|i| EnvironmentColumns::of(&world.run(i).environment));
        each.fold(EnvironmentColumns::default(), |a, b| EnvironmentColumns {
            wind: a.wind || b.wind,
            efficiency: a.efficiency || b.efficiency,
            ground_effect: a.ground_effect || b.ground_effect,
            ground: a.ground || b.ground,
        })
    }

    /// The columns of a recording's environment groups.
    pub fn of_recorded(groups: RecordedGroups) -> Self {
        EnvironmentColumns {
            wind: groups.wind,
            efficiency: groups.efficiency,
            ground_effect: groups.ground_effect,
            ground: groups.ground,
        }
    }

    /// True where no group is on.
    pub fn is_empty(&self) -> bool {
        self == &EnvironmentColumns::default()
    }

    /// The column names, in order: wind, efficiency, ground effect, ground.
    pub fn names(&self) -> Vec<&'static str> {
        let groups: [(bool, &[&'static str]); 4] = [
            (self.wind, &WIND_COLUMNS),
            (self.efficiency, &EFFICIENCY_COLUMNS),
            (self.ground_effect, &GROUND_EFFECT_COLUMNS),
            (self.ground, &GROUND_COLUMNS),
        ];
        groups
            .into_iter()
            .filter(|(on, _)| *on)
            .flat_map(|(_, names)| names.iter().copied())
            .collect()
    }

    /// The fields of `sample` for [`EnvironmentColumns::names`]: every
    /// field empty where the vehicle's environment is off (`None`), and
    /// `height` empty where it has no ground.
    pub fn fields(&self, sample: Option<&EnvironmentSample>) -> Vec<String> {
        let Some(e) = sample else {
            return vec![String::new(); self.names().len()];
        };
        let text = |v: &f64| v.to_string();
        let mut fields = Vec::new();
        if self.wind {
            fields.extend(e.wind.iter().map(text));
        }
        if self.efficiency {
            fields.extend(e.efficiency.iter().map(text));
        }
        if self.ground_effect {
            fields.extend(e.ground_effect.iter().map(text));
        }
        if self.ground {
            fields.extend(e.contact_force.iter().map(text));
            fields.push(e.height.as_ref().map(text).unwrap_or_default());
        }
        fields
    }
}

/// The names a world's rows carry, in row order within a sample.
#[derive(Debug, Clone)]
struct Names {
    vehicles: Vec<String>,
    loads: Vec<String>,
    cables: Vec<String>,
}

/// Writes samples as CSV rows. Numbers are printed in Rust's shortest
/// round-trip form, so each reads back to the same f64.
pub struct CsvWriter {
    writer: csv::Writer<AtomicFile>,
    /// `None`: a single drone's file.
    names: Option<Names>,
    environment: EnvironmentColumns,
    rows: u64,
    /// A replay's recording, which gives `xd, yd, zd` where it records
    /// them, and where the recording is.
    replayed: Option<(Arc<Recording>, usize)>,
}

impl CsvWriter {
    /// Start a CSV file at `path` (`-`: standard output) for a run of
    /// `world`; a regular file appears there on [`CsvWriter::finish`] (see
    /// [`AtomicFile`]).
    pub fn create(path: &Path, world: &WorldSpec) -> Result<Self, OutputError> {
        Self::create_with(path, world, EnvironmentColumns::of_world(world), None)
    }

    /// Start the CSV of `scenario`'s run: [`CsvWriter::create`] for its
    /// world, or, for a replay of quadframe's own CSV, the columns that
    /// file had (its environment groups, its reference), so that the CSV
    /// a replay writes is the CSV it read.
    pub fn for_scenario(path: &Path, scenario: &Scenario) -> Result<Self, OutputError> {
        let world = &scenario.world;
        let Some(recording) = &scenario.recording else {
            return Self::create(path, world);
        };
        let environment = recording.environment_groups().map_or(
            EnvironmentColumns::default(),
            EnvironmentColumns::of_recorded,
        );
        let replayed = recording.has_references().then(|| (recording.clone(), 0));
        Self::create_with(path, world, environment, replayed)
    }

    fn create_with(
        path: &Path,
        world: &WorldSpec,
        environment: EnvironmentColumns,
        replayed: Option<(Arc<Recording>, usize)>,
    ) -> Result<Self, OutputError> {
        let file = AtomicFile::create(path)?;
        let mut writer = csv::Writer::from_writer(file);
        let names = (!world.is_single()).then(|| Names {
            vehicles: world.vehicles.iter().map(|v| v.name.clone()).collect(),
            loads: world.loads.iter().map(|l| l.name.clone()).collect(),
            cables: world.cables.iter().map(|c| c.name.clone()).collect(),
        });
        let extra = environment.names();
        let header = match names {
            None => writer.write_record(COLUMNS.iter().chain(&extra)),
            Some(_) => writer.write_record(WORLD_COLUMNS.iter().chain(&extra)),
        };
        header.map_err(|e| OutputError::new(path, io_error(e)))?;
        Ok(CsvWriter {
            writer,
            names,
            environment,
            rows: 0,
            replayed,
        })
    }

    /// The path the file goes to, as given.
    pub fn path(&self) -> &Path {
        self.writer.get_ref().destination()
    }

    /// Append one sample's rows: one for a single drone, else one per body
    /// and cable.
    pub fn write(&mut self, sample: &WorldSample) -> Result<(), OutputError> {
        let result = match &self.names {
            None => {
                let vehicle = sample.first();
                let mut values = vehicle_values(vehicle);
                if let Some((recording, cursor)) = self.replayed.as_mut()
                    && let Some(reference) = recording.reference(vehicle.t, cursor)
                {
                    values[STATE_COLUMNS..STATE_COLUMNS + 3].copy_from_slice(reference.as_slice());
                }
                let extra = match self.environment.is_empty() {
                    true => Vec::new(),
                    false => self.environment.fields(vehicle.environment.as_ref()),
                };
                // Rust's `Display` for f64 is the shortest text that reads back exactly.
                let row = self
                    .writer
                    .write_record(values.iter().map(f64::to_string).chain(extra));
                row.map(|()| 1)
            }
            Some(names) => write_world(&mut self.writer, names, self.environment, sample),
        };
        let rows = result.map_err(|e| OutputError::new(self.path().to_path_buf(), io_error(e)))?;
        self.rows += rows;
        Ok(())
    }

    /// Bytes handed to the file so far, the header included (the CSV's
    /// buffer flushed first).
    pub fn bytes_written(&mut self) -> Result<u64, OutputError> {
        let path = self.path().to_path_buf();
        self.writer
            .flush()
            .map_err(|e| OutputError::new(&path, e))?;
        Ok(self.writer.get_ref().bytes_written())
    }

    /// Rows written so far, the header not counted.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flush and move the file into place.
    pub fn finish(self) -> Result<std::path::PathBuf, OutputError> {
        let path = self.path().to_path_buf();
        let file = self
            .writer
            .into_inner()
            .map_err(|e| OutputError::new(&path, e.into_error()))?;
        file.commit()
    }
}

/// A vehicle's numbers, in the order of [`COLUMNS`].
fn vehicle_values(sample: &Sample) -> [f64; COLUMNS.len()] {
    let reference: [f64; 3] = sample.control.map_or([0.0; 3], |c| c.reference.into());
    let command = &sample.command;
    let tail = [
        command.thrust_total,
        command.torque.x,
        command.torque.y,
        command.torque.z,
    ];
    let mut values = [0.0; COLUMNS.len()];
    let all = std::iter::once(sample.t)
        .chain(sample.state.components())
        .chain(reference)
        .chain(sample.rotor_rpm)
        .chain(tail);
    for (slot, value) in values.iter_mut().zip(all) {
        *slot = value;
    }
    values
}

/// One sample of a world: a row per vehicle, load and cable; how many rows.
fn write_world(
    writer: &mut csv::Writer<AtomicFile>,
    names: &Names,
    environment: EnvironmentColumns,
    sample: &WorldSample,
) -> Result<u64, csv::Error> {
    debug_assert_eq!(sample.vehicles.len(), names.vehicles.len());
    debug_assert_eq!(sample.loads.len(), names.loads.len());
    debug_assert_eq!(sample.cables.len(), names.cables.len());
    let t = sample.t.to_string();
    let extra = environment.names().len();
    let mut row: Vec<String> = vec![String::new(); WORLD_COLUMNS.len() + extra];
    let mut rows = 0;
    for (name, vehicle) in names.vehicles.iter().zip(&sample.vehicles) {
        start_row(&mut row, &t, name, KIND_VEHICLE);
        let values = vehicle_values(vehicle);
        for (k, v) in values.iter().enumerate().skip(1) {
            row[world_column(k)] = v.to_string();
        }
        if extra > 0 {
            let fields = environment.fields(vehicle.environment.as_ref());
            for (slot, field) in row[WORLD_COLUMNS.len()..].iter_mut().zip(fields) {
                *slot = field;
            }
        }
        writer.write_record(&row)?;
        rows += 1;
    }
    for (name, load) in names.loads.iter().zip(&sample.loads) {
        start_row(&mut row, &t, name, KIND_LOAD);
        let values = load.position.iter().chain(load.velocity.iter());
        for (k, v) in values.enumerate() {
            row[world_column(1 + k)] = v.to_string();
        }
        writer.write_record(&row)?;
        rows += 1;
    }
    for (name, cable) in names.cables.iter().zip(&sample.cables) {
        start_row(&mut row, &t, name, KIND_CABLE);
        row[TENSION_COLUMN] = cable.tension.to_string();
        row[TENSION_COLUMN + 1] = if cable.taut { "1" } else { "0" }.to_string();
        writer.write_record(&row)?;
        rows += 1;
    }
    Ok(rows)
}

/// Clear `row` and fill its time, name and kind.
fn start_row(row: &mut [String], t: &str, name: &str, kind: &str) {
    for field in row.iter_mut() {
        field.clear();
    }
    row[0].push_str(t);
    row[1].push_str(name);
    row[2].push_str(kind);
}

/// A CSV error as an I/O error of the kind inside it, where there is one
/// (so that a broken pipe reads as one).
fn io_error(e: csv::Error) -> std::io::Error {
    let kind = match e.kind() {
        csv::ErrorKind::Io(io) => io.kind(),
        _ => std::io::ErrorKind::Other,
    };
    std::io::Error::new(kind, e)
}

#[cfg(test)]
#[path = "csv_tests.rs"]
mod tests;
