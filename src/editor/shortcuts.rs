//! The keyboard: every shortcut of the editor, turned into [`Action`]s.

use super::canvas::CanvasAction;
use super::commands::Action;
use super::state::EditorApp;

impl EditorApp {
    /// The keyboard shortcuts. Each is matched against the modifiers held when its key went
    /// down (the key event's own), not at the end of the frame: on a slow frame a chord
    /// released before the frame ends still counts.
    pub(super) fn shortcuts(&self, ctx: &egui::Context) -> Vec<Action> {
        use egui::{Key, KeyboardShortcut as Chord, Modifiers};
        let typing = ctx.egui_wants_keyboard_input();
        let pressed = |modifiers: Modifiers, key: Key| {
            ctx.input_mut(|i| i.consume_shortcut(&Chord::new(modifiers, key)))
        };
        let cmd = Modifiers::COMMAND;
        let cmd_shift = Modifiers::COMMAND | Modifiers::SHIFT;
        let mut actions = Vec::new();
        // Most specific first: Ctrl+Shift+S before Ctrl+S.
        if pressed(cmd_shift, Key::S) {
            actions.push(Action::FileDialog(super::dialog::Purpose::SaveAs));
        } else if pressed(cmd, Key::S) {
            actions.push(Action::Save);
        }
        if pressed(cmd, Key::O) {
            actions.push(Action::FileDialog(super::dialog::Purpose::Open));
        }
        if pressed(cmd, Key::F) {
            actions.push(Action::OpenFind);
        }
        if pressed(cmd, Key::Q) {
            actions.push(Action::Quit);
        }
        if typing {
            return actions;
        }
        if pressed(cmd_shift, Key::Z) || pressed(cmd, Key::Y) {
            actions.push(Action::Redo);
        } else if pressed(cmd, Key::Z) {
            actions.push(Action::Undo);
        }
        let selected = self.canvas.selected(ctx);
        if (pressed(Modifiers::NONE, Key::Delete) || pressed(Modifiers::NONE, Key::Backspace))
            && !selected.is_empty()
        {
            actions.push(Action::Canvas(CanvasAction::Remove(selected.clone())));
        }
        if pressed(Modifiers::SHIFT, Key::A) {
            actions.push(Action::OpenPaletteAtPointer);
        }
        if pressed(Modifiers::NONE, Key::Home) {
            actions.push(Action::Fit);
        }
        if pressed(Modifiers::NONE, Key::F) {
            actions.push(Action::FrameSelected(selected.clone()));
        }
        if pressed(cmd | Modifiers::ALT, Key::G) {
            actions.push(Action::Ungroup(selected.clone()));
        } else if pressed(cmd, Key::G) {
            actions.push(Action::Group(selected.clone()));
        }
        if pressed(Modifiers::NONE, Key::Tab) {
            match self.selected_group_node(&selected) {
                Some(id) => actions.push(Action::EnterGroup(id)),
                None if !self.doc.view().is_empty() => {
                    actions.push(Action::LeaveGroup(self.doc.view().len() - 1))
                }
                None => {}
            }
        }
        let events = ctx.input(|i| i.events.clone());
        for e in events {
            match e {
                egui::Event::Copy | egui::Event::Cut => actions.push(Action::Copy {
                    nodes: selected.clone(),
                    cut: matches!(e, egui::Event::Cut),
                }),
                egui::Event::Paste(text) => actions.push(Action::Paste(text)),
                _ => {}
            }
        }
        actions
    }
}
