//! Style presets (thesis 6.1.1, DESIGN.md §4): a graph, values for its exposed parameters and
//! a thumbnail rendered by the project.
//!
//! ```ron
//! Preset(
//!     name: "wet watercolor",
//!     graph: "../../graphs/watercolor.ron",
//!     values: {"bleeding_radius": 20.0},
//!     thumbnail: "watercolor_wet.png",
//! )
//! ```
//! `graph` and `thumbnail` are relative to the preset's folder. Shipped presets live in
//! `assets/presets/` and are found by name (`atelier render --preset watercolor_wet`).

use crate::graph::ParamValue;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Preset", deny_unknown_fields)]
pub struct Preset {
    #[serde(default)]
    pub name: String,
    /// The graph the values are for, relative to the preset file's folder.
    #[serde(default)]
    pub graph: String,
    /// Exposed parameter name → value.
    pub values: BTreeMap<String, ParamValue>,
    /// Thumbnail image, relative to the preset file's folder.
    #[serde(default)]
    pub thumbnail: String,
}

/// Folder of the shipped presets inside a project.
pub const FOLDER: &str = "assets/presets";

/// Why a preset cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum PresetError {
    #[error("{}: cannot read preset: {source}", .path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}:{line}:{col}: malformed preset: {code}", .path.display())]
    Malformed {
        path: PathBuf,
        line: usize,
        col: usize,
        code: ron::Error,
    },
    /// A value that no shader could read: not finite as the 32-bit float it becomes.
    #[error("{}: value {value} of `{name}` is not a finite 32-bit number", .path.display())]
    NotFinite {
        path: PathBuf,
        name: String,
        value: ParamValue,
    },
    /// `known`: the presets the project ships, to choose from.
    #[error(
        "preset `{name}` not found ({} does not exist); shipped presets: {}",
        .path.display(),
        listed(.known)
    )]
    NotFound {
        name: String,
        path: PathBuf,
        known: Vec<String>,
    },
}

fn listed(names: &[String]) -> String {
    if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    }
}

/// For front ends that still report errors as text.
impl From<PresetError> for String {
    fn from(e: PresetError) -> String {
        e.to_string()
    }
}

pub fn load(path: &Path) -> Result<Preset, PresetError> {
    let text = crate::files::read_to_string(path).map_err(|source| PresetError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let preset: Preset = ron::from_str(&text).map_err(|e| PresetError::Malformed {
        path: path.to_path_buf(),
        line: e.span.start.line,
        col: e.span.start.col,
        code: e.code,
    })?;
    // Ranges and types depend on the graph and are checked when it compiles; finiteness is
    // the preset's own, so the error can name the preset file.
    for (name, value) in &preset.values {
        let numbers: &[f64] = match value {
            ParamValue::Number(x) => std::slice::from_ref(x),
            ParamValue::Vector(xs) => xs,
            _ => &[],
        };
        if numbers.iter().any(|x| !(*x as f32).is_finite()) {
            return Err(PresetError::NotFinite {
                path: path.to_path_buf(),
                name: name.clone(),
                value: value.clone(),
            });
        }
    }
    Ok(preset)
}

/// A preset by name (`assets/presets/NAME.ron` of the project) or by path (anything ending in
/// `.ron`). Returns the file and its contents.
pub fn find(project_root: &Path, name: &str) -> Result<(PathBuf, Preset), PresetError> {
    let path = if name.ends_with(".ron") {
        PathBuf::from(name)
    } else {
        project_root.join(FOLDER).join(format!("{name}.ron"))
    };
    if !path.is_file() {
        return Err(PresetError::NotFound {
            name: name.to_string(),
            path,
            known: names(project_root),
        });
    }
    let preset = load(&path)?;
    Ok((path, preset))
}

/// Names of the presets in the project's preset folder, sorted.
pub fn names(project_root: &Path) -> Vec<String> {
    let mut files = Vec::new();
    crate::files::collect_files(&project_root.join(FOLDER), "ron", &mut files);
    let mut names: Vec<String> = files
        .iter()
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().to_string()))
        .collect();
    names.sort();
    names
}

impl Preset {
    /// The preset's graph file, resolved against the preset file's folder.
    pub fn graph_path(&self, preset_file: &Path) -> Option<PathBuf> {
        (!self.graph.is_empty()).then(|| folder(preset_file).join(&self.graph))
    }

    /// The thumbnail file, resolved against the preset file's folder.
    pub fn thumbnail_path(&self, preset_file: &Path) -> Option<PathBuf> {
        (!self.thumbnail.is_empty()).then(|| folder(preset_file).join(&self.thumbnail))
    }
}

fn folder(file: &Path) -> &Path {
    file.parent().unwrap_or(Path::new("."))
}
