//! `sweep-merge`: the shards' tables joined into the table one run of the
//! whole sweep writes, byte for byte; refused where a table is another
//! sweep's (its header differs: name, hash of the sweep file and base
//! scenario, quadframe version, case count, number of parts), where a part
//! is missing or given twice, or where a part's rows are not its cases.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::SweepError;
use super::run::Shard;
use super::table::{Header, row_case};
use crate::output::{AtomicFile, OutputError};

/// Largest table read, bytes (a million rows of a few hundred bytes).
const MAX_TABLE_BYTES: u64 = 4 << 30;
/// Most tables merged at once.
const MAX_TABLES: usize = 100_000;

/// What a merge did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergeReport {
    /// The table written.
    pub table: PathBuf,
    /// Parts joined.
    pub parts: usize,
    /// Rows written.
    pub cases: usize,
}

struct Part {
    path: PathBuf,
    header: Header,
    columns: String,
    rows: Vec<String>,
}

fn refuse(path: &Path, message: String) -> SweepError {
    SweepError::Table {
        path: path.to_path_buf(),
        message,
    }
}

/// The shard tables named by `inputs`: a file is one, a folder gives every
/// `summary-shard-K-of-N.csv` in it.
fn tables(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, SweepError> {
    let mut found = Vec::new();
    for input in inputs {
        if !input.exists() {
            // A missing input is bad input (exit 2), not a failed write.
            return Err(SweepError::Table {
                path: input.clone(),
                message: "cannot read: no such file or folder".to_string(),
            });
        }
        if !input.is_dir() {
            found.push(input.clone());
            continue;
        }
        let entries = std::fs::read_dir(input).map_err(|e| OutputError::new(input, e))?;
        let before = found.len();
        for entry in entries {
            let entry = entry.map_err(|e| OutputError::new(input, e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with("summary-shard-")
                && name.ends_with(".csv")
                && !name.ends_with(".unfinished.csv")
            {
                found.push(entry.path());
            }
            if found.len() > MAX_TABLES {
                return Err(refuse(input, format!("more than {MAX_TABLES} tables")));
            }
        }
        if found.len() == before {
            let unfinished = std::fs::read_dir(input)
                .into_iter()
                .flatten()
                .flatten()
                .any(|e| e.file_name().to_string_lossy().ends_with(".unfinished.csv"));
            let hint = if unfinished {
                " (only unfinished ones: finish them with `quadframe sweep ... --shard K/N --resume`)"
            } else {
                ""
            };
            return Err(refuse(
                input,
                format!("holds no shard table summary-shard-K-of-N.csv{hint}"),
            ));
        }
    }
    found.sort();
    Ok(found)
}

fn read_part(path: &Path) -> Result<Part, SweepError> {
    let size = std::fs::metadata(path)
        .map_err(|e| OutputError::new(path, e))?
        .len();
    if size > MAX_TABLE_BYTES {
        return Err(refuse(
            path,
            format!(
                "is more than the {} GiB a table may be",
                MAX_TABLE_BYTES >> 30
            ),
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| OutputError::new(path, e))?;
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or_default().trim_end_matches('\n');
    let header = Header::parse(first).ok_or_else(|| {
        refuse(path, "is not a quadframe sweep table: its first line is not `# quadframe sweep name=... part=K/N`".to_string())
    })?;
    let columns = lines.next().unwrap_or_default().to_string();
    let rows: Vec<String> = lines.map(str::to_string).collect();
    if rows.last().is_some_and(|r| !r.ends_with('\n')) {
        return Err(refuse(
            path,
            "ends in a cut-off row: it was not written by a finished sweep".to_string(),
        ));
    }
    Ok(Part {
        path: path.to_path_buf(),
        header,
        columns,
        rows,
    })
}

/// Join the shard tables named by `inputs` (files, or folders of them)
/// into `out/summary.csv`.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<MergeReport, SweepError> {
    let paths = tables(inputs)?;
    let parts: Vec<Part> = paths
        .iter()
        .map(|p| read_part(p))
        .collect::<Result<_, _>>()?;
    let Some(first) = parts.first() else {
        return Err(refuse(out, "no tables to merge".to_string()));
    };
    let n = first.header.part.1;
    for p in &parts {
        if p.header.sweep != first.header.sweep
            || p.header.part.1 != n
            || p.columns != first.columns
        {
            return Err(refuse(
                &p.path,
                format!(
                    "is not a shard of the same sweep as {}: its header reads `{} part={}/{}`, that one `{} part={}/{}` \
                 (the sweep file, its base scenario or the quadframe version differ, or the sweep was split another way)",
                    first.path.display(),
                    p.header.sweep,
                    p.header.part.0,
                    p.header.part.1,
                    first.header.sweep,
                    first.header.part.0,
                    n
                ),
            ));
        }
    }
    let mut by_part: Vec<Option<&Part>> = vec![None; n];
    for p in &parts {
        let k = p.header.part.0;
        if k == 0 || k > n {
            return Err(refuse(
                &p.path,
                format!("names part {k} of {n}, which does not exist"),
            ));
        }
        if let Some(other) = by_part[k - 1] {
            return Err(refuse(
                &p.path,
                format!(
                    "is shard {k} of {n} again: {} is that shard too; give each shard once",
                    other.path.display()
                ),
            ));
        }
        by_part[k - 1] = Some(p);
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| by_part[k - 1].is_none())
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(refuse(
            out,
            format!(
                "shard{} {} of {n} missing: merge needs every shard's summary-shard-K-of-{n}.csv",
                if missing.len() > 1 { "s" } else { "" },
                missing.join(", ")
            ),
        ));
    }
    let total = first.header.cases;
    let mut text = format!(
        "# quadframe sweep {} part=1/1\n{}",
        first.header.sweep, first.columns
    );
    let mut count = 0;
    for (k, part) in by_part.iter().flatten().enumerate() {
        let range = Shard {
            index: k + 1,
            count: n,
        }
        .range(total);
        let cases: Vec<Option<usize>> = part.rows.iter().map(|r| row_case(r)).collect();
        if !cases.iter().copied().eq(range.clone().map(Some)) {
            return Err(refuse(
                &part.path,
                format!(
                    "has {} rows, not the rows of cases {} to {} of shard {} of {n} in order: it is not a finished shard table",
                    part.rows.len(),
                    range.start,
                    range.end.saturating_sub(1),
                    k + 1
                ),
            ));
        }
        for row in &part.rows {
            text.push_str(row);
        }
        count += part.rows.len();
    }
    std::fs::create_dir_all(out).map_err(|e| OutputError::new(out, e))?;
    let path = out.join("summary.csv");
    let mut file = AtomicFile::create(&path)?;
    file.write_all(text.as_bytes())
        .map_err(|e| OutputError::new(&path, e))?;
    file.commit()?;
    Ok(MergeReport {
        table: path,
        parts: n,
        cases: count,
    })
}
