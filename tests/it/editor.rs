//! The editor, driven through egui_kittest on the wgpu renderer (lavapipe in CI): the same
//! `EditorApp` the window runs, on the device that renders the graph.

use atelier::editor::canvas::CanvasAction;
use atelier::editor::viewer::Channel;
use atelier::editor::{EditorApp, EditorOptions};
use atelier::graph::SocketRef;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use std::path::{Path, PathBuf};

use crate::common;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub(crate) fn options(graph: &str, recovery: &Path) -> EditorOptions {
    let mut o = EditorOptions::new(root(), root().join(graph));
    o.size = (128, 72);
    o.recovery_dir = Some(recovery.to_path_buf());
    o.settings = Some(recovery.join("editor.ron"));
    o
}

pub(crate) fn editor(options: EditorOptions) -> Harness<'static, EditorApp> {
    let mut h = Harness::builder()
        .with_size([1400.0, 860.0])
        // New nodes settle their size over a few frames (egui-snarl stores it and repaints).
        .with_max_steps(12)
        .wgpu_setup(atelier::editor::wgpu_setup())
        .build_eframe(move |cc| {
            let state = cc.wgpu_render_state.as_ref().expect("wgpu render state");
            let mut app = EditorApp::new(state, options).expect("editor opens");
            app.set_stable_text(true);
            app
        });
    h.run();
    h
}

pub(crate) fn open(graph: &str) -> (Harness<'static, EditorApp>, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("temp dir");
    (editor(options(graph, dir.path())), dir)
}

/// How many of the window's 1.2 million pixels may differ from a snapshot beyond kittest's
/// per-pixel colour threshold. Calibrated by `the_snapshot_threshold_catches_a_changed_label`
/// (figures in docs/robustness.md, "Thresholds"): the same editor on lavapipe differs in 0
/// pixels alone and in up to 113 (the top rows of three thumbnails) beside another editor test
/// on busy cores; one letter of one node title changed in about 360 (the title re-centres).
const SNAPSHOT_MAX_FAILED_PIXELS: usize = 200;

/// A snapshot of the whole window after the canvas has settled (egui-snarl sizes nodes over a
/// few frames).
pub(crate) fn snapshot(h: &mut Harness<'static, EditorApp>, name: &str) {
    h.run_steps(20);
    let options =
        egui_kittest::SnapshotOptions::new().max_failed_pixels(SNAPSHOT_MAX_FAILED_PIXELS);
    h.snapshot_options(name, &options);
}

/// Pixels of the settled window that differ from the stored snapshot `name` beyond kittest's
/// per-pixel colour threshold. Compared against a copy in a temporary folder, so that the
/// `.new.png` / `.diff.png` a difference writes land there, not beside the snapshots.
fn differing_pixels(h: &mut Harness<'static, EditorApp>, name: &str) -> i32 {
    h.run_steps(20);
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::copy(
        root().join(format!("tests/snapshots/{name}.png")),
        dir.path().join(format!("{name}.png")),
    )
    .expect("the snapshot exists");
    let options = egui_kittest::SnapshotOptions::new()
        .output_path(dir.path())
        .max_failed_pixels(0);
    match h.try_snapshot_options(name, &options) {
        Ok(()) => 0,
        Err(egui_kittest::SnapshotError::Diff { diff, .. }) => diff,
        Err(e) => panic!("{name}: {e}"),
    }
}

/// The lines that differ between two graphs as saved, for failure messages.
fn graph_diff(a: &atelier::graph::Graph, b: &atelier::graph::Graph) -> String {
    let a = atelier::graph::to_ron_string(a).unwrap_or_default();
    let b = atelier::graph::to_ron_string(b).unwrap_or_default();
    a.lines()
        .zip(b.lines())
        .filter(|(x, y)| x != y)
        .map(|(x, y)| format!("- {x}\n+ {y}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The editor on a graph of a temporary copy of the project, which a test may change.
pub(crate) fn open_copy(
    graph: &str,
) -> (
    Harness<'static, EditorApp>,
    tempfile::TempDir,
    tempfile::TempDir,
) {
    let project = common::temp_project();
    let recovery = tempfile::tempdir().expect("temp dir");
    let mut o = options(graph, recovery.path());
    o.project_root = project.path().to_path_buf();
    o.graph = project.path().join(graph);
    (editor(o), project, recovery)
}

/// Mean absolute difference of two RGBA8 images, 0..255.
fn difference(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let sum: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| u64::from(x.abs_diff(*y)))
        .sum();
    sum as f64 / a.as_raw().len() as f64
}

#[test]
fn opens_a_graph_and_shows_its_output_and_breakdown() {
    let (h, _d) = open("graphs/watercolor.ron");
    let app = h.state();
    let plan = app.plan().expect("the graph rendered");
    assert!(plan.passes.len() >= 13, "{} passes", plan.passes.len());
    assert!(app.node_errors().is_empty(), "{:?}", app.node_errors());
    let image = app.viewport_image().expect("a viewport picture");
    assert_eq!(image.dimensions(), (128, 72));
    // Not blank: the still life has dark and light pixels.
    let luma: Vec<u8> = image.pixels().map(|p| p.0[1]).collect();
    let (lo, hi) = (luma.iter().min().unwrap(), luma.iter().max().unwrap());
    assert!(hi - lo > 80, "flat viewport: {lo}..{hi}");
    h.get_by_label("Operation breakdown");
    assert!(!h.get_all_by_label("edges").collect::<Vec<_>>().is_empty());
    h.get_by_label_contains("one per target, kept for the pass cache");
}

#[test]
fn adds_a_node_through_the_search_palette() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let before = h.state().doc().graph().nodes.len();
    h.get_by_label("Add node…").click();
    h.run();
    focused_text_input(&h).type_text("fxaa");
    h.run();
    let label = {
        let app = h.state();
        let kind = app.project().registry.get("fxaa").expect("fxaa kind");
        if kind.desc.label.is_empty() {
            kind.desc.name.clone()
        } else {
            kind.desc.label.clone()
        }
    };
    // Filtering leaves the matching kind and hides the others.
    assert!(h.query_by_label("Pigment density").is_none() || label == "Pigment density");
    h.get_all_by_label(&label)
        .last()
        .expect("the kind in the palette")
        .click();
    h.run();
    let app = h.state();
    assert_eq!(app.doc().graph().nodes.len(), before + 1);
    let added = app
        .doc()
        .graph()
        .nodes
        .iter()
        .filter(|(_, n)| n.kind == "fxaa")
        .count();
    assert_eq!(added, 2, "{:?}", app.doc().graph().nodes.keys());
    assert_eq!(
        app.focus(),
        Some("fxaa"),
        "the new node is in the inspector"
    );
}

#[test]
fn connects_compatible_sockets_and_refuses_others_with_the_reason() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let id = h.state_mut().add_node("fxaa", (0.0, 900.0)).expect("added");
    h.run();
    let ok = h.state_mut().connect(
        SocketRef::new("scene", "color"),
        SocketRef::new(id.clone(), "color"),
    );
    assert!(ok, "{:?}", h.state().refusal());
    let g = h.state().doc().graph().clone();
    assert!(g.links.iter().any(|l| l.to().node == id));
    // Depth into a colour input: refused, graph unchanged, reason on screen.
    h.state_mut().canvas_action(CanvasAction::Connect(
        SocketRef::new("scene", "depth"),
        SocketRef::new(id.clone(), "color"),
    ));
    h.run();
    assert_eq!(h.state().doc().graph(), &g);
    let shown = h.get_by_label_contains("refused:");
    let text = format!("{shown:?}");
    assert!(text.contains("Depth") && text.contains("Color"), "{text}");
}

#[test]
fn changing_a_parameter_changes_the_viewport_and_undo_redo_restore_the_exact_graph() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let original = h.state().doc().graph().clone();
    let before = h.state().viewport_image().expect("picture");
    // The style parameter that drives edge darkening: drag its slider to the far right.
    let old = h.state().doc().graph().exposed["edge_darkening"]
        .default
        .clone();
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "edge darkening")
        .scroll_to_me();
    h.run_steps(10);
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "edge darkening");
    let rect = slider.rect();
    h.drag_at(rect.left_center() + egui::vec2(4.0, 0.0));
    h.run();
    h.drop_at(rect.right_center());
    h.run();
    let new = h.state().doc().graph().exposed["edge_darkening"]
        .default
        .clone();
    assert_ne!(old, new, "the slider did not change the parameter");
    let after = h.state().viewport_image().expect("picture");
    assert!(difference(&before, &after) > 0.2, "viewport unchanged");
    // The slider re-ran only what is downstream of the node it drives (the pass cache).
    let plan = h.state().plan().expect("plan");
    let mut dirty = vec![false; plan.resources.len()];
    let mut downstream = std::collections::BTreeSet::new();
    for pass in &plan.passes {
        if pass.node == "darken"
            || pass
                .reads
                .iter()
                .any(|r| r.resource.is_some_and(|r| dirty[r]))
        {
            pass.writes.iter().for_each(|w| dirty[w.resource] = true);
            downstream.insert(pass.label());
        }
    }
    let ran: std::collections::BTreeSet<String> = h
        .state()
        .frame_stats()
        .expect("stats")
        .passes
        .iter()
        .filter(|p| !p.cached)
        .map(|p| p.label.clone())
        .collect();
    assert!(
        !ran.is_empty() && ran.is_subset(&downstream),
        "ran {ran:?}, downstream of darken {downstream:?}"
    );
    let edited = h.state().doc().graph().clone();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert!(
        h.state().doc().graph() == &original,
        "undo:\n{}",
        graph_diff(h.state().doc().graph(), &original)
    );
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run();
    assert_eq!(h.state().doc().graph(), &edited, "redo");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Y);
    h.run();
    assert_eq!(h.state().doc().graph(), &edited, "redo with Ctrl+Y");
}

#[test]
fn copy_paste_gives_new_ids_and_keeps_inner_links() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let chosen = vec!["bleed".to_string(), "darken".to_string()];
    let text = h.state_mut().copy(&chosen).expect("copied");
    assert!(text.contains("AtelierNodes"), "{text}");
    let before = h.state().doc().graph().clone();
    // As another window would deliver it: a paste event with the text.
    h.event(egui::Event::Paste(text));
    h.run();
    let g = h.state().doc().graph();
    assert_eq!(g.nodes.len(), before.nodes.len() + 2);
    let new: Vec<&String> = g
        .nodes
        .keys()
        .filter(|k| !before.nodes.contains_key(*k))
        .collect();
    assert_eq!(new.len(), 2);
    for id in &new {
        assert!(!chosen.contains(id));
    }
    // bleed feeds darken in the original; the copies are linked the same way.
    let inner = before
        .links
        .iter()
        .filter(|l| chosen.contains(&l.from().node) && chosen.contains(&l.to().node))
        .count();
    let pasted = g
        .links
        .iter()
        .filter(|l| new.contains(&&l.from().node) && new.contains(&&l.to().node))
        .count();
    assert_eq!(inner, pasted);
}

#[test]
fn mute_removes_the_pass_from_the_plan() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let has = |h: &Harness<EditorApp>| {
        h.state()
            .plan()
            .expect("plan")
            .passes
            .iter()
            .any(|p| p.node == "darken")
    };
    assert!(has(&h));
    h.state_mut()
        .canvas_action(CanvasAction::Mute("darken".to_string(), true));
    h.run();
    assert!(!has(&h), "muted node still runs");
    assert!(h.state().doc().graph().nodes["darken"].muted);
    // Art direction folded, so the breakdown's rows are in view.
    h.get_by_label("Art direction").click();
    h.run_steps(3);
    h.get_by_label("darken (muted)");
    // The breakdown's check box turns it back on.
    h.state_mut()
        .canvas_action(CanvasAction::Mute("darken".to_string(), false));
    h.run();
    assert!(has(&h));
}

#[test]
fn viewer_shows_any_socket_with_channel_isolation() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.state_mut()
        .canvas_action(CanvasAction::View(SocketRef::new("scene", "color")));
    h.run();
    let rgb = h.state().viewport_image().expect("picture");
    h.get_by_label("R").click();
    h.run();
    assert_eq!(h.state().view().channel, Channel::R);
    let red = h.state().viewport_image().expect("picture");
    // Red isolated: grey pixels whose value is the red channel of the colour view.
    for (a, b) in rgb.pixels().zip(red.pixels()).step_by(97) {
        assert_eq!(b.0[0], b.0[1]);
        assert_eq!(b.0[1], b.0[2]);
        assert!(a.0[0].abs_diff(b.0[0]) <= 1, "{a:?} vs {b:?}");
    }
    snapshot(&mut h, "editor_viewer_red");
    // A signed control map inverted shows its negative half.
    h.get_by_label("RGB").click();
    h.run();
    h.get_by_label("invert").click();
    h.run();
    assert!(h.state().view().invert);
}

#[test]
fn canvas_snapshot() {
    let (mut h, _d) = open("graphs/framework.ron");
    snapshot(&mut h, "editor_framework");
}

/// The snapshot threshold on a deliberate small defect: the framework graph with its output
/// node renamed from `out` to `cut`, one letter of one node title ("cut (output)"; `c` is the
/// letter closest to `o`).
#[test]
fn the_snapshot_threshold_catches_a_changed_label() {
    let (mut h, _d) = open("graphs/framework.ron");
    let unchanged = differing_pixels(&mut h, "editor_framework");
    drop(h);
    let project = common::temp_project();
    let graph = project.path().join("graphs/framework.ron");
    let text = std::fs::read_to_string(&graph).expect("graph");
    let renamed_text = text
        .replace("\"out\":", "\"cut\":")
        .replace("\"out.color\"", "\"cut.color\"");
    assert_ne!(text, renamed_text, "the graph has an `out` node");
    std::fs::write(&graph, renamed_text).expect("write graph");
    let recovery = tempfile::tempdir().expect("temp dir");
    let mut o = options("graphs/framework.ron", recovery.path());
    o.project_root = project.path().to_path_buf();
    o.graph = graph;
    let mut h = editor(o);
    h.get_by_label_contains("cut (output)");
    let renamed = differing_pixels(&mut h, "editor_framework");
    eprintln!(
        "editor_framework: unchanged {unchanged} px differ, one letter renamed {renamed} px \
         (threshold {SNAPSHOT_MAX_FAILED_PIXELS})"
    );
    let limit = i32::try_from(SNAPSHOT_MAX_FAILED_PIXELS).expect("small");
    assert!(unchanged <= limit, "{unchanged} px differ with no change");
    assert!(
        renamed > limit,
        "one changed letter differs in {renamed} px, within the threshold of {limit}"
    );
}

#[test]
fn a_node_that_fails_shows_a_badge_and_the_last_picture_stays() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let before = h.state().viewport_image().expect("picture");
    // A node of a kind that does not exist, wired into the output path.
    h.state_mut().doc_mut().edit(None, |g| {
        let mut broken = atelier::graph::Node::new("no_such_kind");
        broken.pos = (2400.0, 600.0);
        g.nodes.insert("broken".to_string(), broken);
        g.links.retain(|l| l.to().node != "out");
        g.connect(
            SocketRef::new("broken", "color"),
            SocketRef::new("out", "color"),
        );
    });
    h.state_mut()
        .canvas_action(CanvasAction::Focus("broken".to_string()));
    h.state_mut().render();
    h.run();
    let app = h.state();
    assert!(
        app.node_errors()
            .get("broken")
            .is_some_and(|m| m.contains("no_such_kind")),
        "{:?}",
        app.node_errors()
    );
    h.get_by_label("⚠ error");
    let still = app.viewport_image().expect("the last good picture");
    assert_eq!(difference(&before, &still), 0.0);
}

#[test]
fn saving_and_reopening_a_graph_edited_in_the_ui_gives_the_same_graph() {
    let (mut h, dir) = open("graphs/watercolor.ron");
    h.state_mut().add_node("fxaa", (100.0, 1000.0));
    h.state_mut().set_muted("darken", true);
    h.run();
    let edited = h.state().doc().graph().clone();
    let path = dir.path().join("edited.ron");
    h.state_mut()
        .doc_mut()
        .save_as(path.clone())
        .expect("saved");
    let back = atelier::graph::load(&path).expect("loads");
    assert_eq!(back, edited);
    assert!(!h.state().doc().is_dirty());
}

#[test]
fn unsaved_edits_are_autosaved_and_offered_after_a_crash() {
    let dir = tempfile::tempdir().expect("temp dir");
    let edited = {
        let mut h = editor(options("graphs/watercolor.ron", dir.path()));
        h.state_mut().set_muted("darken", true);
        h.state_mut().autosave_now();
        let g = h.state().doc().graph().clone();
        // A crash: the harness goes away without a close request.
        std::mem::forget(h);
        g
    };
    let mut h = editor(options("graphs/watercolor.ron", dir.path()));
    assert!(h.state().recovery_offer().is_some(), "no recovery offered");
    h.get_by_label("Recover").click();
    h.run();
    assert_eq!(h.state().doc().graph(), &edited);
    assert!(
        h.state().doc().is_dirty(),
        "recovered edits are not saved yet"
    );
}

/// Right-clicks at `pos` and picks `item` from the context menu that opens.
fn context_menu(h: &mut Harness<'static, EditorApp>, pos: egui::Pos2, item: &str) {
    click_with(h, pos, egui::PointerButton::Secondary);
    h.get_by_label(item).click();
    h.run_steps(3);
}

/// The text field that has the keyboard (the palette's search focuses itself).
pub(crate) fn focused_text_input<'h>(h: &'h Harness<'static, EditorApp>) -> egui_kittest::Node<'h> {
    h.get_all_by_role(egui::accesskit::Role::TextInput)
        .find(|n| n.is_focused())
        .expect("a focused text field")
}

/// The centre of a socket's pin on screen.
pub(crate) fn pin(
    h: &Harness<'static, EditorApp>,
    node: &str,
    socket: &str,
    output: bool,
) -> egui::Pos2 {
    h.state()
        .canvas()
        .pin_rect(&SocketRef::new(node, socket), output)
        .unwrap_or_else(|| panic!("pin {node}.{socket} not drawn"))
        .center()
}

/// Drags a wire from one pin to another with the pointer, as an artist does.
fn drag_wire(h: &mut Harness<'static, EditorApp>, from: egui::Pos2, to: egui::Pos2) {
    drag_through(h, from, to, &[0.05, 0.3, 0.6, 0.9, 1.0]);
}

/// A primary-button drag from `from` to `to` through the given fractions of the way. A moving
/// node, wire or brush repaints every frame. The button is released where the pointer is, the
/// pointer staying over the window (kittest's `drop_at` also takes the pointer away, which
/// closes a menu opened at the drop); a menu opened there keeps the window repainting.
pub(crate) fn drag_through(
    h: &mut Harness<'static, EditorApp>,
    from: egui::Pos2,
    to: egui::Pos2,
    path: &[f32],
) {
    h.hover_at(from);
    h.run();
    h.drag_at(from);
    h.run_steps(2);
    for t in path {
        h.hover_at(from.lerp(to, *t));
        h.run_steps(2);
    }
    h.event(egui::Event::PointerButton {
        pos: to,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(4);
}

#[test]
fn dragging_a_wire_between_pins_links_them_or_refuses_with_the_reason() {
    let (mut h, _d) = open("graphs/soft_glow.ron");
    h.run_steps(5);
    let before = h.state().doc().graph().clone();
    let (node, input) = {
        let g = h.state().doc().graph();
        // An input that takes colour and is linked, and the scene's colour output.
        let l = g
            .links
            .iter()
            .find(|l| l.from().node != "scene" && l.to().socket == "color")
            .expect("a colour link not from the scene");
        (l.to().node.clone(), l.to().socket.clone())
    };
    // Depth into a colour input: refused, the graph keeps its link, the reason is shown.
    let depth = pin(&h, "scene", "depth", true);
    let target = pin(&h, &node, &input, false);
    drag_wire(&mut h, depth, target);
    assert_eq!(
        h.state().doc().graph(),
        &before,
        "a refused link changed the graph"
    );
    let shown = format!("{:?}", h.get_by_label_contains("refused:"));
    assert!(shown.contains("Depth"), "{shown}");
    // Colour into the same input: linked (replacing the old link).
    let color = pin(&h, "scene", "color", true);
    drag_wire(&mut h, color, target);
    let g = h.state().doc().graph();
    let into: Vec<_> = g
        .link_into(&SocketRef::new(node.clone(), input.clone()))
        .collect();
    assert_eq!(into.len(), 1, "{:?}", g.links);
    assert_eq!(into[0].from(), &SocketRef::new("scene", "color"));
    assert!(h.state().refusal().is_none());
}

#[test]
fn dropping_a_wire_on_empty_canvas_offers_compatible_kinds_and_links_the_new_node() {
    let (mut h, _d) = open("graphs/soft_glow.ron");
    h.run_steps(5);
    let before = h.state().doc().graph().nodes.len();
    let color = pin(&h, "scene", "color", true);
    drag_wire(&mut h, color, color + egui::vec2(60.0, 220.0));
    h.run_steps(3);
    // The palette lists kinds with a Color input (blur) and not those without (the scene).
    h.get_by_label("Add a node on this wire");
    focused_text_input(&h).type_text("fxaa");
    h.run_steps(3);
    let label = {
        let k = &h.state().project().registry.get("fxaa").expect("fxaa").desc;
        if k.label.is_empty() {
            k.name.clone()
        } else {
            k.label.clone()
        }
    };
    h.get_all_by_label(&label)
        .last()
        .expect("fxaa offered")
        .click();
    h.run_steps(3);
    let g = h.state().doc().graph();
    assert_eq!(g.nodes.len(), before + 1);
    let (id, _) = g
        .nodes
        .iter()
        .find(|(_, n)| n.kind == "fxaa")
        .expect("an fxaa node");
    assert!(
        g.link_into(&SocketRef::new(id.clone(), "color"))
            .any(|l| l.from() == &SocketRef::new("scene", "color")),
        "{:?}",
        g.links
    );
}

#[test]
fn a_shader_that_fails_on_reload_badges_its_nodes_and_the_last_picture_stays() {
    let (mut h, project, _recovery) = open_copy("graphs/soft_glow.ron");
    let before = h.state().viewport_image().expect("picture");
    let shader = project.path().join("shaders/util/gaussian_blur.wgsl");
    let good = std::fs::read_to_string(&shader).expect("shader");
    std::fs::write(&shader, good.replace("fn blur(", "fn blur(((")).expect("broken");
    let wait_for = |h: &mut Harness<'static, EditorApp>, done: &dyn Fn(&EditorApp) -> bool| {
        let start = std::time::Instant::now();
        while !done(h.state()) && start.elapsed() < std::time::Duration::from_secs(10) {
            std::thread::sleep(std::time::Duration::from_millis(50));
            h.run_steps(2);
        }
    };
    wait_for(&mut h, &|a| a.node_errors().contains_key("blur"));
    h.run_steps(2);
    let message = h
        .state()
        .node_errors()
        .get("blur")
        .cloned()
        .unwrap_or_default();
    assert!(
        message.contains("gaussian_blur.wgsl"),
        "{:?}\n{:?}",
        h.state().node_errors(),
        h.state().messages()
    );
    h.get_by_label("⚠ error");
    // The last good version of the kind keeps rendering.
    let still = h.state().viewport_image().expect("picture");
    assert_eq!(difference(&before, &still), 0.0);
    std::fs::write(&shader, good).expect("fixed");
    wait_for(&mut h, &|a| a.node_errors().is_empty());
    assert!(
        h.state().node_errors().is_empty(),
        "{:?}",
        h.state().node_errors()
    );
}

/// A WGSL error badges the nodes of the kinds its file belongs to and no others: an error in
/// `bleeding_blend.wgsl` is not one in `blend.wgsl`, though the one name ends with the other.
#[test]
fn a_shader_error_on_reload_badges_exactly_the_kinds_of_its_file() {
    let (mut h, project, _recovery) = open_copy("graphs/watercolor.ron");
    // A `blend` node that runs (both colour inputs wired), beside the graph's `bleeding_blend`.
    let blend = h
        .state_mut()
        .add_node("blend", (0.0, 900.0))
        .expect("added");
    for socket in ["base", "layer"] {
        let wired = h.state_mut().connect(
            SocketRef::new("scene", "color"),
            SocketRef::new(blend.clone(), socket),
        );
        assert!(wired, "{:?}", h.state().refusal());
    }
    h.run();
    assert!(
        h.state().node_errors().is_empty(),
        "{:?}",
        h.state().node_errors()
    );
    let of_kind = |h: &Harness<'static, EditorApp>, kind: &str| -> Vec<String> {
        let g = h.state().doc().graph();
        g.nodes
            .iter()
            .filter(|(_, n)| n.kind == kind)
            .map(|(id, _)| id.clone())
            .collect()
    };
    let (bleeding, blends) = (of_kind(&h, "bleeding_blend"), of_kind(&h, "blend"));
    assert_eq!(bleeding, ["bleed"]);
    assert_eq!(blends, [blend]);
    let shader = project
        .path()
        .join("shaders/abstraction/bleeding_blend.wgsl");
    let good = std::fs::read_to_string(&shader).expect("shader");
    std::fs::write(&shader, format!("{good}\nfn broken( {{\n")).expect("broken");
    let start = std::time::Instant::now();
    while !h.state().node_errors().contains_key("bleed")
        && start.elapsed() < std::time::Duration::from_secs(10)
    {
        std::thread::sleep(std::time::Duration::from_millis(50));
        h.run_steps(2);
    }
    h.run_steps(2);
    let errors = h.state().node_errors().clone();
    let message = errors.get("bleed").cloned().unwrap_or_default();
    assert!(
        message.contains("shaders/abstraction/bleeding_blend.wgsl"),
        "{errors:?}\n{:?}",
        h.state().messages()
    );
    for id in &blends {
        assert!(
            !errors.contains_key(id),
            "`{id}` (blend) badged: {errors:?}"
        );
    }
    assert_eq!(
        errors.keys().collect::<Vec<_>>(),
        ["bleed"],
        "only the bleeding_blend node is badged"
    );
}

#[test]
fn nodes_move_by_dragging_their_header_and_the_node_menu_deletes_them() {
    let (mut h, _d) = open("graphs/soft_glow.ron");
    h.run_steps(5);
    let before = h.state().doc().graph().nodes["blur"].pos;
    // A point in the node's header, 12 points below its top-left corner. (kittest reports
    // the rects of canvas widgets before the canvas transform, so go through the adapter.)
    let header_at = |h: &Harness<'static, EditorApp>| {
        let (x, y) = h.state().doc().graph().nodes["blur"].pos;
        h.state().canvas().to_screen(egui::pos2(x + 30.0, y + 12.0))
    };
    let header = header_at(&h);
    let to = header + egui::vec2(60.0, 90.0);
    drag_wire(&mut h, header, to);
    h.run_steps(3);
    let after = h.state().doc().graph().nodes["blur"].pos;
    assert!(
        (after.0 - before.0).abs() > 20.0 && (after.1 - before.1).abs() > 20.0,
        "{before:?} → {after:?}"
    );
    // One drag, one undo step.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(3);
    assert_eq!(h.state().doc().graph().nodes["blur"].pos, before);
    // A click on the title puts the node in the inspector.
    let header = header_at(&h);
    h.hover_at(header);
    h.run();
    for (pressed, modifiers) in [
        (true, egui::Modifiers::NONE),
        (false, egui::Modifiers::NONE),
    ] {
        h.event(egui::Event::PointerButton {
            pos: header,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers,
        });
        h.run_steps(2);
    }
    assert_eq!(h.state().focus(), Some("blur"));
    h.get_by_label("sigma");
    // Right-click on the node (its thumbnail, which takes no clicks of its own) → Delete.
    let (x, y) = h.state().doc().graph().nodes["blur"].pos;
    let body = h.state().canvas().to_screen(egui::pos2(x + 40.0, y + 80.0));
    context_menu(&mut h, body, "Delete");
    let g = h.state().doc().graph();
    assert!(!g.nodes.contains_key("blur"));
    assert!(
        !g.links
            .iter()
            .any(|l| l.from().node == "blur" || l.to().node == "blur")
    );
}

#[test]
fn ctrl_s_saves_atomically_and_the_viewport_reads_out_the_pixel_under_the_cursor() {
    let (mut h, project, _recovery) = open_copy("graphs/soft_glow.ron");
    let path = project.path().join("graphs/soft_glow.ron");
    h.state_mut().set_muted("glow", true);
    h.run();
    assert!(h.state().doc().is_dirty());
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    h.run();
    assert!(!h.state().doc().is_dirty());
    let on_disk = atelier::graph::load(&path).expect("saved graph loads");
    assert_eq!(&on_disk, h.state().doc().graph());
    // No temp file is left beside it.
    let leftovers: Vec<_> = std::fs::read_dir(project.path().join("graphs"))
        .expect("graphs")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // Pixel readout: hover the viewport picture.
    let image = h.get_by_label("viewport picture").rect();
    h.hover_at(image.center());
    h.run();
    let (x, y, value) = h.state().probe().expect("a pixel value under the cursor");
    assert!(x > 30 && x < 100 && y > 15 && y < 60, "({x}, {y})");
    assert!(value.iter().all(|v| v.is_finite()));
    h.get_by_label_contains(&format!("({x}, {y}) ="));
}

#[test]
fn a_style_preset_from_the_shelf_sets_the_style_parameters_in_one_undo_step() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.run_steps(3);
    let before = h.state().doc().graph().clone();
    h.get_by_label("wet watercolor").scroll_to_me();
    h.run();
    h.get_by_label("wet watercolor").click();
    h.run_steps(3);
    let g = h.state().doc().graph();
    assert_eq!(
        g.exposed["bleeding_radius"].default,
        atelier::graph::ParamValue::Number(20.0)
    );
    assert_eq!(
        g.exposed["edge_darkening"].default,
        atelier::graph::ParamValue::Number(2.0)
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(3);
    assert_eq!(h.state().doc().graph(), &before);
}

#[test]
fn presets_are_saved_with_a_thumbnail_deleted_and_picked_up_from_disk() {
    let (mut h, project, _recovery) = open_copy("graphs/soft_glow.ron");
    h.run_steps(3);
    let folder = project.path().join("assets/presets");
    // Save the current look under a new name.
    h.state_mut()
        .apply_change(atelier::editor::inspector::Change::Exposed {
            name: "glow".to_string(),
            value: atelier::graph::ParamValue::Number(0.9),
        });
    h.run();
    // The new preset's name: the text field under the shelf (above the inspector's filter).
    h.get_all_by_role(egui::accesskit::Role::TextInput)
        .min_by(|a, b| a.rect().top().total_cmp(&b.rect().top()))
        .expect("a text field")
        .click();
    h.run();
    focused_text_input(&h).type_text("Bright Glow");
    h.run();
    h.get_by_label("Save preset").click();
    h.run_steps(4);
    let file = folder.join("bright_glow.ron");
    let saved =
        atelier::preset::load(&file).unwrap_or_else(|e| panic!("{e}\n{:?}", h.state().messages()));
    assert_eq!(saved.name, "Bright Glow");
    assert_eq!(
        saved.values["glow"],
        atelier::graph::ParamValue::Number(0.9)
    );
    assert_eq!(
        std::fs::canonicalize(saved.graph_path(&file).expect("graph")).ok(),
        std::fs::canonicalize(project.path().join("graphs/soft_glow.ron")).ok()
    );
    let thumbnail = image::open(folder.join("bright_glow.png")).expect("thumbnail");
    assert_eq!(thumbnail.width(), 192);
    std::thread::sleep(std::time::Duration::from_millis(800));
    h.run_steps(3);
    h.get_by_label("Bright Glow");
    // A preset written by someone else appears without a restart.
    std::fs::write(
        folder.join("from_disk.ron"),
        "Preset(name: \"from disk\", graph: \"../../graphs/soft_glow.ron\", values: {\"glow\": 0.1})",
    )
    .expect("written");
    std::thread::sleep(std::time::Duration::from_millis(800));
    h.run_steps(3);
    h.get_by_label("from disk");
    // Delete from the name's context menu: both files go.
    let title = h.get_by_label("Bright Glow").rect().center();
    context_menu(&mut h, title, "Delete");
    assert!(!file.exists() && !folder.join("bright_glow.png").exists());
    std::thread::sleep(std::time::Duration::from_millis(800));
    h.run_steps(3);
    assert!(h.query_by_label("Bright Glow").is_none());
}

/// The watercolor graph on the sphere study, in a project copy the test may write to.
fn open_sphere_study() -> (
    Harness<'static, EditorApp>,
    tempfile::TempDir,
    tempfile::TempDir,
) {
    let project = common::temp_project();
    let recovery = tempfile::tempdir().expect("temp dir");
    (
        sphere_study_editor(project.path(), recovery.path()),
        project,
        recovery,
    )
}

fn sphere_study_editor(project: &Path, recovery: &Path) -> Harness<'static, EditorApp> {
    let mut o = options("graphs/watercolor.ron", recovery);
    o.project_root = project.to_path_buf();
    o.graph = project.join("graphs/watercolor.ron");
    o.scene = Some(project.join("assets/scenes/sphere_study.gltf"));
    let mut h = editor(o);
    h.state_mut().set_thumbnails(false);
    h.run_steps(3);
    h
}

/// A primary-button drag in `steps` equal moves.
pub(crate) fn drag_with_pointer(
    h: &mut Harness<'static, EditorApp>,
    from: egui::Pos2,
    to: egui::Pos2,
    steps: u32,
) {
    let path: Vec<f32> = (1..=steps).map(|k| k as f32 / steps as f32).collect();
    drag_through(h, from, to, &path);
}

/// A primary click at a point (press and release without moving).
pub(crate) fn click_at(h: &mut Harness<'static, EditorApp>, pos: egui::Pos2) {
    click_with(h, pos, egui::PointerButton::Primary);
}

/// Hovers `pos`, then presses and releases `button` there, with frames in between (kittest's
/// own clicks go to widgets, not to points of the canvas or the viewport).
fn click_with(h: &mut Harness<'static, EditorApp>, pos: egui::Pos2, button: egui::PointerButton) {
    h.hover_at(pos);
    h.run();
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos,
            button,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        h.run_steps(2);
    }
}

fn pigment_density(h: &mut Harness<'static, EditorApp>) -> Vec<f32> {
    let image = h
        .state_mut()
        .render_target(SocketRef::new("scene", "pigment_ctrl"))
        .expect("control map renders");
    image.data.chunks_exact(4).map(|p| p[2]).collect()
}

#[test]
fn a_paint_stroke_on_the_sphere_changes_its_control_map_undo_restores_it_and_save_keeps_it() {
    let (mut h, project, recovery) = open_sphere_study();
    let (w, hgt) = h.state().size();
    let before_ctrl = pigment_density(&mut h);
    h.run_steps(3);
    let before_image = h.state().viewport_image().expect("viewport");
    // With the camera tool, a click selects the object under the cursor; background none.
    let rect = h.state().viewport_rect().expect("viewport drawn");
    click_at(&mut h, rect.center());
    assert_eq!(
        h.state().art_panel().mesh,
        Some(0),
        "the sphere is selected"
    );
    click_at(&mut h, rect.left_top() + egui::vec2(3.0, 3.0));
    assert_eq!(
        h.state().art_panel().mesh,
        None,
        "the background selects nothing"
    );
    // The PaintFX tool, its channel chosen in the panel, then a stroke across the middle of
    // the sphere.
    h.get_by_label("paint").click();
    h.run();
    h.query_all_by_label("channel")
        .find(|n| n.accesskit_node().role() == egui::accesskit::Role::ComboBox)
        .expect("the channel menu")
        .click();
    h.run();
    h.get_by_label_contains("pigment.density — pigment_ctrl.b")
        .click();
    h.run_steps(2);
    assert_eq!(
        h.state().art_panel().brush.channel,
        2,
        "channel chosen in the panel"
    );
    let rect = h.state().viewport_rect().expect("viewport drawn");
    let from = rect.lerp_inside(egui::vec2(0.4, 0.5));
    let to = rect.lerp_inside(egui::vec2(0.6, 0.5));
    // One fast move: the editor fills the path with dabs itself.
    drag_with_pointer(&mut h, from, to, 1);
    assert!(h.state().doc().art_dirty(), "the stroke is an unsaved edit");
    let painted_ctrl = pigment_density(&mut h);
    let center = ((hgt / 2) * w + w / 2) as usize;
    assert!(
        painted_ctrl[center] > before_ctrl[center] + 0.1,
        "pigment density at the stroke: {} before, {} after",
        before_ctrl[center],
        painted_ctrl[center]
    );
    // The stroke is continuous along the pointer's path, not a dab per rendered frame.
    for x in (w * 2 / 5 + 1)..(w * 3 / 5) {
        let i = ((hgt / 2) * w + x) as usize;
        assert!(
            painted_ctrl[i] > before_ctrl[i] + 0.05,
            "a gap in the stroke at x = {x}: {} → {}",
            before_ctrl[i],
            painted_ctrl[i]
        );
    }
    // Far from the stroke (the top-left corner is background) nothing changed.
    assert_eq!(painted_ctrl[0], before_ctrl[0]);
    h.run_steps(3);
    let painted_image = h.state().viewport_image().expect("viewport");
    assert!(
        painted_image != before_image,
        "the stylized image did not change"
    );
    // One stroke is one undo step: Ctrl+Z restores the control map and the picture.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(3);
    assert_eq!(
        pigment_density(&mut h),
        before_ctrl,
        "undo restores the control map"
    );
    h.run_steps(3);
    assert!(
        h.state().viewport_image().expect("viewport") == before_image,
        "undo restores the picture"
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Y);
    h.run_steps(3);
    assert_eq!(pigment_density(&mut h), painted_ctrl, "redo repaints");
    // Saved with the scene (its sidecar), and there again in a new editor.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    h.run_steps(2);
    let sidecar = project.path().join("assets/scenes/sphere_study.art.json");
    assert!(sidecar.is_file(), "the paint is saved next to the scene");
    assert!(!h.state().doc().art_dirty());
    drop(h);
    let mut again = sphere_study_editor(project.path(), recovery.path());
    assert_eq!(
        pigment_density(&mut again),
        painted_ctrl,
        "reopened scene keeps the paint"
    );
    // The CLI renders the painted scene too.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args([
            "check",
            project
                .path()
                .join("graphs/watercolor.ron")
                .to_str()
                .expect("utf-8"),
        ])
        .output()
        .expect("atelier runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn scene_color(h: &mut Harness<'static, EditorApp>) -> Vec<f32> {
    h.state_mut()
        .render_target(SocketRef::new("scene", "color"))
        .expect("colour renders")
        .data
}

/// The pigment variation channel of the sphere study's control map.
fn pigment_variation(h: &mut Harness<'static, EditorApp>) -> Vec<f32> {
    h.state_mut()
        .render_target(SocketRef::new("scene", "pigment_ctrl"))
        .expect("control map")
        .data
        .chunks_exact(4)
        .map(|p| p[0])
        .collect()
}

/// A proxy from a primitive changes the control map, not the colour (`color`, and the
/// density channel `ctrl`, as they were before); moved in the viewport with the move tool,
/// one undo step puts it back; then it is removed.
fn a_proxy_is_added_moved_undone_and_removed(
    h: &mut Harness<'static, EditorApp>,
    color: &[f32],
    ctrl: &[f32],
) {
    h.get_by_label("Proxies").click();
    h.run_steps(2);
    h.get_by_label("Add sphere proxy").click();
    h.run_steps(3);
    assert_eq!(h.state().doc().art.proxies.len(), 1);
    assert!(
        pigment_variation(h).iter().any(|v| *v > 0.5),
        "the proxy's pigment variation is not in the control map"
    );
    assert_eq!(pigment_density(h), ctrl, "another channel changed");
    assert!(scene_color(h) == color, "the proxy changed the colour");
    // Moved in the viewport with the move tool: one undo step puts it back.
    let placed = h.state().doc().art.proxies[0].center;
    h.get_by_label("move proxy").click();
    h.run();
    let rect = h.state().viewport_rect().expect("viewport drawn");
    let (from, to) = (rect.center(), rect.center() + egui::vec2(30.0, -10.0));
    drag_with_pointer(h, from, to, 2);
    let moved = h.state().doc().art.proxies[0].center;
    assert!(
        moved != placed && moved[0] > placed[0],
        "dragging right moves the proxy right: {placed:?} → {moved:?}"
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().art.proxies[0].center, placed);
    h.get_by_label("Remove proxy").click();
    h.run_steps(2);
    assert!(h.state().doc().art.proxies.is_empty());
}

#[test]
fn proxies_materials_and_noise_from_the_art_panel_are_undoable_and_material_presets_round_trip() {
    let (mut h, project, _recovery) = open_sphere_study();
    // The object to direct, from the panel's menu.
    h.query_all_by_label("object")
        .find(|n| n.accesskit_node().role() == egui::accesskit::Role::ComboBox)
        .expect("the object menu")
        .click();
    h.run();
    h.get_by_label("0: mesh").click();
    h.run_steps(2);
    assert_eq!(h.state().art_panel().mesh, Some(0));
    h.get_by_label("PaintFX").click();
    h.run_steps(2);
    // A proxy from a primitive: the control map changes, the colour does not.
    let color = scene_color(&mut h);
    let ctrl = pigment_density(&mut h);
    a_proxy_is_added_moved_undone_and_removed(&mut h, &color, &ctrl);
    h.get_by_label("Proxies").click();
    h.run_steps(2);
    // The material's dilution, dragged to its maximum in the panel.
    h.get_by_label("Material").click();
    h.run_steps(2);
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, "dilute");
    let r = slider.rect();
    h.drag_at(r.left_center() + egui::vec2(4.0, 0.0));
    h.run();
    h.drop_at(r.right_center() + egui::vec2(40.0, 0.0));
    h.run_steps(3);
    let material = h
        .state()
        .doc()
        .art
        .materials
        .keys()
        .next()
        .cloned()
        .expect("a material override");
    assert_eq!(
        h.state().doc().art.materials[&material]["dilute"],
        serde_json::json!(1.0)
    );
    let diluted = scene_color(&mut h);
    assert!(diluted != color, "dilution did not change the colour");
    // Saved as a material preset, undone, and applied again from the preset list.
    // The preset row sits below the material's sliders in the panel's scroll area.
    h.get_by_label("Save material preset").scroll_to_me();
    // The scroll is animated; clicks land once it has settled.
    h.run_steps(12);
    h.get_by_role_and_label(egui::accesskit::Role::TextInput, "new")
        .click();
    h.run();
    h.get_by_role_and_label(egui::accesskit::Role::TextInput, "new")
        .type_text("milky");
    h.run();
    h.get_by_label("Save material preset").click();
    h.run_steps(2);

    let preset = project.path().join("assets/materials/milky.json");
    let keys: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&preset).expect("preset written")).unwrap();
    assert_eq!(keys["dilute"], serde_json::json!(1.0));
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert!(h.state().doc().art.materials.is_empty());
    assert!(scene_color(&mut h) == color, "undo restores the material");
    h.get_by_label("milky").scroll_to_me();
    h.run_steps(12);
    h.get_by_label("milky").click();
    h.run_steps(2);
    assert!(
        scene_color(&mut h) == diluted,
        "the preset sets the same material"
    );
    h.get_by_label("Material").click();
    h.run_steps(2);
    // NoiseFX: noise on pigment variation (off in the file) switched on for the material.
    let plain = pigment_variation(&mut h);
    h.get_by_label("NoiseFX").click();
    h.run_steps(2);
    h.get_by_role_and_label(egui::accesskit::Role::CheckBox, "pigment.variation")
        .scroll_to_me();
    h.run_steps(12);
    h.get_by_role_and_label(egui::accesskit::Role::CheckBox, "pigment.variation")
        .click();
    h.run_steps(3);
    assert_eq!(
        h.state().doc().art.materials[&material]["noise"]["pigment.variation"]["enabled"],
        serde_json::json!(true)
    );
    let noisy = pigment_variation(&mut h);
    let spread = noisy
        .iter()
        .zip(&plain)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(
        spread > 0.01 && spread <= 0.1 + 1e-4,
        "noise of intensity 10 moves the channel by up to 0.1, here {spread}"
    );
}

#[test]
fn unsaved_art_direction_is_autosaved_and_offered_after_a_crash() {
    let project = common::temp_project();
    let recovery = tempfile::tempdir().expect("temp dir");
    let painted = {
        let mut h = sphere_study_editor(project.path(), recovery.path());
        h.state_mut().art_panel_mut().mesh = Some(0);
        h.state_mut()
            .art_action(atelier::editor::art::ArtAction::Flood);
        h.run_steps(2);
        assert!(h.state().doc().art_dirty());
        h.state_mut().autosave_now();
        let art = h.state().doc().art.clone();
        std::mem::forget(h);
        art
    };
    assert!(!painted.paint.is_empty());
    let sidecar = project.path().join("assets/scenes/sphere_study.art.json");
    assert!(
        !sidecar.exists(),
        "autosave must not write the scene's own file"
    );
    let mut h = sphere_study_editor(project.path(), recovery.path());
    assert!(
        h.state().recovery_offer().is_some(),
        "no recovery offered for the paint"
    );
    h.get_by_label("Recover").click();
    h.run();
    assert_eq!(h.state().doc().art, painted);
    assert!(
        h.state().doc().art_dirty(),
        "recovered paint is not saved yet"
    );
}

#[test]
fn the_timeline_plays_an_animated_scene_and_scrubs_to_a_frame() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut o = options("graphs/soft_glow.ron", dir.path());
    o.scene = Some(root().join("assets/scenes/still_life_animated.gltf"));
    let mut h = editor(o);
    h.run_steps(3);
    let first = h.state().viewport_image().expect("picture");
    // The timeline shows for an animated scene: 2 s at 24 fps.
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "frame (of 48, 24 fps)");
    h.get_by_label("▶ play").click();
    // A playing timeline repaints every frame.
    h.run_steps(2);
    assert!(h.state().timeline().playing);
    h.get_by_label("⏸ pause").click();
    h.run_steps(2);
    assert!(!h.state().timeline().playing);
    // Scrubbed to frame 12 (0.5 s): the sphere is at the top of its bounce.
    h.state_mut().timeline_mut().set_frame(12);
    h.state_mut().art_panel_mut().tool = atelier::editor::art::Tool::Camera;
    h.get_by_label("scene camera").click();
    h.run_steps(4);
    assert!(h.state().timeline().scene_camera);
    let scrubbed = h.state().viewport_image().expect("picture");
    assert!(
        difference(&first, &scrubbed) > 0.5,
        "frame 12 looks like frame 0"
    );
}

#[test]
fn a_frame_dragged_by_its_title_moves_with_its_nodes_in_one_undo_step() {
    let (mut h, _d) = open("graphs/soft_glow.ron");
    h.state_mut().doc_mut().edit(None, |g| {
        atelier::graph::edit::add_frame(g, "glow", &["blur".to_string()], (0.0, 0.0));
    });
    h.run_steps(3);
    let before = h.state().doc().graph().clone();
    let frame = before.frames[0].clone();
    let title = atelier::editor::canvas::frame_title(h.state().canvas(), &frame);
    let from = title.center_top() + egui::vec2(0.0, 8.0);
    let to = from + egui::vec2(60.0, 40.0);
    drag_with_pointer(&mut h, from, to, 2);
    let after = h.state().doc().graph().clone();
    let moved = (
        after.frames[0].pos.0 - frame.pos.0,
        after.frames[0].pos.1 - frame.pos.1,
    );
    assert!(
        moved.0 > 10.0 && moved.1 > 5.0,
        "the frame moved by {moved:?}"
    );
    let blur = (
        after.nodes["blur"].pos.0 - before.nodes["blur"].pos.0,
        after.nodes["blur"].pos.1 - before.nodes["blur"].pos.1,
    );
    assert_eq!(blur, moved, "the node inside the frame moves with it");
    for (id, n) in &after.nodes {
        if id != "blur" {
            assert_eq!(
                n.pos, before.nodes[id].pos,
                "{id} is outside the frame and stays"
            );
        }
    }
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().graph(), &before, "one undo step");
}
