//! The viewer as a debugging tool (issue 21): 2D zoom to exact texels with a grid, tensors and
//! flow as colour wheels (in the viewer and the thumbnails), A/B wipe against a target or a
//! pinned snapshot, and the pop-out window.

use crate::editor::{drag_with_pointer, open};
use atelier::editor::EditorApp;
use atelier::editor::canvas::CanvasAction;
use atelier::editor::viewer::ViewMode;
use atelier::editor::viewport::{GRID_FROM, PictureView};
use atelier::graph::SocketRef;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

/// The window as drawn this frame.
fn screen(h: &mut Harness<'static, EditorApp>) -> image::RgbaImage {
    h.run();
    h.render().expect("the window renders")
}

/// Where texel `(x, y)`'s middle is on screen, for the viewer's zoom and pan.
fn texel_on_screen(h: &Harness<'static, EditorApp>, x: u32, y: u32) -> egui::Pos2 {
    let rect = h.state().viewport_rect().expect("the picture is drawn");
    let (w, hgt) = h.state().size();
    let uv = h.state().picture_view().uv_rect();
    let scale = rect.width() / (uv.width() * w as f32);
    let origin = egui::vec2(uv.min.x * w as f32, uv.min.y * hgt as f32);
    rect.min + (egui::vec2(x as f32 + 0.5, y as f32 + 0.5) - origin) * scale
}

fn at(image: &image::RgbaImage, p: egui::Pos2) -> [u8; 4] {
    image.get_pixel(p.x as u32, p.y as u32).0
}

fn close(a: [u8; 4], b: [u8; 4]) -> bool {
    a.iter().zip(&b).take(3).all(|(x, y)| x.abs_diff(*y) <= 1)
}

#[test]
fn zoomed_in_the_viewer_shows_exact_texels_with_a_grid() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.run_steps(3);
    let picture = h.state().viewport_image().expect("a picture");
    h.state_mut().set_picture_view(PictureView {
        zoom: 8.0,
        center: egui::vec2(0.5, 0.5),
    });
    let shot = screen(&mut h);
    let rect = h.state().viewport_rect().expect("drawn");
    let uv = h.state().picture_view().uv_rect();
    let (w, hgt) = h.state().size();
    let scale = rect.width() / (uv.width() * w as f32);
    assert!(scale >= GRID_FROM, "{scale} points per texel");
    // Every texel wholly in view shows its exact value across its square (nearest
    // neighbour, no blur), and the grid runs along its edges.
    let (x0, y0) = (
        (uv.min.x * w as f32).ceil() as u32,
        (uv.min.y * hgt as f32).ceil() as u32,
    );
    let (x1, y1) = (
        (uv.max.x * w as f32).floor() as u32,
        (uv.max.y * hgt as f32).floor() as u32,
    );
    let mut checked = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let c = texel_on_screen(&h, x, y);
            let want = picture.get_pixel(x, y).0;
            let inset = scale * 0.5 - 2.5;
            for d in [
                egui::vec2(0.0, 0.0),
                egui::vec2(-inset, -inset),
                egui::vec2(inset, inset),
            ] {
                let got = at(&shot, c + d);
                assert!(
                    close(got, want),
                    "texel ({x}, {y}) at {:?}: {got:?} on screen, {want:?} in the picture",
                    c + d
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 100, "{checked} texels in view");
    // The grid: the line between two texels is darker than both.
    let c = texel_on_screen(&h, x0 + 2, y0 + 2);
    let edge = c + egui::vec2(scale * 0.5, 0.0);
    let luma = |p: [u8; 4]| u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]);
    let line = luma(at(&shot, edge)).max(luma(at(&shot, edge + egui::vec2(-0.5, 0.0))));
    assert!(
        luma(at(&shot, edge)) < luma(at(&shot, c)) || line < luma(at(&shot, c)),
        "no grid line at {edge:?}"
    );
    // Fit again: the whole picture, no grid.
    h.get_by_label("fit").click();
    h.run();
    assert_eq!(h.state().picture_view(), PictureView::default());
}

#[test]
fn the_wheel_zooms_at_the_cursor_and_a_drag_pans() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.run_steps(3);
    let rect = h.state().viewport_rect().expect("drawn");
    let target = rect.lerp_inside(egui::vec2(0.25, 0.3));
    h.hover_at(target);
    h.run();
    let before = h
        .state()
        .probe()
        .map(|(x, y, _)| (x, y))
        .expect("a texel under the cursor");
    for _ in 0..4 {
        h.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(0.0, 120.0),
            modifiers: egui::Modifiers::NONE,
            phase: egui::TouchPhase::Move,
        });
        h.run_steps(3);
    }
    h.run_steps(10);
    let zoomed = h.state().picture_view();
    assert!(zoomed.zoom > 2.0, "zoom {}", zoomed.zoom);
    h.hover_at(target + egui::vec2(0.5, 0.0));
    h.run();
    let after = h.state().probe().map(|(x, y, _)| (x, y)).expect("a texel");
    assert!(
        before.0.abs_diff(after.0) <= 1 && before.1.abs_diff(after.1) <= 1,
        "the texel under the cursor moved from {before:?} to {after:?}"
    );
    // A drag pans: the picture moves with the pointer (the view centre goes the other way).
    drag_with_pointer(
        &mut h,
        rect.center(),
        rect.center() + egui::vec2(40.0, 0.0),
        4,
    );
    let panned = h.state().picture_view();
    assert!(panned.center.x < zoomed.center.x, "{zoomed:?} → {panned:?}");
    assert_eq!(panned.zoom, zoomed.zoom);
}

/// Pixels of an image with a clear hue, and how many hue sixths they cover.
fn colourfulness(image: &image::RgbaImage) -> (usize, usize) {
    let mut sixths = [0usize; 6];
    let mut coloured = 0;
    for p in image.pixels() {
        let [r, g, b, _] = p.0.map(f32::from);
        let (max, min) = (r.max(g).max(b), r.min(g).min(b));
        if max < 40.0 || max - min < 0.35 * max {
            continue;
        }
        coloured += 1;
        let hue = if max == r {
            ((g - b) / (max - min)).rem_euclid(6.0)
        } else if max == g {
            (b - r) / (max - min) + 2.0
        } else {
            (r - g) / (max - min) + 4.0
        };
        sixths[(hue as usize).min(5)] += 1;
    }
    (coloured, sixths.iter().filter(|&&n| n > 20).count())
}

#[test]
fn tensors_and_flow_show_as_colour_wheels_in_the_viewer_and_thumbnails() {
    let (mut h, _d) = open("graphs/oil.ron");
    h.run_steps(3);
    // The tensors are inside the oil graphs' shared stroke_flow group: in it, read-only.
    assert!(h.state_mut().enter_group("stroke_flow"));
    h.run_steps(3);
    for (node, socket, mode) in [
        ("tensor_blur", "tensor", ViewMode::Tensor),
        ("flow", "flow", ViewMode::Flow),
    ] {
        h.state_mut()
            .canvas_action(CanvasAction::View(SocketRef::new(node, socket)));
        h.run_steps(4);
        assert_eq!(h.state().view().mode, mode, "{node}.{socket}");
        let picture = h.state().viewport_image().expect("a picture");
        let (coloured, hues) = colourfulness(&picture);
        let total = (picture.width() * picture.height()) as usize;
        assert!(
            coloured * 10 > total && hues >= 3,
            "{node}.{socket}: {coloured} of {total} pixels coloured, {hues} hue sixths"
        );
        let thumb = h
            .state()
            .thumbnail_image(node)
            .unwrap_or_else(|| panic!("{node} has a thumbnail"));
        let (coloured, hues) = colourfulness(&thumb);
        assert!(
            coloured * 10 > (thumb.width() * thumb.height()) as usize && hues >= 3,
            "{node}'s thumbnail: {coloured} coloured pixels, {hues} hue sixths"
        );
    }
    // A colour target stays a picture.
    h.state_mut()
        .canvas_action(CanvasAction::View(SocketRef::new("scene", "color")));
    h.run_steps(3);
    assert_eq!(h.state().view().mode, ViewMode::Values);
}

#[test]
fn a_b_wipe_shows_a_target_right_of_the_line_and_a_pinned_snapshot_keeps_the_old_picture() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.run_steps(3);
    h.state_mut().compare_with(SocketRef::new("scene", "color"));
    h.run_steps(4);
    let a = h.state().viewport_image().expect("A");
    let b = h.state().compare_image().expect("B is rendered");
    assert_ne!(a, b, "the scene colour is not the stylized output");
    // Zoomed in, so each texel is several screen pixels.
    h.state_mut().set_picture_view(PictureView {
        zoom: 2.0,
        center: egui::vec2(0.5, 0.5),
    });
    let shot = screen(&mut h);
    let (w, hgt) = h.state().size();
    // Texels clear of the line (at the middle): left shows A, right shows B.
    let y = hgt / 2;
    let mut differ = 0;
    for x in (w / 4 + 2..w / 2 - 2).chain(w / 2 + 2..3 * w / 4 - 2) {
        let p = at(&shot, texel_on_screen(&h, x, y));
        let (want, other) = if x < w / 2 {
            (a.get_pixel(x, y).0, b.get_pixel(x, y).0)
        } else {
            (b.get_pixel(x, y).0, a.get_pixel(x, y).0)
        };
        assert!(
            close(p, want),
            "texel ({x}, {y}): {p:?} on screen, {want:?} expected"
        );
        if !close(want, other) {
            differ += 1;
        }
    }
    assert!(
        differ > 10,
        "A and B differ in only {differ} texels of the row"
    );
    // The line follows a drag.
    let rect = h.state().viewport_rect().expect("drawn");
    let line = h.get_by_label("wipe line").rect().center();
    drag_with_pointer(
        &mut h,
        line,
        egui::pos2(rect.lerp_inside(egui::vec2(0.25, 0.5)).x, line.y),
        3,
    );
    let split = h.state().compare().expect("compare").split;
    assert!((split - 0.25).abs() < 0.03, "split {split}");
    // A pinned snapshot keeps the picture as it was while A changes.
    h.get_by_label("📌 pin").click();
    h.run_steps(2);
    let pinned = h.state().compare_image().expect("snapshot");
    assert_eq!(pinned, a, "the snapshot is the picture at pin time");
    h.state_mut()
        .apply_change(atelier::editor::inspector::Change::Exposed {
            name: "edge_darkening".to_string(),
            value: atelier::graph::ParamValue::Number(3.0),
        });
    h.run_steps(4);
    assert_ne!(
        h.state().viewport_image().expect("A"),
        a,
        "A follows the edit"
    );
    assert_eq!(
        h.state().compare_image().expect("B"),
        a,
        "the snapshot does not"
    );
    h.get_by_label("end A/B").click();
    h.run();
    assert!(h.state().compare().is_none());
}

#[test]
fn the_viewer_pops_out_into_a_window_and_docks_back() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.run_steps(3);
    h.get_by_label("pop out").click();
    h.run_steps(3);
    assert!(h.state().viewer_popped());
    h.get_by_label("Atelier — viewer");
    assert_eq!(h.get_all_by_label("viewport picture").count(), 1);
    // The art and breakdown stay in the panel.
    h.get_by_label("Operation breakdown");
    h.get_by_label("dock").click();
    h.run_steps(3);
    assert!(!h.state().viewer_popped());
    assert!(h.query_by_label("Atelier — viewer").is_none());
    h.get_by_label("viewport picture");
}
