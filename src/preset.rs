//! Style presets: values for a graph's exposed parameters (thesis 6.1.1, DESIGN.md §4).
//!
//! ```ron
//! Preset(name: "soft", values: {"ambient": 0.4})
//! ```
//! The editor's preset browser (thumbnails, save, delete) builds on this file format.

use crate::graph::ParamValue;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Preset", deny_unknown_fields)]
pub struct Preset {
    #[serde(default)]
    pub name: String,
    /// Exposed parameter name → value.
    pub values: BTreeMap<String, ParamValue>,
}

pub fn load(path: &Path) -> Result<Preset, String> {
    let text = std::fs::read_to_string(path)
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
