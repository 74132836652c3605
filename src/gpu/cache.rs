//! The pass cache: between two renders of the same prepared plan, a pass whose inputs,
//! parameters, scene state and size did not change is not recorded again, and its targets
//! keep what it wrote last time.
//!
//! Every pass gets a content key per frame: its shader's source hash, its uniform bytes
//! (parameters and frame uniform), the keys of the targets it reads, its staged file or
//! image, and for the scene pass the scene's own key ([`super::ScenePass::content_key`]). The
//! cache remembers which key each pooled texture holds. A pass is skipped when every texture it
//! writes already holds the key it would write. That is exact whatever the pooling: a target
//! that a later pass of the last frame overwrote (two resources sharing a texture) no longer
//! holds its key, so its pass runs again. [`crate::compile::Plan::keep_targets`] gives every
//! target its own texture so that nothing is overwritten and an edit re-runs only the passes
//! downstream of it.

use super::executor::{FrameInputs, Staged};
use super::pool::TexturePool;
use super::prepare::{PreparedOp, PreparedPlan, Source};
use crate::compile::Plan;
use std::collections::HashMap;
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

#[derive(Debug, Default)]
pub(super) struct PassCache {
    /// Per pooled slot: the texture (its pool id) and the content key of what it holds. A
    /// slot whose texture was re-made holds nothing; one whose plan changed still holds what
    /// it held, so a plan of another shape (a node muted, an output added) re-runs only the
    /// passes whose targets moved.
    holds: Vec<Option<(u64, u64)>>,
}

impl PassCache {
    /// Forgets every texture's contents (another plan, a reloaded shader, a failed frame).
    pub(super) fn forget(&mut self) {
        self.holds.clear();
    }

    /// Which passes of this frame can be skipped, and the content key of every resource.
    pub(super) fn plan_frame(
        &mut self,
        plan: &Plan,
        prepared: &PreparedPlan,
        staging: &HashMap<String, Staged>,
        inputs: &FrameInputs,
        pool: &TexturePool,
    ) -> (Vec<bool>, Vec<u64>) {
        self.holds.resize(plan.slots.len(), None);
        let keys = content_keys(plan, prepared, staging, inputs);
        let skip = plan
            .passes
            .iter()
            .map(|pass| {
                !pass.writes.is_empty()
                    && pass.writes.iter().all(|w| {
                        let slot = plan.resources[w.resource].slot;
                        let texture = pool.get(slot).map(|t| t.id);
                        let held = self.holds.get(slot).copied().flatten();
                        texture.is_some() && held == texture.map(|t| (t, keys[w.resource]))
                    })
            })
            .collect();
        (skip, keys)
    }

    /// Records what the pass `index` wrote (called for the passes that ran).
    pub(super) fn ran(&mut self, plan: &Plan, pool: &TexturePool, index: usize, keys: &[u64]) {
        for w in &plan.passes[index].writes {
            let slot = plan.resources[w.resource].slot;
            if let (Some(h), Some(t)) = (self.holds.get_mut(slot), pool.get(slot)) {
                *h = Some((t.id, keys[w.resource]));
            }
        }
        // The scene pass's depth buffer is discarded: it holds nothing worth keeping.
        if let crate::compile::PassOp::Scene { zbuffer, .. } = &plan.passes[index].op
            && let Some(h) = self.holds.get_mut(plan.resources[*zbuffer].slot)
        {
            *h = None;
        }
    }
}

/// The content key of every resource of the plan, pass by pass in plan order.
fn content_keys(
    plan: &Plan,
    prepared: &PreparedPlan,
    staging: &HashMap<String, Staged>,
    inputs: &FrameInputs,
) -> Vec<u64> {
    let mut keys = vec![0u64; plan.resources.len()];
    let staged = |key: &str| staging.get(key).map_or(0, |s| s.hash);
    for (i, (pass, p)) in plan.passes.iter().zip(&prepared.passes).enumerate() {
        let mut h = DefaultHasher::new();
        prepared.shader_hashes.get(i).hash(&mut h);
        pass.node.hash(&mut h);
        pass.pass.hash(&mut h);
        match &p.op {
            PreparedOp::Shader(s) => {
                let bytes = &prepared.uniform_bytes;
                let range = |at: u64, len: u64| {
                    bytes
                        .get(at as usize..(at + len) as usize)
                        .unwrap_or_default()
                };
                if let Some((at, len)) = s.params {
                    range(at, len).hash(&mut h);
                }
                if let Some(at) = s.frame {
                    let len = std::mem::size_of::<super::pipelines::FrameUniform>() as u64;
                    range(at, len).hash(&mut h);
                }
                for (binding, source) in &s.bindings {
                    binding.hash(&mut h);
                    match source {
                        Source::Texture {
                            resource: Some(r), ..
                        } => keys[*r].hash(&mut h),
                        Source::Texture { resource: None, .. } => 0u64.hash(&mut h),
                        Source::File { key } => {
                            // A file the frame does not load is bound as zeros.
                            let loaded = inputs
                                .files
                                .keys()
                                .any(|(n, q)| super::prepare::file_key(n, q) == *key);
                            (loaded, loaded.then(|| staged(key))).hash(&mut h);
                        }
                        Source::Params | Source::Sampler(_) => {}
                    }
                }
            }
            PreparedOp::Scene { entry, zbuffer, .. } => {
                let res = &plan.resources[*zbuffer];
                match inputs.scene.as_deref() {
                    Some(scene) => scene
                        .content_key(entry, (res.width, res.height), &pass.params)
                        .hash(&mut h),
                    None => 0u64.hash(&mut h),
                }
            }
            PreparedOp::Image => staged(&pass.node).hash(&mut h),
        }
        for w in &pass.writes {
            let mut out = h.clone();
            w.location.hash(&mut out);
            let res = &plan.resources[w.resource];
            (res.format, res.width, res.height).hash(&mut out);
            keys[w.resource] = out.finish();
        }
    }
    keys
}
