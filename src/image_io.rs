//! Image files: writing rendered targets (PNG 8- or 16-bit, sRGB-tagged colour with the print
//! resolution; EXR 32-bit float) atomically, and reading images for the `image` node.

use crate::gpu::TargetImage;
use crate::registry::SocketType;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
#[error("{path}: {what}")]
pub struct ImageError {
    pub path: String,
    pub what: String,
}

fn err(path: &Path, what: impl Into<String>) -> ImageError {
    ImageError {
        path: path.display().to_string(),
        what: what.into(),
    }
}

pub fn linear_to_srgb(c: f32) -> f32 {
    let c = if c.is_finite() {
        c.clamp(0.0, 1.0)
    } else {
        0.0
    };
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// One sample of a target as written to an integer image, in [0, 1]: colour is encoded to
/// sRGB; data (depth, controls, masks, vectors) is written as is, clamped to [0, 1], and
/// opaque, since its fourth channel is not coverage (EXR keeps every channel unchanged).
fn encoded(v: f32, channel: usize, ty: SocketType) -> f32 {
    if ty != SocketType::Color && channel == 3 {
        1.0
    } else if ty == SocketType::Color && channel < 3 {
        linear_to_srgb(v)
    } else if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// 8-bit RGBA of a target, by the rules of [`encoded`].
pub fn to_rgba8(image: &TargetImage, ty: SocketType) -> Vec<u8> {
    image
        .data
        .chunks_exact(4)
        .flat_map(|p| (0..4).map(move |i| (encoded(p[i], i, ty) * 255.0 + 0.5) as u8))
        .collect()
}

/// 16-bit RGBA of a target, by the rules of [`encoded`], as the PNG's big-endian samples.
pub fn to_rgba16_be(image: &TargetImage, ty: SocketType) -> Vec<u8> {
    image
        .data
        .chunks_exact(4)
        .flat_map(|p| {
            (0..4).flat_map(move |i| ((encoded(p[i], i, ty) * 65535.0 + 0.5) as u16).to_be_bytes())
        })
        .collect()
}

/// How a PNG is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PngOptions {
    /// 8 or 16 bits per sample.
    pub bits: u8,
    /// The print resolution written into the file (pHYs, in dots per inch).
    pub dpi: Option<f64>,
}

impl Default for PngOptions {
    fn default() -> Self {
        PngOptions { bits: 8, dpi: None }
    }
}

/// The largest resolution `--dpi` takes (a 16384-pixel side is then 1.6 inches).
pub const MAX_DPI: f64 = 10000.0;

/// Parses `--dpi`: dots per inch in (0, [`MAX_DPI`]].
pub fn parse_dpi(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(d) if d.is_finite() && d > 0.0 && d <= MAX_DPI => Ok(d),
        _ => Err(format!(
            "`{text}` is not a resolution; use dots per inch in (0, {MAX_DPI}], e.g. 300"
        )),
    }
}

/// Parses `--bit-depth`: 8 or 16.
pub fn parse_bits(text: &str) -> Result<u8, String> {
    match text.trim() {
        "8" => Ok(8),
        "16" => Ok(16),
        _ => Err(format!(
            "`{text}` is not a PNG bit depth; use 8 or 16 (EXR is always 32-bit float)"
        )),
    }
}

/// Encodes a PNG: colour is tagged sRGB (the samples are sRGB-encoded), data is not (its
/// samples are raw values); the resolution, when given, goes into pHYs as pixels per metre.
fn encode_png(
    out: impl std::io::Write,
    image: &TargetImage,
    ty: SocketType,
    options: &PngOptions,
) -> Result<(), png::EncodingError> {
    let mut encoder = png::Encoder::new(out, image.width, image.height);
    encoder.set_color(png::ColorType::Rgba);
    let samples = if options.bits == 16 {
        encoder.set_depth(png::BitDepth::Sixteen);
        to_rgba16_be(image, ty)
    } else {
        encoder.set_depth(png::BitDepth::Eight);
        to_rgba8(image, ty)
    };
    if ty == SocketType::Color {
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    }
    if let Some(dpi) = options.dpi {
        let per_metre = (dpi / 0.0254).round() as u32;
        encoder.set_pixel_dims(Some(png::PixelDimensions {
            xppu: per_metre,
            yppu: per_metre,
            unit: png::Unit::Meter,
        }));
    }
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&samples)?;
    writer.finish()
}

/// Checks that an output path has a supported extension and an existing folder, so that a
/// render can fail before any GPU work.
pub fn check_output_path(path: &Path) -> Result<image::ImageFormat, ImageError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let format = match ext.as_str() {
        "png" => image::ImageFormat::Png,
        "exr" => image::ImageFormat::OpenExr,
        _ => {
            return Err(err(
                path,
                "unsupported output format; use .png (8-bit sRGB) or .exr (32-bit float)",
            ));
        }
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        return Err(err(
            path,
            format!("folder {} does not exist", parent.display()),
        ));
    }
    Ok(format)
}

/// Writes PNG (8-bit) or EXR by extension, through a temporary file and a rename, so a failed
/// write never leaves a partial image behind.
pub fn write_image(
    path: impl AsRef<Path>,
    image: &TargetImage,
    ty: SocketType,
) -> Result<(), ImageError> {
    write_image_with(path, image, ty, &PngOptions::default())
}

/// [`write_image`] with the PNG's bit depth and resolution.
pub fn write_image_with(
    path: impl AsRef<Path>,
    image: &TargetImage,
    ty: SocketType,
    options: &PngOptions,
) -> Result<(), ImageError> {
    let path = path.as_ref();
    let format = check_output_path(path)?;
    if image.data.len() != image.width as usize * image.height as usize * 4 {
        return Err(err(path, "image buffer has the wrong size"));
    }
    let tmp = crate::files::sibling_temp(path);
    let result = match format {
        image::ImageFormat::Png => std::fs::File::create(&tmp)
            .map_err(|e| e.to_string())
            .and_then(|f| {
                let mut out = std::io::BufWriter::new(f);
                encode_png(&mut out, image, ty, options).map_err(|e| e.to_string())?;
                std::io::Write::flush(&mut out).map_err(|e| e.to_string())
            }),
        _ => {
            let buf = image::Rgba32FImage::from_raw(image.width, image.height, image.data.clone())
                .ok_or_else(|| err(path, "image buffer has the wrong size"))?;
            buf.save_with_format(&tmp, format)
                .map_err(|e| e.to_string())
        }
    };
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(path, format!("cannot write image: {e}")));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(path, format!("cannot write image: {e}"))
    })
}

/// Largest image side the `image` node accepts.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Memory one decode may take: a [`MAX_IMAGE_SIDE`]² RGBA8 image and room for the decoder's
/// rows (16-bit and float files of that size need two and four times more and are refused).
pub const MAX_DECODE_BYTES: u64 =
    (MAX_IMAGE_SIDE as u64) * (MAX_IMAGE_SIDE as u64) * 4 + (64 << 20);

/// Largest magnitude a texel keeps: images are staged in half floats, where anything larger
/// would become an infinity.
pub const MAX_TEXEL: f64 = 65504.0;

/// Opens and decodes an image file, refusing sizes outside 1..=MAX_IMAGE_SIDE before decoding
/// and decodes that would take more than [`MAX_DECODE_BYTES`].
/// The decoder's reason in a user's words where the crate's are about its internals.
fn decode_reason(e: &image::ImageError) -> String {
    let text = e.to_string();
    if text.contains("does not contain non-deep rgb channels") {
        "it has no R, G and B channels (a one-channel or luminance EXR); write it as RGB or RGBA"
            .to_string()
    } else {
        text
    }
}

fn decode(path: &Path) -> Result<image::DynamicImage, ImageError> {
    // Checked before opening: opening a FIFO blocks, and a device reads without end.
    let size = crate::files::check_regular(path, crate::files::MAX_BINARY_BYTES)
        .map_err(|e| err(path, format!("cannot open image: {e}")))?;
    if size == 0 {
        return Err(err(path, "the image file is empty (0 bytes)"));
    }
    let open = || {
        image::ImageReader::open(path)
            .map_err(|e| err(path, format!("cannot open image: {e}")))?
            .with_guessed_format()
            .map_err(|e| err(path, format!("cannot read image: {e}")))
    };
    let (w, h) = open()?
        .into_dimensions()
        .map_err(|e| err(path, format!("not a readable image: {}", decode_reason(&e))))?;
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(err(
            path,
            format!("image is {w}x{h} px; images must be 1..={MAX_IMAGE_SIDE} px per side"),
        ));
    }
    let mut reader = open()?;
    // The crate's default allocation limit (512 MiB) refuses 8-bit files well under the
    // documented side limit; this one admits a 16384² RGBA8 file.
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    reader.limits(limits);
    reader.decode().map_err(|e| match e {
        image::ImageError::Limits(_) => err(
            path,
            format!(
                "image is {w}x{h} px and needs more than {} MiB to decode (16-bit and float files take 2 and 4 times as much as 8-bit ones)",
                MAX_DECODE_BYTES >> 20
            ),
        ),
        e => err(path, format!("cannot decode image: {}", decode_reason(&e))),
    })
}

/// sRGB-encoded value in [0, 1] to linear (IEC 61966-2-1), in f64.
fn srgb_to_linear_f64(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The samples of a decoded file, read one texel at a time as linear RGBA in f64, so that no
/// full-size f32 copy is made: a 12000² 8-bit PNG stays 432 MB instead of growing to 2.3 GB,
/// twice.
struct Texels<'a> {
    width: u32,
    height: u32,
    samples: Samples<'a>,
    /// 1 (grey), 2 (grey, alpha), 3 (RGB) or 4 (RGBA).
    channels: usize,
    /// Integer files are sRGB-encoded colour for the image node; data reads keep the values.
    linearize: bool,
    /// 8-bit value → linear (or value / 255 for data).
    lut: [f64; 256],
}

enum Samples<'a> {
    U8(&'a [u8]),
    U16(&'a [u16]),
    F32(&'a [f32]),
}

impl<'a> Texels<'a> {
    /// `None` for a pixel layout the crate may add later (the caller converts it first).
    fn of(img: &'a image::DynamicImage, linearize: bool) -> Option<Texels<'a>> {
        use image::DynamicImage as D;
        let (samples, channels) = match img {
            D::ImageLuma8(b) => (Samples::U8(b.as_raw()), 1),
            D::ImageLumaA8(b) => (Samples::U8(b.as_raw()), 2),
            D::ImageRgb8(b) => (Samples::U8(b.as_raw()), 3),
            D::ImageRgba8(b) => (Samples::U8(b.as_raw()), 4),
            D::ImageLuma16(b) => (Samples::U16(b.as_raw()), 1),
            D::ImageLumaA16(b) => (Samples::U16(b.as_raw()), 2),
            D::ImageRgb16(b) => (Samples::U16(b.as_raw()), 3),
            D::ImageRgba16(b) => (Samples::U16(b.as_raw()), 4),
            D::ImageRgb32F(b) => (Samples::F32(b.as_raw()), 3),
            D::ImageRgba32F(b) => (Samples::F32(b.as_raw()), 4),
            _ => return None,
        };
        let mut lut = [0.0; 256];
        for (i, v) in lut.iter_mut().enumerate() {
            let unit = i as f64 / 255.0;
            *v = if linearize {
                srgb_to_linear_f64(unit)
            } else {
                unit
            };
        }
        Some(Texels {
            width: img.width(),
            height: img.height(),
            samples,
            channels,
            linearize,
            lut,
        })
    }

    /// The first texel that is NaN or infinite (float files only): x, y, channel, value.
    fn first_non_finite(&self) -> Option<(u32, u32, char, f32)> {
        let Samples::F32(s) = self.samples else {
            return None;
        };
        let at = s.iter().position(|v| !v.is_finite())?;
        let texel = at / self.channels;
        let w = self.width as usize;
        Some((
            (texel % w) as u32,
            (texel / w) as u32,
            ['R', 'G', 'B', 'A'][at % self.channels],
            s[at],
        ))
    }

    fn texel(&self, x: u32, y: u32) -> [f64; 4] {
        let i = (y as usize * self.width as usize + x as usize) * self.channels;
        // Colour channels are decoded from sRGB (integer files of the image node); alpha and
        // float files are taken as stored.
        let sample = |k: usize, colour: bool| -> f64 {
            match self.samples {
                Samples::U8(s) if colour => self.lut[usize::from(s[i + k])],
                Samples::U8(s) => f64::from(s[i + k]) / 255.0,
                Samples::U16(s) => {
                    let v = f64::from(s[i + k]) / 65535.0;
                    if colour && self.linearize {
                        srgb_to_linear_f64(v)
                    } else {
                        v
                    }
                }
                Samples::F32(s) => f64::from(s[i + k]),
            }
        };
        match self.channels {
            1 => {
                let l = sample(0, true);
                [l, l, l, 1.0]
            }
            2 => {
                let l = sample(0, true);
                [l, l, l, sample(1, false)]
            }
            3 => [sample(0, true), sample(1, true), sample(2, true), 1.0],
            _ => [
                sample(0, true),
                sample(1, true),
                sample(2, true),
                sample(3, false),
            ],
        }
    }
}

/// The texels of a decoded file, refusing NaN and infinities (a float file's own; integer
/// files cannot hold them).
fn texels_of<'a>(
    img: &'a image::DynamicImage,
    converted: &'a mut Option<image::DynamicImage>,
    linearize: bool,
    path: &Path,
) -> Result<Texels<'a>, ImageError> {
    let texels = match Texels::of(img, linearize) {
        Some(t) => t,
        None => {
            let rgba = converted.insert(image::DynamicImage::ImageRgba32F(img.to_rgba32f()));
            Texels::of(rgba, false)
                .ok_or_else(|| err(path, "cannot read the image's pixel layout"))?
        }
    };
    if let Some((x, y, c, v)) = texels.first_non_finite() {
        return Err(err(
            path,
            format!(
                "pixel ({x}, {y}) channel {c} is {v}; image files must hold finite values (NaN and infinities are refused)"
            ),
        ));
    }
    Ok(texels)
}

/// Reads an image at its own size with the values as stored (8- and 16-bit files map to
/// [0, 1], float files unchanged, no colour conversion): the data of file textures such as
/// paper height maps. NaN and infinities are refused; magnitudes are clamped to [`MAX_TEXEL`].
pub fn read_data(path: &Path) -> Result<TargetImage, ImageError> {
    let img = decode(path)?;
    let mut converted = None;
    let texels = texels_of(&img, &mut converted, false, path)?;
    Ok(resample(&texels, texels.width, texels.height))
}

/// Reads an image as linear RGBA f32 (8/16-bit files are taken as sRGB, EXR/HDR as linear)
/// and resizes it to `width`×`height`. NaN and infinities are refused; magnitudes are clamped
/// to [`MAX_TEXEL`].
pub fn read_linear(path: &Path, width: u32, height: u32) -> Result<TargetImage, ImageError> {
    let img = decode(path)?;
    let mut converted = None;
    let texels = texels_of(&img, &mut converted, true, path)?;
    Ok(resample(&texels, width, height))
}

/// For each destination pixel along one axis: the first source pixel and the normalised
/// weights of a tent filter centred on the destination pixel's centre, one destination pixel
/// wide each side when shrinking (every source pixel contributes) and one source pixel wide
/// when enlarging (bilinear). At equal sizes the weights are exactly 1 on the same pixel.
fn tent_taps(src: u32, dst: u32) -> Vec<(u32, Vec<f64>)> {
    let ratio = f64::from(src) / f64::from(dst);
    let reach = ratio.max(1.0);
    (0..dst)
        .map(|o| {
            let centre = (f64::from(o) + 0.5) * ratio;
            let first = ((centre - reach).floor().max(0.0) as u32).min(src - 1);
            let end = ((centre + reach).ceil() as u32).clamp(first + 1, src);
            let mut weights: Vec<f64> = (first..end)
                .map(|i| (1.0 - ((f64::from(i) + 0.5 - centre) / reach).abs()).max(0.0))
                .collect();
            let sum: f64 = weights.iter().sum();
            if sum > 0.0 {
                weights.iter_mut().for_each(|w| *w /= sum);
            } else {
                weights = vec![1.0];
                return (((centre as u32).min(src - 1)), weights);
            }
            (first, weights)
        })
        .collect()
}

/// Resamples to `width`×`height` (horizontal pass into a `width` × source-height f32 buffer,
/// then vertical), summing in f64: non-negative weights that sum to one keep every result between
/// the source's extremes, so ±3e38 cannot overflow. Results are clamped to ±[`MAX_TEXEL`].
fn resample(texels: &Texels, width: u32, height: u32) -> TargetImage {
    let taps_x = tent_taps(texels.width, width);
    let taps_y = tent_taps(texels.height, height);
    let w = width as usize;
    let mut rows = vec![[0.0f32; 4]; w * texels.height as usize];
    for y in 0..texels.height {
        let row = &mut rows[y as usize * w..(y as usize + 1) * w];
        for (out, (first, weights)) in row.iter_mut().zip(&taps_x) {
            let mut acc = [0.0f64; 4];
            for (k, wt) in weights.iter().enumerate() {
                let t = texels.texel(first + k as u32, y);
                for c in 0..4 {
                    acc[c] += wt * t[c];
                }
            }
            // An average of f32 samples: within f32 range.
            *out = acc.map(|v| v as f32);
        }
    }
    let mut data = Vec::with_capacity(w * height as usize * 4);
    for (first, weights) in &taps_y {
        for x in 0..w {
            let mut acc = [0.0f64; 4];
            for (k, wt) in weights.iter().enumerate() {
                let t = rows[(*first as usize + k) * w + x];
                for c in 0..4 {
                    acc[c] += wt * f64::from(t[c]);
                }
            }
            data.extend(acc.map(|v| v.clamp(-MAX_TEXEL, MAX_TEXEL) as f32));
        }
    }
    TargetImage {
        width,
        height,
        data,
    }
}

/// One render target for a multi-layer EXR: its `node.socket` name, type and pixels.
pub struct NamedTarget {
    pub name: String,
    pub socket_type: SocketType,
    pub image: TargetImage,
}

/// Channel names of a target's layer: RGBA for four channels, `Z` for depth and `Y` for other
/// single-channel data, as compositors expect them.
fn exr_channels(ty: SocketType) -> &'static [&'static str] {
    match (ty, ty.channels()) {
        (SocketType::Depth, _) => &["Z"],
        (_, 1) => &["Y"],
        _ => &["R", "G", "B", "A"],
    }
}

/// Writes targets as the layers of one multi-layer EXR (linear 32-bit float, one layer per
/// target named `node.socket`), atomically: a failure leaves no file behind.
pub fn write_multilayer_exr(
    path: impl AsRef<Path>,
    targets: &[NamedTarget],
) -> Result<(), ImageError> {
    use exr::prelude::*;
    let path = path.as_ref();
    if path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
        != Some("exr")
    {
        return Err(err(
            path,
            "all targets are written as layers of one EXR: name a .exr file",
        ));
    }
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        return Err(err(
            path,
            format!("folder {} does not exist", parent.display()),
        ));
    }
    let Some(first) = targets.first() else {
        return Err(err(path, "the plan has no targets to write"));
    };
    let (w, h) = (first.image.width as usize, first.image.height as usize);
    let mut layers = Vec::new();
    for t in targets {
        if (t.image.width as usize, t.image.height as usize) != (w, h) {
            return Err(err(path, format!("layer `{}` has another size", t.name)));
        }
        let names = exr_channels(t.socket_type);
        let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = names
            .iter()
            .enumerate()
            .map(|(c, name)| {
                let samples: Vec<f32> = t.image.data.chunks_exact(4).map(|p| p[c]).collect();
                AnyChannel::new(*name, FlatSamples::F32(samples))
            })
            .collect();
        layers.push(Layer::new(
            (w, h),
            LayerAttributes::named(t.name.as_str()),
            Encoding::SMALL_LOSSLESS,
            AnyChannels::sort(channels),
        ));
    }
    let image = Image::from_layers(
        ImageAttributes::new(IntegerBounds::from_dimensions((w, h))),
        Layers::from_vec(layers),
    );
    let tmp = crate::files::sibling_temp(path);
    if let Err(e) = image.write().to_file(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(path, format!("cannot write EXR: {e}")));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(path, format!("cannot write EXR: {e}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An EXR read at another size keeps HDR colour and negative values (f64 reference of the
    /// 2:1 box average the triangle filter gives on a uniform 2×2 block).
    #[test]
    fn resized_exr_keeps_values_outside_zero_one() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("hdr.exr");
        let mut img = image::Rgba32FImage::new(8, 8);
        for (x, y, p) in img.enumerate_pixels_mut() {
            let v = if (x / 4 + y / 4) % 2 == 0 { 8.0 } else { -2.0 };
            *p = image::Rgba([v, v * 0.5, 0.25, 1.0]);
        }
        image::DynamicImage::ImageRgba32F(img)
            .save(&path)
            .expect("write exr");
        let read = read_linear(&path, 4, 4).expect("read back");
        let corner = read.pixel(0, 0);
        assert!((f64::from(corner[0]) - 8.0).abs() < 1e-4, "{corner:?}");
        assert!((f64::from(corner[1]) - 4.0).abs() < 1e-4, "{corner:?}");
        let other = read.pixel(3, 0);
        assert!((f64::from(other[0]) + 2.0).abs() < 1e-4, "{other:?}");
        assert!(
            (f64::from(other[2]) - 0.25).abs() < 1e-6 && other[3] == 1.0,
            "{other:?}"
        );
    }
}
