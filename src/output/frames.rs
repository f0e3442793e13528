//! The PNG sequence: `DIR/frame_000000.png`, ... encoded on a pool of
//! worker threads, and `DIR/manifest.json` at the end.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use super::{AtomicFile, OutputError};
use crate::render::Frame;

/// File name of frame `index`.
pub fn frame_name(index: u64) -> String {
    format!("frame_{index:06}.png")
}

/// True for names this writer produces: `frame_` then six or more digits
/// then `.png`, and their temporary `.frame_NNNNNN.png.partial` forms.
pub fn is_frame_name(name: &str) -> bool {
    let name = name
        .strip_prefix('.')
        .and_then(|n| n.strip_suffix(".partial"))
        .unwrap_or(name);
    name.strip_prefix("frame_")
        .and_then(|n| n.strip_suffix(".png"))
        .is_some_and(|digits| digits.len() >= 6 && digits.bytes().all(|b| b.is_ascii_digit()))
}

/// Encode one frame as PNG into `path`, under a temporary name renamed
/// into place. Fast deflate with the Up filter: measured on spin at
/// 1280x720, Up encodes in 9 ms a frame against 12-14 ms for Sub, Paeth
/// or adaptive, at about the same size (300 kB); no filter is slower and
/// ten times larger, since fast deflate relies on the filter's zero runs.
/// Returns the bytes written.
pub fn write_png(path: &Path, frame: &Frame) -> Result<u64, OutputError> {
    let mut file = AtomicFile::create(path)?;
    PngEncoder::new_with_quality(&mut file, CompressionType::Fast, FilterType::Up)
        .write_image(
            &frame.rgba,
            frame.width,
            frame.height,
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| OutputError::new(path, std::io::Error::other(e)))?;
    let bytes = file.bytes_written();
    file.commit()?;
    Ok(bytes)
}

/// Writes frames on worker threads. Frames are queued on a bounded
/// channel (two per worker), so at most a few frames are ever held in
/// memory, however long the run.
pub struct FrameWriter {
    dir: PathBuf,
    sender: Option<SyncSender<Frame>>,
    workers: Vec<JoinHandle<Result<WorkerTally, OutputError>>>,
    /// Set when a worker fails, so that the producer stops early.
    failed: Arc<Mutex<bool>>,
    queued: u64,
    blocked: Duration,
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
    /// Create `dir` if missing, remove the frames of an earlier run from
    /// it (files matching the frame pattern only), and start `workers`
    /// encoder threads (at least one).
    pub fn create(dir: &Path, workers: usize) -> Result<FrameWriter, OutputError> {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::new(dir, e))?;
        for entry in std::fs::read_dir(dir).map_err(|e| OutputError::new(dir, e))? {
            let entry = entry.map_err(|e| OutputError::new(dir, e))?;
            let name = entry.file_name();
            let is_file = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
            if is_file && name.to_str().is_some_and(is_frame_name) {
                let path = entry.path();
                std::fs::remove_file(&path).map_err(|e| OutputError::new(&path, e))?;
            }
        }
        let workers = workers.max(1);
        let (sender, receiver) = sync_channel::<Frame>(2 * workers);
        let receiver = Arc::new(Mutex::new(receiver));
        let failed = Arc::new(Mutex::new(false));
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
            sender: Some(sender),
            workers: handles,
            failed,
            queued: 0,
            blocked: Duration::ZERO,
        })
    }

    /// The folder written to.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Queue a frame; blocks while the queue is full. When a worker has
    /// failed, stops the others and returns that worker's error.
    pub fn write(&mut self, frame: Frame) -> Result<(), OutputError> {
        let started = Instant::now();
        let sent = self.sender.as_ref().map(|s| s.send(frame));
        self.blocked += started.elapsed();
        let failed = self.failed.lock().map(|f| *f).unwrap_or(true);
        match sent {
            Some(Ok(())) if !failed => {
                self.queued += 1;
                Ok(())
            }
            _ => Err(self.join().err().unwrap_or_else(|| {
                OutputError::new(&self.dir, std::io::Error::other("frame writer stopped"))
            })),
        }
    }

    /// Wait for every queued frame to be written.
    pub fn finish(mut self) -> Result<WriteStats, OutputError> {
        self.join()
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

/// What one encoder thread did.
#[derive(Debug, Clone, Copy, Default)]
struct WorkerTally {
    frames: u64,
    bytes: u64,
    busy: Duration,
}

fn work(
    dir: &Path,
    receiver: &Mutex<Receiver<Frame>>,
    failed: &Mutex<bool>,
) -> Result<WorkerTally, OutputError> {
    let mut tally = WorkerTally::default();
    loop {
        let next = match receiver.lock() {
            Ok(r) => r.recv(),
            Err(_) => return Ok(tally),
        };
        let Ok(frame) = next else {
            return Ok(tally);
        };
        let started = Instant::now();
        let path = dir.join(frame_name(frame.index));
        match write_png(&path, &frame) {
            Ok(bytes) => tally.bytes += bytes,
            Err(e) => {
                if let Ok(mut f) = failed.lock() {
                    *f = true;
                }
                return Err(e);
            }
        }
        tally.busy += started.elapsed();
        tally.frames += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_pattern() {
        assert!(is_frame_name("frame_000000.png"));
        assert!(is_frame_name("frame_1234567.png"));
        assert!(is_frame_name(".frame_000003.png.partial"));
        assert!(!is_frame_name("frame_12.png"));
        assert!(!is_frame_name("frame_00000a.png"));
        assert!(!is_frame_name("notes.txt"));
        assert!(!is_frame_name("myframe_000000.png"));
        assert!(!is_frame_name("manifest.json"));
    }

    #[test]
    fn writes_frames_and_clears_old_ones_only() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("frame_000099.png"), b"old").unwrap();
        std::fs::write(dir.path().join("keep.txt"), b"mine").unwrap();
        let mut writer = FrameWriter::create(dir.path(), 2).unwrap();
        for index in 0..3 {
            let rgba = vec![index as u8; 4 * 8 * 4];
            writer
                .write(Frame {
                    index,
                    width: 8,
                    height: 4,
                    rgba,
                })
                .unwrap();
        }
        assert_eq!(writer.finish().unwrap().frames, 3);
        let mut names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "frame_000000.png",
                "frame_000001.png",
                "frame_000002.png",
                "keep.txt"
            ]
        );
        let img = image::open(dir.path().join("frame_000002.png")).unwrap();
        assert_eq!((img.width(), img.height()), (8, 4));
    }
}
