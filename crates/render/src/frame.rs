//! Render targets and read-back.

use std::sync::mpsc;

use super::{ReadbackError, RenderError};

/// Colour format of the resolved image: 8-bit RGBA, sRGB-encoded.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Depth format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Staging buffers in the read-back ring: frames in flight at once.
pub const RING_DEPTH: usize = 3;

/// A finished picture.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// Index of the picture, in submission order from 0.
    pub index: u64,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// RGBA, 8 bits per channel, sRGB, rows top to bottom without padding.
    pub rgba: Vec<u8>,
}

/// The textures a picture is drawn into.
pub struct Targets {
    /// Multisampled colour, or the resolve texture itself without MSAA.
    pub color: wgpu::TextureView,
    /// Single-sample texture that is copied out; `None` when `color` is it.
    pub resolve: Option<wgpu::TextureView>,
    /// The texture that is copied to the staging buffers.
    pub output: wgpu::Texture,
    /// Depth, same sample count as `color`.
    pub depth: wgpu::TextureView,
}

impl Targets {
    /// Create targets of `width` x `height` with `samples` per pixel.
    pub fn new(device: &wgpu::Device, width: u32, height: u32, samples: u32) -> Targets {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let output = texture(
            "output",
            COLOR_FORMAT,
            1,
            attachment | wgpu::TextureUsages::COPY_SRC,
        );
        let output_view = output.create_view(&Default::default());
        let (color, resolve) = if samples > 1 {
            let msaa = texture("msaa colour", COLOR_FORMAT, samples, attachment);
            (msaa.create_view(&Default::default()), Some(output_view))
        } else {
            (output_view, None)
        };
        let depth =
            texture("depth", DEPTH_FORMAT, samples, attachment).create_view(&Default::default());
        Targets {
            color,
            resolve,
            output,
            depth,
        }
    }
}

/// Bytes per row of the copy: 4 per pixel, padded to 256.
pub fn padded_row_bytes(width: u32) -> u32 {
    let row = width * 4;
    row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// A picture on its way back from the GPU.
struct InFlight {
    index: u64,
    submission: wgpu::SubmissionIndex,
    mapped: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

/// One staging buffer of the ring.
struct Slot {
    buffer: wgpu::Buffer,
    in_flight: Option<InFlight>,
}

/// A ring of staging buffers: a picture's copy is queued into the next
/// slot and collected only when that slot comes round again, so the CPU
/// never waits on the GPU once per frame.
pub struct Readback {
    slots: Vec<Slot>,
    next: usize,
    width: u32,
    height: u32,
}

impl Readback {
    /// A ring for `width` x `height` pictures.
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Readback {
        let size = u64::from(padded_row_bytes(width)) * u64::from(height);
        let slots = (0..RING_DEPTH)
            .map(|_| Slot {
                buffer: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("staging"),
                    size,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                }),
                in_flight: None,
            })
            .collect();
        Readback {
            slots,
            next: 0,
            width,
            height,
        }
    }

    /// If the next slot still holds a picture, wait for it and return it.
    pub fn take_next(&mut self, device: &wgpu::Device) -> Result<Option<Frame>, RenderError> {
        let slot = self.next;
        self.collect(device, slot)
    }

    /// Record the copy of `texture` into the next slot.
    pub fn copy(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) {
        let slot = &self.slots[self.next];
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &slot.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row_bytes(self.width)),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// After submitting the copy: map the slot and move to the next one.
    pub fn submitted(&mut self, index: u64, submission: wgpu::SubmissionIndex) {
        let slot = &mut self.slots[self.next];
        let (sender, mapped) = mpsc::channel();
        slot.buffer
            .map_async(wgpu::MapMode::Read, .., move |result| {
                let _ = sender.send(result);
            });
        slot.in_flight = Some(InFlight {
            index,
            submission,
            mapped,
        });
        self.next = (self.next + 1) % self.slots.len();
    }

    /// Every picture still in flight, oldest first.
    pub fn drain(&mut self, device: &wgpu::Device) -> Result<Vec<Frame>, RenderError> {
        let mut frames = Vec::new();
        for k in 0..self.slots.len() {
            let slot = (self.next + k) % self.slots.len();
            if let Some(frame) = self.collect(device, slot)? {
                frames.push(frame);
            }
        }
        Ok(frames)
    }

    fn collect(
        &mut self,
        device: &wgpu::Device,
        slot: usize,
    ) -> Result<Option<Frame>, RenderError> {
        let Some(flight) = self.slots[slot].in_flight.take() else {
            return Ok(None);
        };
        let frame = flight.index;
        let fail = |source: ReadbackError| RenderError::Readback { frame, source };
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(flight.submission.clone()),
                timeout: None,
            })
            .map_err(|e| fail(e.into()))?;
        flight
            .mapped
            .recv()
            .map_err(|e| fail(e.into()))?
            .map_err(|e| fail(e.into()))?;
        let buffer = &self.slots[slot].buffer;
        let row = (self.width * 4) as usize;
        let padded = padded_row_bytes(self.width) as usize;
        let mut rgba = Vec::with_capacity(row * self.height as usize);
        {
            let view = buffer.get_mapped_range(..).map_err(|e| fail(e.into()))?;
            for line in view.chunks_exact(padded) {
                rgba.extend_from_slice(&line[..row]);
            }
        }
        buffer.unmap();
        Ok(Some(Frame {
            index: flight.index,
            width: self.width,
            height: self.height,
            rgba,
        }))
    }
}
