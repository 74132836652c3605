//! Graph files: canonical text, byte-identical round trips, format versions, atomic saves.

use crate::common;

use atelier::graph::{self, FORMAT_VERSION, GraphFileError, Node, SocketRef};

fn shipped_graphs() -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    atelier::files::collect_files(&common::root().join("graphs"), "ron", &mut files);
    assert!(!files.is_empty());
    files
}

#[test]
fn shipped_graphs_are_in_canonical_form() {
    // Saving a loaded graph reproduces the file byte for byte, so a save that changes
    // nothing shows no diff in git.
    for path in shipped_graphs() {
        let text = std::fs::read_to_string(&path).unwrap();
        let graph = graph::from_ron_str(&text, &path.display().to_string()).unwrap();
        let saved = graph::to_ron_string(&graph).unwrap();
        assert_eq!(saved, text, "{} is not in canonical form", path.display());
    }
}

#[test]
fn save_then_load_is_byte_identical_and_sorted() {
    let mut g = graph::Graph::new("round trip");
    // Insert in reverse order: maps and links are written sorted regardless.
    for (id, kind) in [
        ("z_out", "output"),
        ("m_blur", "gaussian_blur"),
        ("a_scene", "scene"),
    ] {
        let mut node = Node::new(kind);
        node.pos = (1.5, -2.0);
        g.nodes.insert(id.to_string(), node);
    }
    g.nodes
        .get_mut("m_blur")
        .unwrap()
        .params
        .insert("sigma".into(), graph::ParamValue::Number(3.25));
    g.connect(
        SocketRef::new("m_blur", "color"),
        SocketRef::new("z_out", "color"),
    );
    g.connect(
        SocketRef::new("a_scene", "color"),
        SocketRef::new("m_blur", "color"),
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.ron");
    graph::save(&g, &path).unwrap();
    let first = std::fs::read(&path).unwrap();
    let loaded = graph::load(&path).unwrap();
    assert_eq!(loaded, g);
    graph::save(&loaded, &path).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), first);
    let text = String::from_utf8(first).unwrap();
    let a = text.find("\"a_scene\"").unwrap();
    let m = text.find("\"m_blur\"").unwrap();
    let z = text.find("\"z_out\"").unwrap();
    assert!(a < m && m < z, "nodes are written sorted:\n{text}");
    // Nothing but the graph is left in the folder.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn newer_format_is_refused_with_a_message() {
    let text = format!("Graph(format: {}, nodes: {{}})", FORMAT_VERSION + 1);
    let err = graph::from_ron_str(&text, "future.ron").unwrap_err();
    assert!(matches!(err, GraphFileError::TooNew { found, .. } if found == FORMAT_VERSION + 1));
    assert_eq!(
        err.to_string(),
        format!(
            "future.ron: graph format {} is newer than this Atelier supports (format {FORMAT_VERSION}); update Atelier to open it",
            FORMAT_VERSION + 1
        )
    );
}

#[test]
fn older_format_goes_through_the_migration_chain() {
    let err = graph::from_ron_str("Graph(format: 0, nodes: {})", "old.ron").unwrap_err();
    assert_eq!(
        err.to_string(),
        "old.ron: graph format 0 cannot be migrated: no known graph format 0 (the first format is 1)"
    );
}

#[test]
fn malformed_files_report_line_and_column() {
    let err = graph::from_ron_str(
        "Graph(\n    format: 1,\n    nodes: {\n        \"a\": (kind: \"scene\"",
        "cut.ron",
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(msg.starts_with("cut.ron:4:"), "{msg}");
    assert!(msg.contains("malformed graph file"), "{msg}");
    let err = graph::from_ron_str("Graph(format: 1, nodez: {})", "typo.ron").unwrap_err();
    assert!(err.to_string().contains("nodez"), "{err}");
}

#[test]
fn failed_save_keeps_the_previous_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("keep.ron");
    std::fs::write(&path, "previous contents").unwrap();
    // A directory where the temporary file should go makes the write fail.
    let blocker = atelier::files::sibling_temp(&path);
    std::fs::create_dir(&blocker).unwrap();
    let err = graph::save(&graph::Graph::new("x"), &path).unwrap_err();
    assert!(err.to_string().contains("cannot save graph"), "{err}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "previous contents");
}
