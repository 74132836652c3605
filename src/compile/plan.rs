//! The compiled plan: plain data, printable, comparable in tests.

use super::Tier;
use crate::graph::ParamValue;
use crate::registry::{SocketType, TargetFormat};
use serde::Serialize;
use std::collections::BTreeMap;

/// One logical target version. Every output of every pass is a new version, so a node that
/// "rewrites" a target (MNPR's in-place passes) reads the old version and writes a new one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Resource {
    /// `node.socket`, or `node.name#internal` / `node.pass#zbuffer`.
    pub name: String,
    pub socket_type: SocketType,
    pub format: TargetFormat,
    pub width: u32,
    pub height: u32,
    /// Pooled texture it lives in.
    pub slot: usize,
    pub first_pass: usize,
    /// Last pass that reads it; `passes.len()` for requested outputs (they outlive the frame).
    pub last_pass: usize,
}

impl Resource {
    pub fn bytes(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height) * self.format.bytes_per_pixel()
    }
}

/// A pooled texture shared by resources with disjoint lifetimes and equal descriptions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Slot {
    pub format: TargetFormat,
    pub width: u32,
    pub height: u32,
    pub bytes: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum PassOp {
    /// A full-screen pass of a WGSL kind.
    Shader { pass_index: usize, entry: String },
    /// A geometry pass of the scene kind (`entry` picks surface or control outputs).
    Scene { entry: String, zbuffer: usize },
    /// Upload of an image file (the `path` parameter).
    Image,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PassRead {
    /// Texture binding name (input socket or internal target).
    pub name: String,
    /// `None`: an optional input left unconnected (bound to zeros).
    pub resource: Option<usize>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PassWrite {
    /// Fragment output location.
    pub location: u32,
    pub name: String,
    pub resource: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanPass {
    pub node: String,
    pub kind: String,
    pub pass: String,
    pub op: PassOp,
    pub reads: Vec<PassRead>,
    /// Only the outputs something needs; the others are left out of the pipeline.
    pub writes: Vec<PassWrite>,
    #[serde(skip)]
    pub uniform: Vec<u8>,
    #[serde(skip)]
    pub params: BTreeMap<String, ParamValue>,
}

impl PlanPass {
    pub fn label(&self) -> String {
        if self.pass == "main" {
            self.node.clone()
        } else {
            format!("{}/{}", self.node, self.pass)
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanOutput {
    /// As requested (`out.color`, or a `--target`).
    pub socket: String,
    /// The active output producing it after pass-through.
    pub source: String,
    pub resource: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Elided {
    pub node: String,
    /// `muted`, or `identity: <condition>`.
    pub reason: String,
}

/// A scene-relative parameter of a node in the plan (a distance in scene units,
/// `compile::scene_relative`) and the value its passes use.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneRelative {
    pub node: String,
    pub param: String,
    /// `auto` (follows the scene as the camera sees it) or `absolute` (the node's value).
    pub mode: String,
    /// The value in use.
    pub value: ParamValue,
    /// How the value came about.
    pub source: String,
    /// The rule that derives it, while in `auto`.
    #[serde(skip)]
    pub(super) rule: Option<usize>,
    /// The node's passes, and the parameter's byte offset in their uniform.
    #[serde(skip)]
    pub(super) passes: Vec<usize>,
    #[serde(skip)]
    pub(super) offset: Option<u32>,
}

/// A material override of a `scene` node that changes the objects' materials (mix above 0,
/// `scene::material::MaterialOverrides`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MaterialOverride {
    pub node: String,
    pub param: String,
    pub value: ParamValue,
    /// 1: every object takes the value; below: a blend with each object's own.
    pub mix: f64,
}

/// What the plan's tier changed in one node: the descriptor's overrides for that tier.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TierChange {
    pub node: String,
    pub kind: String,
    /// `param = value`, `scale 0.5`, `target f32`, in the descriptor's order.
    pub changes: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Plan {
    pub tier: Tier,
    pub width: u32,
    pub height: u32,
    pub passes: Vec<PlanPass>,
    pub resources: Vec<Resource>,
    pub slots: Vec<Slot>,
    pub outputs: Vec<PlanOutput>,
    /// Nodes the requested outputs do not need.
    pub culled: Vec<String>,
    /// Nodes passed through without a pass.
    pub elided: Vec<Elided>,
    /// Bytes of pooled textures.
    pub memory_bytes: u64,
    /// Bytes if every resource had its own texture.
    pub memory_bytes_without_reuse: u64,
    /// Distances in scene units and the values in use ([`Plan::resolve_scene`]).
    pub scene_relative: Vec<SceneRelative>,
    /// The style's material overrides that change the objects, per `scene` node.
    pub material_overrides: Vec<MaterialOverride>,
    /// The nodes the tier changes, and how (`check --plan`).
    pub tier_changes: Vec<TierChange>,
    /// Every resource has its own texture ([`Plan::keep_targets`]).
    pub targets_kept: bool,
}

/// Bytes a pass moves through memory at the plan's size: every texel of every target it reads
/// and writes, once (the floor a bandwidth-bound GPU cannot beat; filters that read a texel
/// many times hit the cache, and the scene pass's geometry is left out).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PassTraffic {
    pub pass: String,
    pub read_bytes: u64,
    pub written_bytes: u64,
}

impl Plan {
    /// The memory traffic of every pass (see [`PassTraffic`]).
    pub fn traffic(&self) -> Vec<PassTraffic> {
        let bytes = |r: usize| self.resources.get(r).map_or(0, Resource::bytes);
        self.passes
            .iter()
            .map(|p| {
                let mut read: u64 = p.reads.iter().filter_map(|r| r.resource).map(bytes).sum();
                let mut written: u64 = p.writes.iter().map(|w| bytes(w.resource)).sum();
                match &p.op {
                    // The depth buffer is written and tested against.
                    PassOp::Scene { zbuffer, .. } => {
                        read += bytes(*zbuffer);
                        written += bytes(*zbuffer);
                    }
                    // A copy reads what it writes.
                    PassOp::Image => read += written,
                    PassOp::Shader { .. } => {}
                }
                PassTraffic {
                    pass: p.label(),
                    read_bytes: read,
                    written_bytes: written,
                }
            })
            .collect()
    }

    /// Pools the resources into slots (`super::slots`) and sums the memory figures.
    pub(super) fn assign_slots(&mut self) {
        self.slots = super::slots::assign(&mut self.resources, self.passes.len());
        self.memory_bytes = self.slots.iter().map(|s| s.bytes).sum();
        self.memory_bytes_without_reuse = self.resources.iter().map(Resource::bytes).sum();
    }

    /// Gives every resource its own texture, so each target still holds what it last held
    /// after the frame: what lets the executor's pass cache skip passes whose inputs did not
    /// change. Costs [`Plan::memory_bytes_without_reuse`] instead of the pooled figure.
    pub fn keep_targets(&mut self) {
        self.slots = super::slots::own(&mut self.resources);
        self.memory_bytes = self.memory_bytes_without_reuse;
        self.targets_kept = true;
    }

    /// Human-readable pass list, culled nodes and memory figures (`atelier check --plan`).
    pub fn describe(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "plan: {} pass(es) at {}x{} ({} tier)",
            self.passes.len(),
            self.width,
            self.height,
            self.tier
        );
        for (i, p) in self.passes.iter().enumerate() {
            let reads: Vec<String> = p
                .reads
                .iter()
                .map(|r| match r.resource {
                    Some(id) => format!("{}={}", r.name, self.resources[id].name),
                    None => format!("{}=zero", r.name),
                })
                .collect();
            let writes: Vec<String> = p
                .writes
                .iter()
                .map(|w| {
                    format!(
                        "{}→slot{}",
                        self.resources[w.resource].name, self.resources[w.resource].slot
                    )
                })
                .collect();
            let _ = writeln!(
                s,
                "  {i:3} {:<24} [{}] reads {{{}}} writes {{{}}}",
                p.label(),
                p.kind,
                reads.join(", "),
                writes.join(", ")
            );
        }
        for o in &self.outputs {
            let _ = writeln!(s, "output: {} ← {}", o.socket, o.source);
        }
        let _ = writeln!(
            s,
            "culled: {}",
            if self.culled.is_empty() {
                "none".to_string()
            } else {
                self.culled.join(", ")
            }
        );
        if !self.elided.is_empty() {
            let e: Vec<String> = self
                .elided
                .iter()
                .map(|e| format!("{} ({})", e.node, e.reason))
                .collect();
            let _ = writeln!(s, "passed through: {}", e.join(", "));
        }
        for r in &self.scene_relative {
            let _ = writeln!(
                s,
                "in use: {}.{} = {} ({})",
                r.node,
                r.param,
                rounded(&r.value),
                r.source
            );
        }
        let scene_nodes: std::collections::BTreeSet<&str> = self
            .passes
            .iter()
            .filter(|p| matches!(p.op, PassOp::Scene { .. }))
            .map(|p| p.node.as_str())
            .collect();
        for node in scene_nodes {
            let o: Vec<String> = self
                .material_overrides
                .iter()
                .filter(|o| o.node == node)
                .map(|o| format!("{} = {} × mix {}", o.param, rounded(&o.value), o.mix))
                .collect();
            let _ = writeln!(
                s,
                "material overrides of `{node}`: {}",
                if o.is_empty() {
                    "none (every object as authored)".to_string()
                } else {
                    o.join(", ")
                }
            );
        }
        if self.tier_changes.is_empty() {
            let _ = writeln!(s, "{} tier changes: nothing", self.tier);
        }
        for c in &self.tier_changes {
            let _ = writeln!(
                s,
                "{} tier changes `{}` [{}]: {}",
                self.tier,
                c.node,
                c.kind,
                c.changes.join(", ")
            );
        }
        let _ = writeln!(
            s,
            "targets: {} resource(s) in {} pooled texture(s); memory {} bytes (without reuse {} bytes)",
            self.resources.len(),
            self.slots.len(),
            self.memory_bytes,
            self.memory_bytes_without_reuse
        );
        s
    }
}

/// A value for people: vectors to 4 significant decimals (a derived range is an f32).
fn rounded(v: &ParamValue) -> String {
    match v {
        ParamValue::Vector(xs) => {
            let parts: Vec<String> = xs
                .iter()
                .map(|x| {
                    let t = format!("{x:.4}");
                    let t = t.trim_end_matches('0').trim_end_matches('.');
                    t.to_string()
                })
                .collect();
            format!("({})", parts.join(", "))
        }
        other => other.to_string(),
    }
}
