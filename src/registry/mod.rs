//! Node kinds: descriptors from `nodes/**/*.ron`, WGSL from `shaders/**/*.wgsl` composed with
//! naga_oil and reflected with naga. A kind loads only when its descriptor and its WGSL agree.

mod descriptor;
mod explain;
mod reflect;
mod shader;
mod socket;

pub use descriptor::{
    Builtin, Category, Descriptor, ParamDesc, ParamType, PassDesc, SocketDesc, TierOverride,
};
pub use reflect::{
    BindingKind, ReflectedBinding, ReflectedPass, Reflection, SamplerKind, UniformField,
    UniformLayout,
};
pub use shader::{ComposedShader, ShaderDiagnostic, ShaderLibrary, collect_files};
pub use socket::{Precision, SocketType, TargetFormat};

use crate::graph::ParamValue;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Why a kind (or the shader library) failed to load.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RegistryError {
    #[error("{file}: {message}")]
    Descriptor { file: String, message: String },
    #[error("{0}")]
    Shader(ShaderDiagnostic),
    #[error("{descriptor} and {shader} disagree: {message}")]
    Mismatch {
        descriptor: String,
        shader: String,
        message: String,
    },
}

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
    pub identity: Option<crate::compile::Condition>,
}

#[derive(Debug)]
pub struct KindShader {
    /// The project's `shaders/` folder (scene variants are composed from it).
    pub shaders_root: PathBuf,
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
    crate::input_file::read_to_string(file)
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

/// Resolves `rel` under `base`, refusing paths that leave it (`../../etc`).
pub fn contained_path(base: &Path, rel: &str) -> Result<PathBuf, String> {
    let rel_path = Path::new(rel);
    if rel_path.is_absolute() {
        return Err(format!(
            "`{rel}` is absolute; use a path inside {}",
            base.display()
        ));
    }
    let mut depth = 0i32;
    for c in rel_path.components() {
        match c {
            std::path::Component::ParentDir => depth -= 1,
            std::path::Component::Normal(_) => depth += 1,
            std::path::Component::CurDir => {}
            _ => return Err(format!("`{rel}` is not a relative path")),
        }
        if depth < 0 {
            return Err(format!("`{rel}` escapes {}", base.display()));
        }
    }
    Ok(base.join(rel_path))
}

/// A path relative to `folder` that may lead beside it (`../assets/`) but never out of both
/// `folder` and the project: file textures, which graphs share from `assets/`.
pub fn path_beside(folder: &Path, rel: &str, project_root: &Path) -> Result<PathBuf, String> {
    if Path::new(rel).is_absolute() {
        return Err(format!(
            "`{rel}` is absolute; give a path relative to the graph's folder"
        ));
    }
    let path = lexical(&folder.join(rel));
    if path.starts_with(lexical(project_root)) || path.starts_with(lexical(folder)) {
        Ok(path)
    } else {
        Err(format!(
            "`{rel}` escapes the project ({}) and the graph's folder",
            project_root.display()
        ))
    }
}

/// An absolute path with `.` and `..` resolved by name (no file-system access, no symlinks).
fn lexical(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for c in absolute.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

fn check_value(p: &ParamDesc, v: &ParamValue) -> Result<(), String> {
    let ok = match (p.ty, v) {
        (ParamType::Float | ParamType::Int | ParamType::Enum, ParamValue::Number(_)) => true,
        (ParamType::Bool, ParamValue::Bool(_)) => true,
        (ParamType::Color, ParamValue::Vector(c)) => c.len() == 3 || c.len() == 4,
        (ParamType::Vec2, ParamValue::Vector(c)) => c.len() == 2,
        (ParamType::Text, ParamValue::Text(_)) => true,
        _ => false,
    };
    if !ok {
        return Err(format!("value {v} does not fit a {:?} parameter", p.ty));
    }
    let numbers: Vec<f64> = match v {
        ParamValue::Number(x) => vec![*x],
        ParamValue::Vector(xs) => xs.clone(),
        _ => vec![],
    };
    if numbers.iter().any(|x| !x.is_finite()) {
        return Err(format!("value {v} is not a finite number"));
    }
    if p.ty == ParamType::Enum {
        let i = numbers[0];
        if i < 0.0 || i.fract() != 0.0 || i as usize >= p.options.len() {
            return Err(format!(
                "enum value {i} is not an index into options {:?}",
                p.options
            ));
        }
    }
    Ok(())
}

/// Validates a parameter value against its descriptor (type, finiteness, enum index).
pub fn validate_param(p: &ParamDesc, v: &ParamValue) -> Result<(), String> {
    check_value(p, v)
}

fn check_descriptor(desc: &Descriptor) -> Vec<String> {
    let mut errors = Vec::new();
    if desc.outputs.len() + desc.internals.len() > 64 {
        errors.push("a kind has at most 64 outputs and internal targets".to_string());
    }
    let mut names = std::collections::BTreeSet::new();
    for s in desc
        .inputs
        .iter()
        .chain(&desc.outputs)
        .chain(&desc.internals)
    {
        let is_output_named_like_input =
            desc.output(&s.name).is_some() && desc.input(&s.name).is_some();
        if !names.insert(s.name.clone()) && !is_output_named_like_input {
            errors.push(format!("socket name `{}` is used twice", s.name));
        }
        if s.name.contains('.') || s.name.is_empty() {
            errors.push(format!(
                "socket name `{}` must be non-empty and contain no `.`",
                s.name
            ));
        }
    }
    for p in &desc.params {
        if let Err(e) = check_value(p, &p.default) {
            errors.push(format!("parameter `{}` default: {e}", p.name));
        }
        if let (Some((lo, hi)), ParamValue::Number(d)) = (p.range, &p.default) {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                errors.push(format!(
                    "parameter `{}` has an invalid range ({lo}, {hi})",
                    p.name
                ));
            } else if *d < lo || *d > hi {
                errors.push(format!(
                    "parameter `{}` default {d} is outside its range ({lo}, {hi})",
                    p.name
                ));
            }
        }
    }
    match (desc.builtin, &desc.shader) {
        (None, None) => errors.push("a node kind needs `shader` (or is built in)".to_string()),
        (Some(Builtin::Image | Builtin::Output), Some(_)) => {
            errors.push("built-in kinds `image` and `output` take no shader".to_string())
        }
        _ => {}
    }
    for pass in &desc.passes {
        for n in pass.inputs.iter().chain(&pass.outputs) {
            if desc.target(n).is_none() {
                errors.push(format!(
                    "pass `{}` names `{n}`, which is not an input, output or internal target",
                    pass.name
                ));
            }
        }
        for n in &pass.outputs {
            if desc.input(n).is_some() && desc.output(n).is_none() {
                errors.push(format!("pass `{}` writes input `{n}`", pass.name));
            }
        }
    }
    for (tier, o) in &desc.tiers {
        for (name, v) in &o.params {
            match desc.param(name) {
                None => errors.push(format!(
                    "tier {tier:?} overrides unknown parameter `{name}`"
                )),
                Some(p) => {
                    if let Err(e) = check_value(p, v) {
                        errors.push(format!("tier {tier:?} parameter `{name}`: {e}"));
                    }
                }
            }
        }
        if let Some(s) = o.scale
            && !(s.is_finite() && s > 0.0 && s <= 4.0)
        {
            errors.push(format!("tier {tier:?} scale {s} must be in (0, 4]"));
        }
        for (name, prec) in &o.precision {
            match desc.target(name) {
                None => errors.push(format!(
                    "tier {tier:?} sets the precision of unknown target `{name}`"
                )),
                Some(s) if s.ty == SocketType::Depth && *prec == Precision::Half => errors.push(
                    format!("tier {tier:?} cannot make depth target `{name}` half precision"),
                ),
                _ => {}
            }
        }
    }
    for (out, inp) in &desc.bypass {
        match (desc.output(out), desc.input(inp)) {
            (Some(o), Some(i)) if o.ty == i.ty => {}
            (Some(_), Some(_)) => {
                errors.push(format!("bypass `{out}` ← `{inp}` joins different types"))
            }
            _ => errors.push(format!("bypass `{out}` ← `{inp}` names an unknown socket")),
        }
    }
    if let Some(cond) = &desc.identity {
        if let Err(e) = crate::compile::Condition::parse(cond) {
            errors.push(format!("identity condition `{cond}`: {e}"));
        } else if let Ok(c) = crate::compile::Condition::parse(cond) {
            for name in c.params() {
                if desc.param(&name).is_none() {
                    errors.push(format!(
                        "identity condition names unknown parameter `{name}`"
                    ));
                }
            }
        }
    }
    errors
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
            Err(vec![RegistryError::Descriptor {
                file: shown(&root, file),
                message: "the descriptor was deleted; its kind keeps its last good version"
                    .to_string(),
            }])
        };
        match result {
            Ok(kind) => {
                if let Some(existing) = self.kinds.get(&kind.desc.name).filter(|k| k.source != file)
                {
                    let message = format!(
                        "kind `{}` is already defined by {}",
                        kind.desc.name,
                        existing.file.display()
                    );
                    self.file_errors.insert(
                        file.to_path_buf(),
                        vec![RegistryError::Descriptor {
                            file: shown(&root, file),
                            message,
                        }],
                    );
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
}

/// Loads one descriptor and its shader.
pub fn load_kind(
    root: &Path,
    shaders_dir: &Path,
    library: &mut ShaderLibrary,
    file: &Path,
) -> Result<NodeKind, Vec<RegistryError>> {
    let file_shown = shown(root, file);
    let derr = |message: String| RegistryError::Descriptor {
        file: file_shown.clone(),
        message,
    };
    let text = crate::input_file::read_to_string(file)
        .map_err(|e| vec![derr(format!("cannot read: {e}"))])?;
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let mut desc: Descriptor = options.from_str(&text).map_err(|e| {
        vec![derr(format!(
            "{}:{}: malformed descriptor: {}",
            e.span.start.line, e.span.start.col, e.code
        ))]
    })?;
    desc.normalize_passes();
    let problems = check_descriptor(&desc);
    if !problems.is_empty() {
        return Err(problems
            .into_iter()
            .map(|m| derr(format!("kind `{}`: {m}", desc.name)))
            .collect());
    }
    let shader = match &desc.shader {
        None => None,
        Some(rel) => {
            let path = contained_path(shaders_dir, rel)
                .map_err(|e| vec![derr(format!("shader path {e}"))])?;
            if !path.exists() {
                return Err(vec![derr(format!(
                    "kind `{}`: shader file shaders/{rel} does not exist",
                    desc.name
                ))]);
            }
            // The scene shader is validated with every material feature on; scenes run the
            // variant of the features they use (`scene::variant`).
            let composed = if desc.builtin == Some(Builtin::Scene) {
                let source = crate::input_file::read_to_string(&path)
                    .map_err(|e| vec![derr(format!("shaders/{rel}: cannot read shader: {e}"))])?;
                library.compose_variant(
                    &source,
                    &path,
                    &crate::scene::variant::SceneFeatures::all().defs(),
                )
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
                reflect::reflect(&desc, &composed).map_err(|msgs| {
                    msgs.into_iter()
                        .map(|message| RegistryError::Mismatch {
                            descriptor: file_shown.clone(),
                            shader: format!("shaders/{rel}"),
                            message,
                        })
                        .collect::<Vec<_>>()
                })?
            };
            Some(Arc::new(KindShader {
                shaders_root: shaders_dir.to_path_buf(),
                file: path,
                composed,
                reflection,
            }))
        }
    };
    let identity = desc
        .identity
        .as_deref()
        .and_then(|c| crate::compile::Condition::parse(c).ok());
    Ok(NodeKind {
        desc,
        file: PathBuf::from(file_shown),
        source: file.to_path_buf(),
        shader,
        identity,
    })
}
