//! The video writers through the library, on synthetic frames: what they
//! write decodes, with the right frame count, size and duration.

use crate::common;

use common::media::have_ffmpeg;

use std::path::Path;
use std::process::Command;

use quadframe::output::video::{self, GIF_MAX_FPS, VideoError, VideoWriter};

/// A frame with a square whose position encodes `k`.
fn frame(width: u32, height: u32, k: u32) -> Vec<u8> {
    let mut rgba = vec![255u8; (width * height * 4) as usize];
    for y in 10..30 {
        for x in 0..20 {
            let x = (x + 3 * k) % width;
            let i = ((y * width + x) * 4) as usize;
            rgba[i..i + 3].copy_from_slice(&[200, 30, 30]);
        }
    }
    rgba
}

fn write(path: &Path, width: u32, height: u32, fps: f64, frames: u32) -> Result<(), VideoError> {
    let mut writer = VideoWriter::create(path, width, height, fps)?;
    for k in 0..frames {
        writer.write_frame(f64::from(k) / fps, &frame(width, height, k))?;
    }
    writer.finish()?;
    Ok(())
}

#[test]
fn gif_keeps_size_count_and_duration() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.gif");
    // 30 fps: every frame kept, delays alternate 3 and 4 centiseconds.
    write(&path, 64, 48, 30.0, 30).unwrap();
    let file = std::fs::File::open(&path).unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(file).unwrap();
    assert_eq!((decoder.width(), decoder.height()), (64, 48));
    let mut delays = Vec::new();
    while let Some(f) = decoder.read_next_frame().unwrap() {
        delays.push(f.delay);
        // The red square survives quantisation.
        assert!(f.buffer.chunks_exact(4).any(|p| p[0] > 150 && p[1] < 80));
    }
    assert_eq!(delays.len(), 30);
    let total: u32 = delays.iter().map(|&d| u32::from(d)).sum();
    assert!((99..=101).contains(&total), "1 s of frames, got {total} cs");
    // Nothing left beside it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn gif_drops_frames_above_its_rate() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fast.gif");
    write(&path, 32, 32, 100.0, 100).unwrap();
    let decoder = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&path).unwrap(),
    ))
    .unwrap();
    use image::AnimationDecoder;
    let frames = decoder.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len() as f64, GIF_MAX_FPS);
}

#[test]
fn unknown_extension_is_bad_input() {
    let err = video::check(Path::new("out.avi"), 64, 64).unwrap_err();
    assert!(err.is_bad_input());
    assert!(err.to_string().contains(".mp4, .webm or .gif"));
}

fn ffprobe(path: &Path, entries: &str) -> String {
    let out = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
        .args(["-show_entries", entries, "-of", "default=nw=1:nk=1"])
        .arg(path)
        .output()
        .expect("ffprobe runs");
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

#[test]
fn mp4_has_frames_size_and_rate() {
    if !have_ffmpeg() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.mp4");
    write(&path, 64, 48, 25.0, 50).unwrap();
    let info = ffprobe(
        &path,
        "stream=width,height,pix_fmt,codec_name,nb_read_frames,r_frame_rate",
    );
    let fields: Vec<&str> = info.lines().collect();
    assert_eq!(
        fields,
        ["h264", "64", "48", "yuv420p", "25/1", "50"],
        "{info}"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn odd_size_mp4_is_refused_before_any_work() {
    if !have_ffmpeg() {
        return;
    }
    let err = video::check(Path::new("a.mp4"), 65, 48).unwrap_err();
    assert!(err.is_bad_input() && err.to_string().contains("even"));
}

#[test]
fn dropped_writer_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["a.gif", "a.mp4"] {
        if name.ends_with("mp4") && !have_ffmpeg() {
            continue;
        }
        let path = dir.path().join(name);
        let mut writer = VideoWriter::create(&path, 32, 32, 10.0).unwrap();
        writer.write_frame(0.0, &frame(32, 32, 0)).unwrap();
        drop(writer);
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn two_videos_written_at_once_to_one_path_end_as_one_complete_file() {
    // Symptom: concurrent writers of one file corrupted it. Cause: the
    // temporary name (`.NAME.partial`) was the same for every writer.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("same.gif");
    let mut a = VideoWriter::create(&path, 32, 32, 10.0).unwrap();
    let mut b = VideoWriter::create(&path, 32, 32, 10.0).unwrap();
    for k in 0..10 {
        a.write_frame(f64::from(k) / 10.0, &frame(32, 32, k))
            .unwrap();
        if k < 4 {
            b.write_frame(f64::from(k) / 10.0, &frame(32, 32, k))
                .unwrap();
        }
    }
    b.finish().unwrap();
    a.finish().unwrap();
    let decoder = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&path).unwrap(),
    ))
    .unwrap();
    use image::AnimationDecoder;
    let frames = decoder.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 10, "the last writer's file, whole");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn a_video_symlink_stays_a_link_and_its_target_gets_the_video() {
    // Symptom: an output that was a symbolic link was replaced by a file.
    // Cause: the finished file was renamed over the link itself.
    let dir = tempfile::tempdir().unwrap();
    let link = dir.path().join("link.gif");
    std::os::unix::fs::symlink("real.gif", &link).unwrap();
    write(&link, 32, 32, 10.0, 3).unwrap();
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    assert!(image::open(dir.path().join("real.gif")).is_ok());
    if !have_ffmpeg() {
        return;
    }
    let link = dir.path().join("link.mp4");
    std::os::unix::fs::symlink("real.mp4", &link).unwrap();
    write(&link, 64, 48, 25.0, 5).unwrap();
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    assert_eq!(
        ffprobe(&dir.path().join("real.mp4"), "stream=nb_read_frames"),
        "5"
    );
    // Nothing but the two links and their targets.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 4);
}

#[test]
fn a_video_path_that_is_an_existing_folder_is_refused_before_the_run() {
    // Symptom: `--video dirx.mp4` with a folder `dirx.mp4/` failed only
    // after the whole render, exit 1. Cause: the path was not checked first.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("dirx.gif")).unwrap();
    let out = common::bin()
        .args(["--scenario", "spin", "--duration", "0.2", "--size", "64x36"])
        .args(["--csv", "c.csv", "--video", "dirx.gif"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("dirx.gif is an existing folder"), "{err}");
    assert!(!dir.path().join("c.csv").exists(), "no work done: {err}");
}
