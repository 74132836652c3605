//! The paper generator: seamless height maps of watercolor papers (thesis 5.3, MNPR's
//! substrate textures), written as 16-bit greyscale PNGs to `assets/substrates/`.
//!
//! Every feature is built from periodic gradient noise whose lattice wraps at the map's size,
//! so the maps tile without seams: the texel right of the last column is the first column.
//! The `substrate` node derives the U and V inclinations from the height on the GPU (at its
//! default relief, [`RELIEF`]). The watercolor papers are calibrated to MNPR's scanned paper
//! (`assets/substrates/mnpr_rough.jpg`): the rough paper has its height and inclination
//! percentiles, cold press and smooth are progressively shallower.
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
    /// Rough: large, deep tooth, with the statistics of MNPR's scanned default paper.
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

/// A value in [0, 1) from the hash, for offsets and per-thread constants.
fn unit(x: i64, y: i64, seed: u32) -> f64 {
    f64::from(hash(x, y, seed)) / (f64::from(u32::MAX) + 1.0)
}

/// Fractal sum of periodic noise: `octaves` octaves from `period` cells, each twice as fine and
/// `gain` times as strong. Each octave is shifted by its own fraction of the unit square: the
/// noise is zero on its lattice, and octaves sharing that lattice would show it as a faint grid
/// of lines (a whole-square shift keeps the sum periodic).
fn fbm(u: f64, v: f64, period: (i64, i64), octaves: u32, gain: f64, seed: u32) -> f64 {
    let mut sum = 0.0;
    let mut amp = 1.0;
    let mut norm = 0.0;
    for o in 0..octaves {
        let k = 1i64 << o;
        let s = seed.wrapping_add(o * 7919);
        let (du, dv) = (unit(i64::from(o), 1, s), unit(i64::from(o), 2, s));
        sum += amp * periodic_noise(u + du, v + dv, period.0 * k, period.1 * k, s);
        norm += amp;
        amp *= gain;
    }
    sum / norm
}

/// (u, v) displaced by up to about `amount` (in map units) by a smooth periodic field of
/// `cells` cells: the paper's features meander instead of lining up with the noise lattice.
fn meander(u: f64, v: f64, amount: f64, cells: i64, seed: u32) -> (f64, f64) {
    (
        u + amount * fbm(u, v, (cells, cells), 2, 0.5, seed ^ 0x91),
        v + amount * fbm(u, v, (cells, cells), 2, 0.5, seed ^ 0x93),
    )
}

/// Threads each way across the canvas map: 8 texels a thread at the shipped 1024², so at
/// substrate scale 1 a thread is 8 pixels wide at any render size, a coarse canvas whose weave
/// still reads at 480x270. Even, so the over and under of a plain weave wraps.
pub const CANVAS_THREADS: i64 = 128;

/// Irregularity of one thread along its length (`along` in map units, period 1): slubs (thick
/// and thin stretches, some ten crossings long) over a constant thickness of its own, so each
/// thread reads as one long line across many crossings. In about [-1.2, 1.2].
fn thread_thickness(thread: i64, along: f64, seed: u32) -> f64 {
    let s = hash(thread.rem_euclid(CANVAS_THREADS), 0x7f, seed);
    let slub = (2.0 * periodic_noise(0.25, along, 1, 12, s)
        + periodic_noise(0.25, along, 1, 48, s ^ 0x55))
        / 3.0;
    slub + 0.4 * (unit(thread.rem_euclid(CANVAS_THREADS), 0x11, seed) - 0.5)
}

/// The height of one thread at `across` (its position across the thread, 0..1 between its
/// neighbours' axes) and `phase` (along it, in threads: over a crossing thread where the cosine
/// is 1, under the next where it is -1), thickened or thinned by `thick`.
fn thread_height(across: f64, phase: f64, thick: f64) -> f64 {
    // A rounded cross-section that leaves a gap between neighbours (the canvas' holes); at
    // most half the spacing wide, so a thick thread meets its neighbour instead of being cut.
    // Parabolic rather than circular: a circle's vertical flanks would light as bright lines
    // along every weft thread and drown the warp's floats under a light from the top.
    let half_width = (0.42 * (1.0 + 0.5 * thick)).min(0.5);
    let q = (across - 0.5) / half_width;
    let section = (1.0 - q * q).max(0.0);
    // Flat-topped floats: a thread stays up along most of the crossing it passes over, so
    // the floats read as short lengths of thread rather than as round dots.
    let c = (std::f64::consts::PI * phase).cos();
    let level = 0.5 + 0.5 * c.signum() * c.abs().sqrt();
    // Under a crossing thread it sinks to a fifth of its height: the float ends are as steep
    // as the threads' flanks, so warp and weft read alike.
    section * (0.2 + 0.8 * level) * (1.0 + 0.9 * thick).max(0.2)
}

/// The un-normalized height of a paper at (u, v); periodic with period 1 in both, since every
/// lattice has a whole number of cells across the unit square and wraps there.
pub fn raw_height(paper: Paper, u: f64, v: f64, seed: u32) -> f64 {
    match paper {
        Paper::Rough => {
            // MNPR's scanned rough paper is a tooth of short bumps elongated along x: its
            // height decorrelates over ~10 texels along x and ~3 along y, and its V
            // inclination spreads ~1.8 times as far as U. Here: a tooth of 12.8 x 5.3-texel
            // cells (at 1024²) over a faint broad undulation, plus grain. Not meandered: a
            // meander draws the elongated tooth into long waves the scan does not have.
            let tooth = fbm(u, v, (80, 192), 2, 0.5, seed);
            let broad = fbm(u, v, (12, 16), 2, 0.5, seed ^ 0x51);
            let grain = fbm(u, v, (320, 512), 1, 0.5, seed ^ 0x77);
            tooth + 0.15 * broad + 0.2 * grain
        }
        Paper::ColdPress => {
            // Medium, rounder tooth (cells of 10.7 x 8 texels at 1024², meandering) with a
            // strong grain, so that charcoal and dry brush break up on it at its shallower
            // depth, and faint felt fibres: noise stretched along each axis (cells of ~10 x 1
            // lattice units) crossing each other.
            let (mu, mv) = meander(u, v, 1.0 / 128.0, 24, seed);
            let tooth = fbm(mu, mv, (96, 128), 2, 0.5, seed);
            let fibres_h = fbm(u, v, (24, 256), 2, 0.5, seed ^ 0x13);
            let fibres_v = fbm(u, v, (256, 24), 2, 0.5, seed ^ 0x29);
            let grain = fbm(u, v, (512, 512), 1, 0.5, seed ^ 0x3b);
            tooth + 0.1 * (fibres_h + fibres_v) + 0.2 * grain
        }
        Paper::Smooth => {
            // Hot-pressed: fine grain and faint fibres only.
            let grain = fbm(u, v, (160, 160), 2, 0.6, seed);
            let fibres = fbm(u, v, (48, 384), 1, 0.5, seed ^ 0x45);
            grain + 0.4 * fibres
        }
        Paper::Canvas => {
            // Plain weave: warp threads run down (one per column of thread cells), weft threads
            // across; the warp of column c passes over the weft of row r where c + r is even,
            // the weft over the warp where it is odd. The whole weave meanders a little, as
            // woven cloth does, and each thread has its own thickness and slubs along it.
            let n = CANVAS_THREADS as f64;
            let (mu, mv) = meander(u, v, 0.4 / n, 6, seed ^ 0x60);
            let (x, y) = (mu * n, mv * n);
            let (column, row) = (x.floor(), y.floor());
            let warp_thick = thread_thickness(column as i64, mv, seed ^ 0x1234);
            let weft_thick = thread_thickness(row as i64, mu, seed ^ 0x4321);
            let warp = thread_height(x - column, y - 0.5 - column, warp_thick);
            let weft = thread_height(y - row, x - 1.5 - row, weft_thick);
            let fibres = fbm(u, v, (512, 512), 1, 0.5, seed ^ 0x5d);
            warp.max(weft) + 0.04 * fibres
        }
    }
}

impl Paper {
    /// The 1st and 99th percentiles of the shipped map's height. Rough paper has those of
    /// MNPR's scanned rough paper (`assets/substrates/mnpr_rough.jpg`, blue channel:
    /// 0.259 and 0.745); cold press spans 70 % and smooth 37 % of its range, about 0.5. With
    /// the `substrate` node's default relief ([`RELIEF`]) the shapes above give the rough
    /// paper the scan's inclinations too, and cold press and smooth shallower ones.
    pub fn height_percentiles(self) -> (f64, f64) {
        match self {
            Paper::Rough => (0.259, 0.745),
            Paper::ColdPress => (0.33, 0.67),
            Paper::Smooth => (0.41, 0.59),
            Paper::Canvas => (0.32, 0.68),
        }
    }
}

/// The `substrate` node's default `relief`: the factor that turns a height map's central
/// differences into MNPR's inclinations. MNPR's scanned paper stores U and V next to its
/// height, and its U and V spread 1.36 and 1.46 times as far as `relief` 1 derives from its
/// own height (1st to 99th percentile): 1.4 makes a height map read like MNPR's papers.
pub const RELIEF: f64 = 1.4;

/// Generates a seamless paper height map of `size`² texels. The shapes are calibrated for the
/// shipped 1024² (the inclinations are per texel: a smaller map of the same paper is steeper).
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
    // Map the raw 1st and 99th percentiles onto the paper's (the shapes are about symmetric,
    // so the median lands near 0.5); the 1 % tails keep their shape up to the clamp.
    let mut sorted = raw.clone();
    sorted.sort_by(f64::total_cmp);
    let (lo, hi) = (percentile(&sorted, 0.01), percentile(&sorted, 0.99));
    let (low, high) = paper.height_percentiles();
    let scale = if hi > lo {
        (high - low) / (hi - lo)
    } else {
        0.0
    };
    let height = raw
        .iter()
        .map(|h| ((h - lo) * scale + low).clamp(0.0, 1.0))
        .collect();
    HeightMap { size: n, height }
}

/// The value at fraction `q` (0..=1) of sorted values (nearest rank); 0 for none.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = (q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64).round() as usize;
    sorted[i]
}

/// 1st, 50th and 99th percentile of one channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    pub p1: f64,
    pub p50: f64,
    pub p99: f64,
}

impl Spread {
    pub fn of(mut values: Vec<f64>) -> Spread {
        values.sort_by(f64::total_cmp);
        Spread {
            p1: percentile(&values, 0.01),
            p50: percentile(&values, 0.5),
            p99: percentile(&values, 0.99),
        }
    }

    /// 99th minus 1st percentile.
    pub fn width(&self) -> f64 {
        self.p99 - self.p1
    }
}

/// A paper's statistics as the `substrate` node sees it: height, and U and V inclinations as
/// it derives them (wrapped central differences times `relief`, centred at 0.5; U follows
/// -dH/dx, V +dH/dy with rows downward, MNPR's layout).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReliefStats {
    pub height: Spread,
    pub u: Spread,
    pub v: Spread,
}

pub fn relief_stats(map: &HeightMap, relief: f64) -> ReliefStats {
    let n = i64::from(map.size);
    let texels = || (0..n).flat_map(move |y| (0..n).map(move |x| (x, y)));
    ReliefStats {
        height: Spread::of(map.height.clone()),
        u: Spread::of(
            texels()
                .map(|(x, y)| 0.5 - relief * 0.5 * (map.at(x + 1, y) - map.at(x - 1, y)))
                .collect(),
        ),
        v: Spread::of(
            texels()
                .map(|(x, y)| 0.5 + relief * 0.5 * (map.at(x, y + 1) - map.at(x, y - 1)))
                .collect(),
        ),
    }
}

/// The 1st and 99th percentile of U as the `substrate` node derives it at `relief` (see
/// [`relief_stats`]).
pub fn inclination_percentiles(map: &HeightMap, relief: f64) -> (f64, f64) {
    let u = relief_stats(map, relief).u;
    (u.p1, u.p99)
}
