//! `atelier ci`: every case of a manifest rendered and compared with its reference.

use super::bad_input;
use crate::render::Renderer;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `atelier ci`.
#[derive(clap::Args, Debug)]
pub struct CiArgs {
    manifest: PathBuf,
    /// Approve the new look: rewrite the references of failing or missing cases.
    #[arg(long)]
    update: bool,
    /// Write summary.md, junit.xml and the images of failing cases here.
    #[arg(long)]
    report: Option<PathBuf>,
}

/// Exit 0: every case matched (or `--update` approved it); 1: the run completed and a case
/// failed (over a threshold, no reference yet, the graph did not compile or render); 2:
/// nothing was compared because the invocation is wrong (arguments, manifest, the files and
/// values it names, no project, no Vulkan adapter, report folder not writable).
pub(super) fn run(project: Option<&Path>, args: &CiArgs) -> anyhow::Result<ExitCode> {
    use std::io::IsTerminal;
    let interactive = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
    let options = crate::ci::RunOptions {
        update: args.update,
        progress_bar: interactive,
        verbose: true,
        project: project.map(Path::to_path_buf),
    };
    // Bad input (exit 2) is found before the GPU opens: the manifest, and every file, target
    // and exposed value its cases name.
    let prepared = crate::ci::prepare(&args.manifest, &options).map_err(bad_input)?;
    let mut renderer = Renderer::new_headless().map_err(bad_input)?;
    let results = crate::ci::run_prepared(&prepared, &mut renderer, &options);
    if let Some(dir) = &args.report {
        crate::ci::write_report(dir, &args.manifest, &results).map_err(bad_input)?;
    }
    let failed = results.iter().filter(|r| !r.passed()).count();
    if interactive {
        for r in &results {
            eprintln!("{}", r.line());
        }
    }
    eprintln!(
        "{} case(s): {} passed, {failed} failed on {}{}",
        results.len(),
        results.len() - failed,
        renderer.ctx.adapter_name(),
        args.report
            .as_ref()
            .map(|d| format!("; report in {}", d.display()))
            .unwrap_or_default()
    );
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
