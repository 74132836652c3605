//! Node kinds: descriptors must agree with their WGSL, and WGSL errors come back as values
//! with file, line and column.

mod common;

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
