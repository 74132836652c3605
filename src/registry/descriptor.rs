//! Node-kind descriptors (`nodes/**/*.ron`): what the artist sees and what the compiler checks.

use super::ParamValue;
use super::socket::{Precision, SocketType};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Category {
    Scene,
    Input,
    Output,
    Pigment,
    Edge,
    Substrate,
    Abstraction,
    Oil,
    Charcoal,
    Util,
    /// Node groups (subgraphs used as nodes); no descriptor declares it.
    Group,
}

/// Kinds whose work is done in Rust rather than by a full-screen WGSL pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Builtin {
    /// Rasterizes the glTF scene into the G-buffer and control maps.
    Scene,
    /// Loads an image file.
    Image,
    /// Marks what the graph renders; runs no pass.
    Output,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SocketDesc {
    pub name: String,
    #[serde(rename = "type")]
    pub ty: SocketType,
    #[serde(default)]
    pub optional: bool,
    #[serde(default)]
    pub doc: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ParamType {
    /// WGSL `f32`.
    Float,
    /// WGSL `i32`.
    Int,
    /// WGSL `u32`, 0 or 1.
    Bool,
    /// WGSL `u32`, the index into `options`.
    Enum,
    /// WGSL `vec4<f32>`, linear RGBA (three values are completed with alpha 1).
    Color,
    /// WGSL `vec2<f32>`.
    Vec2,
    /// Not in the uniform; used by built-in kinds (file paths).
    Text,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamDesc {
    pub name: String,
    #[serde(rename = "type")]
    pub ty: ParamType,
    pub default: ParamValue,
    #[serde(default)]
    pub range: Option<(f64, f64)>,
    #[serde(default)]
    pub step: Option<f64>,
    #[serde(default)]
    pub options: Vec<String>,
    #[serde(default)]
    pub label: String,
    #[serde(default)]
    pub doc: String,
}

/// One full-screen pass of a multi-pass kind (for example the horizontal half of a separable
/// blur). Names refer to the kind's inputs, outputs and internal targets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PassDesc {
    pub name: String,
    /// Fragment entry point in the kind's WGSL.
    pub entry: String,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
}

/// Per-tier changes to a kind (DESIGN.md §8).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TierOverride {
    /// Parameter values that replace the graph's values at this tier.
    #[serde(default)]
    pub params: BTreeMap<String, ParamValue>,
    /// Resolution scale of the node's outputs and internal targets.
    #[serde(default)]
    pub scale: Option<f32>,
    /// Precision of named outputs or internal targets.
    #[serde(default)]
    pub precision: BTreeMap<String, Precision>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "NodeKind", deny_unknown_fields)]
pub struct Descriptor {
    pub name: String,
    #[serde(default)]
    pub label: String,
    pub category: Category,
    #[serde(default)]
    pub doc: String,
    /// WGSL file relative to `shaders/`; absent for built-in kinds.
    #[serde(default)]
    pub shader: Option<String>,
    #[serde(default)]
    pub builtin: Option<Builtin>,
    #[serde(default)]
    pub inputs: Vec<SocketDesc>,
    #[serde(default)]
    pub outputs: Vec<SocketDesc>,
    #[serde(default)]
    pub params: Vec<ParamDesc>,
    /// Intermediate targets of multi-pass kinds.
    #[serde(default)]
    pub internals: Vec<SocketDesc>,
    /// Empty: one pass, entry `fs_main`, reading every input and writing every output.
    #[serde(default)]
    pub passes: Vec<PassDesc>,
    /// When this condition on the parameters holds, the node is the identity and is elided like
    /// a muted node (for example `strength == 0`).
    #[serde(default)]
    pub identity: Option<String>,
    /// Which input each output passes through when the node is muted or elided. Outputs not
    /// listed take the input of the same name, else the first input of the same type.
    #[serde(default)]
    pub bypass: BTreeMap<String, String>,
    #[serde(default)]
    pub tiers: BTreeMap<super::Tier, TierOverride>,
}

impl Descriptor {
    pub fn input(&self, name: &str) -> Option<&SocketDesc> {
        self.inputs.iter().find(|s| s.name == name)
    }
    pub fn output(&self, name: &str) -> Option<&SocketDesc> {
        self.outputs.iter().find(|s| s.name == name)
    }
    pub fn param(&self, name: &str) -> Option<&ParamDesc> {
        self.params.iter().find(|p| p.name == name)
    }
    /// An output, input or internal target by name (pass descriptions use all three).
    pub fn target(&self, name: &str) -> Option<&SocketDesc> {
        self.outputs
            .iter()
            .chain(self.internals.iter())
            .chain(self.inputs.iter())
            .find(|s| s.name == name)
    }

    /// Spells out the implicit single pass of a shader kind (`fs_main`, all inputs → all
    /// outputs); done once when the kind loads, so `passes` is always complete.
    pub fn normalize_passes(&mut self) {
        if self.passes.is_empty() && self.builtin.is_none() {
            self.passes = vec![PassDesc {
                name: "main".to_string(),
                entry: "fs_main".to_string(),
                inputs: self.inputs.iter().map(|s| s.name.clone()).collect(),
                outputs: self.outputs.iter().map(|s| s.name.clone()).collect(),
            }];
        }
    }

    /// The input an output passes through when the node is muted or elided.
    pub fn bypass_input(&self, output: &str) -> Option<&SocketDesc> {
        let out = self.output(output)?;
        if let Some(name) = self.bypass.get(output) {
            return self.input(name);
        }
        self.input(output)
            .filter(|i| i.ty == out.ty)
            .or_else(|| self.inputs.iter().find(|i| i.ty == out.ty))
    }
}
