// Thick anti-aliased 3D segments: each instance is one segment expanded in
// screen space into a quad (two triangles, six vertices). A segment's end
// that joins the next segment of a path (a strip) is mitred: both segments
// put that end's corners on the bisector of the turn, so their quads share
// an edge, neither overlapping nor leaving a gap (no bead where a
// translucent path's segments meet). The mitre is limited to MITRE_LIMIT
// half widths (a sharp turn is cut short). An end that joins nothing has
// a round cap. The fragment stage turns the distance to the segment into
// coverage.

// `Globals` and `globals` (group 0) come from globals.wgsl.

struct Segment {
    // Endpoints in world space (NED, metres), widths in pixels.
    @location(0) start_width: vec4<f32>,
    @location(1) end_pad: vec4<f32>,
    @location(2) color: vec4<f32>,
    // The point before the start and the one after the end, each with w = 1
    // where the path goes on there (a join), 0 where it ends (a cap).
    @location(3) previous: vec4<f32>,
    @location(4) next: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    // Position relative to the start point, pixels: along, across.
    @location(0) local: vec2<f32>,
    // Segment length in pixels, half width in pixels.
    @location(1) extent: vec2<f32>,
    @location(2) color: vec4<f32>,
    // 1 where the start, the end is capped; 0 where it joins.
    @location(3) caps: vec2<f32>,
};

const MITRE_LIMIT: f32 = 4.0;

fn screen(p: vec3<f32>, half_size: vec2<f32>) -> vec2<f32> {
    let c = globals.view_proj * vec4<f32>(p, 1.0);
    return c.xy / c.w * half_size;
}

// The corner offset at a join between directions `a` and `b` (unit) for a
// segment whose across direction is `across`, `reach` pixels out.
fn mitre(a: vec2<f32>, b: vec2<f32>, across: vec2<f32>, reach: f32) -> vec2<f32> {
    let sum = a + b;
    if (length(sum) < 1e-3) {
        return across * reach;
    }
    let t = normalize(sum);
    let m = vec2<f32>(-t.y, t.x);
    let c = max(dot(m, across), 1.0 / MITRE_LIMIT);
    return m * (reach / c);
}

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

    // Joins, where the neighbour is there and a little way off on screen.
    var join0 = false;
    var dir0 = dir;
    if (s.previous.w > 0.5) {
        let d = p0 - screen(s.previous.xyz, half_size);
        if (length(d) > 1e-3 && length_px > 1e-4) {
            join0 = true;
            dir0 = normalize(d);
        }
    }
    var join1 = false;
    var dir1 = dir;
    if (s.next.w > 0.5) {
        let d = screen(s.next.xyz, half_size) - p1;
        if (length(d) > 1e-3 && length_px > 1e-4) {
            join1 = true;
            dir1 = normalize(d);
        }
    }

    // Corners: (end, side) for the two triangles of the quad.
    var ends = array<f32, 6>(0.0, 1.0, 1.0, 0.0, 1.0, 0.0);
    var sides = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let end = ends[index];
    let side = sides[index];

    var offset: vec2<f32>;
    var base: vec2<f32>;
    if (end < 0.5) {
        base = p0;
        if (join0) {
            offset = mitre(dir0, dir, across, reach) * side;
        } else {
            offset = -dir * reach + across * side * reach;
        }
    } else {
        base = p1;
        if (join1) {
            offset = mitre(dir, dir1, across, reach) * side;
        } else {
            offset = dir * reach + across * side * reach;
        }
    }
    let p = base + offset;
    let clip_end = mix(clip0, clip1, end);

    var out: VertexOut;
    out.clip = vec4<f32>(p / half_size * clip_end.w, clip_end.z, clip_end.w);
    out.local = vec2<f32>(dot(p - p0, dir), dot(p - p0, across));
    out.extent = vec2<f32>(length_px, half_width);
    out.color = s.color;
    out.caps = vec2<f32>(select(1.0, 0.0, join0), select(1.0, 0.0, join1));
    return out;
}

@fragment
fn fs_main(v: VertexOut) -> @location(0) vec4<f32> {
    // Beyond a joined end the next segment takes over: no cap there.
    let before = select(-1e9, -v.local.x, v.caps.x > 0.5);
    let after = select(-1e9, v.local.x - v.extent.x, v.caps.y > 0.5);
    let beyond = max(before, after);
    let distance = length(vec2<f32>(max(beyond, 0.0), v.local.y));
    let coverage = clamp(v.extent.y + 0.5 - distance, 0.0, 1.0);
    if (coverage <= 0.01) {
        discard;
    }
    return vec4<f32>(v.color.rgb, v.color.a * coverage);
}
