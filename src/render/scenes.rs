//! The scenes a renderer keeps: loading (or reusing) the scene a plan renders, applying its
//! art direction, choosing the glTF clip that plays and posing it at the request's time.

use super::{CachedScene, RenderError, RenderRequest, Renderer, modified};
use crate::compile::{PassOp, Plan};
use crate::project::LoadedGraph;
use crate::scene;
use std::path::{Path, PathBuf};

impl Renderer {
    /// Chooses the glTF animation that plays, by index or name (`None`: the first). A name the
    /// scene does not have fails its render, listing the clips it has.
    pub fn set_animation(&mut self, clip: Option<String>) {
        self.animation = clip;
    }

    /// The animations of a scene this renderer has loaded (names; empty ones unnamed) and
    /// the one that plays.
    pub fn scene_clips(&self, path: &Path) -> Option<(Vec<String>, usize)> {
        self.scenes.get(path).map(|c| {
            let rig = &c.base.rig;
            (
                rig.animations.iter().map(|a| a.name.clone()).collect(),
                c.applied.rig.clip,
            )
        })
    }

    /// Loads (or reuses) the scene a plan renders, applies its art direction and poses it at
    /// the request's time; its path, or `None` when the plan renders no scene.
    pub(super) fn load_scene_of(
        &mut self,
        graph: &LoadedGraph,
        request: &RenderRequest,
        plan: &Plan,
    ) -> Result<Option<PathBuf>, RenderError> {
        let needs_scene = plan
            .passes
            .iter()
            .any(|p| matches!(p.op, PassOp::Scene { .. }));
        if !needs_scene {
            return Ok(None);
        }
        {
            let path = request
                .scene
                .clone()
                .or_else(|| graph.scene_path())
                .ok_or_else(|| RenderError::NoScene {
                    graph: graph.path.display().to_string(),
                })?;
            let sidecar = scene::art::path_for(&path);
            let stamp = (modified(&path), modified(&sidecar));
            let fresh = !matches!(self.scenes.get(&path), Some(c) if c.modified == stamp && stamp.0.is_some());
            let wanted = self.art_overrides.get(&path).map(|(g, _)| *g);
            let stale = wanted.is_some()
                && self
                    .scenes
                    .get(&path)
                    .is_some_and(|c| c.art_generation != wanted);
            if fresh {
                let base = scene::load_gltf(&path)?;
                let art = match self.art_overrides.get(&path) {
                    Some((_, a)) => a.clone(),
                    None => scene::art::SceneArt::of_scene(&path)?,
                };
                let mut applied = base.clone();
                let notes = art.apply(&mut applied, &sidecar.display().to_string());
                applied.warnings.extend(notes);
                self.warnings.extend(applied.warnings.iter().cloned());
                let gpu = self.upload_scene(&path, &applied)?;
                self.scenes.insert(
                    path.clone(),
                    CachedScene {
                        modified: stamp,
                        camera: gpu.camera,
                        gpu,
                        base,
                        applied,
                        art,
                        art_generation: wanted,
                        visible: None,
                    },
                );
            } else if stale
                && let Some((_, art)) = self.art_overrides.get(&path)
                && let Some(cached) = self.scenes.get(&path)
            {
                let art = art.clone();
                let mut applied = cached.base.clone();
                let notes = art.apply(&mut applied, &sidecar.display().to_string());
                self.warnings.extend(notes);
                let in_place = match self.scenes.get_mut(&path) {
                    Some(c) => c.gpu.update(&self.ctx, &c.applied, &applied),
                    None => false,
                };
                let fresh_gpu = if in_place {
                    None
                } else {
                    Some(self.upload_scene(&path, &applied)?)
                };
                if let Some(cached) = self.scenes.get_mut(&path) {
                    if let Some(gpu) = fresh_gpu {
                        cached.gpu = gpu;
                    }
                    cached.applied = applied;
                    cached.visible = None;
                    cached.art = art;
                    cached.art_generation = wanted;
                }
            }
            if let Some(cached) = self.scenes.get_mut(&path) {
                let clip = match &self.animation {
                    Some(choice) => cached.base.rig.find_clip(choice).map_err(|why| {
                        RenderError::Scene(scene::SceneError {
                            file: path.display().to_string(),
                            what: format!("animation: {why}"),
                        })
                    })?,
                    None => 0,
                };
                cached.gpu.set_clip(clip);
                cached.base.rig.clip = clip;
                cached.applied.rig.clip = clip;
                let (now, before) = cached.gpu.pose(
                    &self.ctx,
                    request.time,
                    request.frame_interval,
                    cached.camera,
                );
                // A camera given by the request (the editor's orbit) does not move between
                // frames.
                cached.gpu.camera = request.camera.unwrap_or(now);
                cached.gpu.prev_camera = request.camera.unwrap_or(before);
            }
            Ok(Some(path))
        }
    }
}
