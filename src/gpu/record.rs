//! Recording: the encoder commands of prepared passes, bind groups against the pool, and the
//! read-back of pass timestamps.

use super::context::{Context, GpuError};
use super::executor::{FrameStats, Staged, view_of};
use super::pipelines::PipelineCache;
use super::pool::TexturePool;
use super::prepare::{ShaderPass, Source};
use crate::compile::{PassOp, Plan, PlanPass};
use crate::registry::{SamplerKind, TargetFormat};
use std::collections::HashMap;

/// The bind group of a prepared fullscreen pass against the current pool and staged files.
#[allow(clippy::too_many_arguments)]
pub(super) fn bind_group(
    ctx: &Context,
    pool: &TexturePool,
    pipelines: &PipelineCache,
    staging: &HashMap<String, Staged>,
    files: &[String],
    plan: &Plan,
    uniform: Option<&wgpu::Buffer>,
    label: &str,
    s: &ShaderPass,
) -> Result<wgpu::BindGroup, GpuError> {
    let zero = |format: TargetFormat| {
        pool.zero_view_cached(format)
            .ok_or_else(|| GpuError::Other("zero texture missing".to_string()))
    };
    let mut entries = Vec::with_capacity(s.bindings.len());
    for (binding, source) in &s.bindings {
        let resource = match source {
            Source::Params => match (s.params, uniform) {
                (Some((offset, size)), Some(buffer)) => {
                    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer,
                        offset,
                        size: wgpu::BufferSize::new(size),
                    })
                }
                _ => {
                    return Err(GpuError::Other(format!(
                        "{label}: shader reads params but the plan has none"
                    )));
                }
            },
            Source::Texture {
                resource: Some(r), ..
            } => wgpu::BindingResource::TextureView(view_of(pool, plan, *r)?),
            Source::Texture {
                resource: None,
                format,
            } => wgpu::BindingResource::TextureView(zero(*format)?),
            Source::File { key } => match files.contains(key).then(|| staging.get(key)).flatten() {
                Some(staged) => wgpu::BindingResource::TextureView(&staged.view),
                None => wgpu::BindingResource::TextureView(zero(TargetFormat::Rgba16Float)?),
            },
            Source::Sampler(SamplerKind::Linear) => {
                wgpu::BindingResource::Sampler(&pipelines.linear_sampler)
            }
            Source::Sampler(SamplerKind::Point) => {
                wgpu::BindingResource::Sampler(&pipelines.point_sampler)
            }
        };
        entries.push(wgpu::BindGroupEntry {
            binding: *binding,
            resource,
        });
    }
    Ok(ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout: &s.pipeline.layout,
        entries: &entries,
    }))
}

/// Records one prepared fullscreen pass: a triangle over its targets.
pub(super) fn record_shader(
    encoder: &mut wgpu::CommandEncoder,
    pool: &TexturePool,
    plan: &Plan,
    pass: &PlanPass,
    label: &str,
    s: &ShaderPass,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> Result<(), GpuError> {
    let mut attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = vec![None; s.outputs];
    for w in &pass.writes {
        if let Some(a) = attachments.get_mut(w.location as usize) {
            *a = Some(wgpu::RenderPassColorAttachment {
                view: view_of(pool, plan, w.resource)?,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            });
        }
    }
    let bind_group = s
        .bind_group
        .as_ref()
        .ok_or_else(|| GpuError::Other(format!("{label}: no bind group was prepared")))?;
    let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &attachments,
        depth_stencil_attachment: None,
        timestamp_writes: timestamps,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    rp.set_pipeline(&s.pipeline.pipeline);
    rp.set_bind_group(0, bind_group, &[]);
    if let Some(g) = &s.frame_group {
        rp.set_bind_group(1, g, &[]);
    }
    rp.draw(0..3, 0..1);
    Ok(())
}

/// Resolves the pass timestamps into a buffer the CPU can map.
pub(super) fn resolve_timestamps(
    ctx: &Context,
    encoder: &mut wgpu::CommandEncoder,
    query: &wgpu::QuerySet,
    passes: usize,
) -> wgpu::Buffer {
    let n = (passes * 2) as u64;
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("timestamps"),
        size: n * 8,
        usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let read = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("timestamps read"),
        size: n * 8,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    encoder.resolve_query_set(query, 0..n as u32, &buffer, 0);
    encoder.copy_buffer_to_buffer(&buffer, 0, &read, 0, n * 8);
    read
}

/// Waits for the frame and turns its timestamps into per-pass GPU times.
pub(super) fn read_timestamps(
    ctx: &Context,
    read: &wgpu::Buffer,
    plan: &Plan,
    stats: &mut FrameStats,
) -> Result<(), GpuError> {
    let (tx, rx) = std::sync::mpsc::channel();
    read.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    if let Ok(Ok(())) = rx.recv() {
        let period = f64::from(ctx.queue.get_timestamp_period());
        if let Ok(view) = read.slice(..).get_mapped_range() {
            let ticks: Vec<u64> = view
                .chunks_exact(8)
                .map(|c| u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
                .collect();
            for (i, p) in stats.passes.iter_mut().enumerate() {
                let is_render = !matches!(plan.passes[i].op, PassOp::Image) && !p.cached;
                if is_render {
                    let (a, b) = (ticks[2 * i], ticks[2 * i + 1]);
                    p.gpu_ms = Some(b.saturating_sub(a) as f64 * period / 1e6);
                }
            }
        }
        read.unmap();
    }
    Ok(())
}
