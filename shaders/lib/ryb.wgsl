#define_import_path atelier::ryb

#import atelier::color::luma

// RGB <-> RYB after Gossett and Chen (MNPR's conversion for gaps & overlaps): overlapping
// watercolor washes mix subtractively, so blue over yellow gives green, not grey.

fn rgb_to_ryb(c: vec3<f32>) -> vec3<f32> {
    let white = min(c.r, min(c.g, c.b));
    var r = c.r - white;
    var g = c.g - white;
    var b = c.b - white;
    let max_green = max(r, max(g, b));
    var y = min(r, g);
    r = r - y;
    g = g - y;
    if (b > 0.0 && g > 0.0) {
        b = b * 0.5;
        g = g * 0.5;
    }
    y = y + g;
    b = b + g;
    let max_yellow = max(r, max(y, b));
    if (max_yellow > 0.0) {
        let n = max_green / max_yellow;
        r = r * n;
        y = y * n;
        b = b * n;
    }
    return vec3<f32>(r, y, b) + white;
}

fn ryb_to_rgb(c: vec3<f32>) -> vec3<f32> {
    let white = min(c.r, min(c.g, c.b));
    var r = c.r - white;
    var y = c.g - white;
    var b = c.b - white;
    let max_yellow = max(r, max(y, b));
    var g = min(y, b);
    y = y - g;
    b = b - g;
    if (b > 0.0 && g > 0.0) {
        b = b * 2.0;
        g = g * 2.0;
    }
    r = r + y;
    g = g + y;
    let max_green = max(r, max(g, b));
    if (max_green > 0.0) {
        let n = max_yellow / max_green;
        r = r * n;
        g = g * n;
        b = b * n;
    }
    return vec3<f32>(r, g, b) + white;
}

// The overlap of two washes: their RYB average, brought to 90 % of their mean luminance
// (overlaps darken). Two black washes stay black instead of dividing 0 by 0.
fn mix_ryb(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    let mean_luma = 0.5 * (luma(a) + luma(b));
    let mixed = ryb_to_rgb(0.5 * (rgb_to_ryb(a) + rgb_to_ryb(b)));
    let mixed_luma = luma(mixed);
    if (mixed_luma <= 1e-6) {
        return mixed;
    }
    return mixed * (0.9 * mean_luma / mixed_luma);
}
