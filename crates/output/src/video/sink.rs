//! The video stage of a run: a thread that feeds frames, in order, to a
//! [`VideoWriter`], behind a bounded channel, so that encoding overlaps
//! drawing and at most [`VIDEO_QUEUE`] frames wait in memory.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

use super::{VideoError, VideoWriter};

/// Frames in flight to the video thread (each `4 * width * height` bytes).
pub const VIDEO_QUEUE: usize = 4;

/// A [`VideoWriter`] on its own thread. Dropped unfinished (a run's error
/// path), it still waits for the writer, so that the video is finished
/// (or removed) before the process exits, not cut off.
pub struct VideoSink {
    path: PathBuf,
    sender: Option<SyncSender<(f64, Vec<u8>)>>,
    thread: Option<JoinHandle<Result<Option<PathBuf>, VideoError>>>,
}

impl VideoSink {
    /// Start a video of `width` x `height` at `fps` into `path`.
    pub fn start(path: &Path, width: u32, height: u32, fps: f64) -> Result<VideoSink, VideoError> {
        let mut writer = VideoWriter::create(path, width, height, fps)?;
        let (sender, receiver) = sync_channel::<(f64, Vec<u8>)>(VIDEO_QUEUE);
        let thread = std::thread::spawn(move || {
            let mut frames = 0_u64;
            for (time, rgba) in receiver {
                writer.write_frame(time, &rgba)?;
                frames += 1;
            }
            // A video of no frame (a stop before the first) is no video:
            // dropped unfinished, it leaves the old file as it was.
            if frames == 0 {
                return Ok(None);
            }
            writer.finish().map(Some)
        });
        Ok(VideoSink {
            path: path.to_path_buf(),
            sender: Some(sender),
            thread: Some(thread),
        })
    }

    /// Queue the frame shown at `time`, s (`width * height * 4` bytes of
    /// RGBA); when the thread has stopped, its error.
    pub fn send(&mut self, time: f64, rgba: Vec<u8>) -> Result<(), VideoError> {
        let sent = self.sender.as_ref().map(|s| s.send((time, rgba)));
        match sent {
            Some(Ok(())) => Ok(()),
            // The writer failed (ffmpeg died, the disk filled): say why.
            _ => Err(self
                .join()
                .err()
                .unwrap_or_else(|| VideoError::Stopped(self.path.clone()))),
        }
    }

    /// Close the input and wait for the writer to end.
    fn join(&mut self) -> Result<Option<PathBuf>, VideoError> {
        drop(self.sender.take());
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(panic)) => std::panic::resume_unwind(panic),
            None => Ok(Some(self.path.clone())),
        }
    }

    /// Close the input and wait for the file to be finished; its path, or
    /// `None` where no frame came (the file, if any, left as it was).
    pub fn finish(mut self) -> Result<Option<PathBuf>, VideoError> {
        self.join()
    }

    /// The path the video goes to.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for VideoSink {
    fn drop(&mut self) {
        let _ = self.join();
    }
}
