// The scene pass: rasterizes the glTF scene into the G-buffer (entry `fs_surface`) with the
// painterly material of thesis chapter 4, the four signed control maps of thesis Table 6.1
// (entry `fs_control`) and the screen-space motion to the previous frame (entry `fs_motion`).
#import atelier::color::luma
#import atelier::noise::simplex3
#import atelier::painterly::{lit_area, shade_area, diffuse_control, cangiante, dilute, shade_override, shade_wrap, blinn, ward, diffuse_highlight, MAX_HIGHLIGHT}

// A light in view space. position.w: 0 directional, 1 point, 2 spot; direction: where the
// light points, w: range (0: unlimited); cone: cos inner, cos outer.
struct Light {
    position: vec4<f32>,
    direction: vec4<f32>,
    color: vec4<f32>,
    cone: vec4<f32>,
};

struct Frame {
    clip_from_world: mat4x4<f32>,
    view_from_world: mat4x4<f32>,
    // The key light (the first): towards the light, and its colour.
    light_dir_view: vec4<f32>,
    light_color: vec4<f32>,
    ambient: vec4<f32>,
    background: vec4<f32>,
    depth: vec4<f32>,
    lights: array<Light, 4>,
    light_count: vec4<u32>,
    light_clip_from_world: mat4x4<f32>,
    shadow_from_view: mat4x4<f32>,
    // x: shadows on, y: depth bias, z: shadow-map texel size
    shadow: vec4<f32>,
    // The style's material overrides (scene parameters, docs/material.md): each value with
    // its mix (0: every object keeps its own). rgb: tint, a: its mix.
    override_tint: vec4<f32>,
    // rgb: C_s, a: its mix.
    override_shade_color: vec4<f32>,
    // d_f, s_w, c, d, and their mixes.
    override_terms: vec4<f32>,
    override_mixes: vec4<f32>,
    // x: specular transparency, y: its mix.
    override_specular: vec4<f32>,
    // The camera one frame earlier (the motion target).
    prev_clip_from_world: mat4x4<f32>,
    // xy: the pass's size in pixels.
    viewport: vec4<f32>,
};

struct LightSample {
    // Towards the light.
    l: vec3<f32>,
    radiance: vec3<f32>,
};

// KHR_lights_punctual: inverse-square falloff with the range window glTF recommends, and a
// smooth cone for spots.
fn sample_light(light: Light, p: vec3<f32>) -> LightSample {
    var s: LightSample;
    if (light.position.w < 0.5) {
        s.l = -light.direction.xyz;
        s.radiance = light.color.rgb;
        return s;
    }
    let to_light = light.position.xyz - p;
    let dist = length(to_light);
    s.l = to_light / max(dist, 1e-6);
    var falloff = 1.0 / max(dist * dist, 1e-4);
    let range = light.direction.w;
    if (range > 0.0) {
        let w = clamp(1.0 - pow(dist / range, 4.0), 0.0, 1.0);
        falloff = falloff * w * w;
    }
    if (light.position.w > 1.5) {
        let cd = dot(-s.l, light.direction.xyz);
        falloff = falloff * smoothstep(light.cone.y, max(light.cone.x, light.cone.y + 1e-4), cd);
    }
    s.radiance = light.color.rgb * falloff;
    return s;
}

struct Object {
    world_from_mesh: mat4x4<f32>,
    normal_from_mesh: mat4x4<f32>,
    base_color: vec4<f32>,
    // x: has base colour texture, y: shade override, z: specular model (0 none, 1 Blinn, 2 Ward)
    flags: vec4<u32>,
    shade_color: vec4<f32>,
    paper_color: vec4<f32>,
    // d_f, s_w, c, c_w
    light_terms: vec4<f32>,
    // d, d_w, specular roll-off, specular diffusion
    dilute_terms: vec4<f32>,
    // specular transparency, Ward roll-off u, v, proxy feather
    specular_terms: vec4<f32>,
    // Per control channel (Table 6.1 order): intensity / 100 (0: off), scale, offset,
    // mode (1: 2D over the UVs, 2: 3D in object space).
    noise: array<vec4<f32>, 12>,
    // x: has normal map, y: strength (glTF scale × bump depth), z/w: invert U/V
    normal_map: vec4<f32>,
    // x: alpha cut-off (negative: opaque)
    alpha: vec4<f32>,
    // The mesh's placement one frame earlier (the motion target).
    prev_world_from_mesh: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

// How much of the key light reaches a view-space point: 3×3 PCF in its shadow map.
fn key_light_visibility(view_position: vec3<f32>) -> f32 {
    if (frame.shadow.x < 0.5) {
        return 1.0;
    }
    let clip = frame.shadow_from_view * vec4<f32>(view_position, 1.0);
    if (clip.w <= 1e-6) {
        return 1.0;
    }
    let ndc = clip.xyz / clip.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0 || ndc.z < 0.0) {
        return 1.0;
    }
    var lit = 0.0;
    for (var y = -1; y <= 1; y = y + 1) {
        for (var x = -1; x <= 1; x = x + 1) {
            let offset = vec2<f32>(f32(x), f32(y)) * frame.shadow.z;
            lit = lit + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + offset, ndc.z - frame.shadow.y);
        }
    }
    return lit / 9.0;
}
@group(1) @binding(0) var<uniform> object: Object;
@group(1) @binding(1) var base_color_texture: texture_2d<f32>;
@group(1) @binding(2) var base_color_sampler: sampler;
@group(1) @binding(3) var normal_texture: texture_2d<f32>;
// Specular weight map (red channel; white when the material has none).
@group(1) @binding(4) var specular_texture: texture_2d<f32>;

// An object's own material value moved towards the style's override by its mix. A mix of 0
// returns the object's value untouched (not recomputed), so default overrides change no pixel.
fn overridden(own: f32, style: f32, amount: f32) -> f32 {
    return select(own, mix(own, style, amount), amount > 0.0);
}

fn overridden3(own: vec3<f32>, style: vec3<f32>, amount: f32) -> vec3<f32> {
    return select(own, mix(own, style, amount), amount > 0.0);
}

// The base colour (factor × texture) and whether the fragment belongs to the surface.
fn surface_albedo(uv: vec2<f32>) -> vec4<f32> {
    var albedo = object.base_color;
    if (object.flags.x != 0u) {
        albedo = albedo * textureSample(base_color_texture, base_color_sampler, uv);
    }
    return albedo;
}

fn cut_out(alpha: f32) -> bool {
#ifdef ALPHA
    return object.alpha.x >= 0.0 && alpha < object.alpha.x;
#else
    return false;
#endif
}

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
    @location(7) object_position: vec3<f32>,
    // The vertex in clip space now and one frame earlier (the motion target).
    @location(8) clip_now: vec4<f32>,
    @location(9) clip_before: vec4<f32>,
};

// The key light's shadow map: positions only.
@vertex
fn vs_shadow(v: VertexIn) -> @builtin(position) vec4<f32> {
    return frame.light_clip_from_world * object.world_from_mesh * vec4<f32>(v.position, 1.0);
}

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
    out.object_position = v.position;
    out.clip_now = out.clip;
    out.clip_before = frame.prev_clip_from_world * object.prev_world_from_mesh * vec4<f32>(v.position, 1.0);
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
    // Tangent frame from screen-space derivatives (computed before any branch).
    let dp1 = dpdx(in.view_position);
    let dp2 = dpdy(in.view_position);
    let duv1 = dpdx(in.uv);
    let duv2 = dpdy(in.uv);
    let own_albedo = surface_albedo(in.uv);
    // The style's tint multiplies the base colour: mix(C, C · tint, m) = C · ((1 − m) + m · tint).
    // Alpha (the cut-out) is left alone.
    let albedo = vec4<f32>(overridden3(own_albedo.rgb, own_albedo.rgb * frame.override_tint.rgb, frame.override_tint.a), own_albedo.a);
    // Scene variants: code of material features no object of the scene uses is left out
    // (naga_oil shader defs; the key shows in `atelier check --plan`).
#ifdef NORMAL_MAP
    let normal_sample = textureSample(normal_texture, base_color_sampler, in.uv).xyz;
#endif
#ifdef SPECULAR_MAP
    let specular_weight = clamp(textureSample(specular_texture, base_color_sampler, in.uv).r, 0.0, 1.0);
#else
    let specular_weight = 1.0;
#endif
    if (cut_out(albedo.a)) {
        discard;
    }
    let view_dir = safe_normalize(-in.view_position, vec3<f32>(0.0, 0.0, 1.0));
    let t_raw = dp1 * duv2.y - dp2 * duv1.y;
    let fallback = safe_normalize(cross(n, vec3<f32>(0.0, 1.0, 0.0)), vec3<f32>(1.0, 0.0, 0.0));
    let tangent = safe_normalize(t_raw - n * dot(n, t_raw), fallback);
    let b_raw = dp2 * duv1.x - dp1 * duv2.x;
    let bitangent = safe_normalize(b_raw - n * dot(n, b_raw) - tangent * dot(tangent, b_raw), cross(n, tangent));
#ifdef NORMAL_MAP
    if (object.normal_map.x > 0.5) {
        // Tangent-space normal map with the bump depth scaling its inclinations.
        var tn = normal_sample * 2.0 - 1.0;
        tn = vec3<f32>(tn.xy * object.normal_map.y, tn.z);
        if (object.normal_map.z > 0.5) {
            tn.x = -tn.x;
        }
        if (object.normal_map.w > 0.5) {
            tn.y = -tn.y;
        }
        n = safe_normalize(tangent * tn.x + bitangent * tn.y + n * tn.z, n);
    }
#endif
    // L: ambient plus every light's saturated N.L; the highlights of every light.
    var light = frame.ambient.rgb;
    var highlights = vec3<f32>(0.0);
    var ndotl = 0.0;
    let count = min(frame.light_count.x, 4u);
    for (var i = 0u; i < count; i = i + 1u) {
        var s = sample_light(frame.lights[i], in.view_position);
        var visibility = 1.0;
        if (i == 0u) {
            visibility = key_light_visibility(in.view_position);
            s.radiance = s.radiance * visibility;
        }
        let nl = dot(n, s.l);
        if (i == 0u) {
            // The painterly wraps follow the key light, and a cast shadow turns a surface away
            // from it: fully shadowed, a point facing the light at N.L reads as one facing
            // away at -N.L. "True shadows ... do not necessarily shift toward black" (thesis
            // 4.1): in shadow the material's shade colour (eqs. 4.3, 4.4) wraps in as on its
            // own shaded side and the lit side's cangiante and dilution stay out. At the
            // terminator (N.L = 0) nothing changes, so self-shadowing adds no hard band.
            ndotl = nl - 2.0 * (1.0 - visibility) * max(nl, 0.0);
        }
        light = light + s.radiance * max(nl, 0.0);
#ifdef SPECULAR
        let h = safe_normalize(s.l + view_dir, n);
        var spec = 0.0;
        if (object.flags.z == 1u) {
            spec = blinn(n, h, object.dilute_terms.z);
        }
#ifdef WARD
        if (object.flags.z == 2u) {
            spec = ward(n, h, s.l, view_dir, tangent, bitangent, object.specular_terms.y, object.specular_terms.z);
        }
#endif
        spec = diffuse_highlight(min(spec, MAX_HIGHLIGHT), object.dilute_terms.w) * select(0.0, 1.0, nl > 0.0);
        highlights = highlights + s.radiance * spec;
#endif
    }
    let transparency = overridden(object.specular_terms.x, frame.override_specular.x, frame.override_specular.y);
    highlights = min(highlights * specular_weight * (1.0 - clamp(transparency, 0.0, 1.0)), vec3<f32>(MAX_HIGHLIGHT));

    // The material after the style's overrides.
    let diffuse_factor = overridden(object.light_terms.x, frame.override_terms.x, frame.override_mixes.x);
    let shade_wrap_amount = overridden(object.light_terms.y, frame.override_terms.y, frame.override_mixes.y);
    let cangiante_amount = overridden(object.light_terms.z, frame.override_terms.z, frame.override_mixes.z);
    let dilute_amount = overridden(object.dilute_terms.x, frame.override_terms.w, frame.override_mixes.w);
    let shade = overridden3(object.shade_color.rgb, frame.override_shade_color.rgb, frame.override_shade_color.a);
    // Light side: cangiante (4.5, 4.7), then dilution towards the paper colour (4.6, 4.8).
    var c = cangiante(albedo.rgb, lit_area(ndotl, object.light_terms.w), cangiante_amount);
    c = dilute(c, object.paper_color.rgb, lit_area(ndotl, object.dilute_terms.y), dilute_amount);
    // Diffuse control (4.1) and shade: override (4.2) or wrap (4.3, 4.4).
    let d = diffuse_control(light, diffuse_factor);
    var color: vec3<f32>;
    if (object.flags.y != 0u) {
        color = shade_override(c, shade, d);
    } else {
        color = shade_wrap(c * d, shade, shade_area(ndotl, shade_wrap_amount));
    }

    var out: Surface;
    out.color = vec4<f32>(color, 1.0);
    // Diffuse target: D of eq. 4.1; alpha: the shade amount (MNPR's inverse N.L term).
    out.diffuse = vec4<f32>(d, max(-ndotl, 0.0) * luma(frame.light_color.rgb));
    // Alpha of the specular target is the surface mask, as in MNPR.
    out.specular = vec4<f32>(highlights, 1.0);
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

// N of M_fx = N + M + P: noise per channel, in object space so it moves with the object.
fn channel_noise(c: u32, object_position: vec3<f32>, uv: vec2<f32>) -> f32 {
#ifndef NOISE
    return 0.0;
#else
    let n = object.noise[c];
    if (n.w < 0.5) {
        return 0.0;
    }
    var p: vec3<f32>;
    if (n.w > 1.5) {
        // MNPR scales world positions by 0.25 before the noise scale.
        p = object_position * 0.25 * n.y;
    } else {
        p = vec3<f32>(uv * n.y, 0.0);
    }
    return simplex3(p) * n.x + n.z;
#endif
}

fn controls(in: VertexOut) -> Control {
    var m = array<vec4<f32>, 4>(in.pigment, in.substrate, in.edge, in.abstraction);
#ifdef NOISE
    for (var map = 0u; map < 4u; map = map + 1u) {
        for (var ch = 0u; ch < 3u; ch = ch + 1u) {
            m[map][ch] = m[map][ch] + channel_noise(map * 3u + ch, in.object_position, in.uv);
        }
    }
#endif
    var out: Control;
    out.pigment = m[0];
    out.substrate = m[1];
    out.edge = m[2];
    out.abstraction = m[3];
    return out;
}

@fragment
fn fs_control(in: VertexOut) -> Control {
    if (cut_out(surface_albedo(in.uv).a)) {
        discard;
    }
    return controls(in);
}

// Where the surface under a pixel was one frame earlier, relative to the pixel, in pixels
// (x right, y down); a: 1 on objects. Background pixels keep the clear value (zero).
@fragment
fn fs_motion(in: VertexOut) -> @location(0) vec4<f32> {
    if (cut_out(surface_albedo(in.uv).a)) {
        discard;
    }
    let now = in.clip_now.xy / in.clip_now.w;
    let w = max(in.clip_before.w, 1e-6);
    let before = in.clip_before.xy / w;
    let pixels = (before - now) * 0.5 * frame.viewport.xy * vec2<f32>(1.0, -1.0);
    return vec4<f32>(pixels, 0.0, 1.0);
}

#ifdef PROXY
// P of M_fx = N + M + P: a proxy's controls, faded where it turns away from the camera and
// masked by its material's base colour texture (the cookie), added into the maps.
@fragment
fn fs_proxy(in: VertexOut) -> Control {
    var c = controls(in);
    let n = safe_normalize(in.view_normal, vec3<f32>(0.0, 0.0, 1.0));
    let v = safe_normalize(-in.view_position, vec3<f32>(0.0, 0.0, 1.0));
    let feather = object.specular_terms.w;
    var w = 1.0;
    if (feather > 1e-4) {
        w = clamp(abs(dot(n, v)) / feather, 0.0, 1.0);
    }
    if (object.flags.x != 0u) {
        w = w * luma(textureSample(base_color_texture, base_color_sampler, in.uv).rgb);
    }
    c.pigment = c.pigment * w;
    c.substrate = c.substrate * w;
    c.edge = c.edge * w;
    c.abstraction = c.abstraction * w;
    return c;
}
#endif
