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

pub fn load(path: &Path) -> Result<Preset, String> {
    let text = crate::input_file::read_to_string(path)
        .map_err(|e| format!("{}: cannot read preset: {e}", path.display()))?;
    ron::from_str(&text).map_err(|e| {
        format!(
            "{}:{}:{}: malformed preset: {}",
            path.display(),
            e.span.start.line,
            e.span.start.col,
            e.code
        )
    })
}

/// A preset by name (`assets/presets/NAME.ron` of the project) or by path (anything ending in
/// `.ron`). Returns the file and its contents.
pub fn find(project_root: &Path, name: &str) -> Result<(PathBuf, Preset), String> {
    let path = if name.ends_with(".ron") {
        PathBuf::from(name)
    } else {
        project_root.join(FOLDER).join(format!("{name}.ron"))
    };
    if !path.is_file() {
        let known = names(project_root);
        return Err(format!(
            "preset `{name}` not found ({} does not exist); shipped presets: {}",
            path.display(),
            if known.is_empty() {
                "none".to_string()
            } else {
                known.join(", ")
            }
        ));
    }
    let preset = load(&path)?;
    Ok((path, preset))
}

/// Names of the presets in the project's preset folder, sorted.
pub fn names(project_root: &Path) -> Vec<String> {
    let mut files = Vec::new();
    crate::registry::collect_files(&project_root.join(FOLDER), "ron", &mut files);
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
