//! Look measures of a stylized render: numbers that stand in for "does this read as its
//! medium" in tests and in the gallery (issue 16). They are proxies: an artist judges the
//! picture, these only catch a style that drifts far from its medium.
//!
//! Everything is computed on what a user sees, the 8-bit sRGB output (a PNG), and on the
//! scene's depth target (`--target scene.depth`), which says which pixels show an object. The
//! definitions follow `tools/look.py` of the shared reference tools exactly, so numbers printed
//! by either agree:
//!
//! - luma: Rec.709 weights (0.2126, 0.7152, 0.0722) applied to the sRGB-encoded values / 255;
//! - object pixels: depth below the background's, the background being the image's largest
//!   finite depth (the far plane), with a relative tolerance of 1e-6;
//! - coherency: the structure tensor of the luma (Gaussian σ 1 before `np.gradient`-style
//!   central differences, σ 3 integration, reflect padding), ((λ1 − λ2) / (λ1 + λ2))², averaged
//!   over the textured object pixels (tensor trace above its 25th percentile over the objects):
//!   brush strokes are anisotropic, grain and gravel are not;
//! - percentiles interpolate linearly between ranks (numpy's default).

use image::RgbImage;
use std::path::Path;

/// Rec.709 luma weights; they sum to 1, so a grey pixel's luma is its value.
const LUMA_WEIGHTS: [f64; 3] = [0.2126, 0.7152, 0.0722];
/// Gaussian σ (pixels) of the luma before differentiation.
const GRADIENT_SIGMA: f64 = 1.0;
/// Gaussian σ (pixels) over which the structure tensor is integrated.
const INTEGRATION_SIGMA: f64 = 3.0;
/// Object pixels whose tensor trace is at or below this percentile are flat (no texture to
/// be coherent or not) and left out of the coherency mean.
const TEXTURED_PERCENTILE: f64 = 25.0;
/// Luma below which an object pixel counts as dark.
const DARK_LUMA: f64 = 0.5;

#[derive(Debug, thiserror::Error)]
pub enum LookError {
    #[error("{path}: cannot read {what}: {why}")]
    Read {
        path: String,
        what: &'static str,
        why: String,
    },
    #[error("size mismatch: {what} is {got_w}x{got_h}, the depth target is {want_w}x{want_h}")]
    SizeMismatch {
        what: &'static str,
        got_w: u32,
        got_h: u32,
        want_w: u32,
        want_h: u32,
    },
    #[error("the depth target has {got} values per channel, {width}x{height} needs {want}")]
    DepthLength {
        width: u32,
        height: u32,
        got: usize,
        want: usize,
    },
    #[error(
        "no object pixels: every finite depth equals the background's ({background}); render \
         the depth with --target scene.depth of a scene that shows an object"
    )]
    NoObjectPixels { background: f32 },
    #[error("the image is {width}x{height} px: the measures need at least 2 px a side")]
    TooSmall { width: u32, height: u32 },
}

/// The scene's depth, one value per pixel, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthMap {
    pub width: u32,
    pub height: u32,
    pub depth: Vec<f32>,
}

impl DepthMap {
    /// Takes the first of every `channels` values, as a read-back target (RGBA, depth in every
    /// colour channel) or a multi-channel EXR stores it.
    pub fn from_interleaved(
        width: u32,
        height: u32,
        data: &[f32],
        channels: usize,
    ) -> Result<Self, LookError> {
        let channels = channels.max(1);
        let want = width as usize * height as usize;
        let got = data.len() / channels;
        if data.len() != want * channels {
            return Err(LookError::DepthLength {
                width,
                height,
                got,
                want,
            });
        }
        Ok(DepthMap {
            width,
            height,
            depth: data.iter().step_by(channels).copied().collect(),
        })
    }

    /// Reads the first channel of a float image (an EXR written by `render --target
    /// scene.depth`).
    pub fn read(path: &Path) -> Result<Self, LookError> {
        crate::files::check_regular(path, crate::files::MAX_BINARY_BYTES).map_err(|e| {
            LookError::Read {
                path: path.display().to_string(),
                what: "the depth target",
                why: e.to_string(),
            }
        })?;
        let img = image::open(path).map_err(|e| LookError::Read {
            path: path.display().to_string(),
            what: "the depth target",
            why: e.to_string(),
        })?;
        // An 8-bit file clamps depth to [0, 1], which turns everything beyond 1 scene unit
        // into background: only a float image (the EXR of the render) keeps the depth.
        if !matches!(
            img,
            image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
        ) {
            return Err(LookError::Read {
                path: path.display().to_string(),
                what: "the depth target",
                why: "not a float image; write the depth as EXR (`--target scene.depth -o \
                      depth.exr`)"
                    .to_string(),
            });
        }
        let rgba = img.to_rgba32f();
        Self::from_interleaved(rgba.width(), rgba.height(), rgba.as_raw(), 4)
    }
}

/// Which pixels show an object: depth below the background's.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectMask {
    pub width: u32,
    pub height: u32,
    /// The background depth: the largest finite depth of the target.
    pub background: f32,
    inside: Vec<bool>,
}

impl ObjectMask {
    /// Object pixels of a depth target. Non-finite depths are neither background nor object.
    pub fn from_depth(depth: &DepthMap) -> Result<Self, LookError> {
        let background = depth
            .depth
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(f32::NEG_INFINITY, f32::max);
        // The tolerance keeps the far plane's rounding (f16 or f32 targets) out of the mask.
        let limit = f64::from(background) - 1e-6 * f64::from(background).abs().max(1.0);
        let inside: Vec<bool> = depth
            .depth
            .iter()
            .map(|&d| d.is_finite() && f64::from(d) < limit)
            .collect();
        if !inside.contains(&true) {
            return Err(LookError::NoObjectPixels { background });
        }
        Ok(ObjectMask {
            width: depth.width,
            height: depth.height,
            background,
            inside,
        })
    }

    /// Whether pixel `index` (row-major) shows an object.
    pub fn contains(&self, index: usize) -> bool {
        self.inside.get(index).copied().unwrap_or(false)
    }

    /// Number of object pixels.
    pub fn count(&self) -> usize {
        self.inside.iter().filter(|&&b| b).count()
    }

    fn check_size(&self, what: &'static str, image: &RgbImage) -> Result<(), LookError> {
        if image.dimensions() != (self.width, self.height) {
            return Err(LookError::SizeMismatch {
                what,
                got_w: image.width(),
                got_h: image.height(),
                want_w: self.width,
                want_h: self.height,
            });
        }
        Ok(())
    }
}

/// The look measures of one render. Lumas and chroma are in [0, 1] of the 8-bit sRGB values.
#[derive(Debug, Clone, PartialEq)]
pub struct LookMeasures {
    /// Share of the image's pixels that show an object.
    pub object_frac: f64,
    /// 5th percentile of the object pixels' luma.
    pub obj_luma_p5: f64,
    /// Median of the object pixels' luma.
    pub obj_luma_p50: f64,
    /// Share of the object pixels with luma below 0.5.
    pub obj_dark_frac: f64,
    /// 1st percentile of the luma over the whole image.
    pub img_luma_p1: f64,
    /// Mean structure-tensor coherency of the luma over textured object pixels, in [0, 1];
    /// 0 when the objects have no texture at all.
    pub coherency: f64,
    /// Mean over the whole image of max(r, g, b) − min(r, g, b).
    pub chroma: f64,
    /// The darkest object pixel's luma.
    pub obj_luma_min: f64,
    /// Share of the object pixels exactly equal to the paper colour, when one is given.
    pub paper_frac: Option<f64>,
}

impl LookMeasures {
    /// Name and value of each measure, in the order `tools/look.py` prints them (then the
    /// measures it does not have).
    pub fn fields(&self) -> Vec<(&'static str, f64)> {
        let mut f = vec![
            ("object_frac", self.object_frac),
            ("obj_luma_p5", self.obj_luma_p5),
            ("obj_luma_p50", self.obj_luma_p50),
            ("obj_dark_frac", self.obj_dark_frac),
            ("img_luma_p1", self.img_luma_p1),
            ("coherency", self.coherency),
            ("chroma", self.chroma),
            ("obj_luma_min", self.obj_luma_min),
        ];
        if let Some(p) = self.paper_frac {
            f.push(("paper_frac", p));
        }
        f
    }
}

/// Reads an image file as 8-bit RGB (alpha dropped, as a viewer of the PNG on white would
/// not do, but as `look.py` does: the renders are opaque).
pub fn read_rgb8(path: &Path) -> Result<RgbImage, LookError> {
    crate::files::check_regular(path, crate::files::MAX_BINARY_BYTES).map_err(|e| {
        LookError::Read {
            path: path.display().to_string(),
            what: "the image",
            why: e.to_string(),
        }
    })?;
    let img = image::open(path).map_err(|e| LookError::Read {
        path: path.display().to_string(),
        what: "the image",
        why: e.to_string(),
    })?;
    Ok(img.to_rgb8())
}

/// Rec.709 luma of every pixel, rows top to bottom.
pub fn luma(image: &RgbImage) -> Vec<f64> {
    image
        .pixels()
        .map(|p| {
            (0..3)
                .map(|c| f64::from(p.0[c]) / 255.0 * LUMA_WEIGHTS[c])
                .sum()
        })
        .collect()
}

/// The `q`th percentile (0..=100) with linear interpolation between ranks (numpy's
/// default); `None` for no values.
pub fn percentile(values: &[f64], q: f64) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    percentile_of_sorted(&sorted, q)
}

fn percentile_of_sorted(sorted: &[f64], q: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    let rank = (q.clamp(0.0, 100.0) / 100.0) * last as f64;
    let lo = rank.floor() as usize;
    let hi = (lo + 1).min(last);
    let t = rank - lo as f64;
    Some(sorted[lo] + (sorted[hi] - sorted[lo]) * t)
}

/// Measures a render against its object mask; `paper` is the 8-bit sRGB paper colour whose
/// exact occurrences on objects are counted.
pub fn measure(
    image: &RgbImage,
    mask: &ObjectMask,
    paper: Option<[u8; 3]>,
) -> Result<LookMeasures, LookError> {
    mask.check_size("the image", image)?;
    let (width, height) = image.dimensions();
    if width < 2 || height < 2 {
        return Err(LookError::TooSmall { width, height });
    }
    let y = luma(image);
    let mut objects: Vec<f64> = (0..y.len())
        .filter(|&i| mask.contains(i))
        .map(|i| y[i])
        .collect();
    let n = objects.len();
    if n == 0 {
        return Err(LookError::NoObjectPixels {
            background: mask.background,
        });
    }
    let dark = objects.iter().filter(|&&v| v < DARK_LUMA).count();
    objects.sort_by(f64::total_cmp);
    let mut all = y.clone();
    all.sort_by(f64::total_cmp);
    let chroma = image
        .pixels()
        .map(|p| {
            let (hi, lo) = (p.0.iter().max(), p.0.iter().min());
            f64::from(hi.copied().unwrap_or(0) - lo.copied().unwrap_or(0)) / 255.0
        })
        .sum::<f64>()
        / y.len() as f64;
    let paper_frac = paper.map(|paper| {
        let on_paper = image
            .pixels()
            .enumerate()
            .filter(|(i, p)| mask.contains(*i) && p.0 == paper)
            .count();
        on_paper as f64 / n as f64
    });
    Ok(LookMeasures {
        object_frac: n as f64 / y.len() as f64,
        obj_luma_p5: percentile_of_sorted(&objects, 5.0).unwrap_or(0.0),
        obj_luma_p50: percentile_of_sorted(&objects, 50.0).unwrap_or(0.0),
        obj_dark_frac: dark as f64 / n as f64,
        img_luma_p1: percentile_of_sorted(&all, 1.0).unwrap_or(0.0),
        coherency: coherency(&y, width as usize, height as usize, mask),
        chroma,
        obj_luma_min: objects[0],
        paper_frac,
    })
}

/// Reads a render and its depth target and measures the render.
pub fn measure_files(
    image: &Path,
    depth: &Path,
    paper: Option<[u8; 3]>,
) -> Result<LookMeasures, LookError> {
    let mask = ObjectMask::from_depth(&DepthMap::read(depth)?)?;
    let rgb = read_rgb8(image)?;
    measure(&rgb, &mask, paper)
}

/// Mean absolute difference of two renders over the object pixels, averaged over R, G and B,
/// in [0, 1] of the 8-bit values (4/255 ≈ 0.0157 is a difference one sees).
pub fn mean_object_difference(
    a: &RgbImage,
    b: &RgbImage,
    mask: &ObjectMask,
) -> Result<f64, LookError> {
    mask.check_size("the first image", a)?;
    mask.check_size("the second image", b)?;
    let n = mask.count();
    if n == 0 {
        return Err(LookError::NoObjectPixels {
            background: mask.background,
        });
    }
    let total: u64 = a
        .pixels()
        .zip(b.pixels())
        .enumerate()
        .filter(|(i, _)| mask.contains(*i))
        .map(|(_, (p, q))| {
            (0..3)
                .map(|c| u64::from(p.0[c].abs_diff(q.0[c])))
                .sum::<u64>()
        })
        .sum();
    Ok(total as f64 / (3.0 * 255.0 * n as f64))
}

/// Mean coherency of the luma `y` (`width`×`height`, row-major) over textured object pixels.
pub fn coherency(y: &[f64], width: usize, height: usize, mask: &ObjectMask) -> f64 {
    let ys = blur(y, width, height, GRADIENT_SIGMA);
    let (gx, gy) = gradient(&ys, width, height);
    let product =
        |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(p, q)| p * q).collect() };
    let jxx = blur(&product(&gx, &gx), width, height, INTEGRATION_SIGMA);
    let jyy = blur(&product(&gy, &gy), width, height, INTEGRATION_SIGMA);
    let jxy = blur(&product(&gx, &gy), width, height, INTEGRATION_SIGMA);
    let trace: Vec<f64> = jxx.iter().zip(&jyy).map(|(a, b)| a + b).collect();
    let object_traces: Vec<f64> = (0..trace.len())
        .filter(|&i| mask.contains(i))
        .map(|i| trace[i])
        .collect();
    let Some(flat) = percentile(&object_traces, TEXTURED_PERCENTILE) else {
        return 0.0;
    };
    let (mut sum, mut count) = (0.0, 0usize);
    for i in (0..trace.len()).filter(|&i| mask.contains(i) && trace[i] > flat) {
        let tr = trace[i];
        // (λ1 − λ2) is the discriminant of the 2x2 tensor; the trace is λ1 + λ2.
        let disc = ((jxx[i] - jyy[i]).powi(2) + 4.0 * jxy[i] * jxy[i]).sqrt();
        sum += if tr > 1e-8 {
            (disc / tr.max(1e-12)).powi(2)
        } else {
            0.0
        };
        count += 1;
    }
    if count == 0 { 0.0 } else { sum / count as f64 }
}

/// Normalised Gaussian taps of radius round(3σ).
fn gaussian(sigma: f64) -> Vec<f64> {
    let r = (3.0 * sigma + 0.5) as i64;
    let taps: Vec<f64> = (-r..=r)
        .map(|x| (-((x * x) as f64) / (2.0 * sigma * sigma)).exp())
        .collect();
    let total: f64 = taps.iter().sum();
    taps.into_iter().map(|t| t / total).collect()
}

/// Index `i` (possibly outside 0..n) mirrored about the edge pixels without repeating them
/// (numpy's `reflect` padding: −1 → 1, n → n − 2), repeated for pads wider than the image.
fn reflect(i: i64, n: usize) -> usize {
    if n < 2 {
        return 0;
    }
    let period = 2 * (n as i64 - 1);
    let m = i.rem_euclid(period);
    (if m >= n as i64 { period - m } else { m }) as usize
}

/// Separable Gaussian blur with reflect padding: columns first, then rows.
fn blur(img: &[f64], width: usize, height: usize, sigma: f64) -> Vec<f64> {
    let taps = gaussian(sigma);
    let r = (taps.len() / 2) as i64;
    let mut vertical = vec![0.0; img.len()];
    for y in 0..height {
        for x in 0..width {
            vertical[y * width + x] = taps
                .iter()
                .enumerate()
                .map(|(k, t)| t * img[reflect(y as i64 + k as i64 - r, height) * width + x])
                .sum();
        }
    }
    let mut out = vec![0.0; img.len()];
    for y in 0..height {
        let row = &vertical[y * width..(y + 1) * width];
        for x in 0..width {
            out[y * width + x] = taps
                .iter()
                .enumerate()
                .map(|(k, t)| t * row[reflect(x as i64 + k as i64 - r, width)])
                .sum();
        }
    }
    out
}

/// Derivatives along x and y as `np.gradient` takes them: central differences inside,
/// one-sided at the borders. Needs 2 px a side.
fn gradient(img: &[f64], width: usize, height: usize) -> (Vec<f64>, Vec<f64>) {
    let at = |x: usize, y: usize| img[y * width + x];
    let diff = |before: f64, after: f64, i: usize, n: usize| {
        if i == 0 || i == n - 1 {
            after - before
        } else {
            0.5 * (after - before)
        }
    };
    let mut gx = vec![0.0; img.len()];
    let mut gy = vec![0.0; img.len()];
    for y in 0..height {
        for x in 0..width {
            let (x0, x1) = (x.saturating_sub(1), (x + 1).min(width - 1));
            let (y0, y1) = (y.saturating_sub(1), (y + 1).min(height - 1));
            gx[y * width + x] = diff(at(x0, y), at(x1, y), x, width);
            gy[y * width + x] = diff(at(x, y0), at(x, y1), y, height);
        }
    }
    (gx, gy)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w`×`h` depth target: the background at depth 100 where `object` is false, depth
    /// 10 where it is true.
    fn mask_where(w: u32, h: u32, object: impl Fn(u32, u32) -> bool) -> ObjectMask {
        let depth = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| if object(x, y) { 10.0 } else { 100.0 })
            .collect();
        ObjectMask::from_depth(&DepthMap {
            width: w,
            height: h,
            depth,
        })
        .unwrap()
    }

    fn grey(w: u32, h: u32, v: impl Fn(u32, u32) -> u8) -> RgbImage {
        RgbImage::from_fn(w, h, |x, y| image::Rgb([v(x, y); 3]))
    }

    /// Grey stripes of period 8 px running at `angle` (the gradient points along it).
    fn stripes(w: u32, h: u32, angle: f64) -> RgbImage {
        grey(w, h, |x, y| {
            let s = f64::from(x) * angle.cos() + f64::from(y) * angle.sin();
            (127.5 + 100.0 * (std::f64::consts::TAU * s / 8.0).sin()).round() as u8
        })
    }

    #[test]
    fn stripes_are_coherent() {
        // One object pixel row of background keeps the mask from being everything.
        let mask = mask_where(64, 64, |_, y| y > 0);
        // Stripes along x alone: J has no y terms, so λ2 = 0 and the coherency is exactly 1.
        let vertical = measure(&stripes(64, 64, 0.0), &mask, None).unwrap();
        assert!(
            (vertical.coherency - 1.0).abs() < 1e-9,
            "{}",
            vertical.coherency
        );
        for angle in [30.0f64, 75.0, 120.0] {
            let m = measure(&stripes(64, 64, angle.to_radians()), &mask, None).unwrap();
            assert!(m.coherency > 0.9, "{angle}°: coherency {}", m.coherency);
        }
    }

    #[test]
    fn white_noise_is_not_coherent() {
        // A 64-bit LCG (Knuth's MMIX constants): the top byte is uniform enough for noise.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut noise = RgbImage::new(96, 96);
        for p in noise.pixels_mut() {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            p.0 = [(state >> 56) as u8; 3];
        }
        let mask = mask_where(96, 96, |x, _| x > 0);
        let m = measure(&noise, &mask, None).unwrap();
        // Isotropic noise integrated over σ 3 leaves a small, chance anisotropy only.
        assert!(m.coherency < 0.2, "noise coherency {}", m.coherency);
    }

    #[test]
    fn a_flat_image_has_no_texture_and_zero_coherency() {
        let mask = mask_where(16, 16, |x, _| x < 8);
        let m = measure(&grey(16, 16, |_, _| 90), &mask, None).unwrap();
        assert_eq!(m.coherency, 0.0);
    }

    #[test]
    fn percentiles_interpolate_between_ranks() {
        // Sorted 0.1 0.2 0.3 0.4 0.5: rank of q is q/100 · 4.
        let v = [0.4, 0.1, 0.5, 0.3, 0.2];
        let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-12;
        assert!(close(percentile(&v, 50.0), 0.3));
        assert!(close(percentile(&v, 5.0), 0.1 + 0.2 * 0.1));
        assert!(close(percentile(&v, 25.0), 0.2));
        assert!(close(percentile(&v, 100.0), 0.5));
        assert!(close(percentile(&[1.0, 2.0, 3.0, 4.0], 25.0), 1.75));
        assert!(close(percentile(&[7.0], 1.0), 7.0));
        assert_eq!(percentile(&[], 50.0), None);
    }

    #[test]
    fn luma_percentiles_and_dark_share_of_object_pixels() {
        // 4x2: the top row is objects with grey levels 0, 51, 102, 204 (luma = level / 255
        // since the weights sum to 1), the bottom row is white background.
        let levels = [0u8, 51, 102, 204];
        let img = grey(4, 2, |x, y| if y == 0 { levels[x as usize] } else { 255 });
        let mask = mask_where(4, 2, |_, y| y == 0);
        let m = measure(&img, &mask, Some([255, 255, 255])).unwrap();
        let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() < 1e-12, "{what}: {a}");
        close(m.object_frac, 0.5, "object share");
        // Object lumas 0, 0.2, 0.4, 0.8: p5 at rank 0.15 → 0.03; p50 at rank 1.5 → 0.3.
        close(m.obj_luma_p5, 0.03, "p5");
        close(m.obj_luma_p50, 0.3, "p50");
        close(m.obj_dark_frac, 0.75, "dark share");
        close(m.obj_luma_min, 0.0, "min");
        // All lumas 0, 0.2, 0.4, 0.8, 1, 1, 1, 1: p1 at rank 0.07 → 0.014.
        close(m.img_luma_p1, 0.014, "image p1");
        close(m.chroma, 0.0, "grey chroma");
        assert_eq!(m.paper_frac, Some(0.0), "no object pixel is paper white");
    }

    #[test]
    fn chroma_and_paper_share() {
        // Two object pixels: pure red (chroma 1) and the paper colour (chroma 10/255), and
        // two grey background pixels.
        let paper = [250u8, 245, 240];
        let px = [[255u8, 0, 0], paper, [9, 9, 9], [9, 9, 9]];
        let img = RgbImage::from_fn(2, 2, |x, y| image::Rgb(px[(y * 2 + x) as usize]));
        let mask = mask_where(2, 2, |_, y| y == 0);
        let m = measure(&img, &mask, Some(paper)).unwrap();
        assert!(
            (m.chroma - (1.0 + 10.0 / 255.0) / 4.0).abs() < 1e-12,
            "{}",
            m.chroma
        );
        assert_eq!(m.paper_frac, Some(0.5));
        // Red's luma is its weight.
        assert!((m.obj_luma_min - 0.2126).abs() < 1e-12);
    }

    #[test]
    fn the_mask_is_depth_below_the_background() {
        let depth = DepthMap::from_interleaved(
            3,
            1,
            &[5.0, 5.0, 5.0, 1.0, 40.0, 0.0, 0.0, 1.0, 40.0, 0.0, 0.0, 1.0],
            4,
        )
        .unwrap();
        let mask = ObjectMask::from_depth(&depth).unwrap();
        assert_eq!(mask.background, 40.0);
        assert_eq!(
            (mask.contains(0), mask.contains(1), mask.contains(2)),
            (true, false, false)
        );
        // Rounding of the far plane within the tolerance is still background.
        let near_far = DepthMap {
            width: 2,
            height: 1,
            depth: vec![40.0, 40.0 - 1e-5],
        };
        assert!(matches!(
            ObjectMask::from_depth(&near_far),
            Err(LookError::NoObjectPixels { .. })
        ));
        assert!(matches!(
            DepthMap::from_interleaved(3, 2, &[0.0; 20], 4),
            Err(LookError::DepthLength { want: 6, .. })
        ));
    }

    #[test]
    fn sizes_must_match_the_depth_target() {
        let mask = mask_where(4, 4, |x, _| x == 0);
        let e = measure(&grey(4, 3, |_, _| 0), &mask, None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "size mismatch: the image is 4x3, the depth target is 4x4"
        );
        let e = mean_object_difference(&grey(4, 4, |_, _| 0), &grey(5, 4, |_, _| 0), &mask)
            .unwrap_err();
        assert!(matches!(e, LookError::SizeMismatch { got_w: 5, .. }), "{e}");
    }

    #[test]
    fn mean_difference_counts_object_pixels_only() {
        // Objects in the left column: differences 6 and 0 on every channel; the background
        // column differs by 255 and must not count.
        let a = grey(
            2,
            2,
            |x, y| if x == 0 { 100 + 6 * (1 - y as u8) } else { 0 },
        );
        let b = grey(2, 2, |x, _| if x == 0 { 100 } else { 255 });
        let mask = mask_where(2, 2, |x, _| x == 0);
        let d = mean_object_difference(&a, &b, &mask).unwrap();
        assert!((d - 3.0 / 255.0).abs() < 1e-12, "{d}");
    }

    #[test]
    fn reflect_padding_mirrors_without_repeating_the_edge() {
        let got: Vec<usize> = (-4..8).map(|i| reflect(i, 4)).collect();
        assert_eq!(got, [2, 3, 2, 1, 0, 1, 2, 3, 2, 1, 0, 1]);
        assert_eq!(reflect(-3, 1), 0);
    }
}
