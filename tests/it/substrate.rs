//! The papers: the generator's maps are periodic (seamless) and in [0, 1], the shipped files in
//! `assets/substrates/` are exactly what it makes, the rough paper has the statistics of MNPR's
//! scanned paper (shipped as `mnpr_rough.jpg`), cold press and smooth are progressively
//! shallower, and the `substrate` node reads the scan in MNPR's channel layout.

use crate::common;

use atelier::substrate::{CANVAS_THREADS, Paper, RELIEF, generate, raw_height};
use common::synthetic::{close, f16, render};

/// Nearest-rank percentile of unsorted values.
fn percentile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[(q * (v.len() - 1) as f64).round() as usize]
}

/// 1st, 50th and 99th percentile.
fn spread(values: &[f64]) -> [f64; 3] {
    [
        percentile(values, 0.01),
        percentile(values, 0.5),
        percentile(values, 0.99),
    ]
}

/// A square map, row-major, read with wrapping.
struct Map {
    n: usize,
    values: Vec<f64>,
}

impl Map {
    fn at(&self, x: i64, y: i64) -> f64 {
        let n = self.n as i64;
        self.values[(y.rem_euclid(n) * n + x.rem_euclid(n)) as usize]
    }

    /// Central differences along x and along y (half the step across two texels).
    fn slopes(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.n as i64;
        let texels = || (0..n).flat_map(move |y| (0..n).map(move |x| (x, y)));
        (
            texels()
                .map(|(x, y)| 0.5 * (self.at(x + 1, y) - self.at(x - 1, y)))
                .collect(),
            texels()
                .map(|(x, y)| 0.5 * (self.at(x, y + 1) - self.at(x, y - 1)))
                .collect(),
        )
    }
}

/// A shipped generated paper's height map.
fn shipped(paper: Paper) -> Map {
    let path = common::root().join(format!("assets/substrates/{}.png", paper.name()));
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .into_luma16();
    assert_eq!(img.width(), img.height(), "{} is square", path.display());
    Map {
        n: img.width() as usize,
        values: img.pixels().map(|p| f64::from(p.0[0]) / 65535.0).collect(),
    }
}

/// MNPR's scanned paper as stored: R, G, B in [0, 1].
fn scan() -> (usize, [Vec<f64>; 3]) {
    let path = common::root().join("assets/substrates/mnpr_rough.jpg");
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .into_rgb8();
    assert_eq!(img.width(), img.height(), "the scan is square");
    let channel =
        |c: usize| -> Vec<f64> { img.pixels().map(|p| f64::from(p.0[c]) / 255.0).collect() };
    (img.width() as usize, [channel(0), channel(1), channel(2)])
}

/// The `substrate` node's default relief, from its descriptor.
fn node_relief() -> f64 {
    let project = common::project();
    let kind = project
        .registry
        .get("substrate")
        .expect("the substrate kind");
    kind.desc
        .params
        .iter()
        .find(|p| p.name == "relief")
        .and_then(|p| p.default.as_f64())
        .expect("substrate has a numeric relief")
}

/// Height, U and V percentiles of a height map as the node derives them at `relief`
/// (U = 0.5 - relief dH/dx, V = 0.5 + relief dH/dy, rows downward: MNPR's layout).
fn derived(map: &Map, relief: f64) -> [[f64; 3]; 3] {
    let (dx, dy) = map.slopes();
    let u: Vec<f64> = dx.iter().map(|d| 0.5 - relief * d).collect();
    let v: Vec<f64> = dy.iter().map(|d| 0.5 + relief * d).collect();
    [spread(&map.values), spread(&u), spread(&v)]
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        ab += (x - ma) * (y - mb);
        aa += (x - ma) * (x - ma);
        bb += (y - mb) * (y - mb);
    }
    ab / (aa * bb).sqrt()
}

#[test]
fn papers_are_periodic_and_stay_in_range() {
    for paper in Paper::ALL {
        // Seamless: the height one period away is the same height, everywhere.
        for i in 0..200 {
            let u = (f64::from(i) * 0.618_034).fract();
            let v = (f64::from(i) * 0.414_214).fract();
            let h = raw_height(paper, u, v, 3);
            for (du, dv) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (1.0, -1.0)] {
                let g = raw_height(paper, u + du, v + dv, 3);
                assert!(
                    (h - g).abs() < 1e-9,
                    "{}: height at ({u}, {v}) is {h} but {g} one period away",
                    paper.name()
                );
            }
            // Not trivially periodic: part of a period away the paper differs.
            let half = raw_height(paper, u + 0.371, v + 0.13, 3);
            assert!((h - half).abs() > 0.0, "{} is constant", paper.name());
        }
        let map = generate(paper, 128, 3);
        assert!(map.height.iter().all(|h| (0.0..=1.0).contains(h)));
        let (lo, hi) = map
            .height
            .iter()
            .fold((1.0f64, 0.0f64), |(lo, hi), h| (lo.min(*h), hi.max(*h)));
        assert!(hi - lo > 0.15, "{}: height range {lo}..{hi}", paper.name());
    }
}

#[test]
fn rough_paper_is_deeper_and_steeper_than_cold_press_than_smooth() {
    let relief = node_relief();
    let width = |s: [f64; 3]| s[2] - s[0];
    let measure = |p: Paper| derived(&shipped(p), relief).map(width);
    let (rough, cold, smooth) = (
        measure(Paper::Rough),
        measure(Paper::ColdPress),
        measure(Paper::Smooth),
    );
    for (i, what) in ["height", "U inclination", "V inclination"]
        .iter()
        .enumerate()
    {
        assert!(
            rough[i] > cold[i] + 0.01 && cold[i] > smooth[i] + 0.01,
            "{what}, 1st to 99th percentile: rough {:.3}, cold press {:.3}, smooth {:.3}",
            rough[i],
            cold[i],
            smooth[i]
        );
    }
}

#[test]
fn rough_paper_has_the_scanned_papers_percentiles() {
    let (_, [r, g, b]) = scan();
    let scanned = [spread(&b), spread(&r), spread(&g)];
    // The file is the one the reference README measured (blue 1st / 99th: 0.259 / 0.745).
    assert!(
        (scanned[0][0] - 0.259).abs() < 0.005 && (scanned[0][2] - 0.745).abs() < 0.005,
        "scan height percentiles {:?}",
        scanned[0]
    );
    let relief = node_relief();
    assert_eq!(
        relief, RELIEF,
        "the node's default relief is the calibration's"
    );
    let rough = derived(&shipped(Paper::Rough), relief);
    for (i, what) in ["height", "U", "V"].iter().enumerate() {
        for (k, q) in ["1st", "50th", "99th"].iter().enumerate() {
            assert!(
                (rough[i][k] - scanned[i][k]).abs() <= 0.02,
                "{what} {q} percentile: rough paper {:.3}, MNPR's scan {:.3}",
                rough[i][k],
                scanned[i][k]
            );
        }
    }
}

#[test]
fn the_scan_stores_u_v_and_height_in_mnprs_layout() {
    let (n, [r, g, b]) = scan();
    let height = Map { n, values: b };
    let (dx, dy) = height.slopes();
    let minus_dx: Vec<f64> = dx.iter().map(|d| -d).collect();
    // R is the U inclination, rising where the height falls to the right; G the V
    // inclination, rising where it rises downward; each crossed with the other axis is weak.
    let (ru, gv) = (correlation(&r, &minus_dx), correlation(&g, &dy));
    let (rv, gu) = (correlation(&r, &dy), correlation(&g, &minus_dx));
    assert!(
        ru > 0.6 && gv > 0.6,
        "R ~ -dB/dx: {ru:.3}, G ~ dB/dy: {gv:.3}"
    );
    assert!(
        rv.abs() < 0.25 && gu.abs() < 0.25,
        "R ~ dB/dy: {rv:.3}, G ~ -dB/dx: {gu:.3}"
    );
    for (name, c) in [("R", &r), ("G", &g)] {
        let median = percentile(c, 0.5);
        assert!(
            (median - 0.5).abs() < 0.01,
            "{name} is centred at 0.5: {median}"
        );
    }
    // The node's default relief turns the scan's own height into its stored inclinations
    // (1st to 99th percentile within 10 %).
    let relief = node_relief();
    let width = |v: &[f64]| percentile(v, 0.99) - percentile(v, 0.01);
    for (name, stored, slope) in [("U", &r, &minus_dx), ("V", &g, &dy)] {
        let ratio = width(stored) / (relief * width(slope));
        assert!(
            (ratio - 1.0).abs() < 0.1,
            "{name}: stored / derived at relief {relief}: {ratio:.3}"
        );
    }
}

#[test]
fn the_substrate_node_reads_the_scan_bilinear_and_repeating() {
    let (n, [r, g, b]) = scan();
    let texel = |c: &Vec<f64>, x: i64, y: i64| {
        let w = n as i64;
        f16(c[(y.rem_euclid(w) * w + x.rem_euclid(w)) as usize])
    };
    let graphs = common::root().join("graphs");
    let paper = r#""paper": "../assets/substrates/mnpr_rough.jpg", "encoding": 1"#;
    // Scale 1, roughness 0.5: one texel per pixel, every channel scaled about 0.5 (eq. 5.2).
    let (w, h) = (40u32, 24u32);
    let img = render(
        &graphs,
        &[],
        &format!(r#""k": (kind: "substrate", params: {{{paper}, "roughness": 0.5}})"#),
        "",
        "k.substrate",
        (w, h),
    );
    for y in 0..h {
        for x in 0..w {
            let p = img.pixel(x, y);
            for (c, channel) in [&r, &g, &b].into_iter().enumerate() {
                let s = texel(channel, i64::from(x), i64::from(y));
                close(
                    p[c],
                    (s - 0.5) * 0.5 + 0.5,
                    &format!("channel {c} at ({x}, {y})"),
                );
            }
        }
    }
    // Scale 2 and an offset of a quarter turn back: a pixel centre falls between texels
    // (bilinear), and the paper repeats past its edge.
    let img = render(
        &graphs,
        &[],
        &format!(
            r#""k": (kind: "substrate", params: {{{paper}, "scale": 2.0, "offset": [-0.25, 0.0]}})"#
        ),
        "",
        "k.substrate",
        (w, h),
    );
    let shift = 0.75 * n as f64;
    for y in 0..h {
        for x in 0..w {
            // Texel position of the pixel centre, then the texel-centre lattice at -0.5.
            let px = (f64::from(x) + 0.5) / 2.0 + shift - 0.5;
            let py = (f64::from(y) + 0.5) / 2.0 - 0.5;
            let (x0, y0) = (px.floor(), py.floor());
            let (fx, fy) = (px - x0, py - y0);
            let (x0, y0) = (x0 as i64, y0 as i64);
            let p = img.pixel(x, y);
            for (c, channel) in [&r, &g, &b].into_iter().enumerate() {
                let t = |dx: i64, dy: i64| texel(channel, x0 + dx, y0 + dy);
                let top = t(0, 0) + (t(1, 0) - t(0, 0)) * fx;
                let bottom = t(0, 1) + (t(1, 1) - t(0, 1)) * fx;
                close(
                    p[c],
                    top + (bottom - top) * fy,
                    &format!("channel {c} at ({x}, {y}), scale 2"),
                );
            }
        }
    }
}

#[test]
fn the_canvas_is_a_plain_weave_of_long_irregular_threads() {
    let canvas = shipped(Paper::Canvas);
    let threads = CANVAS_THREADS;
    let k = canvas.n as f64 / threads as f64;
    assert!(
        (4.0..=10.0).contains(&k),
        "{k} texels a thread: a few pixels wide at substrate scale 1"
    );
    let at = |x: f64, y: f64| canvas.at(x.floor() as i64, y.floor() as i64);
    // Crossing (c, r) of warp thread c (running down) and weft thread r (across). Plain weave:
    // the warp is on top where c + r is even. A thread on top is rounded across itself and
    // flat along itself, so the height drops faster across it than along it.
    let mut agree = 0usize;
    let mut top = vec![vec![0.0; threads as usize]; threads as usize];
    for r in 0..threads {
        for c in 0..threads {
            let (x, y, d) = ((c as f64 + 0.5) * k, (r as f64 + 0.5) * k, 0.3 * k);
            let centre = at(x, y);
            let drop_x = 2.0 * centre - at(x - d, y) - at(x + d, y);
            let drop_y = 2.0 * centre - at(x, y - d) - at(x, y + d);
            if (drop_x > drop_y) == ((c + r) % 2 == 0) {
                agree += 1;
            }
            top[r as usize][c as usize] = centre;
        }
    }
    let share = agree as f64 / (threads * threads) as f64;
    assert!(
        share > 0.8,
        "{share:.3} of the crossings follow the plain weave"
    );
    // Long threads: the height of a warp thread's floats, two crossings apart along it (its
    // slubs and own thickness), is correlated; that of neighbouring warp threads over the same
    // weft is not. Likewise for the weft. Embossed dots or a uniform weave would show neither.
    let n = threads as usize;
    for (name, warp) in [("warp", true), ("weft", false)] {
        let (mut a, mut b, mut c, mut d) = (vec![], vec![], vec![], vec![]);
        for r in 0..n {
            for col in 0..n {
                if ((col + r) % 2 == 0) != warp {
                    continue;
                }
                let here = top[r][col];
                let (along, across) = if warp {
                    (top[(r + 2) % n][col], top[r][(col + 2) % n])
                } else {
                    (top[r][(col + 2) % n], top[(r + 2) % n][col])
                };
                a.push(here);
                b.push(along);
                c.push(here);
                d.push(across);
            }
        }
        let (c_along, c_across) = (correlation(&a, &b), correlation(&c, &d));
        assert!(
            c_along > 0.4 && c_across.abs() < 0.2,
            "{name}: float heights two crossings apart along a thread correlate {c_along:.3}, \
             across threads {c_across:.3}"
        );
    }
}

#[test]
fn shipped_papers_are_the_generators_output() {
    for paper in Paper::ALL {
        let path = common::root().join(format!("assets/substrates/{}.png", paper.name()));
        let img = image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .into_luma16();
        assert!(img.width() >= 1024 && img.width() == img.height());
        let map = generate(paper, img.width(), 1);
        for (i, (file, generated)) in img.pixels().zip(&map.height).enumerate().step_by(61) {
            let expected = (generated.clamp(0.0, 1.0) * 65535.0).round() as u16;
            assert_eq!(
                file.0[0],
                expected,
                "{} texel {i}: regenerate with `cargo run --release --example generate_papers`",
                paper.name()
            );
        }
    }
}
