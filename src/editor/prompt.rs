//! Nothing replaces a graph with unsaved edits without asking: opening another graph, a preset
//! of another graph, reloading a graph changed on disk, Quit (Ctrl+Q) and the window's close
//! button first offer Save, Discard or Cancel.

use super::state::{EditorApp, LogLevel};
use std::path::PathBuf;

/// What waits for the answer to "save the edits?".
#[derive(Debug, Clone, PartialEq)]
pub enum Replacing {
    Open(PathBuf),
    /// A preset of another graph (it opens that graph).
    Preset(PathBuf),
    Quit,
    /// The graph's file changed on disk while it had unsaved edits: take the file's version.
    Reload,
}

/// The answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Answer {
    Save,
    Discard,
    Cancel,
}

impl EditorApp {
    /// Does `what` now when nothing is unsaved, else asks first.
    pub fn replace_asking(&mut self, what: Replacing) {
        if self.doc.is_dirty() {
            self.files.pending = Some(what);
        } else {
            self.perform(what);
        }
    }

    /// Whether the editor is closing with the user's consent (Quit answered or not needed).
    pub fn is_closing(&self) -> bool {
        self.files.closing || self.files.quit
    }

    /// What is waiting for an answer, if anything (tests).
    pub fn pending(&self) -> Option<&Replacing> {
        self.files.pending.as_ref()
    }

    /// Answers the prompt: saves (and goes on only if the save worked), drops the edits, or
    /// leaves everything as it is.
    pub fn answer(&mut self, answer: Answer) {
        let Some(what) = self.files.pending.take() else {
            return;
        };
        match answer {
            Answer::Cancel => {}
            Answer::Save => {
                self.save();
                if self.doc.is_dirty() {
                    self.log(
                        LogLevel::Error,
                        "not saved, so nothing was replaced".to_string(),
                    );
                } else {
                    self.perform(what);
                }
            }
            Answer::Discard => {
                self.forget_recovery();
                self.doc.forget_edits();
                self.perform(what);
            }
        }
    }

    fn perform(&mut self, what: Replacing) {
        match what {
            Replacing::Open(path) => self.open(&path),
            Replacing::Preset(file) => self.apply_preset_here_or_there(&file),
            Replacing::Quit => self.files.quit = true,
            Replacing::Reload => self.reload_from_disk(),
        }
    }

    /// The prompt window, while something waits for an answer.
    pub(super) fn prompt_window(&mut self, ctx: &egui::Context) {
        let Some(what) = &self.files.pending else {
            return;
        };
        let doing = match what {
            Replacing::Open(p) => format!("Opening {}", p.display()),
            Replacing::Preset(p) => format!("The preset {} opens another graph;", p.display()),
            Replacing::Quit => "Quitting".to_string(),
            Replacing::Reload => "Reloading the file from disk".to_string(),
        };
        let name = self.doc.path().display().to_string();
        let mut answer = None;
        egui::Window::new("Unsaved edits")
            .collapsible(false)
            .resizable(false)
            .default_pos(ctx.content_rect().center())
            .show(ctx, |ui| {
                ui.label(format!("{doing} would drop the unsaved edits of {name}."));
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        answer = Some(Answer::Save);
                    }
                    if ui.button("Discard").clicked() {
                        answer = Some(Answer::Discard);
                    }
                    if ui.button("Cancel").clicked() {
                        answer = Some(Answer::Cancel);
                    }
                });
            });
        if ctx.input(|i| i.key_pressed(egui::Key::Escape)) {
            answer = Some(Answer::Cancel);
        }
        if let Some(a) = answer {
            self.answer(a);
        }
    }

    /// A close request of the window: asked first when there are unsaved edits; closes when
    /// the answer (or Quit) allowed it.
    pub(super) fn watch_close(&mut self, ctx: &egui::Context) {
        if self.files.quit {
            self.files.quit = false;
            self.files.closing = true;
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        let asked = ctx.input(|i| i.viewport().close_requested());
        if asked && !self.files.closing && self.doc.is_dirty() {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            if self.files.pending.is_none() {
                self.files.pending = Some(Replacing::Quit);
            }
        }
    }
}
