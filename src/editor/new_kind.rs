//! "New kind…": a form for a new node kind's name, category, sockets and parameters. Create
//! writes the descriptor and WGSL from the template (`registry::template`), loads them as hot
//! reload does, puts a node of the kind in the middle of the view (one undo step) and opens
//! both files in `$VISUAL` or `$EDITOR` when one is set.

use super::commands::Action;
use super::state::{EditorApp, LogLevel};
use crate::registry::template::{self, KindSpec};
use crate::registry::{Category, ParamType, SocketType};

/// The form: the kind being described, and why the last Create failed.
pub struct NewKindForm {
    pub open: bool,
    pub spec: KindSpec,
    pub error: Option<String>,
}

impl Default for NewKindForm {
    /// A colour in, a colour out and an `amount`: the usual start.
    fn default() -> Self {
        NewKindForm {
            open: false,
            spec: KindSpec {
                name: String::new(),
                label: String::new(),
                category: Category::Util,
                folder: "custom".to_string(),
                inputs: vec![("color".to_string(), SocketType::Color)],
                outputs: vec![("color".to_string(), SocketType::Color)],
                params: vec![("amount".to_string(), ParamType::Float)],
            },
            error: None,
        }
    }
}

impl NewKindForm {
    /// The spec with its names trimmed.
    fn spec(&self) -> KindSpec {
        let mut spec = self.spec.clone();
        spec.name = spec.name.trim().to_string();
        spec.folder = spec.folder.trim().to_string();
        spec
    }
}

/// Rows of name + type, with a remove button each and an add button.
fn rows<T: Copy + PartialEq + std::fmt::Debug>(
    ui: &mut egui::Ui,
    what: &str,
    list: &mut Vec<(String, T)>,
    types: &[T],
    fresh: T,
) {
    ui.label(egui::RichText::new(what).strong());
    let mut remove = None;
    for (i, (name, ty)) in list.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(name).desired_width(120.0))
                .on_hover_text("lower_snake_case");
            egui::ComboBox::from_id_salt((what, i))
                .selected_text(format!("{ty:?}"))
                .show_ui(ui, |ui| {
                    for t in types {
                        ui.selectable_value(ty, *t, format!("{t:?}"));
                    }
                });
            if ui.small_button("✖").on_hover_text("remove").clicked() {
                remove = Some(i);
            }
        });
    }
    if let Some(i) = remove {
        list.remove(i);
    }
    if ui.small_button(format!("+ {what}")).clicked() {
        list.push((
            format!("{}{}", what.trim_end_matches('s'), list.len() + 1),
            fresh,
        ));
    }
}

impl EditorApp {
    /// The form, while it is open.
    pub(super) fn new_kind_window(&mut self, ctx: &egui::Context) -> Vec<Action> {
        let form = &mut self.panels.new_kind;
        if !form.open {
            return Vec::new();
        }
        let (mut open, mut create) = (true, false);
        let spec = &mut form.spec;
        egui::Window::new("New kind")
            .open(&mut open)
            .collapsible(false)
            .default_pos(ctx.content_rect().center() - egui::vec2(180.0, 200.0))
            .show(ctx, |ui| {
                egui::Grid::new("atelier.new_kind").show(ui, |ui| {
                    let label = ui.label("kind name");
                    ui.add(egui::TextEdit::singleline(&mut spec.name).hint_text("ink_wash"))
                        .labelled_by(label.id);
                    ui.end_row();
                    let label = ui.label("label");
                    ui.add(egui::TextEdit::singleline(&mut spec.label).hint_text("from the name"))
                        .labelled_by(label.id);
                    ui.end_row();
                    ui.label("category");
                    egui::ComboBox::from_id_salt("atelier.new_kind.category")
                        .selected_text(format!("{:?}", spec.category))
                        .show_ui(ui, |ui| {
                            for c in template::CATEGORIES {
                                ui.selectable_value(&mut spec.category, c, format!("{c:?}"));
                            }
                        });
                    ui.end_row();
                    let label = ui.label("folder");
                    ui.add(egui::TextEdit::singleline(&mut spec.folder))
                        .labelled_by(label.id)
                        .on_hover_text("under nodes/ and shaders/");
                    ui.end_row();
                });
                ui.separator();
                rows(
                    ui,
                    "inputs",
                    &mut spec.inputs,
                    &SocketType::ALL,
                    SocketType::Color,
                );
                rows(
                    ui,
                    "outputs",
                    &mut spec.outputs,
                    &SocketType::ALL,
                    SocketType::Color,
                );
                rows(
                    ui,
                    "parameters",
                    &mut spec.params,
                    &template::PARAM_TYPES,
                    ParamType::Float,
                );
                ui.separator();
                let (ron, wgsl) = spec.paths(std::path::Path::new(""));
                ui.label(
                    egui::RichText::new(format!("writes {} and {}", ron.display(), wgsl.display()))
                        .small(),
                );
                if let Some(e) = &form.error {
                    ui.colored_label(egui::Color32::from_rgb(240, 90, 70), format!("⚠ {e}"));
                }
                create = ui.button("Create").clicked();
            });
        form.open = open;
        if create {
            vec![Action::CreateKind(form.spec())]
        } else {
            Vec::new()
        }
    }

    /// Writes the kind, loads it, places a node of it and opens the files in an editor.
    pub(super) fn create_kind(&mut self, spec: KindSpec) {
        let root = self.session.project.root.clone();
        let (ron, wgsl) = match spec.write(&root) {
            Ok(paths) => paths,
            Err(e) => {
                self.panels.new_kind.error = Some(e);
                return;
            }
        };
        self.apply_changed_files(&[ron.clone(), wgsl.clone()]);
        if self.session.project.registry.get(&spec.name).is_none() {
            let why = self
                .session
                .project
                .registry
                .errors
                .iter()
                .map(|e| e.to_string())
                .find(|e| e.contains(&spec.name))
                .unwrap_or_else(|| "it did not load".to_string());
            self.panels.new_kind.error = Some(why);
            return;
        }
        self.panels.new_kind = NewKindForm::default();
        let at = self.canvas.view_center() - super::canvas::NODE_EXTENT / 2.0;
        self.add_node(&spec.name, (at.x, at.y));
        self.log(
            LogLevel::Info,
            format!(
                "new kind `{}`: {} and {} (hot reload picks up your edits)",
                spec.name,
                ron.display(),
                wgsl.display()
            ),
        );
        let editor = std::env::var_os("VISUAL")
            .filter(|v| !v.is_empty())
            .or_else(|| std::env::var_os("EDITOR").filter(|v| !v.is_empty()));
        if let Some(editor) = editor {
            let shown = editor.to_string_lossy().to_string();
            match std::process::Command::new(&editor)
                .arg(&ron)
                .arg(&wgsl)
                .spawn()
            {
                Ok(_) => self.log(LogLevel::Info, format!("opened both in {shown}")),
                Err(e) => self.log(
                    LogLevel::Warning,
                    format!("could not start the text editor `{shown}` ($VISUAL or $EDITOR): {e}"),
                ),
            }
        }
    }
}
