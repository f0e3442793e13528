// The uniforms every pipeline reads, written once: the renderer puts this
// file in front of mesh.wgsl, line.wgsl and text.wgsl, and its Rust twin
// is `render::Globals` (tests/shaders.rs checks the two sizes agree).

struct Globals {
    // World (NED, metres) to clip space.
    view_proj: mat4x4<f32>,
    // Target size in pixels (x, y), then unused.
    viewport: vec4<f32>,
    // Direction towards the light, world frame, unit length.
    light: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

