//! `atelier bench`: what a graph costs, measured — per-pass and frame times (GPU timestamps
//! where the adapter has them, else CPU time with a device wait), memory with and without
//! target reuse, and the ratios that stay meaningful on a noisy machine; `--tradeoff` renders
//! every quality tier and compares it with `reference` (FLIP, PSNR).

mod edit;

pub use edit::bench_edit;

use crate::compare;
use crate::compile::{Plan, Tier};
use crate::gpu::Timing;
use crate::graph::{Graph, Node, SocketRef};
use crate::project::{LoadedGraph, Project};
use crate::render::{RenderRequest, Renderer};
use serde::Serialize;
use std::time::Instant;

/// Median, minimum and maximum of a series, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    pub median_ms: f64,
    pub min_ms: f64,
    pub max_ms: f64,
}

impl Spread {
    pub fn of(mut samples: Vec<f64>) -> Spread {
        if samples.is_empty() {
            return Spread {
                median_ms: 0.0,
                min_ms: 0.0,
                max_ms: 0.0,
            };
        }
        samples.sort_by(f64::total_cmp);
        Spread {
            median_ms: samples[samples.len() / 2],
            min_ms: samples[0],
            max_ms: samples[samples.len() - 1],
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PassCost {
    pub pass: String,
    pub kind: String,
    pub time: Spread,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchReport {
    pub graph: String,
    pub adapter: String,
    pub width: u32,
    pub height: u32,
    pub tier: Tier,
    pub frames: usize,
    /// `gpu timestamps` or `cpu time with a device wait per pass`.
    pub pass_timing: String,
    pub frame: Spread,
    /// CPU time to record and submit one frame (no GPU wait), in steady state.
    pub encode: Spread,
    /// The recording part of `encode`, before the driver's submit.
    pub record: Spread,
    /// The timed frames submitted back to back with one wait at the end.
    pub throughput: Throughput,
    /// Bytes every pass reads and writes at this size, summed (`Plan::traffic`).
    pub traffic_bytes: u64,
    /// With `--bandwidth`: the time those bytes take at that bandwidth, and the measured
    /// throughput frame time over it.
    pub bandwidth_floor: Option<BandwidthFloor>,
    pub passes: Vec<PassCost>,
    pub memory_bytes: u64,
    pub memory_bytes_without_reuse: u64,
    /// memory_bytes / memory_bytes_without_reuse.
    pub memory_ratio: f64,
    /// One trivial full-screen pass (a `constant` writing one colour target) at the same size.
    pub trivial_pass: Spread,
    /// frame median / trivial pass median.
    pub frame_per_trivial_pass: f64,
    /// The intermediate target viewed (the scene's colour, else the first pass's output).
    pub intermediate: Option<String>,
    pub intermediate_frame: Option<Spread>,
    /// intermediate frame median / full frame median (culling at work).
    pub intermediate_ratio: Option<f64>,
}

/// Frames kept in flight: throughput, not latency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Throughput {
    pub frames: usize,
    pub wall_ms: f64,
    pub fps: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BandwidthFloor {
    pub gigabytes_per_second: f64,
    pub floor_ms: f64,
    /// Throughput frame time / floor.
    pub measured_over_floor: f64,
}

pub struct BenchOptions {
    pub width: u32,
    pub height: u32,
    pub tier: Tier,
    pub warmup: usize,
    pub frames: usize,
    pub target: Option<SocketRef>,
    /// Memory bandwidth (GB/s) to compute the plan's floor time with.
    pub bandwidth_gbps: Option<f64>,
}

fn frame_times(
    renderer: &mut Renderer,
    project: &Project,
    graph: &LoadedGraph,
    request: &RenderRequest,
    warmup: usize,
    frames: usize,
) -> Result<(Plan, FrameTimes), String> {
    let plan = renderer
        .compile(project, graph, request)
        .map_err(|e| e.to_string())?;
    let mut samples = Vec::with_capacity(frames);
    let mut encode = Vec::with_capacity(frames);
    let mut record = Vec::with_capacity(frames);
    for i in 0..warmup + frames {
        let t = Instant::now();
        let stats = renderer
            .execute(project, graph, request, &plan)
            .map_err(|e| e.to_string())?;
        if i >= warmup {
            samples.push(t.elapsed().as_secs_f64() * 1e3);
            encode.push(stats.encode_ms);
            record.push(stats.record_ms);
        }
    }
    Ok((
        plan,
        FrameTimes {
            frame: Spread::of(samples),
            encode: Spread::of(encode),
            record: Spread::of(record),
        },
    ))
}

/// A frame's wall time, its encode + submit time and the recording part of that.
struct FrameTimes {
    frame: Spread,
    encode: Spread,
    record: Spread,
}

/// Runs the benchmark of one graph.
pub fn bench(
    renderer: &mut Renderer,
    project: &Project,
    graph: &LoadedGraph,
    o: &BenchOptions,
) -> Result<BenchReport, String> {
    let frames = o.frames.max(1);
    let request = RenderRequest {
        width: o.width,
        height: o.height,
        tier: o.tier,
        target: o.target.clone(),
        ..Default::default()
    };
    let (plan, times) = frame_times(renderer, project, graph, &request, o.warmup, frames)?;
    let FrameTimes {
        frame,
        encode,
        record,
    } = times;
    let (passes, used_gpu) = pass_costs(renderer, project, graph, &request, &plan, frames)?;
    let in_flight = renderer
        .execute_in_flight(project, graph, &request, &plan, frames)
        .map_err(|e| e.to_string())?;
    let throughput = Throughput {
        frames,
        wall_ms: in_flight.total_ms,
        fps: frames as f64 / (in_flight.total_ms / 1e3).max(1e-9),
    };
    let traffic_bytes: u64 = plan
        .traffic()
        .iter()
        .map(|t| t.read_bytes + t.written_bytes)
        .sum();
    let bandwidth_floor = o.bandwidth_gbps.filter(|g| *g > 0.0).map(|gbps| {
        let floor_ms = traffic_bytes as f64 / (gbps * 1e9) * 1e3;
        BandwidthFloor {
            gigabytes_per_second: gbps,
            floor_ms,
            measured_over_floor: (throughput.wall_ms / frames as f64) / floor_ms.max(1e-12),
        }
    });

    // The trivial pass: a constant colour at the same size.
    let mut trivial = Graph::new("trivial pass");
    trivial.nodes.insert("c".into(), Node::new("constant"));
    let trivial_graph = LoadedGraph {
        graph: trivial,
        path: graph.path.clone(),
    };
    let trivial_request = RenderRequest {
        target: Some(SocketRef::new("c", "color")),
        ..request.clone()
    };
    let trivial_pass = frame_times(
        renderer,
        project,
        &trivial_graph,
        &trivial_request,
        o.warmup,
        frames,
    )?
    .1
    .frame;

    let intermediate = intermediate_target(graph, &plan);
    let mut intermediate_frame = None;
    if let Some(t) = &intermediate {
        let req = RenderRequest {
            target: SocketRef::parse(t).ok(),
            ..request.clone()
        };
        intermediate_frame = Some(
            frame_times(renderer, project, graph, &req, o.warmup, frames)?
                .1
                .frame,
        );
    }
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
    Ok(BenchReport {
        graph: graph.path.display().to_string(),
        adapter: renderer.ctx.adapter_name(),
        width: o.width,
        height: o.height,
        tier: o.tier,
        frames,
        pass_timing: if used_gpu {
            "gpu timestamps"
        } else {
            "cpu time with a device wait per pass"
        }
        .to_string(),
        frame,
        encode,
        record,
        throughput,
        traffic_bytes,
        bandwidth_floor,
        passes,
        memory_bytes: plan.memory_bytes,
        memory_bytes_without_reuse: plan.memory_bytes_without_reuse,
        memory_ratio: ratio(
            plan.memory_bytes as f64,
            plan.memory_bytes_without_reuse as f64,
        ),
        trivial_pass,
        frame_per_trivial_pass: ratio(frame.median_ms, trivial_pass.median_ms),
        intermediate_ratio: intermediate_frame.map(|f| ratio(f.median_ms, frame.median_ms)),
        intermediate,
        intermediate_frame,
    })
}

/// The time of every pass over `frames` frames: GPU timestamps when available, else one
/// submission and wait per pass; and whether every time came from timestamps.
fn pass_costs(
    renderer: &mut Renderer,
    project: &Project,
    graph: &LoadedGraph,
    request: &RenderRequest,
    plan: &Plan,
    frames: usize,
) -> Result<(Vec<PassCost>, bool), String> {
    let timed = RenderRequest {
        timing: Timing::Gpu,
        ..request.clone()
    };
    let mut per_pass: Vec<Vec<f64>> = vec![Vec::new(); plan.passes.len()];
    let mut used_gpu = true;
    for _ in 0..frames {
        let stats = renderer
            .execute(project, graph, &timed, plan)
            .map_err(|e| e.to_string())?;
        for (i, p) in stats.passes.iter().enumerate() {
            match (p.gpu_ms, p.cpu_ms) {
                (Some(g), _) => per_pass[i].push(g),
                (None, Some(c)) => {
                    used_gpu = false;
                    per_pass[i].push(c)
                }
                (None, None) => per_pass[i].push(0.0),
            }
        }
    }
    let passes = plan
        .passes
        .iter()
        .zip(per_pass)
        .map(|(p, samples)| PassCost {
            pass: p.label(),
            kind: p.kind.clone(),
            time: Spread::of(samples),
        })
        .collect();
    Ok((passes, used_gpu))
}

/// The intermediate target viewed: the scene's colour, else the first pass's first output
/// unless that is an internal target (`node.socket#internal`) rather than a socket.
fn intermediate_target(graph: &LoadedGraph, plan: &Plan) -> Option<String> {
    graph
        .graph
        .nodes
        .iter()
        .find(|(_, n)| n.kind == "scene")
        .map(|(id, _)| format!("{id}.color"))
        .or_else(|| {
            plan.passes
                .first()
                .and_then(|p| p.writes.first())
                .map(|w| plan.resources[w.resource].name.clone())
                .filter(|n| !n.contains('#'))
        })
}

impl BenchReport {
    /// The report as Markdown (what `atelier bench` prints and the docs quote).
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "`{}` at {}x{}, `{}` tier, on {}: {} frame(s) after warm-up.\n\n",
            self.graph, self.width, self.height, self.tier, self.adapter, self.frames
        );
        s.push_str("| measure | median | min | max |\n|---|---:|---:|---:|\n");
        let row = |name: &str, t: &Spread| {
            format!(
                "| {name} | {:.3} ms | {:.3} ms | {:.3} ms |\n",
                t.median_ms, t.min_ms, t.max_ms
            )
        };
        s.push_str(&row(
            "frame (one submission, with device wait)",
            &self.frame,
        ));
        s.push_str(&row(
            "encode + submit on the CPU (no wait; a prepared plan)",
            &self.encode,
        ));
        s.push_str(&row("of which recording, before the submit", &self.record));
        s.push_str(&row("one trivial full-screen pass", &self.trivial_pass));
        s.push_str(&format!(
            "| throughput: {} frames in flight, one wait | {:.3} ms per frame ({:.1} fps) | | |\n",
            self.throughput.frames,
            self.throughput.wall_ms / self.throughput.frames.max(1) as f64,
            self.throughput.fps
        ));
        match &self.bandwidth_floor {
            Some(b) => s.push_str(&format!(
                "| bandwidth floor: {:.1} MB per frame at {} GB/s | {:.4} ms (measured / floor = {:.1}) | | |\n",
                self.traffic_bytes as f64 / 1e6,
                b.gigabytes_per_second,
                b.floor_ms,
                b.measured_over_floor
            )),
            None => s.push_str(&format!(
                "| memory traffic per frame (give --bandwidth GBPS for the floor) | {:.1} MB | | |\n",
                self.traffic_bytes as f64 / 1e6
            )),
        }
        if let (Some(t), Some(f)) = (&self.intermediate, &self.intermediate_frame) {
            s.push_str(&row(&format!("viewing `{t}` only"), f));
        }
        s.push_str(&format!(
            "\nRatios: frame / trivial pass = {:.2}; {}target memory with reuse / without = {:.3} ({} / {} bytes).\n\n",
            self.frame_per_trivial_pass,
            self.intermediate_ratio
                .map(|r| format!("intermediate view / frame = {:.1} %; ", r * 100.0))
                .unwrap_or_default(),
            self.memory_ratio,
            self.memory_bytes,
            self.memory_bytes_without_reuse
        ));
        s.push_str(&format!(
            "Per pass ({}):\n\n| pass | kind | median | min | max |\n|---|---|---:|---:|---:|\n",
            self.pass_timing
        ));
        for p in &self.passes {
            s.push_str(&format!(
                "| {} | {} | {:.3} ms | {:.3} ms | {:.3} ms |\n",
                p.pass, p.kind, p.time.median_ms, p.time.min_ms, p.time.max_ms
            ));
        }
        s
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TierResult {
    pub tier: Tier,
    pub frame: Spread,
    /// Speed-up over `reference` (reference median / this median).
    pub speedup: f64,
    pub mean_flip: f32,
    pub p99_flip: f32,
    pub psnr_db: f64,
}

/// Renders every tier, times it and compares its image with the `reference` tier's.
pub fn tradeoff(
    renderer: &mut Renderer,
    project: &Project,
    graph: &LoadedGraph,
    width: u32,
    height: u32,
    warmup: usize,
    frames: usize,
) -> Result<Vec<TierResult>, String> {
    let mut images = Vec::new();
    let request = |tier| RenderRequest {
        width,
        height,
        tier,
        ..Default::default()
    };
    // One renderer per tier, each keeping its prepared plan, timed in turn round after round:
    // a burst of load elsewhere on the machine then slows one round of every tier, not every
    // frame of one tier (which would make the speed-ups lie).
    let mut renderers = Vec::new();
    let mut plans = Vec::new();
    for tier in Tier::ALL {
        let mut r = Renderer::with_context(renderer.context().clone());
        let plan = r
            .compile(project, graph, &request(tier))
            .map_err(|e| e.to_string())?;
        for _ in 0..warmup.max(1) {
            r.execute(project, graph, &request(tier), &plan)
                .map_err(|e| e.to_string())?;
        }
        renderers.push(r);
        plans.push(plan);
    }
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); Tier::ALL.len()];
    for _ in 0..frames.max(1) {
        for (i, tier) in Tier::ALL.into_iter().enumerate() {
            let t = Instant::now();
            renderers[i]
                .execute(project, graph, &request(tier), &plans[i])
                .map_err(|e| e.to_string())?;
            samples[i].push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let times: Vec<Spread> = samples.into_iter().map(Spread::of).collect();
    for tier in Tier::ALL {
        let r = renderer
            .render(project, graph, &request(tier))
            .map_err(|e| e.to_string())?;
        images.push(compare::rgba_to_rgb(&crate::image_io::to_rgba8(
            &r.image,
            r.socket_type,
        )));
    }
    let reference = images.last().cloned().unwrap_or_default();
    let reference_time = times.last().map(|t| t.median_ms).unwrap_or(0.0);
    let mut out = Vec::new();
    for ((tier, img), frame) in Tier::ALL.into_iter().zip(&images).zip(&times) {
        let c = compare::compare_rgb8(&reference, img, (width, height), (width, height))
            .map_err(|e| e.to_string())?;
        out.push(TierResult {
            tier,
            frame: *frame,
            speedup: if frame.median_ms > 0.0 {
                reference_time / frame.median_ms
            } else {
                0.0
            },
            mean_flip: c.mean_flip,
            p99_flip: c.p99_flip,
            psnr_db: c.psnr,
        });
    }
    Ok(out)
}

/// PSNR with `digits` decimals; identical images (infinite PSNR) print as `infinite`.
fn psnr_text(db: f64, digits: usize, infinite: &str) -> String {
    if db.is_finite() {
        format!("{db:.digits$}")
    } else {
        infinite.to_string()
    }
}

pub fn tradeoff_csv(results: &[TierResult]) -> String {
    let mut s = String::from(
        "tier,median_ms,min_ms,max_ms,speedup_vs_reference,mean_flip,p99_flip,psnr_db\n",
    );
    for r in results {
        s.push_str(&format!(
            "{},{:.4},{:.4},{:.4},{:.3},{:.5},{:.5},{}\n",
            r.tier,
            r.frame.median_ms,
            r.frame.min_ms,
            r.frame.max_ms,
            r.speedup,
            r.mean_flip,
            r.p99_flip,
            psnr_text(r.psnr_db, 2, "inf")
        ));
    }
    s
}

pub fn tradeoff_markdown(
    graph: &str,
    adapter: &str,
    width: u32,
    height: u32,
    results: &[TierResult],
) -> String {
    let mut s = format!(
        "`{graph}` at {width}x{height} on {adapter}, every tier compared with `reference`.\n\n| tier | frame median (ms) | min | max | speed-up vs reference | mean FLIP | p99 FLIP | PSNR (dB) |\n|---|---:|---:|---:|---:|---:|---:|---:|\n"
    );
    for r in results {
        s.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.3} | {:.2}× | {:.4} | {:.4} | {} |\n",
            r.tier,
            r.frame.median_ms,
            r.frame.min_ms,
            r.frame.max_ms,
            r.speedup,
            r.mean_flip,
            r.p99_flip,
            psnr_text(r.psnr_db, 1, "∞")
        ));
    }
    s
}

/// The font of plots: shipped with the project, so that CI machines need no system fonts
/// (DejaVu Sans, Bitstream Vera licence: `assets/fonts/DejaVuSans-LICENSE.txt`).
static PLOT_FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the shipped font as plotters' "sans-serif" (once per process), for plots and
/// the labels of CI report images.
pub(crate) fn register_plot_font() -> Result<(), String> {
    static FONT: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    FONT.get_or_init(|| {
        plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, PLOT_FONT)
            .map_err(|_| "the plot font is not a readable TrueType font".to_string())
    })
    .clone()
}

/// The time-against-error plot of a trade-off (PNG bytes): one point per tier, frame median
/// on x, mean FLIP against `reference` on y.
pub fn tradeoff_plot(title: &str, results: &[TierResult]) -> Result<Vec<u8>, String> {
    use plotters::prelude::*;
    const W: u32 = 720;
    const H: u32 = 440;
    register_plot_font()?;
    let mut buf = vec![255u8; (W * H * 3) as usize];
    {
        let fail = |e: &dyn std::fmt::Display| format!("cannot draw the trade-off plot: {e}");
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
        let max_t = results
            .iter()
            .map(|r| finite(r.frame.median_ms))
            .fold(1e-3, f64::max);
        let max_e = results
            .iter()
            .map(|r| finite(f64::from(r.mean_flip)))
            .fold(1e-3, f64::max);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(16)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..max_t * 1.45, 0.0..max_e * 1.25)
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc("frame time, median (ms)")
            .y_desc("mean FLIP vs reference")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| fail(&e))?;
        let points: Vec<(f64, f64)> = results
            .iter()
            .map(|r| (finite(r.frame.median_ms), finite(f64::from(r.mean_flip))))
            .collect();
        chart
            .draw_series(LineSeries::new(points.clone(), BLUE.mix(0.4)))
            .map_err(|e| fail(&e))?;
        // Labels sit at different heights so that tiers with equal results stay readable.
        for (i, (r, p)) in results.iter().zip(&points).enumerate() {
            let dy = [-22, 6, 24, -22][i % 4];
            let point = EmptyElement::at(*p)
                + Circle::new((0, 0), 5, BLUE.filled())
                + Text::new(
                    format!("{} ({:.2}x, FLIP {:.4})", r.tier, r.speedup, r.mean_flip),
                    (8, dy),
                    ("sans-serif", 14),
                );
            chart
                .draw_series(std::iter::once(point))
                .map_err(|e| fail(&e))?;
        }
        root.present().map_err(|e| fail(&e))?;
    }
    let img = image::RgbImage::from_raw(W, H, buf)
        .ok_or_else(|| "trade-off plot buffer has the wrong size".to_string())?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| format!("cannot encode the trade-off plot: {e}"))?;
    Ok(png)
}
