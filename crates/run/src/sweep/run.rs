//! Running a sweep: the cases of this shard on a pool of threads (one
//! simulation per thread, nothing rendered unless asked), a row flushed to
//! the unfinished table as each case ends, the finished table written in
//! case order and renamed into place, the unfinished one removed.

use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, mpsc};
use std::time::{Duration, Instant};

use super::SweepError;
use super::case::{Base, CaseOutcome, Status, run_case};
use super::file::Sweep;
use super::table::{self, Unfinished};
use crate::output::lock::FolderLock;
use crate::output::{AtomicFile, OutputError};
use crate::progress::Progress;
use crate::still::{Poses, StillOptions};

/// Most threads of a pool.
pub const MAX_THREADS: usize = 1024;

/// Part `index` (from 1) of `count` equal parts of a sweep's cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K, from 1.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// The whole sweep: part 1 of 1.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// `K/N`, 1 <= K <= N <= [`super::MAX_CASES`].
    pub fn parse(text: &str) -> Result<Shard, String> {
        let expected = "expected K/N with whole numbers 1 <= K <= N (K from 1: a Slurm array given as --array=1-N)";
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| format!("{text:?}: {expected}"))?;
        match (k.trim().parse::<usize>(), n.trim().parse::<usize>()) {
            (Ok(k), Ok(n)) if k >= 1 && k <= n && n <= super::MAX_CASES => {
                Ok(Shard { index: k, count: n })
            }
            _ => Err(format!("{text:?}: {expected}")),
        }
    }

    /// The cases of this part of `total`: contiguous, the parts' sizes
    /// differing by at most one.
    pub fn range(&self, total: usize) -> Range<usize> {
        let at = |k: usize| (k as u128 * total as u128 / self.count as u128) as usize;
        at(self.index - 1)..at(self.index)
    }
}

/// Each case's own outputs, in `DIR/cases/case-NNNN/` with the case's
/// scenario (`scenario.toml`, to rerun it alone).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CaseOutputs {
    /// `trajectory.csv`, as `--csv` writes it.
    pub csv: bool,
    /// `still.png`, with these options (the path is the case's).
    pub still: Option<StillOptions>,
}

impl CaseOutputs {
    fn any(&self) -> bool {
        self.csv || self.still.is_some()
    }
}

/// How to run a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Folder of the table and the cases' outputs.
    pub out: PathBuf,
    /// Threads of the pool, 1 to [`MAX_THREADS`].
    pub threads: usize,
    /// The part of the cases to run.
    pub shard: Shard,
    /// Keep an unfinished table's rows and run only the rest.
    pub resume: bool,
    /// Each case's own outputs.
    pub outputs: CaseOutputs,
    /// Draw the result's figure, of this metric, this size.
    pub plot: Option<(String, crate::output::plots::PlotSize)>,
    /// Progress bar and notes on stderr.
    pub verbose: bool,
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepReport {
    /// The finished table.
    pub table: PathBuf,
    /// Cases of this part.
    pub cases: usize,
    /// Cases run now.
    pub ran: usize,
    /// Rows kept from an unfinished table.
    pub resumed: usize,
    /// Cases whose status is not `ok`.
    pub failed: usize,
    /// Time the cases took.
    pub wall: Duration,
    /// The figure's files.
    pub figure: Option<[PathBuf; 2]>,
}

/// Run `sweep` as `options` say.
pub fn run(sweep: &Sweep, options: &SweepOptions) -> Result<SweepReport, SweepError> {
    let base = Base::new(sweep)?;
    let out = &options.out;
    refuse_writing_inputs(sweep, options)?;
    // The figure needs a numeric field: say so now, not after every case.
    if options.plot.is_some() && !sweep.plan.varies_a_number() {
        return Err(SweepError::Flag {
            flag: "--plots",
            message: "the sweep varies no numeric field to draw against (every value is a string, a boolean or not finite); drop --plots or sweep a number".to_string(),
        });
    }
    std::fs::create_dir_all(out).map_err(|e| OutputError::new(out, e))?;
    // Two runs of one table in one folder would append to one unfinished
    // file and replace each other's table: the table's own
    // lock, held to the end, refuses the second, naming the first. Shards
    // have tables of their own, so share a folder.
    let _lock = FolderLock::acquire_named(
        out,
        &format!(".{}.lock", table::table_name(options.shard)),
        &format!(
            "sweep {} part {}/{}",
            sweep.name.escape_debug(),
            options.shard.index,
            options.shard.count
        ),
    )?;
    let range = options.shard.range(sweep.plan.count());
    let widths = table::param_widths(sweep);
    let head = format!(
        "{}\n{}\n",
        table::header(sweep, options.shard),
        table::columns(sweep, &widths)
    );
    let final_path = out.join(table::table_name(options.shard));
    let unfinished_path = out.join(table::unfinished_name(options.shard));
    let kept = if !options.resume {
        Vec::new()
    } else if unfinished_path.exists() {
        table::resumable(&unfinished_path, &head, &range)?
    } else {
        // Finished already: its rows stand (another sweep's table is
        // simply replaced).
        table::resumable(&final_path, &head, &range).unwrap_or_default()
    };
    let mut rows: Vec<Option<String>> = vec![None; range.len()];
    for (case, line) in kept {
        rows[case - range.start] = Some(line);
    }
    let resumed = rows.iter().flatten().count();
    let kept_rows: Vec<&String> = rows.iter().flatten().collect();
    let mut unfinished = Unfinished::create(&unfinished_path, &head, &kept_rows)?;
    let todo: Vec<usize> = range
        .clone()
        .filter(|i| rows[i - range.start].is_none())
        .collect();
    let status_column = 1 + widths.iter().map(|w| w.unwrap_or(1)).sum::<usize>();
    let mut failed = rows
        .iter()
        .flatten()
        .filter(|r| table::field(r, status_column).as_deref() != Some("ok"))
        .count();

    let progress = Progress::counting(todo.len() as u64, !options.verbose, "cases");
    let started = Instant::now();
    let next = AtomicUsize::new(0);
    let abort = AtomicBool::new(false);
    let stills = Mutex::new(());
    let threads = options.threads.clamp(1, MAX_THREADS).min(todo.len().max(1));
    let digits = sweep
        .plan
        .count()
        .saturating_sub(1)
        .to_string()
        .len()
        .max(4);
    let mut error = None;
    let mut ran = 0;
    std::thread::scope(|scope| {
        let (sender, receiver) = mpsc::channel::<Result<CaseOutcome, SweepError>>();
        for _ in 0..threads {
            let sender = sender.clone();
            let (next, abort, todo, base, stills) = (&next, &abort, &todo, &base, &stills);
            scope.spawn(move || {
                while !abort.load(Ordering::Relaxed) && !crate::stop::requested() {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&index) = todo.get(k) else { break };
                    let dir = out.join("cases").join(format!("case-{index:0digits$}"));
                    match one_case(sweep, base, index, &options.outputs, &dir, stills) {
                        Ok(None) => break, // stopped by a signal
                        Ok(Some(outcome)) => {
                            if sender.send(Ok(outcome)).is_err() {
                                break;
                            }
                        }
                        Err(e) => {
                            let _ = sender.send(Err(e));
                            break;
                        }
                    }
                }
            });
        }
        drop(sender);
        for message in receiver {
            let result = message.and_then(|outcome| {
                let line = table::row(&outcome, &widths);
                unfinished.push(&line)?;
                failed += usize::from(outcome.status != Status::Ok);
                rows[outcome.index - range.start] = Some(line);
                Ok(())
            });
            match result {
                Ok(()) => {
                    ran += 1;
                    progress.inc();
                }
                Err(e) => {
                    abort.store(true, Ordering::Relaxed);
                    error.get_or_insert(e);
                }
            }
        }
    });
    progress.finish();
    let wall = started.elapsed();
    if let Some(e) = error {
        return Err(e);
    }
    let done = rows.iter().flatten().count();
    if done < rows.len() {
        return Err(SweepError::Interrupted {
            done,
            total: rows.len(),
            unfinished: unfinished_path,
        });
    }
    drop(unfinished);
    write_table(&final_path, &head, &rows)?;
    std::fs::remove_file(&unfinished_path).map_err(|e| OutputError::Remove {
        path: unfinished_path,
        source: e,
    })?;
    let figure = match &options.plot {
        Some((metric, size)) => Some(super::plot::draw(sweep, &final_path, metric, out, *size)?),
        None => None,
    };
    Ok(SweepReport {
        table: final_path,
        cases: rows.len(),
        ran,
        resumed,
        failed,
        wall,
        figure,
    })
}

/// Refuse a sweep whose `--out` folder would write over the sweep file or
/// its base scenario (`sweep s/summary.csv --out s` would replace its own
/// sweep file with its table), as the single run refuses an output over
/// its scenario file.
fn refuse_writing_inputs(sweep: &Sweep, options: &SweepOptions) -> Result<(), SweepError> {
    let Ok(out) = std::fs::canonicalize(&options.out) else {
        return Ok(()); // no folder yet: nothing in it to overwrite
    };
    let table = table::table_name(options.shard);
    let mut written = vec![
        out.join(&table),
        out.join(table::unfinished_name(options.shard)),
    ];
    if let Some((metric, _)) = &options.plot {
        for ext in ["png", "svg"] {
            written.push(out.join(format!("sweep-{metric}.{ext}")));
        }
    }
    let cases = out.join("cases");
    for (what, input) in [
        ("sweep file", sweep.path.as_str()),
        ("base scenario", sweep.base.label.as_str()),
    ] {
        let Ok(input) = std::fs::canonicalize(input) else {
            continue; // a built-in: no file
        };
        let case_file = options.outputs.any() && input.starts_with(&cases);
        if written.contains(&input) || case_file {
            return Err(SweepError::Flag {
                flag: "--out",
                message: format!(
                    "the sweep would write over its own {what} {}: give --out another folder, or move the file",
                    input.display()
                ),
            });
        }
    }
    Ok(())
}

/// Case `index`: validated, run, its outputs written; `None` where a stop
/// signal ended it.
fn one_case(
    sweep: &Sweep,
    base: &Base,
    index: usize,
    outputs: &CaseOutputs,
    dir: &Path,
    stills: &Mutex<()>,
) -> Result<Option<CaseOutcome>, SweepError> {
    let (scenario, text) = match base.case(sweep, index) {
        Ok(pair) => pair,
        Err(refused) => return Ok(Some(*refused)),
    };
    let values = sweep
        .plan
        .case(index)
        .into_iter()
        .map(|w| w.value)
        .collect();
    if outputs.any() {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::new(dir, e))?;
        let path = dir.join("scenario.toml");
        let mut file = AtomicFile::create(&path)?;
        file.write_all(text.as_bytes())
            .map_err(|e| OutputError::new(&path, e))?;
        file.commit()?;
    }
    let csv = outputs.csv.then(|| dir.join("trajectory.csv"));
    // The still's poses ride the case's own run.
    let mut poses = outputs
        .still
        .as_ref()
        .map(|still| Poses::new(&scenario, still.count));
    let outcome = run_case(index, values, &scenario, csv.as_deref(), &mut [&mut poses])?;
    if let (Some(still), Some(poses), Some(o)) = (&outputs.still, poses, &outcome)
        && o.status == Status::Ok
    {
        let options = StillOptions {
            path: dir.join("still.png"),
            verbose: false,
            ..still.clone()
        };
        let _one_at_a_time = stills.lock().unwrap_or_else(|p| p.into_inner());
        let written = poses
            .layout(&options)
            .and_then(|laid_out| crate::still::write_still(&scenario, &options, laid_out));
        match written {
            Ok(_) => {}
            Err(crate::error::Error::Interrupted { .. }) => return Ok(None),
            Err(e) => return Err(SweepError::Figure(Box::new(e))),
        }
    }
    Ok(outcome)
}

/// The finished table: the head, then every row in case order.
fn write_table(path: &Path, head: &str, rows: &[Option<String>]) -> Result<(), SweepError> {
    let mut file = AtomicFile::create(path)?;
    let mut write = |text: &str| {
        file.write_all(text.as_bytes())
            .map_err(|e| OutputError::new(path, e))
    };
    write(head)?;
    for row in rows.iter().flatten() {
        write(row)?;
    }
    file.commit()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_split_the_cases_into_contiguous_near_equal_parts() {
        for total in 0..40 {
            for count in 1..9 {
                let mut next = 0;
                for index in 1..=count {
                    let r = Shard { index, count }.range(total);
                    assert_eq!(r.start, next);
                    assert!(r.len() == total / count || r.len() == total / count + 1);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
        assert_eq!(
            Shard::parse("3/16"),
            Ok(Shard {
                index: 3,
                count: 16
            })
        );
        for bad in ["0/4", "5/4", "4", "a/b", "1/0", "-1/4"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
