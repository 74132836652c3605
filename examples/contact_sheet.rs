//! Joins PNG frames into one contact sheet: rows of `columns` frames, in the order given, with
//! a gap between them; every frame must have the size of the first.
//!
//! ```sh
//! cargo run --release --example contact_sheet -- OUT.png COLUMNS FRAME.png...
//! ```
//!
//! `scripts/contact_sheet.sh` renders the animated still life in each style and calls it.

use std::process::ExitCode;

/// Points between frames, in the colour of the sheet.
const GAP: u32 = 4;
const SHEET: image::Rgba<u8> = image::Rgba([24, 24, 24, 255]);

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, columns, frames @ ..] = args.as_slice() else {
        eprintln!("usage: contact_sheet OUT.png COLUMNS FRAME.png...");
        return ExitCode::from(2);
    };
    let columns: u32 = match columns.parse() {
        Ok(c) if c > 0 => c,
        _ => {
            eprintln!("contact_sheet: COLUMNS `{columns}` is not a whole number above 0");
            return ExitCode::from(2);
        }
    };
    if frames.is_empty() {
        eprintln!("contact_sheet: no frames given");
        return ExitCode::from(2);
    }
    let mut images = Vec::new();
    for f in frames {
        match image::open(f) {
            Ok(i) => images.push(i.to_rgba8()),
            Err(e) => {
                eprintln!("contact_sheet: {f}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let (w, h) = images[0].dimensions();
    if let Some((f, i)) = frames
        .iter()
        .zip(&images)
        .find(|(_, i)| i.dimensions() != (w, h))
    {
        eprintln!(
            "contact_sheet: {f} is {}x{}, the first frame {w}x{h}",
            i.width(),
            i.height()
        );
        return ExitCode::FAILURE;
    }
    let rows = (images.len() as u32).div_ceil(columns);
    let cols = columns.min(images.len() as u32);
    let mut sheet = image::RgbaImage::from_pixel(
        cols * w + (cols + 1) * GAP,
        rows * h + (rows + 1) * GAP,
        SHEET,
    );
    for (k, frame) in images.iter().enumerate() {
        let (c, r) = (k as u32 % columns, k as u32 / columns);
        let (x, y) = (GAP + c * (w + GAP), GAP + r * (h + GAP));
        image::imageops::replace(&mut sheet, frame, i64::from(x), i64::from(y));
    }
    if let Err(e) = sheet.save(out) {
        eprintln!("contact_sheet: {out}: {e}");
        return ExitCode::FAILURE;
    }
    println!("wrote {out} ({} frames, {cols}x{rows})", images.len());
    ExitCode::SUCCESS
}
