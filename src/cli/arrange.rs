//! `atelier arrange`: lays a graph file out for the editor (layers, fewest crossings, wrapped to
//! fit a view of the given aspect) and saves it atomically. Only node and frame positions
//! change; what renders is the same graph.

use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `atelier arrange`.
#[derive(clap::Args, Debug)]
pub struct ArrangeArgs {
    graphs: Vec<PathBuf>,
    /// Width / height of the view to fit (the editor's canvas is about 0.7 to 1.6).
    #[arg(long, default_value_t = 1.0, value_parser = parse_aspect)]
    aspect: f32,
}

fn parse_aspect(text: &str) -> Result<f32, String> {
    match text.parse::<f32>() {
        Ok(a) if a.is_finite() && (0.05..=20.0).contains(&a) => Ok(a),
        _ => Err(format!(
            "`{text}`: give the view's width / height, a number from 0.05 to 20"
        )),
    }
}

pub(super) fn run(args: &ArrangeArgs) -> anyhow::Result<ExitCode> {
    if args.graphs.is_empty() {
        anyhow::bail!("name the graph files to arrange");
    }
    for path in &args.graphs {
        let mut graph = crate::graph::load(path)?;
        crate::graph::layout::arrange_in(&mut graph, args.aspect);
        crate::graph::save(&graph, path)?;
        println!(
            "arranged {} ({} nodes) for a view of aspect {}",
            path.display(),
            graph.nodes.len(),
            args.aspect
        );
    }
    Ok(ExitCode::SUCCESS)
}
