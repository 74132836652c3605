//! Saved graphs in CI: a manifest lists render cases, each is rendered and compared with its
//! approved reference image (FLIP + PSNR), and a report (Markdown, JUnit XML, images of the
//! failures) is written for CI systems to show. `atelier ci` and Atelier's own golden tests
//! (`tests/golden/manifest.ron`) both run through [`run()`].
//!
//! ```ron
//! Manifest(cases: [
//!     (name: "framework", graph: "../../graphs/framework.ron", size: (256, 256),
//!      reference: "framework.png", max_mean_flip: 0.01, max_p99_flip: 0.1),
//! ])
//! ```
//!
//! One file per stage: `manifest.rs` reads and checks the manifest, `prepare.rs` checks every
//! case against the files it names before the GPU opens, `run.rs` renders and compares, and
//! `report.rs` writes what CI shows.

mod manifest;
mod prepare;
mod report;
mod run;

pub use manifest::{Case, DEFAULT_MAX_MEAN_FLIP, DEFAULT_MAX_P99_FLIP, Manifest, load_manifest};
pub use prepare::{Prepared, prepare};
pub use report::write_report;
pub use run::{run, run_prepared};

use crate::compare::Comparison;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Rewrite the references of failing or missing cases with the new renders.
    pub update: bool,
    /// Show an interactive progress bar (else one plain line per case on stderr).
    pub progress_bar: bool,
    /// Print a line per case.
    pub verbose: bool,
    /// The project of every case (`--project`); default: the nearest one above each graph.
    pub project: Option<PathBuf>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Passed,
    /// Over a threshold, or no reference to compare with.
    Failed(String),
    /// `--update` wrote the reference.
    Updated,
    /// The case could not be rendered (bad graph, missing file, …).
    Error(String),
}

/// Images kept for the report of a failing case (RGB8).
#[derive(Debug, Clone)]
pub struct CaseImages {
    pub width: u32,
    pub height: u32,
    pub reference: Option<Vec<u8>>,
    pub actual: Vec<u8>,
    pub diff: Option<Vec<u8>>,
}

#[derive(Debug, Clone)]
pub struct CaseResult {
    pub name: String,
    pub outcome: Outcome,
    pub comparison: Option<Comparison>,
    pub time: Duration,
    pub images: Option<CaseImages>,
}

impl CaseResult {
    pub fn passed(&self) -> bool {
        matches!(self.outcome, Outcome::Passed | Outcome::Updated)
    }

    /// One line for logs: `framework: ok (mean FLIP 0.0000, p99 0.0000, PSNR inf dB)`.
    pub fn line(&self) -> String {
        let metrics = self
            .comparison
            .as_ref()
            .map(|c| {
                format!(
                    " (mean FLIP {:.4}, p99 {:.4}, PSNR {:.1} dB)",
                    c.mean_flip, c.p99_flip, c.psnr
                )
            })
            .unwrap_or_default();
        match &self.outcome {
            Outcome::Passed => format!("{}: ok{metrics}", self.name),
            Outcome::Updated => format!("{}: reference updated{metrics}", self.name),
            Outcome::Failed(why) => format!("{}: FAILED: {why}{metrics}", self.name),
            Outcome::Error(why) => format!("{}: ERROR: {why}", self.name),
        }
    }
}
