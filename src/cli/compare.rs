//! `atelier compare`: a test image against a reference, FLIP and PSNR.

use super::bad_input;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `atelier compare`.
#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    reference: PathBuf,
    test: PathBuf,
    #[arg(long, default_value_t = crate::ci::DEFAULT_MAX_MEAN_FLIP)]
    max_mean_flip: f32,
    #[arg(long, default_value_t = crate::ci::DEFAULT_MAX_P99_FLIP)]
    max_p99_flip: f32,
    /// Write the FLIP error heat map here (PNG).
    #[arg(long)]
    diff: Option<PathBuf>,
}

/// Exit 0 within the thresholds, 1 over them; every problem with the input is bad input
/// (exit 2), as nothing could be compared.
pub(super) fn run(args: &CompareArgs) -> anyhow::Result<ExitCode> {
    let (reference, test) = (&args.reference, &args.test);
    let (max_mean_flip, max_p99_flip) = (args.max_mean_flip, args.max_p99_flip);
    if !(max_mean_flip.is_finite() && max_p99_flip.is_finite()) {
        return Err(bad_input("thresholds must be finite numbers"));
    }
    if let Some(d) = &args.diff {
        crate::image_io::check_output_path(d).map_err(bad_input)?;
    }
    let (r, rw, rh) = crate::compare::read_rgb8(reference).map_err(bad_input)?;
    let (t, tw, th) = crate::compare::read_rgb8(test).map_err(bad_input)?;
    let c = crate::compare::compare_rgb8(&r, &t, (rw, rh), (tw, th)).map_err(|e| {
        bad_input(format!(
            "{} vs {}: {e}",
            reference.display(),
            test.display()
        ))
    })?;
    if let Some(d) = &args.diff {
        crate::compare::write_rgb_png(d, &crate::compare::heatmap(&c), c.width, c.height)
            .map_err(bad_input)?;
    }
    let within = c.mean_flip <= max_mean_flip && c.p99_flip <= max_p99_flip;
    println!(
        "mean FLIP {:.4} (max {max_mean_flip}), p99 FLIP {:.4} (max {max_p99_flip}), PSNR {:.2} dB: {}",
        c.mean_flip,
        c.p99_flip,
        c.psnr,
        if within {
            "within thresholds"
        } else {
            "OVER THRESHOLD"
        }
    );
    Ok(if within {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
