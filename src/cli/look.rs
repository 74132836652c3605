//! `atelier look`: the look measures of a render over the object pixels of its depth target.

use crate::look::{self, LookError};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `atelier look`.
#[derive(clap::Args, Debug)]
pub struct LookArgs {
    /// The render: an 8-bit sRGB PNG.
    image: PathBuf,
    /// Its depth target: `atelier render GRAPH --target scene.depth -o DEPTH.exr`.
    #[arg(long)]
    depth: PathBuf,
    /// Print one JSON object instead of a `name=value` line.
    #[arg(long)]
    json: bool,
    /// Paper colour R,G,B (8-bit sRGB): also report the share of object pixels that are
    /// exactly this colour.
    #[arg(long, value_parser = parse_paper)]
    paper: Option<[u8; 3]>,
    /// Another render of the same scene: also report the mean absolute difference over
    /// the object pixels (in [0, 1]; 4/255 ≈ 0.0157).
    #[arg(long)]
    against: Option<PathBuf>,
}

/// Parses `R,G,B` with 8-bit components.
fn parse_paper(text: &str) -> Result<[u8; 3], String> {
    let parts: Vec<Result<u8, _>> = text.split(',').map(|c| c.trim().parse::<u8>()).collect();
    match parts.as_slice() {
        [Ok(r), Ok(g), Ok(b)] => Ok([*r, *g, *b]),
        _ => Err(format!(
            "`{text}` is not a paper colour; use R,G,B with 8-bit values 0..=255, e.g. 255,255,255"
        )),
    }
}

/// The measures as one `name=value` line or JSON; every failure exits 1.
pub(super) fn run(args: &LookArgs) -> anyhow::Result<ExitCode> {
    let (image, depth) = (&args.image, &args.depth);
    // Read errors name their file; the others say which pair of files does not go together.
    let named = |e: LookError, files: &str| {
        anyhow::Error::msg(match e {
            LookError::Read { .. } => e.to_string(),
            LookError::NoObjectPixels { .. } => format!("{}: {e}", depth.display()),
            _ => format!("{files}: {e}"),
        })
    };
    let pair = |other: &Path| format!("{} with {}", other.display(), depth.display());
    let depth_map = look::DepthMap::read(depth).map_err(|e| named(e, ""))?;
    let mask = look::ObjectMask::from_depth(&depth_map).map_err(|e| named(e, ""))?;
    let rgb = look::read_rgb8(image).map_err(|e| named(e, ""))?;
    let measures = look::measure(&rgb, &mask, args.paper).map_err(|e| named(e, &pair(image)))?;
    let mut fields = measures.fields();
    if let Some(other) = &args.against {
        let other_rgb = look::read_rgb8(other).map_err(|e| named(e, ""))?;
        let difference = look::mean_object_difference(&rgb, &other_rgb, &mask)
            .map_err(|e| named(e, &pair(other)))?;
        fields.push(("mean_object_diff", difference));
    }
    if args.json {
        let mut obj = serde_json::Map::new();
        obj.insert("image".into(), image.display().to_string().into());
        obj.insert("depth".into(), depth.display().to_string().into());
        for (name, value) in &fields {
            obj.insert((*name).into(), (*value).into());
        }
        println!("{}", serde_json::Value::Object(obj));
    } else {
        let line: Vec<String> = fields
            .iter()
            .map(|(name, value)| match *name {
                // A difference of a few 8-bit levels needs the fourth decimal.
                "mean_object_diff" => format!("{name}={value:.4}"),
                _ => format!("{name}={value:.3}"),
            })
            .collect();
        println!("{}", line.join(" "));
    }
    Ok(ExitCode::SUCCESS)
}
