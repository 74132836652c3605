//! Node kinds: descriptors must agree with their WGSL, and WGSL errors come back as values
//! with file, line and column.

use crate::common;

use atelier::registry::{Registry, RegistryError};
use std::path::Path;

fn write(dir: &Path, rel: &str, text: &str) {
    let path = dir.join(rel);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

fn errors_of(dir: &Path) -> Vec<String> {
    Registry::load(dir)
        .errors
        .iter()
        .map(|e| e.to_string())
        .collect()
}

const DESCRIPTOR: &str = r#"NodeKind(
    name: "tint",
    category: Util,
    shader: "util/tint.wgsl",
    inputs: [(name: "color", type: Color)],
    outputs: [(name: "color", type: Color)],
    params: [(name: "amount", type: Float, default: 0.5, range: (0.0, 1.0))],
)"#;

const SHADER: &str = r#"struct Params {
    amount: f32,
};
@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(color, vec2<i32>(pos.xy), 0) * params.amount;
}
"#;

#[test]
fn shipped_kinds_load() {
    let p = common::project();
    for kind in [
        "scene",
        "image",
        "output",
        "blend",
        "channel_swizzle",
        "gaussian_blur",
    ] {
        assert!(p.registry.get(kind).is_some(), "kind `{kind}` is missing");
    }
}

#[test]
fn a_kind_that_agrees_with_its_wgsl_loads() {
    let dir = common::temp_project();
    write(dir.path(), "nodes/util/tint.ron", DESCRIPTOR);
    write(dir.path(), "shaders/util/tint.wgsl", SHADER);
    let registry = Registry::load(dir.path());
    assert!(registry.errors.is_empty(), "{:?}", registry.errors);
    let tint = registry.get("tint").unwrap();
    let layout = tint
        .shader
        .as_ref()
        .unwrap()
        .reflection
        .uniform
        .clone()
        .unwrap();
    assert_eq!(layout.fields[0].param, "amount");
    assert_eq!(layout.size, 16);
}

#[test]
fn descriptor_that_disagrees_with_its_wgsl_names_both_files() {
    let dir = common::temp_project();
    // The descriptor has a parameter the struct lacks and the shader reads a texture no
    // socket declares.
    let descriptor = DESCRIPTOR.replace(
        r#"params: [(name: "amount", type: Float, default: 0.5, range: (0.0, 1.0))],"#,
        r#"params: [(name: "amount", type: Float, default: 0.5, range: (0.0, 1.0)), (name: "gain", type: Float, default: 1.0)],"#,
    );
    write(dir.path(), "nodes/util/tint.ron", &descriptor);
    write(
        dir.path(),
        "shaders/util/tint.wgsl",
        &SHADER
            .replace("var color:", "var colour:")
            .replace("textureLoad(color", "textureLoad(colour"),
    );
    let errors = errors_of(dir.path());
    let prefix = "nodes/util/tint.ron and shaders/util/tint.wgsl disagree: ";
    assert!(
        errors.contains(&format!(
            "{prefix}texture `colour` (binding 1) matches no input socket, internal target or `Text` parameter (file texture); the descriptor has inputs [color]"
        )),
        "{errors:#?}"
    );
    assert!(
        errors.contains(&format!(
            "{prefix}parameter `gain` is missing from the WGSL struct of `params` (add `gain: f32`)"
        )),
        "{errors:#?}"
    );
    assert!(
        errors.contains(&format!(
            "{prefix}input socket `color` has no `var color: texture_2d<f32>` in the WGSL"
        )),
        "{errors:#?}"
    );
    // The other kinds still load.
    assert!(Registry::load(dir.path()).get("blend").is_some());
}

#[test]
fn wrong_uniform_type_and_output_count_are_mismatches() {
    let dir = common::temp_project();
    write(dir.path(), "nodes/util/tint.ron", DESCRIPTOR);
    let shader = SHADER
        .replace("amount: f32,", "amount: u32,")
        .replace("* params.amount", "* f32(params.amount)");
    write(dir.path(), "shaders/util/tint.wgsl", &shader);
    let errors = errors_of(dir.path());
    assert!(
        errors.iter().any(|e| e.ends_with(
            "`params.amount` has WGSL type u32 but parameter `amount` is Float, which needs f32"
        )),
        "{errors:#?}"
    );
}

#[test]
fn wgsl_syntax_error_is_a_value_with_line_and_column() {
    let dir = common::temp_project();
    write(dir.path(), "nodes/util/tint.ron", DESCRIPTOR);
    write(
        dir.path(),
        "shaders/util/tint.wgsl",
        &SHADER.replace("* params.amount;", "* params.amount"),
    );
    let registry = Registry::load(dir.path());
    let diag = registry
        .errors
        .iter()
        .find_map(|e| match e {
            RegistryError::Shader(d) => Some(d.clone()),
            _ => None,
        })
        .expect("a shader diagnostic");
    assert_eq!(diag.file, "shaders/util/tint.wgsl");
    assert_eq!(diag.line, Some(10), "{diag}");
    assert!(diag.col.is_some(), "{diag}");
    assert!(diag.message.contains("expected"), "{diag}");
    assert!(
        diag.to_string().starts_with("shaders/util/tint.wgsl:10:"),
        "{diag}"
    );
}

#[test]
fn wgsl_binding_error_is_a_value_with_line_and_column() {
    let dir = common::temp_project();
    write(dir.path(), "nodes/util/tint.ron", DESCRIPTOR);
    // A texture declared in the uniform address space is invalid.
    write(
        dir.path(),
        "shaders/util/tint.wgsl",
        &SHADER.replace(
            "var color: texture_2d<f32>",
            "var<uniform> color: texture_2d<f32>",
        ),
    );
    let errors = errors_of(dir.path());
    let e = errors
        .iter()
        .find(|e| e.starts_with("shaders/util/tint.wgsl:"))
        .expect("a located error");
    assert!(e.starts_with("shaders/util/tint.wgsl:5:"), "{e}");
}

#[test]
fn missing_shader_and_bad_default_are_descriptor_errors() {
    let dir = common::temp_project();
    write(
        dir.path(),
        "nodes/util/tint.ron",
        &DESCRIPTOR.replace("default: 0.5", "default: 2.5"),
    );
    write(dir.path(), "shaders/util/tint.wgsl", SHADER);
    write(
        dir.path(),
        "nodes/util/ghost.ron",
        &DESCRIPTOR
            .replace("\"tint\"", "\"ghost\"")
            .replace("util/tint.wgsl", "util/ghost.wgsl"),
    );
    write(
        dir.path(),
        "nodes/util/escape.ron",
        &DESCRIPTOR
            .replace("\"tint\"", "\"escape\"")
            .replace("util/tint.wgsl", "../../etc/passwd"),
    );
    let errors = errors_of(dir.path());
    assert!(
        errors.contains(&"nodes/util/tint.ron: kind `tint`: parameter `amount` default 2.5 is outside its range (0, 1)".to_string()),
        "{errors:#?}"
    );
    assert!(
        errors.contains(&"nodes/util/ghost.ron: kind `ghost`: shader file shaders/util/ghost.wgsl does not exist".to_string()),
        "{errors:#?}"
    );
    assert!(errors.iter().any(|e| e.starts_with("nodes/util/escape.ron: shader path `../../etc/passwd` escapes")), "{errors:#?}");
}

/// Descriptor errors carry the file and the kind they are about (and the line and column of a
/// malformed file) as fields, so a front end need not search the message for a kind's name.
#[test]
fn descriptor_errors_name_their_file_kind_and_position() {
    use atelier::files::PathError;
    let dir = common::temp_project();
    write(dir.path(), "shaders/util/tint.wgsl", SHADER);
    write(
        dir.path(),
        "nodes/util/ghost.ron",
        &DESCRIPTOR
            .replace("\"tint\"", "\"ghost\"")
            .replace("util/tint.wgsl", "util/ghost.wgsl"),
    );
    write(
        dir.path(),
        "nodes/util/escape.ron",
        &DESCRIPTOR
            .replace("\"tint\"", "\"escape\"")
            .replace("util/tint.wgsl", "../../etc/passwd"),
    );
    // Line 3 is `category: Util,`; its value is missing.
    write(
        dir.path(),
        "nodes/util/broken.ron",
        "NodeKind(\n    name: \"broken\",\n    category: ,\n)",
    );
    let registry = Registry::load(dir.path());
    let of = |file: &str| {
        registry
            .errors
            .iter()
            .find(|e| e.file() == file)
            .unwrap_or_else(|| panic!("no error for {file}: {:#?}", registry.errors))
    };
    let ghost = of("nodes/util/ghost.ron");
    assert!(
        matches!(ghost, RegistryError::MissingShader { kind, shader, .. }
            if kind == "ghost" && shader == "util/ghost.wgsl"),
        "{ghost:?}"
    );
    assert_eq!(ghost.kind(), Some("ghost"));
    let escape = of("nodes/util/escape.ron");
    assert!(
        matches!(escape, RegistryError::ShaderPath { kind, source: PathError::Escapes { rel, .. }, .. }
            if kind == "escape" && rel == "../../etc/passwd"),
        "{escape:?}"
    );
    let broken = of("nodes/util/broken.ron");
    match broken {
        RegistryError::Malformed { line, col, .. } => {
            assert_eq!(*line, 3, "{broken}");
            assert!(*col > 1, "{broken}");
        }
        other => panic!("{other:?}"),
    }
    assert!(
        broken.to_string().starts_with("nodes/util/broken.ron: 3:"),
        "{broken}"
    );
    assert!(
        broken.to_string().contains(": malformed descriptor: "),
        "{broken}"
    );
    // A malformed file is not read far enough to know its kind.
    assert_eq!(broken.kind(), None);
}

/// The first shader diagnostic of a project, as a value.
/// The shader diagnostic of the `tint` kind (DESCRIPTOR) written with `shader` in a fresh
/// project.
fn tint_diagnostic(shader: &str) -> atelier::registry::ShaderDiagnostic {
    let dir = common::temp_project();
    write(dir.path(), "nodes/util/tint.ron", DESCRIPTOR);
    write(dir.path(), "shaders/util/tint.wgsl", shader);
    Registry::load(dir.path())
        .errors
        .iter()
        .find_map(|e| match e {
            RegistryError::Shader(d) => Some(d.clone()),
            _ => None,
        })
        .expect("a shader diagnostic")
}

#[test]
fn wrong_return_type_names_both_types_at_the_return_statement() {
    // The returned value is computed on the `let` line (9); the mistake is the `return` (10).
    let shader = SHADER.replace(
        "    return textureLoad(color, vec2<i32>(pos.xy), 0) * params.amount;",
        "    let c = textureLoad(color, vec2<i32>(pos.xy), 0).rgb * params.amount;\n    return c;",
    );
    let diag = tint_diagnostic(&shader);
    assert_eq!(diag.file, "shaders/util/tint.wgsl");
    assert_eq!(diag.line, Some(10), "{diag}");
    assert_eq!(diag.col, Some(5), "{diag}");
    assert_eq!(diag.source_line.as_deref(), Some("    return c;"), "{diag}");
    assert_eq!(
        diag.message,
        "`return` gives vec3<f32>, but `fs_main` is declared to return vec4<f32>; a colour output is four channels: return `vec4<f32>(rgb, 1.0)` or keep an input's alpha"
    );
}

#[test]
fn wrong_return_type_in_a_helper_names_imported_types_as_written() {
    // A helper returning the imported `Frame` struct where it declares a vec4: the type is
    // named as the author wrote it, not with naga_oil's module decoration.
    let shader = format!(
        "#import atelier::frame::frame\n\nfn gain() -> vec4<f32> {{\n    return frame;\n}}\n{}",
        SHADER.replace("* params.amount;", "* params.amount * gain();")
    );
    let diag = tint_diagnostic(&shader);
    assert_eq!(diag.line, Some(4), "{diag}");
    assert_eq!(
        diag.message,
        "`return` gives Frame, but `gain` is declared to return vec4<f32>"
    );
}

#[test]
fn conflicting_bindings_are_named_with_their_numbers() {
    let diag = tint_diagnostic(&SHADER.replace("@binding(1) var color", "@binding(0) var color"));
    assert_eq!(diag.line, Some(5), "{diag}");
    assert_eq!(
        diag.message,
        "`params` and `color` both use @group(0) @binding(0), and entry point `fs_main` reads both; give each resource its own binding number (@binding(1) is free)"
    );
    assert!(!diag.message.contains('['), "{diag}");
}

#[test]
fn misspelled_import_is_reported_at_the_import_line() {
    let shader = format!(
        "#import atelier::color::lumaa\n{}",
        SHADER.replace("* params.amount;", "* lumaa(vec3<f32>(params.amount));")
    );
    let diag = tint_diagnostic(&shader);
    assert_eq!((diag.line, diag.col), (Some(1), Some(25)), "{diag}");
    assert_eq!(
        diag.message,
        "import `atelier::color::lumaa`: module `atelier::color` (shaders/lib/color.wgsl) declares no `lumaa`; it has `luma`, `linear_to_srgb`, `srgb_to_linear`"
    );

    // In a braced list, the column is the misspelled item's.
    let braced = "#import atelier::sampling::{load_uv, sample_bilinearr}\n";
    let diag = tint_diagnostic(&format!("{braced}{SHADER}"));
    let col = braced.find("sample_bilinearr").unwrap() + 1;
    assert_eq!((diag.line, diag.col), (Some(1), Some(col)), "{diag}");
    assert!(
        diag.message.contains("declares no `sample_bilinearr`"),
        "{diag}"
    );

    // Correct imports of every form load.
    let good = "#import atelier::sampling::{load_uv, sample_bilinear as bilinear}\n#import atelier::frame::frame\n";
    let dir = common::temp_project();
    write(dir.path(), "nodes/util/tint.ron", DESCRIPTOR);
    write(
        dir.path(),
        "shaders/util/tint.wgsl",
        &format!("{good}{SHADER}"),
    );
    let registry = Registry::load(dir.path());
    assert!(registry.errors.is_empty(), "{:?}", registry.errors);
}

#[test]
fn graph_using_a_kind_that_failed_to_load_says_why() {
    let dir = common::temp_project();
    write(dir.path(), "nodes/util/tint.ron", DESCRIPTOR);
    write(
        dir.path(),
        "shaders/util/tint.wgsl",
        &SHADER.replace("* params.amount;", "* params.amount"),
    );
    let registry = Registry::load(dir.path());
    assert_eq!(registry.failed_kinds(), vec!["tint"]);
    let graph = common::graph(
        r#"Graph(format: 1, nodes: {"c": (kind: "constant"), "t": (kind: "tint"), "out": (kind: "output")}, links: [("c.color", "t.color"), ("t.color", "out.color")])"#,
    );
    let errors = atelier::compile::compile(&graph, &registry, &Default::default())
        .expect_err("the graph uses a kind that did not load")
        .to_string();
    assert!(
        errors.starts_with("node `t`: kind `tint` failed to load: shaders/util/tint.wgsl:10:"),
        "{errors}"
    );
    // A kind nobody declares is still unknown.
    let graph = common::graph(
        r#"Graph(format: 1, nodes: {"c": (kind: "constant"), "t": (kind: "tintt"), "out": (kind: "output")}, links: [("c.color", "t.color"), ("t.color", "out.color")])"#,
    );
    let errors = atelier::compile::compile(&graph, &registry, &Default::default())
        .expect_err("unknown kind")
        .to_string();
    assert!(
        errors.contains("node `t`: unknown node kind `tintt`"),
        "{errors}"
    );
}

/// The files docs/authoring.md shows whole: every code block right after a line that is only a
/// path in backticks and a colon (`nodes/studio/monochrome.ron`:).
fn guide_files() -> Vec<(String, String)> {
    let text = std::fs::read_to_string(common::root().join("docs/authoring.md")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut files = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let caption = lines[i].trim();
        let path = caption
            .strip_prefix('`')
            .and_then(|c| c.strip_suffix("`:"))
            .filter(|p| !p.contains('`'));
        let fence = (i + 1..lines.len()).find(|&j| !lines[j].trim().is_empty());
        if let (Some(path), Some(open)) = (path, fence)
            && lines[open].starts_with("```")
        {
            let close = (open + 1..lines.len())
                .find(|&k| lines[k].starts_with("```"))
                .expect("a closed code block");
            let body: String = lines[open + 1..close]
                .iter()
                .map(|l| format!("{l}\n"))
                .collect();
            files.push((path.to_string(), body));
            i = close;
        }
        i += 1;
    }
    files
}

/// MNPR's luminance, as docs/authoring.md states it.
fn luma(c: [f64; 3]) -> f64 {
    0.241 * c[0] + 0.691 * c[1] + 0.068 * c[2]
}

#[test]
fn authoring_guide_examples_load_and_render() {
    use atelier::project::{LoadedGraph, Project};
    use atelier::render::{RenderRequest, Renderer};

    let files = guide_files();
    let mut paths: Vec<&str> = files.iter().map(|(p, _)| p.as_str()).collect();
    paths.sort_unstable();
    assert_eq!(
        paths,
        [
            "graphs/monochrome_study.ron",
            "nodes/studio/difference.ron",
            "nodes/studio/monochrome.ron",
            "shaders/studio/difference.wgsl",
            "shaders/studio/monochrome.wgsl",
        ],
        "the guide's complete files"
    );
    for (path, body) in &files {
        assert!(
            !body.contains("...") && !body.contains('…'),
            "{path} in the guide elides part of the file"
        );
    }
    let dir = common::temp_project();
    for (path, body) in &files {
        write(dir.path(), path, body);
    }
    let project = Project::open(dir.path()).unwrap();
    assert!(
        project.registry.errors.is_empty(),
        "{:?}",
        project.registry.errors
    );
    for kind in ["monochrome", "difference"] {
        let k = project.registry.get(kind).expect("the guide's kind loads");
        assert_eq!(k.desc.category, atelier::registry::Category::Util);
    }

    // Known inputs through both kinds, against the formulas the guide states.
    let color = [0.8, 0.4, 0.2];
    let ink = [1.0, 0.5, 0.25];
    let (amount, gain) = (0.75, 2.0);
    let graph = common::graph(&format!(
        r#"Graph(format: 1, nodes: {{
            "c": (kind: "constant", params: {{"value": [{}, {}, {}, 1.0]}}),
            "mono": (kind: "monochrome", params: {{"ink": [{}, {}, {}, 1.0], "amount": {amount}}}),
            "diff": (kind: "difference", params: {{"gain": {gain}}}),
            "out": (kind: "output"),
        }}, links: [("c.color", "mono.color"), ("c.color", "diff.a"), ("mono.color", "diff.b"), ("diff.color", "out.color")])"#,
        color[0], color[1], color[2], ink[0], ink[1], ink[2]
    ));
    let loaded = LoadedGraph {
        graph,
        path: dir.path().join("graphs/check.ron"),
    };
    let y = luma(color);
    let mono: Vec<f64> = (0..3)
        .map(|i| color[i] * (1.0 - amount) + y * ink[i] * amount)
        .collect();
    let difference: Vec<f64> = (0..3).map(|i| (color[i] - mono[i]).abs() * gain).collect();
    let mut renderer = Renderer::new_headless().unwrap();
    for (target, expected) in [
        (Some("mono.color"), [mono[0], mono[1], mono[2], 1.0]),
        (None, [difference[0], difference[1], difference[2], 1.0]),
    ] {
        let request = RenderRequest {
            width: 8,
            height: 8,
            target: target.map(|t| atelier::graph::SocketRef::parse(t).unwrap()),
            ..Default::default()
        };
        let r = renderer.render(&project, &loaded, &request).unwrap();
        for px in r.image.data.chunks(4) {
            for (got, want) in px.iter().zip(expected) {
                // Rgba16Float: 2^-11 relative, plus rounding near zero.
                let tolerance = 1e-3 + want.abs() * 1e-3;
                assert!(
                    (f64::from(*got) - want).abs() <= tolerance,
                    "{target:?}: {px:?}, expected {expected:?}"
                );
            }
        }
    }

    // The guide's own graph renders its output and the difference it offers to look at.
    let study = project
        .load_graph(dir.path().join("graphs/monochrome_study.ron"))
        .unwrap();
    for target in [None, Some("changes.color")] {
        let request = RenderRequest {
            width: 64,
            height: 36,
            tier: atelier::compile::Tier::Draft,
            target: target.map(|t| atelier::graph::SocketRef::parse(t).unwrap()),
            ..Default::default()
        };
        let r = renderer.render(&project, &study, &request).unwrap();
        assert_eq!(r.image.non_finite_count(), 0);
        assert!(
            r.image.data.chunks(4).any(|p| p[0] > 0.01),
            "{target:?} renders something"
        );
    }
}
