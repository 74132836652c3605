//! The layers of `src/` (docs/design-notes.md, "Layers"): a module may use only modules of a
//! lower layer, so the compiler never touches wgpu, the registry is testable without a scene
//! and a front end never reaches into another one except where the allow-list says why.

use crate::common;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Lowest first. Modules of one layer do not use each other.
const LAYERS: &[&[&str]] = &[
    // Shared file helpers: bounded reads, atomic writes, contained paths.
    &["files"],
    // Node kinds, parameter values, tiers, conditions, scene feature names; and leaf tools that
    // know nothing of graphs.
    &["registry", "sequence", "substrate", "look", "compare"],
    // The document.
    &["graph"],
    // Pure functions of documents: the compiler, presets, the project (registry + graphs).
    &["compile", "preset", "project"],
    // wgpu: context, pool, prepared passes, executor, readback.
    &["gpu"],
    // What runs on the GPU besides fullscreen passes, and image files of GPU targets.
    &["scene", "image_io"],
    &["render"],
    &["reload"],
    // Front ends.
    &["bench", "ci", "editor", "cli"],
];

/// Front ends that use another front end, and why.
const ALLOWED: &[(&str, &str)] = &[
    // `atelier ci` times each case with the bench's frame statistics.
    ("ci", "bench"),
    // The CLI dispatches to every front end.
    ("cli", "bench"),
    ("cli", "ci"),
    ("cli", "editor"),
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// `crate::NAME` paths of a source text, test modules and comments left out.
fn crate_imports(text: &str) -> BTreeSet<String> {
    let code = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => text,
    };
    let mut found = BTreeSet::new();
    for line in code.lines() {
        let line = match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        };
        let mut rest = line;
        while let Some(i) = rest.find("crate::") {
            let before = rest[..i].chars().next_back();
            rest = &rest[i + "crate::".len()..];
            // `$crate::` in macros and `foo_crate::` are not this crate.
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
                continue;
            }
            let names: Vec<String> = if let Some(group) = rest.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                group[..end]
                    .split(',')
                    .filter_map(|p| p.trim().split("::").next())
                    .map(|s| s.trim().to_string())
                    .collect()
            } else {
                vec![
                    rest.chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect(),
                ]
            };
            found.extend(names.into_iter().filter(|n| !n.is_empty()));
        }
    }
    found
}

fn top_module(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    Some(first.trim_end_matches(".rs").to_string())
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("src/ is readable")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// module → (used module → first file that uses it).
fn imports_of_src() -> BTreeMap<String, BTreeMap<String, String>> {
    let src = common::root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut map: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for file in files {
        let Some(module) = top_module(&src, &file) else {
            continue;
        };
        if module == "lib" || module == "main" {
            continue;
        }
        let text = std::fs::read_to_string(&file).expect("source is UTF-8");
        let entry = map.entry(module.clone()).or_default();
        for used in crate_imports(&text) {
            if used != module {
                let shown = file
                    .strip_prefix(&src)
                    .unwrap_or(&file)
                    .display()
                    .to_string();
                entry.entry(used).or_insert(shown);
            }
        }
    }
    map
}

fn violations(imports: &BTreeMap<String, BTreeMap<String, String>>) -> Vec<String> {
    let mut bad = Vec::new();
    for (module, used) in imports {
        let Some(own) = layer_of(module) else {
            bad.push(format!(
                "src/{module}: a module of no layer; add it to LAYERS in tests/it/layering.rs"
            ));
            continue;
        };
        for (target, file) in used {
            // `crate::Name` of a re-export at the crate root, if any, is not a module.
            let Some(theirs) = layer_of(target) else {
                if imports.contains_key(target) {
                    bad.push(format!("src/{target}: a module of no layer"));
                }
                continue;
            };
            let allowed = ALLOWED.contains(&(module.as_str(), target.as_str()));
            if theirs >= own && !allowed {
                bad.push(format!(
                    "src/{file}: `{module}` (layer {own}) uses `{target}` (layer {theirs})"
                ));
            }
        }
    }
    bad
}

#[test]
fn modules_use_only_lower_layers() {
    let imports = imports_of_src();
    assert!(
        imports.len() >= 15,
        "found only {} modules under src/",
        imports.len()
    );
    let bad = violations(&imports);
    assert!(bad.is_empty(), "layering broken:\n{}", bad.join("\n"));
}

#[test]
fn every_module_of_lib_rs_has_a_layer() {
    let lib = std::fs::read_to_string(common::root().join("src/lib.rs")).expect("src/lib.rs");
    for line in lib.lines() {
        let line = line.trim();
        let Some(rest) = line
            .strip_prefix("pub mod ")
            .or_else(|| line.strip_prefix("mod "))
            .or_else(|| line.strip_prefix("pub(crate) mod "))
        else {
            continue;
        };
        let name = rest.trim_end_matches(';');
        assert!(
            layer_of(name).is_some(),
            "src/lib.rs: module `{name}` has no layer"
        );
    }
}

#[test]
fn the_check_sees_an_upward_import() {
    // A registry that used the compiler and a gpu that used the scene must both be refused,
    // in `use` and in path form, grouped or not.
    let mut imports = BTreeMap::new();
    for (module, text) in [
        ("registry", "use crate::{compile::Tier, files};\n"),
        (
            "gpu",
            "fn f() { let _ = crate::scene::gpu::SceneGpu::new(); }\n",
        ),
        (
            "graph",
            "// crate::editor in a comment is no import\nuse crate::registry::X;\n",
        ),
        (
            "render",
            "#[cfg(test)]\nmod tests { use crate::cli::Cli; }\n",
        ),
    ] {
        let used: BTreeMap<String, String> = crate_imports(text)
            .into_iter()
            .map(|u| (u, format!("{module}.rs")))
            .collect();
        imports.insert(module.to_string(), used);
    }
    let bad = violations(&imports);
    assert_eq!(bad.len(), 2, "{bad:#?}");
    assert!(
        bad[0].contains("`gpu` (layer 4) uses `scene` (layer 5)"),
        "{bad:#?}"
    );
    assert!(
        bad[1].contains("`registry` (layer 1) uses `compile` (layer 3)"),
        "{bad:#?}"
    );
}
