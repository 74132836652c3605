//! The file dialog for Open and Save As (egui-file-dialog: a file list with places, a path
//! field, filters and an overwrite question, drawn by egui so it works the same in the window,
//! under Xvfb and in kittest). It starts in the open graph's folder and lists graphs (`.ron`).

use super::commands::Action;
use egui_file_dialog::{DialogState, FileDialog};
use std::path::{Path, PathBuf};

impl super::state::EditorApp {
    /// Opens the file dialog in the open graph's folder (Save As proposes its name).
    pub(super) fn open_file_dialog(&mut self, purpose: Purpose) {
        let path = self.doc.path();
        let folder = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| self.session.project.root.clone());
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        self.dialogs.open(purpose, &folder, &name);
    }
}

/// What the open dialog was opened for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    Open,
    SaveAs,
}

pub(super) struct Dialogs {
    dialog: FileDialog,
    purpose: Option<Purpose>,
}

impl Dialogs {
    pub(super) fn new() -> Dialogs {
        let mut dialog = FileDialog::new()
            .id("atelier.file_dialog")
            .add_file_filter_extensions("graphs (.ron)", vec!["ron"])
            .default_file_filter("graphs (.ron)")
            .add_save_extension("graph (.ron)", "ron")
            .default_save_extension("graph (.ron)");
        // Listing a folder on the UI thread keeps the dialog deterministic (tests, slow
        // frames); project folders are small.
        dialog.config_mut().load_via_thread = false;
        Dialogs {
            dialog,
            purpose: None,
        }
    }

    /// Opens the dialog in `folder` (the open graph's), for `purpose`; Save As proposes
    /// `name`.
    pub(super) fn open(&mut self, purpose: Purpose, folder: &Path, name: &str) {
        let config = self.dialog.config_mut();
        config.initial_directory = folder.to_path_buf();
        config.default_file_name = name.to_string();
        match purpose {
            Purpose::Open => self.dialog.pick_file(),
            Purpose::SaveAs => self.dialog.save_file(),
        }
        self.purpose = Some(purpose);
    }

    /// Whether the dialog is showing, and for what.
    pub fn showing(&self) -> Option<Purpose> {
        (*self.dialog.state() == DialogState::Open)
            .then_some(self.purpose)
            .flatten()
    }

    /// Draws the dialog when it is open; a picked file becomes an Open or Save As action.
    pub(super) fn show(&mut self, ctx: &egui::Context) -> Option<Action> {
        self.purpose?;
        self.dialog.update(ctx);
        let picked: Option<PathBuf> = self.dialog.take_picked();
        match (picked, self.dialog.state()) {
            (Some(path), _) => match self.purpose.take() {
                Some(Purpose::Open) => Some(Action::Open(path)),
                Some(Purpose::SaveAs) => Some(Action::SaveAs(path)),
                None => None,
            },
            (None, DialogState::Open) => None,
            // Cancelled or closed.
            (None, _) => {
                self.purpose = None;
                None
            }
        }
    }
}
