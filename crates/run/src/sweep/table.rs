//! The summary table: one CSV row per case, in case order, under a header
//! line that names the sweep (its name, a hash of the sweep file and the
//! base scenario, the quadframe version, the case count and the part):
//!
//! `# quadframe sweep name=tumble-rates hash=0123abcd... version=0.1.0 cases=91 part=1/1`
//!
//! then the column names. Numbers are written in Rust's shortest
//! round-trip form, as the trajectory CSV writes them, so a row's final
//! state reads back to the same f64s as the last row of the case's own
//! `--csv`. While a sweep runs, rows are appended to an unfinished table
//! (in the order cases finish) and flushed one by one; the finished table
//! is written in case order and renamed into place.

use std::io::Write;
use std::path::{Path, PathBuf};

use toml::Value;

use super::SweepError;
use super::case::{CaseOutcome, Metrics};
use super::file::Sweep;
use super::run::Shard;

/// The columns after the values, in order.
pub const METRIC_COLUMNS: [&str; 27] = [
    "status",
    "reason",
    "t_end",
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "wx",
    "wy",
    "wz",
    "r11",
    "r12",
    "r13",
    "r21",
    "r22",
    "r23",
    "r31",
    "r32",
    "r33",
    "max_tilt_deg",
    "max_position_error",
    "non_finite_t",
    "energy_drift",
    "momentum_drift",
    "saturated_time",
];

/// The finished table's file name for `shard`.
pub fn table_name(shard: Shard) -> String {
    if shard.count == 1 {
        "summary.csv".to_string()
    } else {
        format!("summary-shard-{}-of-{}.csv", shard.index, shard.count)
    }
}

/// The unfinished table's file name for `shard`.
pub fn unfinished_name(shard: Shard) -> String {
    table_name(shard).replace(".csv", ".unfinished.csv")
}

/// The header line (without its newline) of `sweep`'s table of `part`.
pub fn header(sweep: &Sweep, part: Shard) -> String {
    format!(
        "# quadframe sweep name={} hash={:016x} version={} cases={} part={}/{}",
        sweep.name,
        sweep.hash,
        env!("CARGO_PKG_VERSION"),
        sweep.plan.count(),
        part.index,
        part.count
    )
}

/// The header line's fields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// Everything but the part: tables of one sweep have the same.
    pub sweep: String,
    /// Cases of the whole sweep.
    pub cases: usize,
    /// The part, `(K, N)`.
    pub part: (usize, usize),
}

impl Header {
    /// Read a header line, or `None` where it is not one.
    pub fn parse(line: &str) -> Option<Header> {
        let rest = line.strip_prefix("# quadframe sweep ")?;
        let (sweep, part) = rest.rsplit_once(" part=")?;
        let (k, n) = part.split_once('/')?;
        let cases = sweep.rsplit_once(" cases=")?.1.parse().ok()?;
        Some(Header {
            sweep: sweep.to_string(),
            cases,
            part: (k.parse().ok()?, n.parse().ok()?),
        })
    }
}

/// How many table columns each param takes: `Some(n)` where every value
/// it takes is an array of `n` numbers (a column per entry), else one.
pub fn param_widths(sweep: &Sweep) -> Vec<Option<usize>> {
    (0..sweep.params.len())
        .map(|n| {
            let widths: Vec<Option<usize>> = sweep
                .plan
                .samples(n)
                .iter()
                .map(|w| numbers(&w.value))
                .collect();
            match widths.first() {
                Some(Some(k)) if widths.iter().all(|w| *w == Some(*k)) => Some(*k),
                _ => None,
            }
        })
        .collect()
}

fn numbers(v: &Value) -> Option<usize> {
    match v {
        Value::Array(a) if a.iter().all(|x| x.is_float() || x.is_integer()) => Some(a.len()),
        _ => None,
    }
}

/// The column names line (without its newline).
pub fn columns(sweep: &Sweep, widths: &[Option<usize>]) -> String {
    let mut names = vec!["case".to_string()];
    for (param, width) in sweep.params.iter().zip(widths) {
        match width {
            Some(k) => names.extend((0..*k).map(|i| format!("{}[{i}]", param.path.text))),
            None => names.push(param.path.text.clone()),
        }
    }
    names.extend(METRIC_COLUMNS.iter().map(|c| c.to_string()));
    record(names)
}

/// One cell of a value.
fn cell(v: &Value) -> String {
    match v {
        Value::Float(x) => x.to_string(),
        Value::Integer(i) => i.to_string(),
        Value::String(s) => s.clone(),
        Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

fn optional(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// `outcome`'s row, newline included.
pub fn row(outcome: &CaseOutcome, widths: &[Option<usize>]) -> String {
    let mut cells = vec![outcome.index.to_string()];
    for (v, width) in outcome.values.iter().zip(widths) {
        match (width, v) {
            (Some(_), Value::Array(a)) => cells.extend(a.iter().map(cell)),
            _ => cells.push(cell(v)),
        }
    }
    cells.push(outcome.status.name().to_string());
    // One line per row, whatever a message holds.
    cells.push(
        outcome
            .reason
            .chars()
            .map(|c| if c.is_control() { ' ' } else { c })
            .collect(),
    );
    match &outcome.metrics {
        Some(m) => cells.extend(metric_cells(m)),
        None => cells.extend((2..METRIC_COLUMNS.len()).map(|_| String::new())),
    }
    let mut line = record(cells);
    line.push('\n');
    line
}

fn metric_cells(m: &Metrics) -> Vec<String> {
    let s = &m.last;
    let mut cells = vec![m.t_end.to_string()];
    let state = s.components();
    cells.extend(state.iter().map(f64::to_string));
    cells.push(m.max_tilt_deg.to_string());
    cells.push(optional(m.max_position_error));
    cells.push(optional(m.non_finite_t));
    cells.push(optional(m.energy_drift));
    cells.push(optional(m.momentum_drift));
    cells.push(optional(m.saturated_time));
    cells
}

/// Cells as one CSV record (quoted where they need it), no newline.
fn record(cells: Vec<String>) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    // Writing to memory does not fail.
    let _ = w.write_record(&cells);
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes)
        .trim_end_matches('\n')
        .to_string()
}

/// Fields in a CSV record line.
pub fn field_count(line: &str) -> usize {
    // A row with no quote is its commas plus one: read so without a CSV
    // reader (each costs a buffer), which made a resume of 200,000 kept
    // rows take seconds.
    let unquoted = line.trim_end_matches(['\n', '\r']);
    if !unquoted.contains('"') {
        return match unquoted.is_empty() {
            true => 0,
            false => unquoted.split(',').count(),
        };
    }
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(line.as_bytes());
    r.records()
        .next()
        .and_then(Result::ok)
        .map_or(0, |rec| rec.len())
}

/// Field `n` (from 0) of a CSV record line.
pub fn field(line: &str, n: usize) -> Option<String> {
    let unquoted = line.trim_end_matches(['\n', '\r']);
    if !unquoted.contains('"') {
        return match unquoted.is_empty() {
            true => None,
            false => unquoted.split(',').nth(n).map(str::to_string),
        };
    }
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(line.as_bytes());
    let record = r.records().next()?.ok()?;
    record.get(n).map(str::to_string)
}

/// The case index a row starts with.
pub fn row_case(line: &str) -> Option<usize> {
    line.split(',').next()?.parse().ok()
}

/// The unfinished table being filled, a row flushed per case.
pub struct Unfinished {
    file: std::fs::File,
    path: PathBuf,
}

impl Unfinished {
    /// Start it at `path` with `head` (header and columns lines) and the
    /// `kept` rows of an earlier run, replacing what is there.
    pub fn create(path: &Path, head: &str, kept: &[&String]) -> Result<Unfinished, SweepError> {
        let err = |e| SweepError::Output(crate::output::OutputError::new(path, e));
        let mut file = std::fs::File::create(path).map_err(err)?;
        let mut text = head.to_string();
        for row in kept {
            text.push_str(row);
        }
        file.write_all(text.as_bytes()).map_err(err)?;
        Ok(Unfinished {
            file,
            path: path.to_path_buf(),
        })
    }

    /// Append a row and flush it.
    pub fn push(&mut self, row: &str) -> Result<(), SweepError> {
        self.file
            .write_all(row.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| SweepError::Output(crate::output::OutputError::new(&self.path, e)))
    }
}

/// The rows of an unfinished table at `path` worth keeping, by case: those
/// complete (a whole line, every column) of cases in `range`, each once.
/// Refused where the table is another sweep's or part's.
pub fn resumable(
    path: &Path,
    head: &str,
    range: &std::ops::Range<usize>,
) -> Result<Vec<(usize, String)>, SweepError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(SweepError::Output(crate::output::OutputError::new(path, e))),
    };
    let mut lines = text.split_inclusive('\n');
    let expected: Vec<&str> = head.lines().collect();
    for want in &expected {
        let got = lines.next().unwrap_or_default().trim_end_matches('\n');
        if got != *want {
            return Err(SweepError::Table {
                path: path.to_path_buf(),
                message: format!(
                    "cannot resume: this unfinished table is not of this sweep (its line reads {:?}, expected {:?}); \
                     the sweep file, its scenario or quadframe changed since: remove the file to start over",
                    got.chars().take(200).collect::<String>(),
                    want
                ),
            });
        }
    }
    let width = field_count(expected[1]);
    let mut kept: Vec<(usize, String)> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for line in lines {
        if !line.ends_with('\n') || field_count(line) != width {
            continue; // cut short by the stop
        }
        if let Some(case) = row_case(line).filter(|c| range.contains(c))
            && seen.insert(case)
        {
            kept.push((case, line.to_string()));
        }
    }
    Ok(kept)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_split_as_a_csv_reader_splits_them() {
        let csv_count = |line: &str| {
            let mut r = csv::ReaderBuilder::new()
                .has_headers(false)
                .from_reader(line.as_bytes());
            r.records()
                .next()
                .and_then(Result::ok)
                .map_or(0, |rec| rec.len())
        };
        for line in [
            "",
            "\n",
            "0,0.02,ok,,1\n",
            "3,a,b\r\n",
            "7,,,\n",
            "1,\"a,b\",c\n",
        ] {
            assert_eq!(field_count(line), csv_count(line), "{line:?}");
        }
        assert_eq!(field("0,0.02,ok,,1\n", 2).as_deref(), Some("ok"));
        assert_eq!(field("0,0.02,ok,,1\n", 3).as_deref(), Some(""));
        assert_eq!(field("0,0.02,ok,,1\n", 4).as_deref(), Some("1"));
        assert_eq!(field("0,0.02\n", 5), None);
        assert_eq!(field("1,\"a,b\",c\n", 2).as_deref(), Some("c"));
    }
}
