//! Image comparison for golden tests and CI: FLIP (NVIDIA's perceptual metric, via nv-flip, as
//! wgpu and vello test) and PSNR, on 8-bit sRGB images.

/// The result of comparing a test image with a reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    /// Mean FLIP error in [0, 1].
    pub mean_flip: f32,
    /// 99th percentile of the per-pixel FLIP error.
    pub p99_flip: f32,
    /// PSNR in dB over the RGB channels; infinite for identical images.
    pub psnr: f64,
    /// Per-pixel FLIP error, row-major.
    pub error_map: Vec<f32>,
}

#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("size mismatch: reference is {rw}x{rh}, test image is {tw}x{th}")]
    Size { rw: u32, rh: u32, tw: u32, th: u32 },
    #[error("{path}: cannot read image: {why}")]
    Read { path: String, why: String },
    #[error("{path}: image buffer has the wrong size")]
    BufferSize { path: String },
    #[error("{path}: cannot encode PNG: {source}")]
    Encode {
        path: String,
        source: image::ImageError,
    },
    #[error("{path}: cannot write: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
}

/// For front ends that still report errors as text.
impl From<CompareError> for String {
    fn from(e: CompareError) -> String {
        e.to_string()
    }
}

/// Compares two RGB8 images (3 bytes per pixel, sRGB).
pub fn compare_rgb8(
    reference: &[u8],
    test: &[u8],
    (rw, rh): (u32, u32),
    (tw, th): (u32, u32),
) -> Result<Comparison, CompareError> {
    let n = (rw as usize) * (rh as usize) * 3;
    if (rw, rh) != (tw, th) || reference.len() != n || test.len() != n || n == 0 {
        return Err(CompareError::Size { rw, rh, tw, th });
    }
    let r = nv_flip::FlipImageRgb8::with_data(rw, rh, reference);
    let t = nv_flip::FlipImageRgb8::with_data(tw, th, test);
    let map = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mut pool = nv_flip::FlipPool::from_image(&map);
    let mean_flip = pool.mean();
    let p99_flip = pool.get_percentile(0.99, false);
    let mse = reference
        .iter()
        .zip(test)
        .map(|(a, b)| {
            let d = f64::from(*a) - f64::from(*b);
            d * d
        })
        .sum::<f64>()
        / n as f64;
    let psnr = if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    };
    Ok(Comparison {
        width: rw,
        height: rh,
        mean_flip,
        p99_flip,
        psnr,
        error_map: map.to_vec(),
    })
}

/// Reads an image file as RGB8 (alpha dropped).
pub fn read_rgb8(path: &std::path::Path) -> Result<(Vec<u8>, u32, u32), CompareError> {
    // Checked before opening: opening a FIFO blocks, and a device reads without end.
    crate::files::check_regular(path, crate::files::MAX_BINARY_BYTES).map_err(|e| {
        CompareError::Read {
            path: path.display().to_string(),
            why: e.to_string(),
        }
    })?;
    let img = image::open(path).map_err(|e| CompareError::Read {
        path: path.display().to_string(),
        why: e.to_string(),
    })?;
    let rgb = img.to_rgb8();
    let (w, h) = rgb.dimensions();
    Ok((rgb.into_raw(), w, h))
}

/// Drops alpha from interleaved RGBA8.
pub fn rgba_to_rgb(rgba: &[u8]) -> Vec<u8> {
    rgba.chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// The FLIP error map as an RGB8 heat map (magma: black = equal, yellow = very different).
pub fn heatmap(c: &Comparison) -> Vec<u8> {
    let map = nv_flip::FlipImageFloat::with_data(c.width, c.height, &c.error_map);
    map.apply_color_lut(&nv_flip::magma_lut()).to_vec()
}

/// Writes an RGB8 buffer as PNG atomically.
pub fn write_rgb_png(
    path: &std::path::Path,
    rgb: &[u8],
    width: u32,
    height: u32,
) -> Result<(), CompareError> {
    let shown = || path.display().to_string();
    let img = image::RgbImage::from_raw(width, height, rgb.to_vec())
        .ok_or_else(|| CompareError::BufferSize { path: shown() })?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|source| CompareError::Encode {
        path: shown(),
        source,
    })?;
    crate::files::write_atomically(path, &bytes).map_err(|source| CompareError::Write {
        path: shown(),
        source,
    })
}
