//! The renderer: its pipelines (built from [`super::pipelines`]) and the
//! per-frame draw, one sequence of uploads and passes.

use std::time::{Duration, Instant};

use super::frame::{COLOR_FORMAT, DEPTH_FORMAT, Frame, Readback, Targets};
use super::gpu::{self, AdapterSummary, Gpu};
use super::pipelines::{
    PipelineSpec, Stream, line_layout, mesh_layout, pipeline, text_layout, upload_atlas,
};
use super::scene::{self, SceneContent, Stage, srgb_to_linear};
use super::text::GlyphAtlas;
use super::{RenderError, RenderOptions, SHADERS};

/// Direction towards the light, world frame (NED), unit length: the
/// mesh shader's Lambert term, `shade = 0.6 + 0.4 |n . light|`
/// (`shaders/mesh.wgsl`, which [`crate::vector`] repeats).
pub fn light() -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(0.3, 0.5, -1.0).normalize()
}

/// Uniforms shared by every pipeline: the Rust twin of
/// `shaders/globals.wgsl` (tests/render/shaders.rs checks their sizes agree).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Globals {
    /// World (NED, metres) to clip space, column-major.
    pub view_proj: [[f32; 4]; 4],
    /// Target size in pixels (x, y), then unused.
    pub viewport: [f32; 4],
    /// Direction towards the light, world frame, unit length; then unused.
    pub light: [f32; 4],
}

/// Where the renderer's time went, summed over the frames so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RenderTimings {
    /// Building the scene geometry on the CPU.
    pub build: Duration,
    /// Uploading, encoding and submitting the draw.
    pub submit: Duration,
    /// Waiting for pictures and copying them out of the staging buffers.
    pub readback: Duration,
    /// Pictures submitted.
    pub frames: u64,
}

/// Draws scenes into RGBA frames, headless.
pub struct Renderer {
    gpu: Gpu,
    options: RenderOptions,
    atlas: GlyphAtlas,
    mesh: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    translucent_lines: wgpu::RenderPipeline,
    text: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    globals_group: wgpu::BindGroup,
    atlas_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    atlas_group: wgpu::BindGroup,
    targets: Targets,
    readback: Readback,
    opaque_stream: Stream,
    translucent_stream: Stream,
    line_stream: Stream,
    translucent_line_stream: Stream,
    text_stream: Stream,
    next_index: u64,
    timings: RenderTimings,
}

impl Renderer {
    /// Open an adapter and build the pipelines for `options`' size. Logs
    /// nothing: call [`Renderer::adapter`] to say what was chosen.
    pub fn new(options: &RenderOptions) -> Result<Renderer, RenderError> {
        let (width, height) = (options.width, options.height);
        if width == 0 || height == 0 {
            return Err(RenderError::EmptySize { width, height });
        }
        let gpu = gpu::open(options.backend, options.msaa, COLOR_FORMAT, DEPTH_FORMAT)?;
        let limit = gpu.max_texture_dimension;
        if width > limit || height > limit {
            return Err(RenderError::SizeTooLarge {
                width,
                height,
                limit,
            });
        }
        let device = &gpu.device;
        let samples = gpu.sample_count;
        let module = |(name, source): (&str, &str)| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        };
        let [mesh_shader, line_shader, text_shader] = SHADERS.map(module);

        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let globals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });

        let atlas_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("atlas"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        // Glyphs sit on whole pixels, so nearest sampling copies them exactly.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("atlas"),
            ..Default::default()
        });
        let atlas = GlyphAtlas::new(super::scene::font_size(height))?;
        let atlas_group = upload_atlas(&gpu, &atlas_layout, &sampler, &atlas);

        let scene_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&globals_layout)],
            immediate_size: 0,
        });
        let text_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("text"),
            bind_group_layouts: &[Some(&globals_layout), Some(&atlas_layout)],
            immediate_size: 0,
        });
        let spec = |label, shader, layout, buffer, depth_write, depth_test| PipelineSpec {
            label,
            shader,
            layout,
            buffer,
            depth_write,
            depth_test,
            samples,
        };
        let mesh = pipeline(
            device,
            spec(
                "mesh",
                &mesh_shader,
                &scene_layout,
                mesh_layout(),
                true,
                true,
            ),
        );
        let translucent = pipeline(
            device,
            spec(
                "translucent",
                &mesh_shader,
                &scene_layout,
                mesh_layout(),
                false,
                true,
            ),
        );
        let lines = pipeline(
            device,
            spec(
                "lines",
                &line_shader,
                &scene_layout,
                line_layout(),
                true,
                true,
            ),
        );
        let translucent_lines = pipeline(
            device,
            spec(
                "translucent lines",
                &line_shader,
                &scene_layout,
                line_layout(),
                false,
                true,
            ),
        );
        let text = pipeline(
            device,
            spec(
                "text",
                &text_shader,
                &text_pipeline_layout,
                text_layout(),
                false,
                false,
            ),
        );
        let targets = Targets::new(device, width, height, samples);
        let readback = Readback::new(device, width, height);
        Ok(Renderer {
            opaque_stream: Stream::new(device, "opaque"),
            translucent_stream: Stream::new(device, "translucent"),
            line_stream: Stream::new(device, "lines"),
            translucent_line_stream: Stream::new(device, "translucent lines"),
            text_stream: Stream::new(device, "text"),
            gpu,
            options: *options,
            atlas,
            mesh,
            translucent,
            lines,
            translucent_lines,
            text,
            globals,
            globals_group,
            atlas_layout,
            sampler,
            atlas_group,
            targets,
            readback,
            next_index: 0,
            timings: RenderTimings::default(),
        })
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.gpu.summary
    }

    /// MSAA samples per pixel (4 where supported, else 1).
    pub fn sample_count(&self) -> u32 {
        self.gpu.sample_count
    }

    /// The options the renderer was made with.
    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// The glyph atlas (for callers that lay out text themselves).
    pub fn atlas(&self) -> &GlyphAtlas {
        &self.atlas
    }

    /// Time spent so far.
    pub fn timings(&self) -> RenderTimings {
        self.timings
    }

    /// Submit one picture. Returns the picture submitted
    /// [`RING_DEPTH`](super::frame::RING_DEPTH) calls earlier, once it is
    /// back, or `None` while the ring fills; [`Renderer::finish`] returns
    /// the rest. `stage` must be laid out for this renderer's size.
    pub fn render(
        &mut self,
        stage: &Stage,
        content: &SceneContent,
    ) -> Result<Option<Frame>, RenderError> {
        let started = Instant::now();
        // A stage may ask for larger text than the frames' (the still does).
        let font_size = stage.font_size();
        let mut changed = false;
        if self.atlas.size != font_size {
            self.atlas = GlyphAtlas::new(font_size)?;
            changed = true;
        }
        // Characters beyond ASCII join the atlas the first time they show.
        for text in scene::scene_texts(stage, content) {
            changed |= self.atlas.ensure(text)?;
        }
        if changed {
            self.atlas_group =
                upload_atlas(&self.gpu, &self.atlas_layout, &self.sampler, &self.atlas);
        }
        let geometry = scene::build(stage, content, &self.atlas);
        let camera = stage.camera_for(content);
        let built = Instant::now();
        self.timings.build += built - started;

        let ready = self.readback.take_next(&self.gpu.device)?;
        let waited = Instant::now();
        self.timings.readback += waited - built;

        let view_proj = camera.view_projection().cast::<f32>();
        let light = light().cast::<f32>();
        let globals = Globals {
            view_proj: view_proj.into(),
            viewport: [stage.width as f32, stage.height as f32, 0.0, 0.0],
            light: [light.x, light.y, light.z, 0.0],
        };
        self.gpu
            .queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        self.opaque_stream
            .upload(&self.gpu, bytemuck::cast_slice(&geometry.opaque));
        self.translucent_stream
            .upload(&self.gpu, bytemuck::cast_slice(&geometry.translucent));
        self.line_stream
            .upload(&self.gpu, bytemuck::cast_slice(&geometry.lines));
        self.translucent_line_stream
            .upload(&self.gpu, bytemuck::cast_slice(&geometry.translucent_lines));
        self.text_stream
            .upload(&self.gpu, bytemuck::cast_slice(&geometry.text));

        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        {
            let bg = srgb_to_linear(stage.palette.background, 1.0);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.targets.color,
                    depth_slice: None,
                    resolve_target: self.targets.resolve.as_ref(),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: f64::from(bg[0]),
                            g: f64::from(bg[1]),
                            b: f64::from(bg[2]),
                            a: 1.0,
                        }),
                        // The multisampled target is only needed until
                        // it is resolved; a single-sample one is the output.
                        store: if self.targets.resolve.is_some() {
                            wgpu::StoreOp::Discard
                        } else {
                            wgpu::StoreOp::Store
                        },
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.targets.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.globals_group, &[]);
            let count = |n: usize| n as u32;
            if !geometry.opaque.is_empty() {
                pass.set_pipeline(&self.mesh);
                pass.set_vertex_buffer(0, self.opaque_stream.buffer.slice(..));
                pass.draw(0..count(geometry.opaque.len()), 0..1);
            }
            if !geometry.lines.is_empty() {
                pass.set_pipeline(&self.lines);
                pass.set_vertex_buffer(0, self.line_stream.buffer.slice(..));
                pass.draw(0..6, 0..count(geometry.lines.len()));
            }
            if !geometry.translucent_lines.is_empty() {
                pass.set_pipeline(&self.translucent_lines);
                pass.set_vertex_buffer(0, self.translucent_line_stream.buffer.slice(..));
                pass.draw(0..6, 0..count(geometry.translucent_lines.len()));
            }
            if !geometry.translucent.is_empty() {
                pass.set_pipeline(&self.translucent);
                pass.set_vertex_buffer(0, self.translucent_stream.buffer.slice(..));
                pass.draw(0..count(geometry.translucent.len()), 0..1);
            }
            if !geometry.text.is_empty() {
                pass.set_pipeline(&self.text);
                pass.set_bind_group(1, &self.atlas_group, &[]);
                pass.set_vertex_buffer(0, self.text_stream.buffer.slice(..));
                pass.draw(0..count(geometry.text.len()), 0..1);
            }
        }
        self.readback.copy(&mut encoder, &self.targets.output);
        let submission = self.gpu.queue.submit([encoder.finish()]);
        self.readback.submitted(self.next_index, submission);
        self.next_index += 1;
        self.timings.frames += 1;
        self.timings.submit += waited.elapsed();
        Ok(ready)
    }

    /// Wait for every picture still in flight and return them in order.
    pub fn finish(&mut self) -> Result<Vec<Frame>, RenderError> {
        let started = Instant::now();
        let frames = self.readback.drain(&self.gpu.device);
        self.timings.readback += started.elapsed();
        frames
    }
}
