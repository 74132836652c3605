//! WGSL composition (naga_oil imports from `shaders/lib/`) and validation with naga.

use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, ComposerError, ComposerErrorInner, ErrSource,
    NagaModuleDescriptor, ShaderLanguage,
};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A WGSL problem with its location in the source the author wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ShaderDiagnostic {
    pub file: String,
    pub line: Option<usize>,
    pub col: Option<usize>,
    /// The offending source line, when known.
    pub source_line: Option<String>,
    pub message: String,
}

impl std::fmt::Display for ShaderDiagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.line, self.col) {
            (Some(l), Some(c)) => write!(f, "{}:{}:{}: {}", self.file, l, c, self.message)?,
            _ => write!(f, "{}: {}", self.file, self.message)?,
        }
        if let Some(src) = &self.source_line {
            write!(f, "\n    | {}", src.trim_end())?;
        }
        Ok(())
    }
}

impl std::error::Error for ShaderDiagnostic {}

/// A composed, validated shader module.
#[derive(Debug, Clone)]
pub struct ComposedShader {
    pub module: naga::Module,
    pub info: naga::valid::ModuleInfo,
    /// Every file the module was built from (itself and its imports, transitively), for exact
    /// hot-reload invalidation.
    pub files: BTreeSet<PathBuf>,
    /// Hash of all those sources; pipeline caches key on it.
    pub source_hash: u64,
}

/// `shaders/lib/**` modules registered with naga_oil, plus the import graph between files.
pub struct ShaderLibrary {
    root: PathBuf,
    composer: Composer,
    /// import path (`atelier::color`) → (file, source).
    modules: BTreeMap<String, (PathBuf, String)>,
}

impl std::fmt::Debug for ShaderLibrary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShaderLibrary")
            .field("root", &self.root)
            .field("modules", &self.modules.keys().collect::<Vec<_>>())
            .finish()
    }
}

fn relative(root: &Path, path: &Path) -> String {
    let base = root.parent().unwrap_or(root);
    path.strip_prefix(base)
        .unwrap_or(path)
        .display()
        .to_string()
}

/// Turns naga_oil's codespan report into a location: the report contains `┌─ file:line:col`.
fn diagnostic_from_composer(
    err: &ComposerError,
    composer: &Composer,
    file: &str,
    source: &str,
) -> ShaderDiagnostic {
    let report = err.emit_to_string(composer);
    let mut line = None;
    let mut col = None;
    for l in report.lines() {
        if let Some(pos) = l.find("┌─ ") {
            let loc = &l[pos + "┌─ ".len()..];
            let mut parts = loc.rsplitn(3, ':');
            let c = parts.next().and_then(|s| s.trim().parse::<usize>().ok());
            let r = parts.next().and_then(|s| s.trim().parse::<usize>().ok());
            if let (Some(r), Some(c)) = (r, c) {
                line = Some(r);
                col = Some(c);
                break;
            }
        }
    }
    // The first line of the report is `error: <message>`; notes follow with `= `.
    let mut message = String::new();
    for l in report.lines() {
        let t = l.trim();
        if let Some(m) = t.strip_prefix("error: ") {
            message = m.to_string();
        } else if let Some(note) = t.strip_prefix("= ")
            && !message.contains(note)
        {
            if !message.is_empty() {
                message.push_str("; ");
            }
            message.push_str(note);
        }
    }
    if message.is_empty() {
        message = err.inner.to_string();
    }
    let source_line = line.and_then(|l| source.lines().nth(l.saturating_sub(1)).map(String::from));
    ShaderDiagnostic {
        file: file.to_string(),
        line,
        col,
        source_line,
        message,
    }
}

/// naga_oil keeps the index of the module a span belongs to above this bit of the span's
/// offsets (0: the shader being composed, not one of its imports).
const SPAN_MODULE_SHIFT: usize = 21;

/// Line and column (1-based) of a span of the composed module in the shader's own source:
/// `preprocessed` and `offset` are what naga_oil parsed it from (the preprocessor keeps lines).
fn locate(span: naga::Span, preprocessed: &str, offset: usize) -> Option<(usize, usize)> {
    let range = span.to_range()?;
    if range.start >> SPAN_MODULE_SHIFT != 0 {
        return None;
    }
    let at = (range.start & ((1 << SPAN_MODULE_SHIFT) - 1)).checked_sub(offset)?;
    let before = preprocessed.get(..at)?;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    Some((
        before.matches('\n').count() + 1,
        before[line_start..].chars().count() + 1,
    ))
}

/// The full paths an `#import` names (`atelier::sampling::{load_uv, sample_bilinear as s}` →
/// `atelier::sampling::load_uv`, `atelier::sampling::sample_bilinear`), with the text each
/// path ends in as written (its item, for the column).
fn import_paths(spec: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut prefixes: Vec<String> = Vec::new();
    let mut current = String::new();
    let mut last_word = String::new();
    let mut alias_next = false;
    let mut word = String::new();
    let mut finish_word = |word: &mut String, current: &mut String, last: &mut String| {
        if word.is_empty() {
            return;
        }
        if alias_next {
            alias_next = false;
        } else if word == "as" {
            alias_next = true;
        } else {
            current.push_str(word);
            *last = word.rsplit("::").next().unwrap_or(word).to_string();
        }
        word.clear();
    };
    for c in spec.chars() {
        if c.is_alphanumeric() || c == '_' || c == ':' {
            word.push(c);
            continue;
        }
        finish_word(&mut word, &mut current, &mut last_word);
        match c {
            '{' => prefixes.push(std::mem::take(&mut current)),
            ',' | '}' => {
                if !current.is_empty() {
                    out.push((
                        format!("{}{}", prefixes.concat(), std::mem::take(&mut current)),
                        last_word.clone(),
                    ));
                }
                if c == '}' {
                    prefixes.pop();
                }
            }
            _ => {}
        }
    }
    finish_word(&mut word, &mut current, &mut last_word);
    if !current.is_empty() {
        out.push((format!("{}{}", prefixes.concat(), current), last_word));
    }
    out
}

/// The byte column of the last whole-word occurrence of `word` in `line`.
fn find_word(line: &str, word: &str) -> Option<usize> {
    if word.is_empty() {
        return None;
    }
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    line.match_indices(word)
        .filter(|(at, _)| {
            let before = line[..*at].chars().next_back();
            let after = line[at + word.len()..].chars().next();
            !before.is_some_and(is_ident) && !after.is_some_and(is_ident)
        })
        .map(|(at, _)| at)
        .last()
}

/// The names a shaders/lib module declares at its top level (functions, structs, constants,
/// aliases, overrides, variables): what an `#import` may name.
fn declared_items(source: &str) -> Vec<String> {
    const KEYWORDS: [&str; 6] = ["fn", "struct", "const", "alias", "override", "var"];
    let mut items = Vec::new();
    for line in source.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut words = code
            .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '<' || c == '>'))
            .filter(|w| !w.is_empty());
        while let Some(w) = words.next() {
            // `var<uniform> frame`: the address space is part of the keyword's word.
            let keyword = w.split('<').next().unwrap_or(w);
            if KEYWORDS.contains(&keyword)
                && let Some(name) = words.next()
            {
                let name: String = name
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() && !items.contains(&name) {
                    items.push(name);
                }
            }
        }
    }
    items
}

fn naga_descriptor<'a>(source: &'a str, shown: &'a str, defs: &[&str]) -> NagaModuleDescriptor<'a> {
    NagaModuleDescriptor {
        source,
        file_path: shown,
        shader_defs: defs
            .iter()
            .map(|d| (d.to_string(), naga_oil::compose::ShaderDefValue::Bool(true)))
            .collect(),
        ..Default::default()
    }
}

/// Deepest bracket nesting accepted in WGSL. naga's parser recurses once per level: 10^5
/// nested parentheses overflow it ("internal WGSL front end error", no line). Shaders here
/// nest a dozen levels at most.
pub const MAX_NESTING: usize = 64;

/// Refuses WGSL whose `(`, `[` and `{` nest deeper than [`MAX_NESTING`], at the line and
/// column of the bracket that goes too deep, and WGSL holding a NUL byte. Comments are skipped (their brackets mean
/// nothing); unbalanced brackets are left to the parser, which reports them with a line.
fn check_nesting(source: &str, shown: &str) -> Result<(), ShaderDiagnostic> {
    let mut depth = 0usize;
    let mut block_comments = 0usize;
    for (i, line) in source.lines().enumerate() {
        let chars: Vec<char> = line.chars().collect();
        let mut c = 0;
        while c < chars.len() {
            let pair = (chars[c], chars.get(c + 1).copied());
            if pair.0 == '\0' {
                // naga skips it silently; a NUL marks a binary or corrupted file.
                return Err(ShaderDiagnostic {
                    file: shown.to_string(),
                    line: Some(i + 1),
                    col: Some(c + 1),
                    source_line: None,
                    message: "a NUL byte: WGSL source is text".to_string(),
                });
            }
            match pair {
                ('/', Some('*')) => {
                    block_comments += 1;
                    c += 1;
                }
                ('*', Some('/')) if block_comments > 0 => {
                    block_comments -= 1;
                    c += 1;
                }
                _ if block_comments > 0 => {}
                ('/', Some('/')) => break,
                ('(' | '[' | '{', _) => {
                    depth += 1;
                    if depth > MAX_NESTING {
                        return Err(ShaderDiagnostic {
                            file: shown.to_string(),
                            line: Some(i + 1),
                            col: Some(c + 1),
                            // The line itself may be 10^5 brackets long: show its start.
                            source_line: Some(chars.iter().take(120).collect()),
                            message: format!(
                                "brackets nest deeper than {MAX_NESTING} levels; split the expression"
                            ),
                        });
                    }
                }
                (')' | ']' | '}', _) => depth = depth.saturating_sub(1),
                _ => {}
            }
            c += 1;
        }
    }
    Ok(())
}

fn hash_str(h: &mut u64, s: &str) {
    // FNV-1a: stable across runs and platforms, unlike the std hasher.
    for b in s.as_bytes() {
        *h ^= u64::from(*b);
        *h = h.wrapping_mul(0x100000001b3);
    }
}

impl ShaderLibrary {
    /// Loads every `shaders/lib/**/*.wgsl` module. `root` is the `shaders/` folder.
    pub fn load(root: &Path) -> Result<Self, Vec<ShaderDiagnostic>> {
        let mut lib = ShaderLibrary {
            root: root.to_path_buf(),
            composer: Composer::default(),
            modules: BTreeMap::new(),
        };
        let lib_dir = root.join("lib");
        let mut files = Vec::new();
        if lib_dir.is_dir() {
            crate::files::collect_files(&lib_dir, "wgsl", &mut files);
        }
        let mut errors = Vec::new();
        let mut sources = Vec::new();
        for file in files {
            let shown = relative(root, &file);
            let read = crate::files::read_to_string(&file);
            // Read first, so that a device or FIFO is refused by its kind; a readable file that
            // a link takes out of shaders/ is refused without showing any of it.
            if read.is_ok()
                && let Some(target) = crate::files::link_out_of(&file, root)
            {
                errors.push(ShaderDiagnostic {
                    file: shown,
                    line: None,
                    col: None,
                    source_line: None,
                    message: format!(
                        "is a symbolic link to {}, outside shaders/; a module must lie inside it",
                        target.display()
                    ),
                });
                continue;
            }
            let source = match read {
                Ok(s) => s,
                Err(e) => {
                    errors.push(ShaderDiagnostic {
                        file: shown,
                        line: None,
                        col: None,
                        source_line: None,
                        message: format!("cannot read: {e}"),
                    });
                    continue;
                }
            };
            sources.push((file, source));
        }
        lib.register(sources, &mut errors);
        if errors.is_empty() {
            Ok(lib)
        } else {
            Err(errors)
        }
    }

    /// A second library with the same modules, built from the sources this one holds (no file
    /// is read): the scene kind composes its variants with it, outside the registry's lock.
    pub fn duplicate(&self) -> Result<Self, Vec<ShaderDiagnostic>> {
        let mut lib = ShaderLibrary::empty(&self.root);
        let mut errors = Vec::new();
        lib.register(self.modules.values().cloned().collect(), &mut errors);
        if errors.is_empty() {
            Ok(lib)
        } else {
            Err(errors)
        }
    }

    /// Registers modules with naga_oil, each after the modules it imports.
    fn register(&mut self, sources: Vec<(PathBuf, String)>, errors: &mut Vec<ShaderDiagnostic>) {
        let root = self.root.clone();
        let root = root.as_path();
        let lib_dir = root.join("lib");
        let lib = self;
        let mut pending: BTreeMap<String, (PathBuf, String, Vec<String>)> = BTreeMap::new();
        for (file, source) in sources {
            let shown = relative(root, &file);
            let (name, imports, _) = naga_oil::compose::get_preprocessor_data(&source);
            let Some(name) = name else {
                errors.push(ShaderDiagnostic {
                    file: shown,
                    line: Some(1),
                    col: Some(1),
                    source_line: source.lines().next().map(String::from),
                    message: "a shaders/lib module needs `#define_import_path atelier::<name>`"
                        .to_string(),
                });
                continue;
            };
            if let Err(d) = check_nesting(&source, &shown) {
                errors.push(d);
                continue;
            }
            let imports = imports.into_iter().map(|i| i.import).collect();
            // Two modules under one import path: the second would silently replace the first.
            let defined_by = pending
                .get(&name)
                .map(|(f, _, _)| f.clone())
                .or_else(|| lib.modules.get(&name).map(|(f, _)| f.clone()));
            if let Some(first) = defined_by {
                errors.push(ShaderDiagnostic {
                    file: shown,
                    line: None,
                    col: None,
                    source_line: None,
                    message: format!(
                        "`#define_import_path {name}` is also declared by {}; each module needs its own import path",
                        relative(root, &first)
                    ),
                });
                continue;
            }
            pending.insert(name, (file, source, imports));
        }
        // naga_oil needs a module's imports registered before the module itself.
        while !pending.is_empty() {
            let ready: Vec<String> = pending
                .iter()
                .filter(|(_, (_, _, imports))| {
                    imports
                        .iter()
                        .all(|i| lib.modules.contains_key(i) || !pending.contains_key(i))
                })
                .map(|(n, _)| n.clone())
                .collect();
            if ready.is_empty() {
                let names: Vec<&String> = pending.keys().collect();
                errors.push(ShaderDiagnostic {
                    file: relative(root, &lib_dir),
                    line: None,
                    col: None,
                    source_line: None,
                    message: format!("import cycle between shader modules {names:?}"),
                });
                break;
            }
            for name in ready {
                let Some((file, source, _)) = pending.remove(&name) else {
                    continue;
                };
                let shown = relative(root, &file);
                let result = lib
                    .composer
                    .add_composable_module(ComposableModuleDescriptor {
                        source: &source,
                        file_path: &shown,
                        language: ShaderLanguage::Wgsl,
                        ..Default::default()
                    });
                match result {
                    Ok(_) => {
                        lib.modules.insert(name, (file, source));
                    }
                    Err(e) => {
                        errors.push(diagnostic_from_composer(&e, &lib.composer, &shown, &source))
                    }
                }
            }
        }
    }

    /// A library without modules (used when `shaders/lib` itself failed to load, so that the
    /// kinds that import nothing still load).
    pub fn empty(root: &Path) -> Self {
        ShaderLibrary {
            root: root.to_path_buf(),
            composer: Composer::default(),
            modules: BTreeMap::new(),
        }
    }

    /// Every `#import` must name a module of shaders/lib and, when it names an item, an item
    /// that module declares; the error points at the `#import` line.
    fn check_imports(&self, source: &str, shown: &str) -> Result<(), ShaderDiagnostic> {
        let lines: Vec<&str> = source.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let Some(rest) = line.trim_start().strip_prefix("#import") else {
                continue;
            };
            // A braced list may go on over several lines.
            let mut spec = rest.to_string();
            let mut end = i;
            while spec.matches('{').count() > spec.matches('}').count() && end + 1 < lines.len() {
                end += 1;
                spec.push('\n');
                spec.push_str(lines[end]);
            }
            for (path, item_text) in import_paths(&spec) {
                let path = path.trim_end_matches(':').to_string();
                if self.modules.contains_key(&path) {
                    continue;
                }
                // The item's line and column, for the error.
                let at = |text: &str| {
                    (i..=end)
                        .find_map(|l| find_word(lines[l], text).map(|c| (l, c)))
                        .unwrap_or((i, 0))
                };
                let module = self
                    .modules
                    .iter()
                    .filter(|(m, _)| path.starts_with(&format!("{m}::")))
                    .max_by_key(|(m, _)| m.len());
                let message = match module {
                    Some((m, (file, module_source))) => {
                        let item = path[m.len() + 2..].split("::").next().unwrap_or("");
                        let items = declared_items(module_source);
                        if items.iter().any(|d| d == item) {
                            continue;
                        }
                        format!(
                            "import `{path}`: module `{m}` ({}) declares no `{item}`; it has {}",
                            relative(&self.root, file),
                            items
                                .iter()
                                .map(|d| format!("`{d}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    }
                    None => {
                        let available: Vec<&String> = self.modules.keys().collect();
                        format!(
                            "import `{path}` names no module of shaders/lib (available: {available:?})"
                        )
                    }
                };
                let (l, c) = at(&item_text);
                return Err(ShaderDiagnostic {
                    file: shown.to_string(),
                    line: Some(l + 1),
                    col: Some(c + 1),
                    source_line: Some(lines[l].to_string()),
                    message,
                });
            }
        }
        Ok(())
    }

    /// A composition error as a diagnostic; naga validation errors of the shader itself are
    /// said again with types and bindings by name, at the statement at fault.
    fn diagnose(
        &mut self,
        err: &ComposerError,
        source: &str,
        shown: &str,
        defs: &[&str],
    ) -> ShaderDiagnostic {
        let mut diag = diagnostic_from_composer(err, &self.composer, shown, source);
        let (
            ComposerErrorInner::ShaderValidationError(validation),
            ErrSource::Constructing {
                source: preprocessed,
                offset,
                ..
            },
        ) = (&err.inner, &err.source)
        else {
            return diag;
        };
        // naga_oil drops the module it failed to validate; the handles in the error refer to
        // it, so build the same module again without validating to look them up.
        let validate = std::mem::replace(&mut self.composer.validate, false);
        let module = self
            .composer
            .make_naga_module(naga_descriptor(source, shown, defs));
        self.composer.validate = validate;
        let Ok(module) = module else {
            return diag;
        };
        let Some(explained) = super::explain::explain(validation.as_inner(), &module) else {
            return diag;
        };
        diag.message = explained.message;
        if let Some((line, col)) = explained
            .span
            .and_then(|s| locate(s, preprocessed, *offset))
        {
            diag.line = Some(line);
            diag.col = Some(col);
            diag.source_line = source.lines().nth(line - 1).map(String::from);
        }
        diag
    }

    /// The library files a source imports, transitively.
    fn import_closure(&self, source: &str, out: &mut BTreeSet<String>) {
        let (_, imports, _) = naga_oil::compose::get_preprocessor_data(source);
        for import in imports {
            if out.insert(import.import.clone())
                && let Some((_, src)) = self.modules.get(&import.import)
            {
                self.import_closure(src, out);
            }
        }
    }

    /// Composes and validates the WGSL at `path` (absolute, or relative to `shaders/`).
    pub fn compose_file(&mut self, path: &Path) -> Result<ComposedShader, ShaderDiagnostic> {
        let shown = relative(&self.root, path);
        let source = crate::files::read_to_string(path).map_err(|e| ShaderDiagnostic {
            file: shown.clone(),
            line: None,
            col: None,
            source_line: None,
            message: format!("cannot read shader: {e}"),
        })?;
        self.compose_source(&source, path)
    }

    pub fn compose_source(
        &mut self,
        source: &str,
        path: &Path,
    ) -> Result<ComposedShader, ShaderDiagnostic> {
        self.compose_variant(source, path, &[])
    }

    /// Composes with naga_oil shader defs set (`#ifdef NAME` in the WGSL): a variant that
    /// leaves out the code of features nobody uses. The hash covers the defs.
    pub fn compose_variant(
        &mut self,
        source: &str,
        path: &Path,
        defs: &[&str],
    ) -> Result<ComposedShader, ShaderDiagnostic> {
        let shown = relative(&self.root, path);
        // naga_oil only reports imports whose items are used, and reports a misspelled item
        // where it is used: check every `#import` line, so the error points at the import.
        self.check_imports(source, &shown)?;
        check_nesting(source, &shown)?;
        let mut imports = BTreeSet::new();
        self.import_closure(source, &mut imports);
        let mut files = BTreeSet::new();
        files.insert(path.to_path_buf());
        let mut hash = 0xcbf29ce484222325u64;
        hash_str(&mut hash, source);
        for d in defs {
            hash_str(&mut hash, d);
        }
        for import in &imports {
            if let Some((file, src)) = self.modules.get(import) {
                files.insert(file.clone());
                hash_str(&mut hash, src);
            }
        }
        let module = self
            .composer
            .make_naga_module(naga_descriptor(source, &shown, defs))
            .map_err(|e| self.diagnose(&e, source, &shown, defs))?;
        let info = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .map_err(|e| ShaderDiagnostic {
            file: shown.clone(),
            line: None,
            col: None,
            source_line: None,
            message: format!("validation failed: {}", e.as_inner()),
        })?;
        Ok(ComposedShader {
            module,
            info,
            files,
            source_hash: hash,
        })
    }
}
