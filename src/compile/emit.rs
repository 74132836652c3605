//! Stage 6: pass expansion. Every kept pass of every needed node, in order, becomes a
//! [`PlanPass`]; every target it writes becomes a new [`Resource`] version whose lifetime runs
//! to its last read.

use super::cull::{Needs, PassInput, PassTables};
use super::plan::{Elided, PassOp, PassRead, PassWrite, Plan, PlanOutput, PlanPass, Resource};
use super::resolve::{Active, NodeInfo};
use super::{MAX_SIZE, Request, scene_relative};
use crate::graph::ParamValue;
use crate::registry::{
    Builtin, ParamType, PassDesc, Precision, SocketType, TargetFormat, TierOverride, UniformLayout,
};
use std::collections::BTreeMap;

/// The plan's passes, resources, outputs, culled and elided nodes; slots are not assigned yet.
pub(super) fn expand(
    active: &Active,
    tables: &PassTables,
    needs: &Needs,
    order: &[usize],
    request: &Request,
) -> Plan {
    let mut expansion = Expansion {
        plan: Plan {
            tier: request.tier,
            width: request.width,
            height: request.height,
            ..Plan::default()
        },
        resource_of: active
            .nodes
            .iter()
            .map(|i| vec![None; i.kind.desc.outputs.len() + i.kind.desc.internals.len()])
            .collect(),
    };
    for &i in order {
        if needs.needed[i] != 0 {
            expansion.node(active, tables, needs, i, request);
        }
    }
    let Expansion {
        mut plan,
        resource_of,
    } = expansion;
    let end = plan.passes.len();
    for (asked, (si, so)) in &needs.outputs {
        if let Some(r) = resource_of[*si][*so] {
            plan.resources[r].last_pass = end;
            let info = &active.nodes[*si];
            plan.outputs.push(PlanOutput {
                socket: asked.to_string(),
                source: format!("{}.{}", info.id, info.kind.desc.outputs[*so].name),
                resource: r,
            });
        }
    }
    plan.culled = needs.culled(active);
    plan.elided = needs
        .elided
        .iter()
        .map(|(node, reason)| Elided {
            node: node.clone(),
            reason: reason.clone(),
        })
        .collect();
    plan
}

struct Expansion {
    plan: Plan,
    /// node → target (outputs, then internals) → resource.
    resource_of: Vec<Vec<Option<usize>>>,
}

/// What one node's passes share.
struct NodePasses<'a> {
    info: &'a NodeInfo<'a>,
    tier: Option<&'a TierOverride>,
    width: u32,
    height: u32,
    /// Targets to write (needed outputs and the internals kept passes read).
    wanted: u64,
    uniform: Vec<u8>,
    params: BTreeMap<String, ParamValue>,
}

impl Expansion {
    /// The kept passes of a needed node, and its scene-relative parameters and material
    /// overrides.
    fn node(
        &mut self,
        active: &Active,
        tables: &PassTables,
        needs: &Needs,
        i: usize,
        request: &Request,
    ) {
        let info = &active.nodes[i];
        let desc = &info.kind.desc;
        let table = tables.of(i);
        let tier = desc.tiers.get(&request.tier);
        let scale = tier.and_then(|t| t.scale).unwrap_or(1.0);
        let (width, height) = scaled(request.width, request.height, scale);
        let (passes, wanted) = table.needed(needs.needed[i]);
        let node = NodePasses {
            info,
            tier,
            width,
            height,
            wanted,
            uniform: info
                .kind
                .shader
                .as_ref()
                .and_then(|s| s.reflection.uniform.as_ref())
                .map(|layout| uniform_bytes(layout, &info.params))
                .unwrap_or_default(),
            params: pass_params(info),
        };
        let first_pass = self.plan.passes.len();
        for &p in &passes {
            let pass_index = self.plan.passes.len();
            let pass_desc = &desc.passes[p];
            let reads = self.reads(needs, i, pass_desc, &table.passes[p].inputs, pass_index);
            let writes = self.writes(&node, i, &table.passes[p].outputs, pass_index);
            let Some(op) = self.op(&node, p, pass_desc, pass_index) else {
                continue;
            };
            self.plan.passes.push(PlanPass {
                node: info.id.to_string(),
                kind: desc.name.clone(),
                pass: pass_desc.name.clone(),
                op,
                reads,
                writes,
                uniform: node.uniform.clone(),
                params: node.params.clone(),
            });
        }
        let own: Vec<usize> = (first_pass..self.plan.passes.len()).collect();
        self.plan.scene_relative.extend(scene_relative::of_node(
            info.id,
            info.kind,
            &info.params,
            &own,
        ));
        if desc.builtin == Some(Builtin::Scene) {
            self.plan
                .material_overrides
                .extend(scene_relative::material_overrides(info.id, &info.params));
        }
    }

    /// The textures a pass of node `i` binds (`inputs`: where each of the pass's inputs
    /// reads from); each read extends its resource's lifetime.
    fn reads(
        &mut self,
        needs: &Needs,
        i: usize,
        pass_desc: &PassDesc,
        inputs: &[PassInput],
        pass_index: usize,
    ) -> Vec<PassRead> {
        let mut reads = Vec::with_capacity(pass_desc.inputs.len());
        for (name, input) in pass_desc.inputs.iter().zip(inputs) {
            let resource = match *input {
                PassInput::Socket(k) => needs.input_src[i][k]
                    .flatten()
                    .and_then(|(si, so)| self.resource_of[si][so]),
                PassInput::Own(t) => self.resource_of[i][t],
            };
            if let Some(r) = resource {
                let res = &mut self.plan.resources[r];
                res.last_pass = res.last_pass.max(pass_index);
            }
            reads.push(PassRead {
                name: name.clone(),
                resource,
            });
        }
        reads
    }

    /// A new resource version for every wanted target a pass of node `i` writes (`outputs`:
    /// the target of each location).
    fn writes(
        &mut self,
        node: &NodePasses,
        i: usize,
        outputs: &[usize],
        pass_index: usize,
    ) -> Vec<PassWrite> {
        let info = node.info;
        let desc = &info.kind.desc;
        let mut writes = Vec::new();
        for (location, &t) in outputs.iter().enumerate() {
            if node.wanted & (1 << t) == 0 {
                continue;
            }
            let is_output = t < desc.outputs.len();
            let socket = if is_output {
                &desc.outputs[t]
            } else {
                &desc.internals[t - desc.outputs.len()]
            };
            let precision = node
                .tier
                .and_then(|o| o.precision.get(&socket.name))
                .copied()
                .unwrap_or(Precision::Default);
            let r = self.plan.resources.len();
            self.plan.resources.push(Resource {
                name: if is_output {
                    format!("{}.{}", info.id, socket.name)
                } else {
                    format!("{}.{}#internal", info.id, socket.name)
                },
                socket_type: socket.ty,
                format: socket.ty.format(precision),
                width: node.width,
                height: node.height,
                slot: 0,
                first_pass: pass_index,
                last_pass: pass_index,
            });
            self.resource_of[i][t] = Some(r);
            writes.push(PassWrite {
                location: location as u32,
                name: socket.name.clone(),
                resource: r,
            });
        }
        writes
    }

    /// What runs for pass `p`; `None` for the `output` kind, which runs nothing. A scene pass
    /// gets its own depth buffer, a resource that lives for the pass.
    fn op(
        &mut self,
        node: &NodePasses,
        p: usize,
        pass_desc: &PassDesc,
        pass_index: usize,
    ) -> Option<PassOp> {
        Some(match node.info.kind.desc.builtin {
            Some(Builtin::Scene) => {
                let r = self.plan.resources.len();
                self.plan.resources.push(Resource {
                    name: format!("{}.{}#zbuffer", node.info.id, pass_desc.name),
                    socket_type: SocketType::Depth,
                    format: TargetFormat::Depth32Float,
                    width: node.width,
                    height: node.height,
                    slot: 0,
                    first_pass: pass_index,
                    last_pass: pass_index,
                });
                PassOp::Scene {
                    entry: pass_desc.entry.clone(),
                    zbuffer: r,
                }
            }
            Some(Builtin::Image) => PassOp::Image,
            Some(Builtin::Output) => return None,
            None => PassOp::Shader {
                pass_index: p,
                entry: pass_desc.entry.clone(),
            },
        })
    }
}

/// The parameters a pass carries besides its uniform: built-in kinds read all of theirs;
/// shader kinds only the `Text` ones (file textures), the rest travels in the uniform.
fn pass_params(info: &NodeInfo) -> BTreeMap<String, ParamValue> {
    let desc = &info.kind.desc;
    if desc.builtin.is_some() {
        info.params.clone()
    } else {
        info.params
            .iter()
            .filter(|(k, _)| desc.param(k).is_some_and(|p| p.ty == ParamType::Text))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect()
    }
}

fn scaled(width: u32, height: u32, scale: f32) -> (u32, u32) {
    let s = |v: u32| ((v as f32 * scale).round() as u32).clamp(1, MAX_SIZE);
    (s(width), s(height))
}

/// Packs resolved parameter values at the offsets naga computed for the WGSL struct.
pub fn uniform_bytes(layout: &UniformLayout, params: &BTreeMap<String, ParamValue>) -> Vec<u8> {
    let mut bytes = vec![0u8; layout.size as usize];
    for f in &layout.fields {
        let Some(v) = params.get(&f.param) else {
            continue;
        };
        let at = f.offset as usize;
        let mut put = |i: usize, b: [u8; 4]| {
            if let Some(dst) = bytes.get_mut(at + 4 * i..at + 4 * i + 4) {
                dst.copy_from_slice(&b);
            }
        };
        match (f.ty, v) {
            (ParamType::Float, ParamValue::Number(x)) => put(0, (*x as f32).to_le_bytes()),
            (ParamType::Int, ParamValue::Number(x)) => put(0, (*x as i32).to_le_bytes()),
            (ParamType::Enum, ParamValue::Number(x)) => put(0, (*x as u32).to_le_bytes()),
            (ParamType::Bool, ParamValue::Bool(b)) => put(0, u32::from(*b).to_le_bytes()),
            (ParamType::Color | ParamType::Vec2, ParamValue::Vector(xs)) => {
                let n = if f.ty == ParamType::Color { 4 } else { 2 };
                for k in 0..n {
                    let x = xs.get(k).copied().unwrap_or(1.0);
                    put(k, (x as f32).to_le_bytes());
                }
            }
            _ => {}
        }
    }
    bytes
}
