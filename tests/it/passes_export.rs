//! Production output: `render --all-targets` writes every target as a layer of one multi-layer
//! EXR, and `render --frames` writes an image sequence of a glTF animation in which a frame
//! renders to the same bytes in any chunk (farm chunks can be split anywhere).

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn atelier(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_atelier"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("atelier runs")
}

#[test]
fn all_targets_are_the_layers_of_one_exr_with_the_values_of_each_target() {
    let dir = tempfile::tempdir().expect("temp dir");
    let shot = dir.path().join("shot.exr");
    let out = atelier(&[
        "render",
        "graphs/soft_glow.ron",
        "--size",
        "96x54",
        "--all-targets",
        "-o",
        shot.to_str().expect("utf-8 path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = exr::prelude::read_all_flat_layers_from_file(&shot).expect("reads back");
    let layer = |name: &str| {
        image
            .layer_data
            .iter()
            .find(|l| {
                l.attributes
                    .layer_name
                    .as_ref()
                    .map(|t| t.to_string())
                    .as_deref()
                    == Some(name)
            })
            .unwrap_or_else(|| panic!("no layer {name}"))
    };
    let names: Vec<String> = image
        .layer_data
        .iter()
        .filter_map(|l| l.attributes.layer_name.as_ref().map(|t| t.to_string()))
        .collect();
    for expected in [
        "scene.color",
        "scene.depth",
        "scene.pigment_ctrl",
        "blur.color",
        "glow.color",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} missing from {names:?}"
        );
    }
    // Depth is one `Z` channel; colour is RGBA.
    let depth = layer("scene.depth");
    let channels: Vec<String> = depth
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    assert_eq!(channels, ["Z"]);
    // Each layer holds what `--target` renders for that socket.
    for (name, channel) in [("glow.color", "R"), ("scene.depth", "Z")] {
        let single = dir.path().join(format!("{name}.exr"));
        let out = atelier(&[
            "render",
            "graphs/soft_glow.ron",
            "--size",
            "96x54",
            "--target",
            name,
            "-o",
            single.to_str().expect("utf-8 path"),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let reference = image::open(&single).expect("single target").to_rgba32f();
        let c = layer(name)
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == channel)
            .expect("channel");
        let values: Vec<f32> = c.sample_data.values_as_f32().collect();
        assert_eq!(values.len(), 96 * 54);
        let max_diff = values
            .iter()
            .zip(reference.pixels())
            .map(|(v, p)| (v - p.0[0]).abs())
            .fold(0.0f32, f32::max);
        assert!(
            max_diff < 1e-6,
            "{name}: layer differs from --target by {max_diff}"
        );
    }
    // A PNG cannot hold layers: refused with the reason, nothing written.
    let png = dir.path().join("shot.png");
    let out = atelier(&[
        "render",
        "graphs/soft_glow.ron",
        "--all-targets",
        "-o",
        png.to_str().expect("utf-8 path"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("multi-layer EXR"));
    assert!(!png.exists());
}

/// Frames 0..2 of the animated still life, the whole range in one command and frame 1 again
/// as its own chunk, as a farm would split it.
#[test]
fn a_sequence_gives_different_frames_and_each_frame_the_same_bytes_in_any_chunk() {
    let dir = tempfile::tempdir().expect("temp dir");
    let pattern = dir.path().join("shot_####.png");
    let render = |range: &str, pattern: &std::path::Path| {
        atelier(&[
            "render",
            "graphs/watercolor.ron",
            "--scene",
            "assets/scenes/still_life_animated.gltf",
            "--size",
            "128x72",
            "--frames",
            range,
            "--fps",
            "2",
            "-o",
            pattern.to_str().expect("utf-8 path"),
        ])
    };
    let out = render("0..2", &pattern);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("rendered frames 0..2") && stderr.contains("animation 2.00 s"),
        "{stderr}"
    );
    let frames: Vec<Vec<u8>> = (0..3)
        .map(|f| std::fs::read(dir.path().join(format!("shot_{f:04}.png"))).expect("frame written"))
        .collect();
    assert!(
        frames[0] != frames[1] && frames[1] != frames[2] && frames[0] != frames[2],
        "the frames of an animated scene are not all different"
    );
    // Chunk 1 of size 1, as `scripts/render_chunk.sh` runs it on a farm worker
    // (docs/farm.md).
    let chunk = dir.path().join("chunk_##.png");
    let out = Command::new("bash")
        .current_dir(root())
        .env("ATELIER", env!("CARGO_BIN_EXE_atelier"))
        .env("JOB_COMPLETION_INDEX", "1")
        .args([
            "scripts/render_chunk.sh",
            "graphs/watercolor.ron",
            "0",
            "2",
            "1",
            chunk.to_str().expect("utf-8 path"),
            "--scene",
            "assets/scenes/still_life_animated.gltf",
            "--size",
            "128x72",
            "--fps",
            "2",
        ])
        .output()
        .expect("bash runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !dir.path().join("chunk_00.png").exists() && !dir.path().join("chunk_02.png").exists(),
        "chunk 1 renders frame 1 only"
    );
    let again = std::fs::read(dir.path().join("chunk_01.png")).expect("chunk written");
    assert!(
        again == frames[1],
        "frame 1 rendered alone differs from frame 1 of the range"
    );
    // An output that does not name the frame is refused before anything renders.
    let flat = dir.path().join("shot.png");
    let out = render("0..2", &flat);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("put a run of # where the number goes"));
    assert!(!flat.exists());
    let out = render("3..1", &pattern);
    assert_eq!(out.status.code(), Some(2), "clap refuses the range");
    assert!(String::from_utf8_lossy(&out.stderr).contains("the last frame comes before the first"));
}

/// `render --frames … --motion PATTERN` writes each frame's scene motion beside it, the same
/// bytes as the motion target of that frame rendered on its own; a PNG or a graph without a
/// scene is refused before anything is written.
#[test]
fn a_sequence_writes_the_motion_target_beside_its_frames() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = |args: &[&str]| {
        let mut all = vec![
            "render",
            "graphs/watercolor.ron",
            "--scene",
            "assets/scenes/still_life_animated.gltf",
            "--size",
            "96x54",
        ];
        all.extend_from_slice(args);
        atelier(&all)
    };
    let shot = dir.path().join("shot_##.png");
    let motion = dir.path().join("motion_##.exr");
    let out = run(&[
        "--frames",
        "5..6",
        "-o",
        shot.to_str().unwrap(),
        "--motion",
        motion.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sequence = std::fs::read(dir.path().join("motion_06.exr")).expect("motion written");
    let alone = dir.path().join("alone.exr");
    let out = run(&[
        "--target",
        "scene.motion",
        "--frames",
        "6",
        "-o",
        dir.path().join("alone_#.exr").to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::rename(dir.path().join("alone_6.exr"), &alone).unwrap();
    assert!(sequence == std::fs::read(&alone).unwrap());
    let image = image::open(dir.path().join("motion_05.exr"))
        .unwrap()
        .to_rgba32f();
    let moving = image
        .pixels()
        .filter(|p| p.0[0].hypot(p.0[1]) > 0.05)
        .count();
    assert!(moving > 100, "{moving} pixels move in frame 5");
    // Refused up front.
    let png = dir.path().join("m_##.png");
    let out = run(&[
        "--frames",
        "5..6",
        "-o",
        shot.to_str().unwrap(),
        "--motion",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("only an EXR keeps"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = run(&[
        "--frames",
        "5..6",
        "-o",
        shot.to_str().unwrap(),
        "--motion",
        dir.path().join("nopattern.exr").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--motion"));
}
