//! The paper generator: seamless height maps of watercolor papers (thesis 5.3, MNPR's
//! substrate textures), written as 16-bit greyscale PNGs to `assets/substrates/`.
//!
//! Every feature is built from periodic gradient noise whose lattice wraps at the map's size,
//! so the maps tile without seams: the texel right of the last column is the first column.
//! The `substrate` node derives the U and V inclinations from the height on the GPU.
//!
//! ```
//! use atelier::substrate::{Paper, generate};
//! let map = generate(Paper::ColdPress, 64, 7);
//! assert_eq!(map.height.len(), 64 * 64);
//! assert!(map.height.iter().all(|h| (0.0..=1.0).contains(h)));
//! ```

use std::path::Path;

/// The papers Atelier ships.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Paper {
    /// Rough: large, deep tooth (MNPR's default paper is of this kind).
    Rough,
    /// Cold-press (NOT): medium tooth with felt fibres.
    ColdPress,
    /// Hot-press (smooth): shallow, fine grain.
    Smooth,
    /// Plain-weave canvas for oil paint: threads over and under each other.
    Canvas,
}

impl Paper {
    pub const ALL: [Paper; 4] = [Paper::Rough, Paper::ColdPress, Paper::Smooth, Paper::Canvas];

    /// File stem in `assets/substrates/`.
    pub fn name(self) -> &'static str {
        match self {
            Paper::Rough => "rough",
            Paper::ColdPress => "cold_press",
            Paper::Smooth => "smooth",
            Paper::Canvas => "canvas",
        }
    }
}

/// A square height map in [0, 1], row-major, `size`² values.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightMap {
    pub size: u32,
    pub height: Vec<f64>,
}

impl HeightMap {
    pub fn at(&self, x: i64, y: i64) -> f64 {
        let n = i64::from(self.size);
        self.height[(y.rem_euclid(n) * n + x.rem_euclid(n)) as usize]
    }

    /// Writes the map as a 16-bit greyscale PNG.
    pub fn save_png(&self, path: &Path) -> Result<(), image::ImageError> {
        let pixels: Vec<u16> = self
            .height
            .iter()
            .map(|h| (h.clamp(0.0, 1.0) * 65535.0).round() as u16)
            .collect();
        let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(self.size, self.size, pixels)
            .ok_or_else(|| {
                image::ImageError::Parameter(image::error::ParameterError::from_kind(
                    image::error::ParameterErrorKind::DimensionMismatch,
                ))
            })?;
        img.save(path)
    }
}

fn hash(x: i64, y: i64, seed: u32) -> u32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297a_2d39);
    h ^ (h >> 15)
}

/// Gradient noise on a lattice of `px` × `py` cells that wraps at the unit square, in about
/// [-1, 1]. `u`, `v` in [0, 1).
fn periodic_noise(u: f64, v: f64, px: i64, py: i64, seed: u32) -> f64 {
    let x = u * px as f64;
    let y = v * py as f64;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (ix, iy) = (x0 as i64, y0 as i64);
    let grad = |cx: i64, cy: i64, dx: f64, dy: f64| {
        let a = f64::from(hash(cx.rem_euclid(px), cy.rem_euclid(py), seed)) / f64::from(u32::MAX)
            * std::f64::consts::TAU;
        a.cos() * dx + a.sin() * dy
    };
    let fade = |t: f64| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    let n00 = grad(ix, iy, fx, fy);
    let n10 = grad(ix + 1, iy, fx - 1.0, fy);
    let n01 = grad(ix, iy + 1, fx, fy - 1.0);
    let n11 = grad(ix + 1, iy + 1, fx - 1.0, fy - 1.0);
    let (sx, sy) = (fade(fx), fade(fy));
    let a = n00 + (n10 - n00) * sx;
    let b = n01 + (n11 - n01) * sx;
    (a + (b - a) * sy) * std::f64::consts::SQRT_2
}

/// Fractal sum of periodic noise: `octaves` octaves from `period` cells, each twice as fine and
/// `gain` times as strong.
fn fbm(u: f64, v: f64, period: (i64, i64), octaves: u32, gain: f64, seed: u32) -> f64 {
    let mut sum = 0.0;
    let mut amp = 1.0;
    let mut norm = 0.0;
    for o in 0..octaves {
        let k = 1i64 << o;
        sum += amp
            * periodic_noise(
                u,
                v,
                period.0 * k,
                period.1 * k,
                seed.wrapping_add(o * 7919),
            );
        norm += amp;
        amp *= gain;
    }
    sum / norm
}

/// The un-normalized height of a paper at (u, v); periodic with period 1 in both, since every
/// lattice has a whole number of cells across the unit square and wraps there.
pub fn raw_height(paper: Paper, u: f64, v: f64, seed: u32) -> f64 {
    match paper {
        Paper::Rough => {
            // Deep rounded tooth (the cells' ridges inverted into bumps) over a broad
            // undulation, plus a little grain.
            let tooth = 1.0 - fbm(u, v, (96, 96), 3, 0.5, seed).abs();
            let broad = fbm(u, v, (12, 12), 2, 0.5, seed ^ 0x51);
            let grain = fbm(u, v, (384, 384), 1, 0.5, seed ^ 0x77);
            0.65 * tooth * tooth + 0.25 * broad + 0.1 * grain
        }
        Paper::ColdPress => {
            // Medium tooth and felt fibres: noise stretched along each axis (cells of
            // 10 x 1 lattice units) crossing each other.
            let tooth = 1.0 - fbm(u, v, (160, 160), 2, 0.5, seed).abs();
            let fibres_h = fbm(u, v, (24, 256), 2, 0.5, seed ^ 0x13);
            let fibres_v = fbm(u, v, (256, 24), 2, 0.5, seed ^ 0x29);
            let grain = fbm(u, v, (512, 512), 1, 0.5, seed ^ 0x3b);
            0.55 * tooth + 0.15 * (fibres_h + fibres_v) + 0.15 * grain
        }
        Paper::Smooth => {
            // Hot-pressed: fine grain and faint fibres only.
            let grain = fbm(u, v, (256, 256), 2, 0.6, seed);
            let fibres = fbm(u, v, (48, 384), 1, 0.5, seed ^ 0x45);
            0.7 * grain + 0.3 * fibres
        }
        Paper::Canvas => {
            // Plain weave of 128 threads each way (8 px per thread at 1024): each thread is a
            // rounded profile across itself that rises over one crossing thread and dips
            // under the next; warp and weft are in opposite phase. The thread count is even,
            // so the weave wraps.
            const THREADS: f64 = 128.0;
            let (x, y) = (u * THREADS, v * THREADS);
            let (column, row) = (x.floor(), y.floor());
            let across_warp = (std::f64::consts::PI * (x - column)).sin();
            let across_weft = (std::f64::consts::PI * (y - row)).sin();
            let warp_level = 0.5 + 0.5 * (std::f64::consts::PI * (y + column)).cos();
            let weft_level = 0.5 - 0.5 * (std::f64::consts::PI * (x + row)).cos();
            let warp = across_warp.sqrt() * (0.55 + 0.45 * warp_level);
            let weft = across_weft.sqrt() * (0.55 + 0.45 * weft_level);
            let slub = fbm(u, v, (64, 64), 2, 0.5, seed ^ 0x5d);
            warp.max(weft) + 0.08 * slub
        }
    }
}

/// Generates a seamless paper height map of `size`² texels.
pub fn generate(paper: Paper, size: u32, seed: u32) -> HeightMap {
    let n = size.max(1);
    let mut raw = Vec::with_capacity((n * n) as usize);
    for y in 0..n {
        for x in 0..n {
            let u = f64::from(x) / f64::from(n);
            let v = f64::from(y) / f64::from(n);
            raw.push(raw_height(paper, u, v, seed));
        }
    }
    // Normalize to [0, 1] (robustly: 0.1 % tails clipped); smooth paper keeps a shallow range.
    let mut sorted = raw.clone();
    sorted.sort_by(f64::total_cmp);
    let lo = sorted[sorted.len() / 1000];
    let hi = sorted[sorted.len() - 1 - sorted.len() / 1000];
    let (center, span) = match paper {
        Paper::Rough => (0.5, 1.0),
        Paper::ColdPress => (0.5, 0.8),
        Paper::Smooth => (0.5, 0.4),
        Paper::Canvas => (0.5, 0.9),
    };
    let scale = if hi > lo { span / (hi - lo) } else { 0.0 };
    let mid = 0.5 * (lo + hi);
    let height = raw
        .iter()
        .map(|h| ((h - mid) * scale + center).clamp(0.0, 1.0))
        .collect();
    HeightMap { size: n, height }
}

/// Statistics of a map's inclinations as the `substrate` node derives them (central
/// differences times `relief`): the 1st and 99th percentile of U, centred at 0.5.
pub fn inclination_percentiles(map: &HeightMap, relief: f64) -> (f64, f64) {
    let mut u: Vec<f64> = (0..i64::from(map.size))
        .flat_map(|y| (0..i64::from(map.size)).map(move |x| (x, y)))
        .map(|(x, y)| 0.5 - relief * 0.5 * (map.at(x + 1, y) - map.at(x - 1, y)))
        .collect();
    u.sort_by(f64::total_cmp);
    (u[u.len() / 100], u[u.len() - 1 - u.len() / 100])
}
