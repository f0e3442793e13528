//! Golden images: frames of every built-in scenario at 320x180, compared
//! with `tests/golden/<scenario>_<frame>.png` to a tolerance.
//!
//! Tolerance. Interiors of shapes, the background and the text come out
//! the same on every rasteriser; only anti-aliased edges may differ, by a
//! step of partial coverage. Measured at 320x180: llvmpipe on GL against
//! lavapipe on Vulkan, identical; 4x against 1x MSAA (the largest change
//! of edge coverage another rasteriser could make), mean at most 0.18 and
//! at most 0.12% of pixels off by more than 48; one frame of spin later
//! (3 to 4 degrees of rotation), mean 0.65 and 0.68% of pixels off by
//! more than 48. So the bounds sit between the two, 2.5 times above the
//! edge noise and below a real change:
//! - mean per-channel RGB difference at most 0.45 (of 255);
//! - 99.7th percentile of the per-pixel largest channel difference at
//!   most 48, i.e. at most 0.3% of pixels off by more than 48.
//!
//! The test `tolerance_rejects_the_next_frame` keeps the second claim true.
//!
//! `QUADFRAME_BLESS=1 cargo test --release --test render golden::` rewrites the
//! goldens. On failure the actual image and an amplified difference are
//! written under the target folder, and their paths printed.

use crate::common;

use common::difference;

use std::path::{Path, PathBuf};

use quadframe::render::Frame;
use quadframe::scenario::Scenario;

const MEAN_MAX: f64 = 0.45;
const P997_MAX: u8 = 48;

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn failure_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden-failures")
}

fn save(path: &Path, frame: &Frame, rgba: &[u8]) {
    image::save_buffer(
        path,
        rgba,
        frame.width,
        frame.height,
        image::ExtendedColorType::Rgba8,
    )
    .unwrap();
}

#[test]
fn every_built_in_scenario_matches_its_golden_frames() {
    let mut renderer = common::renderer(&common::small());
    let bless = std::env::var("QUADFRAME_BLESS").as_deref() == Ok("1");
    let mut failures = Vec::new();
    for name in Scenario::built_in_names() {
        let scenario = Scenario::load(name).unwrap();
        let last = scenario.spec().sample_count() - 1;
        let indices = [0, last / 2, last];
        for (frame, _, _) in common::scenario_frames(&mut renderer, name, &indices) {
            let file = format!("{name}_{:06}.png", frame.index);
            let path = golden_dir().join(&file);
            if bless {
                save(&path, &frame, &frame.rgba);
                continue;
            }
            let golden = image::open(&path)
                .unwrap_or_else(|e| panic!("{}: {e}; bless with QUADFRAME_BLESS=1", path.display()))
                .to_rgba8();
            assert_eq!(
                (golden.width(), golden.height()),
                (frame.width, frame.height),
                "{file}"
            );
            let (mean, p99, diff) = difference(golden.as_raw(), &frame.rgba);
            eprintln!("{file}: mean {mean:.3}, p99.7 {p99}");
            if mean > MEAN_MAX || p99 > P997_MAX {
                std::fs::create_dir_all(failure_dir()).unwrap();
                let stem = file.trim_end_matches(".png");
                let actual = failure_dir().join(format!("{stem}-actual.png"));
                let difference = failure_dir().join(format!("{stem}-difference.png"));
                save(&actual, &frame, &frame.rgba);
                save(&difference, &frame, &diff);
                failures.push(format!(
                    "{file}: mean {mean:.3} (max {MEAN_MAX}), p99.7 {p99} (max {P997_MAX}); wrote {} and {}",
                    actual.display(),
                    difference.display()
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "golden mismatches:\n{}",
        failures.join("\n")
    );
}

#[test]
fn tolerance_rejects_the_next_frame() {
    let mut renderer = common::renderer(&common::small());
    let frames = common::scenario_frames(&mut renderer, "spin", &[120, 121]);
    let (mean, p99, _) = difference(&frames[0].0.rgba, &frames[1].0.rgba);
    eprintln!("spin 120 against 121: mean {mean:.3}, p99.7 {p99}");
    assert!(
        mean > MEAN_MAX || p99 > P997_MAX,
        "mean {mean:.3}, p99.7 {p99}"
    );
}
