// Shaded triangles in world space (NED, metres): arrow heads, the drone's
// hub, nose and rotor discs. Colours arrive in linear RGB with alpha.

// `Globals` and `globals` (group 0) come from globals.wgsl.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = globals.view_proj * vec4<f32>(v.position, 1.0);
    out.normal = v.normal;
    out.color = v.color;
    return out;
}

@fragment
fn fs_main(v: VertexOut) -> @location(0) vec4<f32> {
    // Two-sided Lambert with a generous ambient term, so that no face goes
    // black and colours stay recognisable.
    let n = normalize(v.normal);
    let diffuse = abs(dot(n, globals.light.xyz));
    let shade = 0.6 + 0.4 * diffuse;
    return vec4<f32>(v.color.rgb * shade, v.color.a);
}
