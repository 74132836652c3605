//! Image files: writing rendered targets (PNG 8-bit sRGB, EXR 32-bit float) atomically, and
//! reading images for the `image` node.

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

/// 8-bit RGBA of a target: colour is encoded to sRGB; data (depth, controls, masks, vectors)
/// is written as is, clamped to [0, 1], and opaque, since its fourth channel is not coverage
/// (EXR keeps every channel unchanged).
pub fn to_rgba8(image: &TargetImage, ty: SocketType) -> Vec<u8> {
    image
        .data
        .chunks_exact(4)
        .flat_map(|p| {
            let enc = |v: f32, i: usize| -> u8 {
                let v = if ty != SocketType::Color && i == 3 {
                    1.0
                } else if ty == SocketType::Color && i < 3 {
                    linear_to_srgb(v)
                } else if v.is_finite() {
                    v.clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (v * 255.0 + 0.5) as u8
            };
            [enc(p[0], 0), enc(p[1], 1), enc(p[2], 2), enc(p[3], 3)]
        })
        .collect()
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

/// Writes PNG or EXR by extension, through a temporary file and a rename, so a failed write
/// never leaves a partial image behind.
pub fn write_image(
    path: impl AsRef<Path>,
    image: &TargetImage,
    ty: SocketType,
) -> Result<(), ImageError> {
    let path = path.as_ref();
    let format = check_output_path(path)?;
    let tmp = crate::files::sibling_temp(path);
    let result = match format {
        image::ImageFormat::Png => {
            let buf = image::RgbaImage::from_raw(image.width, image.height, to_rgba8(image, ty))
                .ok_or_else(|| err(path, "image buffer has the wrong size"))?;
            buf.save_with_format(&tmp, format)
        }
        _ => {
            let buf = image::Rgba32FImage::from_raw(image.width, image.height, image.data.clone())
                .ok_or_else(|| err(path, "image buffer has the wrong size"))?;
            buf.save_with_format(&tmp, format)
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

/// Opens and decodes an image file, refusing sizes outside 1..=MAX_IMAGE_SIDE before decoding.
fn decode(path: &Path) -> Result<image::DynamicImage, ImageError> {
    // Checked before opening: opening a FIFO blocks, and a device reads without end.
    crate::files::check_regular(path, crate::files::MAX_BINARY_BYTES)
        .map_err(|e| err(path, format!("cannot open image: {e}")))?;
    let open = || {
        image::ImageReader::open(path)
            .map_err(|e| err(path, format!("cannot open image: {e}")))?
            .with_guessed_format()
            .map_err(|e| err(path, format!("cannot read image: {e}")))
    };
    let (w, h) = open()?
        .into_dimensions()
        .map_err(|e| err(path, format!("not a readable image: {e}")))?;
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(err(
            path,
            format!("image is {w}x{h} px; images must be 1..={MAX_IMAGE_SIDE} px per side"),
        ));
    }
    open()?
        .decode()
        .map_err(|e| err(path, format!("cannot decode image: {e}")))
}

/// Reads an image at its own size with the values as stored (8- and 16-bit files map to
/// [0, 1], float files unchanged, no colour conversion): the data of file textures such as
/// paper height maps.
pub fn read_data(path: &Path) -> Result<TargetImage, ImageError> {
    let rgba = decode(path)?.to_rgba32f();
    Ok(TargetImage {
        width: rgba.width(),
        height: rgba.height(),
        data: rgba.into_raw(),
    })
}

/// Reads an image as linear RGBA f32 (8/16-bit files are taken as sRGB, EXR/HDR as linear)
/// and resizes it to `width`×`height`.
pub fn read_linear(path: &Path, width: u32, height: u32) -> Result<TargetImage, ImageError> {
    let img = decode(path)?;
    let linear_source = matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    let mut rgba = img.to_rgba32f();
    if !linear_source {
        for p in rgba.pixels_mut() {
            for c in 0..3 {
                p.0[c] = srgb_to_linear(p.0[c]);
            }
        }
    }
    if rgba.width() != width || rgba.height() != height {
        rgba = resize_unclamped(&rgba, width, height);
    }
    Ok(TargetImage {
        width,
        height,
        data: rgba.into_raw(),
    })
}

/// `imageops::resize` clamps float pixels to [0, 1], which would cut HDR colour and signed
/// control values. Its triangle filter is linear with non-negative weights summing to one, so
/// mapping each channel's range onto [0, 1] first and back afterwards is exact and clamps
/// nothing.
fn resize_unclamped(image: &image::Rgba32FImage, width: u32, height: u32) -> image::Rgba32FImage {
    let mut lo = [f32::INFINITY; 4];
    let mut hi = [f32::NEG_INFINITY; 4];
    for p in image.pixels() {
        for c in 0..4 {
            if p.0[c].is_finite() {
                lo[c] = lo[c].min(p.0[c]);
                hi[c] = hi[c].max(p.0[c]);
            }
        }
    }
    let span: Vec<f32> = (0..4)
        .map(|c| if hi[c] > lo[c] { hi[c] - lo[c] } else { 1.0 })
        .collect();
    let lo: Vec<f32> = lo
        .iter()
        .map(|l| if l.is_finite() { *l } else { 0.0 })
        .collect();
    let mut unit = image.clone();
    for p in unit.pixels_mut() {
        for c in 0..4 {
            let v = if p.0[c].is_finite() { p.0[c] } else { lo[c] };
            p.0[c] = ((v - lo[c]) / span[c]).clamp(0.0, 1.0);
        }
    }
    let mut out =
        image::imageops::resize(&unit, width, height, image::imageops::FilterType::Triangle);
    for p in out.pixels_mut() {
        for c in 0..4 {
            p.0[c] = p.0[c] * span[c] + lo[c];
        }
    }
    out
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
