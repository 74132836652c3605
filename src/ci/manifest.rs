//! The manifest: the render cases of `atelier ci`, read from RON and checked on their own
//! (unique names, renderable sizes, finite thresholds) before any file they name is looked at.

use crate::compile::Tier;
use crate::graph::ParamValue;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Default thresholds, calibrated in `tests/it/golden.rs`.
pub const DEFAULT_MAX_MEAN_FLIP: f32 = 0.01;
pub const DEFAULT_MAX_P99_FLIP: f32 = 0.1;

fn default_size() -> (u32, u32) {
    (256, 256)
}
fn default_mean() -> f32 {
    DEFAULT_MAX_MEAN_FLIP
}
fn default_p99() -> f32 {
    DEFAULT_MAX_P99_FLIP
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename = "Manifest", deny_unknown_fields)]
pub struct Manifest {
    pub cases: Vec<Case>,
}

/// One render compared with one reference. Paths are relative to the manifest's folder.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub name: String,
    pub graph: String,
    /// Scene instead of the graph's own.
    #[serde(default)]
    pub scene: Option<String>,
    #[serde(default = "default_size")]
    pub size: (u32, u32),
    #[serde(default)]
    pub quality: Tier,
    /// Style preset file (values for exposed parameters).
    #[serde(default)]
    pub preset: Option<String>,
    /// Exposed parameter values, applied after the preset's.
    #[serde(default)]
    pub exposed: BTreeMap<String, ParamValue>,
    /// `node.socket` to render instead of the graph's output.
    #[serde(default)]
    pub target: Option<String>,
    #[serde(default = "default_mean")]
    pub max_mean_flip: f32,
    #[serde(default = "default_p99")]
    pub max_p99_flip: f32,
    pub reference: String,
}

/// Whether `name` is one normal path component: `--report DIR` writes into `DIR/name/`, and
/// `..` would put a case's images in DIR's parent.
pub(super) fn is_folder_name(name: &str) -> bool {
    let mut components = Path::new(name).components();
    matches!(components.next(), Some(std::path::Component::Normal(_)))
        && components.next().is_none()
        && !name.contains(['/', '\\'])
}

/// Reads a manifest and checks its cases on their own.
pub fn load_manifest(path: &Path) -> Result<Manifest, String> {
    let text = crate::files::read_to_string(path)
        .map_err(|e| format!("{}: cannot read manifest: {e}", path.display()))?;
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let manifest: Manifest = options.from_str(&text).map_err(|e| {
        format!(
            "{}:{}:{}: malformed manifest: {}",
            path.display(),
            e.span.start.line,
            e.span.start.col,
            e.code
        )
    })?;
    let mut names = std::collections::BTreeSet::new();
    for case in &manifest.cases {
        if !names.insert(case.name.as_str()) {
            return Err(format!(
                "{}: case `{}` appears twice",
                path.display(),
                case.name
            ));
        }
        if !is_folder_name(&case.name) {
            return Err(format!(
                "{}: case name `{}` must be a plain folder name (not empty, `.` or `..`, no path separator): `--report` writes its images into a folder of that name",
                path.display(),
                case.name
            ));
        }
        let (w, h) = case.size;
        if w == 0 || h == 0 || w > crate::compile::MAX_SIZE || h > crate::compile::MAX_SIZE {
            return Err(format!(
                "{}: case `{}`: size {w}x{h} is not renderable",
                path.display(),
                case.name
            ));
        }
        if !(case.max_mean_flip.is_finite() && case.max_p99_flip.is_finite()) {
            return Err(format!(
                "{}: case `{}`: thresholds must be finite",
                path.display(),
                case.name
            ));
        }
    }
    Ok(manifest)
}
