//! Reading back what the video writers wrote: ffmpeg's presence, GIF
//! delays, ffprobe's frame count, size and duration.

use std::path::Path;
use std::process::Command;

/// True where ffmpeg is installed; prints why a test skips otherwise (and
/// fails under CI, which installs it).
pub fn have_ffmpeg() -> bool {
    let found = quadframe::output::video::find_ffmpeg().is_some();
    if !found {
        eprintln!("SKIPPED: ffmpeg is not installed (apt-get install ffmpeg)");
        assert!(std::env::var_os("CI").is_none(), "CI installs ffmpeg");
    }
    found
}

/// GIF frames with their delays, centiseconds.
pub fn gif_delays(path: &Path) -> (u16, u16, Vec<u16>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (w, h) = (decoder.width(), decoder.height());
    let mut delays = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        delays.push(frame.delay);
    }
    (w, h, delays)
}

/// Decoded frame count, size and duration (s) of a video, by ffprobe.
pub fn probe(path: &Path) -> (u64, u32, u32, f64) {
    let out = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
        .args([
            "-show_entries",
            "stream=nb_read_frames,width,height:format=duration",
        ])
        .args(["-of", "default=nw=1"])
        .arg(path)
        .output()
        .expect("ffprobe runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let field = |key: &str| -> String {
        text.lines()
            .find_map(|l| l.strip_prefix(&format!("{key}=")))
            .unwrap_or_else(|| panic!("ffprobe gave no {key}: {text}"))
            .to_string()
    };
    (
        field("nb_read_frames").parse().unwrap(),
        field("width").parse().unwrap(),
        field("height").parse().unwrap(),
        field("duration").parse().unwrap(),
    )
}
