//! Helpers shared by the tests: the binary runner (always in a folder the
//! test owns, never the checkout), the renderer and pixel probes.
#![allow(dead_code)]

pub mod media;

use std::path::Path;
use std::process::{Command, Output, Stdio};

use nalgebra::Vector3;
use quadframe::pipeline::frame_stage;
use quadframe::render::content::{frame_content, push_world, world_traces};
use quadframe::render::scene::{self, SceneGeometry};
use quadframe::render::text::GlyphAtlas;
use quadframe::render::{Frame, RenderError, RenderOptions, Renderer, SceneContent, Stage, Trace};
use quadframe::scenario::Scenario;
use quadframe::sim::WorldSimulation;
use quadframe::sim::world::Vehicle;

/// A renderer for `options`. A machine with no graphics adapter fails the
/// test, with what to install: a test that needs the renderer never
/// passes without running it.
pub fn renderer(options: &RenderOptions) -> Renderer {
    match Renderer::new(options) {
        Ok(r) => r,
        Err(e @ RenderError::NoAdapter { .. }) => panic!(
            "this test renders and no graphics adapter was found ({e}); without a GPU, \
             install Mesa's CPU rasterisers: apt-get install mesa-vulkan-drivers libvulkan1"
        ),
        Err(e) => panic!("cannot create the renderer: {e}"),
    }
}

/// Fails the test (saying what to install) where no graphics adapter exists:
/// for tests that render through the binary.
pub fn require_adapter() {
    renderer(&small());
}

/// The small size the tests render at.
pub fn small() -> RenderOptions {
    RenderOptions {
        width: 320,
        height: 180,
        // QUADFRAME_TEST_MSAA=4 renders the tests with 4x MSAA even on a
        // CPU rasteriser, to see how far edges move against the goldens.
        msaa: std::env::var("QUADFRAME_TEST_MSAA")
            .ok()
            .and_then(|v| v.parse().ok()),
        ..RenderOptions::default()
    }
}

/// The size the world tests render at, large enough for the names of
/// several drones: 640x360, the rest as [`small`].
pub fn wide() -> RenderOptions {
    RenderOptions {
        width: 640,
        height: 360,
        ..small()
    }
}

/// The `hover` vehicle, once per (name, start, velocity), flying 1 s at
/// 30 frames per second.
pub fn hover_drones(bodies: &[(&str, Vector3<f64>, Vector3<f64>)]) -> Scenario {
    let mut scenario = Scenario::load("hover").unwrap();
    (scenario.world.timing.duration, scenario.world.timing.fps) = (1.0, 30);
    let run = scenario.spec();
    scenario.world.vehicles = bodies
        .iter()
        .map(|&(name, position, velocity)| {
            let mut vehicle = Vehicle::new(name, &run);
            vehicle.initial.position = position;
            vehicle.initial.velocity = velocity;
            vehicle
        })
        .collect();
    scenario
}

/// The stage and the content of frame `at` (a fraction of the run) of a
/// built-in, as the binary lays them out.
pub fn built_in_frame(name: &str, at: f64, options: &RenderOptions) -> (Stage, SceneContent) {
    let scenario = Scenario::load(name).unwrap();
    let stage = frame_stage(&scenario, options);
    let last = scenario.spec().sample_count().saturating_sub(1);
    let wanted = (at * last as f64).round() as u64;
    let mut traces = world_traces(&scenario.world, Trace::DEFAULT_CAPACITY);
    for sample in scenario.simulation() {
        let sample = sample.unwrap();
        push_world(&mut traces, &sample);
        if sample.index == wanted {
            return (stage, frame_content(&scenario, &sample, &traces));
        }
    }
    panic!("{name}: no sample {wanted}");
}

/// The geometry the renderer builds for `content` on `stage`, with every
/// text of the scene in the glyph atlas (no GPU).
pub fn scene_geometry(stage: &Stage, content: &SceneContent) -> SceneGeometry {
    let mut atlas = GlyphAtlas::new(stage.font_size()).unwrap();
    for l in scene::scene_texts(stage, content) {
        atlas.ensure(l).unwrap();
    }
    scene::build(stage, content, &atlas)
}

/// The still of built-in `name` at the default size and pose count, laid
/// out as the binary lays it out (nothing written).
pub fn default_still(name: &str) -> quadframe::still::Still {
    let scenario = Scenario::load(name).unwrap();
    let options = quadframe::still::StillOptions {
        path: "unused.png".into(),
        render: RenderOptions {
            width: quadframe::still::DEFAULT_SIZE.0,
            height: quadframe::still::DEFAULT_SIZE.1,
            ..RenderOptions::default()
        },
        count: quadframe::still::DEFAULT_COUNT,
        verbose: false,
    };
    quadframe::still::layout(&scenario, &options).unwrap()
}

/// Render one picture and wait for it.
pub fn render_one(renderer: &mut Renderer, stage: &Stage, content: &SceneContent) -> Frame {
    let mut frames: Vec<Frame> = renderer
        .render(stage, content)
        .unwrap()
        .into_iter()
        .collect();
    frames.extend(renderer.finish().unwrap());
    frames.pop().expect("one frame back")
}

/// Frames `indices` (ascending) of a built-in scenario as the pipeline
/// draws them, with the stage and the content of each.
pub fn scenario_frames(
    renderer: &mut Renderer,
    name: &str,
    indices: &[u64],
) -> Vec<(Frame, Stage, SceneContent)> {
    let scenario = Scenario::load(name).unwrap();
    let (bounds, tension) = quadframe::pipeline::world_extent(&scenario);
    let mut stage = Stage::new(bounds, &scenario.spec().params, renderer.options());
    // A world's legend, tension scale and drone size (a single drone's
    // stage is left as it is).
    quadframe::render::content::dress_stage(&mut stage, &scenario, tension);
    let mut traces =
        quadframe::render::content::world_traces(&scenario.world, Trace::DEFAULT_CAPACITY);
    let mut out = Vec::new();
    for sample in WorldSimulation::new(&scenario.world) {
        let sample = sample.unwrap();
        quadframe::render::content::push_world(&mut traces, &sample);
        if indices.contains(&sample.index) {
            let content = frame_content(&scenario, &sample, &traces);
            let mut frame = render_one(renderer, &stage, &content);
            // Number it by sample, not by the renderer's submission count.
            frame.index = sample.index;
            out.push((frame, stage.clone(), content));
        }
    }
    assert_eq!(
        out.len(),
        indices.len(),
        "{name}: frames {indices:?} not all in the run"
    );
    out
}

/// RGBA of pixel (x, y).
pub fn pixel(frame: &Frame, x: i64, y: i64) -> Option<[u8; 4]> {
    if x < 0 || y < 0 || x >= i64::from(frame.width) || y >= i64::from(frame.height) {
        return None;
    }
    let i = 4 * (y as usize * frame.width as usize + x as usize);
    frame.rgba.get(i..i + 4).map(|p| [p[0], p[1], p[2], p[3]])
}

/// Within 40 of `want` (sRGB) in every channel.
pub fn near(p: [u8; 4], want: [u8; 3]) -> bool {
    (0..3).all(|c| p[c].abs_diff(want[c]) <= 40)
}

/// True when the point (x, y), pixels, lies on `frame`.
pub fn inside(frame: &Frame, (x, y): (f64, f64)) -> bool {
    (0.0..f64::from(frame.width)).contains(&x) && (0.0..f64::from(frame.height)).contains(&y)
}

/// The golden tolerance's measures of two RGBA images of one size: the
/// mean per-channel RGB difference, the 99.7th percentile of the per-pixel
/// largest channel difference, and an image of that largest difference
/// (amplified four times).
pub fn difference(a: &[u8], b: &[u8]) -> (f64, u8, Vec<u8>) {
    let mut histogram = [0u64; 256];
    let mut image = Vec::with_capacity(a.len());
    let mut sum = 0u64;
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        let d: [u8; 3] = std::array::from_fn(|c| pa[c].abs_diff(pb[c]));
        sum += d.iter().map(|&v| u64::from(v)).sum::<u64>();
        let largest = d.into_iter().max().unwrap_or(0);
        histogram[largest as usize] += 1;
        let v = largest.saturating_mul(4);
        image.extend_from_slice(&[v, v, v, 255]);
    }
    let pixels: u64 = histogram.iter().sum();
    let mut seen = 0;
    let mut percentile = 255;
    for (v, n) in histogram.iter().enumerate() {
        seen += n;
        if seen as f64 >= 0.997 * pixels as f64 {
            percentile = v as u8;
            break;
        }
    }
    (sum as f64 / (3 * pixels.max(1)) as f64, percentile, image)
}

/// True when some pixel within `radius` of (x, y) satisfies `test`.
pub fn any_near(
    frame: &Frame,
    x: f64,
    y: f64,
    radius: i64,
    test: impl Fn([u8; 4]) -> bool,
) -> bool {
    let (cx, cy) = (x.floor() as i64, y.floor() as i64);
    (-radius..=radius).any(|dy| {
        (-radius..=radius).any(|dx| {
            dx * dx + dy * dy <= radius * radius
                && pixel(frame, cx + dx, cy + dy).is_some_and(&test)
        })
    })
}

/// Write `frame` under `target/tmp/render-images/` for a person to look at; returns the path.
pub fn save_for_inspection(name: &str, frame: &Frame) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render-images");
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(format!("{name}.png"));
    let _ = image::save_buffer(
        &path,
        &frame.rgba,
        frame.width,
        frame.height,
        image::ExtendedColorType::Rgba8,
    );
    path
}

/// The quadframe binary, to be given a `current_dir`.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_quadframe"))
}

/// Run quadframe with `args` in `dir` (a temporary folder of the test's)
/// and wait for it.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run quadframe")
}

/// Run quadframe with `args` in a fresh temporary folder (paths given
/// are absolute, so nothing lands in the checkout) and wait for it.
pub fn run_in_temp(args: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    run_in(dir.path(), args)
}

/// The exit code of a run in `dir` and what it printed on stderr.
pub fn run_code(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let out = run_in(dir, args);
    (out.status.code(), stderr(&out))
}

/// Fails the test, with the run's stderr, unless the run exited 0.
pub fn assert_success(out: &Output) {
    assert_eq!(out.status.code(), Some(0), "{}", stderr(out));
}

/// Run in `dir`, expecting success; the message on stderr.
pub fn run_ok(dir: &Path, args: &[&str]) -> String {
    let out = run_in(dir, args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    err
}

/// Run in `dir`, expecting bad input (exit 2); the message on stderr.
pub fn run_refused(dir: &Path, args: &[&str]) -> String {
    let out = run_in(dir, args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    err
}

/// Send `signal` (`-INT`, `-TERM`, ...) to `child` with kill(1).
pub fn send_signal(child: &std::process::Child, signal: &str) {
    let status = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(status.success(), "kill {signal} failed");
}

/// What a run printed on stderr.
pub fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Make a FIFO at `path` (inside the test's temporary folder).
pub fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(status.success(), "mkfifo {}", path.display());
}

/// The value of attribute `name` in the SVG tag text `tag`.
pub fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// The frame files (`frame_*`) in a folder, sorted.
pub fn frame_files(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|n| n.starts_with("frame_"))
        .collect()
}

/// The names in a folder, sorted.
pub fn names(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

/// A 1 MB tmpfs mounted on a fresh folder, unmounted on drop; `None` (after
/// saying why) where mounting is not allowed.
pub struct SmallDisk {
    /// The mounted folder.
    pub dir: tempfile::TempDir,
}

impl SmallDisk {
    pub fn mount() -> Option<SmallDisk> {
        let dir = tempfile::tempdir().unwrap();
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=1m", "tmpfs"])
            .arg(dir.path())
            .stderr(Stdio::null())
            .status();
        if !status.is_ok_and(|s| s.success()) {
            eprintln!("SKIPPED: cannot mount a small tmpfs here (needs root)");
            return None;
        }
        Some(SmallDisk { dir })
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

/// Write `body` as `bad.toml` in a fresh temporary folder, run it with
/// `--scenario bad.toml` and `args`, expect exit 2 with every needle in the
/// message and nothing written; the message.
pub fn refused_scenario(body: &str, args: &[&str], needles: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.toml"), body).unwrap();
    let mut all = vec!["--scenario", "bad.toml"];
    all.extend_from_slice(args);
    let out = run_in(dir.path(), &all);
    let err = stderr(&out);
    let shown: String = body.chars().take(300).collect();
    assert_eq!(out.status.code(), Some(2), "{shown}\n{err}");
    for needle in needles {
        assert!(err.contains(needle), "expected `{needle}` in: {err}");
    }
    assert_eq!(names(dir.path()), ["bad.toml"], "nothing written");
    err
}

/// The scenario file `good.toml` holding `body`, read through the library
/// as the binary reads it and simulated to its end; fails where it is
/// refused or a sample fails.
pub fn accepted(body: &str) -> Scenario {
    let scenario = Scenario::parse("good.toml", body, "good")
        .unwrap_or_else(|e| panic!("{:#}", anyhow::Error::new(e)));
    for sample in scenario.simulation() {
        sample.unwrap_or_else(|e| panic!("{:#}", anyhow::Error::new(e)));
    }
    scenario
}

/// What the binary prints after `error: ` for the scenario file `bad.toml`
/// holding `body`: the error chain of the library call it makes to read
/// the file, without a process. Fails where `body` is accepted or a
/// needle is missing; the message. The exit code and the nothing written
/// of a refused file are checked by spawning ([`refused_scenario`]).
pub fn refused_parse(body: &str, needles: &[&str]) -> String {
    let err = match Scenario::parse("bad.toml", body, "bad") {
        Ok(_) => panic!("accepted: {}", body.chars().take(300).collect::<String>()),
        Err(e) => format!("{:#}", anyhow::Error::new(e)),
    };
    for needle in needles {
        assert!(err.contains(needle), "expected `{needle}` in: {err}");
    }
    err
}

/// Wait for `child` at most `limit`; kill it and fail past that.
pub fn wait_within(mut child: std::process::Child, limit: std::time::Duration) -> Output {
    let started = std::time::Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!("still running after {limit:?}: {}", stderr(&out));
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}
