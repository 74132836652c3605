//! The style preset shelf (thesis 6.1.1): the project's presets with their thumbnails, applied
//! with a click, saved from the current style parameters, deleted, and re-read when the preset
//! folder changes on disk.

use crate::graph::ParamValue;
use crate::preset::{self, Preset};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// How often the shelf looks at the preset folder for changes.
const RESCAN: Duration = Duration::from_millis(700);

pub const THUMBNAIL_SIZE: (u32, u32) = (192, 108);

pub struct Entry {
    pub file: PathBuf,
    /// The preset, or why its file does not load.
    pub preset: Result<Preset, String>,
    thumbnail: Option<egui::TextureHandle>,
}

impl Entry {
    pub fn name(&self) -> String {
        match &self.preset {
            Ok(p) if !p.name.is_empty() => p.name.clone(),
            _ => self
                .file
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default(),
        }
    }
}

/// What the user asked the shelf for.
#[derive(Debug, Clone, PartialEq)]
pub enum ShelfAction {
    Apply(PathBuf),
    Delete(PathBuf),
    /// Save the current style parameters as a preset of this name.
    Save(String),
}

pub struct Shelf {
    folder: PathBuf,
    pub entries: Vec<Entry>,
    /// (file, modification time) of what the entries were read from.
    seen: Vec<(PathBuf, Option<SystemTime>)>,
    last_scan: Option<Instant>,
    new_name: String,
}

fn listing(folder: &Path) -> Vec<(PathBuf, Option<SystemTime>)> {
    let mut files: Vec<(PathBuf, Option<SystemTime>)> = std::fs::read_dir(folder)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron" || e == "png"))
        .map(|p| {
            let stamp = std::fs::metadata(&p).and_then(|m| m.modified()).ok();
            (p, stamp)
        })
        .collect();
    files.sort();
    files
}

impl Shelf {
    pub fn new(project_root: &Path) -> Shelf {
        Shelf {
            folder: project_root.join(preset::FOLDER),
            entries: Vec::new(),
            seen: Vec::new(),
            last_scan: None,
            new_name: String::new(),
        }
    }

    pub fn folder(&self) -> &Path {
        &self.folder
    }

    /// Re-reads the presets when a file in the folder was added, removed or changed.
    pub fn refresh(&mut self, ctx: &egui::Context) {
        if self.last_scan.is_some_and(|t| t.elapsed() < RESCAN) {
            return;
        }
        self.last_scan = Some(Instant::now());
        let now = listing(&self.folder);
        if now == self.seen {
            return;
        }
        self.seen = now;
        self.entries = self
            .seen
            .iter()
            .filter(|(p, _)| p.extension().is_some_and(|e| e == "ron"))
            .map(|(file, _)| {
                let preset = preset::load(file);
                let thumbnail = preset
                    .as_ref()
                    .ok()
                    .and_then(|p| p.thumbnail_path(file))
                    .and_then(|path| load_thumbnail(ctx, &path));
                Entry {
                    file: file.clone(),
                    preset: preset.map_err(|e| e.to_string()),
                    thumbnail,
                }
            })
            .collect();
    }

    /// Forces a re-read on the next frame (after the editor wrote or removed a preset).
    pub fn invalidate(&mut self) {
        self.last_scan = None;
        self.seen.clear();
    }

    /// The shelf; presets of other graphs say which graph they open.
    pub fn show(&mut self, ui: &mut egui::Ui, current_graph: &Path) -> Vec<ShelfAction> {
        let mut actions = Vec::new();
        let current = std::fs::canonicalize(current_graph).ok();
        let size = egui::vec2(96.0, 54.0);
        egui::Grid::new("presets").num_columns(2).show(ui, |ui| {
            for (i, entry) in self.entries.iter().enumerate() {
                let name = entry.name();
                let (tooltip, other_graph) = match &entry.preset {
                    Ok(p) => {
                        let graph = p.graph_path(&entry.file);
                        let same = graph
                            .as_ref()
                            .and_then(|g| std::fs::canonicalize(g).ok())
                            .is_some_and(|g| Some(g) == current);
                        let values: Vec<String> =
                            p.values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                        let opens = if same {
                            String::new()
                        } else {
                            format!("\nopens {}", p.graph)
                        };
                        (format!("{}{opens}", values.join("\n")), !same)
                    }
                    Err(e) => (e.clone(), false),
                };
                ui.vertical(|ui| {
                    let response = match &entry.thumbnail {
                        Some(t) => ui.add(egui::Button::image((t.id(), size)).frame(false)),
                        None => ui.add_sized(size, egui::Button::new("no thumbnail")),
                    };
                    let label = if other_graph {
                        egui::RichText::new(&name).weak()
                    } else {
                        egui::RichText::new(&name)
                    };
                    let title = ui.add(egui::Button::new(label).frame(false));
                    let clicked = response.clicked() || title.clicked();
                    response.on_hover_text(&tooltip);
                    title.on_hover_text(&tooltip).context_menu(|ui| {
                        if ui.button("Delete").clicked() {
                            actions.push(ShelfAction::Delete(entry.file.clone()));
                            ui.close();
                        }
                    });
                    if clicked && entry.preset.is_ok() {
                        actions.push(ShelfAction::Apply(entry.file.clone()));
                    }
                });
                if i % 2 == 1 {
                    ui.end_row();
                }
            }
        });
        if self.entries.is_empty() {
            ui.label(format!("no presets in {}", self.folder.display()));
        }
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.new_name)
                    .hint_text("new preset name")
                    .desired_width(140.0),
            );
            if ui
                .add_enabled(
                    !self.new_name.trim().is_empty(),
                    egui::Button::new("Save preset"),
                )
                .on_hover_text("the current style parameters, with a thumbnail rendered now")
                .clicked()
            {
                actions.push(ShelfAction::Save(self.new_name.trim().to_string()));
                self.new_name.clear();
            }
        });
        actions
    }
}

fn load_thumbnail(ctx: &egui::Context, path: &Path) -> Option<egui::TextureHandle> {
    // A FIFO or device among the thumbnails would block or exhaust the editor.
    crate::files::check_regular(path, crate::files::MAX_BINARY_BYTES).ok()?;
    let image = image::open(path).ok()?.to_rgba8();
    let size = [image.width() as usize, image.height() as usize];
    let color = egui::ColorImage::from_rgba_unmultiplied(size, image.as_raw());
    Some(ctx.load_texture(
        path.display().to_string(),
        color,
        egui::TextureOptions::LINEAR,
    ))
}

/// A file name for a preset called `name`: lower case, `_` for anything else.
pub fn file_stem(name: &str) -> String {
    let stem: String = name
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if stem.is_empty() {
        "preset".to_string()
    } else {
        stem
    }
}

/// The path of `to` relative to the folder `from` (both absolute), with `..` where needed.
pub fn relative(from: &Path, to: &Path) -> PathBuf {
    let from: Vec<_> = from.components().collect();
    let to_parts: Vec<_> = to.components().collect();
    let common = from
        .iter()
        .zip(&to_parts)
        .take_while(|(a, b)| a == b)
        .count();
    let mut out = PathBuf::new();
    for _ in common..from.len() {
        out.push("..");
    }
    for c in &to_parts[common..] {
        out.push(c);
    }
    out
}

/// The preset a save writes: the current style parameter values for the graph at `graph`.
pub fn preset_for(
    name: &str,
    folder: &Path,
    graph: &Path,
    values: BTreeMap<String, ParamValue>,
) -> Preset {
    let graph = std::fs::canonicalize(graph).unwrap_or_else(|_| graph.to_path_buf());
    let folder_abs = std::fs::canonicalize(folder).unwrap_or_else(|_| folder.to_path_buf());
    Preset {
        name: name.to_string(),
        graph: relative(&folder_abs, &graph).to_string_lossy().to_string(),
        values,
        thumbnail: format!("{}.png", file_stem(name)),
    }
}
