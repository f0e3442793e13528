//! The headless renderer: wgpu draws each picture into an offscreen target
//! (4x MSAA where supported, resolved to sRGB) and reads it back through a
//! ring of staging buffers, so frame k+1 is drawn while frame k is copied.
//!
//! - [`gpu`]: instance, adapter choice, the adapter summary;
//! - [`camera`]: NED-correct orthographic views, fit and follow;
//! - [`scene`]: the picture as CPU geometry (testable without a GPU);
//! - [`text`]: the embedded font's glyph atlas;
//! - [`frame`]: render targets and read-back;
//! - [`renderer`]: the pipelines and the per-frame draw.

pub mod camera;
pub mod frame;
pub mod gpu;
pub mod renderer;
pub mod scene;
pub mod text;

pub use camera::{Bounds, Camera, CameraMode, View};
pub use frame::Frame;
pub use gpu::{AdapterSummary, Backend};
pub use renderer::{RenderTimings, Renderer};
pub use scene::{Background, PoseMark, SceneContent, Stage, Trace, TracePoint};

/// The WGSL sources, one per pipeline: (file name, text).
pub const SHADERS: [(&str, &str); 3] = [
    ("mesh.wgsl", include_str!("../../shaders/mesh.wgsl")),
    ("line.wgsl", include_str!("../../shaders/line.wgsl")),
    ("text.wgsl", include_str!("../../shaders/text.wgsl")),
];

/// How to render.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderOptions {
    /// Image width, pixels. Default 1280.
    pub width: u32,
    /// Image height, pixels. Default 720.
    pub height: u32,
    /// Where the camera looks from. Default iso.
    pub view: View,
    /// Fixed (fit) or following camera. Default fit.
    pub camera: CameraMode,
    /// Light or dark background. Default light.
    pub background: Background,
    /// Graphics API. Default auto.
    pub backend: Backend,
    /// MSAA samples per pixel, 1 or 4 (used where the adapter supports
    /// it). Default `None`: 4 on a GPU, 1 on a CPU rasteriser, where 4x
    /// costs five times the fill time (52 ms against 10 ms a frame at
    /// 1280x720 on llvmpipe) while lines and text are anti-aliased by
    /// their own shaders either way.
    pub msaa: Option<u32>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 1280,
            height: 720,
            view: View::Iso,
            camera: CameraMode::Fit,
            background: Background::Light,
            backend: Backend::Auto,
            msaa: None,
        }
    }
}

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter of the requested kind exists.
    #[error(
        "no graphics adapter found for backend {backend:?}; without a GPU install Mesa's CPU rasterisers: \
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
    /// The device could not be opened.
    #[error("cannot open the graphics device: {0}")]
    Device(String),
    /// The embedded font could not be read.
    #[error("cannot load the embedded font: {0}")]
    Font(String),
    /// Reading a frame back from the GPU failed.
    #[error("cannot read frame {frame} back from the GPU: {message}")]
    Readback {
        /// Frame index.
        frame: u64,
        /// What went wrong.
        message: String,
    },
}

impl RenderError {
    /// True for errors caused by the request (a size), not the machine.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            RenderError::SizeTooLarge { .. } | RenderError::EmptySize { .. }
        )
    }
}
