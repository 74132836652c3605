// The scene pass: rasterizes the glTF scene into the G-buffer (entry `fs_surface`) and the
// four signed control maps of thesis Table 6.1 (entry `fs_control`). Lambert shading with a
// Blinn highlight in the specular target; the painterly material replaces it later.
#import atelier::color::luma

struct Frame {
    clip_from_world: mat4x4<f32>,
    view_from_world: mat4x4<f32>,
    light_dir_view: vec4<f32>,
    light_color: vec4<f32>,
    ambient: vec4<f32>,
    background: vec4<f32>,
    depth: vec4<f32>,
};

struct Object {
    world_from_mesh: mat4x4<f32>,
    normal_from_mesh: mat4x4<f32>,
    base_color: vec4<f32>,
    flags: vec4<u32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(0) var<uniform> object: Object;
@group(1) @binding(1) var base_color_texture: texture_2d<f32>;
@group(1) @binding(2) var base_color_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) pigment: vec4<f32>,
    @location(4) substrate: vec4<f32>,
    @location(5) edge: vec4<f32>,
    @location(6) abstraction: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_position: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) pigment: vec4<f32>,
    @location(4) substrate: vec4<f32>,
    @location(5) edge: vec4<f32>,
    @location(6) abstraction: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let world = object.world_from_mesh * vec4<f32>(v.position, 1.0);
    let world_normal = (object.normal_from_mesh * vec4<f32>(v.normal, 0.0)).xyz;
    var out: VertexOut;
    out.clip = frame.clip_from_world * world;
    out.view_position = (frame.view_from_world * world).xyz;
    out.view_normal = (frame.view_from_world * vec4<f32>(world_normal, 0.0)).xyz;
    out.uv = v.uv;
    out.pigment = v.pigment;
    out.substrate = v.substrate;
    out.edge = v.edge;
    out.abstraction = v.abstraction;
    return out;
}

struct Surface {
    @location(0) color: vec4<f32>,
    @location(1) diffuse: vec4<f32>,
    @location(2) specular: vec4<f32>,
    @location(3) depth: f32,
    @location(4) normal: vec4<f32>,
};

// Normals of zero length (degenerate meshes) fall back to facing the camera instead of NaN.
fn safe_normalize(v: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    let len2 = dot(v, v);
    if (len2 > 1e-20) {
        return v * inverseSqrt(len2);
    }
    return fallback;
}

@fragment
fn fs_surface(in: VertexOut, @builtin(front_facing) front: bool) -> Surface {
    var n = safe_normalize(in.view_normal, vec3<f32>(0.0, 0.0, 1.0));
    if (!front) {
        n = -n;
    }
    var albedo = object.base_color;
    if (object.flags.x != 0u) {
        albedo = albedo * textureSample(base_color_texture, base_color_sampler, in.uv);
    }
    let l = safe_normalize(frame.light_dir_view.xyz, vec3<f32>(0.0, 0.0, 1.0));
    let ndotl = max(dot(n, l), 0.0);
    let diffuse = frame.ambient.rgb + frame.light_color.rgb * ndotl;
    let view_dir = safe_normalize(-in.view_position, vec3<f32>(0.0, 0.0, 1.0));
    let h = safe_normalize(l + view_dir, n);
    let highlight = pow(max(dot(n, h), 0.0), 48.0) * select(0.0, 1.0, ndotl > 0.0);
    var out: Surface;
    out.color = vec4<f32>(albedo.rgb * diffuse, 1.0);
    // Alpha of the diffuse target: the shade amount (MNPR's inverse N·L term).
    out.diffuse = vec4<f32>(diffuse, max(-dot(n, l), 0.0) * luma(frame.light_color.rgb));
    // Alpha of the specular target is the surface mask, as in MNPR.
    out.specular = vec4<f32>(frame.light_color.rgb * highlight * 0.25, 1.0);
    out.depth = -in.view_position.z;
    out.normal = vec4<f32>(n, 1.0);
    return out;
}

struct Control {
    @location(0) pigment: vec4<f32>,
    @location(1) substrate: vec4<f32>,
    @location(2) edge: vec4<f32>,
    @location(3) abstraction: vec4<f32>,
};

@fragment
fn fs_control(in: VertexOut) -> Control {
    var out: Control;
    out.pigment = in.pigment;
    out.substrate = in.substrate;
    out.edge = in.edge;
    out.abstraction = in.abstraction;
    return out;
}
