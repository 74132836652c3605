//! `atelier new-kind`: writes a new node kind (descriptor and WGSL) from its name, sockets and
//! parameters, then loads the project to show it works (docs/authoring.md).

use crate::registry::template::{self, KindSpec};
use crate::registry::{Category, ParamType, SocketType};
use std::path::Path;
use std::process::ExitCode;

/// Arguments of `atelier new-kind`.
#[derive(clap::Args, Debug)]
pub struct NewKindArgs {
    /// The kind's name (lower_snake_case).
    name: String,
    /// Where the editor's palette lists it.
    #[arg(long, default_value = "Util", value_parser = template::parse_category)]
    category: Category,
    /// The folder under nodes/ and shaders/.
    #[arg(long, default_value = "custom")]
    folder: String,
    /// Shown in the editor (default: from the name).
    #[arg(long, default_value = "")]
    label: String,
    /// An input socket, NAME:Type (e.g. color:Color); repeat for more.
    #[arg(long = "input", value_parser = template::parse_socket)]
    inputs: Vec<(String, SocketType)>,
    /// An output socket, NAME:Type (default: color:Color).
    #[arg(long = "output", value_parser = template::parse_socket)]
    outputs: Vec<(String, SocketType)>,
    /// A parameter, NAME:Type (Float, Int, Bool, Enum, Color, Vec2).
    #[arg(long = "param", value_parser = template::parse_param)]
    params: Vec<(String, ParamType)>,
}

pub(super) fn run(project: Option<&Path>, args: &NewKindArgs) -> anyhow::Result<ExitCode> {
    let root = super::open_project(project, Path::new("."))
        .map_err(anyhow::Error::msg)?
        .root;
    let spec = KindSpec {
        name: args.name.clone(),
        label: args.label.clone(),
        category: args.category,
        folder: args.folder.clone(),
        inputs: args.inputs.clone(),
        outputs: if args.outputs.is_empty() {
            vec![("color".to_string(), SocketType::Color)]
        } else {
            args.outputs.clone()
        },
        params: args.params.clone(),
    };
    let (ron, wgsl) = spec.write(&root).map_err(anyhow::Error::msg)?;
    // Loaded as the editor and `atelier check` will load it.
    let project = crate::project::Project::open(&root).map_err(|e| anyhow::anyhow!("{e}"))?;
    let problems: Vec<String> = project
        .registry
        .errors
        .iter()
        .map(|e| e.to_string())
        .filter(|e| e.contains(&spec.name))
        .collect();
    if !problems.is_empty() || project.registry.get(&spec.name).is_none() {
        // A kind that does not load would badge the project: the new files go again.
        let _ = std::fs::remove_file(&ron);
        let _ = std::fs::remove_file(&wgsl);
        anyhow::bail!(
            "the new kind `{}` did not load, so nothing was written:\n{}",
            spec.name,
            problems.join("\n")
        );
    }
    println!(
        "wrote {} and {}; `{}` loads ({} input(s), {} output(s), {} parameter(s))",
        ron.display(),
        wgsl.display(),
        spec.name,
        spec.inputs.len(),
        spec.outputs.len(),
        spec.params.len()
    );
    Ok(ExitCode::SUCCESS)
}
