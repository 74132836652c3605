//! Scene-relative parameters: distances in scene units (the NPR preparation's depth and
//! atmosphere ranges) whose automatic value follows the scene as the camera sees it, so that a
//! scene modelled at any scale, or seen from any distance, keeps its look.
//!
//! A kind opts in by declaring, next to a `Vec2` parameter named in [`RULES`], an `Enum`
//! parameter `<name>_mode` with the options `auto` and `absolute`. In `auto` the compiler
//! records where the value sits in the kind's uniform, and [`Plan::resolve_scene`] writes the
//! value derived from the visible depth there once the scene and camera are known (the node's
//! own value stays in place until then: it is the fallback when no scene is in view). In
//! `absolute` the node's value is used as written. Either way the plan lists the value in use
//! (`atelier check --plan`, the editor's inspector).

use super::plan::{Plan, SceneRelative};
use crate::graph::ParamValue;
use crate::registry::{NodeKind, ParamType};
use std::collections::BTreeMap;

/// Eye depths (scene units along the view direction) of the nearest and the farthest surface
/// in view (the scene layer measures them: `scene::view`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisibleDepth {
    pub near: f32,
    pub far: f32,
}

/// What a derived distance is measured in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference {
    /// The eye depth of the nearest surface in view.
    Near,
    /// The eye depth of the farthest surface in view.
    Far,
}

/// How one scene-relative parameter derives its `[start, end]` from the visible depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule {
    pub param: &'static str,
    pub start: (f32, Reference),
    pub end: (f32, Reference),
}

/// The distances of the shipped kinds.
///
/// The depth range starts at the nearest surface in view and ends at 3.3 × the farthest: on
/// the generated still life (visible depths 7.8–15.2) that is MNPR's (8, 50) within 3 %, so
/// the shipped look stays MNPR's, and every visible surface lands in [0, 0.31], below the
/// background's 1 (MNPR's absolute range puts objects beyond 50 units *behind* the
/// background, and farther ones into the paper). Scaling the scene and the camera together
/// scales the range with them: normalized depth, and every effect that reads it, does not
/// change.
///
/// The atmosphere keeps MNPR's ratio to the depth range, (25, 300) = (0.5, 6) × 50: it starts
/// at 1.65 × the farthest visible depth, beyond every surface in view, so by default nothing
/// fades (as on MNPR's own scenes); an artist who wants distant objects to fade sets it
/// absolute.
pub const RULES: [Rule; 2] = [
    Rule {
        param: "depth_range",
        start: (1.0, Reference::Near),
        end: (3.3, Reference::Far),
    },
    Rule {
        param: "atmosphere_range",
        start: (1.65, Reference::Far),
        end: (19.8, Reference::Far),
    },
];

/// The options of a `<name>_mode` parameter.
pub const MODES: [&str; 2] = ["auto", "absolute"];

impl Rule {
    /// The derived `[start, end]` for a visible depth.
    pub fn derive(&self, depth: VisibleDepth) -> [f32; 2] {
        let at = |(k, r): (f32, Reference)| match r {
            Reference::Near => k * depth.near,
            Reference::Far => k * depth.far,
        };
        [at(self.start), at(self.end)]
    }

    fn describe(&self) -> String {
        let term = |(k, r): (f32, Reference)| {
            let what = match r {
                Reference::Near => "nearest",
                Reference::Far => "farthest",
            };
            if k == 1.0 {
                what.to_string()
            } else {
                format!("{k} × {what}")
            }
        };
        format!("{} to {}", term(self.start), term(self.end))
    }
}

/// The scene-relative parameters of one node whose passes are `passes` (indices into the
/// plan), with the node's resolved parameter values.
pub(super) fn of_node(
    node: &str,
    kind: &NodeKind,
    params: &BTreeMap<String, ParamValue>,
    passes: &[usize],
) -> Vec<SceneRelative> {
    let mut out = Vec::new();
    let layout = kind
        .shader
        .as_ref()
        .and_then(|s| s.reflection.uniform.as_ref());
    for (r, rule) in RULES.iter().enumerate() {
        let mode_name = format!("{}_mode", rule.param);
        let declared = kind
            .desc
            .param(rule.param)
            .is_some_and(|p| p.ty == ParamType::Vec2)
            && kind.desc.param(&mode_name).is_some_and(|p| {
                p.ty == ParamType::Enum && p.options.iter().map(String::as_str).eq(MODES)
            });
        if !declared {
            continue;
        }
        let Some(value) = params.get(rule.param).cloned() else {
            continue;
        };
        let auto = !matches!(params.get(&mode_name), Some(ParamValue::Number(m)) if *m >= 0.5);
        let offset = layout.and_then(|l| {
            l.fields
                .iter()
                .find(|f| f.param == rule.param && f.ty == ParamType::Vec2)
                .map(|f| f.offset)
        });
        out.push(SceneRelative {
            node: node.to_string(),
            param: rule.param.to_string(),
            mode: if auto { MODES[0] } else { MODES[1] }.to_string(),
            value,
            source: if auto {
                "auto, not resolved yet: the node's value".to_string()
            } else {
                "absolute: the node's value".to_string()
            },
            rule: auto.then_some(r),
            passes: passes.to_vec(),
            offset,
        });
    }
    out
}

impl Plan {
    /// Writes the automatic values of the plan's scene-relative parameters for the surfaces
    /// the camera sees (`Err`: why there is no visible depth; the nodes' own values stay).
    pub fn resolve_scene(&mut self, depth: Result<VisibleDepth, String>) {
        for s in &mut self.scene_relative {
            let Some(rule) = s.rule.and_then(|r| RULES.get(r)) else {
                continue;
            };
            let d = match &depth {
                Ok(d) => *d,
                Err(why) => {
                    s.source = format!("auto: {why}; the node's value");
                    continue;
                }
            };
            let v = rule.derive(d);
            if let Some(at) = s.offset {
                for &p in &s.passes {
                    let Some(pass) = self.passes.get_mut(p) else {
                        continue;
                    };
                    for (k, x) in v.iter().enumerate() {
                        let i = at as usize + 4 * k;
                        if let Some(dst) = pass.uniform.get_mut(i..i + 4) {
                            dst.copy_from_slice(&x.to_le_bytes());
                        }
                    }
                }
            }
            s.value = ParamValue::Vector(v.iter().map(|x| f64::from(*x)).collect());
            s.source = format!(
                "auto: {} eye depth in view ({:.2}–{:.2})",
                rule.describe(),
                d.near,
                d.far
            );
        }
    }

    /// Whether a scene-relative parameter waits for the scene's visible depth.
    pub fn needs_visible_depth(&self) -> bool {
        self.scene_relative.iter().any(|s| s.rule.is_some())
    }
}

/// The material overrides of a `scene` node that change the objects (mix above 0).
pub(super) fn material_overrides(
    node: &str,
    params: &BTreeMap<String, ParamValue>,
) -> Vec<super::plan::MaterialOverride> {
    // A mix is clamped to [0, 1] and a non-finite one is 0, as the scene pass reads it.
    MATERIAL_OVERRIDES
        .iter()
        .map(|names| {
            let mix = match params.get(names.1) {
                Some(ParamValue::Number(v)) if v.is_finite() => v.clamp(0.0, 1.0) as f32,
                _ => 0.0,
            };
            (names, mix)
        })
        .filter(|(_, mix)| *mix > 0.0)
        .filter_map(|((value, _), mix)| {
            Some(super::plan::MaterialOverride {
                node: node.to_string(),
                param: value.to_string(),
                value: params.get(*value)?.clone(),
                mix: f64::from(mix),
            })
        })
        .collect()
}

/// The override parameters of the `scene` kind: (value, mix) names, in
/// `scene::material::MaterialOverrides` order. `nodes/scene/scene.ron` declares them.
pub const MATERIAL_OVERRIDES: [(&str, &str); 7] = [
    ("tint", "tint_mix"),
    ("diffuse_factor", "diffuse_factor_mix"),
    ("shade_wrap", "shade_wrap_mix"),
    ("shade_color", "shade_color_mix"),
    ("cangiante", "cangiante_mix"),
    ("dilute", "dilute_mix"),
    ("specular_transparency", "specular_transparency_mix"),
];
