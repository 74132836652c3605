//! Whole small images against f64 references written from the thesis (chapter 5): the
//! joint-bilateral bleeding of Algorithm 2 (separable and full 2D), the edge-darkening and
//! gaps & overlaps gradients (5.2.1, 5.2.2), Algorithm 1 at every pixel, and the dry-brush
//! paint mask with and without granulation (eq. 5.3). Where the thesis leaves a constant
//! open, the value comes from MNPR's passes as shared/reference/mnpr_pipelines.md states them.

use super::{H, W, colour_ramp};
use crate::common::synthetic::{close, exr, f16, input, luma, render};

/// An image in f64, rows downward.
pub struct Image {
    pub w: usize,
    pub h: usize,
    pub px: Vec<[f64; 4]>,
}

impl Image {
    /// `f` as the GPU received it (f16).
    pub fn of(w: u32, h: u32, f: &impl Fn(u32, u32) -> [f32; 4]) -> Image {
        let px = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| input(f, x, y))
            .collect();
        Image {
            w: w as usize,
            h: h as usize,
            px,
        }
    }

    /// The pixel at (x, y), clamped to the border.
    fn at(&self, x: i64, y: i64) -> [f64; 4] {
        let x = x.clamp(0, self.w as i64 - 1) as usize;
        let y = y.clamp(0, self.h as i64 - 1) as usize;
        self.px[y * self.w + x]
    }

    /// Bilinear colour at a position in pixels (pixel centres at +0.5), clamped at the
    /// border: the P(x + i G_x, y + i G_y) of Algorithm 1.
    fn bilinear(&self, x: f64, y: f64) -> [f64; 4] {
        let (px, py) = (x - 0.5, y - 0.5);
        let (x0, y0) = (px.floor(), py.floor());
        let (fx, fy) = (px - x0, py - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let lerp =
            |a: [f64; 4], b: [f64; 4], t: f64| std::array::from_fn(|c| a[c] + (b[c] - a[c]) * t);
        let top = lerp(self.at(x0, y0), self.at(x0 + 1, y0), fx);
        let bottom = lerp(self.at(x0, y0 + 1), self.at(x0 + 1, y0 + 1), fx);
        lerp(top, bottom, fy)
    }
}

fn gaussian(x: f64, sigma: f64) -> f64 {
    (-(x * x) / (2.0 * sigma * sigma)).exp()
}

/// One kernel tap of the bleeding: offset, weight and distance in units of the radius.
struct Tap {
    dx: i64,
    dy: i64,
    weight: f64,
    reach: f64,
}

/// One pass of Algorithm 2 over `taps`: rgb is the colour, a the bleeding control C. A tap
/// counts as bled when the source or the destination is bled within the tap's reach (MNPR's
/// control scope; with controls of 0 and 1 it is the thesis' C > 0 test). Then the two rules:
/// a destination in front gives its colour only if it bleeds itself (bled pixels do not leak
/// from un-bled foreground); otherwise the destination's colour is taken if the source bleeds
/// (bled pixels bleed into and from un-bled background). The taken control is averaged too:
/// "modify C(x, y) as bled".
fn joint_bilateral(src: &Image, depth: &Image, taps: &[Tap], threshold: f64) -> Image {
    let total: f64 = taps.iter().map(|t| t.weight).sum();
    let mut px = Vec::with_capacity(src.px.len());
    for y in 0..src.h as i64 {
        for x in 0..src.w as i64 {
            let source = src.at(x, y);
            let source_depth = depth.at(x, y)[0];
            let mut sum = [0.0; 4];
            for tap in taps {
                let destination = src.at(x + tap.dx, y + tap.dy);
                let destination_depth = depth.at(x + tap.dx, y + tap.dy)[0];
                let mut taken = source;
                if source[3].max(destination[3]) >= tap.reach {
                    let source_behind = source_depth - threshold > destination_depth;
                    let bleed = (destination[3] > 0.0 && source_behind)
                        || (source[3] > 0.0 && !source_behind);
                    if bleed {
                        taken = destination;
                    }
                }
                for c in 0..4 {
                    sum[c] += tap.weight * taken[c];
                }
            }
            px.push(sum.map(|v| v / total));
        }
    }
    Image {
        w: src.w,
        h: src.h,
        px,
    }
}

/// The bled image B of Algorithm 2 (rgb colour, a the bled control). The kernel is the
/// thesis' normalized Gaussian, 21 weights with sigma 20 for radius 10: sigma = 2R. The
/// two-pass version runs the vertical pass on the horizontal result (f16 in between); the
/// full 2D version weighs the square by the product of the two Gaussians, the reach being
/// the larger of the two distances.
pub fn bleeding(src: &Image, depth: &Image, radius: i64, threshold: f64, full_2d: bool) -> Image {
    let sigma = 2.0 * radius as f64;
    let r = radius as f64;
    if full_2d {
        let mut taps = Vec::new();
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                taps.push(Tap {
                    dx,
                    dy,
                    weight: gaussian(dx as f64, sigma) * gaussian(dy as f64, sigma),
                    reach: dx.abs().max(dy.abs()) as f64 / r,
                });
            }
        }
        return joint_bilateral(src, depth, &taps, threshold);
    }
    let line = |horizontal: bool| -> Vec<Tap> {
        (-radius..=radius)
            .map(|a| Tap {
                dx: if horizontal { a } else { 0 },
                dy: if horizontal { 0 } else { a },
                weight: gaussian(a as f64, sigma),
                reach: a.abs() as f64 / r,
            })
            .collect()
    };
    let mut first = joint_bilateral(src, depth, &line(true), threshold);
    for p in &mut first.px {
        *p = p.map(f16);
    }
    joint_bilateral(&first, depth, &line(false), threshold)
}

/// A background wash with a bleeding top band, a bleeding disc in the middle ground and an
/// un-bled bar in front of both: the two problem cases of figure 5.17 in one image.
fn bleeding_scene(x: u32, y: u32) -> ([f32; 4], f32, f32) {
    let (fx, fy) = (x as f32, y as f32);
    let disc = (fx - 12.5).hypot(fy - 10.5) < 4.5;
    let bar = (4..7).contains(&x);
    if bar {
        ([0.1, 0.1, 0.6, 1.0], 0.0, 0.1)
    } else if disc {
        ([0.9, 0.3, 0.1, 1.0], 1.0, 0.3)
    } else {
        let bleeds = if y < 5 { 1.0 } else { 0.0 };
        (
            [0.2 + 0.6 * fx / 24.0, 0.5, 0.8 - 0.5 * fy / 20.0, 1.0],
            bleeds,
            0.8,
        )
    }
}

#[test]
fn bleeding_is_algorithm_2_in_two_passes_and_in_the_full_2d_kernel() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h, radius) = (24u32, 20u32, 4i64);
    let colour = |x, y| bleeding_scene(x, y).0;
    let control = |x, y| [0.0, 0.0, bleeding_scene(x, y).1, 0.0];
    let depth = |x, y| {
        let d = bleeding_scene(x, y).2;
        [d, d, d, 1.0]
    };
    exr(dir.path(), "c", w, h, colour);
    exr(dir.path(), "ctrl", w, h, control);
    exr(dir.path(), "d", w, h, depth);
    let colours = Image::of(w, h, &colour);
    let controls = Image::of(w, h, &control);
    let src = Image {
        w: w as usize,
        h: h as usize,
        px: colours
            .px
            .iter()
            .zip(&controls.px)
            .map(|(c, k)| [c[0], c[1], c[2], k[2]])
            .collect(),
    };
    let depths = Image::of(w, h, &depth);
    for full_2d in [false, true] {
        let img = render(
            dir.path(),
            &["c", "ctrl", "d"],
            &format!(
                r#""edges": (kind: "constant"), "k": (kind: "watercolor_filters", params: {{"bleeding_radius": {radius}, "full_2d": {full_2d}}})"#
            ),
            r#"("c.color", "k.color"), ("edges.mask", "k.edges"), ("d_data.depth", "k.depth"), ("ctrl_data.control", "k.abstraction_ctrl")"#,
            "k.bleeding",
            (w, h),
        );
        let expected = bleeding(&src, &depths, radius, 0.0002, full_2d);
        let mut bled = 0;
        for y in 0..h {
            for x in 0..w {
                let e = expected.px[(y * w + x) as usize];
                let p = img.pixel(x, y);
                for c in 0..4 {
                    close(
                        p[c],
                        e[c],
                        &format!("algorithm 2 (full 2D {full_2d}) at ({x}, {y}) channel {c}"),
                    );
                }
                let own = src.px[(y * w + x) as usize];
                bled += usize::from((0..3).any(|c| (e[c] - own[c]).abs() > 0.05));
            }
        }
        assert!(bled > 60, "full 2D {full_2d}: only {bled} pixels bled");
        // The un-bled bar in front keeps its colour where the background behind it bleeds.
        for y in 0..5 {
            let p = img.pixel(5, y);
            close(p[0], f16(0.1), &format!("bar at (5, {y})"));
        }
    }
}

/// A separable filter along x then y with symmetric weights (`weights[o]` for offset ±o),
/// normalized, clamped at the border, f16 between the passes; `finish` shapes the vertical
/// result.
fn separable(
    src: &Image,
    channel: usize,
    weights: &[f64],
    finish: impl Fn(f64) -> f64,
) -> Vec<f64> {
    let total: f64 = weights[0] + 2.0 * weights[1..].iter().sum::<f64>();
    let filter = |at: &dyn Fn(i64) -> f64| -> f64 {
        let mut sum = weights[0] * at(0);
        for (o, wt) in weights.iter().enumerate().skip(1) {
            sum += wt * (at(o as i64) + at(-(o as i64)));
        }
        sum / total
    };
    let (w, h) = (src.w as i64, src.h as i64);
    let mut first = vec![0.0; src.px.len()];
    for y in 0..h {
        for x in 0..w {
            first[(y * w + x) as usize] = f16(filter(&|o| src.at(x + o, y)[channel]));
        }
    }
    let mut out = vec![0.0; src.px.len()];
    for y in 0..h {
        for x in 0..w {
            let at = |o: i64| first[((y + o).clamp(0, h - 1) * w + x) as usize];
            out[(y * w + x) as usize] = finish(filter(&at));
        }
    }
    out
}

/// Sobel-like edges: a line, a weaker neighbour line, a diagonal, a dot, a faint band and a
/// corner pixel (the kernels clamp at the border).
fn edge_lines(x: u32, y: u32) -> [f32; 4] {
    let v = match (x, y) {
        (6, _) => 1.0,
        (7, _) => 0.5,
        (18, 4) => 1.0,
        (0, 15) => 1.0,
        _ if x == y + 8 => 0.8,
        (_, 12) => 0.3,
        _ => 0.0,
    };
    [v, 0.0, 0.0, 1.0]
}

#[test]
fn edge_gradients_are_a_gaussian_of_width_w_k_and_a_linear_extension_to_m() {
    // 5.2.1: E_b = G_{W_k} * E, a separable Gaussian whose width W_k is painted (edge control
    // g): MNPR's radius int(max(1, K (1 + 3 g))) with sigma = radius / 2. 5.2.2: the edges
    // extended to the width m by a linear (triangle) kernel, then weak gradients removed
    // (b^(1/b)) and the result adapted to the width (^(2/m)), as MNPR's W2/W3.
    let dir = tempfile::tempdir().unwrap();
    exr(dir.path(), "c", W, H, colour_ramp);
    exr(dir.path(), "e", W, H, edge_lines);
    let edges = Image::of(W, H, &edge_lines);
    let (k, m) = (3.0f64, 4usize);
    let linear: Vec<f64> = (0..m).map(|l| 1.0 - l as f64 / m as f64).collect();
    let extended = separable(&edges, 0, &linear, |b| {
        if b > 1e-4 {
            // b^(1/b), then ^(2/m): one power.
            (b.min(1.0).ln() * 2.0 / (m as f64 * b)).exp()
        } else {
            0.0
        }
    });
    for width_ctrl in [0.0f32, 0.7, -0.5] {
        let ctrl = move |_x: u32, _y: u32| [0.0, width_ctrl, 0.0, 0.0];
        exr(dir.path(), "ctrl", W, H, ctrl);
        let img = render(
            dir.path(),
            &["c", "e", "ctrl"],
            r#""zero": (kind: "constant"), "k": (kind: "watercolor_filters", params: {"edge_darkening_width": 3, "gaps_overlaps_width": 4})"#,
            r#"("c.color", "k.color"), ("e_data.mask", "k.edges"), ("zero.depth", "k.depth"), ("ctrl_data.control", "k.edge_ctrl")"#,
            "k.edges",
            (W, H),
        );
        let g = f16(f64::from(width_ctrl));
        let radius = (k * (1.0 + 3.0 * g)).max(1.0).trunc() as usize;
        let sigma = radius as f64 / 2.0;
        let weights: Vec<f64> = (0..radius).map(|o| gaussian(o as f64, sigma)).collect();
        let blurred = separable(&edges, 0, &weights, |v| v);
        for y in 0..H {
            for x in 0..W {
                let i = (y * W + x) as usize;
                let p = img.pixel(x, y);
                let what = format!("width control {width_ctrl} at ({x}, {y})");
                close(p[0], edges.px[i][0], &format!("edge, {what}"));
                close(
                    p[1],
                    blurred[i],
                    &format!("edge-darkening gradient, {what}"),
                );
                close(
                    p[2],
                    extended[i],
                    &format!("gaps & overlaps gradient, {what}"),
                );
            }
        }
    }
}

/// Brian Gossett and Chen's RGB → RYB as MNPR's mixRYB uses it (mnpr_pipelines.md, W6).
fn rgb_to_ryb(c: [f64; 3]) -> [f64; 3] {
    let white = c[0].min(c[1]).min(c[2]);
    let [mut r, mut g, mut b] = c.map(|v| v - white);
    let most = r.max(g).max(b);
    let mut y = r.min(g);
    r -= y;
    g -= y;
    if b > 0.0 && g > 0.0 {
        b /= 2.0;
        g /= 2.0;
    }
    y += g;
    b += g;
    let now = r.max(y).max(b);
    let n = if now > 0.0 { most / now } else { 1.0 };
    [r * n + white, y * n + white, b * n + white]
}

/// The mirror image of [`rgb_to_ryb`].
fn ryb_to_rgb(c: [f64; 3]) -> [f64; 3] {
    let white = c[0].min(c[1]).min(c[2]);
    let [mut r, mut y, mut b] = c.map(|v| v - white);
    let most = r.max(y).max(b);
    let mut g = y.min(b);
    y -= g;
    b -= g;
    if b > 0.0 && g > 0.0 {
        b *= 2.0;
        g *= 2.0;
    }
    r += y;
    g += y;
    let now = r.max(g).max(b);
    let n = if now > 0.0 { most / now } else { 1.0 };
    [r * n + white, g * n + white, b * n + white]
}

/// mixRYB: the RYB mean, brought to 90 % of the two colours' mean luminance.
fn mix_ryb(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let (ra, rb) = (rgb_to_ryb(a), rgb_to_ryb(b));
    let mixed = ryb_to_rgb(std::array::from_fn(|c| (ra[c] + rb[c]) / 2.0));
    let target = 0.9 * (luma(a) + luma(b)) / 2.0;
    let l = luma(mixed);
    if l <= 1e-6 {
        mixed
    } else {
        mixed.map(|v| v * target / l)
    }
}

/// Threshold tests that remember how close the closest call was: a pixel decided within
/// f32 rounding of a threshold may go either way on the GPU.
struct Decisions {
    margin: f64,
}

impl Decisions {
    fn above(&mut self, v: f64, threshold: f64) -> bool {
        // Exact ties (p = m on an f16-exact control) are decided the same way in f32.
        if v != threshold {
            self.margin = self.margin.min((v - threshold).abs());
        }
        v > threshold
    }
}

fn distance(a: [f64; 4], b: [f64; 4]) -> f64 {
    (0..4).map(|c| (a[c] - b[c]).powi(2)).sum::<f64>().sqrt()
}

/// Algorithm 1 at pixel (x, y) of colour `img` with edges `e` (r the edge E, b the
/// extended edge E_e, a the bleeding mask) and p = edge control b x m. Returns the pixel
/// how close its closest decision was and whether the walk across the edge did not converge
/// (the overlap then mixes with the pixel behind).
fn algorithm_1(
    img: &Image,
    e: &Image,
    p: f64,
    m: i64,
    paper: [f64; 3],
    x: i64,
    y: i64,
) -> ([f64; 4], f64, bool) {
    let mut d = Decisions {
        margin: f64::INFINITY,
    };
    let here = img.at(x, y);
    let edge = e.at(x, y);
    // Painted, un-bled pixels on the extended edge (E_e > 0.2), with p outside MNPR's
    // dead zone of 0.1.
    if !d.above(here[3], 0.1)
        || d.above(edge[3], 0.01 - 1e-12)
        || !d.above(edge[2], 0.2)
        || !d.above(p.abs(), 0.1)
    {
        return (here, d.margin, false);
    }
    // G: the gradient of E_e from the 8 neighbours (MNPR's weights; rows downward).
    let b = |dx: i64, dy: i64| e.at(x + dx, y + dy)[2];
    let gx = (b(1, 0) + 0.5 * (b(1, -1) + b(1, 1))) - (b(-1, 0) + 0.5 * (b(-1, -1) + b(-1, 1)));
    let gy = (b(0, 1) + 0.5 * (b(1, 1) + b(-1, 1))) - (b(0, -1) + 0.5 * (b(1, -1) + b(-1, -1)));
    let len = gx.hypot(gy);
    if !d.above(len, 1e-5) {
        return (here, d.margin, false);
    }
    let (gx, gy) = (gx / len, gy / len);
    let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
    let rgb = |c: [f64; 4]| [c[0], c[1], c[2]];
    let with = |c: [f64; 3]| [c[0], c[1], c[2], here[3]];
    if p > 0.0 {
        for i in 1..=m {
            if d.above(i as f64, p) {
                return (here, d.margin, false);
            }
            let next = img.bilinear(cx + i as f64 * gx, cy + i as f64 * gy);
            if d.above(distance(next, here), 0.5) {
                let off_paper = (0..3)
                    .map(|c| (next[c] - paper[c]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                if d.above(off_paper, 0.1 - 1e-12) {
                    return (with(mix_ryb(rgb(here), rgb(next))), d.margin, false);
                }
                return (here, d.margin, false);
            }
        }
        // The walk did not converge: the pixel is on the direct edge, the other wash lies
        // behind it.
        let behind = img.bilinear(cx - gx, cy - gy);
        return (with(mix_ryb(rgb(here), rgb(behind))), d.margin, true);
    }
    if d.above(edge[0], 0.7) {
        return (with(paper), d.margin, false);
    }
    for i in 1..=m {
        if d.above(i as f64, p.abs()) {
            break;
        }
        let next = img.bilinear(cx + i as f64 * gx, cy + i as f64 * gy);
        if d.above(distance(next, here), 0.5) {
            return (with(paper), d.margin, false);
        }
    }
    (here, d.margin, false)
}

#[test]
fn gaps_and_overlaps_are_algorithm_1_at_every_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h, m) = (32u32, 24u32, 4i64);
    let paper = [1.0, 0.97, 0.9];
    // Yellow meets blue along a wavy boundary; the direct edge is the pixels within one
    // pixel of it, the extended edge a band m pixels wide either side of a line 1.5 pixels
    // into the blue, so that blue pixels between the boundary and the band's crest walk away
    // from the yellow and do not converge (Algorithm 1, line 22).
    let across = |x: u32, y: u32| x as f32 + 0.5 - (15.0 + 3.0 * (y as f32 * 0.35).sin());
    let colour = move |x: u32, y: u32| {
        if across(x, y) < 0.0 {
            [0.9, 0.8, 0.05, 1.0]
        } else {
            [0.05, 0.1, 0.8, 1.0]
        }
    };
    let edges = move |x: u32, y: u32| {
        let d = across(x, y);
        let direct = if d.abs() < 1.0 { 1.0 } else { 0.0 };
        [
            direct,
            0.0,
            (1.0 - (d - 1.5).abs() / m as f32).max(0.0),
            0.0,
        ]
    };
    // Rows cycle through overlaps and gaps of 1.5 to m pixels.
    let widths = [1.5f32, 4.0, 2.5, 4.0, -1.5, -4.0, -2.5, -3.5];
    let ctrl = move |_x: u32, y: u32| [0.0, 0.0, widths[y as usize % 8] / m as f32, 0.0];
    exr(dir.path(), "c", w, h, colour);
    exr(dir.path(), "e", w, h, edges);
    exr(dir.path(), "ctrl", w, h, ctrl);
    let img = render(
        dir.path(),
        &["c", "e", "ctrl"],
        r#""k": (kind: "gaps_overlaps", params: {"width": 4, "substrate_color": [1.0, 0.97, 0.9]})"#,
        r#"("c.color", "k.color"), ("e_data.edges", "k.edges"), ("ctrl_data.control", "k.edge_ctrl")"#,
        "k.color",
        (w, h),
    );
    let (colours, edge_image) = (Image::of(w, h, &colour), Image::of(w, h, &edges));
    let (mut gaps, mut overlaps, mut undecided, mut behind) = (0, 0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let p = input(&ctrl, x, y)[2] * m as f64;
            let (expected, margin, not_converged) = algorithm_1(
                &colours,
                &edge_image,
                p,
                m,
                paper,
                i64::from(x),
                i64::from(y),
            );
            if margin < 2e-3 {
                undecided += 1;
                continue;
            }
            behind += usize::from(not_converged);
            let own = colours.px[(y * w + x) as usize];
            if distance(expected, own) > 1e-6 {
                if p < 0.0 {
                    gaps += 1;
                } else {
                    overlaps += 1;
                }
            }
            let got = img.pixel(x, y);
            for c in 0..4 {
                close(
                    got[c],
                    expected[c],
                    &format!("algorithm 1 (p = {p}) at ({x}, {y}) channel {c}"),
                );
            }
        }
    }
    assert!(
        undecided <= 8,
        "{undecided} pixels decided within rounding of a threshold"
    );
    assert!(
        gaps >= 30 && overlaps >= 30 && behind >= 3,
        "{gaps} gaps, {overlaps} overlaps ({behind} mixed with the pixel behind)"
    );
}

#[test]
fn dry_brush_takes_the_paint_out_of_alpha_and_granulation_off_keeps_the_rest() {
    // Eq. 5.3 case 1, dry-brush: C + t_dry |H_r - a_fx| (C_s - C) where the paper is below
    // the application a_fx (saturated, as MNPR); the valleys hold no paint, so the paint mask
    // (alpha) loses the same fraction (MNPR's oil pigment application, O16). With
    // granulation off, case 2 leaves the colour alone.
    let dir = tempfile::tempdir().unwrap();
    let paper = |x: u32, y: u32| [0.5, 0.5, ((x * 5 + y * 3) % 13) as f32 / 12.0, 0.0];
    let ctrl = |x: u32, _y: u32| [0.0, 0.6 - 1.6 * x as f32 / (W - 1) as f32, 0.0, 0.0];
    let coverage = |x: u32, y: u32| {
        let c = colour_ramp(x, y);
        [c[0], c[1], c[2], 0.4 + 0.6 * (y % 3) as f32 / 2.0]
    };
    exr(dir.path(), "c", W, H, coverage);
    exr(dir.path(), "paper", W, H, paper);
    exr(dir.path(), "ctrl", W, H, ctrl);
    let (t_dry, cs) = (4.0, [0.95, 0.9, 0.85]);
    let img = render(
        dir.path(),
        &["c", "paper", "ctrl"],
        r#""k": (kind: "pigment_application", params: {"granulation": false, "dry_brush_threshold": 4.0, "substrate_color": [0.95, 0.9, 0.85]})"#,
        r#"("c.color", "k.color"), ("paper_data.substrate", "k.substrate"), ("ctrl_data.control", "k.pigment_ctrl")"#,
        "k.color",
        (W, H),
    );
    let (mut dry, mut left_alone) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let c = input(&coverage, x, y);
            let h_r = input(&paper, x, y)[2];
            let a_fx = -input(&ctrl, x, y)[1];
            let (rgb, alpha) = if h_r < a_fx {
                dry += 1;
                let t = (t_dry * (h_r - a_fx).abs()).min(1.0);
                (
                    std::array::from_fn::<f64, 3, _>(|i| c[i] + t * (cs[i] - c[i])),
                    c[3] * (1.0 - t),
                )
            } else {
                left_alone += 1;
                ([c[0], c[1], c[2]], c[3])
            };
            let p = img.pixel(x, y);
            for i in 0..3 {
                close(p[i], rgb[i], &format!("eq. 5.3 at ({x}, {y}) channel {i}"));
            }
            close(p[3], alpha, &format!("paint mask at ({x}, {y})"));
        }
    }
    assert!(
        dry > 60 && left_alone > 60,
        "{dry} dry, {left_alone} left alone"
    );
}
