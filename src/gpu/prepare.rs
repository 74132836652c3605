//! The prepare stage (record → compile → **prepare** → execute): turns a [`Plan`] into
//! prepared passes before anything is encoded. Pipelines are looked up or built here, every
//! pass's parameters and frame uniform get a place in one uniform buffer per plan, and bind
//! groups are built once and kept while the pool's textures and the staged files they name
//! stay the same. Errors (a kind the registry lost, a pipeline that does not build, a scene
//! variant that does not compose) surface here, not mid-frame.
//!
//! Rendering the same plan again (or one that differs only in parameter values, as a slider
//! makes) creates no GPU object: it rewrites the uniform buffer where the bytes changed.

use super::context::{Context, GpuError};
use super::pipelines::{CachedPipeline, FrameUniform, PipelineKey};
use crate::compile::{PassOp, Plan, PlanPass};
use crate::registry::{BindingKind, KindShader, Registry, SamplerKind, TargetFormat};
use std::sync::Arc;

/// What one binding of a fullscreen pass is bound to.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Source {
    Params,
    /// A plan resource, or the zero texture of the format for an unconnected input.
    Texture {
        resource: Option<usize>,
        format: TargetFormat,
    },
    /// A file texture of the node (`None`: not loaded; the zero texture).
    File {
        key: String,
    },
    Sampler(SamplerKind),
}

pub(super) struct ShaderPass {
    pub(super) pipeline: Arc<CachedPipeline>,
    pub(super) bindings: Vec<(u32, Source)>,
    /// (offset, size) of the pass's parameters in the plan's uniform buffer.
    pub(super) params: Option<(u64, u64)>,
    /// Offset of the pass's frame uniform.
    pub(super) frame: Option<u64>,
    /// Output locations of the pass's fragment shader.
    pub(super) outputs: usize,
    pub(super) bind_group: Option<wgpu::BindGroup>,
    pub(super) frame_group: Option<wgpu::BindGroup>,
}

pub(super) enum PreparedOp {
    Shader(Box<ShaderPass>),
    Scene {
        shader: Arc<KindShader>,
        entry: String,
        /// The pass's place among the plan's scene passes (its frame uniform).
        ordinal: usize,
        locations: usize,
        zbuffer: usize,
    },
    Image,
}

pub(super) struct PreparedPass {
    pub(super) label: String,
    pub(super) op: PreparedOp,
}

/// A plan ready to record.
pub(super) struct PreparedPlan {
    /// The plan it was prepared for, compared by shape (parameter values aside).
    pub(super) plan: Plan,
    pub(super) passes: Vec<PreparedPass>,
    pub(super) uniform: Option<wgpu::Buffer>,
    /// The bytes last written to `uniform`.
    pub(super) uniform_bytes: Vec<u8>,
    /// The pool and staging generations, and the file textures loaded, that the bind groups
    /// were built with.
    pub(super) bound_at: Option<(u64, u64, Vec<String>)>,
    /// The source hash of each pass's shader when it was prepared.
    pub(super) shader_hashes: Vec<u64>,
}

/// Whether two plans differ only in parameter values (uniform bytes and the parameters the
/// scene pass reads), so one's prepared passes serve the other.
pub(super) fn same_shape(a: &Plan, b: &Plan) -> bool {
    let pass_shape = |p: &PlanPass, q: &PlanPass| {
        p.node == q.node
            && p.kind == q.kind
            && p.pass == q.pass
            && p.op == q.op
            && p.reads == q.reads
            && p.writes == q.writes
            && p.uniform.len() == q.uniform.len()
    };
    a.width == b.width
        && a.height == b.height
        && a.tier == b.tier
        && a.slots == b.slots
        && a.resources == b.resources
        && a.passes.len() == b.passes.len()
        && a.passes
            .iter()
            .zip(&b.passes)
            .all(|(p, q)| pass_shape(p, q))
}

/// Staging key of a file texture (node ids and parameter names contain no `/`).
pub(super) fn file_key(node: &str, param: &str) -> String {
    format!("{node}/{param}")
}

fn align(offset: u64, to: u64) -> u64 {
    offset.div_ceil(to) * to
}

/// The format a fullscreen pass reads an input in: the resource's, or for an unconnected
/// input the one its socket type would have.
fn read_format(
    plan: &Plan,
    pass: &PlanPass,
    kind: &crate::registry::NodeKind,
    name: &str,
) -> TargetFormat {
    pass.reads
        .iter()
        .find(|r| r.name == name)
        .and_then(|r| r.resource)
        .map(|r| plan.resources[r].format)
        .unwrap_or_else(|| {
            kind.desc
                .target(name)
                .map(|s| s.ty.format(Default::default()))
                .unwrap_or(TargetFormat::Rgba16Float)
        })
}

/// The frame uniform of a fullscreen pass: its target's size against the render size.
pub(super) fn frame_uniform(plan: &Plan, pass: &PlanPass) -> FrameUniform {
    let (w, h) = pass
        .writes
        .first()
        .map(|w| {
            (
                plan.resources[w.resource].width,
                plan.resources[w.resource].height,
            )
        })
        .unwrap_or((plan.width, plan.height));
    FrameUniform {
        target_size: [w as f32, h as f32],
        render_size: [plan.width as f32, plan.height as f32],
        texel: [1.0 / w as f32, 1.0 / h as f32],
        scale: w as f32 / plan.width as f32,
        tier: plan.tier as u32,
    }
}

/// The bytes of the plan's uniform buffer: each pass's parameters, then its frame uniform,
/// at the offsets `layout` gave.
pub(super) fn uniform_bytes(plan: &Plan, passes: &[PreparedPass], size: u64) -> Vec<u8> {
    let mut bytes = vec![0u8; size as usize];
    for (pass, prepared) in plan.passes.iter().zip(passes) {
        let PreparedOp::Shader(s) = &prepared.op else {
            continue;
        };
        if let Some((offset, len)) = s.params {
            let at = offset as usize;
            bytes[at..at + len as usize].copy_from_slice(&pass.uniform);
        }
        if let Some(offset) = s.frame {
            let frame = frame_uniform(plan, pass);
            let at = offset as usize;
            bytes[at..at + std::mem::size_of::<FrameUniform>()]
                .copy_from_slice(bytemuck::bytes_of(&frame));
        }
    }
    bytes
}

/// Prepares a fullscreen pass: its pipeline (built once per key) and what each binding reads.
fn prepare_shader_pass(
    ctx: &Context,
    cache: &mut super::pipelines::PipelineCache,
    plan: &Plan,
    pass: &PlanPass,
    kind: &crate::registry::NodeKind,
    pass_index: usize,
    offset: &mut u64,
) -> Result<ShaderPass, GpuError> {
    let shader = kind
        .shader
        .as_ref()
        .ok_or_else(|| GpuError::Other(format!("kind `{}` has no shader", pass.kind)))?;
    let reflected =
        shader.reflection.passes.get(pass_index).ok_or_else(|| {
            GpuError::Other(format!("kind `{}` has no pass {pass_index}", pass.kind))
        })?;
    let mut writes: Vec<Option<TargetFormat>> = vec![None; reflected.outputs.len()];
    for w in &pass.writes {
        if let Some(slot) = writes.get_mut(w.location as usize) {
            *slot = Some(plan.resources[w.resource].format);
        }
    }
    let key = PipelineKey {
        kind: pass.kind.clone(),
        pass_index,
        source_hash: shader.composed.source_hash,
        reads: reflected
            .bindings
            .iter()
            .filter_map(|b| match &b.kind {
                BindingKind::Texture(name) => {
                    Some((b.binding, read_format(plan, pass, kind, name)))
                }
                BindingKind::File(_) => Some((b.binding, TargetFormat::Rgba16Float)),
                _ => None,
            })
            .collect(),
        writes,
    };
    let pipeline = cache.fullscreen(ctx, &key, shader)?;
    let alignment = u64::from(ctx.device.limits().min_uniform_buffer_offset_alignment);
    let mut params = None;
    let mut bindings = Vec::new();
    for b in &reflected.bindings {
        let source = match &b.kind {
            BindingKind::Frame => continue,
            BindingKind::Params => {
                if pass.uniform.is_empty() {
                    return Err(GpuError::Other(format!(
                        "{}: shader reads params but the plan has none",
                        pass.label()
                    )));
                }
                let at = align(*offset, alignment);
                *offset = at + pass.uniform.len() as u64;
                params = Some((at, pass.uniform.len() as u64));
                Source::Params
            }
            BindingKind::Texture(name) => Source::Texture {
                resource: pass
                    .reads
                    .iter()
                    .find(|r| &r.name == name)
                    .and_then(|r| r.resource),
                format: read_format(plan, pass, kind, name),
            },
            BindingKind::File(param) => Source::File {
                key: file_key(&pass.node, param),
            },
            BindingKind::Sampler(s) => Source::Sampler(*s),
        };
        bindings.push((b.binding, source));
    }
    let frame = pipeline.uses_frame.then(|| {
        let at = align(*offset, alignment);
        *offset = at + std::mem::size_of::<FrameUniform>() as u64;
        at
    });
    Ok(ShaderPass {
        pipeline,
        bindings,
        params,
        frame,
        outputs: reflected.outputs.len(),
        bind_group: None,
        frame_group: None,
    })
}

/// Prepares every pass of `plan`: pipelines, binding sources and the uniform layout. Bind
/// groups are made later ([`super::Executor`] binds them against the pool).
pub(super) fn prepare_passes(
    ctx: &Context,
    cache: &mut super::pipelines::PipelineCache,
    registry: &Registry,
    plan: &Plan,
) -> Result<(Vec<PreparedPass>, u64), GpuError> {
    let mut offset = 0u64;
    let mut ordinal = 0;
    let mut passes = Vec::with_capacity(plan.passes.len());
    for pass in &plan.passes {
        let kind = registry.get(&pass.kind).ok_or_else(|| {
            GpuError::Other(format!(
                "plan names kind `{}` that the registry no longer has",
                pass.kind
            ))
        })?;
        let op =
            match &pass.op {
                PassOp::Shader { pass_index, .. } => PreparedOp::Shader(Box::new(
                    prepare_shader_pass(ctx, cache, plan, pass, kind, *pass_index, &mut offset)?,
                )),
                PassOp::Scene { entry, zbuffer } => {
                    let shader = kind.shader.clone().ok_or_else(|| {
                        GpuError::Other("the scene kind has no shader".to_string())
                    })?;
                    let locations = kind
                        .desc
                        .passes
                        .iter()
                        .find(|p| p.name == pass.pass)
                        .map(|p| p.outputs.len())
                        .unwrap_or(0);
                    ordinal += 1;
                    PreparedOp::Scene {
                        shader,
                        entry: entry.clone(),
                        ordinal: ordinal - 1,
                        locations,
                        zbuffer: *zbuffer,
                    }
                }
                PassOp::Image => PreparedOp::Image,
            };
        passes.push(PreparedPass {
            label: pass.label(),
            op,
        });
    }
    Ok((passes, offset))
}
