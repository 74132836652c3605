//! Node groups in the editor: Group (Ctrl+G) makes an inline group of the selected nodes,
//! Ungroup (Ctrl+Alt+G) takes group nodes apart, Tab enters the selected group node and
//! leaves the entered group, and the breadcrumb above the canvas says where the canvas is.
//! Every change is one undo step of the whole graph (the document owns it).

use super::commands::Action;
use super::state::{EditorApp, LogLevel};
use crate::graph::group::group_name;
use crate::graph::regroup;

impl EditorApp {
    pub(super) fn group_action(&mut self, action: Action) {
        match action {
            Action::Group(nodes) => {
                self.group_nodes(&nodes);
            }
            Action::Ungroup(nodes) => {
                self.ungroup_nodes(&nodes);
            }
            Action::EnterGroup(id) => {
                self.enter_group(&id);
                self.panels.drop_focus = true;
            }
            Action::LeaveGroup(depth) => {
                self.leave_group(depth);
                self.panels.drop_focus = true;
            }
            _ => {}
        }
    }

    /// Makes an inline group of `ids` (in the graph or in the entered group).
    pub fn group_nodes(&mut self, ids: &[String]) -> Option<regroup::Grouped> {
        let library = &self.session.project.groups;
        let result = self.doc.try_edit_with_groups(None, |g, groups| {
            regroup::make_group(g, groups, library, ids, "group").map_err(String::from)
        });
        let grouped = self.edited(result)?;
        self.log(
            LogLevel::Info,
            format!(
                "grouped {} node(s) into `{}` (node `{}`); Tab enters it",
                ids.len(),
                grouped.group,
                grouped.node
            ),
        );
        self.focus = Some(grouped.node.clone());
        Some(grouped)
    }

    /// Replaces the group nodes among `ids` by their nodes. At the top of the graph an inline
    /// group no node uses any more goes with it (undo brings it back).
    pub fn ungroup_nodes(&mut self, ids: &[String]) -> Option<Vec<String>> {
        let groups_of: Vec<(String, String)> = ids
            .iter()
            .filter_map(|id| {
                let kind = &self.doc.graph().nodes.get(id)?.kind;
                Some((id.clone(), group_name(kind)?.to_string()))
            })
            .collect();
        if groups_of.is_empty() {
            self.refuse("select a group node to ungroup".to_string());
            return None;
        }
        let at_top = self.doc.view().is_empty();
        let library = &self.session.project.groups;
        let result = self.doc.try_edit_with_groups(None, |g, groups| {
            let mut new = Vec::new();
            for (id, _) in &groups_of {
                new.extend(regroup::ungroup(g, groups, library, id).map_err(String::from)?);
            }
            if at_top {
                for (_, name) in &groups_of {
                    if !regroup::group_in_use(g, groups, name) {
                        groups.remove(name);
                    }
                }
            }
            Ok::<_, String>(new)
        });
        self.edited(result)
    }

    /// The group node of a selection of one, if it is one (what Tab and Enter group enter).
    pub(super) fn selected_group_node(&self, selected: &[String]) -> Option<String> {
        match selected {
            [one] => self
                .doc
                .graph()
                .nodes
                .get(one)
                .filter(|n| group_name(&n.kind).is_some())
                .map(|_| one.clone()),
            _ => None,
        }
    }

    /// Enters the inline group node `id` shows. A library group is shared by every graph
    /// that uses it, so it is edited in its file (hot reload updates every use), or ungrouped
    /// into an editable copy.
    pub fn enter_group(&mut self, id: &str) -> bool {
        let Some(name) = self
            .doc
            .graph()
            .nodes
            .get(id)
            .and_then(|n| group_name(&n.kind))
            .map(str::to_string)
        else {
            return false;
        };
        if self.doc.read_only().is_none() && self.doc.enter(&name) {
            self.view_changed();
            return true;
        }
        match self.session.project.groups.get(&name) {
            Some(g) => {
                let body = g.group.body(&name);
                let file = g.file.display().to_string();
                self.doc.enter_shared(&name, body);
                self.view_changed();
                self.log(
                    LogLevel::Info,
                    format!(
                        "`{name}` is a library group ({file}), shared by every graph that uses it: shown read-only; edit its file (each use updates when it changes), or Ungroup it to edit a copy here"
                    ),
                );
                true
            }
            None => {
                self.refuse(format!("node `{id}`: group `{name}` is not defined"));
                false
            }
        }
    }

    /// Leaves entered groups until `depth` remain (0: the graph itself).
    pub fn leave_group(&mut self, depth: usize) {
        if depth < self.doc.view().len() {
            self.doc.leave_to(depth);
            self.view_changed();
        }
    }

    fn view_changed(&mut self) {
        self.focus = None;
        self.preview.hidden_thumbnails.clear();
        self.set_viewed(None);
        self.canvas.fit(self.doc.graph());
        self.changed();
    }

    /// Where the canvas is: the graph, then each entered group (click one to go back to it).
    pub(super) fn breadcrumb(&self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        let view = self.doc.view();
        if view.is_empty() {
            return actions;
        }
        ui.horizontal(|ui| {
            let top = if self.doc.root().name.is_empty() {
                "graph".to_string()
            } else {
                self.doc.root().name.clone()
            };
            // Plain text: the default fonts have no arrows or house glyph.
            ui.label("in");
            if ui
                .link(top)
                .on_hover_text("back to the graph (Tab leaves one group)")
                .clicked()
            {
                actions.push(Action::LeaveGroup(0));
            }
            for (i, name) in view.iter().enumerate() {
                ui.label("/");
                if i + 1 == view.len() {
                    ui.strong(format!("group {name}"));
                } else if ui.link(name).clicked() {
                    actions.push(Action::LeaveGroup(i + 1));
                }
            }
            ui.weak("(Tab leaves)");
            if let Some(shared) = self.doc.read_only() {
                let file = self
                    .session
                    .project
                    .groups
                    .get(shared)
                    .map(|g| g.file.display().to_string())
                    .unwrap_or_default();
                ui.weak(format!("(library group, read-only: {file})"));
            }
            if self.doc.view_prefix().is_none() {
                ui.weak("(no node of the graph uses this group: nothing of it renders)");
            }
        });
        // The group's sockets, which the canvas inside does not draw as nodes.
        let name = &view[view.len() - 1];
        let group = if self.doc.read_only().is_some() {
            self.session.project.groups.get(name).map(|g| &g.group)
        } else {
            self.doc.root().groups.get(name)
        };
        if let Some(group) = group {
            let inputs: Vec<String> = group
                .inputs
                .iter()
                .map(|(input, to)| {
                    let to: Vec<String> = to.iter().map(ToString::to_string).collect();
                    format!("{input} ({})", to.join(", "))
                })
                .collect();
            let outputs: Vec<String> = group
                .outputs
                .iter()
                .map(|(output, from)| format!("{output} ({from})"))
                .collect();
            ui.weak(format!(
                "inputs: {}; outputs: {}",
                if inputs.is_empty() {
                    "none".to_string()
                } else {
                    inputs.join(", ")
                },
                if outputs.is_empty() {
                    "none".to_string()
                } else {
                    outputs.join(", ")
                }
            ));
        }
        actions
    }
}
