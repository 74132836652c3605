//! Node kinds: descriptors from `nodes/**/*.ron`, WGSL from `shaders/**/*.wgsl` composed with
//! naga_oil and reflected with naga. A kind loads only when its descriptor and its WGSL agree.

mod check;
mod condition;
mod descriptor;
mod error;
mod explain;
mod reflect;
mod scene_features;
mod scene_variants;
mod shader;
mod socket;
pub mod template;
mod tier;
mod value;

pub use descriptor::{
    Builtin, Category, Descriptor, ParamDesc, ParamType, PassDesc, SocketDesc, TierOverride,
};
pub use reflect::{
    BindingKind, ReflectedBinding, ReflectedPass, Reflection, SamplerKind, UniformField,
    UniformLayout,
};
pub use shader::{ComposedShader, ShaderDiagnostic, ShaderLibrary};

use crate::files::{collect_files, contained_path};
pub use check::validate_param;
pub use condition::{Condition, ConditionError};
pub use error::{ParamError, RegistryError};
pub use scene_features::SceneFeatures;
pub use scene_variants::SceneVariants;
pub use socket::{Precision, SocketType, TargetFormat};
pub use tier::{Tier, TierError};
pub use value::ParamValue;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A loaded node kind.
#[derive(Debug, Clone)]
pub struct NodeKind {
    pub desc: Descriptor,
    /// Descriptor file, relative to the project.
    pub file: PathBuf,
    /// Absolute path of the descriptor (hot reload maps file changes to kinds with it).
    pub source: PathBuf,
    /// Composed WGSL for shader kinds (and for the scene kind, its rasterization shader).
    pub shader: Option<Arc<KindShader>>,
    /// `desc.identity`, parsed once.
    pub identity: Option<Condition>,
}

#[derive(Debug)]
pub struct KindShader {
    /// The scene kind's material variants (`None` for every other kind).
    pub variants: Option<SceneVariants>,
    pub file: PathBuf,
    pub composed: ComposedShader,
    pub reflection: Reflection,
}

#[derive(Debug, Default)]
pub struct Registry {
    pub kinds: BTreeMap<String, NodeKind>,
    /// Kinds that failed, with why; the rest of the registry still works.
    pub errors: Vec<RegistryError>,
    root: PathBuf,
    library: Option<ShaderLibrary>,
    /// `errors`, by the file they belong to (a descriptor, or `shaders/lib` for the library).
    file_errors: BTreeMap<PathBuf, Vec<RegistryError>>,
    /// The kind each descriptor in error declares (or would, by its file name), so that a
    /// graph using it learns why it is missing.
    failed_kinds: BTreeMap<PathBuf, String>,
}

/// The `name` of a descriptor that failed to load, read on its own; the file name when even
/// that cannot be read (`nodes/util/posterize.ron` declares `posterize` by convention).
fn declared_kind_name(file: &Path) -> String {
    #[derive(serde::Deserialize)]
    #[serde(rename = "NodeKind")]
    struct NameOnly {
        name: String,
    }
    crate::files::read_to_string(file)
        .ok()
        .and_then(|text| ron::from_str::<NameOnly>(&text).ok())
        .map(|d| d.name)
        .unwrap_or_else(|| {
            file.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
}

/// What [`Registry::reload`] did.
#[derive(Debug, Clone, Default)]
pub struct RegistryReload {
    /// Kinds whose new version replaced the old one.
    pub reloaded: Vec<String>,
    /// Problems of the files this reload looked at; their kinds keep the last good version.
    pub errors: Vec<RegistryError>,
}

fn shown(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

impl Registry {
    /// Loads every kind under `root/nodes` with shaders from `root/shaders`.
    pub fn load(root: &Path) -> Registry {
        let mut registry = Registry {
            root: root.to_path_buf(),
            ..Registry::default()
        };
        registry.load_library();
        let mut files = Vec::new();
        collect_files(&root.join("nodes"), "ron", &mut files);
        for file in files {
            registry.load_descriptor(&file);
        }
        registry.collect_errors();
        registry
    }

    pub fn get(&self, kind: &str) -> Option<&NodeKind> {
        self.kinds.get(kind)
    }

    /// Why a kind that is not loaded failed to load (every problem of its descriptor, one per
    /// line); `None` when no descriptor of the project declares it.
    pub fn failure(&self, kind: &str) -> Option<String> {
        let (file, _) = self.failed_kinds.iter().find(|(_, name)| *name == kind)?;
        let errors = self.file_errors.get(file)?;
        Some(
            errors
                .iter()
                .map(|e| e.to_string())
                .collect::<Vec<_>>()
                .join("\n"),
        )
    }

    /// The kinds that failed to load and are not loaded in an earlier version, by name.
    pub fn failed_kinds(&self) -> Vec<&str> {
        let mut names: Vec<&str> = self
            .failed_kinds
            .values()
            .map(String::as_str)
            .filter(|n| !self.kinds.contains_key(*n))
            .collect();
        names.sort_unstable();
        names.dedup();
        names
    }

    fn lib_key(&self) -> PathBuf {
        self.root.join("shaders").join("lib")
    }

    /// (Re)builds the shader library; on failure the previous one stays.
    fn load_library(&mut self) -> bool {
        let shaders_dir = self.root.join("shaders");
        let key = self.lib_key();
        match ShaderLibrary::load(&shaders_dir) {
            Ok(lib) => {
                self.library = Some(lib);
                self.file_errors.remove(&key);
                true
            }
            Err(diags) => {
                if self.library.is_none() {
                    self.library = Some(ShaderLibrary::empty(&shaders_dir));
                }
                self.file_errors
                    .insert(key, diags.into_iter().map(RegistryError::Shader).collect());
                false
            }
        }
    }

    /// Loads one descriptor; its kind replaces the previous version only on success.
    fn load_descriptor(&mut self, file: &Path) -> Option<String> {
        let root = self.root.clone();
        let shaders_dir = root.join("shaders");
        let library = self.library.as_mut()?;
        // `exists`, not `is_file`: a FIFO or folder named `*.ron` is reported as what it is
        // when it is read, not as deleted.
        let result = if file.exists() {
            load_kind(&root, &shaders_dir, library, file)
        } else {
            let kind = self
                .kinds
                .values()
                .find(|k| k.source == file)
                .map(|k| k.desc.name.clone())
                .unwrap_or_else(|| declared_kind_name(file));
            Err(vec![RegistryError::Deleted {
                file: shown(&root, file),
                kind,
            }])
        };
        match result {
            Ok(kind) => {
                if let Some(existing) = self.kinds.get(&kind.desc.name).filter(|k| k.source != file)
                {
                    let duplicate = RegistryError::Duplicate {
                        file: shown(&root, file),
                        kind: kind.desc.name.clone(),
                        defined_by: existing.file.display().to_string(),
                    };
                    self.file_errors.insert(file.to_path_buf(), vec![duplicate]);
                    return None;
                }
                // A renamed kind: the file's previous kind goes.
                self.kinds
                    .retain(|name, k| k.source != file || *name == kind.desc.name);
                self.file_errors.remove(file);
                self.failed_kinds.remove(file);
                let name = kind.desc.name.clone();
                self.kinds.insert(name.clone(), kind);
                Some(name)
            }
            Err(errs) => {
                self.file_errors.insert(file.to_path_buf(), errs);
                self.failed_kinds
                    .insert(file.to_path_buf(), declared_kind_name(file));
                None
            }
        }
    }

    fn collect_errors(&mut self) {
        self.errors = self.file_errors.values().flatten().cloned().collect();
    }

    /// Applies file changes with exact invalidation: a `shaders/lib` module rebuilds the
    /// library and only the kinds that import it (directly or not); a kind's WGSL reloads the
    /// kinds using it; a descriptor reloads its kind. Files in error are retried. A new
    /// version replaces the old one only when it parses, validates and composes.
    pub fn reload(&mut self, changed: &[PathBuf]) -> RegistryReload {
        let lib = self.lib_key();
        let shaders = self.root.join("shaders");
        let nodes = self.root.join("nodes");
        let mut descriptors: Vec<PathBuf> = Vec::new();
        let mut touched: Vec<PathBuf> = Vec::new();
        let add = |d: &mut Vec<PathBuf>, p: PathBuf| {
            if !d.contains(&p) {
                d.push(p);
            }
        };
        let lib_changes: Vec<&PathBuf> = changed.iter().filter(|p| p.starts_with(&lib)).collect();
        if !lib_changes.is_empty() {
            touched.push(lib.clone());
            if self.load_library() {
                for k in self.kinds.values() {
                    let uses = k
                        .shader
                        .as_ref()
                        .is_some_and(|s| lib_changes.iter().any(|c| s.composed.files.contains(*c)));
                    if uses {
                        add(&mut descriptors, k.source.clone());
                    }
                }
            }
        }
        for path in changed {
            if path.starts_with(&lib) {
                continue;
            }
            if path.starts_with(&shaders) {
                for k in self.kinds.values() {
                    if k.shader.as_ref().is_some_and(|s| &s.file == path) {
                        add(&mut descriptors, k.source.clone());
                    }
                }
                // A kind in error may be waiting for this file.
                for file in self.file_errors.keys() {
                    if file.starts_with(&nodes) {
                        add(&mut descriptors, file.clone());
                    }
                }
            } else if path.starts_with(&nodes) && path.extension().is_some_and(|e| e == "ron") {
                add(&mut descriptors, path.clone());
            }
        }
        if !lib_changes.is_empty() {
            for file in self.file_errors.keys() {
                if file.starts_with(&nodes) {
                    add(&mut descriptors, file.clone());
                }
            }
        }
        let mut report = RegistryReload::default();
        for file in &descriptors {
            if let Some(name) = self.load_descriptor(file) {
                report.reloaded.push(name);
            }
            touched.push(file.clone());
        }
        for t in &touched {
            if let Some(errs) = self.file_errors.get(t) {
                report.errors.extend(errs.iter().cloned());
            }
        }
        report.reloaded.sort();
        report.reloaded.dedup();
        self.collect_errors();
        report
    }

    /// The loaded kinds a file (or a folder of files) belongs to: kinds whose descriptor it
    /// is, whose shader it is, or whose composed shader imports it. Hot reload names exactly
    /// these when the file's new version fails, so a front end can badge them (an error in
    /// `bleeding_blend.wgsl` concerns `bleeding_blend`, not `blend`).
    pub fn kinds_of_file(&self, file: &Path) -> Vec<String> {
        self.kinds
            .iter()
            .filter(|(_, k)| {
                k.source.starts_with(file)
                    || k.shader.as_ref().is_some_and(|s| {
                        s.file.starts_with(file)
                            || s.composed.files.iter().any(|f| f.starts_with(file))
                    })
            })
            .map(|(name, _)| name.clone())
            .collect()
    }
}

/// Loads one descriptor and its shader.
pub(crate) fn load_kind(
    root: &Path,
    shaders_dir: &Path,
    library: &mut ShaderLibrary,
    file: &Path,
) -> Result<NodeKind, Vec<RegistryError>> {
    let file_shown = shown(root, file);
    let desc = read_descriptor(file, &file_shown)?;
    let shader = match &desc.shader {
        None => None,
        Some(rel) => Some(Arc::new(load_kind_shader(
            shaders_dir,
            library,
            &desc,
            rel,
            &file_shown,
        )?)),
    };
    let identity = desc
        .identity
        .as_deref()
        .and_then(|c| Condition::parse(c).ok());
    Ok(NodeKind {
        desc,
        file: PathBuf::from(file_shown),
        source: file.to_path_buf(),
        shader,
        identity,
    })
}

/// Reads, parses and validates a descriptor; `file_shown` is its path in messages.
fn read_descriptor(file: &Path, file_shown: &str) -> Result<Descriptor, Vec<RegistryError>> {
    let text = crate::files::read_to_string(file).map_err(|e| {
        vec![RegistryError::Unreadable {
            file: file_shown.to_string(),
            source: Arc::new(e),
        }]
    })?;
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let mut desc: Descriptor = options.from_str(&text).map_err(|e| {
        vec![RegistryError::Malformed {
            file: file_shown.to_string(),
            line: e.span.start.line,
            col: e.span.start.col,
            code: e.code,
        }]
    })?;
    desc.normalize_passes();
    let problems = check::check_descriptor(&desc);
    if !problems.is_empty() {
        return Err(problems
            .into_iter()
            .map(|problem| RegistryError::Invalid {
                file: file_shown.to_string(),
                kind: desc.name.clone(),
                problem,
            })
            .collect());
    }
    Ok(desc)
}

/// Composes and reflects the WGSL `rel` (under `shaders/`) of a validated descriptor.
fn load_kind_shader(
    shaders_dir: &Path,
    library: &mut ShaderLibrary,
    desc: &Descriptor,
    rel: &str,
    file_shown: &str,
) -> Result<KindShader, Vec<RegistryError>> {
    let path = contained_path(shaders_dir, rel).map_err(|source| {
        vec![RegistryError::ShaderPath {
            file: file_shown.to_string(),
            kind: desc.name.clone(),
            source,
        }]
    })?;
    if !path.exists() {
        return Err(vec![RegistryError::MissingShader {
            file: file_shown.to_string(),
            kind: desc.name.clone(),
            shader: rel.to_string(),
        }]);
    }
    // The scene shader is validated with every material feature on; scenes run the variant
    // of the features they use (`SceneVariants`, composed from this source and a copy of the
    // library when a frame is prepared).
    let mut variants = None;
    let composed = if desc.builtin == Some(Builtin::Scene) {
        let source = crate::files::read_to_string(&path).map_err(|e| {
            vec![RegistryError::UnreadableShader {
                file: file_shown.to_string(),
                kind: desc.name.clone(),
                shader: rel.to_string(),
                source: Arc::new(e),
            }]
        })?;
        let all = library.compose_variant(&source, &path, &SceneFeatures::all().defs());
        if all.is_ok() {
            let copy = library
                .duplicate()
                .map_err(|d| d.into_iter().map(RegistryError::Shader).collect::<Vec<_>>())?;
            variants = Some(SceneVariants::new(source, &path, copy));
        }
        all
    } else {
        library.compose_file(&path)
    }
    .map_err(|d| vec![RegistryError::Shader(d)])?;
    let reflection = if desc.builtin == Some(Builtin::Scene) {
        Reflection {
            uniform: None,
            passes: Vec::new(),
        }
    } else {
        reflect::reflect(desc, &composed).map_err(|messages| {
            messages
                .into_iter()
                .map(|message| RegistryError::Mismatch {
                    descriptor: file_shown.to_string(),
                    shader: format!("shaders/{rel}"),
                    kind: desc.name.clone(),
                    message,
                })
                .collect::<Vec<_>>()
        })?
    };
    Ok(KindShader {
        variants,
        file: path,
        composed,
        reflection,
    })
}
