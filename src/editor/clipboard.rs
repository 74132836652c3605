//! Copy and paste of nodes through the clipboard text of [`crate::graph::edit::Clipboard`]
//! (with the inline groups the nodes use), inside a group as at the top.

use super::state::EditorApp;
use crate::graph::edit;

impl EditorApp {
    pub fn copy(&mut self, ids: &[String]) -> Option<String> {
        if ids.is_empty() {
            return None;
        }
        let text = edit::copy_with_groups(self.doc.graph(), &self.doc.root().groups, ids);
        self.clipboard = Some(text.clone());
        Some(text)
    }

    /// Pastes clipboard text (from this or another window) 40 points down and right.
    pub fn paste(&mut self, text: &str) -> Vec<String> {
        let pasted = self.doc.try_edit_with_groups(None, |g, groups| {
            edit::paste_with_groups(g, groups, text, (40.0, 40.0)).map_err(String::from)
        });
        self.edited(pasted).unwrap_or_default()
    }
}
