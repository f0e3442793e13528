//! The headless renderer: wgpu draws each picture into an offscreen target
//! (4x MSAA where supported, resolved to sRGB) and reads it back through a
//! ring of staging buffers, so frame k+1 is drawn while frame k is copied.
//!
//! - [`gpu`]: instance, adapter choice, the adapter summary;
//! - [`camera`]: NED-correct orthographic views, fit and follow;
//! - [`content`]: what a frame of a scenario shows, and its stage dressed
//!   (legends, ground, catenaries, reference paths), from the world;
//! - [`scene`]: the picture as CPU geometry (testable without a GPU);
//! - [`still`]: the layout of the stroboscopic still, from plain data;
//! - [`text`]: the embedded font's glyph atlas;
//! - [`vector`]: the same scene as SVG, projected and depth-sorted on
//!   the CPU, text as text (the vector still);
//! - [`format`]: numbers as the pictures print them;
//! - [`wrap`]: text cut and broken to a width, bounded;
//! - [`names`]: the choices' names (`FromStr` / `Display`);
//! - [`frame`]: render targets and read-back;
//! - [`renderer`]: the pipelines and the per-frame draw;
//! - `pipelines`: vertex streams, layouts, pipeline creation, atlas upload.

pub mod camera;
pub mod content;
pub mod format;
pub mod frame;
pub mod gpu;
mod msaa;
pub mod names;
mod pipelines;
pub mod renderer;
pub mod scene;
pub mod still;
pub mod text;
pub mod vector;
pub mod wrap;

pub use camera::{Bounds, Camera, CameraMode, View};
pub use frame::Frame;
pub use gpu::{AdapterSummary, Backend};
pub use msaa::{MSAA_COUNTS, UnsupportedMsaa, check_msaa};
pub use names::UnknownName;
pub use renderer::{Globals, RenderTimings, Renderer};
pub use scene::{
    Background, BodyTrace, CableMark, LoadMark, PoseMark, SceneContent, Stage, Trace, TracePoint,
};

/// The uniforms every pipeline reads, the WGSL twin of [`Globals`]:
/// written once, in front of each pipeline's source.
pub const GLOBALS_WGSL: &str = include_str!("../../../shaders/globals.wgsl");

/// Each pipeline's WGSL source as compiled: `shaders/globals.wgsl`
/// followed by the pipeline's file. (file name, text).
pub const SHADERS: [(&str, &str); 3] = [
    (
        "mesh.wgsl",
        concat!(
            include_str!("../../../shaders/globals.wgsl"),
            include_str!("../../../shaders/mesh.wgsl")
        ),
    ),
    (
        "line.wgsl",
        concat!(
            include_str!("../../../shaders/globals.wgsl"),
            include_str!("../../../shaders/line.wgsl")
        ),
    ),
    (
        "text.wgsl",
        concat!(
            include_str!("../../../shaders/globals.wgsl"),
            include_str!("../../../shaders/text.wgsl")
        ),
    ),
];

/// How to render. Each field's default is in [`RenderOptions::DEFAULT`],
/// the one place the command line's defaults come from too.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderOptions {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Where the camera looks from.
    pub view: View,
    /// Fixed (fit) or following camera.
    pub camera: CameraMode,
    /// Light or dark background.
    pub background: Background,
    /// Graphics API.
    pub backend: Backend,
    /// MSAA samples per pixel, 1 or 4 (used where the adapter supports
    /// it); `None`: 4 on a GPU, 1 on a CPU rasteriser, where 4x costs five
    /// times the fill time (52 ms against 10 ms a frame at 1280x720 on
    /// llvmpipe) while lines and text are anti-aliased by their own
    /// shaders either way.
    pub msaa: Option<u32>,
    /// How wide the picture is printed (`--print-width`): fonts and lines
    /// are given in points at that width. Default: one column, 8.5 cm.
    pub print_width: crate::print::PrintWidth,
    /// Draw each rotor's thrust as an arrow up its axis
    /// (`--thrust-arrows`). Default off.
    pub thrust_arrows: bool,
    /// How much title the pictures carry (`--title`): one short line by
    /// default; the scenario's description goes to the caption file.
    pub title: scene::Title,
}

impl RenderOptions {
    /// The defaults: 1280x720, iso view, fit camera, light background, any
    /// backend, MSAA by the adapter's kind.
    pub const DEFAULT: RenderOptions = RenderOptions {
        width: 1280,
        height: 720,
        view: View::Iso,
        camera: CameraMode::Fit,
        background: Background::Light,
        backend: Backend::Auto,
        msaa: None,
        print_width: crate::print::PrintWidth::COLUMN,
        thrust_arrows: false,
        title: scene::Title::Short,
    };
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter of the requested kind exists.
    #[error(
        "no graphics adapter found for backend {backend}; without a GPU install Mesa's CPU rasterisers: \
         `apt-get install mesa-vulkan-drivers libvulkan1` (Vulkan, lavapipe) or \
         `apt-get install libegl1 libgl1-mesa-dri` (GL, llvmpipe)"
    )]
    NoAdapter {
        /// What was asked for.
        backend: Backend,
    },
    /// The image is larger than the adapter's textures can be.
    #[error(
        "image size {width}x{height} exceeds the adapter's texture limit of {limit} pixels per side"
    )]
    SizeTooLarge {
        /// Requested width, pixels.
        width: u32,
        /// Requested height, pixels.
        height: u32,
        /// Largest edge the adapter accepts, pixels.
        limit: u32,
    },
    /// A zero-sized image was asked for.
    #[error("image size {width}x{height} is empty")]
    EmptySize {
        /// Requested width, pixels.
        width: u32,
        /// Requested height, pixels.
        height: u32,
    },
    /// `WGPU_BACKEND` names a backend wgpu does not know.
    #[error(
        "WGPU_BACKEND={value:?} names no graphics backend: expected a comma-separated list of \
         {accepted} (or leave WGPU_BACKEND unset)"
    )]
    BackendVariable {
        /// The variable's value (its first characters).
        value: String,
        /// The names wgpu accepts.
        accepted: String,
    },
    /// The device could not be opened.
    #[error("cannot open the graphics device: {0}")]
    Device(#[from] wgpu::RequestDeviceError),
    /// The embedded font could not be read (fontdue's reason).
    #[error("cannot load the embedded font: {0}")]
    Font(&'static str),
    /// Reading a frame back from the GPU failed.
    #[error("cannot read frame {frame} back from the GPU: {source}")]
    Readback {
        /// Frame index.
        frame: u64,
        /// What went wrong.
        #[source]
        source: ReadbackError,
    },
}

/// Why a picture did not come back from the GPU.
#[derive(Debug, thiserror::Error)]
pub enum ReadbackError {
    /// Waiting for the device failed.
    #[error("waiting for the device failed: {0}")]
    Poll(#[from] wgpu::PollError),
    /// The staging buffer could not be mapped.
    #[error("the staging buffer could not be mapped: {0}")]
    Map(#[from] wgpu::BufferAsyncError),
    /// The device dropped the mapping callback without calling it.
    #[error("the device dropped the mapping request")]
    Dropped(#[from] std::sync::mpsc::RecvError),
    /// The mapped range could not be read.
    #[error("the mapped range could not be read: {0}")]
    Range(#[from] wgpu::MapRangeError),
    /// A picture was submitted but none came back.
    #[error("no picture came back")]
    Missing,
}

impl RenderError {
    /// True for errors caused by the request (a size), not the machine.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            RenderError::SizeTooLarge { .. }
                | RenderError::EmptySize { .. }
                | RenderError::BackendVariable { .. }
        )
    }
}

use quadframe_base::{assets, palette, print};
use quadframe_formats::{replay, scenario};
use quadframe_sim as sim;
