//! The `atelier` command line: `render`, `check`, `edit`, `watch`, `bench`, `compare`, `ci`
//! and `look`, one file per subcommand with its own argument struct. This file holds the
//! parser, the dispatch and the one place where an error becomes an exit status; every failure
//! prints what, where and why, and exits non-zero.

mod arrange;
mod bench;
mod check;
mod ci;
mod compare;
mod edit;
mod look;
mod new_kind;
mod render;
mod watch;

pub use arrange::ArrangeArgs;
pub use bench::BenchArgs;
pub use check::CheckArgs;
pub use ci::CiArgs;
pub use compare::CompareArgs;
pub use edit::EditArgs;
pub use look::LookArgs;
pub use new_kind::NewKindArgs;
pub use render::RenderArgs;
pub use watch::WatchArgs;

use crate::compile::{self, Tier};
use crate::project::{LoadedGraph, Project};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "atelier",
    version,
    about = "Node-based stylization graphs (watercolor, oil, charcoal) rendered with wgpu"
)]
pub struct Cli {
    /// Project folder (holding nodes/ and shaders/); default: found above the graph file.
    #[arg(long, global = true)]
    pub project: Option<PathBuf>,
    #[command(subcommand)]
    pub command: Command,
}

/// Size and quality tier of a render.
#[derive(clap::Args, Debug, Clone)]
pub struct FrameArgs {
    /// Output size, WxH.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Quality tier: draft, preview, final or reference.
    #[arg(long, default_value = "final")]
    pub quality: Tier,
}

// The variants' doc comments are the subcommands' help (they take precedence over the doc
// comments of the argument structs).
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a graph to an image (PNG: 8-bit sRGB, EXR: 32-bit float, by extension).
    Render(RenderArgs),
    /// Load, type-check and compile graphs and validate every shader, without rendering.
    Check(CheckArgs),
    /// Open the node editor on a graph (default: graphs/watercolor.ron of the project in the
    /// current folder). Needs a display (X11).
    Edit(EditArgs),
    /// Render a graph, then re-render on every change of its shaders, node kinds, graph or
    /// assets, printing one line per reload (or the error; the last good version keeps
    /// rendering).
    Watch(WatchArgs),
    /// Measure a graph: frame and per-pass times, memory with and without target reuse, and
    /// cost ratios; `--tradeoff` renders every quality tier and compares it with `reference`.
    Bench(BenchArgs),
    /// Compare a test image with a reference: FLIP mean and 99th percentile, PSNR. Exit 0
    /// within the thresholds, 1 over them, 2 on bad input.
    Compare(CompareArgs),
    /// Render every case of a manifest and compare it with its reference image. Exit 0 when
    /// every case passes, 1 when a case failed, 2 on bad input (nothing compared).
    Ci(CiArgs),
    /// Print the look measures of a stylized render (docs/look-measures.md) over the object
    /// pixels of its depth target. Exit 1 when a file cannot be read or the files do not go
    /// together, 2 on bad arguments.
    Look(LookArgs),
    /// Lay graph files out for the editor: layers from the sources, few crossings, wrapped
    /// into bands that fit a view of `--aspect`; saves each atomically (positions only).
    Arrange(ArrangeArgs),
    /// Write a new node kind: `nodes/FOLDER/NAME.ron` and `shaders/FOLDER/NAME.wgsl` from its
    /// sockets and parameters, a pass that loads and renders as it is (then edit both).
    NewKind(NewKindArgs),
}

/// Bad input of `compare` and `ci`: nothing was compared, so the exit status is 2 (every other
/// failure exits 1).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct BadInput(String);

/// Marks an error as bad input (exit status 2).
fn bad_input(message: impl std::fmt::Display) -> anyhow::Error {
    BadInput(message.to_string()).into()
}

/// Runs the CLI; the binary's `main` is only this call.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match dispatch(&cli) {
        Ok(code) => code,
        Err(error) => report(&error),
    }
}

fn dispatch(cli: &Cli) -> anyhow::Result<ExitCode> {
    let project = cli.project.as_deref();
    match &cli.command {
        Command::Render(args) => render::run(project, args),
        Command::Check(args) => check::run(project, args),
        Command::Edit(args) => edit::run(project, args),
        Command::Watch(args) => watch::run(project, args),
        Command::Bench(args) => bench::run(project, args),
        Command::Compare(args) => compare::run(args),
        Command::Ci(args) => ci::run(project, args),
        Command::Look(args) => look::run(args),
        Command::Arrange(args) => arrange::run(args),
        Command::NewKind(args) => new_kind::run(project, args),
    }
}

/// Prints a failure, one `error:` line per line of its message, and gives its exit status.
fn report(error: &anyhow::Error) -> ExitCode {
    for line in error.to_string().lines() {
        // Continuation lines (the offending source line of a shader) stay indented.
        if line.starts_with(' ') {
            eprintln!("{line}");
        } else {
            eprintln!("error: {line}");
        }
    }
    ExitCode::from(if error.is::<BadInput>() { 2 } else { 1 })
}

/// Parses `WxH`.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not a size; use WxH, e.g. 1280x720"))?;
    let parse = |s: &str| {
        let s = s.trim();
        s.parse::<u32>().map_err(|_| {
            // All digits yet no u32: a whole number, only too large for any side.
            if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) {
                format!(
                    "size `{text}`: {s} is too large; each side must be 1..={}",
                    compile::MAX_SIZE
                )
            } else {
                format!("`{text}` is not a size; use WxH with whole numbers, e.g. 1280x720")
            }
        })
    };
    let (w, h) = (parse(w)?, parse(h)?);
    if w == 0 || h == 0 || w > compile::MAX_SIZE || h > compile::MAX_SIZE {
        return Err(format!(
            "size {w}x{h}: each side must be 1..={}",
            compile::MAX_SIZE
        ));
    }
    Ok((w, h))
}

/// The project `--project` names, else the one found above `graph`.
fn open_project(explicit: Option<&Path>, graph: &Path) -> Result<Project, String> {
    match explicit {
        Some(p) => Project::open(p),
        None => Project::discover(graph),
    }
    .map_err(|e| e.to_string())
}

/// The project's node kind problems, as a note after an error that they may explain.
fn registry_notes(project: &Project) -> String {
    let mut s = String::new();
    if !project.registry.errors.is_empty() {
        s = format!(
            "\nnote: {} node kind problem(s) in the project:",
            project.registry.errors.len()
        );
        for e in &project.registry.errors {
            s.push_str(&format!("\n  {e}"));
        }
    }
    if !project.groups.errors.is_empty() {
        s.push_str(&format!(
            "\nnote: {} group file problem(s) in the project:",
            project.groups.errors.len()
        ));
        for e in project.groups.errors.values() {
            s.push_str(&format!("\n  {e}"));
        }
    }
    s
}

/// Loads a graph of the project; a missing file, a folder or a FIFO is named as what it is.
fn load(project: &Project, path: &Path) -> Result<LoadedGraph, String> {
    if let Some(why) = crate::files::not_a_regular_file(path) {
        return Err(format!("{}: graph file {why}", path.display()));
    }
    project.load_graph(path).map_err(|e| e.to_string())
}
