//! MP4 and WebM: an `ffmpeg` child process fed raw RGBA frames on its
//! stdin, writing a temporary file that is renamed into place when ffmpeg
//! has finished it. Dropped unfinished, ffmpeg is stopped and its partial
//! file removed.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

use tempfile::TempPath;

use super::{VideoError, VideoKind};
use crate::OutputError;
use crate::atomic::{Target, temporary_beside};

/// The `ffmpeg` executable on PATH, if any.
pub fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("ffmpeg"))
        .find(|candidate| is_executable(candidate))
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path)
        .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        .unwrap_or(false)
}

/// The codec flags of each container.
fn codec(kind: VideoKind) -> (&'static str, &'static [&'static str]) {
    match kind {
        VideoKind::Mp4 => (
            "mp4",
            &[
                "-c:v",
                "libx264",
                "-preset",
                "veryfast",
                "-crf",
                "20",
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
            ],
        ),
        _ => (
            "webm",
            &[
                "-c:v",
                "libvpx-vp9",
                "-b:v",
                "0",
                "-crf",
                "32",
                "-deadline",
                "realtime",
                "-cpu-used",
                "8",
                "-row-mt",
                "1",
                "-pix_fmt",
                "yuv420p",
            ],
        ),
    }
}

/// A video being encoded by ffmpeg.
pub(super) struct FfmpegWriter {
    path: PathBuf,
    child: Child,
    stdin: Option<ChildStdin>,
    stderr: Option<JoinHandle<String>>,
    /// Where ffmpeg writes, and the regular file it then replaces; `None`
    /// for an output written in place (a FIFO, standard output).
    temporary: Option<(TempPath, PathBuf)>,
}

impl FfmpegWriter {
    pub(super) fn spawn(
        path: &Path,
        kind: VideoKind,
        width: u32,
        height: u32,
        fps: f64,
    ) -> Result<Self, VideoError> {
        use std::os::unix::process::CommandExt;

        let ffmpeg = find_ffmpeg().ok_or_else(|| VideoError::FfmpegMissing(path.to_path_buf()))?;
        let (output, stdout, temporary) = match Target::of(path)? {
            Target::Replace(target) => {
                if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty()) {
                    std::fs::create_dir_all(parent).map_err(|e| OutputError::new(parent, e))?;
                }
                let temp = temporary_beside(&target)
                    .map_err(|e| OutputError::new(path, e))?
                    .into_temp_path();
                (temp.to_path_buf(), Stdio::null(), Some((temp, target)))
            }
            Target::InPlace(target) => (target, Stdio::null(), None),
            Target::Stdout => (PathBuf::from("pipe:1"), Stdio::inherit(), None),
        };
        let (format, codec) = codec(kind);
        let size = format!("{width}x{height}");
        let rate = format!("{fps}");
        let mut child = Command::new(ffmpeg)
            .args(["-hide_banner", "-loglevel", "error", "-nostats", "-y"])
            .args([
                "-f", "rawvideo", "-pix_fmt", "rgba", "-s", &size, "-r", &rate, "-i", "-",
            ])
            .args(codec)
            .args(["-r", &rate, "-f", format])
            .arg(&output)
            .stdin(Stdio::piped())
            .stdout(stdout)
            .stderr(Stdio::piped())
            // Its own process group: a Ctrl-C at the terminal reaches
            // quadframe only, which then closes ffmpeg's input so that it
            // finishes the file.
            .process_group(0)
            .spawn()
            .map_err(|source| VideoError::Spawn {
                path: path.to_path_buf(),
                source,
            })?;
        let stdin = child.stdin.take();
        let stderr = child.stderr.take().map(|mut pipe| {
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = pipe.read_to_string(&mut text);
                text
            })
        });
        Ok(FfmpegWriter {
            path: path.to_path_buf(),
            child,
            stdin,
            stderr,
            temporary,
        })
    }

    pub(super) fn write_frame(&mut self, rgba: &[u8]) -> Result<(), VideoError> {
        let Some(pipe) = self.stdin.as_mut() else {
            return Err(self.failure());
        };
        if pipe.write_all(rgba).is_err() {
            // ffmpeg went away: its own words say why.
            return Err(self.failure());
        }
        Ok(())
    }

    /// Why ffmpeg stopped: its exit status and what it printed.
    fn failure(&mut self) -> VideoError {
        drop(self.stdin.take());
        let status = match self.child.wait() {
            Ok(status) => status,
            Err(e) => return OutputError::new(&self.path, e).into(),
        };
        let stderr = self
            .stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        VideoError::Ffmpeg {
            path: self.path.clone(),
            status,
            stderr: stderr.trim().to_string(),
        }
    }

    /// Close ffmpeg's input, wait for it to finish the file, sync it and
    /// rename it into place.
    pub(super) fn finish(mut self) -> Result<(), VideoError> {
        drop(self.stdin.take());
        let status = self
            .child
            .wait()
            .map_err(|e| OutputError::new(&self.path, e))?;
        if !status.success() {
            return Err(self.failure());
        }
        if let Some((temp, target)) = self.temporary.take() {
            let err = |e| OutputError::new(&self.path, e);
            std::fs::File::open(&temp)
                .and_then(|f| f.sync_all())
                .map_err(err)?;
            temp.persist(&target).map_err(|e| err(e.error))?;
        }
        Ok(())
    }
}

impl Drop for FfmpegWriter {
    fn drop(&mut self) {
        // Unfinished or finished, ffmpeg is not left running; the TempPath,
        // if still here, removes the partial file.
        if self.stdin.take().is_some() {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}
