//! What a run that draws will write, said before it starts when that is a
//! great deal, and refused when it cannot fit on the disk.

use std::path::Path;

use crate::error::Error;

/// Frames beyond which the run says what it is about to write.
pub const LARGE_FRAME_COUNT: u64 = 100_000;
/// Estimated bytes beyond which the run says what it is about to write.
pub const LARGE_BYTES: u64 = 10 << 30;

/// PNG bytes per pixel a frame takes at least, a lower bound measured on
/// the built-ins (0.34 for a hovering drone at 1280x720, 0.44 for a
/// tumble, 1.4 at 160x90 where the text dominates): used to refuse a run
/// that cannot fit, so it must not overstate.
const PNG_BYTES_PER_PIXEL_AT_LEAST: f64 = 0.25;
/// PNG bytes per pixel of a typical frame, for the estimate printed.
const PNG_BYTES_PER_PIXEL_TYPICAL: f64 = 0.45;

/// What the frames of a run will take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Frames to be drawn.
    pub frames: u64,
    /// Typical PNG bytes of them all.
    pub bytes_typical: f64,
    /// Fewest PNG bytes they can take.
    pub bytes_at_least: f64,
}

impl Plan {
    /// The plan of `frames` frames of `width` x `height` pixels.
    pub fn new(frames: u64, width: u32, height: u32) -> Plan {
        let pixels = frames as f64 * f64::from(width) * f64::from(height);
        Plan {
            frames,
            bytes_typical: pixels * PNG_BYTES_PER_PIXEL_TYPICAL,
            bytes_at_least: pixels * PNG_BYTES_PER_PIXEL_AT_LEAST,
        }
    }

    /// True when the run is worth a word before it starts.
    pub fn is_large(&self) -> bool {
        self.frames > LARGE_FRAME_COUNT || self.bytes_typical > LARGE_BYTES as f64
    }

    /// Before the run: refuse frames into `frames` that cannot fit, and,
    /// when `verbose`, say what a very large run will write.
    pub fn check_before_start(&self, frames: Option<&Path>, verbose: bool) -> Result<(), Error> {
        if let Some(dir) = frames {
            self.check_space(dir)?;
        }
        if verbose && self.is_large() {
            crate::note!(
                "this run draws {} frames{}; Ctrl-C stops it with every file complete",
                self.frames,
                match frames {
                    Some(dir) => format!(
                        ", about {} of PNG into {}",
                        human_bytes(self.bytes_typical),
                        dir.display()
                    ),
                    None => String::new(),
                }
            );
        }
        Ok(())
    }

    /// Refuse frames into `dir` that cannot fit in its file system's free
    /// space (where it can be read).
    pub fn check_space(&self, dir: &Path) -> Result<(), Error> {
        let Some(available) = available_bytes(dir) else {
            return Ok(());
        };
        if self.bytes_at_least > available as f64 {
            return Err(Error::WontFit {
                path: dir.to_path_buf(),
                frames: self.frames,
                needed: self.bytes_at_least as u64,
                available,
            });
        }
        Ok(())
    }
}

/// Free bytes for an unprivileged writer on the file system that holds
/// `path`, or its nearest existing ancestor.
pub(super) fn available_bytes(path: &Path) -> Option<u64> {
    let absolute = std::path::absolute(path).ok()?;
    let existing = absolute.ancestors().find(|p| p.exists())?;
    let stats = rustix::fs::statvfs(existing).ok()?;
    Some(stats.f_bavail.saturating_mul(stats.f_frsize))
}

use crate::output::human_bytes;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_day_at_ten_thousand_frames_per_second_is_large_and_will_not_fit() {
        let plan = Plan::new(864_000_001, 160, 90);
        assert!(plan.is_large());
        let dir = tempfile::tempdir().unwrap();
        let e = plan.check_space(dir.path()).unwrap_err().to_string();
        assert!(e.contains("864000001 frames"), "{e}");
    }

    #[test]
    fn a_short_run_is_not_large_and_fits() {
        let plan = Plan::new(241, 1280, 720);
        assert!(!plan.is_large());
        let dir = tempfile::tempdir().unwrap();
        plan.check_space(&dir.path().join("not/yet/made")).unwrap();
    }

    #[test]
    fn bytes_read_at_a_glance() {
        assert_eq!(human_bytes(512.0), "512 B");
        assert_eq!(human_bytes(1536.0), "1.5 kB");
        assert_eq!(human_bytes(3.0 * 1024.0 * 1024.0 * 1024.0), "3.0 GB");
    }
}
