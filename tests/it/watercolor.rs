//! The watercolor nodes (thesis chapter 5) on the GPU against f64 CPU references of the
//! thesis formulas, on synthetic inputs loaded from EXR files: eqs. 5.1-5.6 and C^(1+E_d),
//! algorithm 2's depth rules (figure 5.17), algorithm 1 on a two-colour edge, and zero
//! controls leaving the image alone.

use crate::common;

use atelier::gpu::TargetImage;
use atelier::render::{RenderRequest, Renderer};
use common::synthetic::{close, exr, f16, input, luma, render};
use std::path::Path;

mod thesis;

const W: u32 = 24;
const H: u32 = 16;

fn colour_ramp(x: u32, y: u32) -> [f32; 4] {
    // Includes exact 0 and 1 and a dark, a mid and a saturated colour.
    let t = x as f32 / (W - 1) as f32;
    [t, (1.0 - t) * 0.6, ((x + y) % 5) as f32 / 4.0, 1.0]
}

#[test]
fn pigment_density_is_equation_5_1() {
    let dir = tempfile::tempdir().unwrap();
    let ctrl = |_x: u32, y: u32| [0.0, 0.0, -1.5 + 3.5 * y as f32 / (H - 1) as f32, 0.0];
    exr(dir.path(), "c", W, H, colour_ramp);
    exr(dir.path(), "ctrl", W, H, ctrl);
    let paper = [0.9, 0.85, 0.8];
    let img = render(
        dir.path(),
        &["c", "ctrl"],
        r#""k": (kind: "pigment_density", params: {"substrate_color": [0.9, 0.85, 0.8]})"#,
        r#"("c.color", "k.color"), ("ctrl_data.control", "k.pigment_ctrl")"#,
        "k.color",
        (W, H),
    );
    for y in 0..H {
        for x in 0..W {
            let c = input(&colour_ramp, x, y);
            let d_fx = input(&ctrl, x, y)[2];
            let p = img.pixel(x, y);
            for i in 0..3 {
                // Eq. 5.1; below d_fx = -1 the colour is the paper's (fade factor 0).
                let expected = if d_fx >= 0.0 {
                    c[i].powf(d_fx + 1.0)
                } else {
                    let d = (d_fx + 1.0).max(0.0);
                    // f64's powf has the exact limits: 0^d = 0 for d > 0, 0^0 = 1.
                    d * (c[i].powf(d) - paper[i]) + paper[i]
                };
                close(
                    p[i],
                    expected,
                    &format!("eq. 5.1 at ({x}, {y}) channel {i}"),
                );
            }
        }
    }
}

#[test]
fn substrate_roughness_is_equation_5_2_and_inclinations_follow_the_height() {
    let dir = tempfile::tempdir().unwrap();
    let n = 16;
    let height = |x: u32, y: u32| {
        let v = 0.5 + 0.4 * ((x as f32 * 0.9).sin() * (y as f32 * 0.6).cos());
        [v, v, v, 1.0]
    };
    exr(dir.path(), "paper", n, n, height);
    let (roughness, relief) = (1.5, 0.5);
    let img = render(
        dir.path(),
        &[],
        r#""k": (kind: "substrate", params: {"paper": "paper.exr", "roughness": 1.5, "relief": 0.5})"#,
        "",
        "k.substrate",
        (n, n),
    );
    let h = |x: i64, y: i64| {
        let w = i64::from(n);
        input(&height, x.rem_euclid(w) as u32, y.rem_euclid(w) as u32)[0]
    };
    for y in 0..i64::from(n) {
        for x in 0..i64::from(n) {
            let p = img.pixel(x as u32, y as u32);
            let rough = |v: f64| (v - 0.5) * roughness + 0.5;
            close(
                p[2],
                rough(h(x, y)),
                &format!("eq. 5.2 height at ({x}, {y})"),
            );
            let u = 0.5 - 0.5 * relief * (h(x + 1, y) - h(x - 1, y));
            let v = 0.5 + 0.5 * relief * (h(x, y + 1) - h(x, y - 1));
            close(p[0], rough(u), &format!("U inclination at ({x}, {y})"));
            close(p[1], rough(v), &format!("V inclination at ({x}, {y})"));
        }
    }
    // The paper tiles: a render twice its size repeats it exactly.
    let big = render(
        dir.path(),
        &[],
        r#""k": (kind: "substrate", params: {"paper": "paper.exr"})"#,
        "",
        "k.substrate",
        (2 * n, n),
    );
    for y in 0..n {
        for x in 0..n {
            assert_eq!(big.pixel(x, y), big.pixel(x + n, y), "tiling at ({x}, {y})");
        }
    }
}

#[test]
fn pigment_application_is_equations_5_3_to_5_5() {
    let dir = tempfile::tempdir().unwrap();
    let paper = |x: u32, y: u32| {
        let h = ((x * 7 + y * 3) % 11) as f32 / 10.0;
        [0.5, 0.5, h, 0.0]
    };
    let ctrl = |_x: u32, y: u32| [0.0, -1.0 + 2.0 * y as f32 / (H - 1) as f32, 0.0, 0.0];
    exr(dir.path(), "c", W, H, colour_ramp);
    exr(dir.path(), "paper", W, H, paper);
    exr(dir.path(), "ctrl", W, H, ctrl);
    let (density, t_dry, cs) = (1.5, 6.0, [0.95, 0.9, 0.85]);
    let img = render(
        dir.path(),
        &["c", "paper", "ctrl"],
        r#""k": (kind: "pigment_application", params: {"pigment_density": 1.5, "dry_brush_threshold": 6.0, "substrate_color": [0.95, 0.9, 0.85]})"#,
        r#"("c.color", "k.color"), ("paper_data.substrate", "k.substrate"), ("ctrl_data.control", "k.pigment_ctrl")"#,
        "k.color",
        (W, H),
    );
    let (mut dry, mut granulated) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let c = input(&colour_ramp, x, y);
            let h_r = input(&paper, x, y)[2];
            let a = input(&ctrl, x, y)[1];
            // Thesis convention: a_fx = -a (negative application is dry-brush).
            let a_fx = -a;
            let rgb = [c[0], c[1], c[2]];
            let expected: Vec<f64> = if h_r < a_fx {
                dry += 1;
                let t = (t_dry * (h_r - a_fx).abs()).min(1.0);
                (0..3).map(|i| t * (cs[i] - c[i]) + c[i]).collect()
            } else {
                granulated += 1;
                let mut d_a = a.abs() + 0.2;
                d_a *= 3.0 * luma(rgb).clamp(0.0, 1.0) + 1.0; // eq. 5.4
                d_a = 1.0 + d_a * density * (1.0 - h_r); // eq. 5.5
                let diff = ((0..3).map(|i| (rgb[i] - cs[i]).powi(2)).sum::<f64>()).sqrt();
                let fade = (5.0 * diff).min(1.0);
                (0..3)
                    .map(|i| c[i] + fade * (c[i].max(1e-6).powf(d_a) - c[i]))
                    .collect()
            };
            let p = img.pixel(x, y);
            for i in 0..3 {
                close(
                    p[i],
                    expected[i],
                    &format!("eq. 5.3 at ({x}, {y}) channel {i}"),
                );
            }
        }
    }
    assert!(
        dry > 20 && granulated > 20,
        "both cases covered: {dry} dry, {granulated} granulated"
    );
}

#[test]
fn pigment_density_keeps_pure_black_black_at_small_densities() {
    // Pure black under densities just above bare paper (d = 1 + d_fx in (0, 0.3]): eq. 5.1
    // gives 0^d = 0, so the pixel is the paper colour times the fade factor d exactly. A base
    // kept off zero (1e-6) brightened it by (1e-6)^d, 0.027 at d = 0.07.
    let dir = tempfile::tempdir().unwrap();
    let black = |_x: u32, _y: u32| [0.0, 0.0, 0.0, 1.0];
    let ctrl = |x: u32, _y: u32| [0.0, 0.0, -1.0 + 0.3 * (x + 1) as f32 / W as f32, 0.0];
    exr(dir.path(), "c", W, 2, black);
    exr(dir.path(), "ctrl", W, 2, ctrl);
    let img = render(
        dir.path(),
        &["c", "ctrl"],
        r#""k": (kind: "pigment_density", params: {"substrate_color": [0.0, 0.0, 0.0]})"#,
        r#"("c.color", "k.color"), ("ctrl_data.control", "k.pigment_ctrl")"#,
        "k.color",
        (W, 2),
    );
    for x in 0..W {
        let p = img.pixel(x, 0);
        for (i, v) in p.iter().take(3).enumerate() {
            assert!(
                v.abs() <= 1e-4,
                "black stays black at d = {:.3}: channel {i} is {v}",
                1.0 + input(&ctrl, x, 0)[2]
            );
        }
    }
}

#[test]
fn substrate_lighting_without_shading_still_makes_the_painting_opaque() {
    // shading 0 leaves the colour alone (eq. 5.6 with d_s = 0), but `opaque` still promises
    // alpha 1: the pass may not be skipped as an identity while it is on.
    let dir = tempfile::tempdir().unwrap();
    let coverage = |x: u32, _y: u32| [0.4, 0.5, 0.6, (x % 3) as f32 / 2.0];
    let paper = |_x: u32, _y: u32| [0.7, 0.3, 0.5, 0.0];
    exr(dir.path(), "c", W, H, coverage);
    exr(dir.path(), "paper", W, H, paper);
    for (opaque, what) in [(true, "opaque"), (false, "coverage kept")] {
        let img = render(
            dir.path(),
            &["c", "paper"],
            &format!(
                r#""k": (kind: "substrate_lighting", params: {{"shading": 0.0, "opaque": {opaque}}})"#
            ),
            r#"("c.color", "k.color"), ("paper_data.substrate", "k.substrate")"#,
            "k.color",
            (W, H),
        );
        for y in 0..H {
            for x in 0..W {
                let c = input(&coverage, x, y);
                let p = img.pixel(x, y);
                for i in 0..3 {
                    close(p[i], c[i], &format!("{what}: colour at ({x}, {y})"));
                }
                let alpha = if opaque { 1.0 } else { c[3] };
                close(p[3], alpha, &format!("{what}: alpha at ({x}, {y})"));
            }
        }
    }
}

#[test]
fn granulation_never_brightens_on_paper_above_height_one() {
    // Roughness above 1 scales paper heights past 1. Eq. 5.5's factor (1 - h) must not turn
    // negative there: granulation only concentrates pigment (C^d with d >= 1 darkens).
    let dir = tempfile::tempdir().unwrap();
    let paper = |x: u32, _y: u32| [0.5, 0.5, 0.6 + 1.4 * x as f32 / (W - 1) as f32, 0.0];
    exr(dir.path(), "c", W, H, colour_ramp);
    exr(dir.path(), "paper", W, H, paper);
    let img = render(
        dir.path(),
        &["c", "paper"],
        r#""k": (kind: "pigment_application", params: {"pigment_density": 5.0, "substrate_color": [1.0, 1.0, 1.0]})"#,
        r#"("c.color", "k.color"), ("paper_data.substrate", "k.substrate")"#,
        "k.color",
        (W, H),
    );
    let mut above_one = 0;
    for y in 0..H {
        for x in 0..W {
            let c = input(&colour_ramp, x, y);
            let h = input(&paper, x, y)[2];
            let p = img.pixel(x, y);
            for i in 0..3 {
                assert!(
                    f64::from(p[i]) <= c[i] + 3e-3,
                    "granulation brightened ({x}, {y}) channel {i} at height {h:.2}: {} > {}",
                    p[i],
                    c[i]
                );
                if h > 1.0 {
                    // Eq. 5.5 with (1 - h) floored at 0: d = 1, the colour is unchanged.
                    close(
                        p[i],
                        c[i],
                        &format!("peak above 1 at ({x}, {y}) channel {i}"),
                    );
                }
            }
            above_one += usize::from(h > 1.0);
        }
    }
    assert!(above_one > 100, "{above_one} pixels above height 1");
}

#[test]
fn substrate_lighting_is_equation_5_6() {
    // Eq. 5.6: I_d = 1 - d_s (1 - L . (r N)), written here with the angle between two
    // directions instead of a dot product of encoded vectors. Each pixel is a paper facet
    // whose normal leans `steep` away from the paper's normal, towards the screen azimuth
    // `facing` (0 right, 90 the top of the image). Its inclinations are the facet's slopes
    // in the normal-map layout: U = 0.5 + slope to the right / 2, V = 0.5 + slope up / 2
    // (docs/watercolor.md: V grows where the height grows downward, a facet facing up).
    // The roughness r is already in the inclinations (1 here).
    let dir = tempfile::tempdir().unwrap();
    let facet = |x: u32, y: u32| {
        let facing = (f64::from(x) * 15.0).to_radians();
        let steep = (f64::from(y) * 70.0 / f64::from(H - 1)).to_radians();
        let slope = steep.tan();
        [
            (0.5 + 0.5 * slope * facing.cos()) as f32,
            (0.5 + 0.5 * slope * facing.sin()) as f32,
            0.5,
            0.0,
        ]
    };
    exr(dir.path(), "c", W, H, colour_ramp);
    exr(dir.path(), "paper", W, H, facet);
    // Light bearings as MNPR's (sin θ, cos θ) reads them on a y-down screen: 0° from the
    // bottom, 90° from the right, 180° from the top, 270° from the left.
    for (bearing, tilt, shading) in [
        (135.0f64, 30.0f64, 0.7),
        (250.0, 60.0, 1.0),
        (180.0, 45.0, 0.5),
    ] {
        let img = render(
            dir.path(),
            &["c", "paper"],
            &format!(
                r#""k": (kind: "substrate_lighting", params: {{"shading": {shading}, "light_direction": {bearing}, "light_tilt": {tilt}}})"#
            ),
            r#"("c.color", "k.color"), ("paper_data.substrate", "k.substrate")"#,
            "k.color",
            (W, H),
        );
        // The light's screen azimuth in the facets' convention (0 right, 90 top).
        let light_azimuth = (bearing - 90.0).to_radians();
        let elevation = tilt.to_radians();
        let (mut lit_facets, mut turned_away) = (0, 0);
        for y in 0..H {
            for x in 0..W {
                // The facet as the GPU got it (f16): back from slopes to angles.
                let s = input(&facet, x, y);
                let (right, up) = (2.0 * (s[0] - 0.5), 2.0 * (s[1] - 0.5));
                let steep = right.hypot(up).atan();
                let facing = up.atan2(right);
                // Spherical law of cosines: the angle between the facet normal (polar angle
                // `steep`) and the light (polar angle 90° - tilt).
                let cos_angle = elevation.sin() * steep.cos()
                    + elevation.cos() * steep.sin() * (facing - light_azimuth).cos();
                // Faces turned away from the light get no negative light (docs).
                let received = cos_angle.max(0.0);
                if cos_angle > 0.0 {
                    lit_facets += 1;
                } else {
                    turned_away += 1;
                }
                let i_d = 1.0 - shading * (1.0 - received);
                let c = input(&colour_ramp, x, y);
                let p = img.pixel(x, y);
                for i in 0..3 {
                    close(
                        p[i],
                        c[i] * i_d,
                        &format!("eq. 5.6 (bearing {bearing}°) at ({x}, {y}) channel {i}"),
                    );
                }
            }
        }
        assert!(
            lit_facets > 50 && turned_away > 5,
            "{lit_facets} lit, {turned_away} turned away"
        );
    }
}

#[test]
fn edge_darkening_is_c_to_the_one_plus_e_d() {
    // Thesis 5.2.1: the blurred edges E_b, amplified by the global edge darkening value and
    // the painted edge intensity I_e, are the density E_d that darkens the colour through
    // the colour transmittance model, C_dark = C^(1 + E_d). The intensity control maps as
    // MNPR's W5 (mnpr_pipelines.md) states: -1 and below darken nothing, 0 is x1, +1 is x6,
    // linear in between; pixels of the paper's colour and bled pixels are not darkened
    // (fading in over a colour distance of 0.2, fading out by a bleeding mask of 1/3).
    let dir = tempfile::tempdir().unwrap();
    let edges = |x: u32, y: u32| {
        [
            0.0,
            x as f32 / (W - 1) as f32,
            0.0,
            if y % 4 == 3 { 0.2 } else { 0.0 },
        ]
    };
    let ctrl = |_x: u32, y: u32| [-1.5 + 2.5 * y as f32 / (H - 1) as f32, 0.0, 0.0, 0.0];
    exr(dir.path(), "c", W, H, colour_ramp);
    exr(dir.path(), "e", W, H, edges);
    exr(dir.path(), "ctrl", W, H, ctrl);
    let (global, paper) = (1.5, [0.9, 0.1, 0.5]);
    let img = render(
        dir.path(),
        &["c", "e", "ctrl"],
        r#""k": (kind: "edge_darkening", params: {"intensity": 1.5, "substrate_color": [0.9, 0.1, 0.5]})"#,
        r#"("c.color", "k.color"), ("e_data.edges", "k.edges"), ("ctrl_data.control", "k.edge_ctrl")"#,
        "k.color",
        (W, H),
    );
    let painted_intensity = |k: f64| {
        let (lo, hi) = if k < 0.0 {
            ((-1.0, 0.0), (0.0, 1.0))
        } else {
            ((0.0, 1.0), (1.0, 6.0))
        };
        let t = (k - lo.0) / (hi.0 - lo.0);
        (lo.1 + t * (hi.1 - lo.1)).max(0.0)
    };
    let mut partly_paper = 0;
    for y in 0..H {
        for x in 0..W {
            let c = input(&colour_ramp, x, y);
            let [_, blurred_edges, _, bleeding] = input(&edges, x, y);
            let from_paper = ((0..3).map(|i| (c[i] - paper[i]).powi(2)).sum::<f64>()).sqrt();
            let paper_fade = (from_paper / 0.2).min(1.0);
            partly_paper += usize::from(paper_fade < 1.0);
            let bled_fade = (1.0 - bleeding / (1.0 / 3.0)).max(0.0);
            let e_d = blurred_edges
                * global
                * painted_intensity(input(&ctrl, x, y)[0])
                * paper_fade
                * bled_fade;
            let p = img.pixel(x, y);
            for i in 0..3 {
                close(
                    p[i],
                    c[i].powf(1.0 + e_d),
                    &format!("C^(1+E_d) at ({x}, {y}) channel {i}"),
                );
            }
        }
    }
    assert!(
        partly_paper >= 4,
        "only {partly_paper} pixels near the paper colour"
    );
}

/// Two layers as in thesis figure 5.17: a vertical foreground bar (depth 0.2) over a
/// background (depth 0.8); `bar_bleeds` says which of the two carries the bleeding control.
fn two_layers(dir: &Path, bar_bleeds: bool) -> (TargetImage, Vec<[f64; 4]>) {
    let (w, h) = (32u32, 8u32);
    let bar = |x: u32| (14..18).contains(&x);
    let colour = move |x: u32, _y: u32| {
        if bar(x) {
            [0.1, 0.2, 0.9, 1.0]
        } else {
            [0.9, 0.2, 0.1, 1.0]
        }
    };
    let control = move |x: u32, _y: u32| {
        let c = if bar(x) == bar_bleeds { 1.0 } else { 0.0 };
        [0.0, 0.0, c, 0.0]
    };
    let depth = move |x: u32, _y: u32| {
        let d = if bar(x) { 0.2 } else { 0.8 };
        [d, d, d, 1.0]
    };
    exr(dir, "c", w, h, colour);
    exr(dir, "ctrl", w, h, control);
    exr(dir, "d", w, h, depth);
    let img = render(
        dir,
        &["c", "ctrl", "d"],
        r#""edges": (kind: "constant"), "k": (kind: "watercolor_filters", params: {"bleeding_radius": 6})"#,
        r#"("c.color", "k.color"), ("edges.mask", "k.edges"), ("d_data.depth", "k.depth"), ("ctrl_data.control", "k.abstraction_ctrl")"#,
        "k.bleeding",
        (w, h),
    );
    // Algorithm 2 in f64 (thesis::bleeding), from the colour with the control in alpha.
    let with_control = move |x: u32, y: u32| {
        let c = colour(x, y);
        [c[0], c[1], c[2], control(x, y)[2]]
    };
    let src = thesis::Image::of(w, h, &with_control);
    let depths = thesis::Image::of(w, h, &depth);
    let cpu = thesis::bleeding(&src, &depths, 6, 0.0002, false).px;
    let at = |i: usize| ((i as u32) % w, (i as u32) / w);
    for (i, expected) in cpu.iter().enumerate() {
        let (x, y) = at(i);
        let p = img.pixel(x, y);
        for c in 0..4 {
            close(
                p[c],
                expected[c],
                &format!("algorithm 2 at ({x}, {y}) channel {c}"),
            );
        }
    }
    (img, cpu)
}

#[test]
fn bleeding_does_not_leak_from_an_unbled_foreground() {
    let dir = tempfile::tempdir().unwrap();
    let (img, _) = two_layers(dir.path(), false);
    // The bar stays blue, and the bleeding background next to it takes none of its blue.
    for y in 0..8 {
        let bar = img.pixel(15, y);
        assert!(bar[2] > 0.85 && bar[0] < 0.15, "bar pixel {bar:?}");
        for x in [12, 13, 18, 19] {
            let bg = img.pixel(x, y);
            assert!(
                (bg[2] - 0.1).abs() < 0.01 && (bg[0] - 0.9).abs() < 0.01,
                "background at ({x}, {y}) took colour from the un-bled bar: {bg:?}"
            );
        }
    }
}

#[test]
fn a_bleeding_foreground_bleeds_into_and_from_an_unbled_background() {
    let dir = tempfile::tempdir().unwrap();
    let (img, _) = two_layers(dir.path(), true);
    for y in 0..8 {
        // The bar's blue spreads over the background beside it…
        let beside = img.pixel(13, y);
        assert!(beside[2] > 0.2, "no blue bled beside the bar: {beside:?}");
        // …and the bar takes the background's red in.
        let edge = img.pixel(14, y);
        assert!(edge[0] > 0.2, "the bar took no red: {edge:?}");
        // Beyond the radius nothing changes.
        let far = img.pixel(2, y);
        assert!(
            (far[2] - 0.1).abs() < 0.01,
            "far background changed: {far:?}"
        );
    }
}

/// Two washes side by side: yellow left of `boundary`, blue from it on.
fn yellow_meets_blue(x: u32, boundary: f32) -> [f32; 4] {
    if (x as f32) < boundary {
        [0.9, 0.8, 0.05, 1.0]
    } else {
        [0.05, 0.1, 0.8, 1.0]
    }
}

#[test]
fn gap_width_is_the_art_directed_p_in_pixels_as_algorithm_1_states() {
    // Algorithm 1 (thesis 5.2): p in [-m, m] is the gap's width in pixels; the walk across
    // the edge stops when |p| < i. Yellow meets blue at x = 16; the direct edge (r) is the two
    // boundary pixels, the extended edge (b) a triangle m = 6 pixels wide either side. Row k
    // asks for a gap of k pixels (edge control b = -k / m).
    let dir = tempfile::tempdir().unwrap();
    let (w, m) = (32u32, 6u32);
    let rows = m;
    let boundary = 16.0f32;
    let colour = move |x: u32, _y: u32| yellow_meets_blue(x, boundary);
    let edges = move |x: u32, _y: u32| {
        let d = (x as f32 + 0.5 - boundary).abs();
        let direct = if d < 1.0 { 1.0 } else { 0.0 };
        [direct, 0.0, (1.0 - d / m as f32).max(0.0), 0.0]
    };
    // A little over k pixels: the control is stored in f16, where k / 6 rounds below k.
    let ctrl = move |_x: u32, y: u32| [0.0, 0.0, -((y + 1) as f32 + 0.05) / m as f32, 0.0];
    exr(dir.path(), "c", w, rows, colour);
    exr(dir.path(), "e", w, rows, edges);
    exr(dir.path(), "ctrl", w, rows, ctrl);
    let img = render(
        dir.path(),
        &["c", "e", "ctrl"],
        r#""k": (kind: "gaps_overlaps", params: {"width": 6, "substrate_color": [1.0, 1.0, 1.0]})"#,
        r#"("c.color", "k.color"), ("e_data.edges", "k.edges"), ("ctrl_data.control", "k.edge_ctrl")"#,
        "k.color",
        (w, rows),
    );
    // The thesis' pseudo-code, line by line, on the same inputs.
    let gap_expected = |x: u32, y: u32| -> bool {
        let e = input(&edges, x, y);
        let p = input(&ctrl, x, y)[2] * f64::from(m);
        if e[2] <= 0.2 || p.abs() <= 0.1 {
            return false;
        }
        if e[0] > 0.7 {
            return true;
        }
        // The gradient of the extended edge points at the boundary.
        let step: i64 = if (x as f32) < boundary { 1 } else { -1 };
        let here = input(&colour, x, y);
        for i in 1..=i64::from(m) {
            if p.abs() < i as f64 {
                break;
            }
            let xn = (i64::from(x) + i * step).clamp(0, i64::from(w) - 1) as u32;
            let other = input(&colour, xn, y);
            let diff = (0..4)
                .map(|c| (other[c] - here[c]).powi(2))
                .sum::<f64>()
                .sqrt();
            if diff > 0.5 {
                return true;
            }
        }
        false
    };
    for y in 0..rows {
        let mut width = 0;
        for x in 0..w {
            let px = img.pixel(x, y);
            let is_gap = (0..3).all(|c| (f64::from(px[c]) - 1.0).abs() < 3e-3);
            assert_eq!(
                is_gap,
                gap_expected(x, y),
                "row {y} (p = -{}) pixel {x}: gap {is_gap}",
                y + 1
            );
            width += usize::from(is_gap && x < 16);
        }
        // Up to where the extended edge ends (0.2 of the band: 4.8 px), the gap is |p| wide.
        assert_eq!(width, (y as usize + 1).min(5), "gap width in row {y}");
    }
}

#[test]
fn gaps_and_overlaps_mix_at_overlaps_and_show_the_paper_at_gaps() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (32u32, 16u32);
    let boundary = 16.0f32;
    // Yellow meets blue; the edge band is a triangle three pixels wide either side.
    let colour = move |x: u32, _y: u32| yellow_meets_blue(x, boundary);
    let edges = move |x: u32, _y: u32| {
        let d = (x as f32 + 0.5 - boundary).abs();
        [0.0, 0.0, (1.0 - d / 3.0).max(0.0), 0.0]
    };
    // Top half overlaps (+1), bottom half gaps (-1).
    let ctrl = move |_x: u32, y: u32| [0.0, 0.0, if y < h / 2 { 1.0 } else { -1.0 }, 0.0];
    exr(dir.path(), "c", w, h, colour);
    exr(dir.path(), "e", w, h, edges);
    exr(dir.path(), "ctrl", w, h, ctrl);
    let img = render(
        dir.path(),
        &["c", "e", "ctrl"],
        r#""k": (kind: "gaps_overlaps", params: {"width": 3, "substrate_color": [1.0, 0.97, 0.9]})"#,
        r#"("c.color", "k.color"), ("e_data.edges", "k.edges"), ("ctrl_data.control", "k.edge_ctrl")"#,
        "k.color",
        (w, h),
    );
    // Overlap: the yellow pixel at the boundary mixes with the blue across it into a green.
    let o = img.pixel(15, 3);
    assert!(
        o[1] > o[0] && o[1] > o[2],
        "overlap of yellow and blue is not green: {o:?}"
    );
    // Gap: the pixels at the boundary show the paper.
    for x in [15, 16] {
        let g = img.pixel(x, 12);
        for (c, paper) in [1.0, 0.97, 0.9].iter().enumerate() {
            close(g[c], *paper, &format!("gap at ({x}, 12) channel {c}"));
        }
    }
    // Away from the edge both washes are untouched.
    for y in [3, 12] {
        let left = img.pixel(4, y);
        let right = img.pixel(28, y);
        close(left[0], f16(0.9), "left wash");
        close(right[2], f16(0.8), "right wash");
    }
}

#[test]
fn zero_controls_and_neutral_globals_leave_the_image_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    exr(dir.path(), "c", W, H, colour_ramp);
    let zero = r#""zero": (kind: "constant", params: {"value": [0.0, 0.0, 0.0, 0.0]}), "flat": (kind: "constant", params: {"value": [0.5, 0.5, 0.5, 0.0]})"#;
    // Each node with zero control maps (and the global that has no neutral control value
    // turned off) returns its input.
    let cases = [
        (
            r#""k": (kind: "pigment_density")"#,
            r#"("c.color", "k.color"), ("zero.control", "k.pigment_ctrl")"#,
            "k.color",
        ),
        (
            r#""k": (kind: "pigment_application", params: {"pigment_density": 0.0})"#,
            r#"("c.color", "k.color"), ("zero.substrate", "k.substrate"), ("zero.control", "k.pigment_ctrl")"#,
            "k.color",
        ),
        (
            r#""k": (kind: "edge_darkening")"#,
            r#"("c.color", "k.color"), ("zero.edges", "k.edges"), ("zero.control", "k.edge_ctrl")"#,
            "k.color",
        ),
        (
            r#""k": (kind: "gaps_overlaps")"#,
            r#"("c.color", "k.color"), ("zero.edges", "k.edges"), ("zero.control", "k.edge_ctrl")"#,
            "k.color",
        ),
        (
            r#""k": (kind: "watercolor_filters")"#,
            r#"("c.color", "k.color"), ("zero.mask", "k.edges"), ("zero.depth", "k.depth"), ("zero.control", "k.abstraction_ctrl"), ("zero.control", "k.edge_ctrl")"#,
            "k.bleeding",
        ),
        (
            r#""f": (kind: "watercolor_filters"), "k": (kind: "bleeding_blend")"#,
            r#"("c.color", "f.color"), ("zero.mask", "f.edges"), ("zero.depth", "f.depth"), ("c.color", "k.color"), ("f.bleeding", "k.bleeding")"#,
            "k.color",
        ),
        (
            r#""k": (kind: "substrate_distortion")"#,
            r#"("c.color", "k.color"), ("zero.depth", "k.depth"), ("flat.substrate", "k.substrate"), ("zero.control", "k.substrate_ctrl")"#,
            "k.color",
        ),
    ];
    for (nodes, links, target) in cases {
        let img = render(
            dir.path(),
            &["c"],
            &format!("{zero}, {nodes}"),
            links,
            target,
            (W, H),
        );
        for y in 0..H {
            for x in 0..W {
                let c = input(&colour_ramp, x, y);
                let p = img.pixel(x, y);
                for i in 0..3 {
                    close(p[i], c[i], &format!("{nodes} at ({x}, {y}) channel {i}"));
                }
            }
        }
    }
}

fn watercolor_plan(tier: atelier::compile::Tier) -> atelier::compile::Plan {
    let project = common::project();
    let loaded = project.load_graph("graphs/watercolor.ron").unwrap();
    let request = atelier::compile::Request {
        width: 256,
        height: 256,
        tier,
        ..Default::default()
    };
    atelier::compile::compile(&loaded.graph, &project.registry, &request).unwrap()
}

#[test]
fn the_graph_runs_mnprs_watercolor_passes_in_order() {
    let plan = watercolor_plan(atelier::compile::Tier::Final);
    let kinds: Vec<String> = plan
        .passes
        .iter()
        .filter(|p| p.kind != "scene" && p.kind != "substrate")
        .map(|p| format!("{}/{}", p.kind, p.pass))
        .collect();
    // Thesis figure 6.25 / MNPR pipelines §3.W: adjust-load, edge detection, W1-W8, AA,
    // substrate lighting (pigment density and edge detection are independent; the compiler's
    // order puts density first).
    assert_eq!(
        kinds,
        [
            "npr_prep/main",
            "pigment_density/main",
            "edge_detect/main",
            "watercolor_filters/horizontal",
            "watercolor_filters/vertical",
            "bleeding_blend/main",
            "edge_darkening/main",
            "gaps_overlaps/main",
            "pigment_application/main",
            "substrate_distortion/main",
            "fxaa/main",
            "substrate_lighting/main",
        ]
    );
    assert!(plan.culled.is_empty() && plan.elided.is_empty());
}

#[test]
fn tiers_scale_and_refine_the_watercolor_filters() {
    let size_of = |plan: &atelier::compile::Plan, name: &str| {
        let r = plan
            .resources
            .iter()
            .find(|r| r.name == name)
            .unwrap_or_else(|| panic!("no resource {name}"));
        (r.width, r.height, r.format)
    };
    use atelier::compile::Tier;
    use atelier::registry::TargetFormat;
    let draft = watercolor_plan(Tier::Draft);
    assert_eq!(
        size_of(&draft, "filters.bleeding"),
        (128, 128, TargetFormat::Rgba16Float)
    );
    let reference = watercolor_plan(Tier::Reference);
    assert_eq!(
        size_of(&reference, "filters.bleeding_h#internal"),
        (256, 256, TargetFormat::Rgba32Float)
    );
    let filters = reference
        .passes
        .iter()
        .find(|p| p.node == "filters")
        .expect("filters pass");
    // full_2d is the last member of the uniform: u32 1 at the reference tier.
    let full_2d = &filters.uniform[16..20];
    assert_eq!(full_2d, 1u32.to_le_bytes());
}

#[test]
fn the_paper_colour_global_reaches_every_pass_that_fades_to_it() {
    let project = common::project();
    let loaded = project.load_graph("graphs/watercolor.ron").unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let paper = [0.8f32, 0.6, 0.3];
    let paper_value =
        atelier::graph::ParamValue::Vector(paper.iter().map(|v| f64::from(*v)).collect());
    let mut request = RenderRequest {
        width: 128,
        height: 128,
        ..Default::default()
    };
    request
        .exposed
        .insert("substrate_color".into(), paper_value.clone());
    let tinted = renderer.render(&project, &loaded, &request).unwrap();
    request.exposed.clear();
    request.exposed.insert(
        "substrate_shading".into(),
        atelier::graph::ParamValue::Number(0.0),
    );
    let white = renderer.render(&project, &loaded, &request).unwrap();
    // Top-left corner: background paper. With shading 0 it is the paper colour itself (white
    // by default); tinted, it is the new colour under the same substrate lighting.
    let w = white.image.pixel(2, 2);
    assert!(w.iter().take(3).all(|v| (v - 1.0).abs() < 2e-3), "{w:?}");
    let t = tinted.image.pixel(2, 2);
    let lit = t[0] / paper[0];
    assert!((0.6..=1.0).contains(&lit), "paper lit by {lit}");
    for c in 0..3 {
        close(
            t[c],
            f64::from(paper[c] * lit),
            &format!("paper colour channel {c}"),
        );
    }
    // The exposed parameter also reached the pigment passes: every node's uniform holds it.
    let plan = renderer
        .compile(
            &project,
            &loaded,
            &RenderRequest {
                exposed: [("substrate_color".to_string(), paper_value)].into(),
                ..request.clone()
            },
        )
        .unwrap();
    let bytes: Vec<u8> = paper.iter().flat_map(|v| v.to_le_bytes()).collect();
    for node in ["prep", "density", "darken", "gaps", "application"] {
        let pass = plan.passes.iter().find(|p| p.node == node).unwrap();
        assert!(
            pass.uniform.windows(12).any(|w| w == bytes.as_slice()),
            "`{node}` did not get the paper colour"
        );
    }
}

#[test]
fn npr_preparation_adds_highlights_fades_into_the_atmosphere_and_normalizes_depth() {
    let dir = tempfile::tempdir().unwrap();
    let spec = |x: u32, y: u32| {
        let mask = if (x + y).is_multiple_of(7) { 0.0 } else { 1.0 };
        [0.1 * (x % 3) as f32, 0.05, 0.0, mask]
    };
    let depth = |x: u32, y: u32| {
        let d = 2.0 + 3.0 * x as f32 + 1.5 * y as f32;
        [d, d, d, 1.0]
    };
    exr(dir.path(), "c", W, H, colour_ramp);
    exr(dir.path(), "s", W, H, spec);
    exr(dir.path(), "d", W, H, depth);
    let nodes = r#""k": (kind: "npr_prep", params: {"depth_range": [10.0, 60.0], "saturation": 0.7, "contrast": 1.3, "brightness": 1.1, "substrate_color": [0.9, 0.8, 0.7], "atmosphere_tint": [0.6, 0.7, 0.9], "atmosphere_range": [20.0, 80.0]})"#;
    let links = r#"("c.color", "k.color"), ("s.color", "k.specular"), ("d_data.depth", "k.depth")"#;
    let color = render(
        dir.path(),
        &["c", "s", "d"],
        nodes,
        links,
        "k.color",
        (W, H),
    );
    let normalized = render(
        dir.path(),
        &["c", "s", "d"],
        nodes,
        links,
        "k.depth",
        (W, H),
    );
    let mix = |a: f64, b: f64, t: f64| a + (b - a) * t;
    for y in 0..H {
        for x in 0..W {
            let c = input(&colour_ramp, x, y);
            let s = input(&spec, x, y);
            let dist = input(&depth, x, y)[0];
            let mask = s[3];
            let mut rgb = [c[0] + s[0] * mask, c[1] + s[1] * mask, c[2] + s[2] * mask];
            let grey = luma(rgb);
            for v in rgb.iter_mut() {
                *v = mix(grey, *v, 0.7);
                *v = mix(0.5, *v, 1.3 * 0.5 + 0.5);
                *v = (*v + 1.1 - 1.0).clamp(0.0, 1.0);
            }
            let fog = ((dist - 20.0) / 60.0).clamp(0.0, 1.0);
            let tint = [0.6, 0.7, 0.9];
            let paper = [0.9, 0.8, 0.7];
            let p = color.pixel(x, y);
            for i in 0..3 {
                let expected = mix(paper[i], mix(rgb[i], tint[i], fog), mask);
                close(
                    p[i],
                    expected,
                    &format!("prep colour at ({x}, {y}) channel {i}"),
                );
            }
            close(p[3], mask, "prep alpha is the surface mask");
            let d = if mask > 0.0 {
                (dist - 10.0) / 50.0
            } else {
                1.0
            };
            close(
                normalized.pixel(x, y)[0],
                d,
                &format!("normalized depth at ({x}, {y})"),
            );
        }
    }
}

#[test]
fn edge_detection_is_the_rgbd_sobel_magnitude() {
    let dir = tempfile::tempdir().unwrap();
    let depth = |x: u32, y: u32| {
        let d = if x > 12 { 0.3 } else { 0.25 } + 0.001 * y as f32;
        [d, d, d, 1.0]
    };
    exr(dir.path(), "c", W, H, colour_ramp);
    exr(dir.path(), "d", W, H, depth);
    let img = render(
        dir.path(),
        &["c", "d"],
        r#""k": (kind: "edge_detect", params: {"depth_weight": 4.0})"#,
        r#"("c.color", "k.color"), ("d_data.depth", "k.depth")"#,
        "k.edges",
        (W, H),
    );
    let f = |x: i64, y: i64| -> [f64; 4] {
        let (x, y) = (
            x.clamp(0, i64::from(W) - 1) as u32,
            y.clamp(0, i64::from(H) - 1) as u32,
        );
        let c = input(&colour_ramp, x, y);
        [c[0], c[1], c[2], input(&depth, x, y)[0]]
    };
    for y in 0..i64::from(H) {
        for x in 0..i64::from(W) {
            let mut sum = 0.0;
            for i in 0..4 {
                let w = if i == 3 { 4.0 } else { 1.0 };
                let gh = f(x - 1, y - 1)[i] + 2.0 * f(x, y - 1)[i] + f(x + 1, y - 1)[i]
                    - f(x - 1, y + 1)[i]
                    - 2.0 * f(x, y + 1)[i]
                    - f(x + 1, y + 1)[i];
                let gv = f(x - 1, y - 1)[i] - f(x + 1, y - 1)[i] + 2.0 * f(x - 1, y)[i]
                    - 2.0 * f(x + 1, y)[i]
                    + f(x - 1, y + 1)[i]
                    - f(x + 1, y + 1)[i];
                sum += (w * gh).powi(2) + (w * gv).powi(2);
            }
            close(
                img.pixel(x as u32, y as u32)[0],
                sum.sqrt().min(1.0),
                &format!("Sobel at ({x}, {y})"),
            );
        }
    }
}
