//! `atelier edit` in a real window: under Xvfb (started here when no display is set), the
//! editor opens the default graph, renders frames for a few seconds, writes a screenshot of
//! its window (a CI artifact: `target/editor-window.png`) and exits cleanly on the close
//! request it sends itself.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

struct Xvfb(std::process::Child);

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A display to open the window on: `$DISPLAY`, else a private Xvfb.
fn display() -> (String, Option<Xvfb>) {
    if let Ok(d) = std::env::var("DISPLAY")
        && !d.is_empty()
    {
        return (d, None);
    }
    // One per test of this process (the window tests may run side by side).
    static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let nth = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let number = 90 + (std::process::id() % 500) * 4 + nth % 4;
    let name = format!(":{number}");
    let child = Command::new("Xvfb")
        .args([
            name.as_str(),
            "-screen",
            "0",
            "1600x1000x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| {
            panic!("Xvfb could not start ({e}); `bash .ci/setup` installs it (package xvfb)")
        });
    let socket = PathBuf::from(format!("/tmp/.X11-unix/X{number}"));
    let start = Instant::now();
    while !socket.exists() && start.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(socket.exists(), "Xvfb did not open {name}");
    (name, Some(Xvfb(child)))
}

#[test]
fn atelier_edit_opens_a_window_renders_and_closes_cleanly() {
    let (name, _xvfb) = display();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let shot = root.join("target").join("editor-window.png");
    let _ = std::fs::remove_file(&shot);
    let recovery = tempfile::tempdir().expect("temp dir");
    let output = Command::new(env!("CARGO_BIN_EXE_atelier"))
        .current_dir(&root)
        .args(["edit", "--size", "256x144"])
        .env("DISPLAY", &name)
        .env("ATELIER_EDIT_SECONDS", "4")
        .env("ATELIER_EDIT_SCREENSHOT", &shot)
        .env("ATELIER_RECOVERY_DIR", recovery.path())
        .output()
        .expect("atelier edit runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "exit {:?}\n{stderr}",
        output.status
    );
    let frames: u64 = stderr
        .lines()
        .find_map(|l| {
            l.strip_prefix("atelier edit: ")?
                .split(" frames")
                .next()?
                .parse()
                .ok()
        })
        .unwrap_or_else(|| panic!("no frame count in\n{stderr}"));
    assert!(frames >= 10, "only {frames} frames in 4 s\n{stderr}");
    let image = image::open(&shot)
        .unwrap_or_else(|e| panic!("{}: {e}\n{stderr}", shot.display()))
        .to_rgba8();
    assert!(
        image.width() >= 800 && image.height() >= 500,
        "{:?}",
        image.dimensions()
    );
    // The window shows the rendered still life, not just panels: many distinct colours.
    let mut colours: Vec<[u8; 4]> = image.pixels().step_by(7).map(|p| p.0).collect();
    colours.sort();
    colours.dedup();
    assert!(
        colours.len() > 500,
        "{} colours: is the viewport empty?",
        colours.len()
    );
}

/// The window driven as a user would (scripted input through the real event path): Shift+A
/// adds a node that follows the pointer, a click puts it down, Ctrl+Shift+S opens the file
/// dialog, a name and Enter save there, Ctrl+Q quits without asking (nothing is unsaved).
#[test]
fn atelier_edit_in_a_window_edits_saves_through_the_dialog_and_quits() {
    let (name, _xvfb) = display();
    let project = crate::common::temp_project();
    let state = tempfile::tempdir().expect("temp dir");
    let script = state.path().join("script.txt");
    std::fs::write(
        &script,
        "move 700 400\nkey shift+A\ntext gaussian\nkey Enter\nmove 720 420\nclick 720 420\n\
         key ctrl+shift+S\nwait 5\ntext saved_in_window\nkey Enter\nwait 10\nkey ctrl+Q\n",
    )
    .expect("script");
    let output = Command::new(env!("CARGO_BIN_EXE_atelier"))
        .current_dir(project.path())
        .args(["edit", "--size", "256x144", "graphs/watercolor.ron"])
        .env("DISPLAY", &name)
        // A guard only: the script quits long before.
        .env("ATELIER_EDIT_SECONDS", "90")
        .env("ATELIER_EDIT_SCRIPT", &script)
        .env("ATELIER_RECOVERY_DIR", state.path())
        .output()
        .expect("atelier edit runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "exit {:?}\n{stderr}",
        output.status
    );
    assert!(
        !stderr.contains("closing"),
        "the window closed by the guard, not by Ctrl+Q\n{stderr}"
    );
    let saved = project.path().join("graphs/saved_in_window.ron");
    let graph = atelier::graph::load(&saved)
        .unwrap_or_else(|e| panic!("{}: {e}\n{stderr}", saved.display()));
    let original =
        atelier::graph::load(project.path().join("graphs/watercolor.ron")).expect("loads");
    assert_eq!(
        graph.nodes.len(),
        original.nodes.len() + 1,
        "the added node is saved"
    );
    assert!(graph.nodes.values().any(|n| n.kind == "gaussian_blur"));
    assert_eq!(graph.scene, original.scene);
    // The save is remembered for Open Recent.
    let settings = std::fs::read_to_string(state.path().join("editor.ron")).expect("settings");
    assert!(settings.contains("saved_in_window.ron"), "{settings}");
}
