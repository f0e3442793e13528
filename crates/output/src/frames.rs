//! The PNG sequence: `DIR/frame_000000.png`, ... encoded on a pool of
//! worker threads, and `DIR/manifest.json`.
//!
//! [`FrameWriter::create`] checks the folder, locks it against a second
//! run ([`FolderLock`]), marks it in progress (a manifest saying so
//! replaces the last run's), removes the last run's frames, and starts the
//! encoders; [`FrameWriter::finish`] writes the final manifest. A writer
//! dropped unfinished (a run's error path) marks the manifest failed.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::atomic::final_name_of_temporary;
use super::lock::FolderLock;
use super::manifest::{self, Manifest};
use super::png::{Channels, Speed, write_png};
use super::{OutputError, describe};

/// Frame file names: this prefix, the index in at least this many digits
/// (zero-padded), this suffix. The manifest's `frame_pattern` is made from
/// the same three ([`FRAME_PATTERN`]).
pub const FRAME_PREFIX: &str = "frame_";
/// Digits of a frame index, at least.
pub const FRAME_DIGITS: usize = 6;
/// Suffix of a frame file name.
pub const FRAME_SUFFIX: &str = ".png";

/// File name of frame `index`.
pub fn frame_name(index: u64) -> String {
    format!("{FRAME_PREFIX}{index:0FRAME_DIGITS$}{FRAME_SUFFIX}")
}

/// The frame names as a printf pattern, for the manifest (a test checks it
/// is made of the three constants above).
pub const FRAME_PATTERN: &str = "frame_%06d.png";

/// True for names this writer produces: `frame_` then six or more digits
/// then `.png`, and their temporary forms (`.frame_000003.png.RANDOM.partial`,
/// and `.frame_000003.png.partial` of earlier versions).
pub fn is_frame_name(name: &str) -> bool {
    let legacy = name
        .strip_prefix('.')
        .and_then(|n| n.strip_suffix(super::atomic::TEMPORARY_SUFFIX));
    [Some(name), final_name_of_temporary(name), legacy]
        .into_iter()
        .flatten()
        .any(|name| {
            name.strip_prefix(FRAME_PREFIX)
                .and_then(|n| n.strip_suffix(FRAME_SUFFIX))
                .is_some_and(|digits| {
                    digits.len() >= FRAME_DIGITS && digits.bytes().all(|b| b.is_ascii_digit())
                })
        })
}

/// Refuse, before any work, a frames folder that cannot be used: a path
/// that exists and is not a folder, one under a regular file, or a folder
/// holding a sub-folder (or anything but a regular file) named like a frame.
pub fn check_frames_dir(dir: &Path) -> Result<(), OutputError> {
    match std::fs::metadata(dir) {
        Ok(meta) if meta.is_dir() => {}
        Ok(meta) => {
            return Err(OutputError::NotAFolder {
                path: dir.to_path_buf(),
                found: describe(meta.file_type()),
            });
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return super::atomic::check_parents(dir, dir);
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotADirectory => {
            super::atomic::check_parents(dir, dir)?;
            return Err(OutputError::new(dir, e));
        }
        Err(e) => return Err(OutputError::new(dir, e)),
    }
    for entry in std::fs::read_dir(dir).map_err(|e| OutputError::new(dir, e))? {
        let entry = entry.map_err(|e| OutputError::new(dir, e))?;
        let is_frame = entry.file_name().to_str().is_some_and(is_frame_name);
        let kind = entry.file_type().map_err(|e| OutputError::new(dir, e))?;
        if is_frame && !kind.is_file() {
            return Err(OutputError::NamedLikeAFrame {
                path: entry.path(),
                found: describe(kind),
            });
        }
    }
    Ok(())
}

/// One frame to write: RGBA, rows top to bottom without padding.
struct Job {
    index: u64,
    width: u32,
    height: u32,
    rgba: Vec<u8>,
}

/// Writes frames on worker threads. Frames are queued on a bounded
/// channel (two per worker), so at most a few frames are ever held in
/// memory, however long the run.
pub struct FrameWriter {
    dir: PathBuf,
    scenario: String,
    sender: Option<SyncSender<Job>>,
    workers: Vec<JoinHandle<Result<WorkerTally, OutputError>>>,
    /// Set when a worker fails, so that the producer stops early.
    failed: Arc<AtomicBool>,
    queued: u64,
    blocked: Duration,
    finished: bool,
    /// Held until the writer is gone (declared last: dropped last).
    _lock: FolderLock,
}

/// What a finished writer did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WriteStats {
    /// Frames written.
    pub frames: u64,
    /// Bytes of PNG written, all frames together.
    pub bytes: u64,
    /// Time the workers spent encoding and writing, summed over workers.
    pub encode: Duration,
    /// Time the producer waited for a free place in the queue.
    pub blocked: Duration,
    /// Worker threads.
    pub workers: usize,
}

impl FrameWriter {
    /// Check `dir` ([`check_frames_dir`]), create it if missing, lock it
    /// for a run of `scenario` (a second run gets [`OutputError::Locked`]),
    /// mark it in progress, remove the frames of an earlier run (files
    /// matching the frame pattern only), and start `workers` encoder
    /// threads (at least one).
    pub fn create(dir: &Path, workers: usize, scenario: &str) -> Result<FrameWriter, OutputError> {
        check_frames_dir(dir)?;
        std::fs::create_dir_all(dir).map_err(|e| OutputError::new(dir, e))?;
        let lock = FolderLock::acquire(dir, scenario)?;
        manifest::write_in_progress(dir, scenario)?;
        for entry in std::fs::read_dir(dir).map_err(|e| OutputError::new(dir, e))? {
            let entry = entry.map_err(|e| OutputError::new(dir, e))?;
            let name = entry.file_name();
            let is_file = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
            if is_file && name.to_str().is_some_and(is_frame_name) {
                let path = entry.path();
                std::fs::remove_file(&path).map_err(|e| OutputError::remove(&path, e))?;
            }
        }
        let workers = workers.max(1);
        let (sender, receiver) = sync_channel::<Job>(2 * workers);
        let receiver = Arc::new(Mutex::new(receiver));
        let failed = Arc::new(AtomicBool::new(false));
        let handles = (0..workers)
            .map(|_| {
                let receiver = Arc::clone(&receiver);
                let failed = Arc::clone(&failed);
                let dir = dir.to_path_buf();
                std::thread::spawn(move || work(&dir, &receiver, &failed))
            })
            .collect();
        Ok(FrameWriter {
            dir: dir.to_path_buf(),
            scenario: scenario.to_string(),
            sender: Some(sender),
            workers: handles,
            failed,
            queued: 0,
            blocked: Duration::ZERO,
            finished: false,
            _lock: lock,
        })
    }

    /// The folder written to.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Queue frame `index` (`width * height * 4` bytes of RGBA, rows top
    /// to bottom); blocks while the queue is full. When a worker has
    /// failed, stops the others and returns that worker's error.
    pub fn write(
        &mut self,
        index: u64,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
    ) -> Result<(), OutputError> {
        let job = Job {
            index,
            width,
            height,
            rgba,
        };
        let started = Instant::now();
        let sent = self.sender.as_ref().map(|s| s.send(job));
        self.blocked += started.elapsed();
        match sent {
            Some(Ok(())) if !self.failed.load(Ordering::Acquire) => {
                self.queued += 1;
                Ok(())
            }
            _ => Err(self.join().err().unwrap_or_else(|| {
                OutputError::new(&self.dir, std::io::Error::other("frame writer stopped"))
            })),
        }
    }

    /// Wait for every queued frame to be written, then write the final
    /// manifest, `manifest` with its `frame_count` set to the frames
    /// written. Returns what the encoders did and the manifest's path.
    pub fn finish(mut self, mut manifest: Manifest) -> Result<(WriteStats, PathBuf), OutputError> {
        let stats = self.join()?;
        manifest.frame_count = stats.frames;
        let path = manifest::write(&self.dir, &manifest)?;
        self.finished = true;
        Ok((stats, path))
    }

    /// Close the queue and wait for the workers; the first error wins.
    fn join(&mut self) -> Result<WriteStats, OutputError> {
        drop(self.sender.take());
        let mut stats = WriteStats {
            blocked: self.blocked,
            workers: self.workers.len(),
            ..Default::default()
        };
        let mut first_error = None;
        for handle in self.workers.drain(..) {
            match handle.join() {
                Ok(Ok(tally)) => {
                    stats.frames += tally.frames;
                    stats.bytes += tally.bytes;
                    stats.encode += tally.busy;
                }
                Ok(Err(e)) => {
                    first_error.get_or_insert(e);
                }
                Err(_) => {
                    first_error.get_or_insert(OutputError::new(
                        &self.dir,
                        std::io::Error::other("a frame encoder thread panicked"),
                    ));
                }
            }
        }
        match first_error {
            Some(e) => Err(e),
            None => Ok(stats),
        }
    }
}

impl Drop for FrameWriter {
    /// Dropped unfinished (the run failed): let the encoders end, and say
    /// in the manifest that the frames are incomplete.
    fn drop(&mut self) {
        if !self.finished {
            let _ = self.join();
            let _ = manifest::write_failed(&self.dir, &self.scenario);
        }
    }
}

/// What one encoder thread did.
#[derive(Debug, Clone, Copy, Default)]
struct WorkerTally {
    frames: u64,
    bytes: u64,
    busy: Duration,
}

fn work(
    dir: &Path,
    receiver: &Mutex<Receiver<Job>>,
    failed: &AtomicBool,
) -> Result<WorkerTally, OutputError> {
    let mut tally = WorkerTally::default();
    loop {
        let next = match receiver.lock() {
            Ok(r) => r.recv(),
            Err(_) => return Ok(tally),
        };
        let Ok(job) = next else {
            return Ok(tally);
        };
        let started = Instant::now();
        let path = dir.join(frame_name(job.index));
        let written = write_png(
            &path,
            job.width,
            job.height,
            &job.rgba,
            Channels::Rgba,
            Speed::Fast,
        );
        match written {
            Ok(bytes) => tally.bytes += bytes,
            Err(e) => {
                failed.store(true, Ordering::Release);
                return Err(e);
            }
        }
        tally.busy += started.elapsed();
        tally.frames += 1;
    }
}

#[cfg(test)]
#[path = "frames_tests.rs"]
mod tests;
