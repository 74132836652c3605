//! The scene shader's variants: one naga module per set of material features a scene uses
//! (see [`SceneFeatures`]), composed from the source and shader library the registry loaded.
//! A variant is composed the first time a scene needs it, when the frame is prepared (never
//! while a frame is recorded, and never from disk), and kept with the scene kind: a reload of
//! the scene shader or of a module it imports makes a new kind with no variants yet, so stale
//! ones go with the old kind.

use super::{SceneFeatures, ShaderDiagnostic, ShaderLibrary};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

pub struct SceneVariants {
    source: String,
    file: PathBuf,
    /// A copy of the library the kind was composed with (composing needs it mutably, and the
    /// registry is shared immutably while frames are prepared).
    library: Mutex<ShaderLibrary>,
    composed: Mutex<HashMap<SceneFeatures, Arc<naga::Module>>>,
}

impl std::fmt::Debug for SceneVariants {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let composed: Vec<String> = self
            .composed
            .lock()
            .map(|c| c.keys().map(SceneFeatures::key).collect())
            .unwrap_or_default();
        f.debug_struct("SceneVariants")
            .field("file", &self.file)
            .field("composed", &composed)
            .finish()
    }
}

impl SceneVariants {
    pub(crate) fn new(source: String, file: &Path, library: ShaderLibrary) -> SceneVariants {
        SceneVariants {
            source,
            file: file.to_path_buf(),
            library: Mutex::new(library),
            composed: Mutex::new(HashMap::new()),
        }
    }

    /// The module of the variant with `features`, composed on first use.
    pub fn module(&self, features: SceneFeatures) -> Result<Arc<naga::Module>, ShaderDiagnostic> {
        let poisoned = |what: &str| ShaderDiagnostic {
            file: self.file.display().to_string(),
            line: None,
            col: None,
            source_line: None,
            message: format!("the scene variants' {what} lock was poisoned by a panic"),
        };
        if let Some(m) = self
            .composed
            .lock()
            .map_err(|_| poisoned("cache"))?
            .get(&features)
        {
            return Ok(m.clone());
        }
        let composed = self
            .library
            .lock()
            .map_err(|_| poisoned("library"))?
            .compose_variant(&self.source, &self.file, &features.defs())
            .map_err(|mut d| {
                d.message = format!("scene shader variant `{}`: {}", features.key(), d.message);
                d
            })?;
        let module = Arc::new(composed.module);
        self.composed
            .lock()
            .map_err(|_| poisoned("cache"))?
            .insert(features, module.clone());
        Ok(module)
    }

    /// How many variants have been composed (tests: a steady state composes none).
    pub fn composed_count(&self) -> usize {
        self.composed.lock().map(|c| c.len()).unwrap_or(0)
    }
}
