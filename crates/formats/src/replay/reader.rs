//! Reading a recorded CSV: the header, the columns a [`Source`] names,
//! each row checked (numbers, time order, attitude) and converted to a
//! pose in quadframe's convention, then the gaps found.

use std::io::Read;
use std::path::Path;

use csv::StringRecord;
use nalgebra::{Matrix3, Vector3};

use super::convert::{self, MAX_POSITION};
use super::mapping::{AngleUnit, Frame, QuaternionOrder, TimeUnit};
use super::{Extras, RecordedEnvironment, RecordedGroups, Recording, RecordingError};
use super::{
    MAX_COLUMNS, MAX_CSV_BYTES, MAX_DURATION, MAX_FIELD, MAX_ROWS, ReplayError, Replayed, Source,
    gaps,
};
use crate::scenario::Origin;
use crate::sim::Wrench;
use crate::sim::environment::EnvironmentSample;

/// The attitude's columns, by index.
pub(super) enum Attitude {
    Level,
    Quaternion([usize; 4], QuaternionOrder),
    Euler([usize; 3], AngleUnit, bool),
    Matrix([usize; 9]),
}

/// The columns of quadframe's own CSV beyond the pose.
pub(super) struct OwnExtras {
    pub(super) velocity: [usize; 3],
    pub(super) body_rate: [usize; 3],
    /// rpm1..rpm4, thrust, mx, my, mz, where the file has them.
    pub(super) rotors: Option<[usize; 8]>,
    /// xd, yd, zd, where the file has them.
    pub(super) reference: Option<[usize; 3]>,
    /// The environment groups that follow, and the index of each group's
    /// first column.
    pub(super) environment: Option<(RecordedGroups, [Option<usize>; 4])>,
}

/// Where each thing read is, by column index.
pub(super) struct Columns {
    pub(super) time: usize,
    pub(super) time_unit: TimeUnit,
    pub(super) position: [usize; 3],
    pub(super) attitude: Attitude,
    pub(super) frame: Frame,
    pub(super) extras: Option<OwnExtras>,
}

/// The reader of one file.
pub(super) struct Reader<'a> {
    pub(super) path: &'a str,
    pub(super) headers: StringRecord,
}

impl Reader<'_> {
    pub(super) fn invalid(&self, position: Option<(usize, usize)>, message: String) -> ReplayError {
        ReplayError::Invalid {
            origin: Origin::at(self.path, position),
            message,
        }
    }

    /// The number in column `i` of `record` (on `line`).
    pub(super) fn number(
        &self,
        record: &StringRecord,
        line: usize,
        i: usize,
    ) -> Result<f64, ReplayError> {
        let text = record.get(i).unwrap_or("");
        let name = &self.headers[i];
        let at = Some((line, i + 1));
        if text.len() > MAX_FIELD {
            return Err(self.invalid(
                at,
                format!("column `{name}`: a field of {} bytes, more than the {MAX_FIELD} a number may take", text.len()),
            ));
        }
        let value: f64 = text.parse().map_err(|_| {
            self.invalid(
                at,
                format!("column `{name}`: expected a number, got `{text}`"),
            )
        })?;
        if !value.is_finite() {
            return Err(self.invalid(
                at,
                format!("column `{name}`: `{text}` is not a finite number (a row with one is refused, not skipped: see docs/replay.md)"),
            ));
        }
        Ok(value)
    }

    pub(super) fn numbers<const N: usize>(
        &self,
        record: &StringRecord,
        line: usize,
        at: &[usize; N],
    ) -> Result<[f64; N], ReplayError> {
        let mut out = [0.0; N];
        for (slot, &i) in out.iter_mut().zip(at) {
            *slot = self.number(record, line, i)?;
        }
        Ok(out)
    }

    /// The pose of one row, in NED.
    fn pose(
        &self,
        c: &Columns,
        record: &StringRecord,
        line: usize,
    ) -> Result<(Vector3<f64>, Matrix3<f64>), ReplayError> {
        let p = self.numbers(record, line, &c.position)?;
        if let Some(k) = p.iter().position(|v| v.abs() > MAX_POSITION) {
            let name = &self.headers[c.position[k]];
            return Err(self.invalid(
                Some((line, c.position[k] + 1)),
                format!(
                    "column `{name}`: {} m is farther than the {MAX_POSITION} m accepted",
                    p[k]
                ),
            ));
        }
        let whole = |i: usize, message: String| {
            let name = &self.headers[i];
            self.invalid(Some((line, i + 1)), format!("column `{name}`: {message}"))
        };
        let rotation = match &c.attitude {
            Attitude::Level => Matrix3::identity(),
            Attitude::Quaternion(at, order) => {
                let q = order.to_wxyz(self.numbers(record, line, at)?);
                convert::quaternion(q).map_err(|m| {
                    let names: Vec<&str> = at.iter().map(|&i| &self.headers[i]).collect();
                    let at = Some((line, at[0] + 1));
                    self.invalid(at, format!("columns `{}`: {m}", names.join("`, `")))
                })?
            }
            Attitude::Euler(at, unit, inverted) => {
                let mut angles = self.numbers(record, line, at)?;
                if *inverted {
                    angles[1] = -angles[1];
                }
                convert::euler_zyx(angles, *unit).map_err(|(k, m)| whole(at[k], m))?
            }
            Attitude::Matrix(at) => {
                let rows = self.numbers(record, line, at)?;
                convert::matrix(rows).map_err(|m| {
                    let (first, last) = (&self.headers[at[0]], &self.headers[at[8]]);
                    self.invalid(
                        Some((line, at[0] + 1)),
                        format!("columns `{first}` to `{last}`: {m}"),
                    )
                })?
            }
        };
        let position = convert::position_to_ned(c.frame, Vector3::from(p));
        Ok((position, convert::rotation_to_ned(c.frame, rotation)))
    }

    fn extras(
        &self,
        e: &OwnExtras,
        record: &StringRecord,
        line: usize,
    ) -> Result<Extras, ReplayError> {
        let rotors = match &e.rotors {
            Some(at) => self.numbers(record, line, at)?,
            None => [0.0; 8],
        };
        Ok(Extras {
            velocity: Vector3::from(self.numbers(record, line, &e.velocity)?),
            body_rate: Vector3::from(self.numbers(record, line, &e.body_rate)?),
            rotor_rpm: [rotors[0], rotors[1], rotors[2], rotors[3]],
            command: Wrench {
                thrust_total: rotors[4],
                torque: Vector3::new(rotors[5], rotors[6], rotors[7]),
            },
        })
    }

    /// The environment of one row, from the groups at `starts`; an empty
    /// `height` (no ground under the vehicle) is none.
    fn environment(
        &self,
        starts: &[Option<usize>; 4],
        record: &StringRecord,
        line: usize,
    ) -> Result<EnvironmentSample, ReplayError> {
        let mut e = EnvironmentSample::CALM;
        let run = |start: usize| std::array::from_fn::<usize, 4, _>(|k| start + k);
        if let Some(at) = starts[0] {
            e.wind = Vector3::from(self.numbers(record, line, &[at, at + 1, at + 2])?);
        }
        if let Some(at) = starts[1] {
            e.efficiency = self.numbers(record, line, &run(at))?;
        }
        if let Some(at) = starts[2] {
            e.ground_effect = self.numbers(record, line, &run(at))?;
        }
        if let Some(at) = starts[3] {
            e.contact_force = Vector3::from(self.numbers(record, line, &[at, at + 1, at + 2])?);
            e.height = match record.get(at + 3).unwrap_or("") {
                "" => None,
                _ => Some(self.number(record, line, at + 3)?),
            };
        }
        Ok(e)
    }
}

/// Read the CSV at `path`, its columns as `source` says.
pub fn read_csv(path: &Path, source: &Source) -> Result<Replayed, ReplayError> {
    let shown = path.display().to_string();
    let read_error = |source| ReplayError::Read {
        path: path.to_path_buf(),
        source,
    };
    let file = crate::stop::open_input(path).map_err(read_error)?;
    let size = file.regular_size().map_err(read_error)?.unwrap_or(0);
    let too_big = || ReplayError::Invalid {
        origin: Origin::at(&shown, None),
        message: format!(
            "is more than the {} MiB a recording may take",
            MAX_CSV_BYTES >> 20
        ),
    };
    if size > MAX_CSV_BYTES {
        return Err(too_big());
    }
    let mut csv = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(file.take(MAX_CSV_BYTES + 1));
    let csv_error = |e: csv::Error| csv_problem(&shown, e, path);
    let headers = csv.headers().map_err(csv_error)?.clone();
    let reader = Reader {
        path: &shown,
        headers,
    };
    if reader.headers.len() > MAX_COLUMNS {
        return Err(reader.invalid(
            Some((1, 1)),
            format!(
                "has {} columns, more than the {MAX_COLUMNS} accepted",
                reader.headers.len()
            ),
        ));
    }
    if let Some(i) = reader.headers.iter().position(|h| h.len() > 4 * MAX_FIELD) {
        return Err(reader.invalid(
            Some((1, i + 1)),
            format!("a column name longer than {} bytes", 4 * MAX_FIELD),
        ));
    }
    let columns = reader.columns(source)?;
    let per_second = columns.time_unit.per_second();
    let (mut times, mut positions, mut rotations, mut lines) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let own = columns.extras.as_ref();
    let mut extras = own.map(|_| Vec::new());
    let mut references = own.and_then(|e| e.reference).map(|_| Vec::new());
    let mut environment = own.and_then(|e| e.environment).map(|_| Vec::new());
    let mut first_raw = None;
    let mut record = StringRecord::new();
    // Bounded by MAX_ROWS (and the file by MAX_CSV_BYTES).
    while csv.read_record(&mut record).map_err(csv_error)? {
        let line = record.position().map_or(0, |p| p.line() as usize);
        if times.len() >= MAX_ROWS {
            return Err(reader.invalid(
                Some((line, 1)),
                format!("more than the {MAX_ROWS} rows a recording may have"),
            ));
        }
        let raw = reader.number(&record, line, columns.time)?;
        let t0 = *first_raw.get_or_insert(raw);
        let t = (raw - t0) / per_second;
        let time_at = Some((line, columns.time + 1));
        let time_name = &reader.headers[columns.time];
        if let (Some(&previous), Some(&previous_line)) = (times.last(), lines.last())
            && t <= previous
        {
            let how = if t == previous {
                "repeats"
            } else {
                "goes backwards"
            };
            return Err(reader.invalid(
                time_at,
                format!("column `{time_name}`: time {how}: {t} s after {previous} s at line {previous_line} (from the first row); expected times in increasing order"),
            ));
        }
        if t > MAX_DURATION {
            return Err(reader.invalid(time_at, format!("column `{time_name}`: {t} s after the first row, longer than the {MAX_DURATION} s (one day) a recording may last")));
        }
        let (position, rotation) = reader.pose(&columns, &record, line)?;
        if let (Some(e), Some(all)) = (&columns.extras, extras.as_mut()) {
            all.push(reader.extras(e, &record, line)?);
            if let (Some(at), Some(all)) = (&e.reference, references.as_mut()) {
                all.push(Vector3::from(reader.numbers(&record, line, at)?));
            }
            if let (Some((_, starts)), Some(all)) = (&e.environment, environment.as_mut()) {
                all.push(reader.environment(starts, &record, line)?);
            }
        }
        times.push(t);
        positions.push(position);
        rotations.push(rotation);
        lines.push(line);
    }
    if csv.get_ref().limit() == 0 {
        return Err(too_big());
    }
    if times.len() < 2 {
        return Err(reader.invalid(
            None,
            format!(
                "has {} row(s) of data: a recording needs at least two",
                times.len()
            ),
        ));
    }
    let (gaps, median) = gaps(&times, |k| lines[k]);
    let rows = times.len();
    let invalid = |e: RecordingError| reader.invalid(None, e.to_string());
    let mut recording = Recording::new(times, positions, rotations, extras).map_err(invalid)?;
    if let Some(references) = references {
        recording = recording.with_references(references).map_err(invalid)?;
    }
    if let (Some(samples), Some((groups, _))) = (environment, own.and_then(|e| e.environment)) {
        let recorded = RecordedEnvironment { groups, samples };
        recording = recording.with_environment(recorded).map_err(invalid)?;
    }
    Ok(Replayed {
        recording,
        rows,
        gaps,
        median_interval: median,
    })
}

/// A CSV syntax error as a replay error at its line.
fn csv_problem(shown: &str, e: csv::Error, path: &Path) -> ReplayError {
    let line = e.position().map(|p| p.line() as usize);
    let message = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => {
            format!("a row of {len} fields, where the header has {expected_len}")
        }
        csv::ErrorKind::Utf8 { err, .. } => format!("not UTF-8 text ({err})"),
        _ => match e.into_kind() {
            csv::ErrorKind::Io(source) => {
                return ReplayError::Read {
                    path: path.to_path_buf(),
                    source,
                };
            }
            other => format!("{other:?}"),
        },
    };
    ReplayError::Invalid {
        origin: Origin::at(shown, line.map(|l| (l, 1))),
        message,
    }
}
