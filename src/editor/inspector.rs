//! The inspector: widgets built from the node kind's descriptor (sliders with the descriptor's
//! range and step, colour pickers, enums, check boxes, file paths), the docs as tooltips, and
//! the graph's exposed (style) parameters.

use crate::compile::SceneRelative;
use crate::graph::group::Kinds;
use crate::graph::{Graph, ParamValue};
use crate::registry::{ParamDesc, ParamType};

/// A change the user made: `(node or None for an exposed parameter, parameter, value)`.
#[derive(Debug, Clone, PartialEq)]
pub enum Change {
    Param {
        node: String,
        param: String,
        value: ParamValue,
    },
    Exposed {
        name: String,
        value: ParamValue,
    },
}

impl Change {
    /// The undo gesture a change belongs to (a slider drag is one step).
    pub fn gesture(&self) -> String {
        match self {
            Change::Param { node, param, .. } => format!("param:{node}.{param}"),
            Change::Exposed { name, .. } => format!("exposed:{name}"),
        }
    }
}

/// One parameter widget; returns the new value when the user changed it.
pub fn param_widget(ui: &mut egui::Ui, desc: &ParamDesc, value: &ParamValue) -> Option<ParamValue> {
    let label = if desc.label.is_empty() {
        desc.name.as_str()
    } else {
        desc.label.as_str()
    };
    let mut out = None;
    ui.horizontal(|ui| {
        let name = ui.label(label);
        let name_id = name.id;
        if !desc.doc.is_empty() {
            name.on_hover_text(&desc.doc);
        }
        out = match (desc.ty, value) {
            (ParamType::Float | ParamType::Int, ParamValue::Number(v)) => {
                number_widget(ui, desc, *v, name_id)
            }
            (ParamType::Bool, ParamValue::Bool(b)) => {
                let mut b = *b;
                ui.checkbox(&mut b, "")
                    .labelled_by(name_id)
                    .on_hover_text(&desc.doc)
                    .changed()
                    .then_some(ParamValue::Bool(b))
            }
            (ParamType::Enum, ParamValue::Number(v)) => {
                let mut i = (*v as usize).min(desc.options.len().saturating_sub(1));
                let before = i;
                egui::ComboBox::from_id_salt(("enum", &desc.name))
                    .selected_text(desc.options.get(i).cloned().unwrap_or_default())
                    .show_ui(ui, |ui| {
                        for (k, option) in desc.options.iter().enumerate() {
                            ui.selectable_value(&mut i, k, option);
                        }
                    });
                (i != before).then_some(ParamValue::Number(i as f64))
            }
            (ParamType::Color, ParamValue::Vector(c)) if c.len() >= 3 => color_widget(ui, desc, c),
            (ParamType::Vec2, ParamValue::Vector(c)) if c.len() == 2 => {
                let (mut x, mut y) = (c[0], c[1]);
                let a = ui.add(egui::DragValue::new(&mut x).speed(0.01));
                let b = ui.add(egui::DragValue::new(&mut y).speed(0.01));
                ((a.changed() || b.changed()) && x.is_finite() && y.is_finite())
                    .then(|| ParamValue::Vector(vec![x, y]))
            }
            (ParamType::Text, ParamValue::Text(t)) => text_widget(ui, desc, t),
            (_, v) => {
                ui.label(format!("{v} (does not fit a {:?} parameter)", desc.ty));
                None
            }
        };
        if &desc.default != value
            && ui
                .small_button("↺")
                .on_hover_text("reset to the default")
                .clicked()
        {
            out = Some(desc.default.clone());
        }
    });
    out
}

/// A slider (with a range) or a drag value; integers stay whole.
fn number_widget(
    ui: &mut egui::Ui,
    desc: &ParamDesc,
    value: f64,
    name_id: egui::Id,
) -> Option<ParamValue> {
    let mut x = value;
    let response = match desc.range {
        Some((lo, hi)) => {
            let mut s = egui::Slider::new(&mut x, lo..=hi);
            if desc.ty == ParamType::Int {
                s = s.integer();
            } else if let Some(step) = desc.step {
                s = s.step_by(step);
            }
            ui.add(s)
        }
        None => {
            let mut d = egui::DragValue::new(&mut x).speed(0.01);
            if desc.ty == ParamType::Int {
                d = d.speed(1.0).fixed_decimals(0);
            }
            ui.add(d)
        }
    };
    let response = response.labelled_by(name_id).on_hover_text(&desc.doc);
    if !(response.changed() && x.is_finite()) {
        return None;
    }
    let x = if desc.ty == ParamType::Int {
        x.round()
    } else {
        x
    };
    Some(ParamValue::Number(x))
}

/// A colour button; parameters hold linear RGBA, which is what egui's linear picker edits.
fn color_widget(ui: &mut egui::Ui, desc: &ParamDesc, c: &[f64]) -> Option<ParamValue> {
    let mut rgba = egui::Rgba::from_rgba_premultiplied(
        c[0] as f32,
        c[1] as f32,
        c[2] as f32,
        c.get(3).copied().unwrap_or(1.0) as f32,
    );
    let changed = egui::widgets::color_picker::color_edit_button_rgba(
        ui,
        &mut rgba,
        egui::widgets::color_picker::Alpha::OnlyBlend,
    )
    .on_hover_text(&desc.doc)
    .changed();
    if !changed {
        return None;
    }
    let mut v = vec![
        f64::from(rgba.r()),
        f64::from(rgba.g()),
        f64::from(rgba.b()),
    ];
    if c.len() == 4 {
        v.push(f64::from(rgba.a()));
    }
    Some(ParamValue::Vector(v))
}

/// A text field whose value is taken when it loses focus (typing edits a draft).
fn text_widget(ui: &mut egui::Ui, desc: &ParamDesc, t: &str) -> Option<ParamValue> {
    let id = egui::Id::new(("text", &desc.name));
    let mut text = ui
        .data(|d| d.get_temp::<String>(id))
        .unwrap_or_else(|| t.to_string());
    let r = ui.add(egui::TextEdit::singleline(&mut text).desired_width(180.0));
    let out = (r.lost_focus() && text != t).then(|| ParamValue::Text(text.clone()));
    if r.has_focus() {
        ui.data_mut(|d| d.insert_temp(id, text));
    } else {
        ui.data_mut(|d| d.remove::<String>(id));
    }
    out
}

/// A value to read at a glance: numbers to four significant digits.
fn rounded(value: &ParamValue) -> String {
    let short = |v: f64| {
        let digits = (3 - v.abs().max(1e-12).log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    };
    match value {
        ParamValue::Number(v) => short(*v),
        ParamValue::Vector(v) => format!(
            "({})",
            v.iter().map(|x| short(*x)).collect::<Vec<_>>().join(", ")
        ),
        other => other.to_string(),
    }
}

/// The value a scene-relative parameter had in the last render, under its widget (in `auto`
/// the written value is only the fallback).
fn in_use_note(ui: &mut egui::Ui, in_use: &[SceneRelative], node: &str, param: &str) {
    if let Some(r) = in_use.iter().find(|r| r.node == node && r.param == param) {
        ui.label(
            egui::RichText::new(format!("in use: {} ({})", rounded(&r.value), r.source)).weak(),
        )
        .on_hover_text("the value the last render used (`atelier check --plan` prints it too)");
    }
}

/// Whether a parameter shows under the inspector's filter: its name, label or (for a style
/// parameter) the node and parameter it drives contain the filter text, case-insensitively.
pub fn passes_filter(filter: &str, texts: &[&str]) -> bool {
    let f = filter.trim().to_lowercase();
    f.is_empty() || texts.iter().any(|t| t.to_lowercase().contains(&f))
}

/// The parameters of one node that pass `filter`; returns the changes made this frame.
/// `in_use`: the scene-relative values of the last render.
pub fn node_params(
    ui: &mut egui::Ui,
    graph: &Graph,
    registry: Kinds,
    id: &str,
    in_use: &[SceneRelative],
    filter: &str,
) -> Vec<Change> {
    let mut changes = Vec::new();
    let Some(node) = graph.nodes.get(id) else {
        ui.label(format!("node `{id}` no longer exists"));
        return changes;
    };
    let Some(kind) = registry.get(&node.kind) else {
        ui.colored_label(
            egui::Color32::from_rgb(240, 80, 60),
            format!("unknown node kind `{}`", node.kind),
        );
        return changes;
    };
    let d = &kind.desc;
    ui.heading(id);
    ui.label(egui::RichText::new(format!("{} · {:?}", d.name, d.category)).weak())
        .on_hover_text(&d.doc);
    if !d.doc.is_empty() {
        ui.add(egui::Label::new(egui::RichText::new(&d.doc).small()).wrap());
    }
    ui.separator();
    if d.params.is_empty() {
        ui.label("no parameters");
    }
    for p in d
        .params
        .iter()
        .filter(|p| passes_filter(filter, &[&p.name, &p.label]))
    {
        let value = node.params.get(&p.name).unwrap_or(&p.default);
        let target = format!("{id}.{}", p.name);
        let driven = graph
            .exposed
            .iter()
            .find(|(_, e)| (e.node == id && e.param == p.name) || e.also.contains(&target));
        if let Some((name, e)) = driven {
            ui.horizontal(|ui| {
                ui.label(if p.label.is_empty() {
                    &p.name
                } else {
                    &p.label
                });
                ui.label(
                    egui::RichText::new(format!("{} ← style parameter `{name}`", e.default)).weak(),
                )
                .on_hover_text(
                    "set by the graph's exposed parameter; edit it under Style parameters",
                );
            });
            in_use_note(ui, in_use, id, &p.name);
            continue;
        }
        ui.push_id(&p.name, |ui| {
            if let Some(value) = param_widget(ui, p, value) {
                changes.push(Change::Param {
                    node: id.to_string(),
                    param: p.name.clone(),
                    value,
                });
            }
        });
        in_use_note(ui, in_use, id, &p.name);
    }
    changes
}

/// The graph's exposed parameters (style globals) that pass `filter`, as sliders over their
/// ranges.
pub fn exposed_params(
    ui: &mut egui::Ui,
    graph: &Graph,
    registry: Kinds,
    in_use: &[SceneRelative],
    filter: &str,
) -> Vec<Change> {
    let mut changes = Vec::new();
    let shown = graph.exposed.iter().filter(|(name, e)| {
        passes_filter(filter, &[name, &name.replace('_', " "), &e.node, &e.param])
    });
    let mut any = false;
    for (name, e) in shown {
        any = true;
        // The bound parameter's descriptor gives the widget; the exposed range wins.
        let desc = graph
            .nodes
            .get(&e.node)
            .and_then(|n| registry.get(&n.kind))
            .and_then(|k| k.desc.param(&e.param).cloned());
        let Some(mut desc) = desc else {
            ui.label(format!(
                "{name}: bound to a missing `{}.{}`",
                e.node, e.param
            ));
            continue;
        };
        desc.name = name.clone();
        desc.label = name.replace('_', " ");
        desc.range = Some(e.range);
        desc.default = e.default.clone();
        ui.push_id(("exposed", name), |ui| {
            if let Some(value) = param_widget(ui, &desc, &e.default) {
                changes.push(Change::Exposed {
                    name: name.clone(),
                    value,
                });
            }
        });
        in_use_note(ui, in_use, &e.node, &e.param);
    }
    if !any && !graph.exposed.is_empty() {
        ui.label(format!("no style parameter matches “{}”", filter.trim()));
    }
    changes
}
