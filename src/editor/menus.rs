//! The toolbar's file commands (Save, Save As…, Open…, Open Recent, Undo, Redo, Quit), its
//! graph commands (Add node…, New kind…, Fit, Arrange, Frame, Copy, Paste) and the switches
//! that show or hide the side panels.

use super::commands::Action;
use super::dialog::Purpose;
use super::state::EditorApp;

impl EditorApp {
    /// The graph's name (• when unsaved) and the file commands.
    pub(super) fn file_buttons(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        let name = self
            .doc
            .path()
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let dirty = if self.doc.is_dirty() { " •" } else { "" };
        ui.strong(format!("{name}{dirty}"))
            .on_hover_text(self.doc.path().display().to_string());
        ui.separator();
        if ui.button("Save").on_hover_text("Ctrl+S, atomic").clicked() {
            actions.push(Action::Save);
        }
        if ui
            .button("Save As…")
            .on_hover_text("Ctrl+Shift+S: save under another name")
            .clicked()
        {
            actions.push(Action::FileDialog(Purpose::SaveAs));
        }
        if ui
            .button("Open…")
            .on_hover_text("Ctrl+O: pick a graph file; asks about unsaved edits first")
            .clicked()
        {
            actions.push(Action::FileDialog(Purpose::Open));
        }
        let current = std::fs::canonicalize(self.doc.path()).ok();
        let recent: Vec<_> = self
            .settings
            .now
            .recent
            .iter()
            .filter(|p| Some(*p) != current.as_ref())
            .cloned()
            .collect();
        ui.add_enabled_ui(!recent.is_empty(), |ui| {
            ui.menu_button("Recent", |ui| {
                let root = &self.session.project.root;
                for path in &recent {
                    let shown = path.strip_prefix(root).unwrap_or(path);
                    let missing = !path.exists();
                    let button =
                        ui.add_enabled(!missing, egui::Button::new(shown.display().to_string()));
                    let button = if missing {
                        button.on_disabled_hover_text("the file is gone")
                    } else {
                        button
                    };
                    if button.clicked() {
                        actions.push(Action::Open(path.clone()));
                        ui.close();
                    }
                }
            })
            .response
            .on_hover_text("graphs opened or saved lately in this project");
        });
        if self.files.changed_on_disk
            && ui
                .button(
                    egui::RichText::new("⟳ changed on disk")
                        .color(egui::Color32::from_rgb(220, 170, 60)),
                )
                .on_hover_text(
                    "the graph's file changed on disk while it has unsaved edits: reload it (asks first)",
                )
                .clicked()
        {
            actions.push(Action::ReloadFromDisk);
        }
        if ui
            .add_enabled(self.doc.can_undo(), egui::Button::new("Undo"))
            .on_hover_text("Ctrl+Z")
            .clicked()
        {
            actions.push(Action::Undo);
        }
        if ui
            .add_enabled(self.doc.can_redo(), egui::Button::new("Redo"))
            .on_hover_text("Ctrl+Shift+Z or Ctrl+Y")
            .clicked()
        {
            actions.push(Action::Redo);
        }
        if ui
            .button("Quit")
            .on_hover_text("Ctrl+Q; asks about unsaved edits")
            .clicked()
        {
            actions.push(Action::Quit);
        }
    }

    /// Add node…, Fit, Arrange, Frame, Copy and Paste.
    pub(super) fn graph_buttons(
        &self,
        ui: &mut egui::Ui,
        ctx: &egui::Context,
        actions: &mut Vec<Action>,
    ) {
        if ui
            .button("Add node…")
            .on_hover_text("Shift+A; right-click the canvas, or drop a wire on it")
            .clicked()
        {
            actions.push(Action::OpenPalette);
        }
        if ui
            .button("New kind…")
            .on_hover_text("write a new node kind (descriptor and WGSL) and place it")
            .clicked()
        {
            actions.push(Action::OpenNewKind);
        }
        if ui
            .button("Fit")
            .on_hover_text("show the whole graph (Home)")
            .clicked()
        {
            actions.push(Action::Fit);
        }
        if ui
            .button("Arrange")
            .on_hover_text("lay the nodes out in columns, sources on the left")
            .clicked()
        {
            actions.push(Action::Arrange);
        }
        let selected = self.canvas.selected(ctx);
        if ui
            .button("Frame")
            .on_hover_text("a named backdrop around the selected nodes")
            .clicked()
        {
            actions.push(Action::AddFrame(selected.clone()));
        }
        if ui
            .button("Group")
            .on_hover_text("Ctrl+G: make a group of the selected nodes; the links crossing the selection become its sockets")
            .clicked()
        {
            actions.push(Action::Group(selected.clone()));
        }
        if ui
            .button("Ungroup")
            .on_hover_text("Ctrl+Alt+G: replace the selected group nodes by their nodes")
            .clicked()
        {
            actions.push(Action::Ungroup(selected.clone()));
        }
        if let Some(id) = self.selected_group_node(&selected)
            && ui
                .button("Enter group")
                .on_hover_text("Tab: show the group's nodes (Tab again leaves)")
                .clicked()
        {
            actions.push(Action::EnterGroup(id));
        }
        if ui.button("Copy").clicked() {
            actions.push(Action::Copy {
                nodes: selected,
                cut: false,
            });
        }
        if ui.button("Paste").clicked()
            && let Some(text) = self.clipboard.clone()
        {
            actions.push(Action::Paste(text));
        }
    }

    /// Show or hide the inspector and the viewer (the canvas takes the room); their sizes and
    /// whether they show are remembered for the next session.
    pub(super) fn panel_toggles(&mut self, ui: &mut egui::Ui) {
        let layout = &mut self.settings.now.layout;
        ui.toggle_value(&mut layout.inspector_open, "◧ inspector")
            .on_hover_text("show or hide the inspector (left)");
        ui.toggle_value(&mut layout.viewer_open, "◨ viewer")
            .on_hover_text("show or hide the viewer panel (right)");
    }
}
