//! A run's duration against its output rate.

use super::Num;

/// How far a duration may be from a whole number of output intervals,
/// relative: roundoff of `duration * fps` (0.1 s at 60 fps is
/// 6.000000000000001 intervals), far below any interval a user means.
pub const WHOLE_FRAMES_TOLERANCE: f64 = 1e-9;

/// A duration that is a whole number of output intervals `1 / fps`: the
/// run's samples are at `k / fps`, and it ends at the last one, so a
/// duration between two would end short of what was asked (0.24 s at
/// 4 fps would end at 0 s). Refused with the nearest durations that are.
pub fn whole_frames(duration: f64, fps: u32) -> Result<(), String> {
    let fps = f64::from(fps);
    let intervals = duration * fps;
    let below = (intervals * (1.0 + 1e-12)).floor();
    if intervals - below <= WHOLE_FRAMES_TOLERANCE * intervals.max(1.0) {
        return Ok(());
    }
    let mut nearest = Vec::new();
    if below >= 1.0 {
        nearest.push(format!("{} s", Num(below / fps)));
    }
    nearest.push(format!("{} s", Num((below + 1.0) / fps)));
    Err(format!(
        "`duration`: {} s is {} output intervals of 1/{} s, not a whole number: the run's samples are at k / fps and it would end at {} s; give {} (or an fps that divides the duration)",
        Num(duration),
        Num(intervals),
        Num(fps),
        Num(below / fps),
        nearest.join(" or ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_duration_between_two_frames_is_refused_with_the_two_either_side() {
        assert!(whole_frames(2.0, 60).is_ok());
        assert!(whole_frames(0.1, 60).is_ok()); // 6.000000000000001 intervals
        assert!(whole_frames(2.25, 60).is_ok());
        let e = whole_frames(0.24, 4).unwrap_err();
        assert!(e.contains("end at 0 s; give 0.25 s"), "{e}");
        let e = whole_frames(0.6, 4).unwrap_err();
        assert!(e.contains("give 0.5 s or 0.75 s"), "{e}");
    }
}
