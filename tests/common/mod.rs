#![allow(dead_code)]
//! Shared helpers for the integration tests.

use atelier::graph::{self, Graph};
use atelier::project::Project;
use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn project() -> Project {
    let p = Project::open(root()).expect("the repository is a project");
    assert!(
        p.registry.errors.is_empty(),
        "shipped node kinds must load: {:?}",
        p.registry.errors
    );
    p
}

pub fn graph(text: &str) -> Graph {
    graph::from_ron_str(text, "test.ron").expect("test graph parses")
}

/// Copies the project's `nodes/` and `shaders/` (and graphs/assets) into a temp folder that a
/// test may break.
pub fn temp_project() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    for sub in ["nodes", "shaders", "graphs", "assets"] {
        copy_dir(&root().join(sub), &dir.path().join(sub));
    }
    dir
}

pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create dir");
    for entry in std::fs::read_dir(from).expect("read dir").flatten() {
        let path = entry.path();
        let dest = to.join(entry.file_name());
        if path.is_dir() {
            copy_dir(&path, &dest);
        } else {
            std::fs::copy(&path, &dest).expect("copy file");
        }
    }
}
