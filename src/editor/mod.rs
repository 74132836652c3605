//! `atelier edit`: the node editor (DESIGN.md §10). An eframe window on wgpu whose device is
//! shared with the renderer, so every render target can be shown without a CPU copy.
//!
//! Layers: [`document`] (the graph, its one owner, and the undo history) → `state` (what
//! [`EditorApp`] holds) with `commands` (the [`EditorApp`]'s edits, applied from actions),
//! `preview` (rendering the viewport and thumbnails), `files` (save, open, recovery, presets,
//! hot reload) → `panels` and `viewport` (drawing; they return actions) → [`canvas`] (the only
//! module that knows egui-snarl), [`inspector`], [`palette`], [`viewer`] (targets → display
//! textures), [`camera`], [`recovery`].
//!
//! ```no_run
//! let options = atelier::editor::EditorOptions::new(".", "graphs/watercolor.ron");
//! atelier::editor::run(options)?;
//! # Ok::<(), String>(())
//! ```

pub mod art;
pub mod art_scope;
pub mod breakdown;
pub mod camera;
pub mod canvas;
mod clipboard;
mod commands;
pub mod compare;
pub mod dialog;
pub mod document;
mod files;
pub mod find;
mod groups;
pub mod inspector;
mod menus;
pub mod new_kind;
pub mod palette;
mod panels;
pub mod presets;
mod preview;
pub mod prompt;
pub mod recovery;
pub mod script;
pub mod settings;
mod shortcuts;
mod state;
pub mod timeline;
pub mod viewer;
pub mod viewport;

pub use files::RecoveryOffer;
pub use preview::THUMBNAIL_WIDTH;
pub use state::{EditorApp, EditorOptions, LogLevel};

use std::sync::Arc;
use std::time::{Duration, Instant};

/// The wgpu setup the editor asks eframe for: the device the renderer needs (the adapter's
/// limits, timestamps where there are any), Vulkan first like the headless renderer.
pub fn wgpu_setup() -> egui_wgpu::WgpuSetup {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = Arc::new(crate::gpu::device_descriptor);
    egui_wgpu::WgpuSetup::CreateNew(setup)
}

/// Opens the editor window; returns when it closes. `ATELIER_EDIT_SECONDS` (CI) closes it by
/// itself after that many seconds, `ATELIER_EDIT_SCREENSHOT` names a PNG to write of the
/// window just before, and `ATELIER_EDIT_SCRIPT` names a file of input to play ([`script`]).
pub fn run(options: EditorOptions) -> Result<(), String> {
    let title = format!("Atelier — {}", options.graph.display());
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(title)
            .with_inner_size([1500.0, 880.0]),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: wgpu_setup(),
            ..Default::default()
        },
        ..Default::default()
    };
    let close_after = std::env::var("ATELIER_EDIT_SECONDS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .map(Duration::from_secs_f64);
    let screenshot = std::env::var_os("ATELIER_EDIT_SCREENSHOT").map(std::path::PathBuf::from);
    let script = match std::env::var_os("ATELIER_EDIT_SCRIPT") {
        Some(path) => {
            let path = std::path::PathBuf::from(path);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("ATELIER_EDIT_SCRIPT {}: {e}", path.display()))?;
            Some(script::Player::new(
                script::parse(&text).map_err(|e| format!("{}: {e}", path.display()))?,
            ))
        }
        None => None,
    };
    let failure = Arc::new(std::sync::Mutex::new(None::<String>));
    let failure_in = failure.clone();
    let result = eframe::run_native(
        "atelier",
        native,
        Box::new(move |cc| {
            let state = cc
                .wgpu_render_state
                .as_ref()
                .ok_or("eframe started without its wgpu renderer")?;
            let app = EditorApp::new(state, options).inspect_err(|e| {
                if let Ok(mut f) = failure_in.lock() {
                    *f = Some(e.clone());
                }
            })?;
            Ok(Box::new(Timed {
                app,
                started: Instant::now(),
                close_after,
                screenshot,
                asked_screenshot: false,
                frames: 0,
                script,
            }))
        }),
    );
    if let Some(e) = failure.lock().ok().and_then(|f| f.clone()) {
        return Err(e);
    }
    result.map_err(|e| format!("the editor window failed: {e}"))
}

/// The app, plus the self-closing used by the window test in CI.
struct Timed {
    app: EditorApp,
    started: Instant,
    close_after: Option<Duration>,
    screenshot: Option<std::path::PathBuf>,
    asked_screenshot: bool,
    frames: u64,
    /// Scripted input (`ATELIER_EDIT_SCRIPT`), played once the first picture is drawn.
    script: Option<script::Player>,
}

impl eframe::App for Timed {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        eframe::App::ui(&mut self.app, ui, frame);
        self.frames += 1;
        let Some(limit) = self.close_after else {
            return;
        };
        let ctx = ui.ctx().clone();
        ctx.request_repaint();
        let elapsed = self.started.elapsed();
        if elapsed < limit {
            return;
        }
        // A screenshot of the whole window (eframe's capture), then close.
        let shot = ctx.input(|i| {
            i.events.iter().find_map(|e| match e {
                egui::Event::Screenshot { image, .. } => Some(image.clone()),
                _ => None,
            })
        });
        if let (Some(path), Some(image)) = (&self.screenshot, shot) {
            let [w, h] = image.size;
            let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
            match image::RgbaImage::from_raw(w as u32, h as u32, bytes).map(|i| i.save(path)) {
                Some(Ok(())) => eprintln!("atelier edit: wrote {}", path.display()),
                Some(Err(e)) => eprintln!("atelier edit: {}: {e}", path.display()),
                None => eprintln!("atelier edit: the screenshot has no pixels"),
            }
            self.screenshot = None;
        }
        if self.screenshot.is_some() && elapsed < limit + Duration::from_secs(10) {
            if !self.asked_screenshot {
                self.asked_screenshot = true;
                ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(Default::default()));
            }
            return;
        }
        eprintln!(
            "atelier edit: {} frames in {:.1} s; closing",
            self.frames,
            elapsed.as_secs_f64()
        );
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    fn on_exit(&mut self) {
        self.app.on_close();
    }

    fn raw_input_hook(&mut self, _ctx: &egui::Context, raw_input: &mut egui::RawInput) {
        if let Some(player) = &mut self.script {
            // Only the events carry the modifiers, as on a slow frame where the chord is
            // released before the frame ends.
            raw_input
                .events
                .extend(player.events(self.app.plan().is_some()));
        }
    }
}
