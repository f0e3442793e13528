// Thick anti-aliased 3D segments: each instance is one segment expanded in
// screen space into a quad (two triangles, six vertices) with round caps;
// the fragment stage turns the distance to the segment into coverage.

// `Globals` and `globals` (group 0) come from globals.wgsl.

struct Segment {
    // Endpoints in world space (NED, metres), widths in pixels.
    @location(0) start_width: vec4<f32>,
    @location(1) end_pad: vec4<f32>,
    @location(2) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    // Position relative to the start point, pixels: along, across.
    @location(0) local: vec2<f32>,
    // Segment length in pixels, half width in pixels.
    @location(1) extent: vec2<f32>,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32, s: Segment) -> VertexOut {
    let half_size = globals.viewport.xy * 0.5;
    let clip0 = globals.view_proj * vec4<f32>(s.start_width.xyz, 1.0);
    let clip1 = globals.view_proj * vec4<f32>(s.end_pad.xyz, 1.0);
    let p0 = clip0.xy / clip0.w * half_size;
    let p1 = clip1.xy / clip1.w * half_size;
    let delta = p1 - p0;
    let length_px = length(delta);
    var dir = vec2<f32>(1.0, 0.0);
    if (length_px > 1e-4) {
        dir = delta / length_px;
    }
    let across = vec2<f32>(-dir.y, dir.x);
    // One pixel of margin for the anti-aliased edge.
    let half_width = 0.5 * s.start_width.w;
    let reach = half_width + 1.0;

    // Corners: (end, side) for the two triangles of the quad.
    var ends = array<f32, 6>(0.0, 1.0, 1.0, 0.0, 1.0, 0.0);
    var sides = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let end = ends[index];
    let side = sides[index];

    let base = mix(p0, p1, end);
    let offset = dir * (end * 2.0 - 1.0) * reach + across * side * reach;
    let p = base + offset;
    let clip_end = mix(clip0, clip1, end);

    var out: VertexOut;
    out.clip = vec4<f32>(p / half_size * clip_end.w, clip_end.z, clip_end.w);
    out.local = vec2<f32>(dot(p - p0, dir), dot(p - p0, across));
    out.extent = vec2<f32>(length_px, half_width);
    out.color = s.color;
    return out;
}

@fragment
fn fs_main(v: VertexOut) -> @location(0) vec4<f32> {
    let beyond = max(-v.local.x, v.local.x - v.extent.x);
    let distance = length(vec2<f32>(max(beyond, 0.0), v.local.y));
    let coverage = clamp(v.extent.y + 0.5 - distance, 0.0, 1.0);
    if (coverage <= 0.01) {
        discard;
    }
    return vec4<f32>(v.color.rgb, v.color.a * coverage);
}
