//! A new node kind from a few answers (name, category, sockets, parameters): the descriptor
//! and a WGSL pass that the registry loads as they are, so the kind can be placed and rendered
//! at once and then edited. The pass reads every input and parameter (so each binding is
//! there to change) and passes each output's first input of the same type through, else
//! writes zero. Used by `atelier new-kind` and the editor's "New kind…".

use super::{Category, ParamType, SocketType};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What a new kind is made from.
#[derive(Debug, Clone, PartialEq)]
pub struct KindSpec {
    /// The kind's name: a WGSL-friendly identifier (`lower_snake_case`).
    pub name: String,
    /// Shown in the editor; empty: made from the name.
    pub label: String,
    pub category: Category,
    /// The folder under `nodes/` and `shaders/` (e.g. `studio`).
    pub folder: String,
    pub inputs: Vec<(String, SocketType)>,
    pub outputs: Vec<(String, SocketType)>,
    pub params: Vec<(String, ParamType)>,
}

/// WGSL words a socket or parameter may not be named (they would not compile).
const RESERVED: &[&str] = &[
    "params",
    "uv",
    "position",
    "frame",
    "out",
    "fn",
    "let",
    "var",
    "const",
    "struct",
    "return",
    "if",
    "else",
    "loop",
    "for",
    "while",
    "switch",
    "case",
    "default",
    "break",
    "continue",
    "true",
    "false",
    "linear_sampler",
    "point_sampler",
    "fs_main",
    "Params",
    "Out",
];

fn identifier(what: &str, name: &str) -> Result<(), String> {
    let mut chars = name.chars();
    let starts = chars
        .next()
        .is_some_and(|c| c.is_ascii_lowercase() || c == '_');
    if !starts || !chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_') {
        return Err(format!(
            "{what} `{name}` is not a name: use lower_snake_case letters, digits and _, starting with a letter"
        ));
    }
    if name.len() > 48 {
        return Err(format!("{what} `{name}` is longer than 48 characters"));
    }
    if RESERVED.contains(&name) || name.starts_with("__") {
        return Err(format!(
            "{what} `{name}` is a WGSL or Atelier name; choose another"
        ));
    }
    Ok(())
}

impl KindSpec {
    /// Names that are identifiers and unique, at least one output, no file parameters.
    pub fn check(&self) -> Result<(), String> {
        identifier("the kind name", &self.name)?;
        identifier("the folder", &self.folder)?;
        if self.outputs.is_empty() {
            return Err(format!("`{}` needs at least one output", self.name));
        }
        // An input and an output may share a name (`color` in, `color` out); two inputs,
        // two outputs or two parameters may not.
        let lists = [
            (
                "input",
                self.inputs.iter().map(|(n, _)| n).collect::<Vec<_>>(),
            ),
            ("output", self.outputs.iter().map(|(n, _)| n).collect()),
            ("parameter", self.params.iter().map(|(n, _)| n).collect()),
        ];
        for (what, names) in lists {
            let mut seen = std::collections::BTreeSet::new();
            for name in names {
                identifier(&format!("the {what}"), name)?;
                if !seen.insert(name.as_str()) {
                    return Err(format!(
                        "`{name}` names two {what}s of `{}`; each needs its own name",
                        self.name
                    ));
                }
            }
        }
        if let Some((name, _)) = self.params.iter().find(|(_, t)| *t == ParamType::Text) {
            return Err(format!(
                "parameter `{name}`: Text parameters name files; add one by hand (docs/authoring.md)"
            ));
        }
        Ok(())
    }

    fn label(&self) -> String {
        if !self.label.trim().is_empty() {
            return self.label.trim().replace('"', "'");
        }
        self.name
            .split('_')
            .filter(|w| !w.is_empty())
            .map(|w| {
                let mut c = w.chars();
                c.next()
                    .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                    .unwrap_or_default()
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// `nodes/FOLDER/NAME.ron` and `shaders/FOLDER/NAME.wgsl` under `root`.
    pub fn paths(&self, root: &Path) -> (PathBuf, PathBuf) {
        (
            root.join("nodes")
                .join(&self.folder)
                .join(format!("{}.ron", self.name)),
            root.join("shaders")
                .join(&self.folder)
                .join(format!("{}.wgsl", self.name)),
        )
    }

    /// The descriptor's text.
    pub fn descriptor(&self) -> String {
        let sockets = |list: &[(String, SocketType)]| {
            list.iter()
                .map(|(n, t)| format!("(name: \"{n}\", type: {t:?})"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut out = String::new();
        let _ = writeln!(out, "NodeKind(");
        let _ = writeln!(out, "    name: \"{}\",", self.name);
        let _ = writeln!(out, "    label: \"{}\",", self.label());
        let _ = writeln!(out, "    category: {:?},", self.category);
        let _ = writeln!(
            out,
            "    doc: \"What {} does (made by New kind: edit this and the shader).\",",
            self.label()
        );
        let _ = writeln!(out, "    shader: \"{}/{}.wgsl\",", self.folder, self.name);
        let _ = writeln!(out, "    inputs: [{}],", sockets(&self.inputs));
        let _ = writeln!(out, "    outputs: [{}],", sockets(&self.outputs));
        let _ = writeln!(out, "    params: [");
        for (name, ty) in &self.params {
            let rest = match ty {
                ParamType::Float => "default: 0.5, range: (0.0, 1.0)",
                ParamType::Int => "default: 1, range: (0.0, 10.0)",
                ParamType::Bool => "default: false",
                ParamType::Enum => "default: 0, options: [\"first\", \"second\"]",
                ParamType::Color => "default: [1.0, 1.0, 1.0, 1.0]",
                ParamType::Vec2 => "default: [0.0, 0.0]",
                ParamType::Text => "default: \"\"",
            };
            let _ = writeln!(out, "        (name: \"{name}\", type: {ty:?}, {rest}),");
        }
        let _ = writeln!(out, "    ],");
        let _ = writeln!(out, ")");
        out
    }

    /// The shader's text.
    pub fn shader(&self) -> String {
        let one_channel = |t: SocketType| t.channels() == 1;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "// {} ({}): made by New kind. Each output passes the first input of its type\n// through, or is zero; every parameter is in `params`.",
            self.label(),
            self.name
        );
        if !self.inputs.is_empty() {
            let _ = writeln!(out, "#import atelier::sampling::load_uv\n");
        }
        let mut binding = 0;
        if !self.params.is_empty() {
            let _ = writeln!(out, "struct Params {{");
            for (name, ty) in &self.params {
                let wgsl = match ty {
                    ParamType::Float => "f32",
                    ParamType::Int => "i32",
                    ParamType::Bool | ParamType::Enum => "u32",
                    ParamType::Color => "vec4<f32>",
                    ParamType::Vec2 => "vec2<f32>",
                    ParamType::Text => "u32",
                };
                let _ = writeln!(out, "    {name}: {wgsl},");
            }
            let _ = writeln!(out, "}};\n");
            let _ = writeln!(
                out,
                "@group(0) @binding({binding}) var<uniform> params: Params;"
            );
            binding += 1;
        }
        for (name, _) in &self.inputs {
            let _ = writeln!(
                out,
                "@group(0) @binding({binding}) var {name}: texture_2d<f32>;"
            );
            binding += 1;
        }
        let many = self.outputs.len() > 1;
        let value_type = |t: SocketType| if one_channel(t) { "f32" } else { "vec4<f32>" };
        if many {
            let _ = writeln!(out, "\nstruct Out {{");
            for (i, (name, ty)) in self.outputs.iter().enumerate() {
                let _ = writeln!(out, "    @location({i}) {name}: {},", value_type(*ty));
            }
            let _ = writeln!(out, "}};");
        }
        let returns = if many {
            "Out".to_string()
        } else {
            value_type(self.outputs[0].1).to_string()
        };
        let _ = writeln!(out, "\n@fragment");
        let location = if many { "" } else { "@location(0) " };
        let _ = writeln!(
            out,
            "fn fs_main(@location(0) uv: vec2<f32>) -> {location}{returns} {{"
        );
        for (name, _) in &self.params {
            let _ = writeln!(out, "    _ = params.{name};");
        }
        for (name, _) in &self.inputs {
            // The texel under the pixel; textureLoad reads every target format (32-bit ones,
            // depth and tensors, cannot be filtered; sample_bilinear is for 16-bit ones).
            let _ = writeln!(out, "    let {name}_value = load_uv({name}, uv);");
        }
        let value_of = |ty: SocketType| {
            let from = self.inputs.iter().find(|(_, t)| *t == ty);
            match (from, one_channel(ty)) {
                (Some((n, _)), true) => format!("{n}_value.r"),
                (Some((n, _)), false) => format!("{n}_value"),
                (None, true) => "0.0".to_string(),
                (None, false) => "vec4<f32>(0.0)".to_string(),
            }
        };
        if many {
            let values: Vec<String> = self.outputs.iter().map(|(_, t)| value_of(*t)).collect();
            let _ = writeln!(out, "    return Out({});", values.join(", "));
        } else {
            let _ = writeln!(out, "    return {};", value_of(self.outputs[0].1));
        }
        let _ = writeln!(out, "}}");
        out
    }

    /// Writes both files (refusing to replace either) and returns their paths.
    pub fn write(&self, root: &Path) -> Result<(PathBuf, PathBuf), String> {
        self.check()?;
        let (ron, wgsl) = self.paths(root);
        for p in [&ron, &wgsl] {
            if p.exists() {
                return Err(format!(
                    "{} exists already; choose another name or folder",
                    p.display()
                ));
            }
        }
        for (path, text) in [(&wgsl, self.shader()), (&ron, self.descriptor())] {
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            }
            crate::files::write_atomically(path, text.as_bytes())
                .map_err(|e| format!("{}: {e}", path.display()))?;
        }
        Ok((ron, wgsl))
    }
}

/// Parses `NAME:Type` (e.g. `color:Color`, `amount:Float`) of `atelier new-kind`.
pub fn parse_socket(text: &str) -> Result<(String, SocketType), String> {
    let (name, ty) = text
        .split_once(':')
        .ok_or_else(|| format!("`{text}` is not NAME:Type (e.g. color:Color)"))?;
    let ty = SocketType::ALL
        .into_iter()
        .find(|t| format!("{t:?}").eq_ignore_ascii_case(ty.trim()))
        .ok_or_else(|| {
            let all: Vec<String> = SocketType::ALL.iter().map(|t| format!("{t:?}")).collect();
            format!("`{ty}` is not a socket type; use one of {}", all.join(", "))
        })?;
    Ok((name.trim().to_string(), ty))
}

/// The parameter types a new kind may have (Text names files and is added by hand).
pub const PARAM_TYPES: [ParamType; 6] = [
    ParamType::Float,
    ParamType::Int,
    ParamType::Bool,
    ParamType::Enum,
    ParamType::Color,
    ParamType::Vec2,
];

/// Parses `NAME:Type` of a parameter (e.g. `amount:Float`).
pub fn parse_param(text: &str) -> Result<(String, ParamType), String> {
    let (name, ty) = text
        .split_once(':')
        .ok_or_else(|| format!("`{text}` is not NAME:Type (e.g. amount:Float)"))?;
    let ty = PARAM_TYPES
        .into_iter()
        .find(|t| format!("{t:?}").eq_ignore_ascii_case(ty.trim()))
        .ok_or_else(|| {
            let all: Vec<String> = PARAM_TYPES.iter().map(|t| format!("{t:?}")).collect();
            format!(
                "`{ty}` is not a parameter type; use one of {}",
                all.join(", ")
            )
        })?;
    Ok((name.trim().to_string(), ty))
}

/// The categories, for the editor's menu and `--category`.
pub const CATEGORIES: [Category; 10] = [
    Category::Scene,
    Category::Input,
    Category::Output,
    Category::Pigment,
    Category::Edge,
    Category::Substrate,
    Category::Abstraction,
    Category::Oil,
    Category::Charcoal,
    Category::Util,
];

/// Parses `--category` (any case).
pub fn parse_category(text: &str) -> Result<Category, String> {
    CATEGORIES
        .into_iter()
        .find(|c| format!("{c:?}").eq_ignore_ascii_case(text.trim()))
        .ok_or_else(|| {
            let all: Vec<String> = CATEGORIES.iter().map(|c| format!("{c:?}")).collect();
            format!("`{text}` is not a category; use one of {}", all.join(", "))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> KindSpec {
        KindSpec {
            name: "ink_wash".to_string(),
            label: String::new(),
            category: Category::Util,
            folder: "studio".to_string(),
            inputs: vec![("color".to_string(), SocketType::Color)],
            outputs: vec![("color".to_string(), SocketType::Color)],
            params: vec![("amount".to_string(), ParamType::Float)],
        }
    }

    #[test]
    fn the_shader_shown_in_the_authoring_guide_is_what_the_template_writes() {
        let s = KindSpec {
            name: "ink_wash".to_string(),
            label: String::new(),
            category: Category::Pigment,
            folder: "studio".to_string(),
            inputs: vec![
                ("color".to_string(), SocketType::Color),
                ("depth".to_string(), SocketType::Depth),
            ],
            outputs: vec![("color".to_string(), SocketType::Color)],
            params: vec![
                ("amount".to_string(), ParamType::Float),
                ("ink".to_string(), ParamType::Color),
            ],
        };
        let guide = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/authoring.md"),
        )
        .expect("docs/authoring.md");
        assert!(
            guide.contains(&format!("```wgsl\n{}```", s.shader())),
            "docs/authoring.md, \"The quick start\", no longer shows what the template writes:\n{}",
            s.shader()
        );
    }

    #[test]
    fn names_are_checked_and_refusals_say_why() {
        assert!(spec().check().is_ok());
        let mut s = spec();
        s.name = "Ink Wash".to_string();
        assert!(s.check().unwrap_err().contains("lower_snake_case"));
        let mut s = spec();
        s.params.push(("amount".to_string(), ParamType::Int));
        assert!(
            s.check()
                .unwrap_err()
                .contains("`amount` names two parameters")
        );
        let mut s = spec();
        s.outputs.clear();
        assert!(s.check().unwrap_err().contains("at least one output"));
        let mut s = spec();
        s.inputs[0].0 = "params".to_string();
        assert!(s.check().unwrap_err().contains("WGSL or Atelier name"));
        assert_eq!(spec().label(), "Ink Wash");
        assert!(parse_socket("depth:depth").is_ok());
        assert!(
            parse_socket("x:Colour")
                .unwrap_err()
                .contains("not a socket type")
        );
        assert!(
            parse_param("n:Text")
                .unwrap_err()
                .contains("not a parameter type")
        );
        assert!(parse_category("oil").is_ok());
    }
}
