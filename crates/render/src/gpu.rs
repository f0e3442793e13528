//! The device: instance, adapter choice and the adapter summary.

use super::RenderError;

/// Which graphics API to ask for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// Any: a GPU first, then a CPU rasteriser; `WGPU_BACKEND` narrows it.
    #[default]
    Auto,
    /// Vulkan only (lavapipe where no GPU exists).
    Vulkan,
    /// OpenGL ES / EGL only (llvmpipe where no GPU exists).
    Gl,
}

crate::names::named!(Backend, "backend", {
    Auto => "auto",
    Vulkan => "vulkan",
    Gl => "gl",
});

/// The environment variable that narrows [`Backend::Auto`], as wgpu reads it.
pub const BACKEND_VARIABLE: &str = "WGPU_BACKEND";
/// The names wgpu accepts in [`BACKEND_VARIABLE`], comma-separated.
pub const BACKEND_VARIABLE_NAMES: &[&str] = &[
    "vulkan", "vk", "dx12", "d3d12", "metal", "mtl", "opengl", "gles", "gl", "webgpu", "noop",
];

/// The backends `WGPU_BACKEND` asks for: `None` when it is unset or
/// blank, an error naming the variable when any of its names is unknown
/// (wgpu would skip it, and then find no adapter at all).
pub fn backends_from_env() -> Result<Option<wgpu::Backends>, RenderError> {
    let Some(value) = std::env::var_os(BACKEND_VARIABLE) else {
        return Ok(None);
    };
    let bad = |value: String| RenderError::BackendVariable {
        value: value.chars().take(80).collect(),
        accepted: BACKEND_VARIABLE_NAMES.join(", "),
    };
    let value = value
        .into_string()
        .map_err(|v| bad(v.to_string_lossy().into_owned()))?;
    if value.trim().is_empty() {
        return Ok(None);
    }
    let lower = value.to_lowercase();
    if lower
        .split(',')
        .any(|name| !BACKEND_VARIABLE_NAMES.contains(&name.trim()))
    {
        return Err(bad(value));
    }
    Ok(Some(wgpu::Backends::from_comma_list(&lower)))
}

/// What the manifest and the log say about the adapter.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct AdapterSummary {
    /// Adapter name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub name: String,
    /// Graphics API, e.g. "Gl" or "Vulkan".
    pub backend: String,
    /// Kind of device: DiscreteGpu, IntegratedGpu, Cpu, ...
    pub device_type: String,
    /// Driver name and version.
    pub driver: String,
}

impl std::fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}, {}, driver {})",
            self.name, self.backend, self.device_type, self.driver
        )
    }
}

/// An open device.
pub struct Gpu {
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What was chosen.
    pub summary: AdapterSummary,
    /// Largest texture edge the device accepts, pixels.
    pub max_texture_dimension: u32,
    /// MSAA sample count: 4 where the formats allow it, else 1.
    pub sample_count: u32,
}

/// Preference order: real GPUs first, CPU rasterisers last; among equals,
/// Vulkan before GL.
fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let api = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        _ => 1,
    };
    (kind, api)
}

fn best_adapter(backends: wgpu::Backends) -> Option<wgpu::Adapter> {
    let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
    descriptor.backends = backends;
    descriptor.backend_options = wgpu::BackendOptions::from_env_or_default();
    let instance = wgpu::Instance::new(descriptor);
    let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
    adapters.sort_by_key(|a| rank(&a.get_info()));
    adapters.into_iter().next()
}

/// Open the best adapter of `backend` (and of `WGPU_BACKEND` when `auto`).
/// `msaa` is the sample count asked for; `None` means 4 on a GPU and 1 on
/// a CPU rasteriser (see [`RenderOptions::msaa`](super::RenderOptions::msaa)).
pub fn open(
    backend: Backend,
    msaa: Option<u32>,
    color: wgpu::TextureFormat,
    depth: wgpu::TextureFormat,
) -> Result<Gpu, RenderError> {
    let backends = match backend {
        Backend::Auto => backends_from_env()?.unwrap_or(wgpu::Backends::all()),
        Backend::Vulkan => wgpu::Backends::VULKAN,
        Backend::Gl => wgpu::Backends::GL,
    };
    // GL is asked only when nothing else answers: probing EGL costs time
    // and prints warnings of its own where no display exists.
    let preferred = backends & !wgpu::Backends::GL;
    let adapter = [preferred, backends & wgpu::Backends::GL]
        .into_iter()
        .filter(|b| !b.is_empty())
        .find_map(best_adapter)
        .ok_or(RenderError::NoAdapter { backend })?;
    let info = adapter.get_info();
    let summary = AdapterSummary {
        name: info.name.clone(),
        backend: format!("{:?}", info.backend),
        device_type: format!("{:?}", info.device_type),
        driver: format!("{} {}", info.driver, info.driver_info)
            .trim()
            .to_string(),
    };
    let limits = adapter.limits();
    let wanted = msaa.unwrap_or(if info.device_type == wgpu::DeviceType::Cpu {
        1
    } else {
        4
    });
    let supported = |f| {
        adapter
            .get_texture_format_features(f)
            .flags
            .sample_count_supported(wanted)
    };
    let sample_count = if wanted > 1 && supported(color) && supported(depth) {
        wanted
    } else {
        1
    };
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("quadframe"),
        required_limits: limits.clone(),
        ..Default::default()
    }))?;
    Ok(Gpu {
        device,
        queue,
        summary,
        max_texture_dimension: limits.max_texture_dimension_2d,
        sample_count,
    })
}
