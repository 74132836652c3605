//! The `atelier` command line: `render`, `check`, `watch`, `bench`, `compare` and `ci` (`edit`
//! arrives with the editor). Every failure prints what, where and why, and exits non-zero.

use crate::compile::{self, Tier};
use crate::graph::SocketRef;
use crate::project::{LoadedGraph, Project};
use crate::render::{RenderRequest, Renderer};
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

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a graph to an image (PNG: 8-bit sRGB, EXR: 32-bit float, by extension).
    Render {
        /// The graph; may be left out with --preset (the preset names its graph).
        graph: Option<PathBuf>,
        /// Style preset: a name from assets/presets/ or a preset file; sets the graph's exposed
        /// parameters (and the graph, when GRAPH is left out).
        #[arg(long)]
        preset: Option<String>,
        /// glTF scene to render instead of the graph's own.
        #[arg(long)]
        scene: Option<PathBuf>,
        #[command(flatten)]
        frame: FrameArgs,
        /// Render this socket instead of the graph's output (NODE.SOCKET).
        #[arg(long, value_parser = SocketRef::parse, conflicts_with = "all_targets")]
        target: Option<SocketRef>,
        /// Write every target the graph computes as the layers of one multi-layer EXR
        /// (linear float, layers named NODE.SOCKET), for compositing.
        #[arg(long)]
        all_targets: bool,
        /// Render an image sequence of the scene's glTF animation: frames FIRST..LAST
        /// (inclusive), each at time frame / fps; the output names each frame with a run of #
        /// (out_####.png). Frames depend only on their number, so a farm can split the range.
        #[arg(long, value_parser = crate::sequence::FrameRange::parse)]
        frames: Option<crate::sequence::FrameRange>,
        /// Frames per second of --frames.
        #[arg(long, default_value_t = 24.0, value_parser = parse_fps)]
        fps: f32,
        /// The output image; with --frames, a pattern such as out_####.png.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// Load, type-check and compile graphs and validate every shader, without rendering.
    Check {
        #[arg(required = true)]
        graphs: Vec<PathBuf>,
        /// Print the pass list, culled nodes and memory figures.
        #[arg(long)]
        plan: bool,
        /// Print the plan of each graph as one JSON object per line.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        frame: FrameArgs,
    },
    /// Open the node editor on a graph (default: graphs/watercolor.ron of the project in the
    /// current folder). Needs a display (X11).
    Edit {
        graph: Option<PathBuf>,
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Viewport render size, WxH.
        #[arg(long, default_value = "512x288", value_parser = parse_size)]
        size: (u32, u32),
        /// Quality tier of the viewport: draft, preview, final or reference.
        #[arg(long, default_value = "preview")]
        quality: Tier,
    },
    /// Render a graph, then re-render on every change of its shaders, node kinds, graph or
    /// assets, printing one line per reload (or the error; the last good version keeps
    /// rendering).
    Watch {
        graph: PathBuf,
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
        #[arg(long, value_parser = SocketRef::parse)]
        target: Option<SocketRef>,
        #[arg(long)]
        scene: Option<PathBuf>,
        #[command(flatten)]
        frame: FrameArgs,
        /// Stop after this many reloads (for scripts and tests); default: until interrupted.
        #[arg(long)]
        max_reloads: Option<u64>,
    },
    /// Measure a graph: frame and per-pass times, memory with and without target reuse, and
    /// cost ratios; `--tradeoff` renders every quality tier and compares it with `reference`.
    Bench {
        graph: PathBuf,
        #[command(flatten)]
        frame: FrameArgs,
        #[arg(long, value_parser = SocketRef::parse)]
        target: Option<SocketRef>,
        /// Timed frames (after the warm-up).
        #[arg(long, default_value_t = 20)]
        frames: usize,
        #[arg(long, default_value_t = 3)]
        warmup: usize,
        /// Render every tier, time it and compare it with `reference` (FLIP, PSNR).
        #[arg(long)]
        tradeoff: bool,
        /// With --tradeoff: write tradeoff.md, tradeoff.csv and tradeoff.png (time against
        /// error) here.
        #[arg(short = 'o', long = "output")]
        output: Option<PathBuf>,
        /// Print JSON instead of Markdown.
        #[arg(long)]
        json: bool,
    },
    /// Compare a test image with a reference: FLIP mean and 99th percentile, PSNR. Exit 0
    /// within the thresholds, 1 over them, 2 on bad input.
    Compare {
        reference: PathBuf,
        test: PathBuf,
        #[arg(long, default_value_t = crate::ci::DEFAULT_MAX_MEAN_FLIP)]
        max_mean_flip: f32,
        #[arg(long, default_value_t = crate::ci::DEFAULT_MAX_P99_FLIP)]
        max_p99_flip: f32,
        /// Write the FLIP error heat map here (PNG).
        #[arg(long)]
        diff: Option<PathBuf>,
    },
    /// Render every case of a manifest and compare it with its reference image. Exit 0 when
    /// every case passes, 1 when a case failed, 2 on bad input (nothing compared).
    Ci {
        manifest: PathBuf,
        /// Approve the new look: rewrite the references of failing or missing cases.
        #[arg(long)]
        update: bool,
        /// Write summary.md, junit.xml and the images of failing cases here.
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Print the look measures of a stylized render (docs/look-measures.md) over the object
    /// pixels of its depth target. Exit 1 when a file cannot be read or the files do not go
    /// together, 2 on bad arguments.
    Look {
        /// The render: an 8-bit sRGB PNG.
        image: PathBuf,
        /// Its depth target: `atelier render GRAPH --target scene.depth -o DEPTH.exr`.
        #[arg(long)]
        depth: PathBuf,
        /// Print one JSON object instead of a `name=value` line.
        #[arg(long)]
        json: bool,
        /// Paper colour R,G,B (8-bit sRGB): also report the share of object pixels that are
        /// exactly this colour.
        #[arg(long, value_parser = parse_paper)]
        paper: Option<[u8; 3]>,
        /// Another render of the same scene: also report the mean absolute difference over
        /// the object pixels (in [0, 1]; 4/255 ≈ 0.0157).
        #[arg(long)]
        against: Option<PathBuf>,
    },
}

/// A failure with the exit status it maps to.
pub struct Failure {
    pub code: u8,
    pub message: String,
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure { code: 1, message }
    }
}

fn bad_input(message: String) -> Failure {
    Failure { code: 2, message }
}

fn edit_cmd(cli_project: &Option<PathBuf>, cmd: &Command) -> Result<(), String> {
    let Command::Edit {
        graph,
        scene,
        size,
        quality,
    } = cmd
    else {
        return Err("internal: not an edit command".to_string());
    };
    let root = match (cli_project, graph) {
        (Some(p), _) => p.clone(),
        (None, Some(g)) => Project::discover(g)?.root,
        (None, None) => Project::discover(Path::new("."))?.root,
    };
    let graph = match graph {
        Some(g) => g.clone(),
        None => {
            let watercolor = root.join("graphs/watercolor.ron");
            if watercolor.exists() {
                watercolor
            } else {
                root.join("graphs/framework.ron")
            }
        }
    };
    if !graph.exists() {
        return Err(format!("{}: graph file does not exist", graph.display()));
    }
    if size.0 == 0 || size.1 == 0 || size.0 > 8192 || size.1 > 8192 {
        return Err(format!(
            "--size {}x{}: the viewport renders 1..=8192 pixels a side",
            size.0, size.1
        ));
    }
    let mut options = crate::editor::EditorOptions::new(root, graph);
    options.scene = scene.clone();
    options.size = *size;
    options.tier = *quality;
    if let Some(dir) = std::env::var_os("ATELIER_RECOVERY_DIR") {
        options.recovery_dir = Some(PathBuf::from(dir));
    }
    crate::editor::run(options)
}

fn watch_cmd(cli_project: &Option<PathBuf>, cmd: &Command) -> Result<ExitCode, Failure> {
    let Command::Watch {
        graph,
        output,
        target,
        scene,
        frame,
        max_reloads,
    } = cmd
    else {
        return Err("internal: not a watch command".to_string().into());
    };
    let (size, quality) = (&frame.size, &frame.quality);
    crate::image_io::check_output_path(output).map_err(|e| e.to_string())?;
    if !graph.exists() {
        return Err(format!("{}: graph file does not exist", graph.display()).into());
    }
    let root = match cli_project {
        Some(p) => p.clone(),
        None => Project::discover(graph)?.root,
    };
    let mut session = crate::reload::LiveSession::open(&root, graph, scene.clone())?;
    session.ignore_own_output(output);
    let request = RenderRequest {
        width: size.0,
        height: size.1,
        tier: *quality,
        target: target.clone(),
        scene: session.scene.clone(),
        ..Default::default()
    };
    let mut renderer = Renderer::new_headless().map_err(|e| e.to_string())?;
    let render_once = |session: &crate::reload::LiveSession,
                       renderer: &mut Renderer|
     -> Result<f64, String> {
        let start = std::time::Instant::now();
        let r = renderer
            .render(&session.project, &session.graph, &request)
            .map_err(|e| e.to_string())?;
        crate::image_io::write_image(output, &r.image, r.socket_type).map_err(|e| e.to_string())?;
        Ok(start.elapsed().as_secs_f64() * 1e3)
    };
    for e in &session.project.registry.errors {
        println!("error: {e}");
    }
    match render_once(&session, &mut renderer) {
        Ok(ms) => println!(
            "rendered {} in {ms:.1} ms → {}",
            graph.display(),
            output.display()
        ),
        Err(e) => println!("error: {e}"),
    }
    println!(
        "watching {} on {} (Ctrl+C to stop)",
        root.display(),
        renderer.ctx.adapter_name()
    );
    let mut reloads = 0u64;
    while max_reloads.is_none_or(|m| reloads < m) {
        let changed = session.wait(std::time::Duration::from_secs(3600))?;
        if changed.is_empty() {
            continue;
        }
        let start = std::time::Instant::now();
        let report = session.apply(&changed, &mut renderer);
        reloads += 1;
        for e in &report.errors {
            for (i, line) in e.lines().enumerate() {
                if i == 0 {
                    println!("error: {line} (keeping the last good version)");
                } else {
                    println!("{line}");
                }
            }
        }
        let summary = report.summary(&session.project.root);
        if report.needs_render() {
            match render_once(&session, &mut renderer) {
                Ok(ms) => println!(
                    "reload: {summary}; rendered in {ms:.1} ms ({:.1} ms since the change was seen) → {}",
                    start.elapsed().as_secs_f64() * 1e3,
                    output.display()
                ),
                Err(e) => {
                    println!("reload: {summary}; render failed, keeping the previous image: {e}")
                }
            }
        } else {
            println!("reload: {summary}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn bench_cmd(cli_project: &Option<PathBuf>, cmd: &Command) -> Result<ExitCode, Failure> {
    let Command::Bench {
        graph,
        frame,
        target,
        frames,
        warmup,
        tradeoff,
        output,
        json,
    } = cmd
    else {
        return Err("internal: not a bench command".to_string().into());
    };
    let (size, quality) = (&frame.size, &frame.quality);
    if *frames == 0 || *frames > 100_000 || *warmup > 100_000 {
        return Err("--frames must be 1..=100000 and --warmup at most 100000"
            .to_string()
            .into());
    }
    let project = open_project(cli_project, graph)?;
    let loaded = load(&project, graph)?;
    let mut renderer = Renderer::new_headless().map_err(|e| e.to_string())?;
    if *tradeoff {
        let results = crate::bench::tradeoff(
            &mut renderer,
            &project,
            &loaded,
            size.0,
            size.1,
            *warmup,
            *frames,
        )?;
        let md = crate::bench::tradeoff_markdown(
            &graph.display().to_string(),
            &renderer.ctx.adapter_name(),
            size.0,
            size.1,
            &results,
        );
        let csv = crate::bench::tradeoff_csv(&results);
        if let Some(dir) = output {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("{}: cannot create folder: {e}", dir.display()))?;
            let plot = crate::bench::tradeoff_plot(
                &format!(
                    "{} at {}x{}: time against error per tier",
                    graph.display(),
                    size.0,
                    size.1
                ),
                &results,
            )?;
            for (name, bytes) in [
                ("tradeoff.md", md.as_bytes()),
                ("tradeoff.csv", csv.as_bytes()),
                ("tradeoff.png", plot.as_slice()),
            ] {
                crate::graph::write_atomically(&dir.join(name), bytes)
                    .map_err(|e| format!("{}: {e}", dir.join(name).display()))?;
            }
        }
        if *json {
            println!(
                "{}",
                serde_json::to_string(&results).map_err(|e| e.to_string())?
            );
        } else {
            print!("{md}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    let options = crate::bench::BenchOptions {
        width: size.0,
        height: size.1,
        tier: *quality,
        warmup: *warmup,
        frames: *frames,
        target: target.clone(),
    };
    let report = crate::bench::bench(&mut renderer, &project, &loaded, &options)?;
    if *json {
        println!(
            "{}",
            serde_json::to_string(&report).map_err(|e| e.to_string())?
        );
    } else {
        print!("{}", report.markdown());
    }
    Ok(ExitCode::SUCCESS)
}

fn compare_cmd(cmd: &Command) -> Result<ExitCode, Failure> {
    let Command::Compare {
        reference,
        test,
        max_mean_flip,
        max_p99_flip,
        diff,
    } = cmd
    else {
        return Err("internal: not a compare command".to_string().into());
    };
    if !(max_mean_flip.is_finite() && max_p99_flip.is_finite()) {
        return Err(bad_input("thresholds must be finite numbers".to_string()));
    }
    if let Some(d) = diff {
        crate::image_io::check_output_path(d).map_err(|e| bad_input(e.to_string()))?;
    }
    let (r, rw, rh) = crate::compare::read_rgb8(reference).map_err(|e| bad_input(e.to_string()))?;
    let (t, tw, th) = crate::compare::read_rgb8(test).map_err(|e| bad_input(e.to_string()))?;
    let c = crate::compare::compare_rgb8(&r, &t, (rw, rh), (tw, th)).map_err(|e| {
        bad_input(format!(
            "{} vs {}: {e}",
            reference.display(),
            test.display()
        ))
    })?;
    if let Some(d) = diff {
        crate::compare::write_rgb_png(d, &crate::compare::heatmap(&c), c.width, c.height)
            .map_err(bad_input)?;
    }
    let within = c.mean_flip <= *max_mean_flip && c.p99_flip <= *max_p99_flip;
    println!(
        "mean FLIP {:.4} (max {max_mean_flip}), p99 FLIP {:.4} (max {max_p99_flip}), PSNR {:.2} dB: {}",
        c.mean_flip,
        c.p99_flip,
        c.psnr,
        if within {
            "within thresholds"
        } else {
            "OVER THRESHOLD"
        }
    );
    Ok(if within {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `atelier ci`. Exit 0: every case matched (or `--update` approved it); 1: the run completed
/// and a case failed (over a threshold, no reference yet, the graph did not compile or
/// render); 2: nothing was compared because the invocation is wrong (arguments, manifest, the
/// files and values it names, no project, no Vulkan adapter, report folder not writable).
fn ci_cmd(cli_project: &Option<PathBuf>, cmd: &Command) -> Result<ExitCode, Failure> {
    let Command::Ci {
        manifest,
        update,
        report,
    } = cmd
    else {
        return Err("internal: not a ci command".to_string().into());
    };
    use std::io::IsTerminal;
    let interactive = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
    let options = crate::ci::RunOptions {
        update: *update,
        progress_bar: interactive,
        verbose: true,
        project: cli_project.clone(),
    };
    // Bad input (exit 2) is found before the GPU opens: the manifest, and every file, target
    // and exposed value its cases name.
    let prepared = crate::ci::prepare(manifest, &options).map_err(bad_input)?;
    let mut renderer = Renderer::new_headless().map_err(|e| bad_input(e.to_string()))?;
    let results = crate::ci::run_prepared(&prepared, &mut renderer, &options);
    if let Some(dir) = report {
        crate::ci::write_report(dir, manifest, &results).map_err(bad_input)?;
    }
    let failed: Vec<&crate::ci::CaseResult> = results.iter().filter(|r| !r.passed()).collect();
    if interactive {
        for r in &results {
            eprintln!("{}", r.line());
        }
    }
    eprintln!(
        "{} case(s): {} passed, {} failed on {}{}",
        results.len(),
        results.len() - failed.len(),
        failed.len(),
        renderer.ctx.adapter_name(),
        report
            .as_ref()
            .map(|d| format!("; report in {}", d.display()))
            .unwrap_or_default()
    );
    Ok(if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Parses `WxH`.
fn parse_fps(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(f) if f.is_finite() && f > 0.0 && f <= 1000.0 => Ok(f),
        _ => Err(format!(
            "`{text}` is not a frame rate; use a number of frames per second in (0, 1000]"
        )),
    }
}

pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not a size; use WxH, e.g. 1280x720"))?;
    let parse = |s: &str| {
        s.trim().parse::<u32>().map_err(|_| {
            format!("`{text}` is not a size; use WxH with whole numbers, e.g. 1280x720")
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

fn open_project(explicit: &Option<PathBuf>, graph: &Path) -> Result<Project, String> {
    match explicit {
        Some(p) => Project::open(p),
        None => Project::discover(graph),
    }
}

fn registry_notes(project: &Project) -> String {
    if project.registry.errors.is_empty() {
        return String::new();
    }
    let mut s = format!(
        "\nnote: {} node kind problem(s) in the project:",
        project.registry.errors.len()
    );
    for e in &project.registry.errors {
        s.push_str(&format!("\n  {e}"));
    }
    s
}

fn load(project: &Project, path: &Path) -> Result<LoadedGraph, String> {
    if !path.exists() {
        return Err(format!("{}: graph file does not exist", path.display()));
    }
    project.load_graph(path).map_err(|e| e.to_string())
}

fn render(cli_project: &Option<PathBuf>, cmd: &Command) -> Result<(), String> {
    let Command::Render {
        graph,
        preset,
        scene,
        frame,
        target,
        all_targets,
        frames,
        fps,
        output,
    } = cmd
    else {
        return Err("internal: not a render command".to_string());
    };
    let (size, quality) = (&frame.size, &frame.quality);
    crate::image_io::check_output_path(output).map_err(|e| e.to_string())?;
    if frames.is_some() {
        crate::sequence::check_pattern(output)?;
    }
    if *all_targets
        && !output
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"))
    {
        return Err(format!(
            "{}: --all-targets writes the layers of one multi-layer EXR; name a .exr file",
            output.display()
        ));
    }
    // The project: above the graph, else above the current folder (a preset alone).
    let anchor = graph.clone().unwrap_or_else(|| PathBuf::from("."));
    let project = open_project(cli_project, &anchor)?;
    let preset = match preset {
        Some(name) => Some(crate::preset::find(&project.root, name)?),
        None => None,
    };
    let graph_path = match (graph, &preset) {
        (Some(g), _) => g.clone(),
        (None, Some((file, p))) => p
            .graph_path(file)
            .ok_or_else(|| format!("{}: the preset names no graph; give GRAPH", file.display()))?,
        (None, None) => return Err("give a GRAPH to render, or --preset NAME".to_string()),
    };
    let loaded = load(&project, &graph_path)?;
    // `exists`, not `is_file`: a folder or FIFO is refused by the loader as what it is.
    if let Some(s) = scene
        && !s.exists()
    {
        return Err(format!("{}: scene file does not exist", s.display()));
    }
    let request = RenderRequest {
        width: size.0,
        height: size.1,
        tier: *quality,
        target: target.clone(),
        scene: scene.clone(),
        exposed: preset
            .as_ref()
            .map(|(_, p)| p.values.clone())
            .unwrap_or_default(),
        ..Default::default()
    };
    let mut renderer = Renderer::new_headless().map_err(|e| e.to_string())?;
    // Compile before anything is written so that graph errors leave no output behind.
    renderer
        .compile(&project, &loaded, &request)
        .map_err(|e| format!("{e}{}", registry_notes(&project)))?;
    if let Some(range) = frames {
        return render_sequence(
            &mut renderer,
            &project,
            &loaded,
            request,
            *range,
            *fps,
            output,
            *all_targets,
        );
    }
    let rendered = match render_to(
        &mut renderer,
        &project,
        &loaded,
        &request,
        output,
        *all_targets,
    )? {
        Written::Layers(names) => {
            eprintln!(
                "wrote {} ({} layers: {})",
                output.display(),
                names.len(),
                names.join(", ")
            );
            return Ok(());
        }
        Written::Image(rendered) => rendered,
    };
    for w in &renderer.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!(
        "rendered {} ({}) at {}x{} [{}] on {} in {:.1} ms: {} pass(es), {} culled → {}",
        loaded.path.display(),
        rendered
            .plan
            .outputs
            .first()
            .map(|o| o.socket.clone())
            .unwrap_or_default(),
        size.0,
        size.1,
        quality,
        renderer.ctx.adapter_name(),
        rendered.stats.total_ms,
        rendered.plan.passes.len(),
        rendered.plan.culled.len(),
        output.display()
    );
    Ok(())
}

/// What [`render_to`] wrote.
enum Written {
    /// A multi-layer EXR, with its layer names.
    Layers(Vec<String>),
    Image(Box<crate::render::Rendered>),
}

/// Renders the request and writes it to `path`: every target as the layers of one EXR, or
/// the request's output as an image.
fn render_to(
    renderer: &mut Renderer,
    project: &Project,
    loaded: &LoadedGraph,
    request: &RenderRequest,
    path: &Path,
    all_targets: bool,
) -> Result<Written, String> {
    if all_targets {
        let targets = renderer
            .render_all_targets(project, loaded, request)
            .map_err(|e| format!("{e}{}", registry_notes(project)))?;
        crate::image_io::write_multilayer_exr(path, &targets).map_err(|e| e.to_string())?;
        return Ok(Written::Layers(
            targets.into_iter().map(|t| t.name).collect(),
        ));
    }
    let rendered = renderer
        .render(project, loaded, request)
        .map_err(|e| format!("{e}{}", registry_notes(project)))?;
    crate::image_io::write_image(path, &rendered.image, rendered.socket_type)
        .map_err(|e| e.to_string())?;
    Ok(Written::Image(Box::new(rendered)))
}

/// `render --frames`: one image (or multi-layer EXR) per frame, each written atomically, with
/// a progress bar on a terminal. A failing frame stops the sequence and names the frame; the
/// frames before it are complete files.
#[allow(clippy::too_many_arguments)]
fn render_sequence(
    renderer: &mut Renderer,
    project: &Project,
    loaded: &LoadedGraph,
    mut request: RenderRequest,
    range: crate::sequence::FrameRange,
    fps: f32,
    pattern: &Path,
    all_targets: bool,
) -> Result<(), String> {
    let bar = indicatif::ProgressBar::new(u64::from(range.len()));
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} frames, {eta} left {msg}")
    {
        bar.set_style(style);
    }
    let started = std::time::Instant::now();
    for frame in range.frames() {
        let path = crate::sequence::frame_path(pattern, frame);
        request.time = crate::sequence::time_of(frame, fps);
        render_to(renderer, project, loaded, &request, &path, all_targets)
            .map_err(|e| format!("frame {frame} ({}): {e}", path.display()))?;
        bar.set_message(path.display().to_string());
        bar.inc(1);
    }
    bar.finish_and_clear();
    for w in &renderer.warnings {
        eprintln!("warning: {w}");
    }
    let scene_note = match request.scene.clone().or_else(|| loaded.scene_path()) {
        Some(scene) => match renderer.scene_duration(&scene) {
            Some(d) if d > 0.0 => format!("animation {d:.2} s"),
            Some(_) => "the scene is not animated: every frame is the same image".to_string(),
            None => "no scene".to_string(),
        },
        None => "no scene".to_string(),
    };
    eprintln!(
        "rendered frames {}..{} of {} at {} fps ({scene_note}) at {}x{} [{}] on {} in {:.1} s → {} .. {}",
        range.first,
        range.last,
        loaded.path.display(),
        fps,
        request.width,
        request.height,
        request.tier,
        renderer.ctx.adapter_name(),
        started.elapsed().as_secs_f64(),
        crate::sequence::frame_path(pattern, range.first).display(),
        crate::sequence::frame_path(pattern, range.last).display(),
    );
    Ok(())
}

fn check(cli_project: &Option<PathBuf>, cmd: &Command) -> Result<(), String> {
    let Command::Check {
        graphs,
        plan,
        json,
        frame,
    } = cmd
    else {
        return Err("internal: not a check command".to_string());
    };
    let (size, quality) = (&frame.size, &frame.quality);
    let mut failures = Vec::new();
    let mut checked_registries: Vec<PathBuf> = Vec::new();
    // Problems of the projects' node kinds, reported after the graphs' own.
    let mut kind_problems = Vec::new();
    let mut failed_kinds: Vec<String> = Vec::new();
    let mut graphs_ok = 0usize;
    for path in graphs {
        let project = match open_project(cli_project, path) {
            Ok(p) => p,
            Err(e) => {
                failures.push(e);
                continue;
            }
        };
        // Every shader of the project is validated once, whether a graph uses it or not.
        if !checked_registries.contains(&project.root) {
            checked_registries.push(project.root.clone());
            for e in &project.registry.errors {
                kind_problems.push(e.to_string());
            }
            failed_kinds.extend(
                project
                    .registry
                    .failed_kinds()
                    .into_iter()
                    .map(|k| format!("`{k}`")),
            );
        }
        let loaded = match load(&project, path) {
            Ok(g) => g,
            Err(e) => {
                failures.push(e);
                continue;
            }
        };
        let request = compile::Request {
            tier: *quality,
            width: size.0,
            height: size.1,
            ..Default::default()
        };
        match compile::compile(&loaded.graph, &project.registry, &request) {
            Ok(mut p) => {
                // Distances that follow the scene, as the graph's own camera sees it.
                crate::render::resolve_scene_on_cpu(&loaded, None, 0.0, &mut p);
                let variant = scene_variant(&loaded, &p);
                if *json {
                    let mut value = serde_json::to_value(&p).map_err(|e| e.to_string())?;
                    if let Some(obj) = value.as_object_mut() {
                        obj.insert(
                            "graph".to_string(),
                            serde_json::json!(path.display().to_string()),
                        );
                        if let Some(v) = &variant {
                            obj.insert("scene_variant".to_string(), serde_json::json!(v));
                        }
                    }
                    println!("{value}");
                } else if *plan {
                    println!("{}:", path.display());
                    print!("{}", p.describe());
                    if let Some(v) = &variant {
                        println!("scene variant: {v}");
                    }
                } else {
                    println!(
                        "ok: {} ({} pass(es), {} culled, {} bytes of targets)",
                        path.display(),
                        p.passes.len(),
                        p.culled.len(),
                        p.memory_bytes
                    );
                }
                graphs_ok += 1;
            }
            Err(errors) => failures.push(format!("{}: {errors}", path.display())),
        }
    }
    if failures.is_empty() && kind_problems.is_empty() {
        return Ok(());
    }
    // `check` validates the whole project, so a broken kind fails it even when no graph given
    // uses that kind: say so, or an `ok` line followed by exit 1 reads as a contradiction.
    let mut summary = format!("check: {graphs_ok} of {} graph(s) ok", graphs.len());
    if !kind_problems.is_empty() {
        let which = if failed_kinds.is_empty() {
            String::new()
        } else {
            format!(" (kinds {})", failed_kinds.join(", "))
        };
        summary.push_str(&format!(
            "; the project has {} node kind problem(s){which}: `atelier check` validates every node kind and shader of the project, used by these graphs or not, and exits 1 until they load",
            kind_problems.len()
        ));
    }
    failures.extend(kind_problems);
    failures.push(summary);
    Err(failures.join("\n"))
}

/// The scene shader variant a plan's scene passes would run (read from the graph's scene file
/// on the CPU): its feature key, or why the scene cannot be read. `None` without scene passes.
fn scene_variant(graph: &LoadedGraph, plan: &compile::Plan) -> Option<String> {
    if !plan
        .passes
        .iter()
        .any(|p| matches!(p.op, compile::PassOp::Scene { .. }))
    {
        return None;
    }
    let path = graph.scene_path()?;
    Some(match crate::scene::load(&path) {
        Ok(scene) => crate::scene::variant::SceneFeatures::of(&scene).key(),
        Err(e) => format!("unknown ({e})"),
    })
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
    let result: Result<ExitCode, Failure> = match &cli.command {
        c @ Command::Render { .. } => render(&cli.project, c)
            .map(|()| ExitCode::SUCCESS)
            .map_err(Failure::from),
        c @ Command::Check { .. } => check(&cli.project, c)
            .map(|()| ExitCode::SUCCESS)
            .map_err(Failure::from),
        c @ Command::Watch { .. } => watch_cmd(&cli.project, c),
        c @ Command::Edit { .. } => edit_cmd(&cli.project, c)
            .map(|()| ExitCode::SUCCESS)
            .map_err(Failure::from),
        c @ Command::Bench { .. } => bench_cmd(&cli.project, c),
        c @ Command::Compare { .. } => compare_cmd(c),
        c @ Command::Ci { .. } => ci_cmd(&cli.project, c),
        c @ Command::Look { .. } => look_cmd(c),
    };
    match result {
        Ok(code) => code,
        Err(Failure { code, message }) => {
            for line in message.lines() {
                // Continuation lines (the offending source line of a shader) stay indented.
                if line.starts_with(' ') {
                    eprintln!("{line}");
                } else {
                    eprintln!("error: {line}");
                }
            }
            ExitCode::from(code)
        }
    }
}

/// Parses `R,G,B` with 8-bit components.
fn parse_paper(text: &str) -> Result<[u8; 3], String> {
    let parts: Vec<Result<u8, _>> = text.split(',').map(|c| c.trim().parse::<u8>()).collect();
    match parts.as_slice() {
        [Ok(r), Ok(g), Ok(b)] => Ok([*r, *g, *b]),
        _ => Err(format!(
            "`{text}` is not a paper colour; use R,G,B with 8-bit values 0..=255, e.g. 255,255,255"
        )),
    }
}

/// `atelier look`: the look measures of a render, as one `name=value` line or JSON.
fn look_cmd(cmd: &Command) -> Result<ExitCode, Failure> {
    let Command::Look {
        image,
        depth,
        json,
        paper,
        against,
    } = cmd
    else {
        return Err("internal: not a look command".to_string().into());
    };
    use crate::look::{self, LookError};
    // Read errors name their file; the others say which pair of files does not go together.
    let named = |e: LookError, files: &str| match e {
        LookError::Read { .. } => e.to_string(),
        LookError::NoObjectPixels { .. } => format!("{}: {e}", depth.display()),
        _ => format!("{files}: {e}"),
    };
    let pair = |other: &Path| format!("{} with {}", other.display(), depth.display());
    let depth_map = look::DepthMap::read(depth).map_err(|e| named(e, ""))?;
    let mask = look::ObjectMask::from_depth(&depth_map).map_err(|e| named(e, ""))?;
    let rgb = look::read_rgb8(image).map_err(|e| named(e, ""))?;
    let measures = look::measure(&rgb, &mask, *paper).map_err(|e| named(e, &pair(image)))?;
    let difference = match against {
        Some(other) => {
            let other_rgb = look::read_rgb8(other).map_err(|e| named(e, ""))?;
            Some(
                look::mean_object_difference(&rgb, &other_rgb, &mask)
                    .map_err(|e| named(e, &pair(other)))?,
            )
        }
        None => None,
    };
    let mut fields = measures.fields();
    if let Some(d) = difference {
        fields.push(("mean_object_diff", d));
    }
    if *json {
        let mut obj = serde_json::Map::new();
        obj.insert("image".into(), image.display().to_string().into());
        obj.insert("depth".into(), depth.display().to_string().into());
        for (name, value) in &fields {
            obj.insert((*name).into(), (*value).into());
        }
        println!("{}", serde_json::Value::Object(obj));
    } else {
        let line: Vec<String> = fields
            .iter()
            .map(|(name, value)| match *name {
                // A difference of a few 8-bit levels needs the fourth decimal.
                "mean_object_diff" => format!("{name}={value:.4}"),
                _ => format!("{name}={value:.3}"),
            })
            .collect();
        println!("{}", line.join(" "));
    }
    Ok(ExitCode::SUCCESS)
}
