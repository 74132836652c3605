#define_import_path atelier::frame

// Per-pass values the runtime provides at @group(1) @binding(0) to every pass that imports
// this module (MNPR's gScreenSize / gTexel of the target being drawn).
struct Frame {
    // Size in pixels of the target this pass writes.
    target_size: vec2<f32>,
    // Size of the full render (tier resolution scales make targets smaller than this).
    render_size: vec2<f32>,
    // 1 / target_size.
    texel: vec2<f32>,
    // target_size / render_size.
    scale: f32,
    // 0 draft, 1 preview, 2 final, 3 reference.
    tier: u32,
};

@group(1) @binding(0) var<uniform> frame: Frame;
